//! `bifurcation`: numerical continuation of equilibria and periodic orbits of any smooth
//! vector field, with the stability of every point and special points (folds, branch points,
//! Hopf points; folds, period doublings and tori of cycles) located precisely, and followed in
//! two parameters (fold, branch-point and Hopf curves; fold and period-doubling curves of
//! cycles).
//!
//! The problem ([`VectorField`] and [`EquilibriumContinuation`]), the algorithm's options
//! ([`ContinuationOptions`]) and the result ([`Branch`]) are separate values; a run reports
//! each point to an observer as it is computed, so callers can stream and show progress.

//! The folders are the concerns: `continuation/` (the driver every continuation shares),
//! `equilibria/` (branches of equilibria, their special points and normal forms), `curves.rs`
//! (two-parameter curves of folds, branch points and Hopf points), `periodic/` (cycles),
//! `spectrum/` (eigenvalues and stability), `field.rs` (the problem).

mod continuation;
pub mod curves;
pub mod equilibria;
pub mod field;
pub mod periodic;
mod spectrum;
pub mod text;

pub use continuation::{newton, roots};
pub use equilibria::{continuum, normal_forms};
pub use spectrum::{eigen, stability};

pub use curves::{
    Curve, CurveContinuation, CurveEnd, CurveKind, CurveOptions, CurvePoint, CurveSpecialPoint,
};
pub use eigen::{EigenError, Spectrum, eigenvalues};
pub use equilibria::{
    Branch, ContinuationOptions, EquilibriumContinuation, Point, SpecialKind, SpecialPoint,
    StartError, Termination,
};
pub use field::{FieldError, VectorField};
pub use newton::{NewtonFailure, NewtonOptions};
pub use normal_forms::Estimate;
pub use periodic::{
    CycleContinuation, CycleCurve, CycleCurveEnd, CycleCurveKind, CycleCurvePoint,
    CycleCurveSpecialPoint, CycleEnd, CycleOptions, CyclePoint, CycleSpecialPoint, Cycles, Orbit,
};
pub use stability::{ABSOLUTE_TOLERANCE, Classification, RELATIVE_TOLERANCE, Stability};
