//! Where a cycle branch starts: at a Hopf point (the first cycle from the normal form), at an
//! orbit given as samples of one period, at a cycle of a previous run, or on the doubled
//! cycle at a period doubling.

use super::collocation::{Border, Collocation};
use super::continuation::{CycleContinuation, Solved, floquet_of, solved};
use super::mesh::Mesh;
use super::{CycleOptions, CyclePoint, CycleSpecialPoint, Cycles, Orbit};
use crate::equilibria::{SpecialKind, SpecialPoint, StartError};
use crate::field::VectorField;
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

type C64 = Complex<f64>;

fn failed(message: impl Into<String>) -> StartError {
    StartError::NoCycle(message.into())
}

/// The unit vector along the last unknown (the parameter).
fn along_parameter(len: usize, sign: f64) -> DVector<f64> {
    let mut e = DVector::zeros(len);
    e[len - 1] = sign;
    e
}

impl<'a, F: VectorField + ?Sized> CycleContinuation<'a, F> {
    pub(crate) fn checked(&self, options: &CycleOptions) -> Result<(), StartError> {
        options.check().map_err(StartError::Invalid)?;
        if self.field.dim() < 2 {
            return Err(StartError::Invalid(
                "a field of one state has no periodic orbits (its solutions are monotone)".into(),
            ));
        }
        if self.index >= self.parameters.len() {
            return Err(StartError::Invalid(format!(
                "parameter index {} out of range",
                self.index
            )));
        }
        Ok(())
    }

    /// Solves the cycle near `guess` at its parameter value, the phase fixed against
    /// `guess`, and orients its tangent by the sign of the first step.
    fn start_at_parameter(
        &self,
        colloc: &Collocation<F>,
        guess: DVector<f64>,
        options: &CycleOptions,
    ) -> Result<Solved, StartError> {
        let len = guess.len();
        let border = colloc.parameter_border(&guess, guess[len - 1]);
        let u = colloc
            .solve(guess.clone(), &border, &options.newton)
            .map_err(|m| {
                failed(format!(
                    "no cycle near the given orbit (period {}): {m}; an orbit sampled too \
                     coarsely or not yet settled on its cycle is too far from it, and a mesh \
                     of too few intervals (NTST) cannot hold the cycle",
                    crate::text::number(guess[len - 2])
                ))
            })?;
        if u[len - 2] <= 0.0 {
            return Err(failed(
                "no cycle near the given orbit: the period became negative",
            ));
        }
        let direction = along_parameter(len, options.initial_step.signum());
        solved(colloc, u, &guess, &direction, 0.0, None).map_err(|m| {
            failed(format!(
                "the cycle found cannot be continued in the parameter: {m} (a fold of cycles?)"
            ))
        })
    }

