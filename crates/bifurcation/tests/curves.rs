//! Two-parameter continuation of fold and Hopf curves of the textbook systems in
//! `tests/systems`, against their closed forms: every point on the known curve, and the
//! codimension-two points (BT, ZH, GH, HH; the cusp is in `textbook.rs`) located where they
//! are, with nothing spurious. Each test prints the errors it achieved
//! (`cargo test -- --nocapture`).

use crate::systems;

use bifurcation::{
    ContinuationOptions, Curve, CurveContinuation, CurveEnd, CurveKind, CurveOptions,
    EquilibriumContinuation, SpecialKind, SpecialPoint, VectorField,
};
use systems::{Bautin, BogdanovTakens, Brusselator, DoubleHopf, ZeroHopf};

/// The first special point of `kind` on the branch of equilibria through `x0` as parameter
/// `index` goes from `parameters[index]` to `max`.
fn first_special(
    field: &dyn VectorField,
    parameters: &[f64],
    index: usize,
    x0: &[f64],
    max: f64,
    kind: SpecialKind,
) -> SpecialPoint {
    let branch = EquilibriumContinuation {
        field,
        parameters: parameters.to_vec(),
        index,
    }
    .run(
        x0,
        &ContinuationOptions {
            max,
            max_step: 0.05,
            ..Default::default()
        },
    )
    .expect("the run starts");
    branch
        .special_points
        .into_iter()
        .find(|s| s.kind == kind)
        .unwrap_or_else(|| panic!("no {kind} on the branch"))
}

/// The curve of `kind` through the special point `start` of a run in parameter 0, traced in
/// the direction of increasing parameter 1 (`direction` = 1) or decreasing (−1).
fn trace(
    field: &dyn VectorField,
    parameters: &[f64],
    start: &SpecialPoint,
    kind: CurveKind,
    direction: f64,
    bounds: [(f64, f64); 2],
) -> Curve {
    let mut p = parameters.to_vec();
    p[0] = start.point.parameter;
    CurveContinuation {
        field,
        parameters: p,
        indices: [0, 1],
        kind,
    }
    .run(
        &start.point.state,
        &CurveOptions {
            initial_step: 0.01 * direction,
            max_step: 0.05,
            bounds,
            max_points: 2000,
            ..Default::default()
        },
    )
    .expect("the curve starts")
}

fn kinds(curve: &Curve) -> Vec<SpecialKind> {
    curve.special_points.iter().map(|s| s.kind).collect()
}

/// The worst of `error(point)` over the curve, asserted below `tolerance`.
fn worst_over(
    curve: &Curve,
    tolerance: f64,
    error: impl Fn(&bifurcation::CurvePoint) -> f64,
) -> f64 {
    let mut worst = 0.0f64;
    for p in &curve.points {
        let e = error(p);
        assert!(e <= tolerance, "error {e:.3e} at {p:?}");
        worst = worst.max(e);
    }
    worst
}

/// Brusselator: the Hopf curve b = 1 + a² with ω = a at the equilibrium (a, b/a), always
/// supercritical, so no codimension-two point.
#[test]
fn brusselator_hopf_curve() {
    let field = Brusselator::new();
    let hb = first_special(&field, &[1.0, 1.0], 1, &[1.0, 1.0], 4.0, SpecialKind::HB);
    // Vary a (index 0) and b (index 1): start from the HB found in b, relabelled.
    let start = SpecialPoint {
        point: bifurcation::Point {
            parameter: 1.0,
            ..hb.point.clone()
        },
        ..hb
    };
    for direction in [-1.0, 1.0] {
        let curve = trace(
            &field,
            &[1.0, 2.0],
            &start,
            CurveKind::Hopf,
            direction,
            [(0.3, 2.0), (1.0, 5.0)],
        );
        let worst = worst_over(&curve, 1e-10, |p| {
            let [a, b] = p.parameters;
            let omega = p.frequency.expect("a Hopf curve has ω");
            (b - 1.0 - a * a)
                .abs()
                .max((omega - a).abs())
                .max((p.state[0] - a).abs())
                .max((p.state[1] - b / a).abs())
        });
        eprintln!(
            "Brusselator Hopf curve ({direction:+}): {} points, worst error {worst:.3e}, end {:?}",
            curve.points.len(),
            curve.end
        );
        assert_eq!(curve.end, CurveEnd::Boundary);
        assert!(curve.points.len() > 10);
        assert!(kinds(&curve).is_empty(), "{:?}", curve.special_points);
        assert!(curve.points.iter().all(|p| p.unstable == 0));
    }
}

