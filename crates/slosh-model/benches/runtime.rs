//! A spec read at run time (tapes) against the same spec compiled, for f(y) and f with
//! ∂f/∂y (the paper's model and the four-mode vehicle); and the exact second and third
//! derivatives B(u, v), C(u, v, w) (hyper-dual numbers on the tape) against the nested
//! differences of the Jacobian they replace.

use bifurcation::VectorField;
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use slosh_model::{Model, ModelField, RuntimeModel, find};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    for name in ["slosh_vehicle", "slosh_vehicle_4modes"] {
        let compiled = find(name).expect("registered");
        let info = compiled.info();
        let runtime =
            RuntimeModel::from_text(info.spec_file, info.spec, info.spec_text).expect("derives");
        let p = info.defaults();
        let ny = info.ny();
        let y: Vec<f64> = (0..ny).map(|i| 0.1 * (i as f64 + 1.0).sin()).collect();
        let mut f = vec![0.0; ny];
        let mut jy = DMatrix::zeros(ny, ny);
        for (kind, model) in [("compiled", compiled), ("runtime", &runtime as &dyn Model)] {
            c.bench_function(&format!("{name}: f(y), {kind}"), |b| {
                b.iter(|| model.rhs(black_box(&y), black_box(&p), &mut f))
            });
            c.bench_function(&format!("{name}: f, df/dy, {kind}"), |b| {
                b.iter(|| model.jacobians(black_box(&y), black_box(&p), &mut f, &mut jy, None))
            });
        }
        let field = ModelField::new(compiled);
        let u: Vec<f64> = (0..ny).map(|i| (i as f64).cos()).collect();
        let v: Vec<f64> = (0..ny).map(|i| (2.0 * i as f64).sin()).collect();
        c.bench_function(&format!("{name}: B(u, v) exact"), |b| {
            b.iter(|| field.hessian_product(black_box(&y), &p, &u, &v))
        });
        c.bench_function(&format!("{name}: B(u, v) by differences"), |b| {
            b.iter(|| {
                bifurcation::field::hessian_by_differences(&field, black_box(&y), &p, &u, &v, 1.0)
            })
        });
        let higher = compiled.higher_derivatives().expect("tapes");
        c.bench_function(&format!("{name}: compile the two tangent tapes"), |b| {
            b.iter(|| {
                (
                    slosh_model::native_tape::NativeTape::compile_tangent(higher.tape()),
                    slosh_model::native_tape::NativeTape::compile_tangent(higher.residual_tape()),
                )
            })
        });
        let _ = higher.jacobians_along(&y, &p, &u);
        c.bench_function(&format!("{name}: Jacobians along u, exact"), |b| {
            b.iter(|| higher.jacobians_along(black_box(&y), &p, &u))
        });
        c.bench_function(&format!("{name}: C(u, v, w) exact"), |b| {
            b.iter(|| field.third_derivative(black_box(&y), &p, &u, &v, &u))
        });
        c.bench_function(&format!("{name}: C(u, v, w) by differences"), |b| {
            b.iter(|| {
                bifurcation::field::third_by_differences(&field, black_box(&y), &p, &u, &v, &u, 1.0)
            })
        });
    }
    let info = find("slosh_vehicle").unwrap().info();
    c.bench_function("slosh_vehicle: derive the spec at run time", |b| {
        b.iter(|| RuntimeModel::from_text(info.spec_file, info.spec, black_box(info.spec_text)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
