//! Textbook test systems with exact analytic derivatives and known bifurcation answers.
//!
//! Each system implements [`bifurcation::VectorField`] with exact `jacobian`,
//! `parameter_jacobian`, `hessian_product` and `third_derivative` (all systems are polynomial,
//! so every derivative is cheap). Integration tests use them with `mod systems;`.
//!
//! # Conventions used by every doc comment below
//!
//! * B(u, v) = Σ ∂²f/∂xⱼ∂xₖ uⱼ vₖ and C(u, v, w) = Σ ∂³f/∂xⱼ∂xₖ∂xₗ uⱼ vₖ wₗ (full
//!   derivatives, no 1/2 or 1/6 factors), as in [`bifurcation::VectorField`].
//! * ⟨p, q⟩ = p̄ᵀq (conjugate-linear in the first argument).
//! * Fold normal form coefficient (Kuznetsov, *Elements of Applied Bifurcation Theory*,
//!   3rd ed., §3.2 and §5.3): with A q = 0, Aᵀ p = 0, ⟨p, q⟩ = 1, the restriction to the
//!   centre manifold is ẏ = β + a y² + O(…) with `a = ½ ⟨p, B(q, q)⟩`. **The sign of a
//!   flips with q → −q** (p → −p with it), so a value of a is quoted for a stated q; a test
//!   against an implementation that takes q from an SVD should compare |a| (or fix the
//!   orientation of q first).
//! * Branch point (pitchfork) cubic coefficient, as in `bifurcation::normal_forms`:
//!   `c = ⅙⟨p, C(q,q,q) + 3B(q, h₂)⟩` with |q| = 1, ⟨p,q⟩ = 1, A h₂ = −B(q,q) (when
//!   ⟨p,B(q,q)⟩ = 0), ⟨p,h₂⟩ = 0; invariant under q → −q; c < 0 supercritical.
//! * First Lyapunov coefficient (Kuznetsov §3.5 and §5.4): with A q = iω q, Aᵀ p = −iω p,
//!   ⟨p, q⟩ = 1 **and ⟨q, q⟩ = 1**,
//!   `l₁ = (1/(2ω)) Re(⟨p, C(q,q,q̄)⟩ − 2⟨p, B(q, A⁻¹B(q,q̄))⟩ + ⟨p, B(q̄, (2iωI − A)⁻¹B(q,q))⟩)`.
//!   The value (not its sign) depends on the normalisation of q; every l₁ quoted here uses
//!   ⟨q, q⟩ = 1. l₁ < 0: supercritical (stable cycles); l₁ > 0: subcritical.
//! * Bogdanov–Takens coefficients (Kuznetsov §8.4): A q₀ = 0, A q₁ = q₀, Aᵀ p₁ = 0,
//!   Aᵀ p₀ = p₁, ⟨p₀,q₀⟩ = ⟨p₁,q₁⟩ = 1, ⟨p₀,q₁⟩ = ⟨p₁,q₀⟩ = 0; normal form
//!   ẇ₀ = w₁, ẇ₁ = a w₀² + b w₀w₁ with `a = ½⟨p₁, B(q₀,q₀)⟩`, `b = ⟨p₀, B(q₀,q₀)⟩ + ⟨p₁, B(q₀,q₁)⟩`.
//!
//! The methods `jacobian` etc. accept a matrix of any shape and resize it to the documented
//! shape; slices of the wrong length give a [`FieldError`].

#![allow(dead_code)]

use bifurcation::{FieldError, VectorField};
use nalgebra::{DMatrix, DVector};

/// A field with only f, ∂f/∂x and ∂f/∂p of another: its B and C are the library's central
/// differences of the Jacobian (the trait's defaults), as for a field written by hand.
pub struct ByDifferences<'a>(pub &'a dyn VectorField);

impl VectorField for ByDifferences<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn parameter_names(&self) -> Vec<String> {
        self.0.parameter_names()
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        self.0.eval(x, p, out)
    }
    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        out: &mut [f64],
        jx: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        self.0.jacobian(x, p, out, jx)
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        self.0.parameter_jacobian(x, p, jp)
    }
}

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// Checks the lengths of `x` and `p` against the field's dimensions.
fn check(x: &[f64], p: &[f64], n: usize, m: usize) -> Result<(), FieldError> {
    if x.len() != n {
        return Err(FieldError(format!("expected {n} states, got {}", x.len())));
    }
    if p.len() != m {
        return Err(FieldError(format!(
            "expected {m} parameters, got {}",
            p.len()
        )));
    }
    Ok(())
}

fn check_vec(v: &[f64], n: usize, what: &str) -> Result<(), FieldError> {
    if v.len() != n {
        return Err(FieldError(format!(
            "expected {what} of length {n}, got {}",
            v.len()
        )));
    }
    Ok(())
}

