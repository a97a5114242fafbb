//! Cycle continuation on the textbook fields of `tests/systems` (exact derivatives): a whole
//! branch of cycles from the Hopf point of the Hopf normal form (ω = 1.5, ℓ = −1: circles of
//! radius √μ, μ from 0 to 1) and of the Brusselator (a = 1, b from 2 to 3), by orthogonal
//! collocation on NTST = 20 and 40 intervals with NCOL = 4, the library's other defaults (mesh
//! redistributed every third step, Floquet multipliers and special points at every cycle),
//! with and without the period error estimate (a second solve on half the mesh). Each branch
//! reports its cycles as criterion's throughput (elements), so time per cycle = time / cycles.
//!
//! `cargo bench -p bifurcation --features bifurcation/bench --bench cycles`

#[path = "../tests/systems/mod.rs"]
mod systems;

use bifurcation::{
    ContinuationOptions, CycleContinuation, CycleEnd, CycleOptions, CyclePoint, Cycles,
    EquilibriumContinuation, SpecialKind, SpecialPoint, VectorField,
};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use systems::{Brusselator, HopfNormalForm};

/// A field, its parameters at the start of the equilibrium run, the free parameter, the
/// equilibrium there and the interval of the runs.
struct Case<'a> {
    name: &'static str,
    field: &'a dyn VectorField,
    parameters: Vec<f64>,
    index: usize,
    x0: Vec<f64>,
    range: (f64, f64),
}

impl Case<'_> {
    /// The first Hopf point of the equilibria over `range`.
    fn hopf(&self) -> SpecialPoint {
        EquilibriumContinuation {
            field: self.field,
            parameters: self.parameters.clone(),
            index: self.index,
        }
        .run(
            &self.x0,
            &ContinuationOptions {
                min: self.range.0,
                max: self.range.1,
                max_step: 0.05,
                ..Default::default()
            },
        )
        .expect("the equilibria continue")
        .special_points
        .into_iter()
        .find(|s| s.kind == SpecialKind::HB)
        .unwrap_or_else(|| panic!("{}: no Hopf point", self.name))
    }

    fn cycles(&self, hopf: &SpecialPoint, options: &CycleOptions) -> Cycles {
        let mut observer = |_: &CyclePoint| {};
        CycleContinuation {
            field: self.field,
            parameters: self.parameters.clone(),
            index: self.index,
        }
        .from_hopf(hopf, options, &mut observer)
        .unwrap_or_else(|e| panic!("{}: the cycles do not start: {e}", self.name))
    }
}

/// That the branch reached the bound, with stable cycles that the mesh resolves, and (for the
/// Hopf normal form) circles of radius √(−μ/ℓ) and period 2π/ω.
fn check(case: &Case, cycles: &Cycles, max: f64) {
    assert!(
        matches!(cycles.end, CycleEnd::Bound(b) if b == max),
        "{}: {:?}",
        case.name,
        cycles.end
    );
    assert!(cycles.points.len() > 5, "{}", case.name);
    for p in &cycles.points {
        assert!(p.stable, "{}: {p:?}", case.name);
        assert!(p.trivial_multiplier_error < 1e-6, "{}: {p:?}", case.name);
    }
    if case.name.starts_with("Hopf") {
        let (omega, ell) = (case.parameters[1], case.parameters[2]);
        for p in &cycles.points {
            let radius = HopfNormalForm::cycle_radius(p.parameter, ell).unwrap();
            assert!((p.amplitude[0] - radius).abs() <= 1e-6, "{p:?}");
            assert!((p.period - HopfNormalForm::cycle_period(omega)).abs() <= 1e-6);
        }
    }
}

fn bench(c: &mut Criterion) {
    let (normal_form, bru) = (HopfNormalForm::new(), Brusselator::new());
    let cases = [
        Case {
            name: "Hopf normal form, mu from 0 to 1 (2 states)",
            field: &normal_form,
            parameters: vec![-0.5, 1.5, -1.0],
            index: 0,
            x0: vec![0.0, 0.0],
            range: (-0.5, 1.0),
        },
        Case {
            name: "Brusselator, b from 2 to 3, a = 1 (2 states)",
            field: &bru,
            parameters: vec![1.0, 1.0],
            index: 1,
            x0: Brusselator::equilibrium(1.0, 1.0).to_vec(),
            range: (1.0, 3.0),
        },
    ];
    let mut group = c.benchmark_group("branch of cycles");
    group.sample_size(10);
    for case in &cases {
        let hopf = case.hopf();
        for ntst in [20, 40] {
            for estimate_errors in [false, true] {
                let options = CycleOptions {
                    ntst,
                    ncol: 4,
                    min: case.range.0,
                    max: case.range.1,
                    max_points: 200,
                    estimate_errors,
                    ..Default::default()
                };
                let cycles = case.cycles(&hopf, &options);
                check(case, &cycles, case.range.1);
                let count = cycles.points.len();
                let errors = if estimate_errors {
                    ", period errors"
                } else {
                    ""
                };
                let last = cycles.points.last().unwrap();
                println!(
                    "{}, NTST {ntst}{errors}: {count} cycles, the last at {} with period {}",
                    case.name, last.parameter, last.period
                );
                group.throughput(Throughput::Elements(count as u64));
                group.bench_function(
                    BenchmarkId::new(
                        case.name,
                        format!("NTST {ntst}, NCOL 4{errors}, {count} cycles"),
                    ),
                    |b| b.iter(|| case.cycles(&hopf, &options)),
                );
            }
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
