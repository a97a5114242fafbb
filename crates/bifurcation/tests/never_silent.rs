//! What a continuation says where a silent answer would be wrong: stability changes that no
//! fold, branch or Hopf point explains (a Krein collision of undamped systems, two crossings
//! within one step), normal-form coefficients smaller than their errors, options that cannot
//! work, and equilibria that are not isolated.

use bifurcation::{
    ContinuationOptions, EquilibriumContinuation, FieldError, SpecialKind, Stability, StartError,
    VectorField,
};
use nalgebra::DMatrix;

/// A linear field ẋ = A(μ) x with A given as a function of μ: the origin is an equilibrium
/// for every μ, and its stability is that of A.
struct Linear {
    dim: usize,
    matrix: fn(f64) -> DMatrix<f64>,
    /// dA/dμ, for the parameter Jacobian.
    derivative: fn(f64) -> DMatrix<f64>,
}

impl VectorField for Linear {
    fn dim(&self) -> usize {
        self.dim
    }
    fn parameter_names(&self) -> Vec<String> {
        vec!["mu".into()]
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let a = (self.matrix)(p[0]);
        let y = a * nalgebra::DVector::from_column_slice(x);
        out.copy_from_slice(y.as_slice());
        Ok(())
    }
    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        self.eval(x, p, out)?;
        jx.copy_from(&(self.matrix)(p[0]));
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let d = (self.derivative)(p[0]) * nalgebra::DVector::from_column_slice(x);
        jp.set_column(0, &d);
        Ok(())
    }
    // A linear field: every higher derivative is zero, exactly.
    fn exact_higher_derivatives(&self) -> bool {
        true
    }
    fn hessian_product(
        &self,
        _x: &[f64],
        _p: &[f64],
        _u: &[f64],
        _v: &[f64],
    ) -> Result<nalgebra::DVector<f64>, FieldError> {
        Ok(nalgebra::DVector::zeros(self.dim))
    }
    fn third_derivative(
        &self,
        _x: &[f64],
        _p: &[f64],
        _u: &[f64],
        _v: &[f64],
        _w: &[f64],
    ) -> Result<nalgebra::DVector<f64>, FieldError> {
        Ok(nalgebra::DVector::zeros(self.dim))
    }
}

/// q̈ + K(μ) q = 0 with the circulatory stiffness K = [[1, μ], [−μ, 2]]: two undamped modes,
/// ±i√κ for the eigenvalues κ = 3/2 ± √(1/4 − μ²) of K, collide at μ = 1/2 and leave the
/// imaginary axis as a quadruple (flutter). Π(λᵢ + λⱼ) is zero for every μ, so no Hopf test
/// sees it.
fn circulatory(mu: f64) -> DMatrix<f64> {
    DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0, 0.0, 1.0, 0.0, //
            0.0, 0.0, 0.0, 1.0, //
            -1.0, -mu, 0.0, 0.0, //
            mu, -2.0, 0.0, 0.0,
        ],
    )
}

fn circulatory_derivative(_mu: f64) -> DMatrix<f64> {
    let mut d = DMatrix::zeros(4, 4);
    d[(2, 1)] = -1.0;
    d[(3, 0)] = 1.0;
    d
}

fn run(field: &Linear, from: f64, to: f64, step: f64) -> bifurcation::Branch {
    EquilibriumContinuation {
        field: field as &dyn VectorField,
        parameters: vec![from],
        index: 0,
    }
    .run(
        &vec![0.0; field.dim],
        &ContinuationOptions {
            initial_step: step,
            max_step: step.abs(),
            min: from.min(to),
            max: from.max(to),
            ..Default::default()
        },
    )
    .expect("the continuation starts")
}

#[test]
fn a_krein_collision_is_reported_where_the_hopf_test_is_blind() {
    let field = Linear {
        dim: 4,
        matrix: circulatory,
        derivative: circulatory_derivative,
    };
    let branch = run(&field, 0.1, 0.9, 0.05);
    // Before the collision every eigenvalue is on the axis: neutral, never stable.
    let first = &branch.points[0];
    assert_eq!(first.stability, Stability::Neutral, "{first:?}");
    assert_eq!(first.neutral, 4);
    assert!(!first.stable);
    let last = branch.points.last().unwrap();
    assert_eq!(last.stability, Stability::Unstable, "{last:?}");
    assert_eq!(last.unstable, 2);
    let kinds: Vec<SpecialKind> = branch
        .special_points
        .iter()
        .map(|s| s.kind)
        .filter(|k| *k != SpecialKind::EP)
        .collect();
    assert_eq!(kinds, [SpecialKind::KC], "{:?}", branch.special_points);
    let kc = &branch.special_points[0];
    // Located to the bisection's tolerance: the collision is at μ = 1/2 exactly, and the
    // pairs separate like √(μ − 1/2), so rounding moves the computed onset by ~1e-8.
    assert!(
        (kc.point.parameter - 0.5).abs() < 1e-6,
        "{}",
        kc.point.parameter
    );
    assert!(kc.note.as_deref().unwrap().contains("collide"), "{kc:?}");
}