/// Zeroes `mat`, resizing it to `rows × cols` first if needed.
fn reset(mat: &mut DMatrix<f64>, rows: usize, cols: usize) {
    if mat.shape() == (rows, cols) {
        mat.fill(0.0);
    } else {
        *mat = DMatrix::zeros(rows, cols);
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

// ---------------------------------------------------------------------------------------------
// 1. Fold
// ---------------------------------------------------------------------------------------------

/// Fold (saddle-node) normal form ẋ = μ − x². State `x`; parameters `[mu]`.
///
/// Known answers:
/// * equilibria x = ±√μ for μ ≥ 0, none for μ < 0; eigenvalue f_x = −2x, so x = +√μ is stable
///   and x = −√μ is unstable;
/// * a single fold (limit point) at (x, μ) = (0, 0): f = f_x = 0, f_μ = 1 ≠ 0;
/// * normal form coefficient, convention ẋ = μ + a x² with `a = ½ f_xx = ½⟨p, B(q,q)⟩`
///   (p = q = 1): **a = −1** (B(u, v) = −2uv, C = 0).
///   Along the branch the parameter μ = x² has a quadratic turning point with d²μ/dx² = 2.
#[derive(Debug, Clone, Copy, Default)]
pub struct Fold;

impl Fold {
    pub fn new() -> Self {
        Fold
    }

    /// Location of the fold: (x, mu).
    pub const FOLD_POINT: (f64, f64) = (0.0, 0.0);
    /// Normal form coefficient a in ẋ = μ + a x².
    pub const NORMAL_FORM_A: f64 = -1.0;

    /// Equilibria at parameter μ (empty for μ < 0), stable one first.
    pub fn equilibria(mu: f64) -> Vec<f64> {
        if mu < 0.0 {
            Vec::new()
        } else {
            vec![mu.sqrt(), -mu.sqrt()]
        }
    }
}

impl VectorField for Fold {
    fn dim(&self) -> usize {
        1
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x"])
    }
    fn parameter_names(&self) -> Vec<String> {
        names(&["mu"])
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        check(x, p, 1, 1)?;
        check_vec(out, 1, "out")?;
        out[0] = p[0] - x[0] * x[0];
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
        reset(jx, 1, 1);
        jx[(0, 0)] = -2.0 * x[0];
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        check(x, p, 1, 1)?;
        reset(jp, 1, 1);
        jp[(0, 0)] = 1.0;
        Ok(())
    }
    fn exact_higher_derivatives(&self) -> bool {
        true
    }

    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 1, 1)?;
        check_vec(u, 1, "u")?;
        check_vec(v, 1, "v")?;
        Ok(DVector::from_element(1, -2.0 * u[0] * v[0]))
    }
    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 1, 1)?;
        check_vec(u, 1, "u")?;
        check_vec(v, 1, "v")?;
        check_vec(w, 1, "w")?;
        Ok(DVector::zeros(1))
    }
}

// ---------------------------------------------------------------------------------------------
// 2. Pitchfork
// ---------------------------------------------------------------------------------------------

/// Pitchfork ẋ = μx + s x³ with s = −1 (supercritical, [`Pitchfork::supercritical`]) or
/// s = +1 (subcritical, [`Pitchfork::subcritical`]). State `x`; parameters `[mu]`.
///
/// Known answers:
/// * trivial branch x = 0 for every μ, eigenvalue μ (stable for μ < 0);
/// * nontrivial branches x = ±√(−μ/s): supercritical x = ±√μ for μ > 0, subcritical
///   x = ±√(−μ) for μ < 0; on them μ = −s x² and the eigenvalue is μ + 3s x² = −2μ
///   (stable for the supercritical case, unstable for the subcritical one);
/// * a branch point (BP) at (x, μ) = (0, 0): f = f_x = f_μ = 0, f_xx = 0, f_xμ = 1, f_μμ = 0,
///   so the two branch tangents are (ẋ, μ̇) = (0, 1) (trivial) and (1, 0) (nontrivial);
/// * along the nontrivial branch, d²μ/dx² = −2s at x = 0; B(u,v) = 6s x uv, C = 6s uvw;
/// * pitchfork cubic coefficient c = ⅙C(1,1,1) = s (−1 supercritical, +1 subcritical).
#[derive(Debug, Clone, Copy)]
pub struct Pitchfork {
    /// Coefficient of x³: −1 supercritical, +1 subcritical.
    pub s: f64,
}

impl Pitchfork {
    /// ẋ = μx − x³.
    pub fn supercritical() -> Self {
        Pitchfork { s: -1.0 }
    }
    /// ẋ = μx + x³.
    pub fn subcritical() -> Self {
        Pitchfork { s: 1.0 }
    }

    /// Location of the branch point: (x, mu).
    pub const BRANCH_POINT: (f64, f64) = (0.0, 0.0);

    /// Nontrivial equilibria ±√(−μ/s) at μ (empty where they do not exist), positive first.
    pub fn nontrivial_equilibria(&self, mu: f64) -> Vec<f64> {
        let r = -mu / self.s;
        if r <= 0.0 {
            Vec::new()
        } else {
            vec![r.sqrt(), -r.sqrt()]
        }
    }
}

impl VectorField for Pitchfork {
    fn dim(&self) -> usize {
        1
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x"])
    }
    fn parameter_names(&self) -> Vec<String> {
        names(&["mu"])
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        check(x, p, 1, 1)?;
        check_vec(out, 1, "out")?;
        let x = x[0];
        out[0] = p[0] * x + self.s * x * x * x;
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
        reset(jx, 1, 1);
        jx[(0, 0)] = p[0] + 3.0 * self.s * x[0] * x[0];
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        check(x, p, 1, 1)?;
        reset(jp, 1, 1);
        jp[(0, 0)] = x[0];
        Ok(())
    }
    fn exact_higher_derivatives(&self) -> bool {
        true
    }

    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 1, 1)?;
        check_vec(u, 1, "u")?;
        check_vec(v, 1, "v")?;
        Ok(DVector::from_element(1, 6.0 * self.s * x[0] * u[0] * v[0]))
    }
    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 1, 1)?;
        check_vec(u, 1, "u")?;
        check_vec(v, 1, "v")?;
        check_vec(w, 1, "w")?;
        Ok(DVector::from_element(1, 6.0 * self.s * u[0] * v[0] * w[0]))
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Hopf normal form
// ---------------------------------------------------------------------------------------------

/// Hopf normal form in Cartesian coordinates, states `[x, y]`, parameters `[mu, omega, ell]`:
///
/// ẋ = μx − ωy + ℓ(x²+y²)x,  ẏ = ωx + μy + ℓ(x²+y²)y,
///
/// i.e. ż = (μ + iω) z + ℓ|z|² z for z = x + iy, or in polar form ṙ = μr + ℓr³, θ̇ = ω.
///
/// Known answers (ω > 0):
/// * the origin is an equilibrium for all parameters, eigenvalues μ ± iω;
/// * Hopf point at μ = 0 (any ω > 0, ℓ ≠ 0), eigenvalues ±iω;
/// * **first Lyapunov coefficient l₁ = 2ℓ/ω** in Kuznetsov's normalisation (⟨p,q⟩ = 1,
///   ⟨q,q⟩ = 1). Derivation: q = p = (1, −i)/√2; B ≡ 0 at the origin;
///   C(u,v,w) = 2ℓ[(u·v)w + (u·w)v + (v·w)u] (bilinear dot, no conjugation), q·q = 0,
///   q·q̄ = 1, so C(q,q,q̄) = 4ℓq and l₁ = (1/(2ω))·4ℓ = 2ℓ/ω. (With q = (1, −i)/2, i.e. the
///   coordinate z = x + iy itself, one gets c₁ = ℓ and Re c₁/ω = ℓ/ω; the factor 2 is
///   |√2|² from the ⟨q,q⟩ = 1 normalisation.) Supercritical iff ℓ < 0;
/// * the periodic orbits are exact circles r = √(−μ/ℓ) (for μ/ℓ < 0) with period exactly 2π/ω,
///   nontrivial Floquet exponent −2μ (multiplier exp(−4πμ/ω)).
#[derive(Debug, Clone, Copy, Default)]
pub struct HopfNormalForm;

