//! Periodic orbits of textbook systems against their known answers, and collocation against
//! shooting (a second method on the project's integrator).

#[path = "cycles/curves.rs"]
mod curves;
#[path = "cycles/fold_normal_form.rs"]
mod fold_normal_form;
#[path = "cycles/seventh_trial.rs"]
mod seventh_trial;
use crate::systems;

use bifurcation::periodic::shooting::{self, ShootingOptions};
use bifurcation::{
    ContinuationOptions, CycleContinuation, CycleEnd, CycleOptions, CyclePoint, Cycles,
    EquilibriumContinuation, FieldError, SpecialKind, SpecialPoint, VectorField,
};
use nalgebra::DMatrix;
use std::f64::consts::PI;
use systems::HopfNormalForm;

/// ẍ − (μ − x²)ẋ + x = 0 as x' = y, y' = (μ − x²)y − x: a supercritical Hopf point at μ = 0,
/// cycles of amplitude 2√μ near it; at μ = 1 the classical van der Pol oscillator.
struct VanDerPol;

impl VectorField for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn parameter_names(&self) -> Vec<String> {
        vec!["mu".into()]
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        out[0] = x[1];
        out[1] = (p[0] - x[0] * x[0]) * x[1] - x[0];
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
        jx[(0, 0)] = 0.0;
        jx[(0, 1)] = 1.0;
        jx[(1, 0)] = -2.0 * x[0] * x[1] - 1.0;
        jx[(1, 1)] = p[0] - x[0] * x[0];
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        _p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        jp[(0, 0)] = 0.0;
        jp[(1, 0)] = x[1];
        Ok(())
    }
}

/// ż = (μ + i)z + |z|²z − |z|⁴z: ṙ = μr + r³ − r⁵, θ̇ = 1. A subcritical Hopf point at μ = 0;
/// cycles r² = (1 ± √(1 + 4μ))/2 of period 2π, the small ones unstable, folding with the large
/// stable ones at μ = −1/4, r² = 1/2.
struct Bautin;

impl VectorField for Bautin {
    fn dim(&self) -> usize {
        2
    }
    fn parameter_names(&self) -> Vec<String> {
        vec!["mu".into()]
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let r2 = x[0] * x[0] + x[1] * x[1];
        let g = p[0] + r2 - r2 * r2;
        out[0] = g * x[0] - x[1];
        out[1] = x[0] + g * x[1];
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
        let r2 = x[0] * x[0] + x[1] * x[1];
        let g = p[0] + r2 - r2 * r2;
        let dg = [2.0 * x[0] * (1.0 - 2.0 * r2), 2.0 * x[1] * (1.0 - 2.0 * r2)];
        jx[(0, 0)] = g + dg[0] * x[0];
        jx[(0, 1)] = dg[1] * x[0] - 1.0;
        jx[(1, 0)] = 1.0 + dg[0] * x[1];
        jx[(1, 1)] = g + dg[1] * x[1];
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        _p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        jp[(0, 0)] = x[0];
        jp[(1, 0)] = x[1];
        Ok(())
    }
}

/// The Hopf points of an equilibrium run of `field` in parameter `index` from x0.
fn hopf_points(
    field: &dyn VectorField,
    parameters: &[f64],
    index: usize,
    x0: &[f64],
    range: (f64, f64),
) -> Vec<SpecialPoint> {
    let branch = EquilibriumContinuation {
        field,
        parameters: parameters.to_vec(),
        index,
    }
    .run(
        x0,
        &ContinuationOptions {
            min: range.0,
            max: range.1,
            max_step: 0.05,
            ..Default::default()
        },
    )
    .expect("the equilibria continue");
    branch
        .special_points
        .into_iter()
        .filter(|s| s.kind == SpecialKind::HB)
        .collect()
}

fn cycles_from_hopf(
    field: &dyn VectorField,
    parameters: &[f64],
    hopf: &SpecialPoint,
    options: &CycleOptions,
) -> Cycles {
    let mut observer = |_: &CyclePoint| {};
    CycleContinuation {
        field,
        parameters: parameters.to_vec(),
        index: 0,
    }
    .from_hopf(hopf, options, &mut observer)
    .expect("the cycles start")
}

