//! Normal-form coefficients at codimension-one points (Kuznetsov, *Elements of Applied
//! Bifurcation Theory*, 3rd ed., §3.2–3.5 and §8.7): with A = f_x and the multilinear forms
//! B = D²f, C = D³f at the point,
//! - fold: a = ½⟨p, B(q, q)⟩ with A q = 0, Aᵀp = 0, ⟨p, q⟩ = 1;
//! - branch point of a symmetric (pitchfork) branch: the cubic coefficient
//!   c = ⅙⟨p, C(q, q, q) + 3B(q, h₂)⟩ of the reduced equation, where A h₂ = ⟨p, B(q,q)⟩q − B(q, q),
//!   ⟨p, h₂⟩ = 0; c < 0 is supercritical (the new branches exist where the old one is unstable);
//! - Hopf: the first Lyapunov coefficient
//!   l₁ = (1/2ω) Re[⟨p, C(q,q,q̄)⟩ − 2⟨p, B(q, A⁻¹B(q,q̄))⟩ + ⟨p, B(q̄, (2iω − A)⁻¹B(q,q))⟩]
//!   with A q = iωq, Aᵀp = −iωp, ⟨p, q⟩ = p̄ᵀq = 1; l₁ < 0 is supercritical;
//! - Bogdanov–Takens (§8.4): with A q₀ = 0, A q₁ = q₀, Aᵀp₁ = 0, Aᵀp₀ = p₁,
//!   ⟨p₀, q₀⟩ = ⟨p₁, q₁⟩ = 1, ⟨p₀, q₁⟩ = ⟨p₁, q₀⟩ = 0, the normal form ẇ₀ = w₁,
//!   ẇ₁ = β₁ + β₂w₀ + a w₀² + b w₀w₁ has a = ½⟨p₁, B(q₀, q₀)⟩, b = ⟨p₀, B(q₀, q₀)⟩ + ⟨p₁, B(q₀, q₁)⟩.

use crate::field::{FieldError, VectorField};
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

fn error(message: &str) -> FieldError {
    FieldError(message.to_string())
}

/// Right and left null vectors of a (nearly) singular real matrix, normalized |q| = 1,
/// ⟨p, q⟩ = 1.
fn null_vectors(a: &DMatrix<f64>) -> Result<(DVector<f64>, DVector<f64>), FieldError> {
    let svd = a.clone().svd(true, true);
    let (u, v_t) = (
        svd.u.ok_or(error("no SVD"))?,
        svd.v_t.ok_or(error("no SVD"))?,
    );
    let k = svd.singular_values.imin();
    let q: DVector<f64> = v_t.row(k).transpose();
    let p: DVector<f64> = u.column(k).into();
    let pq = p.dot(&q);
    if pq.abs() < 1e-12 {
        return Err(error("the zero eigenvalue is not simple (⟨p, q⟩ = 0)"));
    }
    Ok((q, p / pq))
}

/// The fold coefficient a = ½⟨p, B(q, q)⟩.
pub fn fold<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    jx: &DMatrix<f64>,
) -> Result<f64, FieldError> {
    let (q, pl) = null_vectors(jx)?;
    let b = field.hessian_product(x, p, q.as_slice(), q.as_slice())?;
    Ok(0.5 * pl.dot(&b))
}

