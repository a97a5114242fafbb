//! Numerical edge cases, each with the behaviour it must have (docs/reliability.md): a finite
//! answer or a clear error, never NaN, a panic or a silently wrong branch.

use bifurcation::{ContinuationOptions, EquilibriumContinuation, SpecialKind, StartError};
use nalgebra::{Complex, DMatrix};
use slosh_model::{
    EvalError, Model, ModelField, Output, SimulationOptions, find, linearize, simulate,
    steady_state,
};

/// ε* = k̄/(k̄ + λβ) at the baseline (S = 0 in eq. 20).
fn critical_fraction() -> f64 {
    let b = slosh_model::paper::BASELINE;
    b.kbar / (b.kbar + b.lambda * b.beta)
}

fn paper() -> &'static dyn Model {
    find("slosh_vehicle").unwrap()
}

fn with(model: &dyn Model, changes: &[(&str, f64)]) -> Vec<f64> {
    let info = model.info();
    let mut p = info.defaults();
    for (name, value) in changes {
        p[info.parameter_index(name).unwrap()] = *value;
    }
    p
}

fn eigenvalues(model: &dyn Model, p: &[f64], y: &[f64]) -> Vec<Complex<f64>> {
    let n = y.len();
    let (mut f, mut j) = (vec![0.0; n], DMatrix::zeros(n, n));
    model.jacobians(y, p, &mut f, &mut j, None).unwrap();
    let mut e: Vec<Complex<f64>> = bifurcation::eigenvalues(&j).unwrap().eigenvalues;
    e.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    e
}

fn trivial_branch(
    p: Vec<f64>,
    options: &ContinuationOptions,
) -> Result<bifurcation::Branch, StartError> {
    let model = paper();
    let field = ModelField::new(model);
    let index = model.info().parameter_index("eps").unwrap();
    EquilibriumContinuation {
        field: &field,
        parameters: p,
        index,
    }
    .run(&[0.0; 6], options)
}

#[test]
fn a_slosh_mass_fraction_near_one_gives_finite_values_or_a_singular_mass_error() {
    let model = paper();
    let y = [0.01, -0.02, 0.1, 0.3, -0.2, -0.4];
    for eps in [
        0.9,
        0.99,
        0.999999,
        1.0 - 1e-12,
        1.0 - 1e-15,
        1.0 - f64::EPSILON / 2.0,
    ] {
        let p = with(model, &[("eps", eps)]);
        let mut f = [0.0; 6];
        match model.rhs(&y, &p, &mut f) {
            Ok(()) => assert!(f.iter().all(|v| v.is_finite()), "eps = {eps}: {f:?}"),
            Err(e) => assert!(
                matches!(e, EvalError::SingularMass | EvalError::NonFinite),
                "eps = {eps}: {e}"
            ),
        }
    }
    // ε = 1 itself is outside the model.
    let p = with(model, &[("eps", 1.0)]);
    let e = model.info().check_parameters(&p).unwrap_err().to_string();
    assert!(e.contains("eps") && e.contains("[0, 1)"), "{e}");
}

