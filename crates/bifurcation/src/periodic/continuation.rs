//! The cycle branch: pseudo-arclength steps of the collocation system through the shared
//! driver, the mesh redistributed on the way, every cycle's multipliers and test functions,
//! and the special points between consecutive cycles.

use super::collocation::{Border, Collocation};
use super::condensed::{Elimination, System};
use super::floquet::Floquet;
use super::mesh::Mesh;
use super::normal_form::{FoldNormalForm, fold_normal_form};
use super::{CycleEnd, CycleOptions, CyclePoint, CycleSpecialPoint, Cycles};
use crate::continuation::driver::{self, AtBound, End, Problem, Steps};
use crate::equilibria::SpecialKind;
use crate::field::VectorField;
use crate::newton::NewtonOptions;
use crate::roots;
use nalgebra::DVector;

/// Continuation of the periodic orbits of `field` in the parameter `index`, the other
/// parameters held at `parameters`. Runs start from a Hopf point, from an orbit, from a cycle
/// of a previous run, or at a period doubling (see the methods).
pub struct CycleContinuation<'a, F: VectorField + ?Sized> {
    pub field: &'a F,
    pub parameters: Vec<f64>,
    pub index: usize,
}

/// A converged cycle with its tangent, multipliers and test functions.
#[derive(Clone)]
pub(crate) struct Solved {
    pub u: DVector<f64>,
    /// Unit in the norm of the steps.
    pub tangent: DVector<f64>,
    pub floquet: Floquet,
    /// LPC: the parameter component of the tangent; BPC: the bordered determinant; PD; NS.
    pub tests: [f64; 4],
    pub arclength: f64,
}

const DETECTED: [SpecialKind; 4] = [
    SpecialKind::LPC,
    SpecialKind::BPC,
    SpecialKind::PD,
    SpecialKind::NS,
];

/// The problem the driver continues: the collocation system on the current mesh.
pub(crate) struct Stepper<'a, F: VectorField + ?Sized> {
    pub colloc: Collocation<'a, F>,
    pub options: CycleOptions,
    weights: DVector<f64>,
    root_weights: DVector<f64>,
    pub points: Vec<CyclePoint>,
    pub special_points: Vec<CycleSpecialPoint>,
    observer: &'a mut dyn FnMut(&CyclePoint),
    /// The bound of the parameter the run ended on.
    bound: Option<f64>,
    /// Why the run ends before a bound, when the stepper ends it.
    stop: Option<CycleEnd>,
    /// The largest amplitude of the branch so far (the largest over the states).
    largest_amplitude: f64,
    /// The last step went through a Hopf point (the orbits reversed).
    reversed: bool,
    /// A special point of the last step lies beyond this bound of the parameter, at this
    /// arclength along the step's start: the step left the range and came back into it (past
    /// a fold outside the range).
    left_range: Option<(f64, f64)>,
}

/// The largest amplitude over the states of the orbit in u, from its nodes.
fn amplitude(u: &DVector<f64>, n: usize) -> f64 {
    let nodes = (u.len() - 2) / n;
    (0..n)
        .map(|c| {
            let (lo, hi) = (0..nodes).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), g| {
                (lo.min(u[g * n + c]), hi.max(u[g * n + c]))
            });
            0.5 * (hi - lo)
        })
        .fold(0.0, f64::max)
}

/// Where a parameter p of cycles of amplitude A reaches the Hopf point A = 0, from two cycles
/// on either side of it (the second reversed, of amplitude A₂ along the same branch): p is even
/// in the signed amplitude, p ≈ p* + c A², fitted to both; the smaller cycle's p where the two
/// amplitudes are too close for the fit.
pub(crate) fn at_vanishing_amplitude(p: [f64; 2], a: [f64; 2]) -> f64 {
    let (a1, a2) = (a[0] * a[0], a[1] * a[1]);
    if (a1 - a2).abs() > 1e-3 * a1.max(a2) {
        let c = (p[1] - p[0]) / (a2 - a1);
        p[0] - c * a1
    } else if a1 <= a2 {
        p[0]
    } else {
        p[1]
    }
}

/// The note of a Hopf point estimated at `parameter`, its cycle data those of the last cycle
/// (at `last`).
fn estimated_hopf(parameter: f64, last: f64) -> String {
    format!(
        "the cycles shrink to the equilibrium near parameter {} (estimated from the last \
         cycles, where the corrector no longer converges; period, amplitudes and multipliers \
         are those of the last cycle, at {}): the branch ends at a Hopf point",
        crate::text::number(parameter),
        crate::text::number(last)
    )
}

