//! Simulation speed on the paper's model: 100 s from θ₀ = 1e-3 at ε = 0.3 (the response grows
//! to the tumbled equilibrium), rtol 1e-9, atol 1e-12, outputs at the solver's steps and every
//! 0.1 s.

use criterion::{Criterion, criterion_group, criterion_main};
use slosh_model::{Output, SimulationOptions, find, simulate};

fn bench(c: &mut Criterion) {
    let model = find("slosh_vehicle").expect("the paper's model");
    let info = model.info();
    let mut p = info.defaults();
    p[info.parameter_index("eps").unwrap()] = 0.3;
    let mut y0 = vec![0.0; info.ny()];
    y0[info.state_names.iter().position(|s| *s == "theta").unwrap()] = 1e-3;
    for (label, output) in [
        ("steps", Output::Steps),
        ("every 0.1 s", Output::Every(0.1)),
    ] {
        let options = SimulationOptions {
            t_end: 100.0,
            output,
            rtol: 1e-9,
            atol: 1e-12,
            ..Default::default()
        };
        let run = simulate(model, &p, &y0, &options).unwrap();
        c.bench_function(
            &format!(
                "slosh_vehicle 100 s, outputs at {label} ({} steps, {} evaluations)",
                run.steps, run.evaluations
            ),
            |b| b.iter(|| simulate(model, &p, &y0, &options).unwrap()),
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
