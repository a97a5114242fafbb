//! Continuation of the textbook systems in `tests/systems` against their known answers: the
//! location of every special point, its normal-form coefficient and criticality, the stability
//! along each branch, the absence of spurious points, branch switching, two-parameter fold
//! curves, and how failures are reported.
//!
//! All systems have exact second and third derivatives, so the coefficients are compared with
//! their closed forms to ~1e-10 (relative); locations are checked to 1e-10 unless stated.
//! Each test prints the errors it achieved (`cargo test -- --nocapture` shows them).

use crate::systems;

use bifurcation::{
    Branch, ContinuationOptions, CurveContinuation, CurveEnd, CurveKind, CurveOptions,
    EquilibriumContinuation, FieldError, SpecialKind, SpecialPoint, StartError, Termination,
    VectorField,
};
use nalgebra::DMatrix;
use systems::{BogdanovTakens, Brusselator, Cusp, Fold, HopfNormalForm, Lorenz, Pitchfork};

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// Options for a run over [min, max] starting with `initial_step`.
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

fn run(
    field: &dyn VectorField,
    parameters: &[f64],
    index: usize,
    x0: &[f64],
    options: &ContinuationOptions,
) -> Branch {
    EquilibriumContinuation {
        field,
        parameters: parameters.to_vec(),
        index,
    }
    .run(x0, options)
    .expect("the run starts")
}

/// The special points of `kind`, in order along the branch.
fn of_kind(branch: &Branch, kind: SpecialKind) -> Vec<&SpecialPoint> {
    branch
        .special_points
        .iter()
        .filter(|s| s.kind == kind)
        .collect()
}

/// Asserts the numbers of LP, BP and HB points (nothing spurious, nothing missed).
fn assert_counts(branch: &Branch, lp: usize, bp: usize, hb: usize, what: &str) {
    let counts =
        [SpecialKind::LP, SpecialKind::BP, SpecialKind::HB].map(|kind| of_kind(branch, kind).len());
    assert_eq!(
        counts,
        [lp, bp, hb],
        "{what}: expected [LP, BP, HB] = [{lp}, {bp}, {hb}], got {:?}",
        branch
            .special_points
            .iter()
            .map(|s| (s.kind, s.point.parameter))
            .collect::<Vec<_>>()
    );
}

fn assert_bound(branch: &Branch, bound: f64, what: &str) {
    assert!(
        matches!(branch.termination, Termination::Bound(b) if b == bound),
        "{what}: expected to end at the bound {bound}, got {:?}",
        branch.termination
    );
}

fn rel(value: f64, expected: f64) -> f64 {
    (value - expected).abs() / expected.abs().max(1e-300)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, a| m.max(a.abs()))
}

// ---------------------------------------------------------------------------------------------
// Codimension one in one parameter
// ---------------------------------------------------------------------------------------------

/// ẋ = μ − x²: one LP at (0, 0) with |a| = 1; the branch turns there, from the stable upper
/// half x = √μ to the unstable lower half x = −√μ.
#[test]
fn fold_normal_form() {
    let branch = run(
        &Fold::new(),
        &[1.0],
        0,
        &[1.0],
        &options(-1.0, 2.0, -0.01, 0.05),
    );
    assert_counts(&branch, 1, 0, 0, "fold");
    let lp = of_kind(&branch, SpecialKind::LP)[0];
    let (x, mu) = (lp.point.state[0], lp.point.parameter);
    let a = lp.coefficient.expect("fold coefficient");
    eprintln!(
        "fold: LP at x = {x:.3e}, mu = {mu:.3e}, |a| - 1 = {:.3e}",
        a.abs() - 1.0
    );
    assert!(x.abs() <= 1e-10, "fold x = {x}");
    assert!(mu.abs() <= 1e-10, "fold mu = {mu}");
    assert!(
        (a.abs() - Fold::NORMAL_FORM_A.abs()).abs() <= 1e-12,
        "a = {a}"
    );
    assert!(lp.criticality.is_none());
    // The branch is μ = x², stable exactly on the upper half.
    for p in &branch.points {
        let x = p.state[0];
        assert!((p.parameter - x * x).abs() <= 1e-12, "{p:?}");
        if x.abs() > 1e-9 {
            assert_eq!(p.stable, x > 0.0, "{p:?}");
        }
    }
    // It passes the fold and comes back: parameter down to 0, then up to the bound on the
    // lower half.
    assert!(branch.points[0].stable);
    let last = branch.points.last().unwrap();
    assert!(!last.stable);
    assert!((last.state[0] + 2f64.sqrt()).abs() <= 1e-12, "{last:?}");
    assert_bound(&branch, 2.0, "fold");
    let lp_arclength = lp.point.arclength;
    assert!(
        branch
            .points
            .iter()
            .all(|p| (p.arclength < lp_arclength) == (p.state[0] > 0.0))
    );
}