/// The cubic coefficient at a branch point of a symmetric branch, with "supercritical" or
/// "subcritical" — or the quadratic coefficient and "transcritical" when ⟨p, B(q, q)⟩ ≠ 0.
pub fn pitchfork<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    jx: &DMatrix<f64>,
) -> Result<(f64, Option<String>), FieldError> {
    let n = jx.nrows();
    let (q, pl) = null_vectors(jx)?;
    let bqq = field.hessian_product(x, p, q.as_slice(), q.as_slice())?;
    let quadratic = pl.dot(&bqq);
    let scale = 1.0 + bqq.amax();
    if quadratic.abs() > 1e-6 * scale {
        return Ok((0.5 * quadratic, Some("transcritical".into())));
    }
    // Bordered solve of A h = ⟨p,B(q,q)⟩ q − B(q,q) with ⟨p, h⟩ = 0.
    let mut bordered = DMatrix::zeros(n + 1, n + 1);
    bordered.view_mut((0, 0), (n, n)).copy_from(jx);
    bordered.view_mut((0, n), (n, 1)).copy_from(&q);
    bordered.view_mut((n, 0), (1, n)).copy_from(&pl.transpose());
    let mut rhs = DVector::zeros(n + 1);
    rhs.rows_mut(0, n).copy_from(&(&q * quadratic - &bqq));
    let h = bordered
        .lu()
        .solve(&rhs)
        .ok_or(error("singular bordered system at the branch point"))?;
    let h2: DVector<f64> = h.rows(0, n).into();
    let cqqq = field.third_derivative(x, p, q.as_slice(), q.as_slice(), q.as_slice())?;
    let bqh = field.hessian_product(x, p, q.as_slice(), h2.as_slice())?;
    let c = pl.dot(&(cqqq + bqh * 3.0)) / 6.0;
    let kind = if c < 0.0 {
        "supercritical"
    } else {
        "subcritical"
    };
    Ok((c, Some(kind.into())))
}

/// B(u, v) for complex vectors, from the real bilinear form.
fn b_complex<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    u: &DVector<C64>,
    v: &DVector<C64>,
) -> Result<DVector<C64>, FieldError> {
    let (ur, ui) = (u.map(|z| z.re), u.map(|z| z.im));
    let (vr, vi) = (v.map(|z| z.re), v.map(|z| z.im));
    let b = |a: &DVector<f64>, c: &DVector<f64>| {
        field.hessian_product(x, p, a.as_slice(), c.as_slice())
    };
    let re = b(&ur, &vr)? - b(&ui, &vi)?;
    let im = b(&ur, &vi)? + b(&ui, &vr)?;
    Ok(re.zip_map(&im, C64::new))
}

/// C(u, v, w) for complex vectors, from the real trilinear form.
fn c_complex<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    u: &DVector<C64>,
    v: &DVector<C64>,
    w: &DVector<C64>,
) -> Result<DVector<C64>, FieldError> {
    let parts = |z: &DVector<C64>| [z.map(|c| c.re), z.map(|c| c.im)];
    let (us, vs, ws) = (parts(u), parts(v), parts(w));
    let n = x.len();
    let mut out = DVector::from_element(n, C64::new(0.0, 0.0));
    // Expand Π (a_r + i a_i) over the three arguments.
    for (a, ua) in us.iter().enumerate() {
        for (b, vb) in vs.iter().enumerate() {
            for (c, wc) in ws.iter().enumerate() {
                let term =
                    field.third_derivative(x, p, ua.as_slice(), vb.as_slice(), wc.as_slice())?;
                let factor = C64::i().powi((a + b + c) as i32);
                out += term.map(|t| factor * t);
            }
        }
    }
    Ok(out)
}

