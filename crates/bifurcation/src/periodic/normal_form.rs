//! The normal form of a fold of cycles (LPC), by the periodic normalization of Iooss as
//! Kuznetsov, Govaerts, Doedel and Dhooge (SIAM J. Numer. Anal. 43, 2005) compute it. On the
//! centre manifold of the cycle x₀ (period T₀, its time τ ∈ [0, T₀]), with ξ across it,
//!
//!   dτ/dt = 1 − ξ + O(ξ²),   dξ/dt = β (μ − μ₀) + b ξ² + O(ξ³, ξ(μ − μ₀), (μ − μ₀)²),
//!
//! b = ∫₀^T₀ ⟨φ*, ½ B(v, v) + A v⟩ dτ and β = ∫₀^T₀ ⟨φ*, f_μ⟩ dτ, with A = f_x, B = f_xx along
//! x₀, v the periodic solution of v' = A v + f (the multiplier 1 is a Jordan block: the period
//! changes across the fold) and φ* that of the adjoint φ*' = −Aᵀ φ*, ∫₀^T₀ ⟨φ*, v⟩ dτ = 1.
//! b does not depend on which v (v + c f gives the same b). Near the fold the cycles have
//! ξ² = −β(μ − μ₀)/b and period T₀(1 + ξ): the branch is μ − μ₀ ≈ −(b/β) ((T − T₀)/T₀)².
//!
//! v is the fold's critical direction (as an LPC curve starts from it); φ* solves the adjoint
//! equation by the same collocation, as the second half of the field (x, φ) ↦ (f, −f_xᵀ φ + σ f)
//! whose first half is the cycle itself (σ = 0 at the solution: f spans what the adjoint
//! equation's range misses; the cycle's parameter is an unknown there and its period held, as
//! the (x, T) system is singular at a fold).

use super::collocation::{Border, Collocation};
use super::curves::{CycleCurveKind, critical_direction};
use crate::field::{
    FieldError, VectorField, hessian_by_differences, jacobian_through_jacobians,
    parameter_jacobian_through_jacobians,
};
use crate::newton::NewtonOptions;
use nalgebra::{DMatrix, DVector};

/// b and β of a fold of cycles (see the module).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FoldNormalForm {
    pub b: f64,
    pub beta: f64,
    /// The error of b beside the mesh's: where B is a difference of Jacobians, b's change with
    /// the step doubled; and rounding, growing with the number of collocation points and
    /// amplified as the fold nears an isochronous one (the Jordan chain's σ f small beside
    /// f_x: the adjoint equation is then nearly singular) and where b's terms cancel.
    pub error: f64,
}

/// The field (x, φ) ↦ (f(x, μ), −f_x(x, μ)ᵀ φ + σ f(x, μ)), σ its last parameter.
struct Adjoint<'a, F: VectorField + ?Sized> {
    inner: &'a F,
}

impl<F: VectorField + ?Sized> VectorField for Adjoint<'_, F> {
    fn dim(&self) -> usize {
        2 * self.inner.dim()
    }

    fn parameter_names(&self) -> Vec<String> {
        let mut names = self.inner.parameter_names();
        names.push("sigma".into());
        names
    }

    fn eval(&self, y: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let n = self.inner.dim();
        let (x, phi) = y.split_at(n);
        let (q, sigma) = (&p[..p.len() - 1], p[p.len() - 1]);
        let mut fx = DMatrix::zeros(n, n);
        let (f, rest) = out.split_at_mut(n);
        self.inner.jacobian(x, q, f, &mut fx)?;
        for a in 0..n {
            rest[a] = -(0..n).map(|c| fx[(c, a)] * phi[c]).sum::<f64>() + sigma * f[a];
        }
        Ok(())
    }

    fn jacobian(
        &self,
        y: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        jacobian_through_jacobians(self, y, p, out, jx)
    }

    fn parameter_jacobian(
        &self,
        y: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        parameter_jacobian_through_jacobians(self, y, p, jp)
    }

    fn jacobians(
        &self,
        y: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let n = self.inner.dim();
        let (x, phi) = y.split_at(n);
        let (q, sigma) = (&p[..p.len() - 1], p[p.len() - 1]);
        let np = q.len();
        let mut f = vec![0.0; n];
        let mut fx = DMatrix::zeros(n, n);
        let mut fp = DMatrix::zeros(n, np);
        self.inner.jacobians(x, q, &mut f, &mut fx, &mut fp)?;
        jx.fill(0.0);
        jp.fill(0.0);
        for a in 0..n {
            out[a] = f[a];
            out[n + a] = -(0..n).map(|c| fx[(c, a)] * phi[c]).sum::<f64>() + sigma * f[a];
            for b in 0..n {
                jx[(a, b)] = fx[(a, b)];
                jx[(n + a, n + b)] = -fx[(b, a)];
                jx[(n + a, b)] = sigma * fx[(a, b)];
            }
            for c in 0..np {
                jp[(a, c)] = fp[(a, c)];
                jp[(n + a, c)] = sigma * fp[(a, c)];
            }
            jp[(n + a, np)] = f[a];
        }
        // Row a of −f_xᵀ φ is −Σ_c φ_c ∂f_c/∂x_a: its derivative in x_b and μ_q is
        // −Σ_c φ_c ∂²f_c/∂x_a∂x_b (resp. ∂x_a∂μ_q), column a of D(f_x) and D(f_p) along e_a.
        let mut unit = vec![0.0; n];
        for a in 0..n {
            unit[a] = 1.0;
            let (dfx, dfp) = self.inner.jacobians_along(x, q, &unit)?;
            unit[a] = 0.0;
            for b in 0..n {
                jx[(n + a, b)] -= (0..n).map(|c| phi[c] * dfx[(c, b)]).sum::<f64>();
            }
            for c in 0..np {
                jp[(n + a, c)] -= (0..n).map(|d| phi[d] * dfp[(d, c)]).sum::<f64>();
            }
        }
        Ok(())
    }
}