/// ẋ = μx ∓ x³: a BP at (0, 0) with the right criticality and |c| = 1; the trivial branch
/// loses stability there.
#[test]
fn pitchforks() {
    for (field, expected) in [
        (Pitchfork::supercritical(), "supercritical"),
        (Pitchfork::subcritical(), "subcritical"),
    ] {
        let branch = run(&field, &[-0.5], 0, &[0.0], &options(-1.0, 1.0, 0.01, 0.05));
        assert_counts(&branch, 0, 1, 0, expected);
        let bp = of_kind(&branch, SpecialKind::BP)[0];
        let c = bp.coefficient.expect("pitchfork coefficient");
        eprintln!(
            "{expected} pitchfork: BP at mu = {:.3e}, x = {:.3e}, c = {c}",
            bp.point.parameter, bp.point.state[0]
        );
        assert!(bp.point.parameter.abs() <= 1e-10, "{}", bp.point.parameter);
        assert!(bp.point.state[0].abs() <= 1e-10);
        assert_eq!(bp.criticality.as_deref(), Some(expected));
        // c is invariant under q → −q, so its sign is s itself.
        assert!((c - field.s).abs() <= 1e-12, "c = {c}, s = {}", field.s);
        for p in &branch.points {
            assert_eq!(p.state[0], 0.0);
            if p.parameter.abs() > 1e-9 {
                assert_eq!(p.stable, p.parameter < 0.0, "{p:?}");
            }
        }
        assert_bound(&branch, 1.0, expected);
    }
}

/// ż = (μ + iω)z + ℓ|z|²z: HB at μ = 0 with l₁ = 2ℓ/ω and the criticality of the sign of ℓ.
#[test]
fn hopf_normal_form() {
    let omega = 1.5;
    for (ell, expected) in [(-1.0, "supercritical"), (1.0, "subcritical")] {
        let branch = run(
            &HopfNormalForm::new(),
            &[-0.5, omega, ell],
            0,
            &[0.0, 0.0],
            &options(-1.0, 1.0, 0.01, 0.05),
        );
        assert_counts(&branch, 0, 0, 1, expected);
        let hb = of_kind(&branch, SpecialKind::HB)[0];
        let l1 = hb.coefficient.expect("first Lyapunov coefficient");
        let exact = HopfNormalForm::first_lyapunov(omega, ell);
        eprintln!(
            "Hopf normal form ({expected}): HB at mu = {:.3e}, l1 = {l1} (exact {exact}, rel err {:.3e})",
            hb.point.parameter,
            rel(l1, exact)
        );
        assert!(hb.point.parameter.abs() <= 1e-10, "{}", hb.point.parameter);
        assert!(max_abs(&hb.point.state) <= 1e-12);
        assert!(rel(l1, exact) <= 1e-10, "l1 = {l1}, exact {exact}");
        assert_eq!(hb.criticality.as_deref(), Some(expected));
        // Eigenvalues ±iω at the point.
        for &(re, im) in &hb.point.eigenvalues {
            assert!(re.abs() <= 1e-10 && (im.abs() - omega).abs() <= 1e-12);
        }
        assert!(branch.points[0].stable && !branch.points.last().unwrap().stable);
    }
}

/// Lorenz, origin: the symmetric pitchfork at r = 1 with c = −σ/(2b(1+σ)) (supercritical), and
/// nothing else up to r = 10 — in particular not the neutral saddle (eigenvalues ±b) at
/// r = 1 + b(b+σ+1)/σ, where the Hopf test function changes sign too.
#[test]
fn lorenz_pitchfork_of_the_origin() {
    let (sigma, b) = (10.0, 8.0 / 3.0);
    let branch = run(
        &Lorenz::new(),
        &[sigma, 0.5, b],
        1,
        &[0.0; 3],
        &options(0.0, 10.0, 0.01, 0.1),
    );
    assert_counts(&branch, 0, 1, 0, "Lorenz origin");
    let bp = of_kind(&branch, SpecialKind::BP)[0];
    let r = bp.point.parameter;
    let c = bp.coefficient.expect("pitchfork coefficient");
    let exact = Lorenz::pitchfork_coefficient(sigma, b);
    eprintln!(
        "Lorenz BP: r - 1 = {:.3e}, c = {c} (exact {exact}, rel err {:.3e})",
        r - 1.0,
        rel(c, exact)
    );
    assert!((r - Lorenz::PITCHFORK_R).abs() <= 1e-10, "r = {r}");
    assert!(max_abs(&bp.point.state) <= 1e-12);
    assert_eq!(bp.criticality.as_deref(), Some("supercritical"));
    assert!(rel(c, exact) <= 1e-10, "c = {c}, exact {exact}");
    // The neutral saddle is on this branch: the sum of two real eigenvalues changes sign.
    let r_ns = 1.0 + b * (b + sigma + 1.0) / sigma;
    assert!(branch.points.first().unwrap().parameter < r_ns);
    assert!(branch.points.last().unwrap().parameter > r_ns);
    for p in &branch.points {
        assert_eq!(p.unstable, usize::from(p.parameter > 1.0), "{p:?}");
    }
    assert_bound(&branch, 10.0, "Lorenz origin");
}

