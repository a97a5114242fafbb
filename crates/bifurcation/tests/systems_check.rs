//! Checks of the test-system library in `tests/systems`: exact derivatives against finite
//! differences and against the trait's default second/third derivatives, and the documented
//! equilibria, special points, Hopf eigenvalues and first Lyapunov coefficients.

use crate::systems;

use bifurcation::{FieldError, VectorField};
use nalgebra::{Complex, DMatrix, DVector};
use systems::{
    Bautin, BogdanovTakens, Brusselator, Cusp, DoubleHopf, Fold, HopfNormalForm, Lorenz, Pitchfork,
    ZeroHopf,
};

type C64 = Complex<f64>;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// xorshift64*: deterministic pseudo-random numbers without a dev-dependency.
struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let r = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (r >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
    fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }
}

/// All systems, with a name for messages.
fn catalogue() -> Vec<(&'static str, Box<dyn VectorField>)> {
    vec![
        ("fold", Box::new(Fold::new())),
        ("pitchfork-super", Box::new(Pitchfork::supercritical())),
        ("pitchfork-sub", Box::new(Pitchfork::subcritical())),
        ("hopf-normal-form", Box::new(HopfNormalForm::new())),
        ("lorenz", Box::new(Lorenz::new())),
        ("brusselator", Box::new(Brusselator::new())),
        ("bt-minus", Box::new(BogdanovTakens::new(-1.0))),
        ("bt-plus", Box::new(BogdanovTakens::new(1.0))),
        ("cusp", Box::new(Cusp::new())),
        ("zero-hopf", Box::new(ZeroHopf)),
        ("bautin", Box::new(Bautin)),
        ("double-hopf", Box::new(DoubleHopf)),
    ]
}

/// Delegates the exact `hessian_product` too, so only `third_derivative` is the default
/// (a central difference of the exact B).
struct FdThird<'a>(&'a dyn VectorField);

impl VectorField for FdThird<'_> {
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
    fn hessian_product(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<DVector<f64>, FieldError> {
        self.0.hessian_product(x, p, u, v)
    }
}

fn f_of(sys: &dyn VectorField, x: &[f64], p: &[f64]) -> DVector<f64> {
    let mut out = vec![0.0; sys.dim()];
    sys.eval(x, p, &mut out).unwrap();
    DVector::from_vec(out)
}

fn jac_of(sys: &dyn VectorField, x: &[f64], p: &[f64]) -> DMatrix<f64> {
    let n = sys.dim();
    let mut out = vec![0.0; n];
    let mut jx = DMatrix::zeros(n, n);
    sys.jacobian(x, p, &mut out, &mut jx).unwrap();
    jx
}

fn pjac_of(sys: &dyn VectorField, x: &[f64], p: &[f64]) -> DMatrix<f64> {
    let mut jp = DMatrix::zeros(sys.dim(), p.len());
    sys.parameter_jacobian(x, p, &mut jp).unwrap();
    jp
}

/// Central-difference Jacobian of `eval` with respect to x (`wrt_x`) or p.
fn fd_jacobian(sys: &dyn VectorField, x: &[f64], p: &[f64], wrt_x: bool) -> DMatrix<f64> {
    let n = sys.dim();
    let cols = if wrt_x { x.len() } else { p.len() };
    let mut jac = DMatrix::zeros(n, cols);
    for j in 0..cols {
        let (mut xp, mut xm, mut pp, mut pm) = (x.to_vec(), x.to_vec(), p.to_vec(), p.to_vec());
        let base = if wrt_x { x[j] } else { p[j] };
        let h = 1e-6 * (1.0 + base.abs());
        if wrt_x {
            xp[j] += h;
            xm[j] -= h;
        } else {
            pp[j] += h;
            pm[j] -= h;
        }
        let col = (f_of(sys, &xp, &pp) - f_of(sys, &xm, &pm)) / (2.0 * h);
        jac.set_column(j, &col);
    }
    jac
}