impl HopfNormalForm {
    pub fn new() -> Self {
        HopfNormalForm
    }

    /// First Lyapunov coefficient at μ = 0 (Kuznetsov, ⟨q,q⟩ = 1): 2ℓ/ω.
    pub fn first_lyapunov(omega: f64, ell: f64) -> f64 {
        2.0 * ell / omega
    }

    /// Radius √(−μ/ℓ) of the periodic orbit, if it exists.
    pub fn cycle_radius(mu: f64, ell: f64) -> Option<f64> {
        let r2 = -mu / ell;
        (r2 > 0.0).then(|| r2.sqrt())
    }

    /// Period 2π/ω of every periodic orbit.
    pub fn cycle_period(omega: f64) -> f64 {
        2.0 * std::f64::consts::PI / omega
    }
}

impl VectorField for HopfNormalForm {
    fn dim(&self) -> usize {
        2
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x", "y"])
    }
    fn parameter_names(&self) -> Vec<String> {
        names(&["mu", "omega", "ell"])
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        check(x, p, 2, 3)?;
        check_vec(out, 2, "out")?;
        let (u, v) = (x[0], x[1]);
        let (mu, om, ell) = (p[0], p[1], p[2]);
        let r2 = u * u + v * v;
        out[0] = mu * u - om * v + ell * r2 * u;
        out[1] = om * u + mu * v + ell * r2 * v;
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
        let (u, v) = (x[0], x[1]);
        let (mu, om, ell) = (p[0], p[1], p[2]);
        reset(jx, 2, 2);
        jx[(0, 0)] = mu + ell * (3.0 * u * u + v * v);
        jx[(0, 1)] = -om + 2.0 * ell * u * v;
        jx[(1, 0)] = om + 2.0 * ell * u * v;
        jx[(1, 1)] = mu + ell * (u * u + 3.0 * v * v);
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        check(x, p, 2, 3)?;
        let (u, v) = (x[0], x[1]);
        let r2 = u * u + v * v;
        reset(jp, 2, 3);
        jp[(0, 0)] = u;
        jp[(1, 0)] = v;
        jp[(0, 1)] = -v;
        jp[(1, 1)] = u;
        jp[(0, 2)] = r2 * u;
        jp[(1, 2)] = r2 * v;
        Ok(())
    }
    fn exact_higher_derivatives(&self) -> bool {
        true
    }

    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 2, 3)?;
        check_vec(u, 2, "u")?;
        check_vec(v, 2, "v")?;
        // D²[ℓ (x·x) x](u, v) = 2ℓ[(x·u) v + (x·v) u + (u·v) x].
        let ell = p[2];
        let (xu, xv, uv) = (dot(x, u), dot(x, v), dot(u, v));
        Ok(DVector::from_fn(2, |i, _| {
            2.0 * ell * (xu * v[i] + xv * u[i] + uv * x[i])
        }))
    }
    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 2, 3)?;
        check_vec(u, 2, "u")?;
        check_vec(v, 2, "v")?;
        check_vec(w, 2, "w")?;
        // D³[ℓ (x·x) x](u, v, w) = 2ℓ[(u·v) w + (u·w) v + (v·w) u].
        let ell = p[2];
        let (uv, uw, vw) = (dot(u, v), dot(u, w), dot(v, w));
        Ok(DVector::from_fn(2, |i, _| {
            2.0 * ell * (uv * w[i] + uw * v[i] + vw * u[i])
        }))
    }
}

// ---------------------------------------------------------------------------------------------
// 4. Lorenz
// ---------------------------------------------------------------------------------------------

/// Lorenz system, states `[x, y, z]`, parameters `[sigma, r, b]`:
///
/// ẋ = σ(y − x),  ẏ = r x − y − x z,  ż = x y − b z.
///
/// Known answers (σ, b > 0):
/// * origin O is an equilibrium for all parameters; its Jacobian has eigenvalue −b and the
///   roots of λ² + (σ+1)λ + σ(1 − r), so det J(O) = bσ(r − 1) and there is a **branch point
///   (symmetric pitchfork, Z₂: (x,y,z) → (−x,−y,z)) at r = 1**, where also ∂f/∂r = (0, x, 0)
///   vanishes at O. Eigenvalues at the BP: 0, −(σ+1), −b; null vector q = (1, 1, 0)/√2,
///   left null vector ∝ (1, σ, 0). ⟨p, B(q,q)⟩ = 0 and the **pitchfork cubic coefficient is
///   c = −σ/(2b(1+σ))** (σ = 10, b = 8/3: −15/88 = −0.17045…), supercritical: C± exist for
///   r > 1 (and are stable for 1 < r < r_H). Hand check: B(q,q) = (0,0,1), h₂ = (0,0,1/b),
///   B(q,h₂) = (0, −1/(√2 b), 0), p = √2/(1+σ)·(1, σ, 0);
/// * for r > 1 the equilibria C± = (±√(b(r−1)), ±√(b(r−1)), r − 1), with characteristic
///   polynomial λ³ + (σ+b+1)λ² + b(r+σ)λ + 2bσ(r−1);
/// * **Hopf of C± at r_H = σ(σ+b+3)/(σ−b−1)** (needs σ > b + 1), with eigenvalues ±iω,
///   ω² = b(r_H + σ) = 2bσ(σ+1)/(σ−b−1), and the real eigenvalue −(σ+b+1);
///   σ = 10, b = 8/3: r_H = 470/19 = 24.736842105263158, ω = 4√2090/19 = 9.6245300637157564,
///   real eigenvalue −41/3;
/// * the Hopf is **subcritical**: l₁ (Kuznetsov, ⟨q,q⟩ = 1) at C+ and at C− equals
///   6857916639·√2090/1180782168088325 = 2.6551897258367143e-4 for σ = 10, b = 8/3, and
///   7487238·√374/1131219748057 = 1.2800014493945828e-4 for σ = 16, b = 4
///   (computed symbolically with the invariant formula; checked numerically in
///   `systems_check.rs`);
/// * B(u,v) = (0, −(u₁v₃ + u₃v₁), u₁v₂ + u₂v₁), C = 0.
#[derive(Debug, Clone, Copy, Default)]
pub struct Lorenz;

