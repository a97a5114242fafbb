//! Evaluation speed of the paper's generated model: the vector field f(y) (with the 4×4
//! solve) and f with its full exact Jacobians, through the fixed-size and the dynamic API.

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
}

criterion_group!(benches, bench);
criterion_main!(benches);
