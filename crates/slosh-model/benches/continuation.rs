//! Continuation speed on the paper's model: a branch of equilibria with eigenvalues at every
//! point, and the four (eps, beta) stability boundaries of Fig. 3. Each benchmark reports the
//! time of a whole run; `docs/performance.md` divides by the number of points.

use bifurcation::{
    ContinuationOptions, CurveContinuation, CurveKind, CurveOptions, EquilibriumContinuation,
    SpecialKind,
};
use criterion::{Criterion, criterion_group, criterion_main};
use slosh_model::{ModelField, find};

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
    let points = continuation
        .run(&[0.0; 6], &branch_options)
        .unwrap()
        .points
        .len();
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
