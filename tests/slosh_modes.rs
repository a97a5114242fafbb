//! Vehicles with several slosh modes (`slosh_vehicle_2modes`, `slosh_vehicle_3modes`, written
//! by `slosh-templates`): the paper's model when the extra masses vanish, and stability
//! boundaries from continuation on the closed form S_N = 0 (docs/slosh-modes.md).

use bifurcation::{
    ContinuationOptions, CurveContinuation, CurveEnd, CurveKind, CurveOptions,
    EquilibriumContinuation, SpecialKind,
};
use nalgebra::DMatrix;
use slosh_model::{Model, ModelField, find};
use slosh_suite::{Rng, random_parameters};

fn model(modes: usize) -> &'static dyn Model {
    find(&format!("slosh_vehicle_{modes}modes")).expect("the multi-mode models are registered")
}

fn index(model: &dyn Model, name: &str) -> usize {
    model.info().parameter_index(name).unwrap()
}

/// S_N = k̄ − λ Σ εᵢβᵢ / (1 − Σ εᵢ), typed from its derivation in docs/slosh-modes.md.
fn static_factor(model: &dyn Model, p: &[f64], modes: usize) -> f64 {
    let get = |name: &str| p[index(model, name)];
    let (mut moment, mut fraction) = (0.0, 0.0);
    for i in 1..=modes {
        moment += get(&format!("eps{i}")) * get(&format!("beta{i}"));
        fraction += get(&format!("eps{i}"));
    }
    get("kbar") - get("lambda") * moment / (1.0 - fraction)
}

#[test]
fn the_checked_in_specs_are_the_templates_output() {
    for modes in [2, 3, 4] {
        let path = format!(
            "{}/crates/slosh-model/models/slosh_vehicle_{modes}modes.toml",
            env!("CARGO_MANIFEST_DIR")
        );
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text == slosh_templates::slosh_modes(modes),
            "{path} differs from `slosh-templates modes {modes}`: regenerate it"
        );
    }
}

#[test]
fn without_the_extra_masses_the_model_is_the_papers() {
    let paper = find("slosh_vehicle").unwrap();
    let pi = paper.info();
    let mut rng = Rng::new(11);
    for modes in [2, 3, 4] {
        let multi = model(modes);
        let mi = multi.info();
        for _ in 0..50 {
            let p1 = random_parameters(paper, &mut rng);
            let mut p = random_parameters(multi, &mut rng);
            for (k, parameter) in pi.parameters.iter().enumerate() {
                let name = match parameter.name {
                    "eps" | "beta" | "cphi" => format!("{}1", parameter.name),
                    other => other.to_string(),
                };
                p[index(multi, &name)] = p1[k];
            }
            for i in 2..=modes {
                p[index(multi, &format!("eps{i}"))] = 0.0;
            }
            // The paper's states, then the extra pendulums' (at random: they must not matter).
            let mut y = rng.vector(mi.ny(), -1.0, 1.0);
            let y1: Vec<f64> = y[..pi.ny()].to_vec();
            y[..pi.ny()].copy_from_slice(&y1);
            let (mut f, mut j) = (vec![0.0; mi.ny()], DMatrix::zeros(mi.ny(), mi.ny()));
            multi.jacobians(&y, &p, &mut f, &mut j, None).unwrap();
            let (mut f1, mut j1) = (vec![0.0; pi.ny()], DMatrix::zeros(pi.ny(), pi.ny()));
            paper.jacobians(&y1, &p1, &mut f1, &mut j1, None).unwrap();
            for r in 0..pi.ny() {
                let scale = f1[r].abs().max(1.0);
                assert!(
                    (f[r] - f1[r]).abs() < 1e-12 * scale,
                    "{modes} modes, f[{r}]: {} vs {}",
                    f[r],
                    f1[r]
                );
                for c in 0..mi.ny() {
                    let expected = if c < pi.ny() { j1[(r, c)] } else { 0.0 };
                    let scale = expected.abs().max(1.0);
                    assert!(
                        (j[(r, c)] - expected).abs() < 1e-12 * scale,
                        "{modes} modes, J[{r},{c}]: {} vs {expected}",
                        j[(r, c)]
                    );
                }
            }
        }
    }
}

#[test]
fn the_derived_static_factor_is_the_closed_form() {
    let mut rng = Rng::new(5);
    for modes in [2, 3, 4] {
        let m = model(modes);
        let s = m
            .info()
            .derived
            .iter()
            .position(|d| d.name == "S")
            .expect("S is derived");
        for _ in 0..100 {
            let p = random_parameters(m, &mut rng);
            let derived = m.derived_parameters(&p).unwrap()[s];
            let closed = static_factor(m, &p, modes);
            assert!((derived - closed).abs() < 1e-12 * closed.abs().max(1.0));
        }
    }
}

