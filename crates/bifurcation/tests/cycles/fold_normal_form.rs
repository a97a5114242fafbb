//! The normal-form coefficient b of folds of cycles against closed forms: the quintic's fold
//! in its own coordinates and in curved ones (b is a property of the flow, not of the
//! coordinates), and an isochronous fold, where b is not defined and said so.

use super::curves::{Quintic, fold_branch, fold_of};
use bifurcation::{CycleOptions, FieldError, SpecialKind, VectorField};
use nalgebra::DMatrix;

/// At the quintic's fold (r² = ν/2, period T₀ = 2π/ω, ω = 1 + r²) the radial equation is
/// ρ' = ½G''ρ², G'' = −4νr₀, and τ = θ/ω has τ' = 1 + (2r₀/ω)ρ: with ξ = −(2r₀/ω)ρ,
/// dτ/dt = 1 − ξ and dξ/dt = −½G''(ω/2r₀) ξ² = ν(1 + ν/2) ξ².
fn closed_form(nu: f64) -> f64 {
    nu * (1.0 + nu / 2.0)
}

#[test]
fn the_quintic_fold_has_b_equal_to_nu_times_one_plus_nu_over_two() {
    for nu in [0.5, 1.0, 2.0] {
        let fold = fold_of(&Quintic, nu, &CycleOptions::default());
        let (name, b) = fold
            .coefficient
            .clone()
            .unwrap_or_else(|| panic!("{:?}", fold.note));
        let error = fold.coefficient_error.expect("an error estimate");
        println!(
            "ν = {nu}: b = {b} (closed form {}), estimated error {error:.1e}",
            closed_form(nu)
        );
        assert_eq!(name, "b");
        // B is a difference of the Jacobians here (error O(h²), about 1e-7 of b): the estimate
        // holds the error, and both are small.
        let wrong = (b - closed_form(nu)).abs();
        assert!(
            wrong <= error && error < 1e-6 * b,
            "b {b}, error {wrong:.1e} > {error:.1e}"
        );
        assert!(fold.note.is_none(), "{:?}", fold.note);
    }
}

/// A field in the coordinates y = (x₁, x₂ + c x₁²) of another two-state field's x: g(y) =
/// DΦ(x) f(x) with x = (y₁, y₂ − c y₁²), its Jacobian by the chain rule.
struct Curved<F> {
    inner: F,
    c: f64,
}

impl<F: VectorField> Curved<F> {
    fn back(&self, y: &[f64]) -> [f64; 2] {
        [y[0], y[1] - self.c * y[0] * y[0]]
    }
}

impl<F: VectorField> VectorField for Curved<F> {
    fn dim(&self) -> usize {
        2
    }
    fn parameter_names(&self) -> Vec<String> {
        self.inner.parameter_names()
    }
    fn eval(&self, y: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let x = self.back(y);
        self.inner.eval(&x, p, out)?;
        out[1] += 2.0 * self.c * x[0] * out[0];
        Ok(())
    }
    fn jacobian(
        &self,
        y: &[f64],
        p: &[f64],
        out: &mut [f64],
        jy: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let x = self.back(y);
        let mut fx = DMatrix::zeros(2, 2);
        self.inner.jacobian(&x, p, out, &mut fx)?;
        let c2 = 2.0 * self.c;
        let gx = DMatrix::from_row_slice(
            2,
            2,
            &[
                fx[(0, 0)],
                fx[(0, 1)],
                fx[(1, 0)] + c2 * out[0] + c2 * x[0] * fx[(0, 0)],
                fx[(1, 1)] + c2 * x[0] * fx[(0, 1)],
            ],
        );
        let xy = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, -c2 * y[0], 1.0]);
        jy.copy_from(&(gx * xy));
        out[1] += c2 * x[0] * out[0];
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        y: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let x = self.back(y);
        self.inner.parameter_jacobian(&x, p, jp)?;
        for q in 0..jp.ncols() {
            jp[(1, q)] += 2.0 * self.c * x[0] * jp[(0, q)];
        }
        Ok(())
    }
}

#[test]
fn b_is_the_same_in_curved_coordinates() {
    // The quintic's cycles are circles; in y they are bent (x₂ shifted by c x₁²), and B gains
    // terms from the curvature of the coordinates, which the normal form must not see.
    let nu = 1.0;
    let curved = Curved {
        inner: Quintic,
        c: 0.7,
    };
    let fold = fold_of(&curved, nu, &CycleOptions::default());
    let (_, b) = fold
        .coefficient
        .clone()
        .unwrap_or_else(|| panic!("{:?}", fold.note));
    let error = fold.coefficient_error.expect("an error estimate");
    let wrong = (b - closed_form(nu)).abs();
    println!("curved: b = {b}, error {wrong:.1e}, estimated {error:.1e}");
    assert!(
        wrong <= error && error < 1e-6 * b,
        "b {b}, error {wrong:.1e} > {error:.1e}"
    );
}

/// The quintic with a third state that it drives and that feeds back into its growth and its
/// frequency: ż = −z + κρ, g = μ + νρ − ρ² + z, ω = 1 + ρ + z/2 (ρ = x₁² + x₂²). Its fold of
/// cycles has no closed form for b; the branch around it is the second method.
struct Coupled;

const KAPPA: f64 = 0.3;