/// The LPC test function (the unit tangent's parameter component) of the system assembled at a
/// cycle of `colloc`; NaN where it is singular.
fn coarse_fold_test<F: VectorField + ?Sized>(colloc: &Collocation<F>, system: System) -> f64 {
    match colloc.linearized(system) {
        Ok(e) => {
            let t = e.solution();
            colloc.pool.recycle(e.recycle());
            t[t.len() - 1] / t.component_mul(&colloc.weights()).dot(&t).sqrt()
        }
        Err(_) => f64::NAN,
    }
}

/// A cycle this much smaller than the largest of its branch has shrunk to an equilibrium.
const SHRUNK: f64 = 1e-3;

/// The largest distance of the trivial multiplier from 1 before the branch is ended as
/// unresolved.
const UNRESOLVED: f64 = 1e-3;

impl<'a, F: VectorField + ?Sized> CycleContinuation<'a, F> {
    pub(crate) fn collocation(&self, mesh: Mesh) -> Collocation<'a, F> {
        Collocation::new(self.field, self.parameters.clone(), vec![self.index], mesh)
    }

    /// Continues from a solved first cycle of `colloc`.
    pub(crate) fn continue_from(
        &self,
        mut colloc: Collocation<'a, F>,
        first: Solved,
        options: &CycleOptions,
        observer: &'a mut dyn FnMut(&CyclePoint),
    ) -> Cycles {
        colloc.chord = true;
        let mut stepper = Stepper::new(colloc, *options, observer);
        let steps = Steps {
            initial: options.initial_step,
            min: options.min_step,
            max: options.max_step,
            max_points: options.max_points,
        };
        let last_parameter = |s: &Stepper<F>| s.points.last().map_or(f64::NAN, |p| p.parameter);
        let last_period = |s: &Stepper<F>| s.points.last().map_or(f64::NAN, |p| p.period);
        // A first cycle the mesh does not resolve is reported, and the branch ends there.
        let end = if first.floquet.trivial_error > UNRESOLVED {
            let reason = stepper.invalid(&first).expect("unresolved");
            stepper.report(&first);
            End::Invalid(reason)
        } else {
            driver::run(&mut stepper, first, &steps)
        };
        let end = match end {
            End::Bound => CycleEnd::Bound(stepper.bound.expect("a bound reached is recorded")),
            End::PointLimit => CycleEnd::PointLimit,
            End::Invalid(_) if stepper.stop.is_some() => stepper.stop.clone().expect("set"),
            End::StepTooSmall(reason) | End::Stalled(reason) | End::Invalid(reason) => {
                CycleEnd::Failed {
                    parameter: last_parameter(&stepper),
                    period: last_period(&stepper),
                    reason,
                }
            }
            End::Stopped(_) => stepper.stop.clone().unwrap_or(CycleEnd::PeriodUnbounded {
                parameter: last_parameter(&stepper),
                period: last_period(&stepper),
            }),
        };
        let mut special_points = stepper.special_points;
        special_points.sort_by(|a, b| a.point.arclength.total_cmp(&b.point.arclength));
        Cycles {
            parameter_index: self.index,
            points: stepper.points,
            special_points,
            end,
        }
    }
}

impl<'a, F: VectorField + ?Sized> Stepper<'a, F> {
    pub fn new(
        colloc: Collocation<'a, F>,
        options: CycleOptions,
        observer: &'a mut dyn FnMut(&CyclePoint),
    ) -> Stepper<'a, F> {
        let weights = colloc.weights();
        let root_weights = weights.map(f64::sqrt);
        Stepper {
            colloc,
            options,
            weights,
            root_weights,
            points: Vec::new(),
            special_points: Vec::new(),
            observer,
            bound: None,
            stop: None,
            largest_amplitude: 0.0,
            reversed: false,
            left_range: None,
        }
    }
}

