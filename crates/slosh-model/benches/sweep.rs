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

    // One point's stability, the unit a map is made of: its Jacobian's eigenvalues and their
    // classification, or the Routh–Hurwitz criterion (checked to decide, and to agree).
    let mut q = p.clone();
    q[info.parameter_index("eps").unwrap()] = 0.5;
    q[info.parameter_index("beta").unwrap()] = 2.0;
    let (mut f, mut jy) = (vec![0.0; 6], nalgebra::DMatrix::zeros(6, 6));
    model
        .jacobians(&[0.0; 6], &q, &mut f, &mut jy, None)
        .unwrap();
    let by_eigenvalues = bifurcation::eigenvalues(&jy).unwrap().classify();
    assert_eq!(
        bifurcation::stability::without_eigenvalues(&jy),
        Some(by_eigenvalues)
    );
    c.bench_function(
        "unit: stability of the 6x6 Jacobian from its eigenvalues",
        |b| {
            b.iter(|| {
                bifurcation::eigenvalues(std::hint::black_box(&jy))
                    .unwrap()
                    .classify()
            })
        },
    );
    c.bench_function(
        "unit: stability of the 6x6 Jacobian by Routh-Hurwitz",
        |b| b.iter(|| bifurcation::stability::without_eigenvalues(std::hint::black_box(&jy))),
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
