//! Periodic orbits of textbook systems against their known answers, and collocation against
//! shooting (a second method on the project's integrator).

mod systems;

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
fn hopf_points<F: VectorField>(
    field: &F,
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

fn cycles_from_hopf<F: VectorField>(
    field: &F,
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
    assert!(matches!(cycles.end, CycleEnd::Bound(b) if b == 1.0), "{:?}", cycles.end);
    assert!(cycles.points.len() > 5);
    let mut worst = [0.0f64; 3];
    for p in &cycles.points {
        let radius = HopfNormalForm::cycle_radius(p.parameter, ell).unwrap();
        worst[0] = worst[0].max((p.amplitude[0] - radius).abs());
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
        assert!(p.trivial_multiplier_error < 1e-8, "{}", p.trivial_multiplier_error);
    }
    println!("radius {:.2e}, period {:.2e}, multiplier {:.2e}", worst[0], worst[1], worst[2]);
    assert!(worst[0] < 1e-8, "{worst:?}");
    assert!(worst[1] < 1e-9, "{worst:?}");
    assert!(worst[2] < 1e-7, "{worst:?}");
    assert!(cycles.special_points.is_empty(), "{:?}", cycles.special_points);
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
    assert!(matches!(cycles.end, CycleEnd::Bound(b) if b == 1.0), "{:?}", cycles.end);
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
    assert!(hopf.criticality.as_deref() == Some("subcritical"), "{hopf:?}");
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
    println!("LPC at {} (error {:.1e})", fold.parameter, (fold.parameter + 0.25).abs());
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
    assert!(matches!(cycles.end, CycleEnd::Bound(b) if b == 0.5), "{:?}", cycles.end);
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
        assert!((a - b).abs() < 1e-7 * (1.0 + a), "{by_shooting:?} {by_collocation:?}");
    }
}
