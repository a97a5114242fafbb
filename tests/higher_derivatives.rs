//! Exact second and third derivatives B(u, v) = D²f[u, v] and C(u, v, w) = D³f[u, v, w]
//! (hyper-dual numbers on a tape of the simplified equations, `slosh_model::higher`):
//! against central differences of the exact Jacobian and of B at random points of every
//! registered model; and the first Lyapunov coefficient of the van der Pol oscillator written
//! as a mechanical spec, l₁ = −1/4 (⟨q, q⟩ = 1, ω = 1: Kuznetsov's formula by hand, the cubic
//! term −x²ẋ alone contributing), and l₁ = −c/4 for a cubic damping c down to 1e-12, where
//! nested differences (an absolute floor near 1e-10) lose the sign. The tapes a compiled model
//! reads (written when it was generated) are those its spec derives to at run time.

use bifurcation::VectorField;
use nalgebra::{DMatrix, DVector};
use slosh_model::{Model, ModelField, RuntimeModel, models};
use slosh_suite::{Rng, random_parameters};

fn random_state(model: &dyn Model, rng: &mut Rng) -> Vec<f64> {
    let mut y = vec![0.0; model.info().ny()];
    for (position, velocity) in model.info().state_layout() {
        if let Some(k) = position {
            y[k] = rng.uniform(-1.5, 1.5);
        }
        y[velocity] = rng.uniform(-2.0, 2.0);
    }
    y
}

/// J(y)·v by the exact Jacobian.
fn jacobian_times(field: &ModelField, y: &[f64], p: &[f64], v: &[f64]) -> DVector<f64> {
    let n = y.len();
    let mut jy = DMatrix::zeros(n, n);
    let mut f = vec![0.0; n];
    field.jacobian(y, p, &mut f, &mut jy).expect("Jacobian");
    jy * DVector::from_column_slice(v)
}

fn shifted(y: &[f64], u: &[f64], h: f64) -> Vec<f64> {
    y.iter().zip(u).map(|(a, b)| a + h * b).collect()
}

fn relative(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / (1.0 + b.amax())
}

#[test]
fn b_and_c_match_differences_of_the_exact_jacobian_for_every_model() {
    for &model in models() {
        let field = ModelField::new(model);
        assert!(field.exact_higher_derivatives(), "{}", model.info().name);
        let mut rng = Rng::new(13);
        for _ in 0..10 {
            let p = random_parameters(model, &mut rng);
            let y = random_state(model, &mut rng);
            let n = y.len();
            let [u, v, w] = [0, 1, 2].map(|_| rng.vector(n, -1.0, 1.0));
            let b = field.hessian_product(&y, &p, &u, &v).unwrap();
            let h = 1e-5;
            let difference = (jacobian_times(&field, &shifted(&y, &u, h), &p, &v)
                - jacobian_times(&field, &shifted(&y, &u, -h), &p, &v))
                / (2.0 * h);
            let name = model.info().name;
            assert!(
                relative(&b, &difference) < 1e-6,
                "{name}: B {b} against {difference}"
            );
            let swapped = field.hessian_product(&y, &p, &v, &u).unwrap();
            assert!(relative(&b, &swapped) < 1e-12, "{name}: B not symmetric");
            let c = field.third_derivative(&y, &p, &u, &v, &w).unwrap();
            let difference = (field
                .hessian_product(&shifted(&y, &w, h), &p, &u, &v)
                .unwrap()
                - field
                    .hessian_product(&shifted(&y, &w, -h), &p, &u, &v)
                    .unwrap())
                / (2.0 * h);
            assert!(
                relative(&c, &difference) < 1e-6,
                "{name}: C {c} against {difference}"
            );
            let swapped = field.third_derivative(&y, &p, &w, &u, &v).unwrap();
            assert!(relative(&c, &swapped) < 1e-12, "{name}: C not symmetric");
        }
    }
}

/// The derivatives of ∂f/∂y and ∂f/∂p along a direction (dual numbers through M, F and the
/// residual's Jacobians): against central differences of the exact Jacobians, and their
/// ∂f/∂y part against B(u, eₖ) column by column.
#[test]
fn jacobians_along_a_direction_match_differences_and_b_for_every_model() {
    for &model in models() {
        let field = ModelField::new(model);
        let name = model.info().name;
        let mut rng = Rng::new(29);
        for _ in 0..10 {
            let p = random_parameters(model, &mut rng);
            let y = random_state(model, &mut rng);
            let n = y.len();
            let u = rng.vector(n, -1.0, 1.0);
            let (djy, djp) = field.jacobians_along(&y, &p, &u).unwrap();
            let h = 1e-5;
            let jacobians = |y: &[f64]| {
                let (mut jy, mut jp) = (DMatrix::zeros(n, n), DMatrix::zeros(n, p.len()));
                let mut f = vec![0.0; n];
                field.jacobians(y, &p, &mut f, &mut jy, &mut jp).unwrap();
                (jy, jp)
            };
            let (plus, minus) = (
                jacobians(&shifted(&y, &u, h)),
                jacobians(&shifted(&y, &u, -h)),
            );
            let close = |a: &DMatrix<f64>, b: &DMatrix<f64>| (a - b).amax() / (1.0 + b.amax());
            let dy = (&plus.0 - &minus.0) / (2.0 * h);
            let dp = (&plus.1 - &minus.1) / (2.0 * h);
            assert!(
                close(&djy, &dy) < 1e-6,
                "{name}: D(df/dy)[u] {djy} against {dy}"
            );
            assert!(
                close(&djp, &dp) < 1e-6,
                "{name}: D(df/dp)[u] {djp} against {dp}"
            );
            for k in 0..n {
                let mut e = vec![0.0; n];
                e[k] = 1.0;
                let b = field.hessian_product(&y, &p, &u, &e).unwrap();
                let column = DVector::from_iterator(n, djy.column(k).iter().copied());
                assert!(
                    relative(&column, &b) < 1e-12,
                    "{name}: column {k} against B(u, e)"
                );
            }
        }
    }
}