#[test]
fn hopf_normal_form_cycles_are_exact_circles_of_period_two_pi_over_omega() {
    let field = HopfNormalForm::new();
    let (omega, ell) = (1.5, -1.0);
    let parameters = [-0.5, omega, ell];
    let hopf = &hopf_points(&field, &parameters, 0, &[0.0, 0.0], (-0.5, 0.5))[0];
    let options = CycleOptions {
        max: 1.0,
        max_points: 100,
        ..Default::default()
    };
    let cycles = cycles_from_hopf(&field, &parameters, hopf, &options);
    assert!(
        matches!(cycles.end, CycleEnd::Bound(b) if b == 1.0),
        "{:?}",
        cycles.end
    );
    assert!(cycles.points.len() > 5);
    let mut worst = [0.0f64; 3];
    for p in &cycles.points {
        let radius = HopfNormalForm::cycle_radius(p.parameter, ell).unwrap();
        worst[0] = worst[0].max((p.amplitude[0] - radius).abs());
        // (∫|x|² dt)^½ of a circle of radius r is r (AUTO's L2-NORM).
        worst[0] = worst[0].max((p.l2_norm - radius).abs());
        worst[1] = worst[1].max((p.period - HopfNormalForm::cycle_period(omega)).abs());
        // The nontrivial multiplier exp(−4πμ/ω).
        let expected = (-4.0 * PI * p.parameter / omega).exp();
        let other = p
            .multipliers
            .iter()
            .map(|&(re, im)| (re - expected).hypot(im))
            .fold(f64::INFINITY, f64::min);
        worst[2] = worst[2].max(other / expected);
        assert!(p.stable, "{p:?}");
        assert!(
            p.trivial_multiplier_error < 1e-8,
            "{}",
            p.trivial_multiplier_error
        );
    }
    println!(
        "radius {:.2e}, period {:.2e}, multiplier {:.2e}",
        worst[0], worst[1], worst[2]
    );
    assert!(worst[0] < 1e-8, "{worst:?}");
    assert!(worst[1] < 1e-9, "{worst:?}");
    assert!(worst[2] < 1e-7, "{worst:?}");
    assert!(
        cycles.special_points.is_empty(),
        "{:?}",
        cycles.special_points
    );
}

#[test]
fn van_der_pol_grows_as_two_root_mu_and_has_its_classical_period_at_mu_one() {
    let hopf = &hopf_points(&VanDerPol, &[-0.5], 0, &[0.0, 0.0], (-0.5, 0.5))[0];
    assert!(hopf.point.parameter.abs() < 1e-10);
    let options = CycleOptions {
        max: 1.0,
        initial_step: 0.01,
        ..Default::default()
    };
    let cycles = cycles_from_hopf(&VanDerPol, &[-0.5], hopf, &options);
    assert!(
        matches!(cycles.end, CycleEnd::Bound(b) if b == 1.0),
        "{:?}",
        cycles.end
    );
    let near: Vec<&CyclePoint> = cycles
        .points
        .iter()
        .filter(|p| p.parameter > 0.0 && p.parameter < 1e-3)
        .collect();
    assert!(!near.is_empty(), "no cycle near onset");
    for p in near {
        let expected = 2.0 * p.parameter.sqrt();
        assert!(
            (p.amplitude[0] - expected).abs() < 0.01 * expected,
            "{} at {}",
            p.amplitude[0],
            p.parameter
        );
    }
    let last = cycles.points.last().unwrap();
    assert_eq!(last.parameter, 1.0);
    let error = (last.period - 6.6632868593).abs();
    println!("period at μ = 1: {} (error {error:.1e})", last.period);
    assert!(error < 1e-9, "{}", last.period);
    assert!(last.stable);
}