/// Lorenz, C+ from r = 2: the subcritical Hopf at r_H = 470/19 with l₁ = 2.6551897258367143e-4,
/// eigenvalues ±iω (ω = 4√2090/19) and −41/3, and nothing else up to r = 30.
#[test]
fn lorenz_hopf_of_c_plus() {
    let (sigma, b) = (10.0, 8.0 / 3.0);
    let start = Lorenz::nontrivial_equilibria(2.0, b)[0];
    let branch = run(
        &Lorenz::new(),
        &[sigma, 2.0, b],
        1,
        &start,
        &options(2.0, 30.0, 0.01, 0.25),
    );
    assert_counts(&branch, 0, 0, 1, "Lorenz C+");
    let hb = of_kind(&branch, SpecialKind::HB)[0];
    let r = hb.point.parameter;
    let r_h = 470.0 / 19.0;
    let l1 = hb.coefficient.expect("first Lyapunov coefficient");
    eprintln!(
        "Lorenz HB: r - r_H = {:.3e}, l1 = {l1:e} (rel err {:.3e})",
        r - r_h,
        rel(l1, Lorenz::FIRST_LYAPUNOV_CLASSIC)
    );
    assert!((r - r_h).abs() <= 1e-10, "r = {r}, r_H = {r_h}");
    assert!((r_h - Lorenz::hopf_r(sigma, b)).abs() <= 1e-13);
    let expected_state = Lorenz::nontrivial_equilibria(r, b)[0];
    for (x, e) in hb.point.state.iter().zip(expected_state) {
        assert!((x - e).abs() <= 1e-10, "{:?}", hb.point.state);
    }
    assert!(
        rel(l1, Lorenz::FIRST_LYAPUNOV_CLASSIC) <= 1e-8,
        "l1 = {l1:e}, exact {:e}",
        Lorenz::FIRST_LYAPUNOV_CLASSIC
    );
    assert_eq!(hb.criticality.as_deref(), Some("subcritical"));
    let omega = Lorenz::hopf_omega(sigma, b);
    let eig = &hb.point.eigenvalues;
    assert!(
        eig[0].0.abs() <= 1e-9 && (eig[0].1.abs() - omega).abs() <= 1e-9,
        "{eig:?}"
    );
    assert!(
        eig[1].0.abs() <= 1e-9 && (eig[1].1.abs() - omega).abs() <= 1e-9,
        "{eig:?}"
    );
    assert!(
        (eig[2].0 + 41.0 / 3.0).abs() <= 1e-9 && eig[2].1 == 0.0,
        "{eig:?}"
    );
    // Every point is C+, stable before r_H and with two unstable eigenvalues after.
    for p in &branch.points {
        let e = Lorenz::nontrivial_equilibria(p.parameter, b)[0];
        assert!(
            p.state.iter().zip(e).all(|(x, e)| (x - e).abs() <= 1e-10),
            "{p:?}"
        );
        assert_eq!(p.unstable, if p.parameter > r_h { 2 } else { 0 }, "{p:?}");
    }
    assert_bound(&branch, 30.0, "Lorenz C+");
}