/// Elementwise |a − b| ≤ rel·(1 + |a|).
fn assert_close_mat(a: &DMatrix<f64>, b: &DMatrix<f64>, rel: f64, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}: shapes differ");
    for (x, y) in a.iter().zip(b.iter()) {
        assert!(
            (x - y).abs() <= rel * (1.0 + x.abs()),
            "{what}: {x} vs {y}\nexact {a}\napprox {b}"
        );
    }
}

fn assert_close_vec(a: &DVector<f64>, b: &DVector<f64>, rel: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    for (x, y) in a.iter().zip(b.iter()) {
        assert!(
            (x - y).abs() <= rel * (1.0 + x.abs()),
            "{what}: {x} vs {y}\nexact {a}\napprox {b}"
        );
    }
}

fn assert_equilibrium(sys: &dyn VectorField, x: &[f64], p: &[f64], what: &str) {
    let f = f_of(sys, x, p);
    assert!(
        f.amax() < 1e-12,
        "{what}: |f| = {} at x = {x:?}, p = {p:?}",
        f.amax()
    );
}

/// Asserts eigenvalues ±iω (|Re| < 1e-10, |Im| = ω to rel 1e-9) of the Jacobian at (x, p).
fn assert_hopf_eigenvalues(sys: &dyn VectorField, x: &[f64], p: &[f64], omega: f64, what: &str) {
    let eig = jac_of(sys, x, p).complex_eigenvalues();
    for sign in [1.0, -1.0] {
        let found = eig
            .iter()
            .any(|l| l.re.abs() < 1e-10 && (l.im - sign * omega).abs() < 1e-9 * (1.0 + omega));
        assert!(
            found,
            "{what}: no eigenvalue {}i·{omega} among {eig}",
            if sign > 0.0 { "+" } else { "−" }
        );
    }
}

// --- Complex multilinear forms and the first Lyapunov coefficient ----------------------------

fn re_part(v: &DVector<C64>) -> Vec<f64> {
    v.iter().map(|c| c.re).collect()
}
fn im_part(v: &DVector<C64>) -> Vec<f64> {
    v.iter().map(|c| c.im).collect()
}

/// i^k.
fn i_pow(k: u32) -> C64 {
    match k % 4 {
        0 => C64::new(1.0, 0.0),
        1 => C64::new(0.0, 1.0),
        2 => C64::new(-1.0, 0.0),
        _ => C64::new(0.0, -1.0),
    }
}

/// B(u, v) for complex u, v by real bilinearity.
fn b_complex(
    sys: &dyn VectorField,
    x: &[f64],
    p: &[f64],
    u: &DVector<C64>,
    v: &DVector<C64>,
) -> DVector<C64> {
    let parts = [[re_part(u), im_part(u)], [re_part(v), im_part(v)]];
    let mut acc = DVector::from_element(sys.dim(), C64::new(0.0, 0.0));
    for bits in 0..4u32 {
        let (a, b) = ((bits & 1) as usize, ((bits >> 1) & 1) as usize);
        let term = sys
            .hessian_product(x, p, &parts[0][a], &parts[1][b])
            .unwrap();
        let factor = i_pow(bits.count_ones());
        acc += term.map(|t| factor * t);
    }
    acc
}

/// C(u, v, w) for complex u, v, w by real trilinearity.
fn c_complex(
    sys: &dyn VectorField,
    x: &[f64],
    p: &[f64],
    u: &DVector<C64>,
    v: &DVector<C64>,
    w: &DVector<C64>,
) -> DVector<C64> {
    let parts = [
        [re_part(u), im_part(u)],
        [re_part(v), im_part(v)],
        [re_part(w), im_part(w)],
    ];
    let mut acc = DVector::from_element(sys.dim(), C64::new(0.0, 0.0));
    for bits in 0..8u32 {
        let (a, b, c) = (
            (bits & 1) as usize,
            ((bits >> 1) & 1) as usize,
            ((bits >> 2) & 1) as usize,
        );
        let term = sys
            .third_derivative(x, p, &parts[0][a], &parts[1][b], &parts[2][c])
            .unwrap();
        let factor = i_pow(bits.count_ones());
        acc += term.map(|t| factor * t);
    }
    acc
}

