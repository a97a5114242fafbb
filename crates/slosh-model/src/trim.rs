//! Steady states (trim) of any generated model, and their static stability.
//!
//! A steady state in the sense of eq. (18) of the paper has zero accelerations and zero
//! velocities of the non-ignorable coordinates, while the velocities of ignorable coordinates
//! (the vehicle's translation) are constants: exactly a zero of the first-order system
//! f(y, p) = 0. It is found by Newton's method on the full nonlinear equations with their exact
//! Jacobian, for the inputs (forces, moments) set as parameters.

use crate::EvalError;
use crate::model::Model;
use bifurcation::{NewtonFailure, NewtonOptions, newton};
use nalgebra::{DMatrix, DVector};
use std::fmt;

/// A steady state and its linearized static stiffness.
#[derive(Debug, Clone)]
pub struct Trim {
    pub state: Vec<f64>,
    /// Newton iterations used.
    pub iterations: usize,
    /// K = −∂R/∂q over the non-ignorable coordinates (rows and columns), R = F − M q̈ the
    /// residual of the generated equations (with their row scales).
    pub stiffness: DMatrix<f64>,
    /// The model's coordinate index of each row and column of `stiffness`.
    pub coordinates: Vec<usize>,
    /// det K: it changes sign where a static (divergent) instability appears.
    pub stiffness_determinant: f64,
}

/// Why no steady state was found.
#[derive(Debug, Clone, PartialEq)]
pub enum TrimError {
    /// The guess has the wrong length.
    Invalid(String),
    /// Newton's method failed from the guess.
    NoConvergence(NewtonFailure),
    /// The Jacobian is singular because the steady states form a continuum: what is free,
    /// and what to change ([`crate::continuum::advice`]).
    NotIsolated(String),
    /// Newton's method met a singular Jacobian away from any steady state: the residual there
    /// and the states of the null direction.
    Singular {
        residual: f64,
        along: String,
    },
    Evaluation(EvalError),
}

impl fmt::Display for TrimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TrimError::Invalid(m) => f.write_str(m),
            TrimError::NoConvergence(e) => write!(
                f,
                "no steady state near the guess: {e} (try another --guess, or smaller inputs)"
            ),
            TrimError::NotIsolated(advice) => write!(
                f,
                "no steady state found: Newton's method met a singular Jacobian, so the steady \
                 states near the guess are not isolated: {advice} (if the spec is as meant, try \
                 another --guess)"
            ),
            TrimError::Singular { residual, along } => write!(
                f,
                "no steady state found: Newton's method met a singular Jacobian at an iterate \
                 that is not one (residual {residual:.3e}), singular along {along}; if nothing \
                 resists a motion along it, a force there has no steady state (check the forces \
                 and the damping), otherwise try another --guess"
            ),
            TrimError::Evaluation(e) => write!(f, "at the steady state: {e}"),
        }
    }
}

impl std::error::Error for TrimError {}

/// The steady state of `model` at `parameters` nearest `guess` (Newton from it), with its
/// static stiffness.
pub fn trim(model: &dyn Model, parameters: &[f64], guess: &[f64]) -> Result<Trim, TrimError> {
    let (state, iterations) = steady_state(model, parameters, guess)?;
    let (stiffness, coordinates) =
        static_stiffness(model, parameters, &state).map_err(TrimError::Evaluation)?;
    Ok(Trim {
        stiffness_determinant: stiffness.determinant(),
        state,
        iterations,
        stiffness,
        coordinates,
    })
}

/// The steady state alone, and the Newton iterations it took (for sweeps and root loci,
/// which need no stiffness).
pub fn steady_state(
    model: &dyn Model,
    parameters: &[f64],
    guess: &[f64],
) -> Result<(Vec<f64>, usize), TrimError> {
    steady_state_with_jacobian(model, parameters, guess).map(|(y, iterations, _)| (y, iterations))
}

