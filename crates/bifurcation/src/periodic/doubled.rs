//! A cycle and a solution of its linearized equation as one field of twice the states: the
//! extended systems whose periodic solutions are folds (LPC) and period doublings (PD) of
//! cycles, as AUTO-07p continues them in two parameters.
//!
//! With x' = T f(x, μ), the direction (v, S) with v' = T (f_x(x, μ) v + σ f(x, μ)), σ = S/T,
//! v(1) = v(0) and ∫⟨v, x'⟩ dt = 0 is a null vector of the cycle's Jacobian in (x, T) at fixed
//! μ: a fold of cycles. With σ = 0 and v(1) = −v(0) it is the eigenfunction of a multiplier −1.
//! Both are the field (x, v) ↦ (f(x, μ), f_x(x, μ) v + σ f(x, μ)) with σ as one more parameter.

use crate::field::{
    FieldError, VectorField, jacobian_through_jacobians, parameter_jacobian_through_jacobians,
};
use nalgebra::DMatrix;

pub(crate) struct Doubled<'a, F: VectorField + ?Sized> {
    pub inner: &'a F,
}

impl<F: VectorField + ?Sized> Doubled<'_, F> {
    fn split<'x>(&self, y: &'x [f64], p: &'x [f64]) -> (&'x [f64], &'x [f64], &'x [f64], f64) {
        let n = self.inner.dim();
        let np = p.len() - 1;
        (&y[..n], &y[n..], &p[..np], p[np])
    }
}

impl<F: VectorField + ?Sized> VectorField for Doubled<'_, F> {
    fn dim(&self) -> usize {
        2 * self.inner.dim()
    }

    fn state_names(&self) -> Vec<String> {
        let names = self.inner.state_names();
        let v = names.iter().map(|s| format!("v_{s}"));
        names.iter().cloned().chain(v).collect()
    }

    fn parameter_names(&self) -> Vec<String> {
        let mut names = self.inner.parameter_names();
        names.push("sigma".into());
        names
    }

    fn eval(&self, y: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let n = self.inner.dim();
        let (x, v, q, sigma) = self.split(y, p);
        let mut fx = DMatrix::zeros(n, n);
        let (f, rest) = out.split_at_mut(n);
        self.inner.jacobian(x, q, f, &mut fx)?;
        for a in 0..n {
            rest[a] = (0..n).map(|b| fx[(a, b)] * v[b]).sum::<f64>() + sigma * f[a];
        }
        Ok(())
    }

    fn jacobian(
        &self,
        y: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        jacobian_through_jacobians(self, y, p, out, jx)
    }

    fn parameter_jacobian(
        &self,
        y: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        parameter_jacobian_through_jacobians(self, y, p, jp)
    }

    fn jacobians(
        &self,
        y: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let n = self.inner.dim();
        let (x, v, q, sigma) = self.split(y, p);
        let np = q.len();
        let mut f = vec![0.0; n];
        let mut fx = DMatrix::zeros(n, n);
        let mut fp = DMatrix::zeros(n, np);
        self.inner.jacobians(x, q, &mut f, &mut fx, &mut fp)?;
        // D(f_x)[v] = ∂(f_x v)/∂x and D(f_p)[v] = ∂(f_x v)/∂p.
        let (dfx, dfp) = self.inner.jacobians_along(x, q, v)?;
        let fxv = &fx * nalgebra::DVector::from_column_slice(v);
        jx.fill(0.0);
        jp.fill(0.0);
        for a in 0..n {
            out[a] = f[a];
            out[n + a] = fxv[a] + sigma * f[a];
            for b in 0..n {
                jx[(a, b)] = fx[(a, b)];
                jx[(n + a, b)] = dfx[(a, b)] + sigma * fx[(a, b)];
                jx[(n + a, n + b)] = fx[(a, b)];
            }
            for c in 0..np {
                jp[(a, c)] = fp[(a, c)];
                jp[(n + a, c)] = dfp[(a, c)] + sigma * fp[(a, c)];
            }
            jp[(n + a, np)] = f[a];
        }
        Ok(())
    }
}