/// Bogdanov–Takens normal form: the fold curve β₁ = β₂²/4 passes through the BT point (0, 0),
/// where a = 1, b = s; the Hopf curve β₁ = 0, ω = √(−β₂) ends there.
#[test]
fn bogdanov_takens_on_the_fold_and_the_hopf_curve() {
    for s in [-1.0, 1.0] {
        let field = BogdanovTakens::new(s);
        let beta2 = -1.0;
        let x0 = BogdanovTakens::equilibria(-1.0, beta2)[1];
        let hb = first_special(&field, &[-1.0, beta2], 0, &x0, 1.0, SpecialKind::HB);
        let lp = first_special(&field, &[-1.0, beta2], 0, &x0, 1.0, SpecialKind::LP);
        let box_ = [(-1.0, 1.0), (-2.0, 1.0)];

        let fold = trace(&field, &[0.0, beta2], &lp, CurveKind::Fold, 1.0, box_);
        let worst = worst_over(&fold, 1e-10, |p| {
            let [b1, b2] = p.parameters;
            (b1 - BogdanovTakens::fold_beta1(b2))
                .abs()
                .max((p.state[0] + b2 / 2.0).abs())
        });
        assert_eq!(fold.end, CurveEnd::Boundary);
        assert_eq!(kinds(&fold), [SpecialKind::BT], "{:?}", fold.special_points);
        let bt = &fold.special_points[0];
        let coefficient = |name: &str| {
            bt.coefficients
                .iter()
                .find(|(n, _)| n == name)
                .unwrap_or_else(|| panic!("no {name}"))
                .1
                .value
        };
        let (a, b) = (coefficient("a"), coefficient("b"));
        eprintln!(
            "BT (s = {s}) on the fold curve: worst error {worst:.3e}, at {:?}, a = {a}, b = {b}",
            bt.point.parameters
        );
        assert!(
            bt.point.parameters.iter().all(|b| b.abs() <= 1e-8),
            "{bt:?}"
        );
        assert!(
            (a - 1.0).abs() <= 1e-8 && (b - s).abs() <= 1e-8,
            "a = {a}, b = {b}"
        );

        let hopf = trace(&field, &[0.0, beta2], &hb, CurveKind::Hopf, 1.0, box_);
        let worst = worst_over(&hopf, 1e-10, |p| {
            let [b1, b2] = p.parameters;
            let omega = p.frequency.expect("ω");
            b1.abs()
                .max((omega - BogdanovTakens::hopf_omega(b2.min(0.0))).abs())
        });
        let end = hopf.points.last().unwrap();
        eprintln!(
            "BT (s = {s}) ends the Hopf curve: worst error {worst:.3e}, {} points, last {:?}, ω = {:?}",
            hopf.points.len(),
            end.parameters,
            end.frequency
        );
        assert_eq!(hopf.end, CurveEnd::BogdanovTakens);
        assert_eq!(kinds(&hopf), [SpecialKind::BT], "{:?}", hopf.special_points);
        assert!(end.parameters.iter().all(|b| b.abs() <= 1e-8), "{end:?}");
        assert!(end.frequency.unwrap().abs() <= 1e-8);
    }
}