/// A unit null vector of the (numerically) singular complex matrix `m`.
fn null_vector(m: &DMatrix<C64>) -> DVector<C64> {
    let svd = m.clone().svd(true, true);
    let k = svd.singular_values.imin();
    assert!(
        svd.singular_values[k] < 1e-9,
        "matrix not singular: σ = {}",
        svd.singular_values
    );
    let v: DVector<C64> = svd.v_t.unwrap().row(k).adjoint();
    let n = v.norm();
    v / C64::new(n, 0.0)
}

/// Kuznetsov's first Lyapunov coefficient at a Hopf point (x, p) with eigenvalues ±iω, ω > 0,
/// normalised by ⟨p, q⟩ = 1, ⟨q, q⟩ = 1, using the field's own B and C.
fn first_lyapunov(sys: &dyn VectorField, x: &[f64], p: &[f64], omega: f64) -> f64 {
    let n = sys.dim();
    let a: DMatrix<C64> = jac_of(sys, x, p).map(|t| C64::new(t, 0.0));
    let iw = C64::new(0.0, omega);
    let eye = DMatrix::<C64>::identity(n, n);
    let q = null_vector(&(&a - &eye * iw));
    let pv = null_vector(&(a.transpose() + &eye * iw));
    let c = pv.dotc(&q);
    let pv = pv / c.conj();
    assert!((pv.dotc(&q) - C64::new(1.0, 0.0)).norm() < 1e-12);
    assert!((q.dotc(&q).re - 1.0).abs() < 1e-12);
    let qb = q.conjugate();
    let h11 = a
        .clone()
        .lu()
        .solve(&b_complex(sys, x, p, &q, &qb))
        .unwrap();
    let h20 = (&eye * (iw * 2.0) - &a)
        .lu()
        .solve(&b_complex(sys, x, p, &q, &q))
        .unwrap();
    let g = pv.dotc(&c_complex(sys, x, p, &q, &q, &qb))
        - pv.dotc(&b_complex(sys, x, p, &q, &h11)) * 2.0
        + pv.dotc(&b_complex(sys, x, p, &qb, &h20));
    g.re / (2.0 * omega)
}

/// The pitchfork cubic coefficient c = ⅙⟨p, C(q,q,q) + 3B(q,h₂)⟩, |q| = 1, ⟨p,q⟩ = 1,
/// A h₂ = −B(q,q), ⟨p,h₂⟩ = 0, at a branch point with ⟨p, B(q,q)⟩ = 0.
fn pitchfork_coefficient(sys: &dyn VectorField, x: &[f64], p: &[f64]) -> f64 {
    let n = sys.dim();
    let a = jac_of(sys, x, p);
    let svd = a.clone().svd(true, true);
    let k = svd.singular_values.imin();
    assert!(svd.singular_values[k] < 1e-12);
    let q: DVector<f64> = svd.v_t.unwrap().row(k).transpose();
    let pl: DVector<f64> = svd.u.unwrap().column(k).into();
    let pl = &pl / pl.dot(&q);
    let bqq = sys
        .hessian_product(x, p, q.as_slice(), q.as_slice())
        .unwrap();
    assert!(pl.dot(&bqq).abs() < 1e-12, "not a symmetric branch point");
    let mut bordered = DMatrix::zeros(n + 1, n + 1);
    bordered.view_mut((0, 0), (n, n)).copy_from(&a);
    bordered.view_mut((0, n), (n, 1)).copy_from(&q);
    bordered.view_mut((n, 0), (1, n)).copy_from(&pl.transpose());
    let mut rhs = DVector::zeros(n + 1);
    rhs.rows_mut(0, n).copy_from(&(-&bqq));
    let h = bordered.lu().solve(&rhs).unwrap();
    let h2: DVector<f64> = h.rows(0, n).into();
    let cqqq = sys
        .third_derivative(x, p, q.as_slice(), q.as_slice(), q.as_slice())
        .unwrap();
    let bqh = sys
        .hessian_product(x, p, q.as_slice(), h2.as_slice())
        .unwrap();
    pl.dot(&(cqqq + bqh * 3.0)) / 6.0
}

