//! Time responses of the paper's model (Fig. 5) and of its conservative limit, through
//! `slosh_model::simulate`.

use slosh_model::{
    Model, Output, SimulationEnd, SimulationError, SimulationOptions, find, simulate,
};
use slosh_suite::nontrivial_theta;

fn paper_model() -> &'static dyn Model {
    find("slosh_vehicle").expect("the paper's model")
}

fn parameters(model: &dyn Model, values: &[(&str, f64)]) -> Vec<f64> {
    let info = model.info();
    let mut p = info.defaults();
    for (name, value) in values {
        p[info.parameter_index(name).unwrap()] = *value;
    }
    p
}

fn state(model: &dyn Model, values: &[(&str, f64)]) -> Vec<f64> {
    let info = model.info();
    let mut y = vec![0.0; info.ny()];
    for (name, value) in values {
        let i = info.state_names.iter().position(|s| s == name).unwrap();
        y[i] = *value;
    }
    y
}

fn index(model: &dyn Model, name: &str) -> usize {
    model
        .info()
        .state_names
        .iter()
        .position(|s| *s == name)
        .unwrap()
}

/// Fig. 5: from θ₀ = 1e-3 rad the vehicle with ε = 0.1 (below ε* = 0.2538) returns to the
/// trivial equilibrium, and with ε = 0.3 it settles on the non-trivial one.
#[test]
fn figure_5_below_and_above_the_critical_slosh_mass_fraction() {
    let model = paper_model();
    let theta = index(model, "theta");
    let y0 = state(model, &[("theta", 1e-3)]);

    let p = parameters(model, &[("eps", 0.1)]);
    let run = simulate(
        model,
        &p,
        &y0,
        &SimulationOptions {
            t_end: 100.0,
            output: Output::Every(0.01),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(run.end, SimulationEnd::Finished);
    assert_eq!(run.times.len(), 10_001);
    assert!((run.times.last().unwrap() - 100.0).abs() < 1e-12);
    let late = run
        .times
        .iter()
        .zip(&run.states)
        .filter(|(t, _)| **t >= 90.0)
        .map(|(_, y)| y[theta].abs())
        .fold(0.0f64, f64::max);
    eprintln!(
        "eps = 0.1: max |theta| over 90-100 s = {late:.3e} ({} steps)",
        run.steps
    );
    assert!(late < 1e-4, "max |theta| over 90-100 s is {late}");

    let p = parameters(model, &[("eps", 0.3)]);
    let run = simulate(
        model,
        &p,
        &y0,
        &SimulationOptions {
            t_end: 1000.0,
            output: Output::Times(vec![500.0, 1000.0]),
            ..Default::default()
        },
    )
    .unwrap();
    let expected = nontrivial_theta(0.3, 10.0, 19.6, 1.5);
    let last = run.states.last().unwrap();
    let error = (last[theta].abs() - expected).abs();
    eprintln!(
        "eps = 0.3: theta(1000) = {}, expected ±{expected}, error {error:.3e}; phi = {}",
        last[theta],
        last[index(model, "phi")]
    );
    assert!(error < 1e-8, "theta(1000) = {}", last[theta]);
    // The tumbled equilibrium has φ = −θ.
    assert!((last[index(model, "phi")] + last[theta]).abs() < 1e-8);
}

/// Without damping, forces and gravity the Lagrangian system is conservative: T + V stays
/// constant along a large-amplitude motion.
#[test]
fn energy_is_conserved_without_damping_and_forces() {
    let model = paper_model();
    let info = model.info();
    let p = parameters(
        model,
        &[
            ("eps", 0.3),
            ("lambda", 0.0),
            ("cz", 0.0),
            ("cx", 0.0),
            ("ctheta", 0.0),
            ("cphi", 0.0),
            ("Fz", 0.0),
            ("Mbar", 0.0),
        ],
    );
    let y0 = state(
        model,
        &[
            ("z_dot", 0.3),
            ("x_dot", -0.2),
            ("theta", 0.8),
            ("theta_dot", 0.5),
            ("phi", -1.2),
            ("phi_dot", 1.0),
        ],
    );
    let run = simulate(
        model,
        &p,
        &y0,
        &SimulationOptions {
            t_end: 100.0,
            output: Output::Every(0.5),
            rtol: 1e-12,
            atol: 1e-14,
            ..Default::default()
        },
    )
    .unwrap();
    let energy = |y: &[f64]| {
        let (q, v) = info.split_state(y);
        let e = model.energies(&q, &v, &p).unwrap();
        e.kinetic + e.potential
    };
    let e0 = energy(&y0);
    let drift = run
        .states
        .iter()
        .map(|y| (energy(y) - e0).abs() / e0.abs())
        .fold(0.0f64, f64::max);
    eprintln!("T + V = {e0}: largest relative drift over 100 s {drift:.3e}");
    assert!(e0 > 0.1);
    assert!(drift < 1e-9, "relative drift {drift:e}");
}

/// A run can stop when a state reaches a bound: above ε* the trivial equilibrium is unstable
/// and |θ| grows through 0.5.
#[test]
fn a_bound_on_a_state_stops_the_run_exactly_there() {
    let model = paper_model();
    let theta = index(model, "theta");
    let p = parameters(model, &[("eps", 0.3)]);
    let run = simulate(
        model,
        &p,
        &state(model, &[("theta", 1e-3)]),
        &SimulationOptions {
            t_end: 100.0,
            output: Output::Every(0.1),
            stop_when: vec![(theta, 0.5)],
            ..Default::default()
        },
    )
    .unwrap();
    let SimulationEnd::Stopped { state, bound, time } = run.end else {
        panic!("expected a stop, got {:?}", run.end);
    };
    assert_eq!((state, bound), (theta, 0.5));
    let last = run.states.last().unwrap();
    eprintln!("|theta| = 0.5 at t = {time}: theta = {}", last[theta]);
    assert_eq!(*run.times.last().unwrap(), time);
    assert!((last[theta].abs() - 0.5).abs() < 1e-9, "{}", last[theta]);
    assert!(time > 1.0 && time < 100.0);
    // Every earlier output is below the bound.
    assert!(
        run.states[..run.states.len() - 1]
            .iter()
            .all(|y| y[theta].abs() < 0.5)
    );
}

#[test]
fn bad_input_and_non_finite_states_are_errors() {
    let model = paper_model();
    let p = model.info().defaults();
    let y0 = vec![0.0; 6];
    let run = |y0: &[f64], options: SimulationOptions| simulate(model, &p, y0, &options);
    let invalid = |r: Result<_, SimulationError>, text: &str| match r {
        Err(SimulationError::Invalid(m)) => assert!(m.contains(text), "{m}"),
        other => panic!("expected an invalid-input error with `{text}`, got {other:?}"),
    };
    invalid(
        run(&y0[..5], SimulationOptions::default()),
        "has 5 entries, the model 6",
    );
    invalid(
        run(
            &y0,
            SimulationOptions {
                t_end: -1.0,
                ..Default::default()
            },
        ),
        "end time must be positive",
    );
    invalid(
        run(
            &y0,
            SimulationOptions {
                output: Output::Times(vec![1.0, 0.5]),
                ..Default::default()
            },
        ),
        "must increase",
    );
    invalid(
        run(
            &y0,
            SimulationOptions {
                stop_when: vec![(9, 1.0)],
                ..Default::default()
            },
        ),
        "state index 9 out of range",
    );
    let mut bad = y0.clone();
    bad[2] = f64::NAN;
    match run(&bad, SimulationOptions::default()) {
        Err(SimulationError::NonFinite { time, message, .. }) => {
            assert_eq!(time, 0.0);
            assert!(message.contains("NaN or infinity"), "{message}");
        }
        other => panic!("expected a non-finite error, got {other:?}"),
    }
}
