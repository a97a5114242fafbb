//! Stable, neutral or unstable: one rule, from the eigenvalues, for every result.
//!
//! An eigenvalue λ is on the imaginary axis when |Re λ| ≤ [`RELATIVE_TOLERANCE`] |λ| +
//! [`ABSOLUTE_TOLERANCE`] s, where s is the size its rounding error goes with
//! ([`Spectrum::scales`]: the Frobenius norm the matrix has balanced, or the eigenvalue's own
//! sensitivity where that is smaller, as for the slow modes of a graded matrix): within a
//! small angle of the axis (a pair ±iω at a Hopf point, the modes of an undamped system,
//! resolved however fast they oscillate), or zero to the rounding of the matrix (a fold or
//! branch point). Rounding alone could move such an eigenvalue to either side, so it decides
//! nothing: a point with one and none in the right half-plane is *neutral*, never reported as
//! stable.

use crate::eigen::Spectrum;
use serde::Serialize;
use std::fmt;

/// The angle, in radians, within which an eigenvalue counts as on the axis. Eigenvalues are
/// computed to about 1e-15 of their size; the margin covers the critical pairs of points on
/// Hopf curves, zero only to the tolerance of Newton's method.
pub const RELATIVE_TOLERANCE: f64 = 1e-11;

/// The size, relative to the scale of its rounding error ([`Spectrum::scales`]), below which
/// an eigenvalue counts as zero: rounding moves an eigenvalue by about 1e-16 of that scale,
/// and the critical eigenvalue of a located fold or branch point is zero to about 1e-14 of
/// it.
pub const ABSOLUTE_TOLERANCE: f64 = 1e-13;

/// The linear stability of an equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stability {
    /// Every eigenvalue in the open left half-plane.
    Stable,
    /// None in the right half-plane, some on the imaginary axis (to the tolerance).
    Neutral,
    /// Some in the right half-plane.
    Unstable,
}

impl Stability {
    /// The word for it, as every output writes it.
    pub fn name(self) -> &'static str {
        match self {
            Stability::Stable => "stable",
            Stability::Neutral => "neutral",
            Stability::Unstable => "unstable",
        }
    }
}

impl fmt::Display for Stability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How many eigenvalues lie right of the axis and on it, and what that makes the point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Classification {
    pub unstable: usize,
    pub neutral: usize,
    pub stability: Stability,
    /// The widest neutral band among the eigenvalues counted on the axis (0 if none): how far
    /// from the axis rounding leaves them undecided. Large where the matrix is too badly
    /// graded for its slow eigenvalues to be resolved.
    pub resolution: f64,
}

/// The largest |Re λ| that counts as zero for an eigenvalue λ whose rounding error goes with
/// `scale` ([`Spectrum::scales`]).
pub fn band(lambda: nalgebra::Complex<f64>, scale: f64) -> f64 {
    RELATIVE_TOLERANCE * modulus(lambda) + ABSOLUTE_TOLERANCE * scale
}

/// |λ| to a few ulps, without overflow, and without `hypot`'s cost (it is the bulk of a
/// classification otherwise).
fn modulus(lambda: nalgebra::Complex<f64>) -> f64 {
    let (a, b) = (lambda.re.abs(), lambda.im.abs());
    let (big, small) = if a >= b { (a, b) } else { (b, a) };
    if big == 0.0 || !big.is_finite() {
        return big;
    }
    let ratio = small / big;
    big * (1.0 + ratio * ratio).sqrt()
}

/// How close, relative to the scale of their rounding, two eigenvalues are taken for the
/// split of one multiple eigenvalue: rounding of ε·s splits a double eigenvalue with a Jordan
/// block by about √ε·s ≈ 1.5e-8·s (a branch point of the undamped vehicle: ±3.4e-8 at a
/// balanced norm of about 30).
pub const CLUSTER_TOLERANCE: f64 = 1e-7;

/// The classification of the equilibrium whose Jacobian is `a` without its eigenvalues, by
/// the Routh–Hurwitz criterion, where that decides it beyond rounding (`routh_hurwitz`: no
/// eigenvalue within 2e-7 of the matrix's scale of the axis, for the matrix and for every one
/// within the eigenvalue solvers' backward error of it); it is then the classification the
/// eigenvalues give ([`Spectrum::classify`]). None elsewhere: the caller computes them. For
/// the stability of many points whose eigenvalues are not wanted, a stability map.
pub fn without_eigenvalues(a: &nalgebra::DMatrix<f64>) -> Option<Classification> {
    super::routh_hurwitz::classification(a)
}

