//! The equilibrium side of the library on the textbook fields of `tests/systems` (exact
//! derivatives): whole branches of equilibria with eigenvalues at every point and their special
//! points located (the cusp's two folds, the Lorenz pitchfork and Hopf point, the Brusselator's
//! Hopf point); whole two-parameter curves (the cusp's fold curve through its cusp point, the
//! Bogdanov–Takens fold curve, the Hopf curves of the Brusselator, of Lorenz and of the
//! Bogdanov–Takens form up to its BT point); the normal-form coefficients at a located point
//! (fold a, pitchfork c, first Lyapunov l₁, exact and by differences of the Jacobian); and the
//! eigenvalues and stability of one Jacobian. Branches and curves report their points as
//! criterion's throughput (elements), so time per point = time / points.
//!
//! `cargo bench -p bifurcation --features bifurcation/bench --bench equilibria`

#[path = "../tests/systems/mod.rs"]
mod systems;

use bifurcation::{
    Branch, ContinuationOptions, Curve, CurveContinuation, CurveEnd, CurveKind, CurveOptions,
    EquilibriumContinuation, SpecialKind, SpecialPoint, Stability, Termination, VectorField,
    eigenvalues, normal_forms,
};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::DMatrix;
use std::hint::black_box;
use systems::{BogdanovTakens, Brusselator, ByDifferences, Cusp, DoubleHopf, Lorenz};

const SIGMA: f64 = 10.0;
const B: f64 = 8.0 / 3.0;
/// The one real root of x³ − 3x + 4: the cusp's equilibrium at (β₁, β₂) = (−4, 3).
const CUSP_START: f64 = -2.195_823_345_445_647;

/// Options for a run over [min, max], as `tests/textbook.rs` sets them.
fn options(min: f64, max: f64, initial_step: f64, max_step: f64) -> ContinuationOptions {
    ContinuationOptions {
        initial_step,
        max_step,
        min,
        max,
        max_points: 5000,
        ..Default::default()
    }
}

/// A branch of equilibria: the field, its parameters at the start, the free one, the start and
/// the options.
struct Run<'a> {
    name: &'static str,
    field: &'a dyn VectorField,
    parameters: Vec<f64>,
    index: usize,
    x0: Vec<f64>,
    options: ContinuationOptions,
}

impl Run<'_> {
    fn run(&self) -> Branch {
        EquilibriumContinuation {
            field: self.field,
            parameters: self.parameters.clone(),
            index: self.index,
        }
        .run(&self.x0, &self.options)
        .unwrap_or_else(|e| panic!("{}: the run does not start: {e}", self.name))
    }
}

/// The special points of `kind`, asserted to be `count`, and the branch ended at `bound`.
fn checked(branch: &Branch, kind: SpecialKind, count: usize, bound: f64, what: &str) {
    let found: Vec<f64> = branch
        .special_points
        .iter()
        .filter(|s| s.kind == kind)
        .map(|s| s.point.parameter)
        .collect();
    assert_eq!(
        found.len(),
        count,
        "{what}: expected {count} {kind}, got {:?}",
        branch
            .special_points
            .iter()
            .map(|s| (s.kind, s.point.parameter))
            .collect::<Vec<_>>()
    );
    assert!(
        matches!(branch.termination, Termination::Bound(b) if b == bound),
        "{what}: expected to end at {bound}, got {:?}",
        branch.termination
    );
}

fn first(branch: &Branch, kind: SpecialKind) -> SpecialPoint {
    branch
        .special_points
        .iter()
        .find(|s| s.kind == kind)
        .unwrap_or_else(|| panic!("no {kind} on the branch"))
        .clone()
}

fn cusp_branch(field: &Cusp) -> Run<'_> {
    Run {
        name: "cusp in beta1 at beta2 = 3 (1 state)",
        field,
        parameters: vec![-4.0, 3.0],
        index: 0,
        x0: vec![CUSP_START],
        options: options(-4.0, 4.0, 0.01, 0.05),
    }
}