impl Lorenz {
    pub fn new() -> Self {
        Lorenz
    }

    /// l₁ at the Hopf of C± for σ = 10, b = 8/3.
    pub const FIRST_LYAPUNOV_CLASSIC: f64 = 2.655_189_725_836_714_3e-4;
    /// l₁ at the Hopf of C± for σ = 16, b = 4.
    pub const FIRST_LYAPUNOV_16_4: f64 = 1.280_001_449_394_582_8e-4;

    /// r at the pitchfork of the origin.
    pub const PITCHFORK_R: f64 = 1.0;

    /// Cubic coefficient of the pitchfork at r = 1: −σ/(2b(1+σ)).
    pub fn pitchfork_coefficient(sigma: f64, b: f64) -> f64 {
        -sigma / (2.0 * b * (1.0 + sigma))
    }

    /// r_H = σ(σ+b+3)/(σ−b−1).
    pub fn hopf_r(sigma: f64, b: f64) -> f64 {
        sigma * (sigma + b + 3.0) / (sigma - b - 1.0)
    }

    /// ω at the Hopf point: √(2bσ(σ+1)/(σ−b−1)).
    pub fn hopf_omega(sigma: f64, b: f64) -> f64 {
        (2.0 * b * sigma * (sigma + 1.0) / (sigma - b - 1.0)).sqrt()
    }

    /// C+ and C− at parameters (σ, r, b), r > 1.
    pub fn nontrivial_equilibria(r: f64, b: f64) -> [[f64; 3]; 2] {
        let c = (b * (r - 1.0)).sqrt();
        [[c, c, r - 1.0], [-c, -c, r - 1.0]]
    }
}

impl VectorField for Lorenz {
    fn dim(&self) -> usize {
        3
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x", "y", "z"])
    }
    fn parameter_names(&self) -> Vec<String> {
        names(&["sigma", "r", "b"])
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        check(x, p, 3, 3)?;
        check_vec(out, 3, "out")?;
        let (u, v, w) = (x[0], x[1], x[2]);
        let (sigma, r, b) = (p[0], p[1], p[2]);
        out[0] = sigma * (v - u);
        out[1] = r * u - v - u * w;
        out[2] = u * v - b * w;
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
        let (u, v, w) = (x[0], x[1], x[2]);
        let (sigma, r, b) = (p[0], p[1], p[2]);
        reset(jx, 3, 3);
        jx[(0, 0)] = -sigma;
        jx[(0, 1)] = sigma;
        jx[(1, 0)] = r - w;
        jx[(1, 1)] = -1.0;
        jx[(1, 2)] = -u;
        jx[(2, 0)] = v;
        jx[(2, 1)] = u;
        jx[(2, 2)] = -b;
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        check(x, p, 3, 3)?;
        reset(jp, 3, 3);
        jp[(0, 0)] = x[1] - x[0];
        jp[(1, 1)] = x[0];
        jp[(2, 2)] = -x[2];
        Ok(())
    }
    fn exact_higher_derivatives(&self) -> bool {
        true
    }

    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 3, 3)?;
        check_vec(u, 3, "u")?;
        check_vec(v, 3, "v")?;
        Ok(DVector::from_column_slice(&[
            0.0,
            -(u[0] * v[2] + u[2] * v[0]),
            u[0] * v[1] + u[1] * v[0],
        ]))
    }
    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 3, 3)?;
        check_vec(u, 3, "u")?;
        check_vec(v, 3, "v")?;
        check_vec(w, 3, "w")?;
        Ok(DVector::zeros(3))
    }
}

// ---------------------------------------------------------------------------------------------
// 5. Brusselator
// ---------------------------------------------------------------------------------------------

/// Brusselator (ODE), states `[x, y]`, parameters `[a, b]`:
///
/// ẋ = a − (b+1)x + x²y,  ẏ = b x − x²y.
///
/// Known answers (a > 0):
/// * unique equilibrium (x, y) = (a, b/a), Jacobian [[b−1, a²], [−b, −a²]], trace b − 1 − a²,
///   determinant a² > 0 (so no folds or branch points);
/// * **Hopf at b = 1 + a²** with eigenvalues ±i a (ω = a); stable for b < 1 + a²;
/// * **l₁ = −(a² + 2) / (2a(2a² + 1))** (Kuznetsov, ⟨q,q⟩ = 1) — always supercritical;
///   **a = 1, b = 2: l₁ = −1/2 exactly**. Hand check at a = 1: A = [[1,1],[−2,−1]],
///   q = (1, −1+i)/√3, p = (√3/2)(1+i, i); B(q,q̄) = 0; ⟨p, C(q,q,q̄)⟩ = (−3+i)/3;
///   h₂₀ = (2i − A)⁻¹B(q,q) = (8/9, (−8+4i)/9), ⟨p, B(q̄,h₂₀)⟩ = −4i/9; Re sum = −1, ω = 1;
/// * with g = x²y: B(u,v) = (g₂, −g₂), g₂ = 2y u₁v₁ + 2x(u₁v₂ + u₂v₁);
///   C(u,v,w) = (g₃, −g₃), g₃ = 2(u₁v₁w₂ + u₁v₂w₁ + u₂v₁w₁).
#[derive(Debug, Clone, Copy, Default)]
pub struct Brusselator;

