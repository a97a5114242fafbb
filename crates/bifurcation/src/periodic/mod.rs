//! Periodic orbits: continuation of cycles in one parameter, their Floquet multipliers and
//! their bifurcations, for any [`crate::VectorField`].
//!
//! A cycle is a boundary-value problem on t ∈ [0, 1], x' = T f(x, μ), x(0) = x(1), with the
//! integral phase condition ∫⟨x, x̂'⟩ dt = 0 against the previous cycle x̂, solved by
//! orthogonal collocation (AUTO-07p's method: `mesh.rs`, `collocation.rs`) and condensation in
//! O(NTST) (`condensed.rs`). The continuation is pseudo-arclength in the norm
//! ∫|x|² dt + T² + μ², the mesh redistributed every few steps to equidistribute the error.
//!
//! Every cycle carries its Floquet multipliers (`floquet.rs`), from the monodromy matrix that
//! the condensation yields; the trivial multiplier's distance from 1 is reported as a check.
//! Special points are zeros of test functions between consecutive cycles, located on the
//! arclength (labels as in AUTO and MATCONT):
//! - LPC, a fold of cycles: the parameter component of the tangent (a second multiplier at 1),
//!   with the coefficient b of its periodic normal form (`normal_form.rs`);
//! - BPC, a branch point of cycles: the determinant of the bordered Jacobian;
//! - PD, period doubling: Π(1 + μᵢ) over the nontrivial multipliers (one at −1), with branch
//!   switching onto the doubled cycle ([`CycleContinuation::period_doubled`]);
//! - NS, Neimark–Sacker (a torus): Π(μᵢμⱼ − 1) (a pair e^{±iθ} on the unit circle, θ reported).
//!
//! A branch whose period grows beyond [`CycleOptions::max_period`] ends there: the cycles
//! approach a homoclinic orbit (or a very slow one), said so.
//!
//! An LPC or a PD is followed in two parameters by [`CycleContinuation::curve`]: the cycle and
//! its critical direction solved together as one orbit of the doubled field (`doubled.rs`,
//! `curves.rs`), on the same collocation and condensation.

pub(crate) mod collocation;
pub(crate) mod condensed;
mod continuation;
mod curves;
mod doubled;
pub(crate) mod floquet;
pub(crate) mod mesh;
mod normal_form;
mod orbit;
pub mod shooting;
mod sparse;
mod start;

pub use continuation::CycleContinuation;
pub use curves::{
    CycleCurve, CycleCurveEnd, CycleCurveKind, CycleCurvePoint, CycleCurveSpecialPoint,
};
pub use orbit::Orbit;
#[doc(hidden)]
pub use sparse::SolverComparison;

use crate::equilibria::SpecialKind;
use crate::newton::NewtonOptions;
use serde::Serialize;

/// Options of a cycle continuation.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct CycleOptions {
    /// Mesh intervals (AUTO's NTST) and collocation points per interval (NCOL, 2 to 7).
    pub ntst: usize,
    pub ncol: usize,
    /// The first step in arclength (from a Hopf point, also the first cycle's amplitude in
    /// the L² norm); its sign sets the direction in the parameter from an orbit or a cycle.
    pub initial_step: f64,
    pub min_step: f64,
    pub max_step: f64,
    /// The run stops when the parameter leaves [min, max].
    pub min: f64,
    pub max: f64,
    pub max_points: usize,
    pub newton: NewtonOptions,
    pub detect_special_points: bool,
    /// Redistribute the mesh every this many steps (0: keep the first mesh).
    pub adapt_every: usize,
    /// The run ends when the period exceeds this: the cycles approach a homoclinic orbit.
    pub max_period: f64,
    /// Estimate every cycle's period error by solving it again on half the intervals.
    pub estimate_errors: bool,
}

impl Default for CycleOptions {
    fn default() -> CycleOptions {
        CycleOptions {
            ntst: 40,
            ncol: 4,
            initial_step: 0.01,
            min_step: 1e-8,
            max_step: 0.5,
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
            max_points: 200,
            newton: NewtonOptions {
                tolerance: 1e-10,
                max_iterations: 10,
            },
            detect_special_points: true,
            adapt_every: 3,
            max_period: 1e4,
            estimate_errors: true,
        }
    }
}

impl CycleOptions {
    /// Why these options cannot be used, if they cannot.
    pub fn check(&self) -> Result<(), String> {
        crate::ContinuationOptions {
            initial_step: self.initial_step,
            min_step: self.min_step,
            max_step: self.max_step,
            min: self.min,
            max: self.max,
            max_points: self.max_points,
            ..Default::default()
        }
        .check()?;
        if !(2..=7).contains(&self.ncol) {
            return Err(format!(
                "NCOL must be from 2 to 7 collocation points per interval, not {}",
                self.ncol
            ));
        }
        if !(2..=100_000).contains(&self.ntst) {
            return Err(format!(
                "NTST must be from 2 to 100000 mesh intervals, not {}",
                self.ntst
            ));
        }
        if !(self.max_period.is_finite() && self.max_period > 0.0) {
            return Err(format!(
                "the largest period must be positive and finite, not {}",
                self.max_period
            ));
        }
        if !(self.newton.tolerance > 0.0 && self.newton.tolerance.is_finite()) {
            return Err(format!(
                "the Newton tolerance must be positive, not {}",
                self.newton.tolerance
            ));
        }
        Ok(())
    }
}