fn lorenz_origin(field: &Lorenz) -> Run<'_> {
    Run {
        name: "Lorenz origin in r from 0 to 10 (3 states)",
        field,
        parameters: vec![SIGMA, 0.5, B],
        index: 1,
        x0: vec![0.0; 3],
        options: options(0.0, 10.0, 0.01, 0.1),
    }
}

fn lorenz_c_plus(field: &Lorenz) -> Run<'_> {
    Run {
        name: "Lorenz C+ in r from 2 to 30 (3 states)",
        field,
        parameters: vec![SIGMA, 2.0, B],
        index: 1,
        x0: Lorenz::nontrivial_equilibria(2.0, B)[0].to_vec(),
        options: options(2.0, 30.0, 0.01, 0.25),
    }
}

fn brusselator(field: &Brusselator) -> Run<'_> {
    Run {
        name: "Brusselator in b from 1 to 3, a = 1 (2 states)",
        field,
        parameters: vec![1.0, 1.0],
        index: 1,
        x0: Brusselator::equilibrium(1.0, 1.0).to_vec(),
        options: options(1.0, 3.0, 0.01, 0.05),
    }
}

fn branches(c: &mut Criterion) {
    let (cusp, lorenz, bru) = (Cusp::new(), Lorenz::new(), Brusselator::new());
    let runs = [
        (
            cusp_branch(&cusp),
            SpecialKind::LP,
            2,
            4.0,
            "2 LP at beta1 = ±2",
        ),
        (
            lorenz_origin(&lorenz),
            SpecialKind::BP,
            1,
            10.0,
            "BP at r = 1",
        ),
        (
            lorenz_c_plus(&lorenz),
            SpecialKind::HB,
            1,
            30.0,
            "HB at r = 470/19",
        ),
        (brusselator(&bru), SpecialKind::HB, 1, 3.0, "HB at b = 2"),
    ];
    let mut group = c.benchmark_group("branch of equilibria");
    for (run, kind, count, bound, what) in &runs {
        let branch = run.run();
        checked(&branch, *kind, *count, *bound, run.name);
        let points = branch.points.len();
        println!("{}: {points} points, {what}", run.name);
        group.throughput(Throughput::Elements(points as u64));
        group.bench_function(
            BenchmarkId::new(run.name, format!("{points} points, {what}")),
            |b| b.iter(|| run.run()),
        );
    }
    group.finish();
}

/// A curve: the field, its parameters at the start, the two free ones, the kind, the start
/// and the options.
struct Trace<'a> {
    name: &'static str,
    field: &'a dyn VectorField,
    parameters: Vec<f64>,
    indices: [usize; 2],
    kind: CurveKind,
    x0: Vec<f64>,
    options: CurveOptions,
}

impl Trace<'_> {
    fn run(&self) -> Curve {
        CurveContinuation {
            field: self.field,
            parameters: self.parameters.clone(),
            indices: self.indices,
            kind: self.kind,
        }
        .run(&self.x0, &self.options)
        .unwrap_or_else(|e| panic!("{}: the curve does not start: {e}", self.name))
    }
}

fn curve_options(direction: f64, bounds: [(f64, f64); 2]) -> CurveOptions {
    CurveOptions {
        initial_step: 0.01 * direction,
        max_step: 0.05,
        bounds,
        max_points: 2000,
        ..Default::default()
    }
}