/// A model without parameters (and with an ignorable coordinate) has derivatives along a
/// direction, with an empty ∂f/∂p part: against differences of its exact Jacobian.
#[test]
fn jacobians_along_a_direction_of_a_model_without_parameters() {
    let text = r#"[coordinates]
x = {}
s = {}

[energy]
T = "0.5*dt(x).powi(2) + 0.5*dt(s).powi(2) + 0.1*dt(s)*dt(x)*cos(x)"
V = "1 - cos(x)"

[forces]
x = "-0.2*dt(x)"
s = "-0.3*dt(s)"
"#;
    let model =
        RuntimeModel::from_text("free.toml", "free", text).unwrap_or_else(|e| panic!("{e}"));
    let field = ModelField::new(&model);
    let n = model.info().ny();
    assert_eq!(model.info().parameters.len(), 0);
    let y: Vec<f64> = (0..n).map(|i| 0.3 + 0.2 * i as f64).collect();
    let u: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
    let (djy, djp) = field.jacobians_along(&y, &[], &u).unwrap();
    assert_eq!(djp.shape(), (n, 0));
    let h = 1e-5;
    let jacobian = |y: &[f64]| {
        let mut jy = DMatrix::zeros(n, n);
        field.jacobian(y, &[], &mut vec![0.0; n], &mut jy).unwrap();
        jy
    };
    let dy = (jacobian(&shifted(&y, &u, h)) - jacobian(&shifted(&y, &u, -h))) / (2.0 * h);
    let error = (&djy - &dy).amax() / (1.0 + dy.amax());
    assert!(error < 1e-6, "D(df/dy)[u] {djy} against {dy}");
}

/// ẍ + x = μẋ − c x² ẋ as a spec read at run time.
fn van_der_pol(c: f64) -> RuntimeModel {
    let text = format!(
        r#"[coordinates]
x = {{}}

[parameters]
mu = {{ default = 0.0 }}

[energy]
T = "0.5*dt(x).powi(2)"
V = "0.5*x.powi(2)"

[forces]
x = "mu*dt(x) - {c:e}*x.powi(2)*dt(x)"
"#
    );
    RuntimeModel::from_text("vdp.toml", "vdp", &text).unwrap_or_else(|e| panic!("{e}"))
}

fn lyapunov(model: &RuntimeModel) -> bifurcation::Estimate {
    let field = ModelField::new(model);
    let (x, p) = ([0.0, 0.0], [0.0]);
    let mut jx = DMatrix::zeros(2, 2);
    field.jacobian(&x, &p, &mut [0.0; 2], &mut jx).unwrap();
    bifurcation::normal_forms::hopf(&field, &x, &p, &jx, 1.0).unwrap()
}

#[test]
fn the_van_der_pol_oscillator_has_l1_of_minus_a_quarter() {
    let l1 = lyapunov(&van_der_pol(1.0));
    assert!((l1.value + 0.25).abs() < 1e-12, "{l1:?}");
    assert!(l1.error < 1e-12, "{l1:?}");
}

#[test]
fn l1_keeps_its_sign_and_size_down_to_a_damping_of_1e_minus_12() {
    for c in [1e-3, 1e-6, 1e-9, 1e-12] {
        let l1 = lyapunov(&van_der_pol(c));
        assert!(l1.decided() && l1.value < 0.0, "c = {c:e}: {l1:?}");
        assert!(
            (l1.value / (-c / 4.0) - 1.0).abs() < 1e-10,
            "c = {c:e}: {l1:?}"
        );
    }
}

/// Every output of `a` and `b` at the same inputs, bit for bit.
fn same_values(a: &lagrange_derive::tape::Tape, b: &lagrange_derive::tape::Tape, rng: &mut Rng) {
    assert_eq!((a.inputs(), a.outputs()), (b.inputs(), b.outputs()));
    assert_eq!(a.ops().len(), b.ops().len());
    let inputs: Vec<f64> = (0..a.inputs()).map(|_| rng.uniform(-1.5, 1.5)).collect();
    let (mut out_a, mut out_b) = (vec![0.0; a.outputs()], vec![0.0; b.outputs()]);
    a.eval(&inputs, &mut Vec::new(), &mut out_a);
    b.eval(&inputs, &mut Vec::new(), &mut out_b);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&out_a), bits(&out_b));
}

#[test]
fn the_tapes_written_at_generation_are_those_the_spec_derives_to_now() {
    let mut rng = Rng::new(41);
    for model in models() {
        let info = model.info();
        let equations =
            lagrange_derive::derive_model(info.spec_file, info.spec, info.spec_text, info.name)
                .expect("the spec derives");
        let derived = lagrange_derive::model_tapes::ModelTapes::new(
            &lagrange_derive::factor::for_code(&equations),
        )
        .expect("tapes");
        let read = model
            .higher_derivatives()
            .expect("a compiled model has its tapes");
        same_values(read.tape(), &derived.mass_forcing, &mut rng);
        same_values(read.residual_tape(), &derived.residual, &mut rng);
        assert_eq!(read.dim(), info.ny(), "{}", info.name);
    }
}