/// The branch point of the trivial state in `first`, then the branch-point curve through
/// (`first`, `second`) to the edges of `bounds`.
fn boundary(
    m: &dyn Model,
    mut p: Vec<f64>,
    first: &str,
    second: &str,
    bounds: [(f64, f64); 2],
) -> (f64, Vec<[f64; 2]>) {
    let field = ModelField::new(m);
    let (i, j) = (index(m, first), index(m, second));
    p[i] = bounds[0].0;
    let branch = EquilibriumContinuation {
        field: &field,
        parameters: p.clone(),
        index: i,
    }
    .run(
        &vec![0.0; m.info().ny()],
        &ContinuationOptions {
            min: bounds[0].0,
            max: bounds[0].1,
            max_step: 0.02,
            ..Default::default()
        },
    )
    .unwrap();
    let bp = branch
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::BP)
        .expect("a branch point");
    p[i] = bp.point.parameter;
    let curve = CurveContinuation {
        field: &field,
        parameters: p,
        indices: [i, j],
        kind: CurveKind::BranchPoint,
    };
    let mut points = Vec::new();
    for direction in [1.0, -1.0] {
        let options = CurveOptions {
            initial_step: 0.02 * direction,
            max_step: 0.05,
            bounds,
            ..Default::default()
        };
        let c = curve.run(&bp.point.state, &options).unwrap();
        assert_eq!(c.end, CurveEnd::Boundary, "{}: {:?}", m.info().name, c.end);
        points.extend(c.points.iter().map(|q| q.parameters));
    }
    (bp.point.parameter, points)
}

#[test]
fn boundaries_of_two_and_three_modes_lie_on_the_closed_form() {
    for modes in [2, 3, 4] {
        let m = model(modes);
        let defaults = m.info().defaults();
        let get = |name: &str| defaults[index(m, name)];
        let others: f64 = (2..=modes).map(|i| get(&format!("eps{i}"))).sum();
        let others_moment: f64 = (2..=modes)
            .map(|i| get(&format!("eps{i}")) * get(&format!("beta{i}")))
            .sum();
        // S_N = 0 solved for ε₁ at the defaults.
        let (kbar, lambda) = (get("kbar"), get("lambda"));
        let closed =
            (kbar * (1.0 - others) - lambda * others_moment) / (kbar + lambda * get("beta1"));
        let bounds = [(0.01, 0.95 - others), (0.05, 4.0)];
        let (critical, points) = boundary(m, defaults.clone(), "eps1", "beta1", bounds);
        assert!(
            (critical - closed).abs() < 1e-10,
            "{modes} modes: eps1* {critical} vs {closed}"
        );
        assert!(points.len() > 20);
        for [e, b] in points {
            let mut p = defaults.clone();
            p[index(m, "eps1")] = e;
            p[index(m, "beta1")] = b;
            let s = static_factor(m, &p, modes);
            assert!(
                s.abs() <= 1e-10 * kbar,
                "{modes} modes at eps1={e}, beta1={b}: S_N = {s:e}"
            );
        }
    }
    // The boundary of the second mode's own mass and hinge, with a light first mode.
    let m = model(2);
    let mut base = m.info().defaults();
    base[index(m, "eps1")] = 0.1;
    let (_, points) = boundary(m, base.clone(), "eps2", "beta2", [(0.01, 0.6), (0.05, 6.0)]);
    assert!(points.len() > 20);
    for [e, b] in points {
        let mut p = base.clone();
        p[index(m, "eps2")] = e;
        p[index(m, "beta2")] = b;
        assert!(static_factor(m, &p, 2).abs() <= 1e-9, "eps2={e}, beta2={b}");
    }
}