fn curves(c: &mut Criterion) {
    let (cusp, lorenz, bru) = (Cusp::new(), Lorenz::new(), Brusselator::new());
    let bt = BogdanovTakens::new(-1.0);

    // The starts: special points of the branches above (and, for BT, of a run in β₁ at β₂ = −1
    // as in `tests/curves.rs`).
    let lp = first(&cusp_branch(&cusp).run(), SpecialKind::LP);
    let hb_bru = first(&brusselator(&bru).run(), SpecialKind::HB);
    let hb_lorenz = first(&lorenz_c_plus(&lorenz).run(), SpecialKind::HB);
    let bt_branch = Run {
        name: "Bogdanov-Takens in beta1 at beta2 = -1",
        field: &bt,
        parameters: vec![-1.0, -1.0],
        index: 0,
        x0: BogdanovTakens::equilibria(-1.0, -1.0)[1].to_vec(),
        options: ContinuationOptions {
            max: 1.0,
            max_step: 0.05,
            ..Default::default()
        },
    }
    .run();
    let (bt_lp, bt_hb) = (
        first(&bt_branch, SpecialKind::LP),
        first(&bt_branch, SpecialKind::HB),
    );
    let bt_box = [(-1.0, 1.0), (-2.0, 1.0)];

    let traces = [
        Trace {
            name: "cusp fold curve (beta1, beta2) through the cusp (1 state)",
            field: &cusp,
            parameters: vec![lp.point.parameter, 3.0],
            indices: [0, 1],
            kind: CurveKind::Fold,
            x0: lp.point.state.clone(),
            options: curve_options(-1.0, [(-5.0, 5.0), (-1.0, 3.5)]),
        },
        Trace {
            name: "Bogdanov-Takens fold curve (beta1, beta2) through BT (2 states)",
            field: &bt,
            parameters: vec![bt_lp.point.parameter, -1.0],
            indices: [0, 1],
            kind: CurveKind::Fold,
            x0: bt_lp.point.state.clone(),
            options: curve_options(1.0, bt_box),
        },
        Trace {
            name: "Brusselator Hopf curve (a, b) from a = 1 to 2 (2 states)",
            field: &bru,
            parameters: vec![1.0, hb_bru.point.parameter],
            indices: [0, 1],
            kind: CurveKind::Hopf,
            x0: hb_bru.point.state.clone(),
            options: curve_options(1.0, [(0.3, 2.0), (1.0, 5.0)]),
        },
        Trace {
            name: "Bogdanov-Takens Hopf curve (beta1, beta2) up to BT (2 states)",
            field: &bt,
            parameters: vec![bt_hb.point.parameter, -1.0],
            indices: [0, 1],
            kind: CurveKind::Hopf,
            x0: bt_hb.point.state.clone(),
            options: curve_options(1.0, bt_box),
        },
        Trace {
            name: "Lorenz Hopf curve (r, sigma) from sigma = 10 to 20 (3 states)",
            field: &lorenz,
            parameters: vec![SIGMA, hb_lorenz.point.parameter, B],
            indices: [1, 0],
            kind: CurveKind::Hopf,
            x0: hb_lorenz.point.state.clone(),
            options: curve_options(1.0, [(0.0, 100.0), (5.0, 20.0)]),
        },
    ];
    let expected: [(&[SpecialKind], CurveEnd); 5] = [
        (&[SpecialKind::CP], CurveEnd::Boundary),
        (&[SpecialKind::BT], CurveEnd::Boundary),
        (&[], CurveEnd::Boundary),
        (&[SpecialKind::BT], CurveEnd::BogdanovTakens),
        (&[], CurveEnd::Boundary),
    ];

    let mut group = c.benchmark_group("two-parameter curve");
    for (trace, (kinds, end)) in traces.iter().zip(expected) {
        let curve = trace.run();
        let found: Vec<SpecialKind> = curve.special_points.iter().map(|s| s.kind).collect();
        assert_eq!(found, kinds, "{}: {:?}", trace.name, curve.special_points);
        assert_eq!(curve.end, end, "{}", trace.name);
        if trace.kind == CurveKind::Hopf && trace.indices == [1, 0] {
            // Lorenz: every point on r = σ(σ+b+3)/(σ−b−1).
            for p in &curve.points {
                let [r, sigma] = p.parameters;
                assert!(
                    (r - Lorenz::hopf_r(sigma, B)).abs() <= 1e-8 * r,
                    "{}: off the Hopf curve at {p:?}",
                    trace.name
                );
            }
        }
        let points = curve.points.len();
        let what = if kinds.is_empty() {
            String::new()
        } else {
            format!(", {kinds:?} located")
        };
        println!("{}: {points} points{what}, end {end:?}", trace.name);
        group.throughput(Throughput::Elements(points as u64));
        group.bench_function(
            BenchmarkId::new(trace.name, format!("{points} points{what}")),
            |b| b.iter(|| trace.run()),
        );
    }
    group.finish();
}

