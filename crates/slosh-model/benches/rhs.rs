//! Evaluation speed of the paper's generated model: the vector field f(y) (with the 4×4
//! solve) and f with its full exact Jacobians, through the fixed-size and the dynamic API;
//! and f and its state Jacobian for every model with several slosh modes.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use slosh_model::Model;
use slosh_model::generated::slosh_vehicle::nondimensional::MODEL;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let p: [f64; 11] = MODEL.info.defaults().try_into().expect("11 parameters");
    let q = [0.0, 0.0, 0.1, -0.2];
    let v = [0.01, -0.02, 0.3, -0.4];
    c.bench_function("slosh_vehicle: accelerations (M, F, 4x4 solve)", |b| {
        b.iter(|| MODEL.accelerations(black_box(&q), black_box(&v), black_box(&p)))
    });
    c.bench_function(
        "slosh_vehicle: accelerations with their state Jacobians",
        |b| b.iter(|| MODEL.jacobians_fixed(black_box(&q), black_box(&v), black_box(&p), false)),
    );
    c.bench_function(
        "slosh_vehicle: accelerations with state and parameter Jacobians",
        |b| b.iter(|| MODEL.jacobians_fixed(black_box(&q), black_box(&v), black_box(&p), true)),
    );
    let y = [0.01, -0.02, 0.1, 0.3, -0.2, -0.4];
    let mut f = [0.0; 6];
    c.bench_function("slosh_vehicle: dyn Model::rhs f(y)", |b| {
        b.iter(|| MODEL.rhs(black_box(&y), black_box(&p), &mut f))
    });
    let mut jy = DMatrix::zeros(6, 6);
    let mut jp = DMatrix::zeros(6, 11);
    c.bench_function("slosh_vehicle: dyn Model::jacobians f, df/dy", |b| {
        b.iter(|| MODEL.jacobians(black_box(&y), black_box(&p), &mut f, &mut jy, None))
    });
    c.bench_function("slosh_vehicle: dyn Model::jacobians f, df/dy, df/dp", |b| {
        b.iter(|| MODEL.jacobians(black_box(&y), black_box(&p), &mut f, &mut jy, Some(&mut jp)))
    });
    // Every registered multi-mode model, through the dynamic API, at its defaults.
    for model in slosh_model::models()
        .iter()
        .filter(|m| m.info().name.ends_with("modes"))
    {
        let info = model.info();
        let p = info.defaults();
        let y: Vec<f64> = (0..info.ny())
            .map(|k| 0.1 * (k as f64 + 1.0).sin())
            .collect();
        let mut f = vec![0.0; info.ny()];
        let mut jy = DMatrix::zeros(info.ny(), info.ny());
        c.bench_function(&format!("{}: dyn Model::rhs f(y)", info.name), |b| {
            b.iter(|| model.rhs(black_box(&y), black_box(&p), &mut f))
        });
        c.bench_function(
            &format!("{}: dyn Model::jacobians f, df/dy", info.name),
            |b| b.iter(|| model.jacobians(black_box(&y), black_box(&p), &mut f, &mut jy, None)),
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
