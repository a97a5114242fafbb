//! Continuation of the paper's model: the static instability of the trivial equilibrium is a
//! branch point at S = 0 (eq. 20), ε* = k̄/(k̄ + λβ).

use bifurcation::{ContinuationOptions, EquilibriumContinuation, SpecialKind};
use slosh_model::{ModelField, find};
use slosh_suite::nontrivial_theta;

#[test]
fn trivial_branch_loses_stability_at_the_critical_slosh_mass_fraction() {
    let model = find("slosh_vehicle").unwrap();
    let info = model.info();
    let field = ModelField::new(model);
    let mut p = info.defaults();
    let eps = info.parameter_index("eps").unwrap();
    p[eps] = 0.05;
    let continuation = EquilibriumContinuation {
        field: &field,
        parameters: p.clone(),
        index: eps,
    };
    let options = ContinuationOptions {
        min: 0.05,
        max: 0.6,
        initial_step: 0.01,
        max_step: 0.02,
        ..Default::default()
    };
    let branch = continuation.run(&[0.0; 6], &options).unwrap();
    let (kbar, lambda, beta) = (
        p[info.parameter_index("kbar").unwrap()],
        p[info.parameter_index("lambda").unwrap()],
        p[info.parameter_index("beta").unwrap()],
    );
    let critical = kbar / (kbar + lambda * beta);
    assert!((critical - 0.2538071066).abs() < 1e-10);
    let kinds: Vec<SpecialKind> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(
        kinds,
        [SpecialKind::BP, SpecialKind::EP],
        "{:#?}",
        branch.special_points
    );
    let bp = &branch.special_points[0];
    let error = (bp.point.parameter - critical).abs() / critical;
    assert!(
        error < 1e-11,
        "BP at {} vs {critical}: relative error {error:e}",
        bp.point.parameter
    );
    assert!(bp.point.state.iter().all(|x| x.abs() < 1e-12));
    assert_eq!(bp.criticality.as_deref(), Some("supercritical"), "{bp:?}");
    // Stable before, one unstable eigenvalue after.
    for point in &branch.points {
        let expected = usize::from(point.parameter > critical);
        assert_eq!(
            point.unstable, expected,
            "at eps = {}: {:?}",
            point.parameter, point.eigenvalues
        );
    }
}

#[test]
fn switching_at_the_branch_point_follows_the_tumbled_equilibrium() {
    let model = find("slosh_vehicle").unwrap();
    let info = model.info();
    let field = ModelField::new(model);
    let mut p = info.defaults();
    let eps = info.parameter_index("eps").unwrap();
    p[eps] = 0.2;
    let continuation = EquilibriumContinuation {
        field: &field,
        parameters: p.clone(),
        index: eps,
    };
    let options = ContinuationOptions {
        min: 0.2,
        max: 0.3,
        initial_step: 0.01,
        max_step: 0.02,
        ..Default::default()
    };
    let trivial = continuation.run(&[0.0; 6], &options).unwrap();
    let bp = trivial
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::BP)
        .expect("a branch point");
    let switched = continuation
        .switch_branch(bp, &options, &mut |_| {})
        .unwrap();
    let end = switched.points.last().unwrap();
    assert!(
        (end.parameter - 0.3).abs() < 1e-14,
        "ends at the bound, not {}",
        end.parameter
    );
    let theta = end.state[info.state_index("theta").unwrap()];
    let phi = end.state[info.state_index("phi").unwrap()];
    let expected = nontrivial_theta(0.3, 10.0, 19.6, 1.5);
    assert!((expected - 1.1501700950).abs() < 1e-9);
    assert!(
        (theta - expected).abs() < 1e-10,
        "theta = {theta}, expected {expected}"
    );
    assert!((phi + theta).abs() < 1e-10, "phi = {phi} should be -theta");
    assert!(
        end.stable,
        "the tumbled equilibrium is stable: {:?}",
        end.eigenvalues
    );
    assert!(
        switched
            .points
            .iter()
            .skip(1)
            .all(|pt| pt.stable && pt.parameter > bp.point.parameter)
    );
}

/// S of eq. (20).
fn static_factor(eps: f64, beta: f64, kbar: f64, lambda: f64) -> f64 {
    kbar - eps * lambda * beta / (1.0 - eps)
}

#[test]
fn stability_boundaries_in_eps_beta_lie_on_s_equal_zero() {
    use bifurcation::{CurveContinuation, CurveEnd, CurveKind, CurveOptions};
    let model = find("slosh_vehicle").unwrap();
    let info = model.info();
    let field = ModelField::new(model);
    let (eps, beta, kbar) = (
        info.parameter_index("eps").unwrap(),
        info.parameter_index("beta").unwrap(),
        info.parameter_index("kbar").unwrap(),
    );
    for k in [5.0, 10.0, 15.0, 20.0] {
        let mut p = info.defaults();
        p[kbar] = k;
        p[eps] = 0.01;
        let continuation = EquilibriumContinuation {
            field: &field,
            parameters: p.clone(),
            index: eps,
        };
        let options = ContinuationOptions {
            min: 0.01,
            max: 0.95,
            max_step: 0.05,
            ..Default::default()
        };
        let branch = continuation.run(&[0.0; 6], &options).unwrap();
        let bp = branch
            .special_points
            .iter()
            .find(|s| s.kind == SpecialKind::BP)
            .expect("a branch point");
        p[eps] = bp.point.parameter;
        let curve = CurveContinuation {
            field: &field,
            parameters: p.clone(),
            indices: [eps, beta],
            kind: CurveKind::BranchPoint,
        };
        let bounds = [(0.0, 0.95), (0.05, 4.0)];
        let mut points = Vec::new();
        let mut first_end = None;
        for direction in [1.0, -1.0] {
            let options = CurveOptions {
                initial_step: 0.02 * direction,
                max_step: 0.1,
                bounds,
                ..Default::default()
            };
            let c = curve.run(&bp.point.state, &options).unwrap();
            assert_eq!(c.end, CurveEnd::Boundary, "{:?}", c.end);
            first_end.get_or_insert(c.points.last().unwrap().parameters);
            points.extend(c.points);
        }
        assert!(points.len() > 20, "{} points", points.len());
        let mut worst: f64 = 0.0;
        for pt in &points {
            let [e, b] = pt.parameters;
            worst = worst.max(static_factor(e, b, k, 19.6).abs() / k);
        }
        assert!(worst < 1e-10, "kbar = {k}: max |S|/kbar = {worst:e}");
        // Both ends lie on the boundary of the box (the curve crosses it).
        let on_boundary = |q: [f64; 2]| {
            (0..2).any(|j| (q[j] - bounds[j].0).abs() < 1e-12 || (q[j] - bounds[j].1).abs() < 1e-12)
        };
        let ends = [first_end.expect("set"), points.last().unwrap().parameters];
        for end in ends {
            assert!(
                on_boundary(end),
                "kbar = {k}: the curve ends inside the box at {end:?}"
            );
        }
    }
}