    /// Continues the cycles born at the Hopf point `hopf` (found by an equilibrium run in the
    /// same parameter). The first cycle has amplitude |initial_step| (in the L² norm) and is
    /// placed by the normal form: x(t) = x* + a Re(q e^{2πit}) at μ = μ* − ω l₁ |z|²/α', with q
    /// the critical eigenvector, l₁ the first Lyapunov coefficient and α' the speed of the
    /// eigenvalues' real part; the corrector then holds that amplitude. The branch runs towards
    /// growing amplitude.
    pub fn from_hopf(
        &self,
        hopf: &SpecialPoint,
        options: &CycleOptions,
        observer: &'a mut dyn FnMut(&CyclePoint),
    ) -> Result<Cycles, StartError> {
        self.checked(options)?;
        if hopf.kind != SpecialKind::HB {
            return Err(StartError::Invalid(format!(
                "cycles start at a Hopf point (HB), not at {}",
                hopf.kind
            )));
        }
        let n = self.field.dim();
        let x = &hopf.point.state;
        let mu = hopf.point.parameter;
        let mut p = self.parameters.clone();
        p[self.index] = mu;
        let mut f = vec![0.0; n];
        let mut jx = DMatrix::zeros(n, n);
        let mut jp = DMatrix::zeros(n, p.len());
        self.field
            .jacobians(x, &p, &mut f, &mut jx, &mut jp)
            .map_err(|e| failed(e.to_string()))?;
        let spectrum = crate::eigen::eigenvalues(&jx).map_err(|e| failed(e.to_string()))?;
        let omega = crate::equilibria::hopf_frequency(&spectrum.eigenvalues)
            .ok_or_else(|| failed("no pair of complex eigenvalues at the Hopf point"))?;
        let (q, pl) = crate::normal_forms::hopf_vectors(&jx, omega).map_err(|e| failed(e.0))?;
        // The equilibrium's drift dx/dμ and the eigenvalues' speed α' = d Re λ/dμ.
        let drift = jx
            .clone()
            .lu()
            .solve(&(-jp.column(self.index)))
            .unwrap_or_else(|| DVector::zeros(n));
        let speed = {
            let h = 1e-6 * (1.0 + mu.abs());
            let mut jacobian_at = |sign: f64| {
                let xs: Vec<f64> = x
                    .iter()
                    .zip(&drift)
                    .map(|(a, d)| a + sign * h * d)
                    .collect();
                let mut ps = p.clone();
                ps[self.index] = mu + sign * h;
                let mut j = DMatrix::zeros(n, n);
                self.field.jacobian(&xs, &ps, &mut f, &mut j).map(|_| j)
            };
            match (jacobian_at(1.0), jacobian_at(-1.0)) {
                (Ok(plus), Ok(minus)) => {
                    let dj = ((plus - minus) / (2.0 * h)).map(|v| C64::new(v, 0.0));
                    pl.dotc(&(dj * &q)).re
                }
                _ => f64::NAN,
            }
        };
        let l1 = hopf
            .coefficient
            .filter(|c| hopf.coefficient_error.is_none_or(|e| c.abs() > e));
        let colloc = self.collocation(Mesh::uniform(options.ntst, options.ncol));
        let period = 2.0 * PI / omega;
        let mut amplitude = options.initial_step.abs();
        let scale = 1.0 + x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if amplitude < 1e-6 * scale {
            return Err(StartError::Invalid(format!(
                "the first cycle's amplitude (the first step) {} is below 1e-6 of the \
                 equilibrium's size {}: such a cycle is lost in rounding",
                crate::text::number(amplitude),
                crate::text::number(scale)
            )));
        }
        // The parameter of the normal form's cycle of this amplitude: |z|² of the normal form
        // ż = (α + iω)z + c₁z|z|² (⟨q, q⟩ = 1), whose cycles have x − x* = 2 Re(z q), of L²
        // norm √2 |z|.
        let shift_for = |amplitude: f64| {
            let z2 = 0.5 * amplitude * amplitude;
            match l1 {
                Some(l1) if speed.is_finite() && speed.abs() > 1e-12 => -omega * l1 * z2 / speed,
                _ => 0.0,
            }
        };
        // A field whose cycles grow slowly with the parameter (a large l₁) would place the
        // first cycle far from the Hopf point: smaller, within a tenth of the range and of the
        // way to the bound on the side the cycles are.
        let room = if shift_for(amplitude) > 0.0 {
            options.max - mu
        } else {
            mu - options.min
        };
        let limit = 0.1 * (options.max - options.min).min(room.max(0.0));
        if limit.is_finite() && shift_for(amplitude).abs() > limit {
            amplitude = (amplitude * (limit / shift_for(amplitude).abs()).sqrt()).max(1e-6 * scale);
        }
        let mut last_error = String::new();
        // A smaller first cycle where the normal form's placement is too rough.
        for _ in 0..4 {
            let shift = shift_for(amplitude);
            let nodes = colloc.mesh.nodes();
            let mut guess = DVector::zeros(nodes * n + 2);
            let mut direction = DVector::zeros(nodes * n + 2);
            for g in 0..nodes {
                let e = C64::from_polar(1.0, 2.0 * PI * colloc.mesh.time(g));
                for c in 0..n {
                    let wave = 2.0_f64.sqrt() * (q[c] * e).re;
                    direction[g * n + c] = wave;
                    guess[g * n + c] = x[c] + drift[c] * shift + amplitude * wave;
                }
            }
            guess[nodes * n] = period;
            guess[nodes * n + 1] = mu + shift;
            let weights = colloc.weights();
            let phase = colloc.phase_row(&guess);
            let fixed = direction.component_mul(&weights);
            let border = Border {
                targets: vec![phase.dot(&guess), fixed.dot(&guess)],
                rows: vec![phase, fixed],
            };
            // The corrector's rows are the tangent's: its last system gives the tangent.
            let first = colloc
                .solve_keeping(guess.clone(), &border, &options.newton)
                .and_then(|(u, system)| solved(&colloc, u, &guess, &direction, 0.0, Some(system)));
            match first {
                Ok(first) => {
                    let at = first.u[first.u.len() - 1];
                    let beyond = 1e-12 * (1.0 + at.abs());
                    if at > options.max + beyond || at < options.min - beyond {
                        return Err(failed(format!(
                            "the cycles born at the Hopf point at parameter {} lie beyond the \
                             range [{}, {}] (the first is at {}): widen the range on that side",
                            crate::text::number(mu),
                            crate::text::number(options.min),
                            crate::text::number(options.max),
                            crate::text::number(at)
                        )));
                    }
                    // Stable, or neutral: born at the fold itself.
                    let not_unstable = first.floquet.unstable == 0;
                    let mut cycles = self.continue_from(colloc, first, options, observer);
                    // A subcritical Hopf point's cycles are born unstable: a first cycle that is
                    // not is at or past a fold the first step went over.
                    if let (Some(l1), true, Some(point)) = (l1, not_unstable, cycles.points.first())
                        && l1 > 0.0
                    {
                        let note = format!(
                            "the Hopf point at parameter {} is subcritical (l₁ = {}) but its \
                                 first cycle is not unstable: a fold of cycles (LPC) lies between \
                                 them or at the first cycle, nearer the Hopf point than its \
                                 amplitude {} (the first step); a smaller first step finds it",
                            crate::text::number(mu),
                            crate::text::number(l1),
                            crate::text::number(amplitude)
                        );
                        cycles.special_points.insert(
                            0,
                            CycleSpecialPoint {
                                kind: SpecialKind::SC,
                                point: point.clone(),
                                coefficient: None,
                                coefficient_error: None,
                                unfolding: None,
                                note: Some(note),
                            },
                        );
                    }
                    return Ok(cycles);
                }
                Err(m) => last_error = m,
            }
            amplitude *= 0.25;
        }
        Err(failed(format!(
            "no cycle near the Hopf point at parameter {}: {last_error}",
            crate::text::number(mu)
        )))
    }