/// Brusselator, a = 1: the supercritical Hopf at b = 2 with l₁ = −1/2, and no LP or BP
/// (det f_x = a² ≠ 0).
#[test]
fn brusselator_hopf() {
    let a = 1.0;
    let branch = run(
        &Brusselator::new(),
        &[a, 1.0],
        1,
        &Brusselator::equilibrium(a, 1.0),
        &options(1.0, 3.0, 0.01, 0.05),
    );
    assert_counts(&branch, 0, 0, 1, "Brusselator");
    let hb = of_kind(&branch, SpecialKind::HB)[0];
    let l1 = hb.coefficient.expect("first Lyapunov coefficient");
    eprintln!(
        "Brusselator HB: b - 2 = {:.3e}, l1 + 1/2 = {:.3e}",
        hb.point.parameter - 2.0,
        l1 + 0.5
    );
    assert!((hb.point.parameter - Brusselator::hopf_b(a)).abs() <= 1e-10);
    let e = Brusselator::equilibrium(a, hb.point.parameter);
    assert!((hb.point.state[0] - e[0]).abs() <= 1e-10 && (hb.point.state[1] - e[1]).abs() <= 1e-10);
    assert!((l1 - -0.5).abs() <= 1e-10, "l1 = {l1}");
    assert!((Brusselator::first_lyapunov(a) - -0.5).abs() <= 1e-15);
    assert_eq!(hb.criticality.as_deref(), Some("supercritical"));
    for &(re, im) in &hb.point.eigenvalues {
        assert!(re.abs() <= 1e-10 && (im.abs() - Brusselator::hopf_omega(a)).abs() <= 1e-10);
    }
    for p in &branch.points {
        if (p.parameter - 2.0).abs() > 1e-9 {
            assert_eq!(p.stable, p.parameter < 2.0, "{p:?}");
        }
    }
    assert_bound(&branch, 3.0, "Brusselator");
}

/// Bogdanov–Takens normal form at fixed β₂ < 0, continued in β₁: the branch turns at the LP on
/// the fold curve β₁ = β₂²/4 (x = −β₂/2, |a| = 2/|β₂|) and on its way back crosses the Hopf
/// curve β₁ = 0 at the origin (ω = √(−β₂), l₁ = s/(2ω³(1+ω²))).
#[test]
fn bogdanov_takens_fold_and_hopf() {
    let beta2 = -0.8;
    for s in [-1.0, 1.0] {
        let field = BogdanovTakens::new(s);
        let start = BogdanovTakens::equilibria(-0.5, beta2)[0];
        let branch = run(
            &field,
            &[-0.5, beta2],
            0,
            &start,
            &options(-0.5, 0.5, 0.01, 0.05),
        );
        assert_counts(&branch, 1, 0, 1, "Bogdanov-Takens, beta2 < 0");
        let lp = of_kind(&branch, SpecialKind::LP)[0];
        let a = lp.coefficient.expect("fold coefficient");
        eprintln!(
            "BT s = {s}: LP beta1 - beta2^2/4 = {:.3e}, x + beta2/2 = {:.3e}, |a| = {}",
            lp.point.parameter - BogdanovTakens::fold_beta1(beta2),
            lp.point.state[0] + beta2 / 2.0,
            a.abs()
        );
        assert!((lp.point.parameter - BogdanovTakens::fold_beta1(beta2)).abs() <= 1e-10);
        assert!((lp.point.state[0] + beta2 / 2.0).abs() <= 1e-10);
        assert!(lp.point.state[1].abs() <= 1e-12);
        assert!((a.abs() - 2.0 / beta2.abs()).abs() <= 1e-10, "a = {a}");
        // Back along the other half, through the Hopf curve β₁ = 0.
        let hb = of_kind(&branch, SpecialKind::HB)[0];
        assert!(hb.point.arclength > lp.point.arclength);
        let l1 = hb.coefficient.expect("first Lyapunov coefficient");
        let exact = field.hopf_first_lyapunov(beta2);
        eprintln!(
            "BT s = {s}: HB beta1 = {:.3e}, l1 rel err {:.3e}",
            hb.point.parameter,
            rel(l1, exact)
        );
        assert!(hb.point.parameter.abs() <= 1e-10);
        assert!(max_abs(&hb.point.state) <= 1e-10);
        assert!(rel(l1, exact) <= 1e-10, "l1 = {l1}, exact {exact}");
        let expected = if s < 0.0 {
            "supercritical"
        } else {
            "subcritical"
        };
        assert_eq!(hb.criticality.as_deref(), Some(expected));
        let omega = BogdanovTakens::hopf_omega(beta2);
        assert!((hb.point.eigenvalues[0].1.abs() - omega).abs() <= 1e-10);
        assert_bound(&branch, -0.5, "Bogdanov-Takens, beta2 < 0");
    }
}