#[test]
fn the_subcritical_cycles_fold_at_the_known_parameter() {
    let hopf = &hopf_points(&Bautin, &[-0.1], 0, &[0.0, 0.0], (-0.1, 0.1))[0];
    assert!(
        hopf.criticality.as_deref() == Some("subcritical"),
        "{hopf:?}"
    );
    let options = CycleOptions {
        min: -1.0,
        max: 0.5,
        max_points: 300,
        ..Default::default()
    };
    let cycles = cycles_from_hopf(&Bautin, &[-0.1], hopf, &options);
    let folds: Vec<_> = cycles
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::LPC)
        .collect();
    assert_eq!(folds.len(), 1, "{:?}", cycles.special_points);
    let fold = &folds[0].point;
    println!(
        "LPC at {} (error {:.1e})",
        fold.parameter,
        (fold.parameter + 0.25).abs()
    );
    assert!((fold.parameter + 0.25).abs() < 1e-8, "{}", fold.parameter);
    assert!((fold.amplitude[0] - 0.5f64.sqrt()).abs() < 1e-6);
    // Unstable small cycles, stable large ones, each with its exact multiplier.
    for p in &cycles.points {
        let r2 = p.amplitude[0].powi(2);
        let exponent = p.parameter + 3.0 * r2 - 5.0 * r2 * r2;
        let expected = (2.0 * PI * exponent).exp();
        let found = p
            .multipliers
            .iter()
            .map(|&(re, im)| (re - expected).hypot(im))
            .fold(f64::INFINITY, f64::min);
        assert!(found < 1e-6 * (1.0 + expected), "{p:?}");
        if (r2 - 0.5).abs() > 0.01 {
            assert_eq!(p.stable, r2 > 0.5, "{p:?}");
        }
    }
    assert!(
        matches!(cycles.end, CycleEnd::Bound(b) if b == 0.5),
        "{:?}",
        cycles.end
    );
}

#[test]
fn collocation_and_shooting_agree_on_the_van_der_pol_cycle() {
    let hopf = &hopf_points(&VanDerPol, &[-0.5], 0, &[0.0, 0.0], (-0.5, 0.5))[0];
    let options = CycleOptions {
        max: 2.0,
        ..Default::default()
    };
    let cycles = cycles_from_hopf(&VanDerPol, &[-0.5], hopf, &options);
    let last = cycles.points.last().unwrap();
    let shot = shooting::cycle(
        &VanDerPol,
        &[last.parameter],
        &last.orbit[0],
        last.period,
        &ShootingOptions::default(),
    )
    .unwrap();
    println!("periods {} and {}", last.period, shot.period);
    assert!((shot.period - last.period).abs() < 1e-8);
    let mut by_shooting: Vec<f64> = shot.multipliers.iter().map(|z| z.norm()).collect();
    let mut by_collocation: Vec<f64> = last.multipliers.iter().map(|z| z.0.hypot(z.1)).collect();
    by_shooting.sort_by(f64::total_cmp);
    by_collocation.sort_by(f64::total_cmp);
    for (a, b) in by_shooting.iter().zip(&by_collocation) {
        assert!(
            (a - b).abs() < 1e-7 * (1.0 + a),
            "{by_shooting:?} {by_collocation:?}"
        );
    }
}

/// Rössler's system x' = −y − z, y' = x + a y, z' = b + z(x − c), parameters [c, a, b]: with
/// a = b = 0.2 its cycle doubles its period near c = 2.83 and again near c = 3.84.
struct Rossler;

impl VectorField for Rossler {
    fn dim(&self) -> usize {
        3
    }
    fn parameter_names(&self) -> Vec<String> {
        vec!["c".into(), "a".into(), "b".into()]
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        out[0] = -x[1] - x[2];
        out[1] = x[0] + p[1] * x[1];
        out[2] = p[2] + x[2] * (x[0] - p[0]);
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
        jx.fill(0.0);
        jx[(0, 1)] = -1.0;
        jx[(0, 2)] = -1.0;
        jx[(1, 0)] = 1.0;
        jx[(1, 1)] = p[1];
        jx[(2, 0)] = x[2];
        jx[(2, 2)] = x[0] - p[0];
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        _p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        jp.fill(0.0);
        jp[(2, 0)] = -x[2];
        jp[(1, 1)] = x[1];
        jp[(2, 2)] = 1.0;
        Ok(())
    }
}

/// One period of the cycle that a long simulation from x0 settles on.
fn settled_orbit(field: &dyn VectorField, parameters: &[f64], x0: &[f64]) -> bifurcation::Orbit {
    let options = ShootingOptions::default();
    let (mut x, _) = shooting::flow(field, parameters, x0, 500.0, &options).unwrap();
    let (mut times, mut states) = (vec![0.0], vec![x.clone()]);
    let dt = 0.02;
    for k in 1..1500 {
        x = shooting::flow(field, parameters, &x, dt, &options)
            .unwrap()
            .0;
        times.push(k as f64 * dt);
        states.push(x.clone());
    }
    bifurcation::Orbit::last_period(&times, &states).unwrap()
}