/// The parameters, state and Jacobian at a located special point of `run`.
fn at(run: &Run, point: &SpecialPoint) -> (Vec<f64>, Vec<f64>, DMatrix<f64>) {
    let mut p = run.parameters.clone();
    p[run.index] = point.point.parameter;
    let x = point.point.state.clone();
    let n = run.field.dim();
    let (mut out, mut jx) = (vec![0.0; n], DMatrix::zeros(n, n));
    run.field.jacobian(&x, &p, &mut out, &mut jx).unwrap();
    (p, x, jx)
}

fn rel(value: f64, expected: f64) -> f64 {
    (value - expected).abs() / expected.abs()
}

fn coefficients(c: &mut Criterion) {
    let (cusp, lorenz, bru) = (Cusp::new(), Lorenz::new(), Brusselator::new());
    let mut group = c.benchmark_group("normal form");

    // Fold: the cusp's first LP, x = −1 at (β₁, β₂) = (2, 3), |a| = 3.
    let run = cusp_branch(&cusp);
    let lp = first(&run.run(), SpecialKind::LP);
    let (p, x, jx) = at(&run, &lp);
    for (name, field) in [
        ("exact B", &cusp as &dyn VectorField),
        ("B by differences", &ByDifferences(&cusp)),
    ] {
        let a = normal_forms::fold(field, &x, &p, &jx).unwrap();
        assert!((a.value.abs() - 3.0).abs() <= 1e-6, "{name}: a = {a:?}");
        println!("cusp LP, {name}: a = {a:?}");
        group.bench_function(
            format!("fold coefficient a, cusp LP (1 state), {name}"),
            |b| b.iter(|| normal_forms::fold(black_box(field), &x, &p, &jx).unwrap()),
        );
    }

    // Pitchfork: the Lorenz origin at r = 1, c = −σ/(2b(1+σ)).
    let run = lorenz_origin(&lorenz);
    let bp = first(&run.run(), SpecialKind::BP);
    let (p, x, jx) = at(&run, &bp);
    let exact = Lorenz::pitchfork_coefficient(SIGMA, B);
    for (name, field) in [
        ("exact B, C", &lorenz as &dyn VectorField),
        ("B, C by differences", &ByDifferences(&lorenz)),
    ] {
        let (c, kind) = normal_forms::pitchfork(field, &x, &p, &jx).unwrap();
        assert!(rel(c.value, exact) <= 1e-5, "{name}: c = {c:?}");
        assert_eq!(kind, "supercritical", "{name}");
        println!("Lorenz BP, {name}: c = {c:?} (exact {exact})");
        group.bench_function(
            format!("pitchfork coefficient c, Lorenz BP (3 states), {name}"),
            |b| b.iter(|| normal_forms::pitchfork(black_box(field), &x, &p, &jx).unwrap()),
        );
    }

    // Hopf: l₁ of Lorenz C+ at r_H and of the Brusselator at b = 2 (l₁ = −1/2).
    let run = lorenz_c_plus(&lorenz);
    let hb = first(&run.run(), SpecialKind::HB);
    let hopf_lorenz = (at(&run, &hb), Lorenz::hopf_omega(SIGMA, B));
    let run = brusselator(&bru);
    let hb = first(&run.run(), SpecialKind::HB);
    let hopf_bru = (at(&run, &hb), Brusselator::hopf_omega(1.0));
    for (system, field, ((p, x, jx), omega), exact) in [
        (
            "Lorenz HB (3 states)",
            &lorenz as &dyn VectorField,
            &hopf_lorenz,
            Lorenz::FIRST_LYAPUNOV_CLASSIC,
        ),
        (
            "Brusselator HB (2 states)",
            &bru as &dyn VectorField,
            &hopf_bru,
            Brusselator::first_lyapunov(1.0),
        ),
    ] {
        for (name, field) in [
            ("exact B, C", field),
            (
                "B, C by differences",
                &ByDifferences(field) as &dyn VectorField,
            ),
        ] {
            let l1 = normal_forms::hopf(field, x, p, jx, *omega).unwrap();
            assert!(
                rel(l1.value, exact) <= 1e-4,
                "{system}, {name}: l1 = {l1:?}"
            );
            println!("{system}, {name}: l1 = {l1:?} (exact {exact:e})");
            group.bench_function(
                format!("first Lyapunov coefficient l1, {system}, {name}"),
                |b| b.iter(|| normal_forms::hopf(black_box(field), x, p, jx, *omega).unwrap()),
            );
        }
    }
    group.finish();
}

