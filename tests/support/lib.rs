//! Helpers shared by the workspace tests: a small deterministic random number generator,
//! random parameter sampling inside allowed intervals, finite differences and tolerance
//! checks.
//!
//! This library is the `[lib]` of the root package, so it cannot see the dev-dependencies
//! (`slosh-model`); it works on plain numbers and closures, and the tests adapt the model
//! types to it.

/// A deterministic xorshift64* generator (seeded through splitmix64), so every run of the
/// tests visits the same points.
#[derive(Debug, Clone)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// A generator from a seed; any seed (zero included) gives a good stream.
    pub fn new(seed: u64) -> Rng {
        // splitmix64 of the seed, never zero.
        let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        Rng {
            state: if z == 0 { 0x2545_F491_4F6C_DD1D } else { z },
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.state;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.state = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [a, b).
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }

    /// Uniform in [-1, 1).
    pub fn symmetric(&mut self) -> f64 {
        self.uniform(-1.0, 1.0)
    }

    /// A vector of values uniform in [a, b).
    pub fn vector(&mut self, n: usize, a: f64, b: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(a, b)).collect()
    }
}

/// An allowed interval of a parameter, as plain numbers.
#[derive(Debug, Clone, Copy)]
pub struct Interval {
    pub min: f64,
    pub min_inclusive: bool,
    pub max: f64,
    pub max_inclusive: bool,
}

impl Interval {
    /// The whole real line.
    pub const REAL: Interval = Interval {
        min: f64::NEG_INFINITY,
        min_inclusive: false,
        max: f64::INFINITY,
        max_inclusive: false,
    };

    /// Whether `x` is finite and inside the interval.
    pub fn allows(&self, x: f64) -> bool {
        let above = if self.min_inclusive {
            x >= self.min
        } else {
            x > self.min
        };
        let below = if self.max_inclusive {
            x <= self.max
        } else {
            x < self.max
        };
        x.is_finite() && above && below
    }

    /// `x` moved into the interval: to a closed bound, or just inside an open one.
    pub fn clip(&self, x: f64) -> f64 {
        if self.allows(x) {
            return x;
        }
        let inside = |bound: f64, toward: f64| {
            // A point strictly inside, a relative hair away from an open bound.
            let gap = 1e-3 * bound.abs().max(1.0);
            if toward > bound {
                bound + gap
            } else {
                bound - gap
            }
        };
        let y = if x <= self.min || (x.is_nan() && self.min.is_finite()) {
            if self.min_inclusive {
                self.min
            } else {
                inside(self.min, self.max)
            }
        } else if self.max_inclusive {
            self.max
        } else {
            inside(self.max, self.min)
        };
        assert!(self.allows(y), "cannot clip {x} into {self:?}");
        y
    }
}

/// A random value near `default`: `default * (1 + spread * u)` with u uniform in [-1, 1),
/// or, for a zero default, `zero_spread * u`; clipped into `range`.
pub fn sample_near(
    rng: &mut Rng,
    default: f64,
    range: &Interval,
    spread: f64,
    zero_spread: f64,
) -> f64 {
    let u = rng.symmetric();
    let x = if default == 0.0 {
        zero_spread * u
    } else {
        default * (1.0 + spread * u)
    };
    range.clip(x)
}

/// The derivative of `f` at `x` along one variable, by finite differences with step `h`:
/// the central difference when both `x - h` and `x + h` are allowed, otherwise the
/// second-order one-sided difference on the allowed side. `f` returns a vector.
pub fn derivative(
    f: &mut dyn FnMut(f64) -> Vec<f64>,
    x: f64,
    h: f64,
    allowed: &dyn Fn(f64) -> bool,
) -> Vec<f64> {
    if allowed(x - h) && allowed(x + h) {
        let (fp, fm) = (f(x + h), f(x - h));
        fp.iter()
            .zip(&fm)
            .map(|(a, b)| (a - b) / (2.0 * h))
            .collect()
    } else {
        let s = if allowed(x + h) && allowed(x + 2.0 * h) {
            h
        } else {
            assert!(
                allowed(x - h) && allowed(x - 2.0 * h),
                "no finite-difference stencil fits the range at {x}"
            );
            -h
        };
        let (f0, f1, f2) = (f(x), f(x + s), f(x + 2.0 * s));
        f0.iter()
            .zip(&f1)
            .zip(&f2)
            .map(|((a, b), c)| (-3.0 * a + 4.0 * b - c) / (2.0 * s))
            .collect()
    }
}

/// The derivative at 0 of a scalar function of one variable, by the fourth-order central
/// difference with step `h`.
pub fn derivative4(f: &mut dyn FnMut(f64) -> f64, h: f64) -> f64 {
    (-f(2.0 * h) + 8.0 * f(h) - 8.0 * f(-h) + f(-2.0 * h)) / (12.0 * h)
}

