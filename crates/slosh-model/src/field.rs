//! Any generated model as a [`bifurcation::VectorField`], with its exact Jacobians.

use crate::model::Model;
use bifurcation::{FieldError, VectorField};
use nalgebra::{DMatrix, DVector};

/// The first-order system ẏ = f(y, p) of a model, for continuation.
pub struct ModelField<'a> {
    pub model: &'a dyn Model,
}

impl<'a> ModelField<'a> {
    pub fn new(model: &'a dyn Model) -> ModelField<'a> {
        ModelField { model }
    }
}

fn field_error(e: crate::EvalError) -> FieldError {
    FieldError(e.to_string())
}

impl VectorField for ModelField<'_> {
    fn dim(&self) -> usize {
        self.model.info().ny()
    }

    fn state_names(&self) -> Vec<String> {
        self.model
            .info()
            .state_names
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    fn parameter_names(&self) -> Vec<String> {
        self.model
            .info()
            .parameters
            .iter()
            .map(|p| p.name.to_string())
            .collect()
    }

    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        self.model.rhs(x, p, out).map_err(field_error)
    }

    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        self.model
            .jacobians(x, p, out, jx, None)
            .map_err(field_error)
    }

    fn jacobians(
        &self,
        x: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        self.model
            .jacobians(x, p, out, jx, Some(jp))
            .map_err(field_error)
    }

    fn exact_higher_derivatives(&self) -> bool {
        self.model.higher_derivatives().is_some()
    }

    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        match self.model.higher_derivatives() {
            Some(h) => h
                .second(x, p, u, v)
                .map(DVector::from_vec)
                .map_err(field_error),
            None => bifurcation::field::hessian_by_differences(self, x, p, u, v, 1.0),
        }
    }

    fn jacobians_along(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
    ) -> Result<(DMatrix<f64>, DMatrix<f64>), FieldError> {
        match self.model.higher_derivatives() {
            Some(h) => h.jacobians_along(x, p, u).map_err(field_error),
            None => bifurcation::field::jacobians_along_by_differences(self, x, p, u),
        }
    }

    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        match self.model.higher_derivatives() {
            Some(h) => h
                .third(x, p, u, v, w)
                .map(DVector::from_vec)
                .map_err(field_error),
            None => bifurcation::field::third_by_differences(self, x, p, u, v, w, 1.0),
        }
    }

    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let n = x.len();
        let mut out = vec![0.0; n];
        let mut jx = DMatrix::zeros(n, n);
        self.model
            .jacobians(x, p, &mut out, &mut jx, Some(jp))
            .map_err(field_error)
    }
}