#[test]
fn the_decoupled_limit_eps_zero_has_the_vehicles_and_the_pendulums_own_eigenvalues() {
    let model = paper();
    let p = with(model, &[("eps", 0.0)]);
    let get = |name: &str| p[model.info().parameter_index(name).unwrap()];
    let (rho, kbar, lambda) = (get("rho"), get("kbar"), get("lambda"));
    let (cz, cx, ctheta, cphi) = (get("cz"), get("cx"), get("ctheta"), get("cphi"));
    // At ε = 0 the pendulum is driven by the vehicle but does not act back: the eigenvalues
    // are those of the translations (−c̄z, −c̄x), of the pitch ρ²s² + c̄θ s + k̄ and of the
    // pendulum s² + c̄φ s + λ.
    let roots = |a: f64, b: f64, c: f64| {
        let d = Complex::new(b * b - 4.0 * a * c, 0.0).sqrt();
        [(-b + d) / (2.0 * a), (-b - d) / (2.0 * a)]
    };
    let mut expected = vec![Complex::new(-cz, 0.0), Complex::new(-cx, 0.0)];
    expected.extend(roots(rho * rho, ctheta, kbar));
    expected.extend(roots(1.0, cphi, lambda));
    expected.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    let computed = eigenvalues(model, &p, &[0.0; 6]);
    for (a, b) in computed.iter().zip(&expected) {
        assert!((a - b).norm() < 1e-10, "{computed:?} vs {expected:?}");
    }
    // With β = 0 exactly, S = k̄ for every ε: no branch point anywhere in ε.
    let branch = trivial_branch(
        with(model, &[("beta", 0.0), ("eps", 0.0)]),
        &ContinuationOptions {
            min: 0.0,
            max: 0.95,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        branch
            .special_points
            .iter()
            .all(|s| s.kind == SpecialKind::EP)
    );
    assert!(branch.points.iter().all(|pt| pt.stable));
}

#[test]
fn undamped_pitch_and_slosh_give_no_spurious_hopf_point() {
    // The pitch and slosh modes without damping stay on (or a hair off) the imaginary axis
    // all along the branch: the only special point is the branch point at S = 0.
    let model = paper();
    let p = with(model, &[("ctheta", 0.0), ("cphi", 0.0), ("eps", 0.05)]);
    let branch = trivial_branch(
        p,
        &ContinuationOptions {
            min: 0.05,
            max: 0.6,
            ..Default::default()
        },
    )
    .unwrap();
    let kinds: Vec<SpecialKind> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [SpecialKind::BP, SpecialKind::EP], "{kinds:?}");
    let critical = critical_fraction();
    assert!((branch.special_points[0].point.parameter - critical).abs() < 1e-10);
}

#[test]
fn a_branch_of_non_isolated_equilibria_is_an_error_not_a_branch_without_special_points() {
    // No damping at all: the undamped translations make every equilibrium one of a continuum
    // (any drift velocity), the Jacobian is singular everywhere and the branch point at S = 0
    // would pass unseen.
    let model = paper();
    let p = with(
        model,
        &[
            ("cz", 0.0),
            ("cx", 0.0),
            ("ctheta", 0.0),
            ("cphi", 0.0),
            ("eps", 0.05),
        ],
    );
    let e = trivial_branch(
        p,
        &ContinuationOptions {
            min: 0.05,
            max: 0.6,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, StartError::NotIsolated { .. }), "{e}");
    assert!(e.to_string().contains("not isolated"), "{e}");
}

#[test]
fn extreme_scales_of_mass_and_length_leave_the_eigenvalues_unchanged() {
    // Scaling every mass by M and every length by L (with g by L, so that g/l stays) changes
    // no time scale: the eigenvalues at the trim must not move, over twelve decades.
    let model = find("slosh_vehicle.dimensional").unwrap();
    let info = model.info();
    let base = info.defaults();
    let reference = eigenvalues(model, &base, &[0.0; 6]);
    for (mass, length) in [
        (1e-6, 1.0),
        (1e6, 1.0),
        (1.0, 1e-6),
        (1.0, 1e6),
        (1e6, 1e-6),
        (1e-6, 1e6),
    ] {
        let mut p = base.clone();
        for (k, parameter) in info.parameters.iter().enumerate() {
            let factor = match parameter.name {
                "m0" | "m" | "c_z" | "c_x" => mass,
                "R" | "l" | "b" | "g" => length,
                "k" | "c_theta" | "c_phi" => mass * length * length,
                "F_z" | "F_x" => mass * length,
                "M" => mass * length * length,
                _ => 1.0,
            };
            p[k] *= factor;
        }
        let scaled = eigenvalues(model, &p, &[0.0; 6]);
        let error = scaled
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).norm() / (1.0 + b.norm()))
            .fold(0.0f64, f64::max);
        // Measured: 1e-14 for every mass scale and for long lengths; 4e-8 at lengths ×1e-6
        // and 1.5e-7 with masses ×1e6 as well: the mass matrix's condition number grows as
        // 1/L² (translations against rotations), and rounding with it.
        let tolerance = if length == 1.0 { 1e-12 } else { 1e-6 };
        assert!(
            error < tolerance,
            "mass ×{mass}, length ×{length}: {scaled:?} vs {reference:?}"
        );
    }
}