impl Brusselator {
    pub fn new() -> Self {
        Brusselator
    }

    /// The unique equilibrium (a, b/a).
    pub fn equilibrium(a: f64, b: f64) -> [f64; 2] {
        [a, b / a]
    }

    /// b at the Hopf point: 1 + a².
    pub fn hopf_b(a: f64) -> f64 {
        1.0 + a * a
    }

    /// ω at the Hopf point: a.
    pub fn hopf_omega(a: f64) -> f64 {
        a
    }

    /// l₁ at the Hopf point (Kuznetsov, ⟨q,q⟩ = 1): −(a²+2)/(2a(2a²+1)).
    pub fn first_lyapunov(a: f64) -> f64 {
        -(a * a + 2.0) / (2.0 * a * (2.0 * a * a + 1.0))
    }
}

impl VectorField for Brusselator {
    fn dim(&self) -> usize {
        2
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x", "y"])
    }
    fn parameter_names(&self) -> Vec<String> {
        names(&["a", "b"])
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        check(x, p, 2, 2)?;
        check_vec(out, 2, "out")?;
        let (u, v) = (x[0], x[1]);
        let (a, b) = (p[0], p[1]);
        let g = u * u * v;
        out[0] = a - (b + 1.0) * u + g;
        out[1] = b * u - g;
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
        let (u, v) = (x[0], x[1]);
        let b = p[1];
        reset(jx, 2, 2);
        jx[(0, 0)] = -(b + 1.0) + 2.0 * u * v;
        jx[(0, 1)] = u * u;
        jx[(1, 0)] = b - 2.0 * u * v;
        jx[(1, 1)] = -u * u;
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        check(x, p, 2, 2)?;
        reset(jp, 2, 2);
        jp[(0, 0)] = 1.0;
        jp[(0, 1)] = -x[0];
        jp[(1, 1)] = x[0];
        Ok(())
    }
    fn exact_higher_derivatives(&self) -> bool {
        true
    }

    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 2, 2)?;
        check_vec(u, 2, "u")?;
        check_vec(v, 2, "v")?;
        let g2 = 2.0 * x[1] * u[0] * v[0] + 2.0 * x[0] * (u[0] * v[1] + u[1] * v[0]);
        Ok(DVector::from_column_slice(&[g2, -g2]))
    }
    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 2, 2)?;
        check_vec(u, 2, "u")?;
        check_vec(v, 2, "v")?;
        check_vec(w, 2, "w")?;
        let g3 = 2.0 * (u[0] * v[0] * w[1] + u[0] * v[1] * w[0] + u[1] * v[0] * w[0]);
        Ok(DVector::from_column_slice(&[g3, -g3]))
    }
}

// ---------------------------------------------------------------------------------------------
// 6. Bogdanov–Takens normal form
// ---------------------------------------------------------------------------------------------

/// Bogdanov–Takens normal form (Kuznetsov §8.4), states `[x, y]`, parameters
/// `[beta1, beta2]`, with s = ±1 ([`BogdanovTakens::new`]):
///
/// ẋ = y,  ẏ = β₁ + β₂x + x² + s x y.
///
/// Known answers:
/// * equilibria y = 0, x = (−β₂ ± √(β₂² − 4β₁))/2; Jacobian [[0, 1], [β₂ + 2x, s x]]
///   there, det = −(β₂ + 2x), trace = s x;
/// * **fold curve β₁ = β₂²/4** (for any β₂), at x = −β₂/2, y = 0; for β₂ ≠ 0, with
///   q = (1, 0), p = (1, 2s/β₂) (⟨p,q⟩ = 1), the fold coefficient is a = ½⟨p, B(q,q)⟩ = 2s/β₂
///   (nonzero; it blows up at the BT point, where ⟨p,q⟩ → 0 for the unscaled p);
/// * **Hopf curve β₁ = 0, β₂ < 0**, at the equilibrium (0, 0), eigenvalues ±iω with
///   ω = √(−β₂) (independent of s); for β₁ = 0, β₂ > 0 the origin is a neutral saddle
///   (eigenvalues ±√β₂), which a Hopf test function detects but is not a Hopf point;
/// * **l₁ on the Hopf curve = s / (2ω³(1 + ω²))**, ω = √(−β₂) (Kuznetsov, ⟨q,q⟩ = 1;
///   q = (1, iω)/√(1+ω²)); so s = −1 supercritical, s = +1 subcritical; l₁ → ∞ as β₂ → 0⁻
///   because of the normalisation (ω → 0);
/// * **Bogdanov–Takens point at (β₁, β₂) = (0, 0)**, equilibrium (0, 0), Jacobian
///   [[0, 1], [0, 0]]; with q₀ = p₀ = (1, 0), q₁ = p₁ = (0, 1): a = 1, b = s (ab = s);
/// * homoclinic curve β₁ = −(6/25)β₂² + O(|β₂|³), β₂ < 0 (asymptotic only);
/// * B(u,v) = (0, 2u₁v₁ + s(u₁v₂ + u₂v₁)), C = 0.
#[derive(Debug, Clone, Copy)]
pub struct BogdanovTakens {
    /// Sign of the x y term, ±1.
    pub s: f64,
}

impl BogdanovTakens {
    /// `s` should be +1 or −1.
    pub fn new(s: f64) -> Self {
        BogdanovTakens { s }
    }

    /// Parameters (beta1, beta2) of the BT point.
    pub const BT_POINT: (f64, f64) = (0.0, 0.0);

    /// β₁ on the fold curve: β₂²/4 (the fold equilibrium is x = −β₂/2).
    pub fn fold_beta1(beta2: f64) -> f64 {
        beta2 * beta2 / 4.0
    }

    /// Equilibria (x, 0) at (β₁, β₂), larger x first; empty if β₂² < 4β₁.
    pub fn equilibria(beta1: f64, beta2: f64) -> Vec<[f64; 2]> {
        let d = beta2 * beta2 - 4.0 * beta1;
        if d < 0.0 {
            return Vec::new();
        }
        let r = d.sqrt();
        vec![[(-beta2 + r) / 2.0, 0.0], [(-beta2 - r) / 2.0, 0.0]]
    }