/// The Jordan chain's σ f is this small (relative to the Jacobian) only where the period does
/// not change across the fold: σ is then rounding (1e-16 where it is exactly zero), the two
/// multipliers at 1 are semisimple and b is not defined. A σ well above rounding, however
/// small, is a fold of large b, which its error estimate judges.
const SEMISIMPLE: f64 = 1e-12;

/// b and β at the fold of cycles u of `colloc` (one free parameter, the fold's).
pub(crate) fn fold_normal_form<F: VectorField + ?Sized>(
    colloc: &Collocation<F>,
    u: &DVector<f64>,
    newton: &NewtonOptions,
) -> Result<FoldNormalForm, String> {
    let n = colloc.n();
    let t = colloc.period_index();
    let p = colloc.params_at(u);
    let (v, sigma) =
        critical_direction(CycleCurveKind::LPC, colloc, u).map_err(|e| e.to_string())?;

    let (largest_f, largest_fx) = sizes(colloc, u)?;
    if sigma.is_nan() || sigma.abs() * largest_f <= SEMISIMPLE * largest_fx {
        return Err(format!(
            "the period does not change across this fold to first order, or too little to \
             tell: the two multipliers at 1 have no Jordan block (in v' = f_x v + σ f, |σ f| \
             is {} against |f_x| {}, below 1e-12 of it, where rounding is), so the normal form \
             dξ/dt = b ξ² with dτ/dt = 1 − ξ does not exist",
            crate::text::number(sigma.abs() * largest_f),
            crate::text::number(largest_fx)
        ));
    }

    // The adjoint: (x, φ) on the same mesh, φ = 0 to start (the equation is linear in φ).
    let field = Adjoint {
        inner: colloc.field,
    };
    let mut parameters = p.clone();
    parameters.push(0.0);
    // The cycle's own (x, T) system is singular at its fold: its scalars are μ and σ, with the
    // period held, the phase condition and ∫⟨φ, v̂⟩ = 1.
    let index = colloc.free[0];
    let adjoint = Collocation::new(
        &field,
        parameters,
        vec![index, p.len()],
        colloc.mesh.clone(),
    );
    let mut guess = DVector::zeros(adjoint.unknowns());
    for g in 0..colloc.mesh.nodes() {
        for c in 0..n {
            guess[g * 2 * n + c] = u[g * n + c];
        }
    }
    let period = adjoint.period_index();
    guess[period] = u[t];
    guess[period + 1] = u[t + 1];
    let phase = adjoint.phase_row_of(&guess, 0..n, 0);
    let mut held = DVector::zeros(adjoint.unknowns());
    held[period] = 1.0;
    let mut normal = DVector::zeros(adjoint.unknowns());
    for (g, w) in colloc.mesh.node_weights().iter().enumerate() {
        for c in 0..n {
            normal[g * 2 * n + n + c] = w * v[g * n + c];
        }
    }
    let border = Border {
        targets: vec![phase.dot(&guess), u[t], 1.0],
        rows: vec![phase, held, normal],
    };
    let solved = adjoint.solve(guess, &border, newton).map_err(|e| {
        format!(
            "the adjoint equation of the fold's cycle could not be solved ({e}); |σ f| is {} \
             against |f_x| {} (small: a nearly isochronous fold, whose adjoint equation is \
             nearly singular)",
            crate::text::number(sigma.abs() * largest_f),
            crate::text::number(largest_fx)
        )
    })?;

    let phi: Vec<f64> = (0..colloc.mesh.nodes())
        .flat_map(|g| solved.as_slice()[g * 2 * n + n..(g + 1) * 2 * n].to_vec())
        .collect();
    let first = integrals(colloc, u, (&v, sigma), &phi, 1.0)?;
    // With v = v̂/σ: ∫⟨φ, v⟩ = along/σ, ∫⟨φ, ½B(v,v) + Av⟩ = quadratic/σ (B carried one 1/σ).
    let coefficients = |i: &Integrals| (i.quadratic / i.along, i.unfolding * sigma / i.along);
    let (b, beta) = coefficients(&first);
    // B by differences: the change of b with their step doubled is its error's estimate.
    let differences = if colloc.field.exact_higher_derivatives() {
        0.0
    } else {
        (coefficients(&integrals(colloc, u, (&v, sigma), &phi, 2.0)?).0 - b).abs()
    };
    // Rounding in the collocation system and its quadratures grows with its size (at worst
    // as the number of collocation points), amplified by 1/σ and by cancellation in b's sum.
    let points = (colloc.mesh.intervals() * colloc.mesh.ncol) as f64;
    let rounding = 64.0
        * f64::EPSILON
        * points
        * (largest_fx / (sigma.abs() * largest_f) * b.abs() + first.magnitude / first.along.abs());
    if !(b.is_finite() && beta.is_finite() && differences.is_finite()) {
        return Err("the adjoint of the fold's cycle vanishes on its critical direction".into());
    }
    Ok(FoldNormalForm {
        b,
        beta,
        error: differences + rounding,
    })
}

