//! Two-parameter curves of folds (LPC) and period doublings (PD) of cycles: the cycle and its
//! critical direction as one periodic solution of the doubled field ([`super::doubled`]),
//! continued by pseudo-arclength in both parameters through the shared driver (AUTO-07p's
//! extended systems, on the same collocation and condensation as the cycles).
//!
//! The unknowns are the nodes of (x, v), the period T, the two parameters and, for an LPC, σ.
//! The equations: collocation of (x, v)' = T (f(x), f_x v + σ f), x(1) = x(0) and v(1) = v(0)
//! (LPC) or v(1) = −v(0) (PD), the phase condition of x against the previous point, for an
//! LPC also ∫⟨v, x̂'⟩ = 0 (v is not the trivial direction x'), the normalization ∫⟨v, v̂⟩ = |v̂|²,
//! and the arclength equation. Every point carries the cycle's own multipliers, computed from
//! the cycle alone: the one that is critical (a second 1, or −1) is an independent check.

use super::collocation::{Border, Collocation};
use super::condensed::System;
use super::continuation::{CycleContinuation, at_vanishing_amplitude, cycle_point, floquet_of};
use super::doubled::Doubled;
use super::floquet::Floquet;
use super::mesh::Mesh;
use super::start::{cycle_vector, period_doubling_eigenfunction};
use super::{CycleOptions, CyclePoint, CycleSpecialPoint};
use crate::continuation::driver::{self, AtBound, End, Problem, Steps};
use crate::equilibria::{SpecialKind, StartError};
use crate::field::VectorField;
use nalgebra::{Complex, DVector};
use serde::Serialize;

/// The bifurcation of cycles a two-parameter curve follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum CycleCurveKind {
    LPC,
    PD,
}

/// A cycle on a two-parameter curve.
#[derive(Debug, Clone, Serialize)]
pub struct CycleCurvePoint {
    /// The second parameter (the cycle's `parameter` is the first).
    pub second: f64,
    /// How far the critical multiplier is from where the curve puts it: the distance from 1
    /// of the nontrivial multiplier nearest 1 (LPC; a double multiplier, so about the square
    /// root of the discretization's error), or from −1 of the one nearest −1 (PD).
    pub critical_multiplier_error: f64,
    /// The cycle; its `unstable` and `neutral` leave out the critical multiplier (counted
    /// neutral), so that they change only at a codimension-two point.
    #[serde(flatten)]
    pub cycle: CyclePoint,
}

/// A point of a curve where something changes that the curve does not locate.
#[derive(Debug, Clone, Serialize)]
pub struct CycleCurveSpecialPoint {
    /// SC: the number of unstable multipliers besides the critical one changes.
    pub kind: SpecialKind,
    pub point: CycleCurvePoint,
    pub note: String,
}

/// How a two-parameter curve of cycles ended.
#[derive(Debug, Clone, Serialize)]
pub enum CycleCurveEnd {
    /// A parameter (0: the first, 1: the second) reached the bound `value`.
    Bound {
        parameter: usize,
        value: f64,
    },
    PointLimit,
    /// The period grew beyond the limit: the curve approaches a homoclinic orbit.
    PeriodUnbounded {
        parameters: [f64; 2],
        period: f64,
    },
    /// The cycles shrank to an equilibrium: the curve ends on a Hopf curve (an LPC curve at
    /// a Bautin point, where the first Lyapunov coefficient vanishes).
    HopfPoint {
        parameters: [f64; 2],
    },
    /// The mesh no longer resolves the cycles (trivial multiplier off by more than 1e-3).
    Unresolved {
        parameters: [f64; 2],
        period: f64,
        reason: String,
    },
    /// The continuation could not go on: where and why.
    Failed {
        parameters: [f64; 2],
        period: f64,
        reason: String,
    },
}

/// A two-parameter curve of LPC or PD.
#[derive(Debug, Clone, Serialize)]
pub struct CycleCurve {
    pub kind: CycleCurveKind,
    /// The first (the cycle branch's) and the second parameter.
    pub parameter_indices: [usize; 2],
    pub points: Vec<CycleCurvePoint>,
    pub special_points: Vec<CycleCurveSpecialPoint>,
    pub end: CycleCurveEnd,
}