    /// ω on the Hopf curve β₁ = 0, β₂ < 0: √(−β₂).
    pub fn hopf_omega(beta2: f64) -> f64 {
        (-beta2).sqrt()
    }

    /// l₁ on the Hopf curve (Kuznetsov, ⟨q,q⟩ = 1): s/(2ω³(1+ω²)), ω = √(−β₂).
    pub fn hopf_first_lyapunov(&self, beta2: f64) -> f64 {
        let w = Self::hopf_omega(beta2);
        self.s / (2.0 * w * w * w * (1.0 + w * w))
    }

    /// Leading-order homoclinic curve β₁ ≈ −(6/25)β₂², β₂ < 0.
    pub fn homoclinic_beta1_approx(beta2: f64) -> f64 {
        -6.0 / 25.0 * beta2 * beta2
    }
}

impl VectorField for BogdanovTakens {
    fn dim(&self) -> usize {
        2
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x", "y"])
    }
    fn parameter_names(&self) -> Vec<String> {
        names(&["beta1", "beta2"])
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        check(x, p, 2, 2)?;
        check_vec(out, 2, "out")?;
        let (u, v) = (x[0], x[1]);
        out[0] = v;
        out[1] = p[0] + p[1] * u + u * u + self.s * u * v;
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
        let (u, v) = (x[0], x[1]);
        reset(jx, 2, 2);
        jx[(0, 1)] = 1.0;
        jx[(1, 0)] = p[1] + 2.0 * u + self.s * v;
        jx[(1, 1)] = self.s * u;
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        check(x, p, 2, 2)?;
        reset(jp, 2, 2);
        jp[(1, 0)] = 1.0;
        jp[(1, 1)] = x[0];
        Ok(())
    }
    fn exact_higher_derivatives(&self) -> bool {
        true
    }

    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 2, 2)?;
        check_vec(u, 2, "u")?;
        check_vec(v, 2, "v")?;
        let b2 = 2.0 * u[0] * v[0] + self.s * (u[0] * v[1] + u[1] * v[0]);
        Ok(DVector::from_column_slice(&[0.0, b2]))
    }
    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 2, 2)?;
        check_vec(u, 2, "u")?;
        check_vec(v, 2, "v")?;
        check_vec(w, 2, "w")?;
        Ok(DVector::zeros(2))
    }
}

// ---------------------------------------------------------------------------------------------
// 7. Cusp
// ---------------------------------------------------------------------------------------------

/// Cusp normal form ẋ = β₁ + β₂x − x³, state `x`, parameters `[beta1, beta2]`.
///
/// Known answers:
/// * x is an equilibrium iff β₁ = x³ − β₂x; eigenvalue f_x = β₂ − 3x²;
/// * **fold curve 4β₂³ = 27β₁²** (β₂ ≥ 0), parametrised by the fold equilibrium x:
///   (β₁, β₂) = (−2x³, 3x²); fold normal form coefficient a = ½f_xx = −3x (convention
///   ẋ = μ + a x²), nonzero except at the cusp;
/// * for fixed β₂ > 0, continuation in β₁ has two folds, at β₁ = ∓2(β₂/3)^{3/2} with
///   x = ±√(β₂/3); for β₂ < 0 there are none (a = −3x is for q = +1; see the module docs);
/// * **cusp point at (β₁, β₂) = (0, 0)**, x = 0: f = f_x = f_xx = 0, cusp coefficient
///   c = (1/6)⟨p, C(q,q,q)⟩ = −1 (q = p = 1);
/// * B(u,v) = −6x uv, C(u,v,w) = −6uvw.
#[derive(Debug, Clone, Copy, Default)]
pub struct Cusp;

impl Cusp {
    pub fn new() -> Self {
        Cusp
    }

    /// Parameters (beta1, beta2) of the cusp point.
    pub const CUSP_POINT: (f64, f64) = (0.0, 0.0);
    /// Cusp coefficient c = C(1,1,1)/6.
    pub const CUSP_COEFFICIENT: f64 = -1.0;

    /// β₁ that makes x an equilibrium at β₂: x³ − β₂x.
    pub fn beta1_for_equilibrium(x: f64, beta2: f64) -> f64 {
        x * x * x - beta2 * x
    }

    /// The point (β₁, β₂) = (−2x³, 3x²) of the fold curve whose fold equilibrium is x.
    pub fn fold_point(x: f64) -> (f64, f64) {
        (-2.0 * x * x * x, 3.0 * x * x)
    }

    /// 4β₂³ − 27β₁², zero exactly on the fold curve.
    pub fn fold_curve_residual(beta1: f64, beta2: f64) -> f64 {
        4.0 * beta2 * beta2 * beta2 - 27.0 * beta1 * beta1
    }
}

impl VectorField for Cusp {
    fn dim(&self) -> usize {
        1
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x"])
    }
    fn parameter_names(&self) -> Vec<String> {
        names(&["beta1", "beta2"])
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        check(x, p, 1, 2)?;
        check_vec(out, 1, "out")?;
        let x = x[0];
        out[0] = p[0] + p[1] * x - x * x * x;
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
        reset(jx, 1, 1);
        jx[(0, 0)] = p[1] - 3.0 * x[0] * x[0];
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        check(x, p, 1, 2)?;
        reset(jp, 1, 2);
        jp[(0, 0)] = 1.0;
        jp[(0, 1)] = x[0];
        Ok(())
    }
    fn exact_higher_derivatives(&self) -> bool {
        true
    }

    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 1, 2)?;
        check_vec(u, 1, "u")?;
        check_vec(v, 1, "v")?;
        Ok(DVector::from_element(1, -6.0 * x[0] * u[0] * v[0]))
    }
    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 1, 2)?;
        check_vec(u, 1, "u")?;
        check_vec(v, 1, "v")?;
        check_vec(w, 1, "w")?;
        Ok(DVector::from_element(1, -6.0 * u[0] * v[0] * w[0]))
    }
}