/// Bogdanov–Takens normal form at fixed β₂ > 0: at β₁ = 0 the origin is a neutral saddle
/// (eigenvalues ±√β₂); the Hopf test function changes sign there but no HB is reported. The
/// LP on the fold curve is still found.
#[test]
fn bogdanov_takens_neutral_saddle_is_not_hopf() {
    let beta2 = 1.0;
    for s in [-1.0, 1.0] {
        let field = BogdanovTakens::new(s);
        // The upper equilibrium x = (−β₂ + √(β₂² − 4β₁))/2 passes the origin at β₁ = 0.
        let start = BogdanovTakens::equilibria(-0.5, beta2)[0];
        let branch = run(
            &field,
            &[-0.5, beta2],
            0,
            &start,
            &options(-0.5, 0.5, 0.01, 0.05),
        );
        assert_counts(&branch, 1, 0, 0, "Bogdanov-Takens, beta2 > 0");
        // The test function λ₁ + λ₂ = trace = s x did change sign on the branch, at a saddle.
        let crossing = branch.points.windows(2).find(|w| {
            let sum = |p: &bifurcation::Point| p.eigenvalues.iter().map(|e| e.0).sum::<f64>();
            sum(&w[0]) * sum(&w[1]) < 0.0
        });
        let w = crossing.expect("the Hopf test function changes sign");
        assert!(w[0].parameter.abs() < 0.1 && w[0].eigenvalues.iter().all(|e| e.1 == 0.0));
        assert!(w[0].unstable == 1 && w[1].unstable == 1);
        let lp = of_kind(&branch, SpecialKind::LP)[0];
        assert!((lp.point.parameter - BogdanovTakens::fold_beta1(beta2)).abs() <= 1e-10);
        assert!((lp.point.state[0] + beta2 / 2.0).abs() <= 1e-10);
    }
}

/// A step that lands exactly on a special point (a test function exactly zero at a computed
/// point, as on a trivial branch with round steps) or a bound exactly at one must still report
/// it, once; and the point at a bound is not duplicated.
#[test]
fn special_points_exactly_on_a_step_or_a_bound() {
    let (sigma, b) = (10.0, 8.0 / 3.0);
    let lorenz = Lorenz::new();
    let fixed = |min, max, step| options(min, max, step, step);
    // The origin from r = 0 in steps of 0.25: a point at r = 1 exactly, and at the bound 3.
    let branch = run(
        &lorenz,
        &[sigma, 0.0, b],
        1,
        &[0.0; 3],
        &fixed(-1.0, 3.0, 0.25),
    );
    assert!(branch.points.iter().any(|p| p.parameter == 1.0));
    assert_counts(&branch, 0, 1, 0, "Lorenz origin, steps of 0.25");
    let bp = of_kind(&branch, SpecialKind::BP)[0];
    assert_eq!(bp.point.parameter, 1.0);
    assert_eq!(bp.criticality.as_deref(), Some("supercritical"));
    let c = bp.coefficient.expect("pitchfork coefficient");
    assert!(
        rel(c, Lorenz::pitchfork_coefficient(sigma, b)) <= 1e-10,
        "c = {c}"
    );
    assert!(
        branch
            .points
            .windows(2)
            .all(|w| w[1].parameter > w[0].parameter),
        "{:?}",
        branch
            .points
            .iter()
            .map(|p| p.parameter)
            .collect::<Vec<_>>()
    );
    assert_eq!(branch.points.last().unwrap().parameter, 3.0);
    assert_bound(&branch, 3.0, "Lorenz origin, steps of 0.25");
    // Branch switching works from that exactly-hit branch point.
    let switched = EquilibriumContinuation {
        field: &lorenz as &dyn VectorField,
        parameters: vec![sigma, 0.0, b],
        index: 1,
    }
    .switch_branch(bp, &options(0.0, 3.0, 0.01, 0.1), &mut |_| {})
    .expect("branch switching");
    for p in &switched.points {
        let e = Lorenz::nontrivial_equilibria(p.parameter, b)[0];
        assert!(
            (p.state[0] * p.state[0] - e[0] * e[0]).abs() <= 1e-10,
            "{p:?}"
        );
        assert!((p.state[2] - e[2]).abs() <= 1e-10, "{p:?}");
    }
    assert_bound(
        &switched,
        3.0,
        "Lorenz C+ from the exactly-hit branch point",
    );

    // The Hopf normal form from μ = −1 in steps of 0.5: a point at μ = 0 exactly.
    let branch = run(
        &HopfNormalForm::new(),
        &[-1.0, 1.0, -1.0],
        0,
        &[0.0, 0.0],
        &fixed(-2.0, 2.0, 0.5),
    );
    assert_counts(&branch, 0, 0, 1, "Hopf normal form, steps of 0.5");
    let hb = of_kind(&branch, SpecialKind::HB)[0];
    assert_eq!(hb.point.parameter, 0.0);
    let l1 = hb.coefficient.expect("first Lyapunov coefficient");
    assert!(
        rel(l1, HopfNormalForm::first_lyapunov(1.0, -1.0)) <= 1e-12,
        "l1 = {l1}"
    );
    assert_eq!(hb.criticality.as_deref(), Some("supercritical"));

    // A run that ends exactly at the branch point: r ∈ [0, 1].
    let branch = run(
        &lorenz,
        &[sigma, 0.5, b],
        1,
        &[0.0; 3],
        &options(0.0, 1.0, 0.01, 0.1),
    );
    assert_counts(&branch, 0, 1, 0, "Lorenz origin up to r = 1");
    assert_eq!(of_kind(&branch, SpecialKind::BP)[0].point.parameter, 1.0);
    assert_bound(&branch, 1.0, "Lorenz origin up to r = 1");
}