fn invalid(message: impl Into<String>) -> StartError {
    StartError::Invalid(message.into())
}

fn failed(message: impl Into<String>) -> StartError {
    StartError::NoCycle(message.into())
}

/// A converged point of the curve with its tangent and the cycle's multipliers.
#[derive(Clone)]
struct OnCurve {
    u: DVector<f64>,
    /// Unit in the norm of the steps.
    tangent: DVector<f64>,
    floquet: Floquet,
    arclength: f64,
}

/// The doubled collocation problem along the curve.
struct CurveStepper<'a, 'b, F: VectorField + ?Sized> {
    kind: CycleCurveKind,
    /// The cycle alone (the first parameter free), for its multipliers and reports.
    base: Collocation<'a, F>,
    doubled: Collocation<'b, Doubled<'a, F>>,
    second: usize,
    second_bounds: (f64, f64),
    options: CycleOptions,
    weights: DVector<f64>,
    root_weights: DVector<f64>,
    points: Vec<CycleCurvePoint>,
    special_points: Vec<CycleCurveSpecialPoint>,
    observer: &'b mut dyn FnMut(&CycleCurvePoint),
    bound: Option<(usize, f64)>,
    stop: Option<CycleCurveEnd>,
    largest_amplitude: f64,
}

/// The distance from 1 (LPC) or −1 (PD) of the nontrivial multiplier nearest it, and which.
fn critical(kind: CycleCurveKind, floquet: &Floquet) -> (usize, f64) {
    let target = match kind {
        CycleCurveKind::LPC => Complex::new(1.0, 0.0),
        CycleCurveKind::PD => Complex::new(-1.0, 0.0),
    };
    (0..floquet.multipliers.len())
        .filter(|&i| i != floquet.trivial)
        .map(|i| (i, (floquet.multipliers[i] - target).norm()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((floquet.trivial, f64::INFINITY))
}

/// Nontrivial multipliers outside the unit circle but the critical one, and on it.
pub(crate) fn counts(kind: CycleCurveKind, floquet: &Floquet) -> (usize, usize) {
    let (skip, _) = critical(kind, floquet);
    let band = Floquet::band_for(floquet.trivial_error);
    let others = || {
        (0..floquet.multipliers.len())
            .filter(move |&i| i != floquet.trivial && i != skip)
            .map(|i| floquet.multipliers[i].norm())
    };
    (
        others().filter(|r| *r > 1.0 + band).count(),
        others().filter(|r| (r - 1.0).abs() <= band).count(),
    )
}

impl<F: VectorField + ?Sized> CurveStepper<'_, '_, F> {
    fn n(&self) -> usize {
        self.base.n()
    }

    fn period_index(&self) -> usize {
        self.doubled.period_index()
    }

    fn parameters(&self, u: &DVector<f64>) -> [f64; 2] {
        let t = self.period_index();
        [u[t + 1], u[t + 2]]
    }

    /// The cycle's own unknowns in u: the x part of every node, T and the first parameter,
    /// and the cycle's problem at the second parameter of u.
    fn cycle(&self, u: &DVector<f64>) -> (Collocation<'_, F>, DVector<f64>) {
        let n = self.n();
        let mut base = self.base.on_mesh(self.doubled.mesh.clone());
        base.parameters[self.second] = self.parameters(u)[1];
        let nodes = self.doubled.mesh.nodes();
        let mut x = Vec::with_capacity(nodes * n + 2);
        for g in 0..nodes {
            x.extend_from_slice(&u.as_slice()[g * 2 * n..g * 2 * n + n]);
        }
        x.push(u[self.period_index()]);
        x.push(u[self.period_index() + 1]);
        (base, DVector::from_vec(x))
    }

    fn floquet(&self, u: &DVector<f64>) -> Result<Floquet, String> {
        let (base, x) = self.cycle(u);
        let border = base.parameter_border(&x, x[x.len() - 1]);
        let elimination = base.linearized_at(&x, &border)?;
        let floquet = floquet_of(&elimination);
        base.pool.recycle(elimination.recycle());
        floquet
    }

    /// The closing rows against the previous point `reference`, the last one given.
    fn border(&self, reference: &DVector<f64>, last: DVector<f64>, target: f64) -> Border {
        let n = self.n();
        let colloc = &self.doubled;
        let phase = colloc.phase_row_of(reference, 0..n, 0);
        let mut normal = DVector::zeros(colloc.unknowns());
        let w = colloc.mesh.node_weights();
        for (g, wg) in w.iter().enumerate() {
            for c in n..2 * n {
                normal[g * 2 * n + c] = wg * reference[g * 2 * n + c];
            }
        }
        let mut rows = vec![phase.clone()];
        let mut targets = vec![phase.dot(reference)];
        if self.kind == CycleCurveKind::LPC {
            rows.push(colloc.phase_row_of(reference, 0..n, n));
            targets.push(0.0);
        }
        targets.push(normal.dot(reference));
        rows.push(normal);
        rows.push(last);
        targets.push(target);
        Border { rows, targets }
    }

    /// The point at u with its tangent (unit component along `previous`) and multipliers;
    /// `assembled` is the system at u whose last border row is W·previous.
    fn on_curve(
        &self,
        u: DVector<f64>,
        assembled: Option<System>,
        previous: &DVector<f64>,
        arclength: f64,
    ) -> Result<OnCurve, String> {
        let elimination = match assembled {
            Some(system) => self.doubled.linearized(system)?,
            None => {
                let border = self.border(&u, previous.component_mul(&self.weights), 0.0);
                self.doubled.linearized_at(&u, &border)?
            }
        };
        let tangent = elimination.solution();
        self.doubled.pool.recycle(elimination.recycle());
        let norm = tangent.dot(&tangent.component_mul(&self.weights)).sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return Err("no tangent (singular extended system)".into());
        }
        let floquet = self.floquet(&u)?;
        Ok(OnCurve {
            u,
            tangent: tangent / norm,
            floquet,
            arclength,
        })
    }

    /// The point near `guess` where the last border row `last`·u equals `target`, the others
    /// against the point `from` (its tangent `previous`, at `arclength`).
    fn solve(
        &self,
        (from, previous, arclength): (&DVector<f64>, &DVector<f64>, f64),
        guess: DVector<f64>,
        last: DVector<f64>,
        target: f64,
    ) -> Result<OnCurve, String> {
        let border = self.border(from, last, target);
        let (u, system) = self
            .doubled
            .solve_keeping(guess, &border, &self.options.newton)?;
        if u[self.period_index()] <= 0.0 {
            self.doubled.pool.recycle(system);
            return Err("the period became negative".into());
        }
        let moved = (&u - from).component_mul(&self.root_weights).norm();
        self.on_curve(u, Some(system), previous, arclength + moved)
    }

    fn point(&self, s: &OnCurve) -> CycleCurvePoint {
        let (base, x) = self.cycle(&s.u);
        let mut cycle = cycle_point(&base, &x, &s.floquet, s.arclength, None);
        let (unstable, neutral) = counts(self.kind, &s.floquet);
        cycle.unstable = unstable;
        cycle.neutral = neutral + 1;
        cycle.stable = false;
        CycleCurvePoint {
            second: self.parameters(&s.u)[1],
            critical_multiplier_error: critical(self.kind, &s.floquet).1,
            cycle,
        }
    }

    fn amplitude(&self, u: &DVector<f64>) -> f64 {
        let n = self.n();
        let nodes = self.doubled.mesh.nodes();
        (0..n)
            .map(|c| {
                let values = (0..nodes).map(|g| u[g * 2 * n + c]);
                let hi = values.clone().fold(f64::NEG_INFINITY, f64::max);
                let lo = values.fold(f64::INFINITY, f64::min);
                0.5 * (hi - lo)
            })
            .fold(0.0, f64::max)
    }

    /// The bounds (which parameter, value) that `s` is beyond.
    fn beyond(&self, s: &OnCurve) -> Vec<(usize, f64)> {
        let [a, b] = self.parameters(&s.u);
        let (o, (lo, hi)) = (&self.options, self.second_bounds);
        let mut crossed = Vec::new();
        if a >= o.max {
            crossed.push((0, o.max));
        } else if a <= o.min {
            crossed.push((0, o.min));
        }
        if b >= hi {
            crossed.push((1, hi));
        } else if b <= lo {
            crossed.push((1, lo));
        }
        crossed
    }

    /// Whether `s` is within the bounds of both parameters, to rounding.
    fn within(&self, s: &OnCurve) -> bool {
        let [a, b] = self.parameters(&s.u);
        let (o, (lo, hi)) = (&self.options, self.second_bounds);
        let inside = |x: f64, lo: f64, hi: f64| {
            let slack = 1e-12 * (1.0 + x.abs());
            x >= lo - slack && x <= hi + slack
        };
        inside(a, o.min, o.max) && inside(b, lo, hi)
    }
}

/// A cycle this much smaller than the largest of the curve has shrunk to an equilibrium.
const SHRUNK: f64 = 1e-3;

/// The largest distance of the trivial multiplier from 1 before the curve is ended as
/// unresolved.
const UNRESOLVED: f64 = 1e-3;

impl<F: VectorField + ?Sized> Problem for CurveStepper<'_, '_, F> {
    type Solved = OnCurve;

    fn position(&self, s: &OnCurve) -> DVector<f64> {
        s.u.component_mul(&self.root_weights)
    }

    fn tangent(&self, s: &OnCurve) -> DVector<f64> {
        s.tangent.component_mul(&self.root_weights)
    }

    fn step(&mut self, from: &OnCurve, ds: f64) -> Result<OnCurve, String> {
        let row = from.tangent.component_mul(&self.weights);
        let target = row.dot(&from.u) + ds;
        let at = (&from.u, &from.tangent, from.arclength);
        self.solve(at, &from.u + &from.tangent * ds, row, target)
    }

    fn outside(&self, s: &OnCurve) -> bool {
        !self.beyond(s).is_empty()
    }

    fn at_bound(&mut self, from: &OnCurve, next: &OnCurve) -> AtBound<OnCurve> {
        // The bounds crossed, the first along the step first (a step may cross both
        // parameters' bounds: the curve leaves the box where it meets the first).
        let first = self.period_index() + 1;
        let share = |&(which, value): &(usize, f64)| {
            let (a, b) = (from.u[first + which], next.u[first + which]);
            (value - a) / (b - a)
        };
        let mut crossed = self.beyond(next);
        crossed.sort_by(|p, q| share(p).total_cmp(&share(q)));
        let mut failure = "no bound crossed".to_string();
        for (which, value) in crossed {
            let index = first + which;
            if (from.u[index] - value).abs() <= 1e-12 * (1.0 + value.abs()) {
                self.bound = Some((which, value));
                return AtBound::Here; // a start on the bound, stepping out
            }
            let slope = from.tangent[index];
            let guess = if slope.abs() > 1e-12 {
                &from.u + &from.tangent * ((value - from.u[index]) / slope)
            } else {
                from.u.clone()
            };
            let mut row = DVector::zeros(guess.len());
            row[index] = 1.0;
            match self.solve((&from.u, &from.tangent, from.arclength), guess, row, value) {
                Ok(end) if self.within(&end) => {
                    self.bound = Some((which, value));
                    return AtBound::Point(end);
                }
                Ok(_) => failure = format!("the point on the bound {value} is beyond the other"),
                Err(reason) => {
                    failure = format!("the point on the bound {value} did not converge: {reason}")
                }
            }
        }
        AtBound::Failed(failure)
    }

    fn accepted(&mut self, from: &OnCurve, to: &mut OnCurve) -> Option<String> {
        self.largest_amplitude = self.largest_amplitude.max(self.amplitude(&from.u));
        let parameters = self.parameters(&to.u);
        if self.amplitude(&to.u) < SHRUNK * self.largest_amplitude {
            self.stop = Some(CycleCurveEnd::HopfPoint { parameters });
            return Some("the cycles shrink to an equilibrium".into());
        }
        let (before, after) = (
            counts(self.kind, &from.floquet).0,
            counts(self.kind, &to.floquet).0,
        );
        if before != after {
            let [a, b] = self.parameters(&from.u);
            let at = |x: f64, y: f64| {
                format!("({}, {})", crate::text::number(x), crate::text::number(y))
            };
            let note = format!(
                "the number of unstable multipliers besides the critical one changes from \
                 {before} to {after} between {} and {}: a codimension-two point (a strong \
                 resonance, a fold-flip, or a meeting with a torus bifurcation) lies between \
                 them; it is not located",
                at(a, b),
                at(parameters[0], parameters[1]),
            );
            let point = self.point(to);
            self.special_points.push(CycleCurveSpecialPoint {
                kind: SpecialKind::SC,
                point,
                note,
            });
        }
        let period = to.u[self.period_index()];
        let growing = period > from.u[self.period_index()];
        (period > self.options.max_period && growing).then(|| {
            self.stop = Some(CycleCurveEnd::PeriodUnbounded { parameters, period });
            format!(
                "the period {} exceeds the limit {}",
                crate::text::number(period),
                crate::text::number(self.options.max_period)
            )
        })
    }

    fn ends_before(&mut self, from: &OnCurve, to: &OnCurve) -> Option<String> {
        let n = self.n();
        let mesh = &self.doubled.mesh;
        if mesh.covariance(from.u.as_slice(), to.u.as_slice(), n, 2 * n) >= 0.0 {
            return None;
        }
        // The orbits reversed: the cycles shrank to the equilibrium between the two points.
        let amplitudes = [self.amplitude(&from.u), self.amplitude(&to.u)];
        let (a, b) = (self.parameters(&from.u), self.parameters(&to.u));
        let parameters = [0, 1].map(|i| at_vanishing_amplitude([a[i], b[i]], amplitudes));
        self.stop = Some(CycleCurveEnd::HopfPoint { parameters });
        Some("the cycles shrink to an equilibrium".into())
    }

    fn invalid(&mut self, s: &OnCurve) -> Option<String> {
        if s.floquet.trivial_error <= UNRESOLVED {
            return None;
        }
        let reason = format!(
            "the trivial multiplier is {} from 1: the mesh no longer resolves the cycle (raise \
             NTST)",
            crate::text::number(s.floquet.trivial_error)
        );
        self.stop = Some(CycleCurveEnd::Unresolved {
            parameters: self.parameters(&s.u),
            period: s.u[self.period_index()],
            reason: reason.clone(),
        });
        Some(reason)
    }

    fn report(&mut self, s: &OnCurve) {
        let point = self.point(s);
        (self.observer)(&point);
        self.points.push(point);
    }

    fn before_step(&mut self, current: &mut OnCurve, steps_taken: usize) {
        let every = self.options.adapt_every;
        if every == 0 || steps_taken == 0 || !steps_taken.is_multiple_of(every) {
            return;
        }
        let nodes = self.period_index();
        let colloc = &self.doubled;
        let mesh =
            colloc
                .mesh
                .redistributed(&colloc.basis, &current.u.as_slice()[..nodes], colloc.n());
        let u = colloc.moved(&current.u, &mesh);
        let tangent = colloc.moved(&current.tangent, &mesh);
        let old = std::mem::replace(&mut self.doubled.mesh, mesh);
        let old_weights = std::mem::replace(&mut self.weights, self.doubled.weights());
        let norm = tangent.dot(&tangent.component_mul(&self.weights)).sqrt();
        let tangent = tangent / norm;
        // The same point re-solved on the new mesh, on the normal plane of the curve.
        let row = tangent.component_mul(&self.weights);
        let target = row.dot(&u);
        self.root_weights = self.weights.map(f64::sqrt);
        match self.solve((&u.clone(), &tangent, current.arclength), u, row, target) {
            Ok(mut s) => {
                s.arclength = current.arclength;
                *current = s;
            }
            Err(_) => {
                self.doubled.mesh = old;
                self.weights = old_weights;
                self.root_weights = self.weights.map(f64::sqrt);
            }
        }
    }
}

/// The critical direction of the cycle u at a fold (v, σ) or a period doubling (v, 0), v at
/// the nodes with ∫|v|² = 1.
pub(crate) fn critical_direction<F: VectorField + ?Sized>(
    kind: CycleCurveKind,
    base: &Collocation<F>,
    u: &DVector<f64>,
) -> Result<(DVector<f64>, f64), StartError> {
    let t = base.period_index();
    let (v, s) = match kind {
        CycleCurveKind::LPC => {
            // One step of inverse iteration: (v, S) = −J⁻¹ ∂F/∂μ, the parameter held, is the
            // null vector of the (x, T) Jacobian to the distance from the fold; exactly on
            // it, the branch's own tangent with unit period component.
            let border = base.parameter_border(u, u[t + 1]);
            let direction = base.linearized_at(u, &border).or_else(|_| {
                let mut row = DVector::zeros(u.len());
                row[t] = 1.0;
                let phase = base.phase_row(u);
                let border = Border {
                    targets: vec![phase.dot(u), 1.0],
                    rows: vec![phase, row],
                };
                base.linearized_at(u, &border)
            });
            let mut elimination = direction.map_err(failed)?;
            let mut d = elimination.solution();
            // A second step of inverse iteration, by the same factors: the direction's error
            // off the null vector shrinks by the distance from the fold again (a fold located
            // to 1e-12 of the step leaves more than that in σ where σ is small).
            if elimination.scalars() == 2 {
                let again = base.mass_times(&d);
                if elimination.resolve(&again).is_ok() {
                    let e = elimination.solution();
                    let scale = e.rows(0, t).amax();
                    if scale.is_finite() && scale > 0.0 {
                        d = e / scale;
                    }
                }
            }
            base.pool.recycle(elimination.recycle());
            (d.rows(0, t).clone_owned(), d[t])
        }
        CycleCurveKind::PD => (period_doubling_eigenfunction(base, u)?, 0.0),
    };
    let n = base.n();
    let w = base.mesh.node_weights();
    let norm = (0..t).map(|i| w[i / n] * v[i] * v[i]).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(failed("the critical direction of the cycle vanishes"));
    }
    Ok((v / norm, s / norm / u[t]))
}