/// The sum of the terms and the sum of their absolute values: a residual and its scale.
pub fn residual_and_scale(terms: &[f64]) -> (f64, f64) {
    terms
        .iter()
        .fold((0.0, 0.0), |(r, s), t| (r + t, s + t.abs()))
}

/// The largest absolute value in a slice.
pub fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// |a - b| / scale, with a scale that must be positive.
pub fn relative_error(a: f64, b: f64, scale: f64) -> f64 {
    assert!(scale > 0.0 && scale.is_finite(), "bad scale {scale}");
    (a - b).abs() / scale
}

/// Records the worst relative error seen, with where it happened, and reports all failures.
#[derive(Debug, Default)]
pub struct Worst {
    pub error: f64,
    pub at: String,
    pub failures: Vec<String>,
}

impl Worst {
    /// Records one comparison; `what` is evaluated only if needed.
    pub fn check(&mut self, error: f64, tolerance: f64, what: impl FnOnce() -> String) {
        // NaN counts as a failure.
        let bad = error.is_nan() || error > tolerance;
        if bad || error > self.error {
            let text = what();
            if bad {
                self.failures
                    .push(format!("{text}: error {error:e} > {tolerance:e}"));
            }
            if !error.is_nan() && error > self.error {
                self.error = error;
                self.at = text;
            }
        }
    }

    /// Panics with the first failures if any comparison failed; prints the worst otherwise.
    pub fn finish(&self, name: &str) {
        if !self.failures.is_empty() {
            let shown: Vec<&str> = self.failures.iter().take(12).map(String::as_str).collect();
            panic!(
                "{name}: {} comparison(s) failed; first ones:\n  {}",
                self.failures.len(),
                shown.join("\n  ")
            );
        }
        println!(
            "{name}: worst relative error {:e} at {}",
            self.error, self.at
        );
    }
}

impl From<&slosh_model::ParameterInfo> for Interval {
    fn from(p: &slosh_model::ParameterInfo) -> Interval {
        Interval {
            min: p.min,
            min_inclusive: p.min_inclusive,
            max: p.max,
            max_inclusive: p.max_inclusive,
        }
    }
}

/// Parameters of a model near their defaults (relative spread 0.2), inside their ranges.
pub fn random_parameters(model: &dyn slosh_model::Model, rng: &mut Rng) -> Vec<f64> {
    let info = model.info();
    let p: Vec<f64> = info
        .parameters
        .iter()
        .map(|pi| sample_near(rng, pi.default, &Interval::from(pi), 0.2, 0.5))
        .collect();
    info.check_parameters(&p)
        .unwrap_or_else(|e| panic!("{}: sampled parameters {p:?}: {e}", info.name));
    p
}

/// The paper's non-trivial equilibrium past the pitchfork (φ = −θ): the root of
/// sin θ/θ = k̄(1 − ε)/(ελβ) in (0, π).
pub fn nontrivial_theta(eps: f64, kbar: f64, lambda: f64, beta: f64) -> f64 {
    slosh_model::paper::tumbled_pitch(eps, kbar, lambda, beta).unwrap_or_else(|| {
        panic!("no tumbled state at eps={eps}, kbar={kbar}, lambda={lambda}, beta={beta}")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rng_is_deterministic_and_uniform() {
        let (mut a, mut b) = (Rng::new(7), Rng::new(7));
        let xs: Vec<f64> = (0..10_000).map(|_| a.unit()).collect();
        assert!(xs.iter().all(|&x| x == b.unit()));
        assert!(xs.iter().all(|&x| (0.0..1.0).contains(&x)));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!((mean - 0.5).abs() < 0.02, "mean {mean}");
        assert_ne!(Rng::new(1).next_u64(), Rng::new(2).next_u64());
    }

    #[test]
    fn clip_respects_open_and_closed_bounds() {
        let unit = Interval {
            min: 0.0,
            min_inclusive: true,
            max: 1.0,
            max_inclusive: false,
        };
        assert_eq!(unit.clip(-0.5), 0.0);
        assert!(unit.clip(1.5) < 1.0 && unit.allows(unit.clip(1.5)));
        assert_eq!(unit.clip(0.25), 0.25);
    }

    #[test]
    fn finite_differences_are_accurate() {
        let mut f = |x: f64| vec![x.sin(), x * x * x];
        let d = derivative(&mut f, 0.3, 1e-5, &|_| true);
        assert!((d[0] - 0.3f64.cos()).abs() < 1e-9 && (d[1] - 0.27).abs() < 1e-9);
        // One-sided at a closed lower bound.
        let d = derivative(&mut f, 0.0, 1e-5, &|x| x >= 0.0);
        assert!((d[0] - 1.0).abs() < 1e-9 && d[1].abs() < 1e-9);
        let g = derivative4(&mut |h: f64| (0.3 + h).exp(), 1e-3);
        assert!((g - 0.3f64.exp()).abs() < 1e-10);
    }
}