/// A cycle on a branch.
#[derive(Debug, Clone, Serialize)]
pub struct CyclePoint {
    /// The continuation parameter.
    pub parameter: f64,
    pub period: f64,
    /// Per state, the smallest and largest value on the orbit, and half their difference.
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    pub amplitude: Vec<f64>,
    /// (∫₀¹ |x|² dt)^½ by Gauss quadrature of the collocation polynomials, AUTO's L2-NORM.
    pub l2_norm: f64,
    /// Floquet multipliers as (re, im), by decreasing modulus.
    pub multipliers: Vec<(f64, f64)>,
    /// How far the computed trivial multiplier is from 1 (the discretization's error shows
    /// there first; AUTO warns when it is large).
    pub trivial_multiplier_error: f64,
    /// Nontrivial multipliers outside the unit circle, and on it.
    pub unstable: usize,
    pub neutral: usize,
    /// No multiplier outside or on the unit circle but the trivial one.
    pub stable: bool,
    /// |T − T'| with T' the period of the same cycle on half the intervals: a bound on the
    /// change that doubling the intervals would make (None when not estimated).
    pub period_error: Option<f64>,
    /// Arclength from the first cycle.
    pub arclength: f64,
    /// The mesh τ₀ = 0 < … < τ_NTST = 1 and the orbit at its nodes (NTST·NCOL + 1 states at
    /// times τⱼ + (i/NCOL)(τⱼ₊₁ − τⱼ), in units of the period): enough to continue from.
    pub mesh: Vec<f64>,
    pub ncol: usize,
    pub orbit: Vec<Vec<f64>>,
}

impl CyclePoint {
    /// The node times of the orbit, in [0, 1].
    pub fn times(&self) -> Vec<f64> {
        let mesh = mesh::Mesh {
            tau: self.mesh.clone(),
            ncol: self.ncol,
        };
        (0..mesh.nodes()).map(|g| mesh.time(g)).collect()
    }
}

/// A located bifurcation of cycles.
#[derive(Debug, Clone, Serialize)]
pub struct CycleSpecialPoint {
    /// LPC, BPC, PD, NS, HB (the end of the branch at a Hopf point), or SC (a change of
    /// stability that none of those explains).
    pub kind: SpecialKind,
    pub point: CyclePoint,
    /// A named coefficient: at an LPC the normal-form coefficient b of dξ/dt = b ξ² with
    /// dτ/dt = 1 − ξ on the centre manifold (`normal_form.rs`: b ≠ 0 is a nondegenerate
    /// fold); at an NS the angle θ of the multipliers e^{±iθ}.
    pub coefficient: Option<(String, f64)>,
    /// The coefficient's error estimate: its change on every other mesh interval (and, where
    /// B is a difference of Jacobians, with the difference's step doubled).
    pub coefficient_error: Option<f64>,
    /// At an LPC, β of the unfolding dξ/dt = β (μ − μ₀) + b ξ²: the two cycles are on the side
    /// where (μ − μ₀) β / b < 0, and near the fold μ − μ₀ ≈ −(b/β) ((T − T₀)/T₀)².
    pub unfolding: Option<f64>,
    pub note: Option<String>,
}

/// How a cycle continuation ended.
#[derive(Debug, Clone, Serialize)]
pub enum CycleEnd {
    /// The parameter reached a bound of [min, max].
    Bound(f64),
    PointLimit,
    /// The period grew beyond the limit: the branch approaches a homoclinic orbit.
    PeriodUnbounded {
        parameter: f64,
        period: f64,
    },
    /// The cycles shrank to an equilibrium: the branch ends at a Hopf point (reported HB).
    HopfPoint {
        parameter: f64,
    },
    /// The mesh no longer resolves the cycles (the trivial multiplier is off from 1 by more
    /// than 1e-3): the branch ends before its numbers become wrong.
    Unresolved {
        parameter: f64,
        period: f64,
        reason: String,
    },
    /// The continuation could not go on: where and why.
    Failed {
        parameter: f64,
        period: f64,
        reason: String,
    },
}

/// The result of a cycle continuation.
#[derive(Debug, Clone, Serialize)]
pub struct Cycles {
    pub parameter_index: usize,
    pub points: Vec<CyclePoint>,
    pub special_points: Vec<CycleSpecialPoint>,
    pub end: CycleEnd,
}
