//! Continuation speed on the paper's model: a branch of equilibria with eigenvalues at every
//! point, and the four (eps, beta) stability boundaries of Fig. 3. Each benchmark reports the
//! time of a whole run; `docs/performance.md` divides by the number of points. Beside them,
//! the unit costs a point is made of (its floor): the model's f with ∂f/∂y, the derivatives of
//! the Jacobians along a direction, the eigenvalues of the 6×6 Jacobian, and LU
//! factorizations of the bordered 7×7 and 9×9 systems.

use bifurcation::VectorField;
use bifurcation::{
    ContinuationOptions, CurveContinuation, CurveKind, CurveOptions, EquilibriumContinuation,
    SpecialKind,
};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use slosh_model::{ModelField, find};
use std::hint::black_box;

/// The unit costs of a point, at the first branch point of the trivial branch.
fn floor(c: &mut Criterion, field: &ModelField, p: &[f64], x: &[f64]) {
    let n = x.len();
    let (mut f, mut jy) = (vec![0.0; n], DMatrix::zeros(n, n));
    c.bench_function("unit: f with df/dy (VectorField::jacobian)", |b| {
        b.iter(|| {
            field
                .jacobian(black_box(x), black_box(p), &mut f, &mut jy)
                .unwrap()
        })
    });
    let mut jp = DMatrix::zeros(n, p.len());
    c.bench_function(
        "unit: f with df/dy and df/dp (VectorField::jacobians)",
        |b| {
            b.iter(|| {
                field
                    .jacobians(black_box(x), black_box(p), &mut f, &mut jy, &mut jp)
                    .unwrap()
            })
        },
    );
    let direction: Vec<f64> = (0..n).map(|k| 0.3 - 0.1 * k as f64).collect();
    c.bench_function(
        "unit: derivatives of df/dy and df/dp along a direction (exact, VectorField::jacobians_along)",
        |b| b.iter(|| field.jacobians_along(black_box(x), black_box(p), &direction).unwrap()),
    );
    field.jacobian(x, p, &mut f, &mut jy).unwrap();
    c.bench_function("unit: eigenvalues of the 6x6 Jacobian", |b| {
        b.iter(|| bifurcation::eigenvalues(black_box(&jy)).unwrap())
    });
    for size in [n + 1, n + 3] {
        // The Jacobian bordered by rows and columns of generic numbers, as the corrector's.
        let bordered = DMatrix::from_fn(size, size, |i, j| {
            if i < n && j < n {
                jy[(i, j)]
            } else {
                ((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.4
            }
        });
        c.bench_function(
            &format!("unit: LU of a {size}x{size} bordered Jacobian"),
            |b| b.iter(|| black_box(&bordered).clone().lu()),
        );
    }
}

fn bench(c: &mut Criterion) {
    let model = find("slosh_vehicle").expect("the paper's model");
    let info = model.info();
    let field = ModelField::new(model);
    let (eps, beta, kbar) = (
        info.parameter_index("eps").unwrap(),
        info.parameter_index("beta").unwrap(),
        info.parameter_index("kbar").unwrap(),
    );
    let mut p = info.defaults();
    p[eps] = 0.05;
    let branch_options = ContinuationOptions {
        min: 0.05,
        max: 0.6,
        initial_step: 0.005,
        max_step: 0.005,
        ..Default::default()
    };
    let continuation = EquilibriumContinuation {
        field: &field,
        parameters: p.clone(),
        index: eps,
    };
    let branch = continuation.run(&[0.0; 6], &branch_options).unwrap();
    let points = branch.points.len();
    let bp = branch
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::BP)
        .expect("the trivial branch's branch point");
    let mut at_bp = p.clone();
    at_bp[eps] = bp.point.parameter;
    floor(c, &field, &at_bp, &bp.point.state);
    c.bench_function(
        &format!("trivial branch in eps, {points} points with eigenvalues and the BP located"),
        |b| b.iter(|| continuation.run(&[0.0; 6], &branch_options).unwrap()),
    );

    let starts: Vec<(Vec<f64>, Vec<f64>)> = [5.0, 10.0, 15.0, 20.0]
        .iter()
        .map(|&k| {
            let mut q = info.defaults();
            q[kbar] = k;
            q[eps] = 0.01;
            let c = EquilibriumContinuation {
                field: &field,
                parameters: q.clone(),
                index: eps,
            };
            let b = c
                .run(
                    &[0.0; 6],
                    &ContinuationOptions {
                        min: 0.01,
                        max: 0.95,
                        max_step: 0.05,
                        ..Default::default()
                    },
                )
                .unwrap();
            let bp = b
                .special_points
                .iter()
                .find(|s| s.kind == SpecialKind::BP)
                .unwrap()
                .clone();
            q[eps] = bp.point.parameter;
            (q, bp.point.state)
        })
        .collect();
    let curve_options = CurveOptions {
        initial_step: 0.01,
        max_step: 0.04,
        bounds: [(0.0, 0.95), (0.05, 4.0)],
        ..Default::default()
    };
    let trace = |q: &Vec<f64>, x: &Vec<f64>| {
        let curve = CurveContinuation {
            field: &field,
            parameters: q.clone(),
            indices: [eps, beta],
            kind: CurveKind::BranchPoint,
        };
        let up = curve.run(x, &curve_options).unwrap().points.len();
        let down = curve
            .run(
                x,
                &CurveOptions {
                    initial_step: -0.01,
                    ..curve_options
                },
            )
            .unwrap()
            .points
            .len();
        up + down
    };
    let total: usize = starts.iter().map(|(q, x)| trace(q, x)).sum();
    c.bench_function(
        &format!("four Fig. 3 boundaries (eps, beta), {total} points"),
        |b| b.iter(|| starts.iter().map(|(q, x)| trace(q, x)).sum::<usize>()),
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
