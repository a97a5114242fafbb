//! Single shooting: a second method for periodic orbits, to check collocation against.
//!
//! The cycle is x₀ with period T such that φ_T(x₀) = x₀, with the phase fixed by
//! ⟨f(x̂₀), x₀ − x̂₀⟩ = 0 (a Poincaré section through the guess), at a fixed parameter. The flow
//! φ and its derivative Φ = ∂φ_T/∂x₀ (the monodromy matrix, whose eigenvalues are the Floquet
//! multipliers) are integrated together, x' = f, Φ' = f_x Φ, by Verner's 9(8) method from the
//! `differential-equations` crate — the integrator of the project's simulations.

use crate::field::VectorField;
use differential_equations::prelude::*;
use nalgebra::{Complex, DMatrix, DVector};
use std::cell::RefCell;

/// Options of the shooting Newton iteration and its integrations.
#[derive(Debug, Clone, Copy)]
pub struct ShootingOptions {
    /// Relative and absolute tolerances per step of the integrator.
    pub rtol: f64,
    pub atol: f64,
    /// Newton stops when the correction of (x₀, T) is below this (relative to 1 + |x₀|).
    pub tolerance: f64,
    pub max_iterations: usize,
}

impl Default for ShootingOptions {
    fn default() -> ShootingOptions {
        ShootingOptions {
            rtol: 1e-12,
            atol: 1e-14,
            tolerance: 1e-10,
            max_iterations: 20,
        }
    }
}

/// A cycle found by shooting.
#[derive(Debug, Clone)]
pub struct ShotCycle {
    /// The point of the orbit on the section through the guess.
    pub state: Vec<f64>,
    pub period: f64,
    /// The monodromy matrix and its eigenvalues.
    pub monodromy: DMatrix<f64>,
    pub multipliers: Vec<Complex<f64>>,
}

/// x' = f(x), Φ' = f_x Φ as one state of n + n² entries.
struct Variational<'a, F: VectorField + ?Sized> {
    field: &'a F,
    parameters: &'a [f64],
    failure: RefCell<Option<String>>,
}

impl<F: VectorField + ?Sized> ODE<f64, Vec<f64>> for Variational<'_, F> {
    fn diff(&self, _t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
        let n = self.field.dim();
        let mut jx = DMatrix::zeros(n, n);
        let (x, phi) = y.split_at(n);
        let (dx, dphi) = dydt.split_at_mut(n);
        if let Err(e) = self.field.jacobian(x, self.parameters, dx, &mut jx) {
            dydt.fill(f64::NAN);
            self.failure.borrow_mut().get_or_insert(e.to_string());
            return;
        }
        // Φ is stored by columns.
        for c in 0..n {
            for r in 0..n {
                dphi[c * n + r] = (0..n).map(|k| jx[(r, k)] * phi[c * n + k]).sum();
            }
        }
    }
}

/// φ_T(x₀) and Φ(T).
pub fn flow<F: VectorField + ?Sized>(
    field: &F,
    parameters: &[f64],
    x0: &[f64],
    period: f64,
    options: &ShootingOptions,
) -> Result<(Vec<f64>, DMatrix<f64>), String> {
    let n = field.dim();
    let mut y0 = x0.to_vec();
    y0.extend(DMatrix::<f64>::identity(n, n).iter());
    let system = Variational {
        field,
        parameters,
        failure: RefCell::new(None),
    };
    let method = ExplicitRungeKutta::rkv988e()
        .rtol(options.rtol)
        .atol(options.atol)
        .max_steps(1_000_000);
    let solution = IVP::ode(&system, 0.0, period, y0)
        .method(method)
        .solve()
        .map_err(|e| format!("the integration failed: {e:?}"))?;
    if let Some(message) = system.failure.into_inner() {
        return Err(message);
    }
    let end = solution.y.last().ok_or("the integration gave no state")?;
    if end.iter().any(|v| !v.is_finite()) {
        return Err("the flow is not finite".into());
    }
    Ok((
        end[..n].to_vec(),
        DMatrix::from_column_slice(n, n, &end[n..]),
    ))
}

/// The cycle near x₀ with period near T, at fixed parameters, by Newton's method on
/// (φ_T(x₀) − x₀, ⟨f(x̂₀), x₀ − x̂₀⟩) = 0.
pub fn cycle<F: VectorField + ?Sized>(
    field: &F,
    parameters: &[f64],
    x0: &[f64],
    period: f64,
    options: &ShootingOptions,
) -> Result<ShotCycle, String> {
    let n = field.dim();
    let mut section = vec![0.0; n];
    field
        .eval(x0, parameters, &mut section)
        .map_err(|e| e.to_string())?;
    let (guess, section) = (DVector::from_column_slice(x0), DVector::from_vec(section));
    let mut x = guess.clone();
    let mut t = period;
    for _ in 0..options.max_iterations {
        let (end, phi) = flow(field, parameters, x.as_slice(), t, options)?;
        let mut f_end = vec![0.0; n];
        field
            .eval(&end, parameters, &mut f_end)
            .map_err(|e| e.to_string())?;
        let mut jacobian = DMatrix::zeros(n + 1, n + 1);
        let mut residual = DVector::zeros(n + 1);
        for r in 0..n {
            for c in 0..n {
                jacobian[(r, c)] = phi[(r, c)] - if r == c { 1.0 } else { 0.0 };
            }
            jacobian[(r, n)] = f_end[r];
            jacobian[(n, r)] = section[r];
            residual[r] = end[r] - x[r];
        }
        residual[n] = section.dot(&(&x - &guess));
        let delta = jacobian
            .lu()
            .solve(&(-residual))
            .ok_or("the shooting Jacobian is singular")?;
        x += delta.rows(0, n);
        t += delta[n];
        if delta.amax() <= options.tolerance * (1.0 + x.amax()) {
            let (_, monodromy) = flow(field, parameters, x.as_slice(), t, options)?;
            let multipliers = crate::eigen::eigenvalues(&monodromy)
                .map_err(|e| e.to_string())?
                .eigenvalues;
            return Ok(ShotCycle {
                state: x.as_slice().to_vec(),
                period: t,
                monodromy,
                multipliers,
            });
        }
    }
    Err(format!(
        "shooting did not converge in {} iterations",
        options.max_iterations
    ))
}