/// ẋ = (μ − 0.5) x, ẏ = (μ − 0.5001) y: both eigenvalues cross zero within one step of 0.05,
/// so the fold and branch-point test functions change sign twice and show nothing.
fn double_crossing(mu: f64) -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[mu - 0.5, 0.0, 0.0, mu - 0.5001])
}

fn identity_derivative(_mu: f64) -> DMatrix<f64> {
    DMatrix::identity(2, 2)
}

#[test]
fn a_stability_change_no_special_point_explains_is_reported() {
    let field = Linear {
        dim: 2,
        matrix: double_crossing,
        derivative: identity_derivative,
    };
    let branch = run(&field, 0.3, 0.7, 0.05);
    let unexplained: Vec<_> = branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::SC)
        .collect();
    assert_eq!(unexplained.len(), 1, "{:?}", branch.special_points);
    let sc = unexplained[0];
    // Located where the count first changes: at the first crossing, μ = 0.5.
    assert!((sc.point.parameter - 0.5).abs() < 1e-9, "{sc:?}");
    let note = sc.note.as_deref().unwrap();
    assert!(note.contains("from 0 to 2"), "{note}");
    // And says what to do about it.
    assert!(
        note.contains("a smaller largest step may separate them"),
        "{note}"
    );
}

/// ẋ = μx − y, ẏ = x + μy: a Hopf point at μ = 0 whose first Lyapunov coefficient is exactly
/// zero (the field is linear): its criticality cannot be decided and is not guessed.
fn linear_oscillator(mu: f64) -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[mu, -1.0, 1.0, mu])
}

#[test]
fn a_coefficient_smaller_than_its_error_leaves_the_criticality_undetermined() {
    let exact = Linear {
        dim: 2,
        matrix: linear_oscillator,
        derivative: identity_derivative,
    };
    let fields: [&dyn VectorField; 2] = [&exact, &crate::systems::ByDifferences(&exact)];
    for field in fields {
        let branch = EquilibriumContinuation {
            field,
            parameters: vec![-0.5],
            index: 0,
        }
        .run(
            &[0.0, 0.0],
            &ContinuationOptions {
                min: -0.5,
                max: 0.5,
                initial_step: 0.03,
                max_step: 0.05,
                ..Default::default()
            },
        )
        .unwrap();
        let hopf: Vec<_> = branch
            .special_points
            .iter()
            .filter(|s| s.kind == SpecialKind::HB)
            .collect();
        assert_eq!(hopf.len(), 1, "{:?}", branch.special_points);
        let hb = hopf[0];
        let (value, error) = (hb.coefficient.unwrap(), hb.coefficient_error.unwrap());
        assert!(value.abs() <= error, "l1 = {value} ± {error}");
        assert_eq!(hb.criticality.as_deref(), Some("undetermined"), "{hb:?}");
    }
}

#[test]
fn steps_that_cannot_work_are_refused_not_a_panic_or_a_loop() {
    let field = Linear {
        dim: 2,
        matrix: linear_oscillator,
        derivative: identity_derivative,
    };
    let continuation = EquilibriumContinuation {
        field: &field as &dyn VectorField,
        parameters: vec![-0.5],
        index: 0,
    };
    for options in [
        ContinuationOptions {
            initial_step: f64::NAN,
            ..Default::default()
        },
        ContinuationOptions {
            max_step: 1e-9,
            ..Default::default()
        },
        ContinuationOptions {
            max_step: 0.0,
            ..Default::default()
        },
        ContinuationOptions {
            max_step: -1.0,
            ..Default::default()
        },
        ContinuationOptions {
            min_step: f64::NAN,
            ..Default::default()
        },
        ContinuationOptions {
            min: 1.0,
            max: 0.0,
            ..Default::default()
        },
        ContinuationOptions {
            max_points: 1,
            ..Default::default()
        },
    ] {
        match continuation.run(&[0.0, 0.0], &options) {
            Err(StartError::Invalid(message)) => assert!(!message.is_empty()),
            other => panic!("{options:?}: expected a refusal, got {other:?}"),
        }
    }
}

/// ẍ − (μ − a x²) ẋ + k x = 0 as ẋ = y, ẏ = −k x + (μ − a x²) y, with the forms left to the
/// differences of the Jacobian, as for a generated model: a Hopf point at μ = 0 with
/// ω = √k and l₁ = −a/(2ω(1 + ω²)) in Kuznetsov's normalization (−a/4 at k = 1).
struct VanDerPol {
    k: f64,
    a: f64,
}

impl VectorField for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn parameter_names(&self) -> Vec<String> {
        vec!["mu".into()]
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        out[0] = x[1];
        out[1] = -self.k * x[0] + (p[0] - self.a * x[0] * x[0]) * x[1];
        Ok(())
    }
    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        self.eval(x, p, out)?;
        jx[(0, 0)] = 0.0;
        jx[(0, 1)] = 1.0;
        jx[(1, 0)] = -self.k - 2.0 * self.a * x[0] * x[1];
        jx[(1, 1)] = p[0] - self.a * x[0] * x[0];
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        _p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        jp[(0, 0)] = 0.0;
        jp[(1, 0)] = x[1];
        Ok(())
    }
}

