//! `bifurcation`: numerical continuation of equilibria of any smooth vector field, with the
//! stability of every point and special points (folds, branch points, Hopf points) located
//! precisely, with their normal-form coefficients.
//!
//! The problem ([`VectorField`] and [`EquilibriumContinuation`]), the algorithm's options
//! ([`ContinuationOptions`]) and the result ([`Branch`]) are separate values; a run reports
//! each point to an observer as it is computed, so callers can stream and show progress.

pub mod continuum;
pub mod curves;
pub mod eigen;
pub mod equilibria;
pub mod field;
mod hessenberg_qr;
pub mod newton;
pub mod normal_forms;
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
pub use stability::{ABSOLUTE_TOLERANCE, Classification, RELATIVE_TOLERANCE, Stability};