// ---------------------------------------------------------------------------------------------
// Derivative checks
// ---------------------------------------------------------------------------------------------

#[test]
fn first_derivatives_match_central_differences() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for (name, sys) in catalogue() {
        let (n, m) = (sys.dim(), sys.parameter_names().len());
        assert_eq!(sys.state_names().len(), n, "{name}");
        for _ in 0..20 {
            let x = rng.vec(n, -2.0, 2.0);
            let p = rng.vec(m, -2.0, 2.0);
            let mut out = vec![0.0; n];
            let mut jx = DMatrix::zeros(n, n);
            sys.jacobian(&x, &p, &mut out, &mut jx).unwrap();
            assert_close_vec(
                &DVector::from_vec(out),
                &f_of(sys.as_ref(), &x, &p),
                0.0,
                &format!("{name}: jacobian's f"),
            );
            assert_close_mat(
                &jx,
                &fd_jacobian(sys.as_ref(), &x, &p, true),
                1e-6,
                &format!("{name}: df/dx"),
            );
            let jp = pjac_of(sys.as_ref(), &x, &p);
            assert_close_mat(
                &jp,
                &fd_jacobian(sys.as_ref(), &x, &p, false),
                1e-6,
                &format!("{name}: df/dp"),
            );
        }
    }
}

#[test]
fn exact_second_and_third_derivatives_match_defaults() {
    let mut rng = Rng(0xD1B5_4A32_D192_ED03);
    for (name, sys) in catalogue() {
        let (n, m) = (sys.dim(), sys.parameter_names().len());
        let fd2 = systems::ByDifferences(sys.as_ref());
        let fd3 = FdThird(sys.as_ref());
        for _ in 0..20 {
            let x = rng.vec(n, -2.0, 2.0);
            let p = rng.vec(m, -2.0, 2.0);
            let (u, v, w) = (
                rng.vec(n, -1.0, 1.0),
                rng.vec(n, -1.0, 1.0),
                rng.vec(n, -1.0, 1.0),
            );
            let b = sys.hessian_product(&x, &p, &u, &v).unwrap();
            assert_close_vec(
                &b,
                &fd2.hessian_product(&x, &p, &u, &v).unwrap(),
                1e-6,
                &format!("{name}: B"),
            );
            // B is symmetric.
            assert_close_vec(
                &b,
                &sys.hessian_product(&x, &p, &v, &u).unwrap(),
                1e-14,
                &format!("{name}: B sym"),
            );
            let c = sys.third_derivative(&x, &p, &u, &v, &w).unwrap();
            // The defaults' steps are exact for cubic fields; the quintic Bautin form has a
            // truncation error of a few 1e-6 there, so it is also checked against a fine
            // central difference of its exact B.
            let default_tolerance = if name == "bautin" { 2e-5 } else { 1e-6 };
            assert_close_vec(
                &c,
                &fd3.third_derivative(&x, &p, &u, &v, &w).unwrap(),
                default_tolerance,
                &format!("{name}: C"),
            );
            assert_close_vec(
                &c,
                &fd2.third_derivative(&x, &p, &u, &v, &w).unwrap(),
                default_tolerance,
                &format!("{name}: C (FD²)"),
            );
            let h = 1e-5;
            let shifted = |sign: f64| -> Vec<f64> {
                x.iter().zip(&u).map(|(a, b)| a + sign * h * b).collect()
            };
            let fine = (sys.hessian_product(&shifted(1.0), &p, &v, &w).unwrap()
                - sys.hessian_product(&shifted(-1.0), &p, &v, &w).unwrap())
                / (2.0 * h);
            assert_close_vec(&c, &fine, 1e-8, &format!("{name}: C (fine)"));
            assert_close_vec(
                &c,
                &sys.third_derivative(&x, &p, &w, &u, &v).unwrap(),
                1e-14,
                &format!("{name}: C sym"),
            );
        }
    }
}