fn hopf_of(field: &VanDerPol) -> bifurcation::SpecialPoint {
    let branch = EquilibriumContinuation {
        field: field as &dyn VectorField,
        parameters: vec![-0.5],
        index: 0,
    }
    .run(
        &[0.0, 0.0],
        &ContinuationOptions {
            min: -0.5,
            max: 0.5,
            initial_step: 0.01,
            max_step: 0.05,
            ..Default::default()
        },
    )
    .unwrap();
    let hopf: Vec<_> = branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::HB)
        .cloned()
        .collect();
    assert_eq!(
        hopf.len(),
        1,
        "k = {}: {:?}",
        field.k,
        branch.special_points
    );
    // The stability changes exactly there: stable before, unstable after.
    for p in &branch.points {
        let expected = if p.parameter < -1e-9 {
            Stability::Stable
        } else if p.parameter > 1e-9 {
            Stability::Unstable
        } else {
            Stability::Neutral
        };
        assert_eq!(p.stability, expected, "k = {}: {p:?}", field.k);
    }
    hopf[0].clone()
}

#[test]
fn hopf_points_of_fast_oscillations_are_found_and_coefficients_never_guessed() {
    // At any frequency: the Hopf point at μ = 0, the points on either side classified.
    for k in [1.0, 1e8, 1e14] {
        let hb = hopf_of(&VanDerPol { k, a: 1.0 });
        assert!(hb.point.parameter.abs() < 1e-9, "k = {k}: {hb:?}");
    }
    // l₁ = −1/4 at k = 1, a = 1, within its error estimate, and the error is honest.
    let hb = hopf_of(&VanDerPol { k: 1.0, a: 1.0 });
    let (l1, error) = (hb.coefficient.unwrap(), hb.coefficient_error.unwrap());
    assert!((l1 + 0.25).abs() <= error, "l1 = {l1} ± {error}");
    assert!(error < 1e-4, "{error}");
    assert_eq!(hb.criticality.as_deref(), Some("supercritical"));
    // A cubic term too small for the differences to see: undetermined, never the wrong sign.
    for a in [3e-11, -3e-11, 1e-12] {
        let hb = hopf_of(&VanDerPol { k: 1.0, a });
        let (l1, error) = (hb.coefficient.unwrap(), hb.coefficient_error.unwrap());
        let exact = -a / 4.0;
        assert!(
            (l1 - exact).abs() <= error,
            "a = {a}: l1 = {l1} ± {error}, exact {exact}"
        );
        if hb.criticality.as_deref() != Some("undetermined") {
            assert_eq!(l1.signum(), exact.signum(), "a = {a}: {hb:?}");
        }
    }
}

/// ü = G v̇ + u, v̈ = −G u̇ + 1.5 v: two statically unstable modes that a gyroscopic coupling G
/// stabilizes at G = √(2.5 + 2√1.5), where two pairs meet on the imaginary axis.
fn gyroscopic(g: f64) -> DMatrix<f64> {
    DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0, 0.0, 1.0, 0.0, //
            0.0, 0.0, 0.0, 1.0, //
            1.0, 0.0, 0.0, g, //
            0.0, 1.5, -g, 0.0,
        ],
    )
}

fn gyroscopic_derivative(_g: f64) -> DMatrix<f64> {
    let mut d = DMatrix::zeros(4, 4);
    d[(2, 3)] = 1.0;
    d[(3, 2)] = -1.0;
    d
}

#[test]
fn krein_collisions_are_found_in_either_direction() {
    let kc = |field: &Linear, from: f64, to: f64| -> Vec<(SpecialKind, f64)> {
        run(field, from, to, 0.05 * (to - from).signum())
            .special_points
            .iter()
            .filter(|s| s.kind != SpecialKind::EP)
            .map(|s| (s.kind, s.point.parameter))
            .collect()
    };
    let flutter = Linear {
        dim: 4,
        matrix: circulatory,
        derivative: circulatory_derivative,
    };
    let gyro = Linear {
        dim: 4,
        matrix: gyroscopic,
        derivative: gyroscopic_derivative,
    };
    let stabilized = (2.5 + 2.0 * 1.5f64.sqrt()).sqrt();
    for (field, from, to, at) in [
        (&flutter, 0.1, 0.9, 0.5),
        (&flutter, 0.9, 0.1, 0.5),
        (&gyro, 0.5, 4.0, stabilized),
        (&gyro, 4.0, 0.5, stabilized),
    ] {
        let found = kc(field, from, to);
        assert_eq!(found.len(), 1, "{from} → {to}: {found:?}");
        assert_eq!(found[0].0, SpecialKind::KC, "{from} → {to}: {found:?}");
        assert!((found[0].1 - at).abs() < 1e-6, "{from} → {to}: {found:?}");
    }
}