// ---------------------------------------------------------------------------------------------
// 8. Zero-Hopf
// ---------------------------------------------------------------------------------------------

/// Zero-Hopf (fold-Hopf) unfolding (after Kuznetsov §8.5), states `[x, y1, y2]`, parameters
/// `[beta1, beta2]`:
///
/// ẋ = β₁ + x² + (y₁² + y₂²),  ẏ₁ = (β₂ + x) y₁ − y₂,  ẏ₂ = y₁ + (β₂ + x) y₂.
///
/// Known answers:
/// * equilibria (x, 0, 0) with x = ±√(−β₁); Jacobian there diag(2x) ⊕ [[β₂+x, −1], [1, β₂+x]],
///   eigenvalues 2x and β₂ + x ± i;
/// * **fold curve β₁ = 0** (x = 0), eigenvalues 0 and β₂ ± i;
/// * **Hopf curve β₁ = −β₂²** at x = −β₂, eigenvalues ±i (ω = 1) and 2x = −2β₂;
/// * **zero-Hopf point at (β₁, β₂) = (0, 0)**, eigenvalues 0, ±i; it lies on both curves;
/// * B(u,v) = (2u₁v₁ + 2(u₂v₂ + u₃v₃), u₁v₂ + u₂v₁, u₁v₃ + u₃v₁), C = 0.
pub struct ZeroHopf;

impl VectorField for ZeroHopf {
    fn dim(&self) -> usize {
        3
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x", "y1", "y2"])
    }
    fn parameter_names(&self) -> Vec<String> {
        names(&["beta1", "beta2"])
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        check(x, p, 3, 2)?;
        check_vec(out, 3, "out")?;
        let (u, y1, y2) = (x[0], x[1], x[2]);
        out[0] = p[0] + u * u + y1 * y1 + y2 * y2;
        out[1] = (p[1] + u) * y1 - y2;
        out[2] = y1 + (p[1] + u) * y2;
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
        let (u, y1, y2) = (x[0], x[1], x[2]);
        reset(jx, 3, 3);
        jx[(0, 0)] = 2.0 * u;
        jx[(0, 1)] = 2.0 * y1;
        jx[(0, 2)] = 2.0 * y2;
        jx[(1, 0)] = y1;
        jx[(1, 1)] = p[1] + u;
        jx[(1, 2)] = -1.0;
        jx[(2, 0)] = y2;
        jx[(2, 1)] = 1.0;
        jx[(2, 2)] = p[1] + u;
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        check(x, p, 3, 2)?;
        reset(jp, 3, 2);
        jp[(0, 0)] = 1.0;
        jp[(1, 1)] = x[1];
        jp[(2, 1)] = x[2];
        Ok(())
    }
    fn exact_higher_derivatives(&self) -> bool {
        true
    }

    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 3, 2)?;
        check_vec(u, 3, "u")?;
        check_vec(v, 3, "v")?;
        Ok(DVector::from_column_slice(&[
            2.0 * u[0] * v[0] + 2.0 * (u[1] * v[1] + u[2] * v[2]),
            u[0] * v[1] + u[1] * v[0],
            u[0] * v[2] + u[2] * v[0],
        ]))
    }
    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 3, 2)?;
        check_vec(u, 3, "u")?;
        check_vec(v, 3, "v")?;
        check_vec(w, 3, "w")?;
        Ok(DVector::zeros(3))
    }
}

// ---------------------------------------------------------------------------------------------
// 9. Bautin (generalized Hopf)
// ---------------------------------------------------------------------------------------------

/// Bautin normal form (Kuznetsov §8.3) in Cartesian coordinates, states `[x, y]`, parameters
/// `[beta1, beta2]`: with r² = x² + y² and the rotation R(x, y) = (−y, x),
///
/// ẋ = (β₁ + β₂r² − r⁴) x − y,  ẏ = x + (β₁ + β₂r² − r⁴) y,
///
/// i.e. ż = (β₁ + i) z + β₂ z|z|² − z|z|⁴.
///
/// Known answers:
/// * the origin is an equilibrium for all parameters, eigenvalues β₁ ± i;
/// * **Hopf curve β₁ = 0** (any β₂), ω = 1;
/// * **l₁ = 2β₂** (Kuznetsov, ⟨q,q⟩ = 1: twice Re c₁/ω, as for [`HopfNormalForm`]), so the
///   **generalized Hopf point is (β₁, β₂) = (0, 0)**; supercritical for β₂ < 0;
/// * with φ₃(x) = r²x and φ₅(x) = r⁴x, f = β₁x + Rx + β₂φ₃ − φ₅ and
///   D²φ₃[u,v] = 2((u·v)x + (x·u)v + (x·v)u), D³φ₃[u,v,w] = 2((u·v)w + (u·w)v + (v·w)u),
///   D²φ₅[u,v] = 8(x·u)(x·v)x + 4r²((u·v)x + (x·u)v + (x·v)u),
///   D³φ₅[u,v,w] = 8((u·w)(x·v)x + (x·u)(v·w)x + (x·u)(x·v)w + (x·w)((u·v)x + (x·u)v + (x·v)u))
///   + 4r²((u·v)w + (u·w)v + (v·w)u).
pub struct Bautin;

impl Bautin {
    fn vector(parts: &[(f64, &[f64])]) -> DVector<f64> {
        let mut out = DVector::zeros(2);
        for (c, v) in parts {
            out[0] += c * v[0];
            out[1] += c * v[1];
        }
        out
    }
}