    /// Continues from an orbit sampled over one period at the current parameter value.
    pub fn from_orbit(
        &self,
        orbit: &Orbit,
        options: &CycleOptions,
        observer: &'a mut dyn FnMut(&CyclePoint),
    ) -> Result<Cycles, StartError> {
        self.checked(options)?;
        let n = self.field.dim();
        orbit.check(n).map_err(StartError::Invalid)?;
        let colloc = self.collocation(Mesh::uniform(options.ntst, options.ncol));
        let solve = |orbit: &Orbit| {
            let nodes = colloc.mesh.nodes();
            let mut guess = DVector::zeros(nodes * n + 2);
            for g in 0..nodes {
                let x = orbit.at_fraction(colloc.mesh.time(g));
                guess.rows_mut(g * n, n).copy_from_slice(&x);
            }
            guess[nodes * n] = orbit.period();
            guess[nodes * n + 1] = self.parameters[self.index];
            self.start_at_parameter(&colloc, guess, options)
        };
        let mut first = solve(orbit)?;
        // Samples that step over the cycle's return can make the orbit given several turns of
        // its cycle: then the cycle from its first turn.
        if let Some(turns) = turns(&colloc, &first.u) {
            first = solve(&orbit.fraction(turns))?;
        }
        Ok(self.continue_from(colloc, first, options, observer))
    }

    /// Continues from a cycle of a previous run (on its own mesh), along the sign of the
    /// first step in the parameter.
    pub fn from_cycle(
        &self,
        cycle: &CyclePoint,
        options: &CycleOptions,
        observer: &'a mut dyn FnMut(&CyclePoint),
    ) -> Result<Cycles, StartError> {
        self.checked(options)?;
        let colloc = self.collocation(Mesh {
            tau: cycle.mesh.clone(),
            ncol: cycle.ncol,
        });
        let guess = cycle_vector(cycle);
        if guess.len() != colloc.unknowns() {
            return Err(StartError::Invalid(
                "the cycle's orbit does not match its mesh or the field's states".into(),
            ));
        }
        let first = self.start_at_parameter(&colloc, guess, options)?;
        Ok(self.continue_from(colloc, first, options, observer))
    }

