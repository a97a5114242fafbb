//! Eigenvalues of Jacobians, how far rounding can move them, and the stability they decide.

pub mod eigen;
mod hessenberg_qr;
mod routh_hurwitz;
mod sensitivity;
pub mod stability;