#[test]
fn rossler_doubles_its_period_where_shooting_finds_a_multiplier_minus_one() {
    let parameters = [2.5, 0.2, 0.2];
    let orbit = settled_orbit(&Rossler, &parameters, &[1.0, 1.0, 0.0]);
    let continuation = CycleContinuation {
        field: &Rossler as &dyn VectorField,
        parameters: parameters.to_vec(),
        index: 0,
    };
    let options = CycleOptions {
        max: 3.5,
        max_step: 0.1,
        ..Default::default()
    };
    let mut observer = |_: &CyclePoint| {};
    let cycles = continuation
        .from_orbit(&orbit, &options, &mut observer)
        .unwrap();
    let pds: Vec<_> = cycles
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::PD)
        .collect();
    assert_eq!(pds.len(), 1, "{:?}", cycles.special_points);
    let pd = pds[0];
    println!("PD at c = {}", pd.point.parameter);
    assert!(
        (pd.point.parameter - 2.83).abs() < 0.01,
        "{}",
        pd.point.parameter
    );
    // Shooting at the located parameter: a multiplier at −1 (to the integrator's accuracy).
    let at = [pd.point.parameter, 0.2, 0.2];
    let shot = shooting::cycle(
        &Rossler,
        &at,
        &pd.point.orbit[0],
        pd.point.period,
        &ShootingOptions::default(),
    )
    .unwrap();
    let nearest = shot
        .multipliers
        .iter()
        .map(|z| (z.re + 1.0).hypot(z.im))
        .fold(f64::INFINITY, f64::min);
    println!("shooting's multiplier nearest −1 is {nearest:.1e} from it");
    assert!(nearest < 1e-6, "{:?}", shot.multipliers);
    assert!((shot.period - pd.point.period).abs() < 1e-7);
    // Before the doubling stable, after it one multiplier outside the circle.
    let before = cycles
        .points
        .iter()
        .find(|p| p.parameter < pd.point.parameter - 0.05)
        .unwrap();
    let after = cycles
        .points
        .iter()
        .find(|p| p.parameter > pd.point.parameter + 0.05)
        .unwrap();
    assert!(before.stable && after.unstable == 1, "{before:?} {after:?}");
    // The doubled cycle: twice the period at the doubling, doubling again near c = 3.84.
    let options = CycleOptions {
        max: 4.0,
        max_step: 0.1,
        ntst: 80,
        ..Default::default()
    };
    let mut observer = |_: &CyclePoint| {};
    let doubled = continuation
        .period_doubled(pd, &options, &mut observer)
        .unwrap();
    let first = &doubled.points[0];
    assert!((first.period - 2.0 * pd.point.period).abs() < 1e-3 * first.period);
    assert!(first.stable, "{first:?}");
    let second: Vec<_> = doubled
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::PD)
        .collect();
    assert_eq!(second.len(), 1, "{:?}", doubled.special_points);
    println!("second PD at c = {}", second[0].point.parameter);
    assert!((second[0].point.parameter - 3.84).abs() < 0.02);
}

/// The unit cycle of ṙ = r(1 − r²), θ̇ = 1 in (x, y), times a transverse system in (u, v) or
/// w: with `torus`, ẇ = (ν + iβ)w − |w|²w on w = u + iv (the cycle's multipliers e^{2π(ν ± iβ)}
/// cross the unit circle at ν = 0: a Neimark–Sacker point with θ = 2πβ); otherwise u' = νu − u³,
/// v' = −v (a multiplier e^{2πν} through 1 with the symmetry u → −u: a branch point of cycles
/// at ν = 0). Parameter [ν].
struct Transverse {
    torus: bool,
    beta: f64,
}