// ---------------------------------------------------------------------------------------------
// Two parameters: the fold curve of the cusp
// ---------------------------------------------------------------------------------------------

/// Cusp ẋ = β₁ + β₂x − x³: the two LPs of a run in β₁ at β₂ = 3 (β₁ = ±2, x = ∓1, |a| = 3),
/// then the fold curve in (β₁, β₂) from the first: every point on 4β₂³ = 27β₁² (and exactly
/// (β₁, β₂) = (−2x³, 3x²)). The curve is traced towards the cusp (0, 0).
#[test]
fn cusp_fold_curve() {
    let field = Cusp::new();
    let x0 = -2.195_823_345_445_647; // the one real root of x³ − 3x + 4
    let branch = run(
        &field,
        &[-4.0, 3.0],
        0,
        &[x0],
        &options(-4.0, 4.0, 0.01, 0.05),
    );
    assert_counts(&branch, 2, 0, 0, "cusp, beta2 = 3");
    let lps = of_kind(&branch, SpecialKind::LP);
    for (lp, (b1, x)) in lps.iter().zip([(2.0, -1.0), (-2.0, 1.0)]) {
        let a = lp.coefficient.expect("fold coefficient");
        eprintln!(
            "cusp LP: beta1 error {:.3e}, x error {:.3e}, |a| - 3 = {:.3e}",
            lp.point.parameter - b1,
            lp.point.state[0] - x,
            a.abs() - 3.0
        );
        assert!((lp.point.parameter - b1).abs() <= 1e-10);
        assert!((lp.point.state[0] - x).abs() <= 1e-10);
        assert!((a.abs() - 3.0).abs() <= 1e-10, "a = {a}");
    }
    let lp = lps[0];
    let curve = CurveContinuation {
        field: &field as &dyn VectorField,
        parameters: vec![lp.point.parameter, 3.0],
        indices: [0, 1],
        kind: CurveKind::Fold,
    }
    .run(
        &lp.point.state,
        &CurveOptions {
            // Towards decreasing β₂, i.e. towards the cusp.
            initial_step: -0.01,
            max_step: 0.05,
            bounds: [(-5.0, 5.0), (-1.0, 3.5)],
            max_points: 2000,
            ..Default::default()
        },
    )
    .expect("the fold curve starts");
    let mut worst_curve = 0.0f64;
    let mut worst_parametrization = 0.0f64;
    for p in &curve.points {
        let [b1, b2] = p.parameters;
        let scale = 1f64.max(b1.abs()).max(b2.abs());
        let residual = Cusp::fold_curve_residual(b1, b2).abs() / scale;
        worst_curve = worst_curve.max(residual);
        assert!(residual <= 1e-9, "off the fold curve: {p:?}");
        let x = p.state[0];
        let (e1, e2) = Cusp::fold_point(x);
        let error = (b1 - e1).abs().max((b2 - e2).abs());
        worst_parametrization = worst_parametrization.max(error);
        assert!(error <= 1e-10, "{p:?}");
        assert!(b2 >= -1e-12, "the fold curve has beta2 >= 0: {p:?}");
    }
    let nearest = curve
        .points
        .iter()
        .map(|p| p.parameters[0].abs().max(p.parameters[1].abs()))
        .fold(f64::INFINITY, f64::min);
    let last = curve.points.last().unwrap();
    eprintln!(
        "cusp fold curve: {} points, end {:?}, worst |4b2^3 - 27b1^2|/scale {worst_curve:.3e}, \
         worst |beta - (-2x^3, 3x^2)| {worst_parametrization:.3e}, nearest to the cusp {nearest:.3e}, \
         last point {:?}",
        curve.points.len(),
        curve.end,
        last.parameters
    );
    assert_eq!(curve.kind, CurveKind::Fold);
    assert!(nearest <= 1e-2, "nearest {nearest}");
    // In (x, β₁, β₂) the fold curve is smooth through the cusp and the defining system is
    // regular there: the continuation passes through it onto the other half (x > 0, β₁ < 0),
    // reports the cusp, and ends on the boundary β₂ = 3.5.
    assert_eq!(curve.end, CurveEnd::Boundary);
    assert!(last.state[0] > 0.0 && last.parameters[0] < 0.0, "{last:?}");
    assert!((last.parameters[1] - 3.5).abs() <= 1e-10, "{last:?}");
    let kinds: Vec<SpecialKind> = curve.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [SpecialKind::CP], "{:?}", curve.special_points);
    let cp = &curve.special_points[0];
    let [b1, b2] = cp.point.parameters;
    eprintln!(
        "cusp point: beta = ({b1:.3e}, {b2:.3e}), x = {:.3e}, coefficients {:?}",
        cp.point.state[0], cp.coefficients
    );
    assert!(b1.abs() <= 1e-10 && b2.abs() <= 1e-8, "{cp:?}");
    assert!(cp.point.state[0].abs() <= 1e-8, "{cp:?}");
    // The cusp coefficient c = ⅙⟨p, C(q, q, q)⟩ = −1.
    let c = cp
        .coefficients
        .iter()
        .find(|(n, _)| n == "c")
        .expect("c")
        .1
        .value;
    assert!((c + 1.0).abs() <= 1e-8, "c = {c}");
}