impl VectorField for Coupled {
    fn dim(&self) -> usize {
        3
    }
    fn parameter_names(&self) -> Vec<String> {
        vec!["mu".into(), "nu".into()]
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let rho = x[0] * x[0] + x[1] * x[1];
        let (g, w) = (p[0] + p[1] * rho - rho * rho + x[2], 1.0 + rho + 0.5 * x[2]);
        out[0] = g * x[0] - w * x[1];
        out[1] = w * x[0] + g * x[1];
        out[2] = -x[2] + KAPPA * rho;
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
        let rho = x[0] * x[0] + x[1] * x[1];
        let (g, w) = (p[0] + p[1] * rho - rho * rho + x[2], 1.0 + rho + 0.5 * x[2]);
        // ∂g/∂(x₁, x₂, z) and ∂w/∂(x₁, x₂, z).
        let dg = [
            2.0 * x[0] * (p[1] - 2.0 * rho),
            2.0 * x[1] * (p[1] - 2.0 * rho),
            1.0,
        ];
        let dw = [2.0 * x[0], 2.0 * x[1], 0.5];
        for c in 0..3 {
            jx[(0, c)] = x[0] * dg[c] - x[1] * dw[c];
            jx[(1, c)] = x[0] * dw[c] + x[1] * dg[c];
        }
        jx[(0, 0)] += g;
        jx[(0, 1)] -= w;
        jx[(1, 0)] += w;
        jx[(1, 1)] += g;
        jx[(2, 0)] = 2.0 * KAPPA * x[0];
        jx[(2, 1)] = 2.0 * KAPPA * x[1];
        jx[(2, 2)] = -1.0;
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        _p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let rho = x[0] * x[0] + x[1] * x[1];
        jp.fill(0.0);
        jp[(0, 0)] = x[0];
        jp[(1, 0)] = x[1];
        jp[(0, 1)] = rho * x[0];
        jp[(1, 1)] = rho * x[1];
        Ok(())
    }
}

#[test]
fn the_branch_around_a_fold_is_the_parabola_its_normal_form_predicts() {
    // The cycles are circles with z = κρ, so the fold is where μ + (ν + κ)ρ − ρ² has a double
    // root: ρ₀ = (ν + κ)/2, μ₀ = −ρ₀². b and β come from the normal form alone; the branch
    // itself, followed in small steps through the fold, must be μ − μ₀ = −(b/β)ξ² + O(ξ³)
    // with ξ = (T − T₀)/T₀.
    let nu = 1.0;
    let cycles = fold_branch(&Coupled, nu, &CycleOptions::default());
    let at = cycles
        .special_points
        .iter()
        .position(|s| s.kind == SpecialKind::LPC)
        .unwrap();
    let fold = &cycles.special_points[at];
    let rho0 = (nu + KAPPA) / 2.0;
    assert!(
        (fold.point.parameter + rho0 * rho0).abs() < 1e-8,
        "{}",
        fold.point.parameter
    );
    let (_, b) = fold
        .coefficient
        .clone()
        .unwrap_or_else(|| panic!("{:?}", fold.note));
    let (error, beta) = (fold.coefficient_error.unwrap(), fold.unfolding.unwrap());
    let (mu0, t0) = (fold.point.parameter, fold.point.period);
    // The branch through the fold in small steps, from a cycle before it.
    let before = cycles
        .points
        .iter()
        .rev()
        .find(|p| p.arclength < fold.point.arclength && (p.period - t0).abs() > 0.03 * t0)
        .unwrap();
    let options = CycleOptions {
        initial_step: -1e-3,
        max_step: 1e-3,
        max_points: 300,
        min: -2.0,
        max: 1.0,
        ..Default::default()
    };
    let mut observer = |_: &bifurcation::CyclePoint| {};
    let through = bifurcation::CycleContinuation {
        field: &Coupled as &dyn VectorField,
        parameters: vec![before.parameter, nu],
        index: 0,
    }
    .from_cycle(before, &options, &mut observer)
    .unwrap();
    let samples: Vec<(f64, f64)> = through
        .points
        .iter()
        .map(|p| ((p.period - t0) / t0, p.parameter - mu0))
        .collect();
    assert!(
        samples.iter().any(|s| s.0 > 0.02) && samples.iter().any(|s| s.0 < -0.02),
        "the small steps cross the fold: {:?}",
        (samples.first(), samples.last())
    );
    // Least squares μ − μ₀ = c₂ξ² + c₃ξ³ + c₄ξ⁴ over |ξ| < 0.02.
    let near: Vec<_> = samples
        .into_iter()
        .filter(|(xi, _)| xi.abs() < 0.02)
        .collect();
    assert!(near.len() > 20, "{} cycles near the fold", near.len());
    let a = DMatrix::from_fn(near.len(), 3, |r, c| near[r].0.powi(c as i32 + 2));
    let y = nalgebra::DVector::from_iterator(near.len(), near.iter().map(|s| s.1));
    let fit = a.clone().svd(true, true).solve(&y, 1e-14).unwrap();
    let predicted = -b / beta;
    println!(
        "b = {b} ± {error:.1e}, β = {beta}: −b/β = {predicted}, the branch's c₂ = {} ({} cycles)",
        fit[0],
        near.len()
    );
    assert!(
        (fit[0] - predicted).abs() < 1e-6 * predicted.abs(),
        "{fit} {predicted}"
    );
}