/// The integrals of the coefficients by Gauss quadrature of the collocation polynomials, with
/// v̂ the critical direction and σ its Jordan-chain coefficient (v = v̂/σ), B by differences
/// of the Jacobian with `step` times their default step unless `step` is 1 (the field's own).
struct Integrals {
    /// ∫⟨φ, v̂⟩, ∫⟨φ, ½B(v̂, v̂)/σ + A v̂⟩, ∫⟨φ, f_μ⟩.
    along: f64,
    quadratic: f64,
    unfolding: f64,
    /// ∫ Σ |φᵢ (½B(v̂, v̂)/σ + A v̂)ᵢ| termwise: where it is far above |quadratic| the terms
    /// cancel, and rounding in them is that much larger in b.
    magnitude: f64,
}

fn integrals<F: VectorField + ?Sized>(
    colloc: &Collocation<F>,
    u: &DVector<f64>,
    (v, sigma): (&DVector<f64>, f64),
    phi: &[f64],
    step: f64,
) -> Result<Integrals, String> {
    let (n, m, ntst) = (colloc.n(), colloc.mesh.ncol, colloc.mesh.intervals());
    let p = colloc.params_at(u);
    let second = |x: &[f64], vk: &[f64]| {
        if step == 1.0 {
            colloc.field.hessian_product(x, &p, vk, vk)
        } else {
            hessian_by_differences(colloc.field, x, &p, vk, vk, step)
        }
    };
    let mut out = Integrals {
        along: 0.0,
        quadratic: 0.0,
        unfolding: 0.0,
        magnitude: 0.0,
    };
    let (mut x, mut vk, mut phik) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut f = vec![0.0; n];
    let mut fx = DMatrix::zeros(n, n);
    let mut fp = DMatrix::zeros(n, p.len());
    let basis = &colloc.basis;
    let index = colloc.free[0];
    for j in 0..ntst {
        let h = colloc.mesh.width(j);
        for k in 0..m {
            x.fill(0.0);
            vk.fill(0.0);
            phik.fill(0.0);
            for i in 0..=m {
                let (g, l) = (j * m + i, basis.value[k][i]);
                for c in 0..n {
                    x[c] += l * u[g * n + c];
                    vk[c] += l * v[g * n + c];
                    phik[c] += l * phi[g * n + c];
                }
            }
            colloc
                .field
                .jacobians(&x, &p, &mut f, &mut fx, &mut fp)
                .map_err(|e| e.to_string())?;
            let bvv = second(&x, &vk).map_err(|e| e.to_string())?;
            let av = &fx * DVector::from_column_slice(&vk);
            let w = h * basis.weights[k];
            for c in 0..n {
                out.along += w * phik[c] * vk[c];
                let (half, linear) = (0.5 * bvv[c] / sigma, av[c]);
                out.quadratic += w * phik[c] * (half + linear);
                out.magnitude += w * (phik[c] * half).abs() + w * (phik[c] * linear).abs();
                out.unfolding += w * phik[c] * fp[(c, index)];
            }
        }
    }
    Ok(out)
}

/// The largest |f| and ‖f_x‖ (Frobenius) over the nodes of the cycle u.
fn sizes<F: VectorField + ?Sized>(
    colloc: &Collocation<F>,
    u: &DVector<f64>,
) -> Result<(f64, f64), String> {
    let n = colloc.n();
    let p = colloc.params_at(u);
    let (mut f, mut fx) = (vec![0.0; n], DMatrix::zeros(n, n));
    let (mut largest_f, mut largest_fx) = (0.0f64, 0.0f64);
    for g in 0..colloc.mesh.nodes() {
        let x = &u.as_slice()[g * n..(g + 1) * n];
        colloc
            .field
            .jacobian(x, &p, &mut f, &mut fx)
            .map_err(|e| e.to_string())?;
        largest_f = f.iter().fold(largest_f, |a, b| a.max(b.abs()));
        largest_fx = largest_fx.max(fx.norm());
    }
    Ok((largest_f, largest_fx))
}
