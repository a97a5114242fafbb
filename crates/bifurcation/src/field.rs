//! The problem: a smooth vector field ẋ = f(x, p) with its derivatives.

use nalgebra::{DMatrix, DVector};
use std::fmt;

/// Why a vector field could not be evaluated at a point.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldError(pub String);

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for FieldError {}

/// A smooth vector field ẋ = f(x, p) in `dim()` states and `parameter_names().len()`
/// parameters, with exact first derivatives. Second derivatives default to central
/// differences of the Jacobian; override them where they are known.
pub trait VectorField {
    /// Number of states.
    fn dim(&self) -> usize;

    /// Names of the states, for reports.
    fn state_names(&self) -> Vec<String> {
        (0..self.dim()).map(|i| format!("x{i}")).collect()
    }

    /// Names of the parameters, in order.
    fn parameter_names(&self) -> Vec<String>;

    /// f(x, p) into `out`.
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError>;

    /// ∂f/∂x (dim × dim) into `jx`, and f into `out`.
    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
    ) -> Result<(), FieldError>;

    /// ∂f/∂p (dim × number of parameters) into `jp`.
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError>;

    /// f, ∂f/∂x and ∂f/∂p together; override when computing them at once is cheaper.
    fn jacobians(
        &self,
        x: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        self.jacobian(x, p, out, jx)?;
        self.parameter_jacobian(x, p, jp)
    }

    /// The second derivative B(u, v) = Σ ∂²f/∂xⱼ∂xₖ uⱼ vₖ; by default a central difference of
    /// the Jacobian along u applied to v (error O(h²) with h scaled to x).
    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        let n = self.dim();
        let norm = u.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm == 0.0 {
            return Ok(DVector::zeros(n));
        }
        let scale = 1.0 + x.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        let h = 1e-4 * scale / norm;
        let mut jp = DMatrix::zeros(n, n);
        let mut jm = DMatrix::zeros(n, n);
        let mut out = vec![0.0; n];
        let xp: Vec<f64> = x.iter().zip(u).map(|(a, b)| a + h * b).collect();
        let xm: Vec<f64> = x.iter().zip(u).map(|(a, b)| a - h * b).collect();
        self.jacobian(&xp, p, &mut out, &mut jp)?;
        self.jacobian(&xm, p, &mut out, &mut jm)?;
        Ok((jp - jm) * DVector::from_column_slice(v) / (2.0 * h))
    }

    /// The third derivative C(u, v, w) = Σ ∂³f/∂xⱼ∂xₖ∂xₗ uⱼ vₖ wₗ; by default a central
    /// difference of [`VectorField::hessian_product`] along u.
    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        let norm = u.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm == 0.0 {
            return Ok(DVector::zeros(self.dim()));
        }
        let scale = 1.0 + x.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        let h = 1e-3 * scale / norm;
        let xp: Vec<f64> = x.iter().zip(u).map(|(a, b)| a + h * b).collect();
        let xm: Vec<f64> = x.iter().zip(u).map(|(a, b)| a - h * b).collect();
        let bp = self.hessian_product(&xp, p, v, w)?;
        let bm = self.hessian_product(&xm, p, v, w)?;
        Ok((bp - bm) / (2.0 * h))
    }
}