#[test]
fn wrong_sizes_are_errors_and_matrices_are_resized() {
    for (name, sys) in catalogue() {
        let (n, m) = (sys.dim(), sys.parameter_names().len());
        let (x, p) = (vec![0.3; n], vec![0.7; m]);
        let mut out = vec![0.0; n];
        assert!(sys.eval(&x[..n - 1], &p, &mut out).is_err(), "{name}");
        assert!(sys.eval(&x, &p[..m - 1], &mut out).is_err(), "{name}");
        let mut jx = DMatrix::zeros(0, 0);
        sys.jacobian(&x, &p, &mut out, &mut jx).unwrap();
        assert_eq!(jx, jac_of(sys.as_ref(), &x, &p), "{name}");
        let mut jp = DMatrix::from_element(1, 1, 5.0);
        sys.parameter_jacobian(&x, &p, &mut jp).unwrap();
        assert_eq!(jp, pjac_of(sys.as_ref(), &x, &p), "{name}");
    }
}

// ---------------------------------------------------------------------------------------------
// Documented answers
// ---------------------------------------------------------------------------------------------

#[test]
fn fold_answers() {
    let sys = Fold::new();
    for mu in [0.0, 0.01, 0.5, 2.0] {
        for x in Fold::equilibria(mu) {
            assert_equilibrium(&sys, &[x], &[mu], "fold");
            assert!((jac_of(&sys, &[x], &[mu])[(0, 0)] + 2.0 * x).abs() < 1e-15);
        }
    }
    assert!(Fold::equilibria(-0.1).is_empty());
    let (x0, mu0) = Fold::FOLD_POINT;
    assert_equilibrium(&sys, &[x0], &[mu0], "fold point");
    assert_eq!(jac_of(&sys, &[x0], &[mu0])[(0, 0)], 0.0);
    assert_eq!(pjac_of(&sys, &[x0], &[mu0])[(0, 0)], 1.0);
    let a = 0.5 * sys.hessian_product(&[x0], &[mu0], &[1.0], &[1.0]).unwrap()[0];
    assert_eq!(a, Fold::NORMAL_FORM_A);
}

#[test]
fn pitchfork_answers() {
    for (sys, mus) in [
        (Pitchfork::supercritical(), [0.0, 0.1, 1.0, 3.0]),
        (Pitchfork::subcritical(), [0.0, -0.1, -1.0, -3.0]),
    ] {
        for mu in mus {
            assert_equilibrium(&sys, &[0.0], &[mu], "pitchfork trivial");
            let nontrivial = sys.nontrivial_equilibria(mu);
            assert_eq!(nontrivial.len(), if mu == 0.0 { 0 } else { 2 });
            for x in nontrivial {
                assert_equilibrium(&sys, &[x], &[mu], "pitchfork nontrivial");
                assert!((jac_of(&sys, &[x], &[mu])[(0, 0)] + 2.0 * mu).abs() < 1e-12);
            }
        }
        assert!(sys.nontrivial_equilibria(sys.s).is_empty());
        let (x0, mu0) = Pitchfork::BRANCH_POINT;
        assert_eq!(jac_of(&sys, &[x0], &[mu0])[(0, 0)], 0.0);
        assert_eq!(pjac_of(&sys, &[x0], &[mu0])[(0, 0)], 0.0);
        assert_eq!(
            sys.hessian_product(&[x0], &[mu0], &[1.0], &[1.0]).unwrap()[0],
            0.0
        );
        assert_eq!(
            sys.third_derivative(&[x0], &[mu0], &[1.0], &[1.0], &[1.0])
                .unwrap()[0],
            6.0 * sys.s
        );
        assert!((pitchfork_coefficient(&sys, &[x0], &[mu0]) - sys.s).abs() < 1e-14);
    }
}