impl VectorField for Transverse {
    fn dim(&self) -> usize {
        4
    }
    fn parameter_names(&self) -> Vec<String> {
        vec!["nu".into()]
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let mut j = DMatrix::zeros(4, 4);
        self.jacobian(x, p, out, &mut j)
    }
    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let (a, b, u, v) = (x[0], x[1], x[2], x[3]);
        let r2 = a * a + b * b;
        out[0] = a * (1.0 - r2) - b;
        out[1] = b * (1.0 - r2) + a;
        jx.fill(0.0);
        jx[(0, 0)] = 1.0 - r2 - 2.0 * a * a;
        jx[(0, 1)] = -2.0 * a * b - 1.0;
        jx[(1, 0)] = -2.0 * a * b + 1.0;
        jx[(1, 1)] = 1.0 - r2 - 2.0 * b * b;
        let nu = p[0];
        if self.torus {
            let w2 = u * u + v * v;
            out[2] = nu * u - self.beta * v - w2 * u;
            out[3] = self.beta * u + nu * v - w2 * v;
            jx[(2, 2)] = nu - w2 - 2.0 * u * u;
            jx[(2, 3)] = -self.beta - 2.0 * u * v;
            jx[(3, 2)] = self.beta - 2.0 * u * v;
            jx[(3, 3)] = nu - w2 - 2.0 * v * v;
        } else {
            out[2] = nu * u - u * u * u;
            out[3] = -v;
            jx[(2, 2)] = nu - 3.0 * u * u;
            jx[(3, 3)] = -1.0;
        }
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        _p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        jp.fill(0.0);
        jp[(2, 0)] = x[2];
        if self.torus {
            jp[(3, 0)] = x[3];
        }
        Ok(())
    }
}

/// The unit circle in (x, y) as one period of 200 samples, the transverse states zero.
fn unit_circle() -> bifurcation::Orbit {
    let times: Vec<f64> = (0..=200).map(|k| 2.0 * PI * k as f64 / 200.0).collect();
    let states = times
        .iter()
        .map(|t| vec![t.cos(), t.sin(), 0.0, 0.0])
        .collect();
    bifurcation::Orbit { times, states }
}

fn from_circle(field: &dyn VectorField, nu: f64, options: &CycleOptions) -> Cycles {
    let mut observer = |_: &CyclePoint| {};
    CycleContinuation {
        field,
        parameters: vec![nu],
        index: 0,
    }
    .from_orbit(&unit_circle(), options, &mut observer)
    .unwrap()
}

#[test]
fn a_torus_bifurcation_is_located_with_its_angle() {
    let field = Transverse {
        torus: true,
        beta: 0.3,
    };
    let options = CycleOptions {
        max: 0.2,
        initial_step: 0.02,
        ..Default::default()
    };
    let cycles = from_circle(&field, -0.2, &options);
    let ns: Vec<_> = cycles
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::NS)
        .collect();
    assert_eq!(ns.len(), 1, "{:?}", cycles.special_points);
    assert!(
        ns[0].point.parameter.abs() < 1e-9,
        "{}",
        ns[0].point.parameter
    );
    let (name, theta) = ns[0].coefficient.clone().unwrap();
    assert_eq!(name, "theta");
    assert!((theta - 2.0 * PI * 0.3).abs() < 1e-7, "{theta}");
    assert!(cycles.points[0].stable);
    assert_eq!(cycles.points.last().unwrap().unstable, 2);
    assert_eq!(
        cycles.special_points.len(),
        1,
        "{:?}",
        cycles.special_points
    );
}

#[test]
fn a_symmetric_branch_point_of_cycles_is_a_bpc_not_a_fold() {
    let field = Transverse {
        torus: false,
        beta: 0.0,
    };
    let options = CycleOptions {
        max: 0.2,
        initial_step: 0.02,
        ..Default::default()
    };
    let cycles = from_circle(&field, -0.2, &options);
    let kinds: Vec<SpecialKind> = cycles.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, vec![SpecialKind::BPC], "{:?}", cycles.special_points);
    let bpc = &cycles.special_points[0];
    assert!(
        bpc.point.parameter.abs() < 1e-8,
        "{:?} {:?}",
        bpc.point.parameter,
        bpc.note
    );
    assert_eq!(cycles.points.last().unwrap().unstable, 1);
}

/// ṙ = r(1 − r²), θ̇ = μ − cos θ: for μ > 1 the unit cycle has period 2π/√(μ² − 1), without
/// bound as μ → 1 (where a saddle-node appears on it).
struct InfinitePeriod;