/// The steady state, the Newton iterations it took, and ∂f/∂y there (the last one Newton's
/// method evaluated, so a stability map need not evaluate it again).
pub fn steady_state_with_jacobian(
    model: &dyn Model,
    parameters: &[f64],
    guess: &[f64],
) -> Result<(Vec<f64>, usize, DMatrix<f64>), TrimError> {
    let ny = model.info().ny();
    if guess.len() != ny {
        return Err(TrimError::Invalid(format!(
            "the guess has {} entries, the model {ny} states",
            guess.len()
        )));
    }
    let options = NewtonOptions {
        tolerance: 1e-13,
        max_iterations: 50,
    };
    let result = newton::solve(
        |y| {
            let mut f = vec![0.0; ny];
            let mut jy = DMatrix::zeros(ny, ny);
            model
                .jacobians(y.as_slice(), parameters, &mut f, &mut jy, None)
                .map_err(|e| e.to_string())?;
            Ok((DVector::from_vec(f), jy))
        },
        DVector::from_column_slice(guess),
        &options,
    )
    .map_err(|e| match (e.continuum(1e-6), &e) {
        (Some(null_space), _) => {
            TrimError::NotIsolated(crate::continuum::advice(model.info(), null_space))
        }
        (
            None,
            NewtonFailure::SingularJacobian {
                null_space,
                residual,
                ..
            },
        ) => TrimError::Singular {
            residual: *residual,
            along: crate::continuum::along(model.info(), null_space),
        },
        (None, _) => TrimError::NoConvergence(e),
    })?;
    Ok((
        result.solution.as_slice().to_vec(),
        result.iterations,
        result.jacobian,
    ))
}

/// The linearized second-order equations M δq̈ + C δq̇ + K δq = B δp at a state, over all
/// coordinates (the columns of K for ignorable coordinates are zero), with the generated
/// equations' row scales.
#[derive(Debug, Clone)]
pub struct SecondOrder {
    pub mass: DMatrix<f64>,
    pub damping: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
    /// One column per parameter.
    pub input: DMatrix<f64>,
}

/// M, and C = −∂R/∂q̇, K = −∂R/∂q, B = ∂R/∂p of the residual R = F − M q̈, from the first-order
/// Jacobians: ∂q̈/∂z = M⁻¹ ∂R/∂z, so ∂R/∂z = M ∂q̈/∂z.
pub fn second_order(
    model: &dyn Model,
    parameters: &[f64],
    y: &[f64],
) -> Result<SecondOrder, EvalError> {
    let info = model.info();
    let ny = info.ny();
    let nq = info.coordinates.len();
    let mut f = vec![0.0; ny];
    let mut jy = DMatrix::zeros(ny, ny);
    let mut jp = DMatrix::zeros(ny, parameters.len());
    model.jacobians(y, parameters, &mut f, &mut jy, Some(&mut jp))?;
    let layout = info.state_layout();
    let (q, v) = info.split_state(y);
    let (mass, _) = model.mass_forcing(&q, &v, parameters)?;
    let (mut dq, mut dv) = (DMatrix::zeros(nq, nq), DMatrix::zeros(nq, nq));
    for (i, &(_, row)) in layout.iter().enumerate() {
        for (k, &(position, velocity)) in layout.iter().enumerate() {
            if let Some(position) = position {
                dq[(i, k)] = jy[(row, position)];
            }
            dv[(i, k)] = jy[(row, velocity)];
        }
    }
    let rows: Vec<usize> = layout.iter().map(|&(_, velocity)| velocity).collect();
    let dp = jp.select_rows(&rows);
    Ok(SecondOrder {
        damping: -(&mass * dv),
        stiffness: -(&mass * dq),
        input: &mass * dp,
        mass,
    })
}

/// K over the non-ignorable coordinates (rows and columns) at the state y, and their indices.
pub fn static_stiffness(
    model: &dyn Model,
    parameters: &[f64],
    y: &[f64],
) -> Result<(DMatrix<f64>, Vec<usize>), EvalError> {
    let layout = model.info().state_layout();
    let k = second_order(model, parameters, y)?.stiffness;
    let kept: Vec<usize> = (0..layout.len())
        .filter(|&i| layout[i].0.is_some())
        .collect();
    Ok((k.select_rows(&kept).select_columns(&kept), kept))
}