/// The cycle at u with its tangent (the direction that keeps the collocation equations and
/// the phase condition against `reference`, with unit component along `previous`), its
/// multipliers and its test functions. `assembled` is the system at u closed by the phase
/// condition against `reference` and the row W·previous, when the corrector has it.
pub(crate) fn solved<F: VectorField + ?Sized>(
    colloc: &Collocation<F>,
    u: DVector<f64>,
    reference: &DVector<f64>,
    previous: &DVector<f64>,
    arclength: f64,
    assembled: Option<System>,
) -> Result<Solved, String> {
    let weights = colloc.weights();
    let elimination = match assembled {
        Some(system) => colloc.linearized(system)?,
        None => {
            let phase = colloc.phase_row(reference);
            let border = Border {
                targets: vec![phase.dot(reference), 0.0],
                rows: vec![phase, previous.component_mul(&weights)],
            };
            colloc.linearized_at(&u, &border)?
        }
    };
    let tangent = elimination.solution();
    let norm = tangent.dot(&tangent.component_mul(&weights)).sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return Err("no tangent (singular collocation system)".into());
    }
    let tangent = tangent / norm;
    let floquet = floquet_of(&elimination)?;
    let small_det = elimination.small_det;
    colloc.pool.recycle(elimination.recycle());
    let tests = [
        tangent[tangent.len() - 1],
        small_det,
        floquet.period_doubling_test(),
        floquet.neimark_sacker_test(),
    ];
    Ok(Solved {
        u,
        tangent,
        floquet,
        tests,
        arclength,
    })
}

pub(crate) fn floquet_of(elimination: &Elimination) -> Result<Floquet, String> {
    let monodromy = elimination
        .monodromy()
        .ok_or("the monodromy matrix is singular (a multiplier at infinity)")?;
    Floquet::of(&monodromy)
}

/// (∫₀¹ |x|² dt)^½ of the collocation polynomials, by Gauss quadrature at the collocation
/// points (exact for them; AUTO-07p's L2-NORM).
fn l2_norm<F: VectorField + ?Sized>(colloc: &Collocation<F>, u: &DVector<f64>) -> f64 {
    let (n, m) = (colloc.n(), colloc.mesh.ncol);
    let basis = &colloc.basis;
    let mut sum = 0.0;
    for j in 0..colloc.mesh.intervals() {
        let h = colloc.mesh.width(j);
        for k in 0..m {
            let square: f64 = (0..n)
                .map(|c| {
                    (0..=m)
                        .map(|i| basis.value[k][i] * u[(j * m + i) * n + c])
                        .sum::<f64>()
                        .powi(2)
                })
                .sum();
            sum += h * basis.weights[k] * square;
        }
    }
    sum.sqrt()
}

/// The reported cycle at u (one free parameter), with its multipliers.
pub(crate) fn cycle_point<F: VectorField + ?Sized>(
    colloc: &Collocation<F>,
    u: &DVector<f64>,
    floquet: &Floquet,
    arclength: f64,
    period_error: Option<f64>,
) -> CyclePoint {
    let orbit = colloc.orbit(u);
    let (min, max) = colloc.extremes(u);
    let l2_norm = l2_norm(colloc, u);
    let f = floquet;
    CyclePoint {
        parameter: u[colloc.period_index() + 1],
        period: u[colloc.period_index()],
        amplitude: min.iter().zip(&max).map(|(a, b)| 0.5 * (b - a)).collect(),
        min,
        max,
        l2_norm,
        multipliers: f.multipliers.iter().map(|z| (z.re, z.im)).collect(),
        trivial_multiplier_error: f.trivial_error,
        unstable: f.unstable,
        neutral: f.neutral,
        stable: f.unstable == 0 && f.neutral == 0,
        period_error,
        arclength,
        mesh: colloc.mesh.tau.clone(),
        ncol: colloc.mesh.ncol,
        orbit,
    }
}