/// The first Lyapunov coefficient l₁ at a Hopf point with eigenvalues ±iω.
pub fn hopf<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    jx: &DMatrix<f64>,
    omega: f64,
) -> Result<f64, FieldError> {
    let n = jx.nrows();
    if omega.is_nan() || omega <= 0.0 {
        return Err(error("the Hopf frequency must be positive"));
    }
    let a: DMatrix<C64> = jx.map(|v| C64::new(v, 0.0));
    let iw = C64::new(0.0, omega);
    let shifted = &a - DMatrix::<C64>::identity(n, n) * iw;
    let svd = shifted.svd(true, true);
    let (u, v_t) = (
        svd.u.ok_or(error("no SVD"))?,
        svd.v_t.ok_or(error("no SVD"))?,
    );
    let k = svd.singular_values.imin();
    let q: DVector<C64> = v_t.row(k).adjoint();
    let mut pl: DVector<C64> = u.column(k).into();
    let pq = pl.dotc(&q);
    if pq.norm() < 1e-12 {
        return Err(error("the Hopf eigenvalue is not simple"));
    }
    pl /= pq.conj();
    let qb = q.map(|z| z.conj());
    let bqqb = b_complex(field, x, p, &q, &qb)?;
    let bqq = b_complex(field, x, p, &q, &q)?;
    let s1 = a
        .clone()
        .lu()
        .solve(&bqqb)
        .ok_or(error("A is singular at the Hopf point"))?;
    let two_iw = DMatrix::<C64>::identity(n, n) * (iw * 2.0) - &a;
    let s2 = two_iw
        .lu()
        .solve(&bqq)
        .ok_or(error("2iω is an eigenvalue at the Hopf point"))?;
    let c = c_complex(field, x, p, &q, &q, &qb)?;
    let total = pl.dotc(&c) - pl.dotc(&b_complex(field, x, p, &q, &s1)?) * 2.0
        + pl.dotc(&b_complex(field, x, p, &qb, &s2)?);
    Ok(total.re / (2.0 * omega))
}

/// The Bogdanov–Takens coefficients (a, b), oriented so that a ≥ 0 (q₀ → −q₀ changes the sign
/// of both; the sign of ab is the invariant that sets the type of the point).
pub fn bogdanov_takens<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    jx: &DMatrix<f64>,
) -> Result<(f64, f64), FieldError> {
    let n = jx.nrows();
    let svd = jx.clone().svd(true, true);
    let (u, v_t) = (
        svd.u.ok_or(error("no SVD"))?,
        svd.v_t.ok_or(error("no SVD"))?,
    );
    let k = svd.singular_values.imin();
    let q0: DVector<f64> = v_t.row(k).transpose();
    let p1: DVector<f64> = u.column(k).into();
    // Generalized eigenvectors by bordered solves: A q₁ = q₀ with ⟨q₀, q₁⟩ = 0, and
    // Aᵀp₀ = p₁ with ⟨p₁, p₀⟩ = 0 (solvable because ⟨p₁, q₀⟩ = 0 at the point).
    let solve =
        |a: &DMatrix<f64>, border: &DVector<f64>, row: &DVector<f64>, rhs: &DVector<f64>| {
            let mut m = DMatrix::zeros(n + 1, n + 1);
            m.view_mut((0, 0), (n, n)).copy_from(a);
            m.view_mut((0, n), (n, 1)).copy_from(border);
            m.view_mut((n, 0), (1, n)).copy_from(&row.transpose());
            let mut r = DVector::zeros(n + 1);
            r.rows_mut(0, n).copy_from(rhs);
            m.lu()
                .solve(&r)
                .map(|s| DVector::from(s.rows(0, n)))
                .ok_or(error(
                    "the zero eigenvalue is not double (singular bordered system)",
                ))
        };
    let q1 = solve(jx, &p1, &q0, &q0)?;
    let p0 = solve(&jx.transpose(), &q0, &p1, &p1)?;
    let scale = p1.dot(&q1);
    if scale.abs() < 1e-12 {
        return Err(error(
            "the Jordan chain of the double zero eigenvalue is degenerate",
        ));
    }
    let (p1, p0) = (p1 / scale, p0 / scale);
    let p0 = &p0 - &p1 * p0.dot(&q1);
    let b00 = field.hessian_product(x, p, q0.as_slice(), q0.as_slice())?;
    let b01 = field.hessian_product(x, p, q0.as_slice(), q1.as_slice())?;
    let a = 0.5 * p1.dot(&b00);
    let b = p0.dot(&b00) + p1.dot(&b01);
    Ok(if a < 0.0 { (-a, -b) } else { (a, b) })
}