#[test]
fn hopf_normal_form_answers() {
    let sys = HopfNormalForm::new();
    for (omega, ell) in [(1.0, -1.0), (1.3, -0.7), (0.4, 2.5), (2.0, 1.0)] {
        for mu in [-0.5, 0.0, 0.3] {
            assert_equilibrium(&sys, &[0.0, 0.0], &[mu, omega, ell], "hopf nf origin");
        }
        let p = [0.0, omega, ell];
        assert_hopf_eigenvalues(&sys, &[0.0, 0.0], &p, omega, "hopf nf");
        let l1 = first_lyapunov(&sys, &[0.0, 0.0], &p, omega);
        let expected = HopfNormalForm::first_lyapunov(omega, ell);
        assert!(
            (l1 - expected).abs() < 1e-10 * (1.0 + expected.abs()),
            "l1 {l1} vs {expected}"
        );
        assert!((expected - 2.0 * ell / omega).abs() < 1e-15);
        // The cycle r = √(−μ/ℓ) has ṙ = 0 and angular speed ω.
        let mu = -0.2 * ell.signum();
        let r = HopfNormalForm::cycle_radius(mu, ell).unwrap();
        let (c, s) = (0.6f64.cos(), 0.6f64.sin());
        let f = f_of(&sys, &[r * c, r * s], &[mu, omega, ell]);
        assert!((f[0] - (-omega * r * s)).abs() < 1e-12 && (f[1] - omega * r * c).abs() < 1e-12);
        assert!(HopfNormalForm::cycle_radius(-mu, ell).is_none());
    }
}

#[test]
fn lorenz_answers() {
    let sys = Lorenz::new();
    for (sigma, b) in [(10.0, 8.0 / 3.0), (16.0, 4.0), (5.0, 1.0)] {
        // Origin and its pitchfork at r = 1.
        for r in [0.5, 1.0, 2.0, 28.0] {
            assert_equilibrium(&sys, &[0.0; 3], &[sigma, r, b], "lorenz origin");
        }
        let p_bp = [sigma, Lorenz::PITCHFORK_R, b];
        let j = jac_of(&sys, &[0.0; 3], &p_bp);
        assert!(j.determinant().abs() < 1e-12);
        assert!((&j * DVector::from_column_slice(&[1.0, 1.0, 0.0])).amax() < 1e-15);
        assert!(pjac_of(&sys, &[0.0; 3], &p_bp).column(1).amax() == 0.0);
        let c = pitchfork_coefficient(&sys, &[0.0; 3], &p_bp);
        let expected = Lorenz::pitchfork_coefficient(sigma, b);
        assert!(
            (c - expected).abs() < 1e-12,
            "Lorenz pitchfork c = {c}, expected {expected}"
        );
        // C± and their Hopf.
        let r_h = Lorenz::hopf_r(sigma, b);
        for r in [1.0, 1.5, 13.9, r_h, 28.0] {
            for c in Lorenz::nontrivial_equilibria(r, b) {
                assert_equilibrium(&sys, &c, &[sigma, r, b], "lorenz C±");
            }
        }
        let omega = Lorenz::hopf_omega(sigma, b);
        assert!((omega * omega - b * (r_h + sigma)).abs() < 1e-10 * omega * omega);
        for c in Lorenz::nontrivial_equilibria(r_h, b) {
            let p = [sigma, r_h, b];
            assert_hopf_eigenvalues(&sys, &c, &p, omega, "lorenz");
            let eig = jac_of(&sys, &c, &p).complex_eigenvalues();
            assert!(
                eig.iter()
                    .any(|l| (l.re + sigma + b + 1.0).abs() < 1e-9 && l.im.abs() < 1e-9)
            );
            let l1 = first_lyapunov(&sys, &c, &p, omega);
            assert!(l1 > 0.0, "Lorenz Hopf must be subcritical, l1 = {l1}");
            if sigma == 10.0 {
                assert!(
                    (l1 - Lorenz::FIRST_LYAPUNOV_CLASSIC).abs() < 1e-10 * l1,
                    "{l1}"
                );
            } else if sigma == 16.0 {
                assert!(
                    (l1 - Lorenz::FIRST_LYAPUNOV_16_4).abs() < 1e-10 * l1,
                    "{l1}"
                );
            }
        }
    }
    assert!((Lorenz::hopf_r(10.0, 8.0 / 3.0) - 470.0 / 19.0).abs() < 1e-13);
    assert!((Lorenz::hopf_r(10.0, 8.0 / 3.0) - 24.736_842_105_263_158).abs() < 1e-12);
    assert!((Lorenz::hopf_omega(10.0, 8.0 / 3.0) - 4.0 * 2090f64.sqrt() / 19.0).abs() < 1e-13);
    let exact = 6_857_916_639.0 * 2090f64.sqrt() / 1_180_782_168_088_325.0;
    assert!((Lorenz::FIRST_LYAPUNOV_CLASSIC - exact).abs() < 1e-17);
    let exact = 7_487_238.0 * 374f64.sqrt() / 1_131_219_748_057.0;
    assert!((Lorenz::FIRST_LYAPUNOV_16_4 - exact).abs() < 1e-17);
    assert!((Lorenz::pitchfork_coefficient(10.0, 8.0 / 3.0) + 15.0 / 88.0).abs() < 1e-15);
}