impl<F: VectorField + ?Sized> Stepper<'_, F> {
    fn period(u: &DVector<f64>) -> f64 {
        u[u.len() - 2]
    }

    /// The corrector's closing rows from `from`: the phase condition against it and the
    /// arclength equation.
    fn arclength_border(&self, from: &Solved, ds: f64) -> Border {
        let phase = self.colloc.phase_row(&from.u);
        let row = from.tangent.component_mul(&self.weights);
        Border {
            targets: vec![phase.dot(&from.u), row.dot(&from.u) + ds],
            rows: vec![phase, row],
        }
    }

    fn correct(&self, from: &Solved, ds: f64, newton: &NewtonOptions) -> Result<Solved, String> {
        let border = self.arclength_border(from, ds);
        let (u, system) =
            self.colloc
                .solve_keeping(&from.u + &from.tangent * ds, &border, newton)?;
        if Stepper::<F>::period(&u) <= 0.0 {
            self.colloc.pool.recycle(system);
            return Err("the period became negative".into());
        }
        let moved = (&u - &from.u).component_mul(&self.root_weights).norm();
        solved(
            &self.colloc,
            u,
            &from.u,
            &from.tangent,
            from.arclength + moved,
            Some(system),
        )
    }

    pub fn point(&self, s: &Solved) -> CyclePoint {
        cycle_point(
            &self.colloc,
            &s.u,
            &s.floquet,
            s.arclength,
            self.period_error(s),
        )
    }

    /// |T − T'| with T' the period on every other interval of the mesh.
    fn period_error(&self, s: &Solved) -> Option<f64> {
        if !self.options.estimate_errors {
            return None;
        }
        let (_, coarse_u) = self.coarse(s)?;
        Some((Stepper::<F>::period(&coarse_u) - Stepper::<F>::period(&s.u)).abs())
    }

    /// The cycle s solved again on every other interval of the mesh (None below three
    /// intervals, or where Newton fails there), on the same normal plane
    /// of the branch (the parameter fixed would be ill-conditioned near a Hopf point or a
    /// fold).
    fn coarse(&self, s: &Solved) -> Option<(Collocation<'_, F>, DVector<f64>)> {
        let (colloc, u, system) = self.coarse_at(s, 0.0)?;
        colloc.pool.recycle(system);
        Some((colloc, u))
    }

    /// [`Stepper::coarse`] on the normal plane `offset` along the tangent of s, with the
    /// system assembled there (its tangent gives the LPC test function, see
    /// [`coarse_fold_test`]).
    fn coarse_at(
        &self,
        s: &Solved,
        offset: f64,
    ) -> Option<(Collocation<'_, F>, DVector<f64>, System)> {
        let mesh = &self.colloc.mesh;
        if mesh.intervals() < 3 {
            return None;
        }
        // Every other mesh point, and the last (an odd NTST keeps its last interval whole).
        let mut tau: Vec<f64> = mesh.tau.iter().step_by(2).copied().collect();
        if !mesh.intervals().is_multiple_of(2) {
            tau.push(1.0);
        }
        let coarse = Mesh {
            tau,
            ncol: mesh.ncol,
        };
        let colloc = self.colloc.on_mesh(coarse.clone());
        let u = self.colloc.moved(&s.u, &coarse);
        let tangent = self.colloc.moved(&s.tangent, &coarse);
        let phase = colloc.phase_row(&u);
        let normal = tangent.component_mul(&colloc.weights());
        let guess = &u + &tangent * (offset / normal.dot(&tangent));
        let border = Border {
            targets: vec![phase.dot(&u), normal.dot(&u) + offset],
            rows: vec![phase, normal],
        };
        let (coarse_u, system) = colloc
            .solve_keeping(guess, &border, &self.options.newton)
            .ok()?;
        Some((colloc, coarse_u, system))
    }

    /// The fold of the coarse mesh near the fold s: the discretization moves a fold along
    /// its branch, and b, defined at the fold, moves with it. The zero of the coarse LPC test
    /// function on the normal planes of s, by two secant steps.
    fn coarse_fold(&self, s: &Solved) -> Option<(Collocation<'_, F>, DVector<f64>)> {
        let h = 1e-6 * (1.0 + s.u.amax());
        let tested = |offset: f64| {
            let (colloc, u, system) = self.coarse_at(s, offset)?;
            let test = coarse_fold_test(&colloc, system);
            Some((colloc, u, test))
        };
        let (_, _, t0) = tested(0.0)?;
        let (_, _, t1) = tested(h)?;
        let mut offset = -t0 * h / (t1 - t0);
        let (mut colloc, mut u, mut t) = tested(offset)?;
        if t.is_finite() && t != t0 {
            offset -= t * offset / (t - t0);
            (colloc, u, t) = tested(offset)?;
        }
        t.is_finite().then_some((colloc, u))
    }

    /// The normal-form coefficient b of the fold of cycles s, and its error estimate (b at the
    /// fold of every other interval against this, and its change with the difference steps
    /// of B doubled where B is a difference, and rounding; when error estimates are on).
    fn fold_coefficient(
        &self,
        s: &Solved,
    ) -> Result<(FoldNormalForm, Result<f64, String>), String> {
        let newton = &self.options.newton;
        let form = fold_normal_form(&self.colloc, &s.u, newton)?;
        let error = if !self.options.estimate_errors {
            Err("error estimates are off".to_string())
        } else if let Some((colloc, u)) = self.coarse_fold(s) {
            fold_normal_form(&colloc, &u, newton)
                .map(|coarse| (coarse.b - form.b).abs() + form.error)
                .map_err(|e| format!("no error estimate: on every other interval, {e}"))
        } else if self.colloc.mesh.intervals() < 3 {
            Err(format!(
                "no error estimate: NTST {} has no coarser mesh to compare with (3 at least)",
                self.colloc.mesh.intervals()
            ))
        } else {
            Err("no error estimate: the cycle does not converge on every other interval".into())
        };
        Ok((form, error))
    }

    /// A located cycle converged as far as rounding allows, on its normal plane: the corrector
    /// from a distant cycle stops at its tolerance, and a fold's normal form (its b is the
    /// ratio of small integrals near a Bautin point) sees that error. The cycle as it was if
    /// Newton does not get further.
    fn polished(&self, s: Solved) -> Solved {
        let phase = self.colloc.phase_row(&s.u);
        let normal = s.tangent.component_mul(&self.weights);
        let border = Border {
            targets: vec![phase.dot(&s.u), normal.dot(&s.u)],
            rows: vec![phase, normal],
        };
        let newton = NewtonOptions {
            tolerance: 1e-14,
            max_iterations: 4,
        };
        match self.colloc.solve_keeping(s.u.clone(), &border, &newton) {
            Ok((u, system)) => {
                solved(&self.colloc, u, &s.u, &s.tangent, s.arclength, Some(system)).unwrap_or(s)
            }
            Err(_) => s,
        }
    }

    /// The cycle after `from` where the parameter equals `bound`.
    fn end_at(&self, from: &Solved, bound: f64) -> Option<Solved> {
        let last = from.u.len() - 1;
        let border = self.colloc.parameter_border(&from.u, bound);
        let slope = from.tangent[last];
        let guess = if slope.abs() > 1e-12 {
            &from.u + &from.tangent * ((bound - from.u[last]) / slope)
        } else {
            from.u.clone()
        };
        let u = self
            .colloc
            .solve(guess, &border, &self.options.newton)
            .ok()?;
        let moved = (&u - &from.u).component_mul(&self.root_weights).norm();
        solved(
            &self.colloc,
            u,
            &from.u,
            &from.tangent,
            from.arclength + moved,
            None,
        )
        .ok()
    }

    /// Locates the zeros of the test functions between a and b and records them.
    fn detect(&mut self, a: &Solved, b: &Solved) {
        let s_b = a.tangent.component_mul(&self.weights).dot(&(&b.u - &a.u));
        let changed = |k: usize| a.tests[k] * b.tests[k] < 0.0;
        let mut found = 0;
        for (k, kind) in DETECTED.into_iter().enumerate() {
            if !changed(k) || (kind == SpecialKind::LPC && changed(1)) {
                continue; // a branch point turns the tangent too: reported as BPC
            }
            let newton = NewtonOptions {
                tolerance: self.options.newton.tolerance,
                max_iterations: 15,
            };
            let tolerance = 1e-12 * (1.0 + b.u.amax());
            let located = roots::illinois((0.0, a.tests[k]), (s_b, b.tests[k]), tolerance, |s| {
                // At a branch point the corrector's system is singular, and Newton does not
                // converge near it: then a point a little beside it, which locates the branch
                // point to that distance (1e-9 to 1e-4 of the step).
                let solved = [0.0, 1e-9, -1e-9, 1e-6, -1e-6, 1e-4, -1e-4]
                    .iter()
                    .find_map(|offset| self.correct(a, s + offset * s_b, &newton).ok())?;
                Some((solved.tests[k], solved))
            });
            // Located on the normal planes of a, whose tangent may be far from the branch's at
            // the zero (a fold turns it by up to a right angle): there a bracket of 1e-12 is a
            // longer stretch of the branch. Again on the located cycle's own normal planes.
            let located = located.map(|located| {
                let h = 1e-6 * s_b.abs();
                let side = |s: f64| self.correct(&located, s, &newton).ok();
                match (side(-h), side(h)) {
                    (Some(m), Some(p)) if m.tests[k] * p.tests[k] < 0.0 => {
                        let (lo, hi) = ((-h, m.tests[k]), (h, p.tests[k]));
                        roots::illinois(lo, hi, tolerance, |s| {
                            let solved = self.correct(&located, s, &newton).ok()?;
                            Some((solved.tests[k], solved))
                        })
                        .unwrap_or(located)
                    }
                    _ => located,
                }
            });
            let (located, unlocated) = match located {
                Some(located) => (self.polished(located), false),
                None => (b.clone(), true),
            };
            let at = located.u[located.u.len() - 1];
            let beyond = 1e-12 * (1.0 + at.abs());
            if at > self.options.max + beyond || at < self.options.min - beyond {
                let bound = if at > self.options.max {
                    self.options.max
                } else {
                    self.options.min
                };
                let along = a
                    .tangent
                    .component_mul(&self.weights)
                    .dot(&(&located.u - &a.u));
                self.left_range = Some((bound, along));
                continue;
            }
            let check = 1e-3;
            let (coefficient, genuine) = match kind {
                SpecialKind::LPC => (None, true), // its normal form below, if not a Hopf point
                // The determinant also changes sign where a pivot block of the condensation
                // (not the system) is singular, passing through infinity: a branch point has a
                // second multiplier at 1.
                SpecialKind::BPC => (None, located.floquet.near_one(check).is_some()),
                SpecialKind::PD => (None, located.floquet.near_minus_one(check).is_some()),
                SpecialKind::NS => match located.floquet.on_circle(check) {
                    Some(theta) => (Some(("theta".to_string(), theta)), true),
                    None => (None, false), // reciprocal real multipliers: a neutral saddle
                },
                _ => (None, true),
            };
            if !genuine && (!unlocated || kind == SpecialKind::BPC) {
                continue;
            }
            // A branch that turns where its cycles have shrunk to nothing has reached a Hopf
            // point (beyond it the same cycles come back, shifted by half a period).
            let n = self.colloc.n();
            if kind == SpecialKind::LPC
                && (self.reversed
                    || amplitude(&located.u, n) < 10.0 * SHRUNK * self.largest_amplitude)
            {
                let last = a.u.len() - 1;
                let (parameter, point, note) = if unlocated {
                    // Near the equilibrium the phase condition degenerates and the corrector
                    // may not converge: the parameter where the amplitude vanishes, estimated.
                    let parameter = at_vanishing_amplitude(
                        [a.u[last], b.u[last]],
                        [amplitude(&a.u, n), amplitude(&b.u, n)],
                    );
                    (
                        parameter,
                        self.point(a),
                        estimated_hopf(parameter, a.u[last]),
                    )
                } else {
                    let note = "the cycles shrink to the equilibrium: the branch ends at a Hopf \
                                point";
                    // A cycle of no amplitude has a second multiplier at 1: neutral, whichever
                    // side of 1 rounding puts it.
                    let mut point = self.point(&located);
                    let (unstable, neutral) =
                        super::curves::counts(super::CycleCurveKind::LPC, &located.floquet);
                    (point.unstable, point.neutral, point.stable) = (unstable, neutral + 1, false);
                    (located.u[last], point, note.to_string())
                };
                let mut point = point;
                point.parameter = parameter;
                self.special_points.push(CycleSpecialPoint {
                    kind: SpecialKind::HB,
                    point,
                    coefficient: None,
                    coefficient_error: None,
                    unfolding: None,
                    note: Some(note),
                });
                self.stop = Some(CycleEnd::HopfPoint { parameter });
                return;
            }
            found += match kind {
                SpecialKind::NS => 2,
                _ => 1,
            };
            let mut notes: Vec<String> = Vec::new();
            if unlocated {
                notes.push(
                    "not located: the corrector did not converge between two cycles where the \
                     test function changes sign; this is the later of the two"
                        .into(),
                );
            }
            let (mut coefficient, mut coefficient_error, mut unfolding) = (coefficient, None, None);
            if kind == SpecialKind::LPC {
                match self.fold_coefficient(&located) {
                    Ok((form, error)) => {
                        let b = form.b;
                        coefficient = Some(("b".into(), b));
                        unfolding = Some(form.beta);
                        let error = match error {
                            Ok(e) => Some(e),
                            Err(why) => {
                                if self.options.estimate_errors {
                                    notes.push(why);
                                }
                                None
                            }
                        };
                        coefficient_error = error;
                        if error.is_some_and(|e| e >= b.abs()) {
                            notes.push(format!(
                                "the normal-form coefficient b = {} is not larger than its error \
                                 {}: the fold may be degenerate (a cusp of cycles), or the mesh \
                                 too coarse",
                                crate::text::number(b),
                                crate::text::number(error.unwrap_or(f64::NAN))
                            ));
                        }
                    }
                    Err(why) => notes.push(format!("no normal-form coefficient: {why}")),
                }
            }
            let point = self.point(&located);
            self.special_points.push(CycleSpecialPoint {
                kind,
                point,
                coefficient,
                coefficient_error,
                unfolding,
                note: (!notes.is_empty()).then(|| notes.join("; ")),
            });
        }
        if self.left_range.is_some() {
            return; // the branch ends at the bound before b: no stability change to explain
        }
        let change = a.floquet.unstable.abs_diff(b.floquet.unstable);
        if change > 0 && (found < change || !(found - change).is_multiple_of(2)) {
            let point = self.point(b);
            let note = format!(
                "the number of unstable multipliers changes from {} to {} between parameter {} \
                 and {}, and no LPC, BPC, PD or NS found there explains it",
                a.floquet.unstable,
                b.floquet.unstable,
                crate::text::number(a.u[a.u.len() - 1]),
                crate::text::number(b.u[b.u.len() - 1]),
            );
            self.special_points.push(CycleSpecialPoint {
                kind: SpecialKind::SC,
                point,
                coefficient: None,
                coefficient_error: None,
                unfolding: None,
                note: Some(note),
            });
        }
    }
}