// ---------------------------------------------------------------------------------------------
// Branch switching
// ---------------------------------------------------------------------------------------------

/// Supercritical pitchfork: from the BP the switched branch is x = ±√μ (the sign follows the
/// sign of the initial step), stable.
#[test]
fn switch_at_the_supercritical_pitchfork() {
    let field = Pitchfork::supercritical();
    let continuation = EquilibriumContinuation {
        field: &field as &dyn VectorField,
        parameters: vec![-0.5],
        index: 0,
    };
    let trivial = continuation
        .run(&[0.0], &options(-1.0, 1.0, 0.01, 0.05))
        .unwrap();
    let bp = of_kind(&trivial, SpecialKind::BP)[0];
    for sign in [1.0, -1.0] {
        let new = continuation
            .switch_branch(bp, &options(-1.0, 1.0, sign * 0.01, 0.05), &mut |_| {})
            .expect("branch switching");
        assert_counts(&new, 0, 0, 0, "the nontrivial pitchfork branch");
        let mut worst = 0.0f64;
        for p in &new.points {
            let x = p.state[0];
            worst = worst.max((x * x - p.parameter).abs());
            assert!((x * x - p.parameter).abs() <= 1e-10, "{p:?}");
            assert!(x * sign > 0.0, "{p:?}");
            assert!(p.stable, "{p:?}");
        }
        eprintln!("pitchfork switch (sign {sign}): worst |x^2 - mu| = {worst:.3e}");
        let last = new.points.last().unwrap();
        assert!((last.state[0] - sign).abs() <= 1e-10, "{last:?}");
        assert_bound(&new, 1.0, "the nontrivial pitchfork branch");
    }
}

/// Lorenz at r = 1: the switched branch is C± = (±√(b(r−1)), ±√(b(r−1)), r − 1).
#[test]
fn switch_at_the_lorenz_pitchfork() {
    let (sigma, b) = (10.0, 8.0 / 3.0);
    let field = Lorenz::new();
    let continuation = EquilibriumContinuation {
        field: &field as &dyn VectorField,
        parameters: vec![sigma, 0.5, b],
        index: 1,
    };
    let origin = continuation
        .run(&[0.0; 3], &options(0.0, 5.0, 0.01, 0.1))
        .unwrap();
    let bp = of_kind(&origin, SpecialKind::BP)[0];
    for sign in [1.0, -1.0] {
        let new = continuation
            .switch_branch(bp, &options(0.0, 5.0, sign * 0.01, 0.1), &mut |_| {})
            .expect("branch switching");
        assert_counts(&new, 0, 0, 0, "Lorenz C±");
        let mut worst = 0.0f64;
        for p in &new.points {
            let (x, y, z, r) = (p.state[0], p.state[1], p.state[2], p.parameter);
            assert!(r > 1.0 && x * sign > 0.0, "{p:?}");
            let expected = sign * (b * (r - 1.0)).sqrt();
            let errors = [x - y, z - (r - 1.0), x * x - b * (r - 1.0)];
            let mut error = max_abs(&errors);
            if r - 1.0 > 1e-3 {
                error = error.max((x - expected).abs()).max((y - expected).abs());
            }
            worst = worst.max(error);
            assert!(error <= 1e-10, "{p:?}");
            // C± are stable for 1 < r < r_H.
            assert!(p.stable, "{p:?}");
        }
        eprintln!("Lorenz switch (sign {sign}): worst error {worst:.3e}");
        assert_bound(&new, 5.0, "Lorenz C±");
    }
}

// ---------------------------------------------------------------------------------------------
// Failures are reported
// ---------------------------------------------------------------------------------------------