#[test]
fn non_finite_input_is_an_error_everywhere() {
    let model = paper();
    let p = model.info().defaults();
    let mut f = [0.0; 6];
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let y = [0.0, 0.0, bad, 0.0, 0.0, 0.0];
        assert!(model.rhs(&y, &p, &mut f).is_err(), "rhs at theta = {bad}");
        let mut q = p.clone();
        q[0] = bad;
        assert!(model.info().check_parameters(&q).is_err(), "eps = {bad}");
        assert!(
            steady_state(model, &p, &y).is_err(),
            "steady state from theta = {bad}"
        );
        let options = SimulationOptions {
            t_end: 1.0,
            output: Output::Steps,
            ..Default::default()
        };
        assert!(
            simulate(model, &p, &y, &options).is_err(),
            "simulation from theta = {bad}"
        );
        assert!(
            linearize(model, &p, &y).is_err(),
            "linearization at theta = {bad}"
        );
        let field = ModelField::new(model);
        let start = EquilibriumContinuation {
            field: &field,
            parameters: p.clone(),
            index: 0,
        }
        .run(
            &y,
            &ContinuationOptions {
                min: 0.05,
                max: 0.6,
                ..Default::default()
            },
        );
        assert!(start.is_err(), "continuation from theta = {bad}");
    }
}

#[test]
fn a_continuation_started_off_the_branch_lands_on_an_equilibrium_or_says_so() {
    let model = paper();
    let field = ModelField::new(model);
    let p = with(model, &[("eps", 0.05)]);
    let run = |theta: f64| {
        EquilibriumContinuation {
            field: &field,
            parameters: p.clone(),
            index: 0,
        }
        .run(
            &[0.0, 0.0, theta, 0.0, -theta, 0.0],
            &ContinuationOptions {
                min: 0.05,
                max: 0.6,
                ..Default::default()
            },
        )
    };
    // From a guess off the branch, Newton lands on an equilibrium: every point has f = 0.
    let branch = run(0.5).unwrap();
    for pt in &branch.points {
        let mut q = p.clone();
        q[0] = pt.parameter;
        let mut f = [0.0; 6];
        model.rhs(&pt.state, &q, &mut f).unwrap();
        assert!(
            f.iter().all(|v| v.abs() < 1e-9),
            "not an equilibrium at eps = {}: {f:?}",
            pt.parameter
        );
    }
    // From a guess where Newton cannot converge, a start error that says so.
    let e = run(1e6).unwrap_err();
    assert!(matches!(e, StartError::NoEquilibrium(_)), "{e}");
}

#[test]
fn a_step_forced_too_large_neither_jumps_branches_nor_skips_the_branch_point() {
    let options = ContinuationOptions {
        initial_step: 0.5,
        max_step: 5.0,
        min: 0.05,
        max: 0.6,
        ..Default::default()
    };
    let branch = trivial_branch(with(paper(), &[("eps", 0.05)]), &options).unwrap();
    let critical = critical_fraction();
    let bp: Vec<_> = branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::BP)
        .collect();
    assert_eq!(bp.len(), 1);
    assert!((bp[0].point.parameter - critical).abs() < 1e-10);
    // Every point on the trivial branch, whatever the step.
    assert!(
        branch
            .points
            .iter()
            .all(|pt| pt.state.iter().all(|x| x.abs() < 1e-10))
    );
}