impl VectorField for InfinitePeriod {
    fn dim(&self) -> usize {
        2
    }
    fn parameter_names(&self) -> Vec<String> {
        vec!["mu".into()]
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let mut j = DMatrix::zeros(2, 2);
        self.jacobian(x, p, out, &mut j)
    }
    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let (a, b) = (x[0], x[1]);
        let r2 = a * a + b * b;
        let r = r2.sqrt();
        // θ̇ = μ − a/r: ẋ = a(1 − r²) − b(μ − a/r), ẏ = b(1 − r²) + a(μ − a/r).
        let spin = p[0] - a / r;
        let (ds_da, ds_db) = (-(b * b) / (r2 * r), a * b / (r2 * r));
        out[0] = a * (1.0 - r2) - b * spin;
        out[1] = b * (1.0 - r2) + a * spin;
        jx[(0, 0)] = 1.0 - r2 - 2.0 * a * a - b * ds_da;
        jx[(0, 1)] = -2.0 * a * b - spin - b * ds_db;
        jx[(1, 0)] = -2.0 * a * b + spin + a * ds_da;
        jx[(1, 1)] = 1.0 - r2 - 2.0 * b * b + a * ds_db;
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        _p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        jp[(0, 0)] = -x[1];
        jp[(1, 0)] = x[0];
        Ok(())
    }
}