/// Zero-Hopf unfolding: the fold curve β₁ = 0 and the Hopf curve β₁ = −β₂² (x = −β₂, ω = 1)
/// meet at the ZH point (0, 0), found on both.
#[test]
fn zero_hopf_on_the_fold_and_the_hopf_curve() {
    let field = ZeroHopf;
    let beta2 = -0.5;
    let x0 = [1.0, 0.0, 0.0];
    let lp = first_special(&field, &[-1.0, beta2], 0, &x0, 1.0, SpecialKind::LP);
    let hb = first_special(&field, &[-1.0, beta2], 0, &x0, 1.0, SpecialKind::HB);
    assert!((hb.point.parameter + 0.25).abs() <= 1e-10, "{hb:?}");
    let box_ = [(-1.0, 1.0), (-1.0, 0.5)];

    let fold = trace(&field, &[0.0, beta2], &lp, CurveKind::Fold, 1.0, box_);
    let worst = worst_over(&fold, 1e-10, |p| {
        p.parameters[0]
            .abs()
            .max(p.state.iter().fold(0.0, |m: f64, x| m.max(x.abs())))
    });
    assert_eq!(fold.end, CurveEnd::Boundary);
    assert_eq!(kinds(&fold), [SpecialKind::ZH], "{:?}", fold.special_points);
    let zh = &fold.special_points[0].point;
    eprintln!(
        "ZH on the fold curve: worst error {worst:.3e}, at {:?}",
        zh.parameters
    );
    assert!(zh.parameters.iter().all(|b| b.abs() <= 1e-8), "{zh:?}");

    let hopf = trace(&field, &[0.0, beta2], &hb, CurveKind::Hopf, 1.0, box_);
    let worst = worst_over(&hopf, 1e-10, |p| {
        let [b1, b2] = p.parameters;
        (b1 + b2 * b2)
            .abs()
            .max((p.state[0] + b2).abs())
            .max((p.frequency.expect("ω") - 1.0).abs())
    });
    eprintln!(
        "ZH on the Hopf curve: worst error {worst:.3e}, special points {:?}, end {:?}",
        hopf.special_points
            .iter()
            .map(|s| (s.kind, s.point.parameters))
            .collect::<Vec<_>>(),
        hopf.end
    );
    assert_eq!(hopf.end, CurveEnd::Boundary);
    // l₁ changes sign through a pole at ZH (A is singular there): not a GH point.
    assert_eq!(kinds(&hopf), [SpecialKind::ZH], "{:?}", hopf.special_points);
    let zh = &hopf.special_points[0].point;
    assert!(zh.parameters.iter().all(|b| b.abs() <= 1e-8), "{zh:?}");
}

/// Bautin normal form: along the Hopf curve β₁ = 0 (ω = 1) the first Lyapunov coefficient
/// 2β₂ vanishes at the generalized Hopf point β₂ = 0.
#[test]
fn generalized_hopf_on_the_bautin_hopf_curve() {
    let field = Bautin;
    let hb = first_special(&field, &[-1.0, -1.0], 0, &[0.0, 0.0], 1.0, SpecialKind::HB);
    assert!(
        (hb.coefficient.unwrap() + 2.0).abs() <= 1e-10,
        "l1 = 2 beta2: {hb:?}"
    );
    let curve = trace(
        &field,
        &[0.0, -1.0],
        &hb,
        CurveKind::Hopf,
        1.0,
        [(-1.0, 1.0), (-1.5, 1.0)],
    );
    let worst = worst_over(&curve, 1e-10, |p| {
        p.parameters[0]
            .abs()
            .max((p.frequency.expect("ω") - 1.0).abs())
            .max(p.state[0].abs().max(p.state[1].abs()))
    });
    assert_eq!(curve.end, CurveEnd::Boundary);
    assert_eq!(
        kinds(&curve),
        [SpecialKind::GH],
        "{:?}",
        curve.special_points
    );
    let gh = &curve.special_points[0].point;
    eprintln!("GH: worst error {worst:.3e}, at {:?}", gh.parameters);
    assert!(gh.parameters.iter().all(|b| b.abs() <= 1e-8), "{gh:?}");
}

/// Two uncoupled Hopf oscillators: along the Hopf curve μ₁ = 0 of the first (ω = 1) the second
/// pair crosses the axis at μ₂ = 0, a double Hopf point.
#[test]
fn double_hopf_on_a_hopf_curve() {
    let field = DoubleHopf;
    let hb = first_special(&field, &[-1.0, -0.5], 0, &[0.0; 4], 1.0, SpecialKind::HB);
    let curve = trace(
        &field,
        &[0.0, -0.5],
        &hb,
        CurveKind::Hopf,
        1.0,
        [(-1.0, 1.0), (-1.0, 0.5)],
    );
    let worst = worst_over(&curve, 1e-10, |p| {
        p.parameters[0]
            .abs()
            .max((p.frequency.expect("ω") - DoubleHopf::OMEGA[0]).abs())
    });
    assert_eq!(curve.end, CurveEnd::Boundary);
    assert_eq!(
        kinds(&curve),
        [SpecialKind::HH],
        "{:?}",
        curve.special_points
    );
    let hh = &curve.special_points[0].point;
    eprintln!("HH: worst error {worst:.3e}, at {:?}", hh.parameters);
    assert!(hh.parameters.iter().all(|b| b.abs() <= 1e-8), "{hh:?}");
    // Beyond it the second pair is unstable.
    assert_eq!(curve.points.last().unwrap().unstable, 2);
}
