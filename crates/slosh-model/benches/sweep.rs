//! Stability-map speed: the paper's model on a 200 × 200 grid of (eps, beta), in parallel on
//! all cores, with the eigenvalues and with the stability alone.

use criterion::{Criterion, criterion_group, criterion_main};
use slosh_model::find;
use slosh_model::sweep::{Axis, Measure, Sweep, grid_size};

fn bench(c: &mut Criterion) {
    let model = find("slosh_vehicle").expect("the paper's model");
    let info = model.info();
    let p = info.defaults();
    let axes = [
        Axis {
            parameter: info.parameter_index("eps").unwrap(),
            from: 0.0,
            to: 0.9,
            points: 200,
        },
        Axis {
            parameter: info.parameter_index("beta").unwrap(),
            from: 0.0,
            to: 4.0,
            points: 200,
        },
    ];
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    for (name, measure) in [
        ("with eigenvalues", Measure::Eigenvalues),
        ("stability only", Measure::Stability),
    ] {
        group.bench_function(
            format!("slosh_vehicle 200 x 200 (eps, beta) stability map, {name}"),
            |b| {
                let map = Sweep {
                    model,
                    parameters: &p,
                    axes: &axes,
                    guess: &[0.0; 6],
                    measure,
                };
                b.iter(|| map.points(0..grid_size(&axes)))
            },
        );
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