impl<F: VectorField + ?Sized> Problem for Stepper<'_, F> {
    type Solved = Solved;

    fn position(&self, s: &Solved) -> DVector<f64> {
        s.u.component_mul(&self.root_weights)
    }

    fn tangent(&self, s: &Solved) -> DVector<f64> {
        s.tangent.component_mul(&self.root_weights)
    }

    fn step(&mut self, from: &Solved, ds: f64) -> Result<Solved, String> {
        self.correct(from, ds, &self.options.newton)
    }

    fn outside(&self, s: &Solved) -> bool {
        let mu = s.u[s.u.len() - 1];
        mu >= self.options.max || mu <= self.options.min
    }

    fn at_bound(&mut self, from: &Solved, next: &Solved) -> AtBound<Solved> {
        let last = from.u.len() - 1;
        let bound = if next.u[last] >= self.options.max {
            self.options.max
        } else {
            self.options.min
        };
        if (from.u[last] - bound).abs() <= 1e-12 * (1.0 + bound.abs()) {
            self.bound = Some(bound);
            return AtBound::Here;
        }
        match self.end_at(from, bound) {
            Some(end) => {
                self.bound = Some(bound);
                AtBound::Point(end)
            }
            None => AtBound::Failed(format!(
                "the cycle at the bound {bound} of the parameter did not converge"
            )),
        }
    }

    fn accepted(&mut self, from: &Solved, to: &mut Solved) -> Option<String> {
        let n = self.colloc.n();
        self.largest_amplitude = self.largest_amplitude.max(amplitude(&from.u, n));
        if self.options.detect_special_points {
            self.detect(from, to);
        }
        if self.stop.is_some() {
            return Some("the cycles shrink to an equilibrium".into());
        }
        if let Some((bound, along)) = self.left_range.take() {
            // The branch ends where it first meets the bound, before the excursion: located
            // on the arclength (the parameter held is ill-conditioned beside a fold).
            let last = from.u.len() - 1;
            let newton = self.options.newton;
            let tolerance = 1e-12 * (1.0 + from.u.amax());
            let (lo, hi) = ((0.0, from.u[last] - bound), (along, f64::NAN));
            let end = self.correct(from, along, &newton).ok().and_then(|out| {
                let hi = (hi.0, out.u[last] - bound);
                roots::illinois(lo, hi, tolerance, |s| {
                    let solved = self.correct(from, s, &newton).ok()?;
                    Some((solved.u[last] - bound, solved))
                })
            });
            if let Some(end) = end {
                self.special_points
                    .retain(|p| p.point.arclength <= end.arclength);
                *to = end;
                self.bound = Some(bound);
                self.stop = Some(CycleEnd::Bound(bound));
                return Some(format!(
                    "the branch leaves the range at {} (a step went past it and back)",
                    crate::text::number(bound)
                ));
            }
        }
        let parameter = to.u[to.u.len() - 1];
        let period = Stepper::<F>::period(&to.u);
        if amplitude(&to.u, n) < SHRUNK * self.largest_amplitude {
            self.stop = Some(CycleEnd::HopfPoint { parameter });
            return Some("the cycles shrink to an equilibrium".into());
        }
        // Only a period that grows beyond the limit: a branch may start above it and fall.
        (period > self.options.max_period && period > Stepper::<F>::period(&from.u)).then(|| {
            format!(
                "the period {} exceeds the limit {}",
                crate::text::number(period),
                crate::text::number(self.options.max_period)
            )
        })
    }

    fn ends_before(&mut self, from: &Solved, to: &Solved) -> Option<String> {
        let n = self.colloc.n();
        let mesh = &self.colloc.mesh;
        if mesh.covariance(from.u.as_slice(), to.u.as_slice(), n, n) >= 0.0 {
            return None;
        }
        // The orbits reversed: a step longer than the cycles are large went through the Hopf
        // point where they shrink to the equilibrium, and back along the same cycles. There
        // the parameter turns: located as a fold, reported as HB.
        self.reversed = true;
        if self.options.detect_special_points {
            self.detect(from, to);
        }
        if self.stop.is_none() {
            let last = from.u.len() - 1;
            let parameter = at_vanishing_amplitude(
                [from.u[last], to.u[last]],
                [amplitude(&from.u, n), amplitude(&to.u, n)],
            );
            let mut point = self.point(from);
            point.parameter = parameter;
            self.special_points.push(CycleSpecialPoint {
                kind: SpecialKind::HB,
                point,
                coefficient: None,
                coefficient_error: None,
                unfolding: None,
                note: Some(estimated_hopf(parameter, from.u[last])),
            });
            self.stop = Some(CycleEnd::HopfPoint { parameter });
        }
        Some("the cycles shrink to an equilibrium".into())
    }

    fn invalid(&mut self, s: &Solved) -> Option<String> {
        if s.floquet.trivial_error <= UNRESOLVED {
            return None;
        }
        let reason = format!(
            "the trivial multiplier is {} from 1: the mesh no longer resolves the cycle, or its \
             multipliers span too many orders of magnitude for the product of the intervals' \
             maps (raise NTST; near a homoclinic orbit the period grows without bound)",
            crate::text::number(s.floquet.trivial_error)
        );
        self.stop = Some(CycleEnd::Unresolved {
            parameter: s.u[s.u.len() - 1],
            period: Stepper::<F>::period(&s.u),
            reason: reason.clone(),
        });
        Some(reason)
    }

    fn report(&mut self, s: &Solved) {
        let point = self.point(s);
        (self.observer)(&point);
        self.points.push(point);
    }

    fn before_step(&mut self, current: &mut Solved, steps_taken: usize) {
        let every = self.options.adapt_every;
        if every == 0 || steps_taken == 0 || !steps_taken.is_multiple_of(every) {
            return;
        }
        let n = self.colloc.n();
        let nodes = self.colloc.mesh.nodes() * n;
        let mesh =
            self.colloc
                .mesh
                .redistributed(&self.colloc.basis, &current.u.as_slice()[..nodes], n);
        let u = self.colloc.moved(&current.u, &mesh);
        let tangent = self.colloc.moved(&current.tangent, &mesh);
        let old = std::mem::replace(&mut self.colloc.mesh, mesh);
        // The cycle interpolated onto the new mesh, not solved again there: its residual is
        // the interpolation's error, which the next corrector removes; its tangent, multipliers
        // and test functions are those of the new mesh (test functions of two meshes do not
        // compare).
        let weights = self.colloc.weights();
        let norm = tangent.dot(&tangent.component_mul(&weights)).sqrt();
        let resolved = solved(
            &self.colloc,
            u.clone(),
            &u,
            &(&tangent / norm),
            current.arclength,
            None,
        );
        match resolved {
            Ok(s) => {
                self.weights = weights;
                self.root_weights = self.weights.map(f64::sqrt);
                *current = s;
            }
            Err(_) => self.colloc.mesh = old,
        }
    }
}
