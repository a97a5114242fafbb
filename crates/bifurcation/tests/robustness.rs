//! Continuation where it is easy to go wrong: branches a hair apart, a fold sharper than the
//! step, two folds close together, and a field that stops being defined. The continuation
//! must stay on its branch, find every fold, and report a failure as one.

use bifurcation::{
    ContinuationOptions, EquilibriumContinuation, FieldError, SpecialKind, Termination, VectorField,
};
use nalgebra::DMatrix;

/// A scalar field f(x, μ) with its derivatives, defined only where `defined(μ)` holds.
struct Scalar {
    f: fn(f64, f64) -> f64,
    fx: fn(f64, f64) -> f64,
    fmu: fn(f64, f64) -> f64,
    defined: fn(f64) -> bool,
}

impl Scalar {
    fn at(&self, x: &[f64], p: &[f64]) -> Result<(f64, f64), FieldError> {
        if (self.defined)(p[0]) {
            Ok((x[0], p[0]))
        } else {
            Err(FieldError(format!("undefined at mu = {}", p[0])))
        }
    }
}

impl VectorField for Scalar {
    fn dim(&self) -> usize {
        1
    }
    fn parameter_names(&self) -> Vec<String> {
        vec!["mu".into()]
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let (x, mu) = self.at(x, p)?;
        out[0] = (self.f)(x, mu);
        Ok(())
    }
    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let (x, mu) = self.at(x, p)?;
        out[0] = (self.f)(x, mu);
        *jx = DMatrix::from_element(1, 1, (self.fx)(x, mu));
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let (x, mu) = self.at(x, p)?;
        *jp = DMatrix::from_element(1, 1, (self.fmu)(x, mu));
        Ok(())
    }
}

const DELTA: f64 = 1e-3;
const A: f64 = 1e-3;

fn always(_: f64) -> bool {
    true
}

#[test]
fn branches_a_thousandth_apart_are_not_confused_even_with_long_steps() {
    // x = μ and x = μ + 10⁻³ never meet; follow the first with steps up to 500 times the gap.
    let field = Scalar {
        f: |x, mu| (x - mu) * (x - mu - DELTA),
        fx: |x, mu| 2.0 * (x - mu) - DELTA,
        fmu: |x, mu| -(2.0 * (x - mu) - DELTA),
        defined: always,
    };
    for max_step in [0.05, 0.5] {
        let branch = EquilibriumContinuation {
            field: &field as &dyn VectorField,
            parameters: vec![0.0],
            index: 0,
        }
        .run(
            &[0.0],
            &ContinuationOptions {
                min: 0.0,
                max: 1.0,
                initial_step: max_step,
                max_step,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(
            matches!(branch.termination, Termination::Bound(_)),
            "{:?}",
            branch.termination
        );
        for p in &branch.points {
            assert!(
                (p.state[0] - p.parameter).abs() < 1e-9,
                "jumped at mu = {}: x = {}",
                p.parameter,
                p.state[0]
            );
        }
        assert!(
            branch
                .special_points
                .iter()
                .all(|s| s.kind == SpecialKind::EP)
        );
    }
}

#[test]
fn a_fold_sharper_than_the_step_is_found_and_turned() {
    // μ = (x/a)², a = 10⁻³: curvature 2·10⁶ at the tip, far below the step.
    let field = Scalar {
        f: |x, mu| mu - (x / A).powi(2),
        fx: |x, _| -2.0 * x / (A * A),
        fmu: |_, _| 1.0,
        defined: always,
    };
    let branch = EquilibriumContinuation {
        field: &field as &dyn VectorField,
        parameters: vec![1.0],
        index: 0,
    }
    .run(
        &[-A],
        &ContinuationOptions {
            min: -1.0,
            max: 1.0,
            initial_step: -0.02,
            ..Default::default()
        },
    )
    .unwrap();
    let folds: Vec<_> = branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::LP)
        .collect();
    assert_eq!(folds.len(), 1, "{:?}", branch.special_points);
    assert!(
        folds[0].point.parameter.abs() < 1e-10,
        "fold at mu = {}",
        folds[0].point.parameter
    );
    // Around the tip and back up the other side to the bound.
    let last = branch.points.last().unwrap();
    assert!(
        (last.parameter - 1.0).abs() < 1e-12 && (last.state[0] - A).abs() < 1e-12,
        "{last:?}"
    );
    for p in &branch.points {
        assert!(
            (p.parameter - (p.state[0] / A).powi(2)).abs() < 1e-9,
            "off the curve: {p:?}"
        );
    }
}

#[test]
fn two_folds_close_together_are_both_found() {
    // μ = (x/a)³ − x/a: folds at x = ∓a/√3 (0.012 apart for a = 0.01), μ = ±2/(3√3).
    const B: f64 = 0.01;
    let field = Scalar {
        f: |x, mu| (x / B).powi(3) - x / B - mu,
        fx: |x, _| 3.0 * x * x / B.powi(3) - 1.0 / B,
        fmu: |_, _| -1.0,
        defined: always,
    };
    let branch = EquilibriumContinuation {
        field: &field as &dyn VectorField,
        parameters: vec![-6.0],
        index: 0,
    }
    .run(
        &[-2.0 * B],
        &ContinuationOptions {
            min: -6.0,
            max: 6.0,
            max_points: 10_000,
            ..Default::default()
        },
    )
    .unwrap();
    let folds: Vec<f64> = branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::LP)
        .map(|s| s.point.parameter)
        .collect();
    let mu_fold = 2.0 / (3.0 * 3f64.sqrt());
    assert_eq!(folds.len(), 2, "{folds:?}");
    assert!(
        (folds[0] - mu_fold).abs() < 1e-10 && (folds[1] + mu_fold).abs() < 1e-10,
        "{folds:?}"
    );
    assert!(
        matches!(branch.termination, Termination::Bound(b) if b == 6.0),
        "{:?}",
        branch.termination
    );
}

#[test]
fn a_field_that_stops_being_defined_ends_the_run_as_a_failure_with_where_and_why() {
    let field = Scalar {
        f: |x, mu| x - mu,
        fx: |_, _| 1.0,
        fmu: |_, _| -1.0,
        defined: |mu| mu < 0.5,
    };
    let branch = EquilibriumContinuation {
        field: &field as &dyn VectorField,
        parameters: vec![0.0],
        index: 0,
    }
    .run(
        &[0.0],
        &ContinuationOptions {
            min: 0.0,
            max: 1.0,
            ..Default::default()
        },
    )
    .unwrap();
    match &branch.termination {
        Termination::Failed {
            parameter,
            reason,
            suggestion,
            ..
        } => {
            assert!(
                *parameter < 0.5 && *parameter > 0.45,
                "stopped at {parameter}"
            );
            assert!(reason.contains("undefined at mu"), "{reason}");
            assert!(!suggestion.is_empty());
        }
        other => panic!("a truncated branch reported as {other:?}"),
    }
    assert!(branch.points.iter().all(|p| p.parameter < 0.5));
}
