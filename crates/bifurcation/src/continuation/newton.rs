//! Newton's method with damping, and the reasons it can fail.

use nalgebra::{DMatrix, DVector, Dyn, LU};
use serde::Serialize;
use std::fmt;

/// Options of a Newton iteration.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct NewtonOptions {
    /// Converged when the step and the residual are below `tolerance` (relative to 1 + |u|).
    pub tolerance: f64,
    /// Iterations before giving up.
    pub max_iterations: usize,
}

impl Default for NewtonOptions {
    fn default() -> NewtonOptions {
        NewtonOptions {
            tolerance: 1e-12,
            max_iterations: 12,
        }
    }
}

/// Why Newton's method stopped without converging.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum NewtonFailure {
    /// The Jacobian was singular at iteration `iteration`, where the residual norm was
    /// `residual`; `null_space` spans its null vectors there (see [`crate::continuum`]).
    SingularJacobian {
        iteration: usize,
        null_space: Vec<Vec<f64>>,
        residual: f64,
    },
    /// The residual or the Jacobian could not be evaluated (NaN, a model error).
    Evaluation { iteration: usize, message: String },
    /// No convergence within the iteration limit; the last residual norm.
    NoConvergence { iterations: usize, residual: f64 },
}

impl fmt::Display for NewtonFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NewtonFailure::SingularJacobian { iteration, .. } => {
                write!(f, "the Jacobian is singular (Newton iteration {iteration})")
            }
            NewtonFailure::Evaluation { iteration, message } => {
                write!(
                    f,
                    "evaluation failed at Newton iteration {iteration}: {message}"
                )
            }
            NewtonFailure::NoConvergence {
                iterations,
                residual,
            } => write!(
                f,
                "Newton did not converge in {iterations} iterations (residual {residual:.3e})"
            ),
        }
    }
}

impl NewtonFailure {
    /// The null space of a singular Jacobian met at a point that nearly solves the system
    /// (residual below `tolerance`): there the solutions form a continuum along it. At a point
    /// far from any solution a singular Jacobian says nothing of the kind.
    pub fn continuum(&self, tolerance: f64) -> Option<&[Vec<f64>]> {
        match self {
            NewtonFailure::SingularJacobian {
                null_space,
                residual,
                ..
            } if *residual <= tolerance => Some(null_space),
            _ => None,
        }
    }
}

/// A converged Newton iteration.
#[derive(Debug, Clone)]
pub struct NewtonResult {
    pub solution: DVector<f64>,
    pub iterations: usize,
    pub residual: f64,
    /// The Jacobian at the solution (already evaluated by the last iteration).
    pub jacobian: DMatrix<f64>,
    /// The factorization of the last Jacobian used for a step (at the iterate before the
    /// solution); None when the start already solved the system.
    pub factorization: Option<LU<f64, Dyn, Dyn>>,
}

/// Solves G(u) = 0 from `u0`, where `system(u)` returns G(u) and its Jacobian. A step that
/// increases the residual is halved (up to four times) before it is taken.
pub fn solve<S>(
    mut system: S,
    u0: DVector<f64>,
    options: &NewtonOptions,
) -> Result<NewtonResult, NewtonFailure>
where
    S: FnMut(&DVector<f64>) -> Result<(DVector<f64>, DMatrix<f64>), String>,
{
    let mut u = u0;
    let evaluation = |iteration, message| NewtonFailure::Evaluation { iteration, message };
    let (mut g, mut jac) = system(&u).map_err(|m| evaluation(0, m))?;
    let mut residual = g.norm();
    let mut factorization = None;
    for iteration in 1..=options.max_iterations {
        if !residual.is_finite() {
            return Err(evaluation(iteration, "the residual is not finite".into()));
        }
        // Already a solution (the Jacobian may be singular exactly there, as at a branch point).
        if residual <= 0.1 * options.tolerance * (1.0 + u.amax()) {
            return Ok(NewtonResult {
                solution: u,
                iterations: iteration - 1,
                residual,
                jacobian: jac,
                factorization,
            });
        }
        let lu = jac.clone().lu();
        let Some(step) = lu.solve(&g).filter(|s| s.iter().all(|x| x.is_finite())) else {
            // A singular Jacobian at a point that already solves the system to the tolerance
            // (as at a branch point, up to rounding) is a solution.
            if residual <= options.tolerance * (1.0 + u.amax()) {
                return Ok(NewtonResult {
                    solution: u,
                    iterations: iteration - 1,
                    residual,
                    jacobian: jac,
                    factorization,
                });
            }
            return Err(NewtonFailure::SingularJacobian {
                iteration,
                null_space: crate::continuum::null_space(&jac),
                residual,
            });
        };
        factorization = Some(lu);
        let mut lambda = 1.0;
        let mut trial = &u - &step;
        let mut evaluated = system(&trial);
        for _ in 0..4 {
            match &evaluated {
                Ok((g_trial, _)) if g_trial.norm() <= residual || residual < options.tolerance => {
                    break;
                }
                _ => {
                    lambda *= 0.5;
                    trial = &u - &step * lambda;
                    evaluated = system(&trial);
                }
            }
        }
        let (g_new, jac_new) = evaluated.map_err(|m| evaluation(iteration, m))?;
        let scale = 1.0 + trial.amax();
        let step_norm = step.amax() * lambda;
        u = trial;
        g = g_new;
        jac = jac_new;
        residual = g.norm();
        if step_norm <= options.tolerance * scale
            && residual <= options.tolerance * scale.max(1.0) * 10.0
        {
            return Ok(NewtonResult {
                solution: u,
                iterations: iteration,
                residual,
                jacobian: jac,
                factorization,
            });
        }
    }
    Err(NewtonFailure::NoConvergence {
        iterations: options.max_iterations,
        residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_square_root_quadratically() {
        let result = solve(
            |u| {
                Ok((
                    DVector::from_element(1, u[0] * u[0] - 2.0),
                    DMatrix::from_element(1, 1, 2.0 * u[0]),
                ))
            },
            DVector::from_element(1, 1.0),
            &NewtonOptions::default(),
        )
        .unwrap();
        assert!((result.solution[0] - 2f64.sqrt()).abs() < 1e-15);
        assert!(result.iterations <= 6);
    }

    #[test]
    fn reports_a_singular_jacobian() {
        let failure = solve(
            |u| {
                Ok((
                    DVector::from_element(1, u[0] * u[0] + 1.0),
                    DMatrix::from_element(1, 1, 2.0 * u[0]),
                ))
            },
            DVector::from_element(1, 0.0),
            &NewtonOptions::default(),
        )
        .unwrap_err();
        assert_eq!(
            failure,
            NewtonFailure::SingularJacobian {
                iteration: 1,
                null_space: vec![vec![1.0]],
                residual: 1.0
            }
        );
    }

    #[test]
    fn reports_no_convergence_for_a_problem_without_a_root() {
        let failure = solve(
            |u| {
                Ok((
                    DVector::from_element(1, u[0] * u[0] + 1.0),
                    DMatrix::from_element(1, 1, 2.0 * u[0]),
                ))
            },
            DVector::from_element(1, 0.7),
            &NewtonOptions::default(),
        )
        .unwrap_err();
        assert!(
            matches!(failure, NewtonFailure::NoConvergence { .. }),
            "{failure}"
        );
    }
}