#[test]
fn brusselator_answers() {
    let sys = Brusselator::new();
    for a in [0.5, 1.0, 2.0, 3.0] {
        for b in [0.5, 1.0, Brusselator::hopf_b(a), 6.0] {
            assert_equilibrium(
                &sys,
                &Brusselator::equilibrium(a, b),
                &[a, b],
                "brusselator",
            );
            let j = jac_of(&sys, &Brusselator::equilibrium(a, b), &[a, b]);
            assert!((j.determinant() - a * a).abs() < 1e-12 * (1.0 + a * a));
            assert!((j.trace() - (b - 1.0 - a * a)).abs() < 1e-12 * (1.0 + b));
        }
        let b = Brusselator::hopf_b(a);
        let x = Brusselator::equilibrium(a, b);
        let omega = Brusselator::hopf_omega(a);
        assert_hopf_eigenvalues(&sys, &x, &[a, b], omega, "brusselator");
        let l1 = first_lyapunov(&sys, &x, &[a, b], omega);
        let expected = Brusselator::first_lyapunov(a);
        assert!(
            (l1 - expected).abs() < 1e-10,
            "a = {a}: l1 {l1} vs {expected}"
        );
    }
    assert_eq!(Brusselator::first_lyapunov(1.0), -0.5);
}