/// A point of a field, and how many of its eigenvalues are right of the axis and on it.
struct Spectral<'a> {
    name: &'static str,
    field: &'a dyn VectorField,
    x: Vec<f64>,
    p: Vec<f64>,
    unstable: usize,
    neutral: usize,
}

fn stability(c: &mut Criterion) {
    let (lorenz, bru) = (Lorenz::new(), Brusselator::new());
    let mut group = c.benchmark_group("eigenvalues");
    let r_h = Lorenz::hopf_r(SIGMA, B);
    let points = [
        Spectral {
            name: "Brusselator at (a, b) = (1, 1.5), 2×2, stable focus",
            field: &bru,
            x: Brusselator::equilibrium(1.0, 1.5).to_vec(),
            p: vec![1.0, 1.5],
            unstable: 0,
            neutral: 0,
        },
        Spectral {
            name: "Lorenz C+ at r = 20, 3×3, stable",
            field: &lorenz,
            x: Lorenz::nontrivial_equilibria(20.0, B)[0].to_vec(),
            p: vec![SIGMA, 20.0, B],
            unstable: 0,
            neutral: 0,
        },
        Spectral {
            name: "Lorenz C+ at r = r_H, 3×3, a pair on the axis",
            field: &lorenz,
            x: Lorenz::nontrivial_equilibria(r_h, B)[0].to_vec(),
            p: vec![SIGMA, r_h, B],
            unstable: 0,
            neutral: 2,
        },
        Spectral {
            name: "double Hopf origin at (mu1, mu2) = (-0.5, 0.25), 4×4, one unstable pair",
            field: &DoubleHopf,
            x: vec![0.0; 4],
            p: vec![-0.5, 0.25],
            unstable: 2,
            neutral: 0,
        },
    ];
    for point in &points {
        let (name, field, x, p) = (point.name, point.field, &point.x, &point.p);
        let n = field.dim();
        let (mut out, mut jx) = (vec![0.0; n], DMatrix::zeros(n, n));
        field.jacobian(x, p, &mut out, &mut jx).unwrap();
        let classification = eigenvalues(&jx).unwrap().classify();
        assert_eq!(
            (classification.unstable, classification.neutral),
            (point.unstable, point.neutral),
            "{name}: {classification:?}"
        );
        let expected = if point.unstable > 0 {
            Stability::Unstable
        } else if point.neutral > 0 {
            Stability::Neutral
        } else {
            Stability::Stable
        };
        assert_eq!(classification.stability, expected, "{name}");
        group.bench_function(format!("{name}: eigenvalues"), |b| {
            b.iter(|| eigenvalues(black_box(&jx)).unwrap())
        });
        group.bench_function(
            format!("{name}: Jacobian, eigenvalues and classification"),
            |b| {
                b.iter(|| {
                    field.jacobian(black_box(x), p, &mut out, &mut jx).unwrap();
                    eigenvalues(&jx).unwrap().classify()
                })
            },
        );
    }
    group.finish();
}

criterion_group!(benches, branches, curves, coefficients, stability);
criterion_main!(benches);
