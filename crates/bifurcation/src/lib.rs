//! `bifurcation`: numerical continuation of equilibria and periodic orbits of any smooth
//! vector field, with the stability of every point and special points (folds, branch points,
//! Hopf points; folds, period doublings and tori of cycles) located precisely.
//!
//! The problem ([`VectorField`] and [`EquilibriumContinuation`]), the algorithm's options
//! ([`ContinuationOptions`]) and the result ([`Branch`]) are separate values; a run reports
//! each point to an observer as it is computed, so callers can stream and show progress.

pub mod continuum;
pub mod curves;
mod driver;
pub mod eigen;
pub mod equilibria;
pub mod field;
mod hessenberg_qr;
pub mod newton;
pub mod normal_forms;
pub mod periodic;
pub mod roots;
mod sensitivity;
pub mod stability;
mod step;
pub mod text;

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
    CycleContinuation, CycleEnd, CycleOptions, CyclePoint, CycleSpecialPoint, Cycles, Orbit,
};
pub use stability::{ABSOLUTE_TOLERANCE, Classification, RELATIVE_TOLERANCE, Stability};