/// ẋ = μ − x² at μ = −1 has no equilibrium: the run does not start.
#[test]
fn no_equilibrium_is_a_start_error() {
    for x0 in [0.0, 0.5, 3.0] {
        let result = EquilibriumContinuation {
            field: &Fold::new() as &dyn VectorField,
            parameters: vec![-1.0],
            index: 0,
        }
        .run(&[x0], &options(-2.0, 2.0, 0.01, 0.05));
        match result {
            Err(StartError::NoEquilibrium(failure)) => {
                assert!(!failure.to_string().is_empty())
            }
            other => panic!("expected NoEquilibrium from x0 = {x0}, got {other:?}"),
        }
    }
}

/// ẋ = μ − (x/ε)²: a fold whose radius of curvature in (x, μ) is ε²/2. Only f and f_x are
/// needed here (the defaults supply the rest).
struct SharpFold {
    epsilon: f64,
}

impl VectorField for SharpFold {
    fn dim(&self) -> usize {
        1
    }
    fn parameter_names(&self) -> Vec<String> {
        vec!["mu".into()]
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        out[0] = p[0] - (x[0] / self.epsilon).powi(2);
        Ok(())
    }
    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        self.eval(x, p, out)?;
        jx[(0, 0)] = -2.0 * x[0] / (self.epsilon * self.epsilon);
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        _x: &[f64],
        _p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        jp[(0, 0)] = 1.0;
        Ok(())
    }
}

/// Asserts that `branch` ended with a reported failure at its last point, and returns the
/// parameter there.
fn assert_failed(branch: &Branch, what: &str) -> f64 {
    match &branch.termination {
        Termination::Failed {
            parameter,
            state,
            reason,
            suggestion,
        } => {
            eprintln!(
                "{what}: {} points, failed at mu = {parameter:e}, x = {state:?}: {reason}",
                branch.points.len()
            );
            assert!(!reason.is_empty() && !suggestion.is_empty(), "{what}");
            let last = branch.points.last().unwrap();
            assert_eq!(*parameter, last.parameter, "{what}");
            assert_eq!(state, &last.state, "{what}");
            *parameter
        }
        other => panic!("{what}: expected a failure, got {other:?}"),
    }
}

/// A step that cannot shrink enough must end the run with `Termination::Failed` and a reason,
/// not as a short branch that looks complete:
/// - ẋ = μ − x² with min_step larger than the radius of curvature ½ of its fold: the corrector
///   hyperplane misses the branch (at the first step for min_step ≥ 2, after one step for
///   min_step = 0.9, before the fold);
/// - the sharp fold ẋ = μ − (x/ε)², ε = 10⁻³, with min_step 10⁻³: the run approaches the fold
///   and stops just before it, without reporting an LP it never crossed.
#[test]
fn a_corrector_that_cannot_converge_is_a_reported_failure() {
    let stiff = |min_step: f64| ContinuationOptions {
        initial_step: -min_step,
        min_step,
        max_step: min_step.max(0.1),
        min: -10.0,
        max: 10.0,
        ..Default::default()
    };
    for (step, points) in [(5.0, 1), (2.0, 1), (0.9, 2)] {
        let what = format!("fold, min_step {step}");
        let branch = run(&Fold::new(), &[1.0], 0, &[1.0], &stiff(step));
        let mu = assert_failed(&branch, &what);
        assert_eq!(branch.points.len(), points, "{what}");
        assert!(mu > 0.0, "{what}");
        assert_counts(&branch, 0, 0, 0, &what);
    }
    let epsilon = 1e-3;
    let branch = run(&SharpFold { epsilon }, &[1.0], 0, &[epsilon], &stiff(1e-3));
    let mu = assert_failed(&branch, "sharp fold, min_step 1e-3");
    assert!(mu > 0.0 && mu < 1e-2, "failed at mu = {mu}");
    assert!(branch.points.len() > 5);
    assert!(branch.points.iter().all(|p| p.state[0] > 0.0));
    assert_counts(&branch, 0, 0, 0, "sharp fold, min_step 1e-3");
    // With the default min_step the same run passes the fold.
    let branch = run(
        &SharpFold { epsilon },
        &[1.0],
        0,
        &[epsilon],
        &options(-1.0, 2.0, -0.01, 0.1),
    );
    assert_counts(&branch, 1, 0, 0, "sharp fold, default min_step");
    let lp = of_kind(&branch, SpecialKind::LP)[0];
    assert!(lp.point.parameter.abs() <= 1e-10 && lp.point.state[0].abs() <= 1e-10);
    // |a| = ½|f_xx| = 1/ε², here from the finite-difference default of B (exact up to rounding
    // for a quadratic field).
    let a = lp.coefficient.expect("fold coefficient");
    assert!(rel(a.abs(), 1.0 / (epsilon * epsilon)) <= 1e-8, "a = {a}");
    assert_bound(&branch, 2.0, "sharp fold, default min_step");
}