#[test]
fn bogdanov_takens_answers() {
    for s in [-1.0, 1.0] {
        let sys = BogdanovTakens::new(s);
        // Equilibria and the fold curve.
        for (beta1, beta2) in [(-1.0, 0.5), (0.1, 1.0), (0.0, -2.0), (0.2, -1.5)] {
            let eqs = BogdanovTakens::equilibria(beta1, beta2);
            assert_eq!(eqs.len(), 2);
            for e in eqs {
                assert_equilibrium(&sys, &e, &[beta1, beta2], "bt");
            }
        }
        assert!(BogdanovTakens::equilibria(1.0, 1.0).is_empty());
        for beta2 in [-2.0, -0.5, 0.5, 1.0] {
            let beta1 = BogdanovTakens::fold_beta1(beta2);
            let x = [-beta2 / 2.0, 0.0];
            assert_equilibrium(&sys, &x, &[beta1, beta2], "bt fold");
            let j = jac_of(&sys, &x, &[beta1, beta2]);
            assert!(j.determinant().abs() < 1e-15);
            // Fold coefficient with q = (1, 0), p = (1, 2s/β₂).
            let (q, pv) = (
                DVector::from_column_slice(&[1.0, 0.0]),
                DVector::from_column_slice(&[1.0, 2.0 * s / beta2]),
            );
            assert!((j.transpose() * &pv).amax() < 1e-15 && (&j * &q).amax() < 1e-15);
            let a = 0.5
                * pv.dot(
                    &sys.hessian_product(&x, &[beta1, beta2], q.as_slice(), q.as_slice())
                        .unwrap(),
                );
            assert!((a - 2.0 * s / beta2).abs() < 1e-15);
        }
        // Hopf curve β₁ = 0, β₂ < 0.
        for beta2 in [-0.25, -1.0, -2.0] {
            let p = [0.0, beta2];
            assert_equilibrium(&sys, &[0.0, 0.0], &p, "bt hopf");
            let omega = BogdanovTakens::hopf_omega(beta2);
            assert_hopf_eigenvalues(&sys, &[0.0, 0.0], &p, omega, "bt");
            let l1 = first_lyapunov(&sys, &[0.0, 0.0], &p, omega);
            let expected = sys.hopf_first_lyapunov(beta2);
            assert!(
                (l1 - expected).abs() < 1e-10 * (1.0 + expected.abs()),
                "{l1} vs {expected}"
            );
            assert_eq!(l1.signum(), s);
        }
        // Neutral saddle for β₂ > 0.
        let eig = jac_of(&sys, &[0.0, 0.0], &[0.0, 1.0]).complex_eigenvalues();
        assert!(
            eig.iter()
                .all(|l| l.im.abs() < 1e-12 && (l.re.abs() - 1.0).abs() < 1e-12)
        );
        // BT point: nilpotent Jacobian, a = 1, b = s.
        let (b1, b2) = BogdanovTakens::BT_POINT;
        let j = jac_of(&sys, &[0.0, 0.0], &[b1, b2]);
        assert_eq!(j, DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]));
        let b00 = sys
            .hessian_product(&[0.0, 0.0], &[b1, b2], &[1.0, 0.0], &[1.0, 0.0])
            .unwrap();
        let b01 = sys
            .hessian_product(&[0.0, 0.0], &[b1, b2], &[1.0, 0.0], &[0.0, 1.0])
            .unwrap();
        assert_eq!(0.5 * b00[1], 1.0);
        assert_eq!(b00[0] + b01[1], s);
    }
}

#[test]
fn cusp_answers() {
    let sys = Cusp::new();
    for x in [-1.5, -0.3, 0.0, 0.7, 2.0] {
        for beta2 in [-1.0, 0.0, 2.0] {
            let beta1 = Cusp::beta1_for_equilibrium(x, beta2);
            assert_equilibrium(&sys, &[x], &[beta1, beta2], "cusp");
        }
        let (beta1, beta2) = Cusp::fold_point(x);
        assert_equilibrium(&sys, &[x], &[beta1, beta2], "cusp fold");
        assert!(jac_of(&sys, &[x], &[beta1, beta2])[(0, 0)].abs() < 1e-12);
        assert!(Cusp::fold_curve_residual(beta1, beta2).abs() < 1e-12 * (1.0 + beta2.powi(3)));
        let a = 0.5
            * sys
                .hessian_product(&[x], &[beta1, beta2], &[1.0], &[1.0])
                .unwrap()[0];
        assert!((a + 3.0 * x).abs() < 1e-14);
    }
    let (b1, b2) = Cusp::CUSP_POINT;
    assert_equilibrium(&sys, &[0.0], &[b1, b2], "cusp point");
    assert_eq!(jac_of(&sys, &[0.0], &[b1, b2])[(0, 0)], 0.0);
    assert_eq!(
        sys.hessian_product(&[0.0], &[b1, b2], &[1.0], &[1.0])
            .unwrap()[0],
        0.0
    );
    let c = sys
        .third_derivative(&[0.0], &[b1, b2], &[1.0], &[1.0], &[1.0])
        .unwrap()[0]
        / 6.0;
    assert_eq!(c, Cusp::CUSP_COEFFICIENT);
}