#[test]
fn a_period_growing_without_bound_ends_the_branch_and_says_so() {
    let mu: f64 = 2.0;
    // One period of the exact solution θ(t) of θ̇ = μ − cos θ, sampled.
    let period = 2.0 * PI / (mu * mu - 1.0).sqrt();
    let k = (mu * mu - 1.0).sqrt();
    let theta = |t: f64| {
        // tan(θ/2) = √((μ+1)/(μ−1)) tan(k t / 2), continued through the branches.
        let half = (((mu + 1.0) / (mu - 1.0)).sqrt() * (k * t / 2.0).tan()).atan();
        2.0 * half + 2.0 * PI * ((k * t / (2.0 * PI)) + 0.5).floor()
    };
    let times: Vec<f64> = (0..=400).map(|i| period * i as f64 / 400.0).collect();
    let states = times
        .iter()
        .map(|&t| vec![theta(t).cos(), theta(t).sin()])
        .collect();
    let orbit = bifurcation::Orbit { times, states };
    let options = CycleOptions {
        min: 1.0,
        initial_step: -0.01,
        max_period: 200.0,
        max_points: 2000,
        ntst: 80,
        ..Default::default()
    };
    let mut worst = 0.0f64;
    let mut observer = |p: &CyclePoint| {
        let exact = 2.0 * PI / (p.parameter * p.parameter - 1.0).sqrt();
        if p.period < 50.0 {
            worst = worst.max((p.period - exact).abs() / exact);
        }
    };
    let cycles = CycleContinuation {
        field: &InfinitePeriod as &dyn VectorField,
        parameters: vec![mu],
        index: 0,
    }
    .from_orbit(&orbit, &options, &mut observer)
    .unwrap();
    println!(
        "period error up to T = 50: {worst:.1e}; end {:?}",
        cycles.end
    );
    assert!(worst < 1e-6, "{worst}");
    match cycles.end {
        CycleEnd::PeriodUnbounded { parameter, period } => {
            assert!(period > 200.0);
            assert!(parameter > 1.0 && parameter < 1.001, "{parameter}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn doubling_the_mesh_changes_the_period_by_less_than_its_estimated_error() {
    for (ntst, mu) in [(10, 1.0), (20, 1.0), (20, 3.0), (40, 3.0)] {
        let hopf = &hopf_points(&VanDerPol, &[-0.5], 0, &[0.0, 0.0], (-0.5, 0.5))[0];
        let at = |ntst: usize| {
            let options = CycleOptions {
                max: mu,
                ntst,
                ..Default::default()
            };
            cycles_from_hopf(&VanDerPol, &[-0.5], hopf, &options)
                .points
                .pop()
                .unwrap()
        };
        let (coarse, fine) = (at(ntst), at(2 * ntst));
        let change = (coarse.period - fine.period).abs();
        let estimate = coarse.period_error.unwrap();
        println!("NTST {ntst}, μ = {mu}: change {change:.2e}, estimate {estimate:.2e}");
        assert!(change <= estimate, "{change} > {estimate}");
        assert!(estimate < 1e-2 * coarse.period);
    }
}

// Finds of the sixth outside trial (docs/reliability.md), kept as regression tests.

/// One period of the van der Pol cycle at μ = 1 by shooting, sampled `per_period` times, and
/// repeated `turns` times.
fn van_der_pol_samples(per_period: usize, turns: usize) -> bifurcation::Orbit {
    let options = ShootingOptions::default();
    let shot = shooting::cycle(&VanDerPol, &[1.0], &[2.0, 0.0], 6.66, &options).unwrap();
    let dt = shot.period / per_period as f64;
    let (mut times, mut states) = (vec![0.0], vec![shot.state.clone()]);
    let mut x = shot.state.clone();
    for k in 1..=per_period * turns {
        x = shooting::flow(&VanDerPol, &[1.0], &x, dt, &options)
            .unwrap()
            .0;
        times.push(k as f64 * dt);
        states.push(x.clone());
    }
    bifurcation::Orbit { times, states }
}

#[test]
fn t6_1_an_orbit_of_several_turns_gives_the_cycle_of_one() {
    let continuation = CycleContinuation {
        field: &VanDerPol as &dyn VectorField,
        parameters: vec![1.0],
        index: 0,
    };
    for turns in [2, 3] {
        let orbit = van_der_pol_samples(60, turns);
        let options = CycleOptions {
            max: 1.05,
            max_points: 3,
            ..Default::default()
        };
        let mut observer = |_: &CyclePoint| {};
        let cycles = continuation
            .from_orbit(&orbit, &options, &mut observer)
            .unwrap();
        let period = cycles.points[0].period;
        assert!(
            (period - 6.6632868593).abs() < 1e-8,
            "{turns} turns: {period}"
        );
    }
}

#[test]
fn t6_2_a_coarsely_sampled_trajectory_finds_its_first_return() {
    // 10 samples a period: the exact return falls between samples.
    let orbit = van_der_pol_samples(10, 4);
    let last = bifurcation::Orbit::last_period(&orbit.times, &orbit.states).unwrap();
    let period = last.period();
    assert!((period - 6.663).abs() < 0.7, "{period}");
}

#[test]
fn t6_4_a_branch_that_shrinks_to_a_hopf_point_ends_there_without_a_fold() {
    let orbit = van_der_pol_samples(200, 1);
    let options = CycleOptions {
        min: -0.5,
        max: 1.0,
        initial_step: -0.01,
        ..Default::default()
    };
    let mut observer = |_: &CyclePoint| {};
    let cycles = CycleContinuation {
        field: &VanDerPol as &dyn VectorField,
        parameters: vec![1.0],
        index: 0,
    }
    .from_orbit(&orbit, &options, &mut observer)
    .unwrap();
    let kinds: Vec<SpecialKind> = cycles.special_points.iter().map(|s| s.kind).collect();
    assert!(
        !kinds.contains(&SpecialKind::LPC),
        "{:?}",
        cycles.special_points
    );
    match cycles.end {
        CycleEnd::HopfPoint { parameter } => assert!(parameter.abs() < 1e-3, "{parameter}"),
        other => panic!("{other:?} {kinds:?}"),
    }
}

#[test]
fn t6_7_a_mesh_too_coarse_for_the_cycle_ends_the_branch_unresolved() {
    let hopf = &hopf_points(&VanDerPol, &[-0.5], 0, &[0.0, 0.0], (-0.5, 0.5))[0];
    let options = CycleOptions {
        max: 3.0,
        ntst: 3,
        ..Default::default()
    };
    let cycles = cycles_from_hopf(&VanDerPol, &[-0.5], hopf, &options);
    assert!(
        matches!(cycles.end, CycleEnd::Unresolved { .. }),
        "{:?}",
        cycles.end
    );
    for p in &cycles.points {
        assert!(p.trivial_multiplier_error <= 1e-3, "{p:?}");
    }
    // A first cycle the mesh cannot resolve: reported, and the branch ends at once.
    let orbit = van_der_pol_samples(200, 1);
    let mut observer = |_: &CyclePoint| {};
    let cycles = CycleContinuation {
        field: &VanDerPol as &dyn VectorField,
        parameters: vec![1.0],
        index: 0,
    }
    .from_orbit(
        &orbit,
        &CycleOptions {
            ntst: 2,
            max: 2.0,
            ..Default::default()
        },
        &mut observer,
    )
    .unwrap();
    assert_eq!(cycles.points.len(), 1);
    assert!(
        matches!(cycles.end, CycleEnd::Unresolved { .. }),
        "{:?}",
        cycles.end
    );
}

#[test]
fn t6_6_a_first_cycle_lost_in_rounding_is_refused() {
    let hopf = &hopf_points(&VanDerPol, &[-0.5], 0, &[0.0, 0.0], (-0.5, 0.5))[0];
    let mut observer = |_: &CyclePoint| {};
    let error = CycleContinuation {
        field: &VanDerPol as &dyn VectorField,
        parameters: vec![-0.5],
        index: 0,
    }
    .from_hopf(
        hopf,
        &CycleOptions {
            initial_step: 1e-12,
            min_step: 1e-13,
            ..Default::default()
        },
        &mut observer,
    )
    .unwrap_err();
    assert!(error.to_string().contains("lost in rounding"), "{error}");
}

#[test]
fn t6_5_the_fold_coefficient_does_not_depend_on_the_steps() {
    // The sixth trial found the fold's curvature (then its coefficient) 15% apart with two step
    // settings; the normal-form coefficient b is the fold's own, to its error estimate.
    let coefficient = |max_step: f64| {
        let options = CycleOptions {
            max_step,
            max_points: 2000,
            ..Default::default()
        };
        let fold = curves::fold_of(&curves::Quintic, 1.0, &options);
        (fold.coefficient.unwrap().1, fold.coefficient_error.unwrap())
    };
    let ((coarse, e1), (fine, e2)) = (coefficient(0.5), coefficient(0.02));
    println!("b {coarse} ± {e1:.1e} (max step 0.5), {fine} ± {e2:.1e} (0.02)");
    assert!((coarse - fine).abs() <= e1 + e2, "{coarse} {fine}");
}

#[test]
fn an_isochronous_fold_has_no_normal_form_coefficient_and_says_why() {
    // θ̇ = 1: every cycle has period 2π, so the two multipliers at the fold are semisimple (no
    // Jordan block) and the normal form dτ/dt = 1 − ξ does not exist.
    let hopf = &hopf_points(&Bautin, &[-0.1], 0, &[0.0, 0.0], (-0.1, 0.1))[0];
    let options = CycleOptions {
        min: -1.0,
        max: 0.5,
        ..Default::default()
    };
    let cycles = cycles_from_hopf(&Bautin, &[-0.1], hopf, &options);
    let fold = cycles
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::LPC)
        .unwrap();
    assert!(
        (fold.point.parameter + 0.25).abs() < 1e-8,
        "{}",
        fold.point.parameter
    );
    assert!(fold.coefficient.is_none(), "{:?}", fold.coefficient);
    let note = fold.note.as_deref().unwrap_or_default();
    assert!(note.contains("no Jordan block"), "{note}");
}

#[test]
fn the_condensation_solves_the_collocation_system_as_faer_sparse_lu_does() {
    // A second solver of the same linear system: faer's sparse LU of the whole matrix.
    let parameters = [2.5, 0.2, 0.2];
    let orbit = settled_orbit(&Rossler, &parameters, &[1.0, 1.0, 0.0]);
    for ntst in [10, 40, 160] {
        let options = CycleOptions {
            ntst,
            max: 2.6,
            max_points: 3,
            ..Default::default()
        };
        let mut observer = |_: &CyclePoint| {};
        let cycles = CycleContinuation {
            field: &Rossler as &dyn VectorField,
            parameters: parameters.to_vec(),
            index: 0,
        }
        .from_orbit(&orbit, &options, &mut observer)
        .unwrap();
        let cycle = cycles.points.last().unwrap();
        // A cycle a little off its branch, so that the right-hand side is not zero.
        let mut off = cycle.clone();
        off.period *= 1.001;
        let system =
            bifurcation::periodic::SolverComparison::at(&Rossler, &parameters, 0, &off).unwrap();
        let condensed = system.condensed().unwrap();
        let sparse = system.sparse_lu(&system.symbolic().unwrap()).unwrap();
        let difference = (&condensed - &sparse).amax() / condensed.amax();
        println!(
            "NTST {ntst}: {} unknowns, relative difference {difference:.1e}",
            system.size()
        );
        assert!(difference < 1e-10, "{difference}");
    }
}