impl<'a, F: VectorField + ?Sized> CycleContinuation<'a, F> {
    /// Follows the fold (LPC) or period doubling (PD) `start`, found on a cycle branch in the
    /// first parameter, in that parameter and `second`, within [min, max] of `options` for
    /// the first and `second_bounds` for the second; the first step goes along the sign of
    /// `options.initial_step` in the second parameter.
    pub fn curve(
        &self,
        start: &CycleSpecialPoint,
        second: usize,
        second_bounds: (f64, f64),
        options: &CycleOptions,
        observer: &mut dyn FnMut(&CycleCurvePoint),
    ) -> Result<CycleCurve, StartError> {
        self.checked(options)?;
        let kind = match start.kind {
            SpecialKind::LPC => CycleCurveKind::LPC,
            SpecialKind::PD => CycleCurveKind::PD,
            other => {
                return Err(invalid(format!(
                    "a two-parameter curve of cycles starts at an LPC or a PD, not {other}"
                )));
            }
        };
        let names = self.field.parameter_names();
        if second >= self.parameters.len() || second == self.index {
            return Err(invalid(format!(
                "the second parameter must be another of the {} parameters, not index {second}",
                self.parameters.len()
            )));
        }
        let here = self.parameters[second];
        let (lo, hi) = second_bounds;
        if !(lo < hi && lo <= here && here <= hi) {
            return Err(invalid(format!(
                "the range of {} must hold its value {} and have min < max, not [{}, {}]",
                names[second],
                crate::text::number(here),
                crate::text::number(lo),
                crate::text::number(hi)
            )));
        }
        let cycle = &start.point;
        let n = self.field.dim();
        let mut parameters = self.parameters.clone();
        parameters[self.index] = cycle.parameter;
        let mesh = Mesh {
            tau: cycle.mesh.clone(),
            ncol: cycle.ncol,
        };
        let base = Collocation::new(self.field, parameters.clone(), vec![self.index], mesh);
        let u = cycle_vector(cycle);
        if u.len() != base.unknowns() {
            return Err(invalid(
                "the cycle's orbit does not match its mesh or the field's states",
            ));
        }
        let (v, sigma) = critical_direction(kind, &base, &u)?;
        let field = Doubled { inner: self.field };
        let np = parameters.len();
        parameters.push(sigma);
        let free = match kind {
            CycleCurveKind::LPC => vec![self.index, second, np],
            CycleCurveKind::PD => vec![self.index, second],
        };
        let mut doubled = Collocation::new(&field, parameters, free, base.mesh.clone());
        if kind == CycleCurveKind::PD {
            doubled.end_signs[n..].fill(1.0);
        }
        let t = base.period_index();
        let mut guess = Vec::with_capacity(doubled.unknowns());
        for g in 0..base.mesh.nodes() {
            guess.extend_from_slice(&u.as_slice()[g * n..(g + 1) * n]);
            guess.extend_from_slice(&v.as_slice()[g * n..(g + 1) * n]);
        }
        guess.extend_from_slice(&[u[t], u[t + 1], here]);
        if kind == CycleCurveKind::LPC {
            guess.push(sigma);
        }
        let guess = DVector::from_vec(guess);
        let weights = doubled.weights();
        let mut stepper = CurveStepper {
            kind,
            base,
            second,
            second_bounds,
            options: *options,
            root_weights: weights.map(f64::sqrt),
            weights,
            points: Vec::new(),
            special_points: Vec::new(),
            observer,
            bound: None,
            stop: None,
            largest_amplitude: 0.0,
            doubled,
        };
        // The first point at the given second parameter, its tangent along the first step.
        let sign = options.initial_step.signum();
        let mut along = DVector::zeros(guess.len());
        along[stepper.period_index() + 2] = sign;
        let mut first = stepper
            .solve(
                (&guess.clone(), &along, 0.0),
                guess,
                along.clone(),
                sign * here,
            )
            .map_err(|m| {
                failed(format!(
                    "the {kind:?} does not converge as a point of the two-parameter curve: {m}"
                ))
            })?;
        first.arclength = 0.0;
        let steps = Steps {
            initial: options.initial_step,
            min: options.min_step,
            max: options.max_step,
            max_points: options.max_points,
        };
        let last = |s: &CurveStepper<F>| {
            s.points.last().map_or(([f64::NAN; 2], f64::NAN), |p| {
                ([p.cycle.parameter, p.second], p.cycle.period)
            })
        };
        let end = if first.floquet.trivial_error > UNRESOLVED {
            let reason = stepper.invalid(&first).expect("unresolved");
            stepper.report(&first);
            End::Invalid(reason)
        } else {
            driver::run(&mut stepper, first, &steps)
        };
        let end = match end {
            End::Bound => {
                let (parameter, value) = stepper.bound.expect("a bound reached is recorded");
                CycleCurveEnd::Bound { parameter, value }
            }
            End::PointLimit => CycleCurveEnd::PointLimit,
            End::Invalid(_) | End::Stopped(_) if stepper.stop.is_some() => {
                stepper.stop.clone().expect("set")
            }
            End::StepTooSmall(reason)
            | End::Stalled(reason)
            | End::Invalid(reason)
            | End::Stopped(reason) => {
                let (parameters, period) = last(&stepper);
                CycleCurveEnd::Failed {
                    parameters,
                    period,
                    reason,
                }
            }
        };
        Ok(CycleCurve {
            kind,
            parameter_indices: [self.index, second],
            points: stepper.points,
            special_points: stepper.special_points,
            end,
        })
    }
}