impl Spectrum {
    /// The distance from eigenvalue `i` to the farthest other one close enough to be, with
    /// it, the split of one multiple eigenvalue on the axis (their mean on it), else 0: then
    /// rounding has placed each only to within that distance of their mean (a defective zero
    /// eigenvalue comes out as ±3e-8, real or imaginary), and no side of the axis is decided
    /// within it.
    fn cluster_spread(&self, i: usize) -> f64 {
        let (lambda, scale) = (self.eigenvalues[i], self.scales[i]);
        self.eigenvalues
            .iter()
            .zip(&self.scales)
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, (&other, &s))| (other, scale.max(s)))
            .filter(|&(other, s)| {
                let mean = (lambda + other) / 2.0;
                modulus(lambda - other) <= CLUSTER_TOLERANCE * s && mean.re.abs() <= band(mean, s)
            })
            .fold(0.0, |widest, (other, _)| {
                widest.max(modulus(lambda - other))
            })
    }

    /// The stability that the eigenvalues give.
    pub fn classify(&self) -> Classification {
        let (mut unstable, mut neutral, mut resolution) = (0, 0, 0.0f64);
        // A split is at most CLUSTER_TOLERANCE times the larger scale of its two: farther than
        // that from the axis, no split can widen an eigenvalue's band past |Re λ|, so none is
        // looked for (the same verdict, without the pairs).
        let widest = CLUSTER_TOLERANCE * self.scales.iter().fold(0.0f64, |m, &s| m.max(s));
        for (i, (&lambda, &scale)) in self.eigenvalues.iter().zip(&self.scales).enumerate() {
            let own = band(lambda, scale);
            let band = if lambda.re.abs() > widest {
                own
            } else {
                own.max(self.cluster_spread(i))
            };
            if lambda.re > band {
                unstable += 1;
            } else if lambda.re.abs() <= band {
                neutral += 1;
                resolution = resolution.max(band);
            }
        }
        let stability = if unstable > 0 {
            Stability::Unstable
        } else if neutral > 0 {
            Stability::Neutral
        } else {
            Stability::Stable
        };
        Classification {
            unstable,
            neutral,
            stability,
            resolution,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Complex;

    fn spectrum(values: &[(f64, f64)]) -> Spectrum {
        Spectrum {
            eigenvalues: values
                .iter()
                .map(|&(re, im)| Complex::new(re, im))
                .collect(),
            scales: vec![1.0; values.len()],
        }
    }

    #[test]
    fn the_modulus_is_hypot() {
        for (re, im) in [
            (3.0, 4.0),
            (-1e300, 1e300),
            (1e-300, -2e-300),
            (0.0, 0.0),
            (5.0, 0.0),
        ] {
            let z = Complex::new(re, im);
            assert!((modulus(z) - z.norm()).abs() <= 4.0 * f64::EPSILON * z.norm());
        }
    }

    #[test]
    fn eigenvalues_far_from_the_axis_skip_the_search_for_splits_and_keep_their_verdict() {
        // The classification against the rule without the shortcut (every eigenvalue's band
        // widened by its cluster's spread), on random spectra with splits near the axis and
        // eigenvalues at every distance from it.
        let mut seed = 0x1234_5678_9abc_def1u64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..20_000 {
            let n = 1 + (uniform() * 8.0) as usize;
            let mut eigenvalues = Vec::new();
            while eigenvalues.len() < n {
                let re = (uniform() - 0.5) * 10f64.powf(-14.0 * uniform());
                let im = if uniform() < 0.5 {
                    0.0
                } else {
                    uniform() * 3.0
                };
                let z = Complex::new(re, im);
                eigenvalues.push(z);
                if uniform() < 0.3 {
                    // A split about a point on the axis, as rounding leaves a defective one.
                    let split = 10f64.powf(-5.0 - 6.0 * uniform());
                    let angle = std::f64::consts::TAU * uniform();
                    let d = Complex::new(angle.cos(), angle.sin()) * (split / 2.0);
                    let centre = Complex::new(0.0, z.im);
                    eigenvalues.pop();
                    eigenvalues.extend([centre + d, centre - d]);
                }
            }
            let scales: Vec<f64> = eigenvalues
                .iter()
                .map(|_| 10f64.powf(2.0 * uniform() - 1.0))
                .collect();
            let spectrum = Spectrum {
                eigenvalues,
                scales,
            };
            let (mut unstable, mut neutral, mut resolution) = (0, 0, 0.0f64);
            for (i, (&lambda, &scale)) in spectrum
                .eigenvalues
                .iter()
                .zip(&spectrum.scales)
                .enumerate()
            {
                let band = band(lambda, scale).max(spectrum.cluster_spread(i));
                if lambda.re > band {
                    unstable += 1;
                } else if lambda.re.abs() <= band {
                    neutral += 1;
                    resolution = resolution.max(band);
                }
            }
            let c = spectrum.classify();
            assert_eq!(
                (c.unstable, c.neutral, c.resolution),
                (unstable, neutral, resolution),
                "{spectrum:?}"
            );
        }
    }

    #[test]
    fn the_axis_makes_a_point_neutral_never_stable() {
        let c = spectrum(&[(-1.0, 0.0), (1e-14, 2.0), (1e-14, -2.0)]).classify();
        assert_eq!(
            (c.stability, c.neutral, c.unstable),
            (Stability::Neutral, 2, 0)
        );
        let c = spectrum(&[(-1.0, 0.0), (-1e-3, 2.0)]).classify();
        assert_eq!(c.stability, Stability::Stable);
        let c = spectrum(&[(0.0, 0.0), (1e-6, 0.0)]).classify();
        assert_eq!(
            (c.stability, c.neutral, c.unstable),
            (Stability::Unstable, 1, 1)
        );
    }

    #[test]
    fn a_split_double_eigenvalue_decides_nothing_within_its_spread() {
        // A Jordan block at zero, rounded: ±3.4e-8, real (it may as well come out imaginary).
        let c = spectrum(&[(-1.0, 0.0), (3.4e-8, 0.0), (-3.4e-8, 0.0)]).classify();
        assert_eq!(
            (c.stability, c.neutral, c.unstable),
            (Stability::Neutral, 2, 0)
        );
        assert!(
            c.resolution >= 6.8e-8 && c.resolution < 7e-8,
            "{}",
            c.resolution
        );
        // Two close eigenvalues well right of the axis stay unstable.
        let c = spectrum(&[(1e-3, 0.0), (1e-3 + 1e-9, 0.0)]).classify();
        assert_eq!((c.stability, c.unstable), (Stability::Unstable, 2));
    }
}
