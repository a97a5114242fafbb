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
/// parameters, with exact first derivatives. Second and third derivatives default to central
/// differences of the Jacobian; override them where they are known (and say so with
/// [`VectorField::exact_higher_derivatives`]).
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

    /// Whether [`VectorField::hessian_product`], [`VectorField::third_derivative`] and
    /// [`VectorField::jacobians_along`] are exact: fields that override them with exact forms
    /// say so, and the error estimates of their normal-form coefficients are then those of
    /// rounding alone.
    fn exact_higher_derivatives(&self) -> bool {
        false
    }

    /// The derivatives of the Jacobians along the state direction u, D(∂f/∂x)\[u\] (dim × dim)
    /// and D(∂f/∂p)\[u\] (dim × parameters): the bordered systems of bifurcation curves
    /// differentiate their test functions with them. By default a central difference of the
    /// Jacobians along u ([`jacobians_along_by_differences`], error O(h²)).
    fn jacobians_along(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
    ) -> Result<(DMatrix<f64>, DMatrix<f64>), FieldError> {
        jacobians_along_by_differences(self, x, p, u)
    }

    /// The second derivative B(u, v) = Σ ∂²f/∂xⱼ∂xₖ uⱼ vₖ; by default a central difference of
    /// the Jacobian along u applied to v ([`hessian_by_differences`], error O(h²)).
    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        hessian_by_differences(self, x, p, u, v, 1.0)
    }

    /// The third derivative C(u, v, w) = Σ ∂³f/∂xⱼ∂xₖ∂xₗ uⱼ vₖ wₗ; by default a central
    /// difference of [`VectorField::hessian_product`] along u ([`third_by_differences`]).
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
        let h = THIRD_STEP * step_scale(x) / norm;
        let (xp, xm) = shifted(x, u, h);
        let bp = self.hessian_product(&xp, p, v, w)?;
        let bm = self.hessian_product(&xm, p, v, w)?;
        Ok((bp - bm) / (2.0 * h))
    }
}

/// ∂f/∂x through [`VectorField::jacobians`]: for fields that compute both Jacobians at once.
pub(crate) fn jacobian_through_jacobians<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    out: &mut [f64],
    jx: &mut DMatrix<f64>,
) -> Result<(), FieldError> {
    let mut jp = DMatrix::zeros(field.dim(), p.len());
    field.jacobians(x, p, out, jx, &mut jp)
}

/// ∂f/∂p through [`VectorField::jacobians`].
pub(crate) fn parameter_jacobian_through_jacobians<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    jp: &mut DMatrix<f64>,
) -> Result<(), FieldError> {
    let n = field.dim();
    let mut out = vec![0.0; n];
    let mut jx = DMatrix::zeros(n, n);
    field.jacobians(x, p, &mut out, &mut jx, jp)
}

/// The relative step of the Jacobian difference behind B, and of the difference of B behind C.
pub(crate) const HESSIAN_STEP: f64 = 1e-4;
pub(crate) const THIRD_STEP: f64 = 1e-3;

fn step_scale(x: &[f64]) -> f64 {
    1.0 + x.iter().fold(0.0f64, |m, a| m.max(a.abs()))
}

fn shifted(x: &[f64], u: &[f64], h: f64) -> (Vec<f64>, Vec<f64>) {
    (
        x.iter().zip(u).map(|(a, b)| a + h * b).collect(),
        x.iter().zip(u).map(|(a, b)| a - h * b).collect(),
    )
}

/// B(u, v) by a central difference of the exact Jacobian along u, with the default step times
/// `factor` (two steps give an estimate of the difference's error).
pub fn hessian_by_differences<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    u: &[f64],
    v: &[f64],
    factor: f64,
) -> Result<DVector<f64>, FieldError> {
    let n = field.dim();
    let norm = u.iter().map(|a| a * a).sum::<f64>().sqrt();
    if norm == 0.0 {
        return Ok(DVector::zeros(n));
    }
    let h = factor * HESSIAN_STEP * step_scale(x) / norm;
    let mut jp = DMatrix::zeros(n, n);
    let mut jm = DMatrix::zeros(n, n);
    let mut out = vec![0.0; n];
    let (xp, xm) = shifted(x, u, h);
    field.jacobian(&xp, p, &mut out, &mut jp)?;
    field.jacobian(&xm, p, &mut out, &mut jm)?;
    Ok((jp - jm) * DVector::from_column_slice(v) / (2.0 * h))
}

/// D(∂f/∂x)\[u\] and D(∂f/∂p)\[u\] by central differences of the exact Jacobians along u.
pub fn jacobians_along_by_differences<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    u: &[f64],
) -> Result<(DMatrix<f64>, DMatrix<f64>), FieldError> {
    let n = field.dim();
    let mut out = vec![0.0; n];
    let (mut jx_plus, mut jx_minus) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    let (mut jp_plus, mut jp_minus) = (DMatrix::zeros(n, p.len()), DMatrix::zeros(n, p.len()));
    let norm = u.iter().map(|a| a * a).sum::<f64>().sqrt();
    if norm == 0.0 {
        return Ok((jx_plus, jp_plus));
    }
    let h = HESSIAN_STEP * step_scale(x) / norm;
    let (xp, xm) = shifted(x, u, h);
    field.jacobians(&xp, p, &mut out, &mut jx_plus, &mut jp_plus)?;
    field.jacobians(&xm, p, &mut out, &mut jx_minus, &mut jp_minus)?;
    Ok((
        (jx_plus - jx_minus) / (2.0 * h),
        (jp_plus - jp_minus) / (2.0 * h),
    ))
}

/// C(u, v, w) by a central difference along u of [`hessian_by_differences`], both steps times
/// `factor`.
pub fn third_by_differences<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    u: &[f64],
    v: &[f64],
    w: &[f64],
    factor: f64,
) -> Result<DVector<f64>, FieldError> {
    let norm = u.iter().map(|a| a * a).sum::<f64>().sqrt();
    if norm == 0.0 {
        return Ok(DVector::zeros(field.dim()));
    }
    let h = factor * THIRD_STEP * step_scale(x) / norm;
    let (xp, xm) = shifted(x, u, h);
    let bp = hessian_by_differences(field, &xp, p, v, w, factor)?;
    let bm = hessian_by_differences(field, &xm, p, v, w, factor)?;
    Ok((bp - bm) / (2.0 * h))
}