/// The spec of `docs/adding-a-slosh-mode.md`, the block after its marker.
fn tutorial_spec() -> String {
    let path = format!("{}/docs/adding-a-slosh-mode.md", env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(path).unwrap();
    let after = doc
        .split_once("<!-- tutorial spec: my_vehicle.toml -->")
        .expect("the tutorial marks its spec")
        .1;
    let block = after.split_once("```toml\n").expect("a toml block").1;
    block
        .split_once("```")
        .expect("the block ends")
        .0
        .to_string()
}

#[test]
fn the_tutorials_spec_builds_into_the_two_mode_model() {
    let generated = lagrange_derive::generate_str(
        "docs/adding-a-slosh-mode.md",
        "my_vehicle",
        &tutorial_spec(),
    )
    .unwrap_or_else(|e| panic!("the tutorial's spec does not build: {e}"));
    assert_eq!(generated.variants.len(), 1);
    let eq = &generated.variants[0].equations;
    assert_eq!(eq.model_name, "my_vehicle");
    assert_eq!(
        eq.state_names(),
        [
            "z_dot",
            "x_dot",
            "theta",
            "theta_dot",
            "phi1",
            "phi1_dot",
            "phi2",
            "phi2_dot"
        ]
    );
    assert!(!generated.variants[0].functions.is_empty());
    // Its equations are the template's: q̈ = M⁻¹F from the derived expressions against the
    // generated model's right-hand side, at random states and parameters.
    let reference = find("slosh_vehicle_2modes.dimensional").unwrap();
    let info = reference.info();
    let nq = eq.nq();
    let mut rng = Rng::new(3);
    for _ in 0..50 {
        let p = random_parameters(reference, &mut rng);
        let y = rng.vector(info.ny(), -1.0, 1.0);
        let mut symbols = vec![f64::NAN; eq.graph.symbol_count()];
        for (k, parameter) in eq.parameters.iter().enumerate() {
            symbols[eq.parameter_symbols[k].0 as usize] = p[index(reference, &parameter.name.text)];
        }
        for (c, (position, velocity)) in eq.coordinates.iter().zip(info.state_layout()) {
            symbols[c.position.0 as usize] = position.map_or(0.25, |k| y[k]);
            symbols[c.velocity.0 as usize] = y[velocity];
        }
        let mass = eq.graph.eval(&eq.mass, &symbols);
        let forcing = eq.graph.eval(&eq.forcing, &symbols);
        let acceleration = DMatrix::from_row_slice(nq, nq, &mass)
            .lu()
            .solve(&nalgebra::DVector::from_vec(forcing))
            .expect("a regular mass matrix");
        let mut f = vec![0.0; info.ny()];
        reference.rhs(&y, &p, &mut f).unwrap();
        for (c, (_, velocity)) in info.state_layout().into_iter().enumerate() {
            let scale = f[velocity].abs().max(1.0);
            assert!(
                (acceleration[c] - f[velocity]).abs() < 1e-11 * scale,
                "coordinate {c}: {} vs {}",
                acceleration[c],
                f[velocity]
            );
        }
    }
}

/// The coefficient of the branch point of the N-mode vehicle's trivial branch in ε₁, with its
/// error estimate, for the largest step `max_step` (the first a fifth of it, as `slosh
/// continue` takes them).
fn branch_point_coefficient(model: &dyn Model, max_step: f64) -> (f64, f64) {
    let field = ModelField::new(model);
    let eps1 = index(model, "eps1");
    let mut p = model.info().defaults();
    p[eps1] = 0.01;
    let branch = EquilibriumContinuation {
        field: &field,
        parameters: p,
        index: eps1,
    }
    .run(
        &vec![0.0; model.info().ny()],
        &ContinuationOptions {
            min: 0.01,
            max: 0.3,
            max_step,
            initial_step: max_step / 5.0,
            ..Default::default()
        },
    )
    .expect("the trivial branch");
    let bp = branch
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::BP)
        .expect("its branch point");
    match (bp.coefficient, bp.coefficient_error) {
        (Some(value), Some(error)) => (value, error),
        _ => panic!("no coefficient: {:?}", bp.note),
    }
}

#[test]
fn the_branch_point_of_ten_modes_keeps_its_coefficient() {
    // nalgebra's SVD of the 24×24 Jacobian there failed its check (‖UΣVᴴ − A‖ = 2.3e-9 of
    // ‖A‖) with the command line's steps for ε₁ from 0.01 to 0.3 (the largest 0.29/50), and
    // the coefficient was dropped; made again from Aᴴ it is there, and the same as a run
    // through other points (a step of 0.001) gives.
    let model = slosh_model::RuntimeModel::from_text(
        "slosh_vehicle_10modes.toml",
        "slosh_vehicle_10modes",
        &slosh_templates::slosh_modes(10),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let (c, error) = branch_point_coefficient(&model, 0.29 / 50.0);
    let (fine, _) = branch_point_coefficient(&model, 0.001);
    assert!(c < 0.0 && error < 1e-9 * c.abs(), "{c} ± {error}");
    assert!((c - fine).abs() < 1e-8 * c.abs(), "{c} against {fine}");
}