impl VectorField for Bautin {
    fn dim(&self) -> usize {
        2
    }
    fn state_names(&self) -> Vec<String> {
        names(&["x", "y"])
    }
    fn parameter_names(&self) -> Vec<String> {
        names(&["beta1", "beta2"])
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        check(x, p, 2, 2)?;
        check_vec(out, 2, "out")?;
        let r2 = dot(x, x);
        let g = p[0] + p[1] * r2 - r2 * r2;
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
        let r2 = dot(x, x);
        let g = p[0] + p[1] * r2 - r2 * r2;
        // ∂g/∂xⱼ = 2(β₂ − 2r²)xⱼ.
        let dg = 2.0 * (p[1] - 2.0 * r2);
        reset(jx, 2, 2);
        jx[(0, 0)] = g + dg * x[0] * x[0];
        jx[(0, 1)] = -1.0 + dg * x[0] * x[1];
        jx[(1, 0)] = 1.0 + dg * x[1] * x[0];
        jx[(1, 1)] = g + dg * x[1] * x[1];
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        check(x, p, 2, 2)?;
        reset(jp, 2, 2);
        let r2 = dot(x, x);
        for i in 0..2 {
            jp[(i, 0)] = x[i];
            jp[(i, 1)] = r2 * x[i];
        }
        Ok(())
    }
    fn exact_higher_derivatives(&self) -> bool {
        true
    }

    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 2, 2)?;
        check_vec(u, 2, "u")?;
        check_vec(v, 2, "v")?;
        let (r2, uv, xu, xv) = (dot(x, x), dot(u, v), dot(x, u), dot(x, v));
        let d2phi3 = Self::vector(&[(2.0 * uv, x), (2.0 * xu, v), (2.0 * xv, u)]);
        let d2phi5 = Self::vector(&[
            (8.0 * xu * xv + 4.0 * r2 * uv, x),
            (4.0 * r2 * xu, v),
            (4.0 * r2 * xv, u),
        ]);
        Ok(d2phi3 * p[1] - d2phi5)
    }
    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 2, 2)?;
        check_vec(u, 2, "u")?;
        check_vec(v, 2, "v")?;
        check_vec(w, 2, "w")?;
        let r2 = dot(x, x);
        let (uv, uw, vw) = (dot(u, v), dot(u, w), dot(v, w));
        let (xu, xv, xw) = (dot(x, u), dot(x, v), dot(x, w));
        let d3phi3 = Self::vector(&[(2.0 * uv, w), (2.0 * uw, v), (2.0 * vw, u)]);
        let d3phi5 = Self::vector(&[
            (8.0 * (uw * xv + xu * vw + xw * uv), x),
            (8.0 * xu * xv + 4.0 * r2 * uv, w),
            (8.0 * xw * xu + 4.0 * r2 * uw, v),
            (8.0 * xw * xv + 4.0 * r2 * vw, u),
        ]);
        Ok(d3phi3 * p[1] - d3phi5)
    }
}

// ---------------------------------------------------------------------------------------------
// 10. Double Hopf
// ---------------------------------------------------------------------------------------------

/// Two uncoupled Hopf normal forms, states `[x1, y1, x2, y2]`, parameters `[mu1, mu2]`:
/// żₖ = (μₖ + iωₖ) zₖ − |zₖ|² zₖ with ω₁ = 1, ω₂ = √2.
///
/// Known answers: the origin is an equilibrium with eigenvalues μ₁ ± i, μ₂ ± i√2; **Hopf
/// curves μ₁ = 0 (ω = 1) and μ₂ = 0 (ω = √2)**, both supercritical (l₁ = −2/ωₖ), crossing at
/// the **double Hopf point (0, 0)**; no fold, zero-Hopf or generalized Hopf point.
/// Per block, with φ₃ = r²z: B = −D²φ₃, C = −D³φ₃ (see [`Bautin`]).
pub struct DoubleHopf;

impl DoubleHopf {
    pub const OMEGA: [f64; 2] = [1.0, std::f64::consts::SQRT_2];
}

impl VectorField for DoubleHopf {
    fn dim(&self) -> usize {
        4
    }
    fn parameter_names(&self) -> Vec<String> {
        names(&["mu1", "mu2"])
    }
    fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        check(x, p, 4, 2)?;
        check_vec(out, 4, "out")?;
        for k in 0..2 {
            let (a, b) = (x[2 * k], x[2 * k + 1]);
            let g = p[k] - (a * a + b * b);
            out[2 * k] = g * a - Self::OMEGA[k] * b;
            out[2 * k + 1] = Self::OMEGA[k] * a + g * b;
        }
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
        reset(jx, 4, 4);
        for (k, (mu, omega)) in p.iter().zip(Self::OMEGA).enumerate() {
            let (i, j) = (2 * k, 2 * k + 1);
            let (a, b) = (x[i], x[j]);
            let g = mu - (a * a + b * b);
            jx[(i, i)] = g - 2.0 * a * a;
            jx[(i, j)] = -2.0 * a * b - omega;
            jx[(j, i)] = omega - 2.0 * a * b;
            jx[(j, j)] = g - 2.0 * b * b;
        }
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jp: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        check(x, p, 4, 2)?;
        reset(jp, 4, 2);
        for k in 0..2 {
            jp[(2 * k, k)] = x[2 * k];
            jp[(2 * k + 1, k)] = x[2 * k + 1];
        }
        Ok(())
    }
    fn exact_higher_derivatives(&self) -> bool {
        true
    }

    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 4, 2)?;
        check_vec(u, 4, "u")?;
        check_vec(v, 4, "v")?;
        let mut out = DVector::zeros(4);
        for k in 0..2 {
            let r = 2 * k..2 * k + 2;
            let (x, u, v) = (&x[r.clone()], &u[r.clone()], &v[r]);
            let b = Bautin::vector(&[(dot(u, v), x), (dot(x, u), v), (dot(x, v), u)]) * -2.0;
            out.rows_mut(2 * k, 2).copy_from(&b);
        }
        Ok(out)
    }
    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        check(x, p, 4, 2)?;
        check_vec(u, 4, "u")?;
        check_vec(v, 4, "v")?;
        check_vec(w, 4, "w")?;
        let mut out = DVector::zeros(4);
        for k in 0..2 {
            let r = 2 * k..2 * k + 2;
            let (u, v, w) = (&u[r.clone()], &v[r.clone()], &w[r]);
            let c = Bautin::vector(&[(dot(u, v), w), (dot(u, w), v), (dot(v, w), u)]) * -2.0;
            out.rows_mut(2 * k, 2).copy_from(&c);
        }
        Ok(out)
    }
}