    /// Follows the cycle of twice the period born at the period doubling `pd`: the orbit
    /// traversed twice, perturbed by ±h v along the eigenfunction v of the multiplier −1
    /// (v(t + T) = −v(t)), h = |initial_step|.
    pub fn period_doubled(
        &self,
        pd: &CycleSpecialPoint,
        options: &CycleOptions,
        observer: &'a mut dyn FnMut(&CyclePoint),
    ) -> Result<Cycles, StartError> {
        self.checked(options)?;
        if pd.kind != SpecialKind::PD {
            return Err(StartError::Invalid(format!(
                "branch switching onto a doubled cycle needs a period doubling (PD), not {}",
                pd.kind
            )));
        }
        let n = self.field.dim();
        let cycle = &pd.point;
        let colloc = self.collocation(Mesh {
            tau: cycle.mesh.clone(),
            ncol: cycle.ncol,
        });
        let u = cycle_vector(cycle);
        let len = u.len();
        let v = period_doubling_eigenfunction(&colloc, &u)?;
        // The doubled mesh and orbit: the cycle twice, the eigenfunction then its negative.
        let half: Vec<f64> = cycle.mesh.iter().map(|t| 0.5 * t).collect();
        let mut tau = half.clone();
        tau.extend(half.iter().skip(1).map(|t| 0.5 + t));
        let doubled = self.collocation(Mesh {
            tau,
            ncol: cycle.ncol,
        });
        let nodes = colloc.mesh.nodes();
        let mut guess = DVector::zeros(doubled.unknowns());
        let mut direction = DVector::zeros(doubled.unknowns());
        for g in 0..doubled.mesh.nodes() {
            let (source, sign) = if g < nodes {
                (g, 1.0)
            } else {
                (g - (nodes - 1), -1.0)
            };
            for c in 0..n {
                guess[g * n + c] = u[source * n + c];
                direction[g * n + c] = sign * v[source * n + c];
            }
        }
        let dlen = guess.len();
        guess[dlen - 2] = 2.0 * u[len - 2];
        guess[dlen - 1] = u[len - 1];
        let weights = doubled.weights();
        let norm = direction.dot(&direction.component_mul(&weights)).sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            return Err(failed("the period-doubling eigenfunction vanishes"));
        }
        direction /= norm;
        let h = options.initial_step.abs();
        let phase = doubled.phase_row(&guess);
        let fixed = direction.component_mul(&weights);
        let border = Border {
            targets: vec![phase.dot(&guess), fixed.dot(&guess) + h],
            rows: vec![phase, fixed],
        };
        let start = doubled
            .solve(&guess + &direction * h, &border, &options.newton)
            .map_err(|m| failed(format!("no doubled cycle near the period doubling: {m}")))?;
        let first = solved(&doubled, start, &guess, &direction, 0.0, None).map_err(failed)?;
        Ok(self.continue_from(doubled, first, options, observer))
    }
}

/// The eigenfunction v of the multiplier −1 of the cycle u (v(1) = −v(0)), at its nodes.
pub(crate) fn period_doubling_eigenfunction<F: VectorField + ?Sized>(
    colloc: &Collocation<F>,
    u: &DVector<f64>,
) -> Result<DVector<f64>, StartError> {
    let n = colloc.n();
    let border = colloc.parameter_border(u, u[u.len() - 1]);
    let elimination = colloc.linearized_at(u, &border).map_err(failed)?;
    let monodromy = elimination
        .monodromy()
        .ok_or_else(|| failed("the monodromy matrix is singular at the period doubling"))?;
    let floquet = floquet_of(&elimination).map_err(failed)?;
    let minus_one = floquet
        .near_minus_one(1e-2)
        .ok_or_else(|| failed("no multiplier near −1 at this point"))?;
    // The eigenvector: the null vector of M + I (to the located multiplier).
    let shifted = &monodromy - DMatrix::identity(n, n) * minus_one.re;
    let svd = crate::eigen::svd(shifted).map_err(|e| failed(e.0))?;
    let v_t = svd
        .v_t
        .ok_or_else(|| failed("no SVD at the period doubling"))?;
    let v0: DVector<f64> = v_t.row(svd.singular_values.imin()).transpose();
    let v = elimination.propagate(&v0, &(-&v0));
    colloc.pool.recycle(elimination.recycle());
    Ok(v)
}

/// The unknowns of a reported cycle: its nodes, period and parameter.
pub(crate) fn cycle_vector(cycle: &CyclePoint) -> DVector<f64> {
    let mut u: Vec<f64> = cycle.orbit.iter().flatten().copied().collect();
    u.push(cycle.period);
    u.push(cycle.parameter);
    DVector::from_vec(u)
}

/// How many times the orbit in u goes round the same cycle, when more than once: x(t + 1/k)
/// = x(t) at 16 times, to 1e-3 of the orbit's size (a coarse mesh of many turns is not exact), for
/// the largest such k up to 12.
fn turns<F: VectorField + ?Sized>(colloc: &Collocation<F>, u: &DVector<f64>) -> Option<usize> {
    let n = colloc.n();
    let x = &u.as_slice()[..colloc.mesh.nodes() * n];
    let at = |t: f64| colloc.mesh.value_at(&colloc.basis, x, n, t.rem_euclid(1.0));
    let samples: Vec<Vec<f64>> = (0..16).map(|i| at(i as f64 / 16.0 + 0.013)).collect();
    let size = samples
        .iter()
        .flat_map(|a| {
            samples.iter().map(move |b| {
                a.iter()
                    .zip(b)
                    .map(|(p, q)| (p - q).abs())
                    .fold(0.0, f64::max)
            })
        })
        .fold(0.0, f64::max);
    if size == 0.0 {
        return None;
    }
    (2..=12).rev().find(|&k| {
        (0..16).all(|i| {
            let t = i as f64 / 16.0 + 0.013;
            let shifted = at(t + 1.0 / k as f64);
            samples[i]
                .iter()
                .zip(&shifted)
                .all(|(p, q)| (p - q).abs() <= 1e-3 * size)
        })
    })
}
