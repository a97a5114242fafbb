//! Cycle continuation speed: one step and a whole branch of 100 cycles from the Hopf point of
//! the paper's model (β = −0.5) and of the 3-mode model, on meshes of NTST = 20, 40, 80
//! intervals with NCOL = 4, with and without the period error estimate (a second solve on
//! half the mesh); 20 points of the 3-mode model's fold-of-cycles curve in (ε₁, β₁); and one
//! Newton system of a cycle solved by condensation against faer's sparse LU, NTST up to 640.
//! `docs/performance.md` divides by the number of cycles.

use bifurcation::periodic::SolverComparison;
use bifurcation::{
    ContinuationOptions, CycleContinuation, CycleCurvePoint, CycleOptions, CyclePoint,
    EquilibriumContinuation, SpecialKind, SpecialPoint,
};
use criterion::{Criterion, criterion_group, criterion_main};
use slosh_model::{ModelField, find};

/// The model's field, its parameters at the start and the first Hopf point in `vary`.
fn hopf(
    name: &str,
    vary: &str,
    set: &[(&str, f64)],
    from: f64,
    to: f64,
) -> (ModelField<'static>, Vec<f64>, usize, SpecialPoint) {
    let model = find(name).expect("a registered model");
    let info = model.info();
    let field = ModelField::new(model);
    let index = info.parameter_index(vary).unwrap();
    let mut p = info.defaults();
    for (n, v) in set {
        p[info.parameter_index(n).unwrap()] = *v;
    }
    p[index] = from;
    let branch = EquilibriumContinuation {
        field: &field,
        parameters: p.clone(),
        index,
    }
    .run(
        &vec![0.0; info.ny()],
        &ContinuationOptions {
            min: from,
            max: to,
            max_step: 0.02,
            ..Default::default()
        },
    )
    .unwrap();
    let hb = branch
        .special_points
        .into_iter()
        .find(|s| s.kind == SpecialKind::HB)
        .unwrap_or_else(|| panic!("no Hopf point of {name} in {vary}"));
    (field, p, index, hb)
}

type Case = (
    &'static str,
    (ModelField<'static>, Vec<f64>, usize, SpecialPoint),
);

/// The paper's model (β = −0.5) and the 3-mode model (every β = −0.5), each at its Hopf point.
fn cases() -> [Case; 2] {
    [
        (
            "paper",
            hopf("slosh_vehicle", "eps", &[("beta", -0.5)], 0.5, 0.95),
        ),
        (
            "3 modes",
            hopf(
                "slosh_vehicle_3modes",
                "eps1",
                &[("beta1", -0.5), ("beta2", -0.5), ("beta3", -0.5)],
                0.5,
                0.95,
            ),
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("cycles");
    group.sample_size(10);
    let cases = cases();
    for (name, (field, p, index, hb)) in &cases {
        let continuation = CycleContinuation {
            field,
            parameters: p.clone(),
            index: *index,
        };
        for ntst in [20, 40, 80] {
            for estimate_errors in [false, true] {
                let options = CycleOptions {
                    ntst,
                    max_points: 100,
                    max: 0.95,
                    min: 0.5,
                    estimate_errors,
                    ..Default::default()
                };
                let run = |points: usize| {
                    let mut observer = |_: &CyclePoint| {};
                    continuation
                        .from_hopf(
                            hb,
                            &CycleOptions {
                                max_points: points,
                                ..options
                            },
                            &mut observer,
                        )
                        .unwrap()
                        .points
                        .len()
                };
                let cycles = run(100);
                let errors = if estimate_errors {
                    ", period errors"
                } else {
                    ""
                };
                group.bench_function(format!("{name}: first cycle, NTST {ntst}{errors}"), |b| {
                    b.iter(|| run(2))
                });
                group.bench_function(
                    format!("{name}: {cycles} cycles, NTST {ntst}{errors}"),
                    |b| b.iter(|| run(100)),
                );
            }
        }
    }
    group.finish();
}

fn curve(c: &mut Criterion) {
    let mut group = c.benchmark_group("cycle curves");
    group.sample_size(10);
    let set = [("beta1", -0.5), ("beta2", -0.5), ("beta3", -0.5)];
    let (field, p, index, hb) = hopf("slosh_vehicle_3modes", "eps1", &set, 0.5, 0.95);
    let continuation = CycleContinuation {
        field: &field,
        parameters: p.clone(),
        index,
    };
    let options = CycleOptions {
        min: 0.5,
        max: 0.95,
        max_points: 300,
        ..Default::default()
    };
    let mut observer = |_: &CyclePoint| {};
    let cycles = continuation
        .from_hopf(&hb, &options, &mut observer)
        .unwrap();
    let lpc = cycles
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::LPC)
        .expect("the 3-mode model's cycles fold");
    let second = find("slosh_vehicle_3modes")
        .unwrap()
        .info()
        .parameter_index("beta1")
        .unwrap();
    let run = || {
        let mut observer = |_: &CycleCurvePoint| {};
        continuation
            .curve(
                lpc,
                second,
                (-1.0, 0.0),
                &CycleOptions {
                    max_points: 20,
                    ..options
                },
                &mut observer,
            )
            .unwrap()
            .points
            .len()
    };
    let points = run();
    group.bench_function(
        format!("3 modes: LPC curve, {points} points, NTST 40"),
        |b| b.iter(run),
    );
    group.finish();
}

fn solvers(c: &mut Criterion) {
    let mut group = c.benchmark_group("collocation solvers");
    group.sample_size(10);
    let cases = cases();
    for (name, (field, p, index, hb)) in &cases {
        let continuation = CycleContinuation {
            field,
            parameters: p.clone(),
            index: *index,
        };
        for ntst in [40, 160, 640] {
            let options = CycleOptions {
                ntst,
                max_points: 10,
                max: 0.95,
                min: 0.5,
                adapt_every: 0,
                ..Default::default()
            };
            let mut observer = |_: &CyclePoint| {};
            let cycles = continuation.from_hopf(hb, &options, &mut observer).unwrap();
            let cycle = cycles.points.last().unwrap();
            let system = SolverComparison::at(field, p, *index, cycle).unwrap();
            let unknowns = system.size();
            let symbolic = system.symbolic().unwrap();
            group.bench_function(
                format!("{name}: condensation, NTST {ntst} ({unknowns} unknowns)"),
                |b| b.iter(|| system.condensed().unwrap()),
            );
            group.bench_function(
                format!("{name}: faer sparse LU, NTST {ntst}, numeric only"),
                |b| b.iter(|| system.sparse_lu(&symbolic).unwrap()),
            );
            group.bench_function(
                format!("{name}: faer sparse LU, NTST {ntst}, with its symbolic analysis"),
                |b| b.iter(|| system.sparse_lu(&system.symbolic().unwrap()).unwrap()),
            );
        }
    }
    group.finish();
}

criterion_group!(benches, bench, curve, solvers);
criterion_main!(benches);
