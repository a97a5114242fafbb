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
//!
//! Every coefficient comes with an estimate of its error ([`Estimate`]). Where B and C are
//! differences of the Jacobian (the default of [`VectorField`]), the coefficient is computed
//! twice, with the difference steps doubled the second time, and the change is the estimate
//! (three times the truncation error of the first, plus rounding); where they are exact, it is
//! the rounding of the terms the coefficient sums. A coefficient not larger than its error
//! decides nothing: its criticality is "undetermined".

use crate::eigen;
use crate::field::{self, FieldError, VectorField};
use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

type C64 = Complex<f64>;

fn error(message: &str) -> FieldError {
    FieldError(message.to_string())
}

/// A computed coefficient and an estimate of its absolute error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    pub value: f64,
    pub error: f64,
}

impl Estimate {
    /// Whether the sign of the value is known: |value| > error.
    pub fn decided(&self) -> bool {
        self.value.abs() > self.error
    }

    /// `negative` where the value is negative, `positive` where positive, and "undetermined"
    /// where the error could change its sign.
    pub fn sign_name<'a>(&self, negative: &'a str, positive: &'a str) -> &'a str {
        if !self.decided() {
            "undetermined"
        } else if self.value < 0.0 {
            negative
        } else {
            positive
        }
    }
}

/// The multilinear forms B = D²f and C = D³f at a point, exact or by differences with a given
/// step factor, and a bound on what rounding leaves of the differences.
struct Forms<'a, F: VectorField + ?Sized> {
    field: &'a F,
    x: &'a [f64],
    p: &'a [f64],
    /// 1 for the field's own forms; otherwise the factor applied to the difference steps.
    step: f64,
    /// For differences: the resolution of B and of C per unit of their arguments' norms —
    /// about ε‖f_x‖/h, and that over the outer step again for C. A second derivative smaller
    /// than this is lost in rounding, whatever the step, and no comparison of two steps sees
    /// it: a term 1e-18 added to an entry −1 of the Jacobian leaves it −1 at both.
    resolution: Option<(f64, f64)>,
    /// The sum of the bounds of the forms evaluated so far.
    noise: std::cell::Cell<f64>,
}

impl<F: VectorField + ?Sized> Forms<'_, F> {
    /// The rounding bound accumulated since the last call, cleared.
    fn take_noise(&self) -> f64 {
        self.noise.replace(0.0)
    }

    fn add_noise(&self, per_unit: f64, norms: &[&[f64]]) {
        let product: f64 = norms
            .iter()
            .map(|v| v.iter().map(|a| a * a).sum::<f64>().sqrt())
            .product();
        self.noise.set(self.noise.get() + per_unit * product);
    }

    fn b(&self, u: &[f64], v: &[f64]) -> Result<DVector<f64>, FieldError> {
        if let Some((b, _)) = self.resolution {
            self.add_noise(b, &[u, v]);
        }
        if self.step == 1.0 {
            self.field.hessian_product(self.x, self.p, u, v)
        } else {
            field::hessian_by_differences(self.field, self.x, self.p, u, v, self.step)
        }
    }

    fn c(&self, u: &[f64], v: &[f64], w: &[f64]) -> Result<DVector<f64>, FieldError> {
        if let Some((_, c)) = self.resolution {
            self.add_noise(c, &[u, v, w]);
        }
        if self.step == 1.0 {
            self.field.third_derivative(self.x, self.p, u, v, w)
        } else {
            field::third_by_differences(self.field, self.x, self.p, u, v, w, self.step)
        }
    }

    /// B(u, v) for complex vectors, from the real bilinear form.
    fn b_complex(&self, u: &DVector<C64>, v: &DVector<C64>) -> Result<DVector<C64>, FieldError> {
        let (ur, ui) = (u.map(|z| z.re), u.map(|z| z.im));
        let (vr, vi) = (v.map(|z| z.re), v.map(|z| z.im));
        let b = |a: &DVector<f64>, c: &DVector<f64>| self.b(a.as_slice(), c.as_slice());
        let re = b(&ur, &vr)? - b(&ui, &vi)?;
        let im = b(&ur, &vi)? + b(&ui, &vr)?;
        Ok(re.zip_map(&im, C64::new))
    }

    /// C(u, v, w) for complex vectors, from the real trilinear form.
    fn c_complex(
        &self,
        u: &DVector<C64>,
        v: &DVector<C64>,
        w: &DVector<C64>,
    ) -> Result<DVector<C64>, FieldError> {
        let parts = |z: &DVector<C64>| [z.map(|c| c.re), z.map(|c| c.im)];
        let (us, vs, ws) = (parts(u), parts(v), parts(w));
        let mut out = DVector::from_element(self.x.len(), C64::new(0.0, 0.0));
        // Expand Π (a_r + i a_i) over the three arguments.
        for (a, ua) in us.iter().enumerate() {
            for (b, vb) in vs.iter().enumerate() {
                for (c, wc) in ws.iter().enumerate() {
                    let term = self.c(ua.as_slice(), vb.as_slice(), wc.as_slice())?;
                    let factor = C64::i().powi((a + b + c) as i32);
                    out += term.map(|t| factor * t);
                }
            }
        }
        Ok(out)
    }
}

/// Coefficients as computed once: each value with the size of the terms it sums (for the
/// rounding of the sum) and the bound on what the differences lost (see `Forms`), both in the
/// units of the value.
type Terms = Vec<(f64, f64, f64)>;

/// The coefficients `compute` gives, each with its error estimate (module documentation):
/// where B and C are differences, the change with the steps doubled plus the bound on what
/// rounding hides from both; the rounding of the sum in any case.
fn estimate<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    jx: &DMatrix<f64>,
    compute: impl Fn(&Forms<F>) -> Result<Terms, FieldError>,
) -> Result<Vec<Estimate>, FieldError> {
    let exact = field.exact_higher_derivatives();
    let resolution = (!exact).then(|| {
        let scale = 1.0 + x.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        let b = 8.0 * f64::EPSILON * jx.amax() / (field::HESSIAN_STEP * scale);
        (b, b / (field::THIRD_STEP * scale))
    });
    let forms = |step| Forms {
        field,
        x,
        p,
        step,
        resolution,
        noise: std::cell::Cell::new(0.0),
    };
    let first = compute(&forms(1.0))?;
    let second = if exact {
        None
    } else {
        Some(compute(&forms(2.0))?)
    };
    let rounding = 64.0 * f64::EPSILON * (x.len().max(1) as f64);
    Ok(first
        .iter()
        .enumerate()
        .map(|(k, &(value, size, lost))| {
            let differences = second.as_ref().map_or(0.0, |s| (s[k].0 - value).abs());
            Estimate {
                value,
                error: differences + rounding * size + lost,
            }
        })
        .collect())
}

/// Σ |pᵢ| times the noise the forms met, with a margin of 3 for what the formula does to it
/// (solves with the Jacobian, sums of several forms): the bound `lost` of a coefficient
/// ⟨p, …⟩ times `factor`.
fn lost<F: VectorField + ?Sized>(forms: &Forms<F>, p: f64, factor: f64) -> f64 {
    3.0 * factor * p * forms.take_noise()
}

/// Σ |aᵢ bᵢ|: the size of the terms of a dot product.
fn size(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    a.iter().zip(b.iter()).map(|(x, y)| (x * y).abs()).sum()
}

fn size_complex(a: &DVector<C64>, b: &DVector<C64>) -> f64 {
    a.iter().zip(b.iter()).map(|(x, y)| (x * y).norm()).sum()
}

/// Right and left null vectors of a (nearly) singular real matrix, normalized |q| = 1,
/// ⟨p, q⟩ = 1, and q oriented so that its largest entry in magnitude (the first of equal
/// ones) is positive: the sign of a fold's coefficient is then the same for the same matrix
/// whatever the SVD's own orientation.
fn null_vectors(a: &DMatrix<f64>) -> Result<(DVector<f64>, DVector<f64>), FieldError> {
    let svd = eigen::svd(a.clone()).map_err(|e| FieldError(e.0))?;
    let (u, v_t) = (
        svd.u.ok_or(error("no SVD"))?,
        svd.v_t.ok_or(error("no SVD"))?,
    );
    let k = svd.singular_values.imin();
    let mut q: DVector<f64> = v_t.row(k).transpose();
    if q[q.iamax()] < 0.0 {
        q = -q;
    }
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
) -> Result<Estimate, FieldError> {
    let (q, pl) = null_vectors(jx)?;
    let a = estimate(field, x, p, jx, |forms| {
        let b = forms.b(q.as_slice(), q.as_slice())?;
        Ok(vec![(
            0.5 * pl.dot(&b),
            0.5 * size(&pl, &b),
            lost(forms, pl.lp_norm(1), 0.5),
        )])
    })?;
    Ok(a[0])
}

/// The cubic coefficient at a branch point of a symmetric branch, with "supercritical" or
/// "subcritical" ("undetermined" where it is not larger than its error) — or the quadratic
/// coefficient and "transcritical" when ⟨p, B(q, q)⟩ is clearly not zero.
pub fn pitchfork<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    jx: &DMatrix<f64>,
) -> Result<(Estimate, String), FieldError> {
    let n = jx.nrows();
    let (q, pl) = null_vectors(jx)?;
    let quadratic = estimate(field, x, p, jx, |forms| {
        let bqq = forms.b(q.as_slice(), q.as_slice())?;
        Ok(vec![
            (
                pl.dot(&bqq),
                size(&pl, &bqq),
                lost(forms, pl.lp_norm(1), 1.0),
            ),
            (bqq.amax(), 0.0, 0.0),
        ])
    })?;
    let (quadratic, scale) = (quadratic[0], 1.0 + quadratic[1].value);
    if quadratic.value.abs() > (10.0 * quadratic.error).max(1e-6 * scale) {
        let half = Estimate {
            value: 0.5 * quadratic.value,
            error: 0.5 * quadratic.error,
        };
        return Ok((half, "transcritical".into()));
    }
    let cubic = estimate(field, x, p, jx, |forms| {
        let bqq = forms.b(q.as_slice(), q.as_slice())?;
        // Bordered solve of A h = ⟨p,B(q,q)⟩ q − B(q,q) with ⟨p, h⟩ = 0.
        let mut bordered = DMatrix::zeros(n + 1, n + 1);
        bordered.view_mut((0, 0), (n, n)).copy_from(jx);
        bordered.view_mut((0, n), (n, 1)).copy_from(&q);
        bordered.view_mut((n, 0), (1, n)).copy_from(&pl.transpose());
        let mut rhs = DVector::zeros(n + 1);
        rhs.rows_mut(0, n).copy_from(&(&q * pl.dot(&bqq) - &bqq));
        let h = bordered
            .lu()
            .solve(&rhs)
            .ok_or(error("singular bordered system at the branch point"))?;
        let h2: DVector<f64> = h.rows(0, n).into();
        let cqqq = forms.c(q.as_slice(), q.as_slice(), q.as_slice())?;
        let bqh = forms.b(q.as_slice(), h2.as_slice())?;
        let sum = cqqq + bqh * 3.0;
        Ok(vec![(
            pl.dot(&sum) / 6.0,
            size(&pl, &sum) / 6.0,
            lost(forms, pl.lp_norm(1), 3.0 / 6.0),
        )])
    })?[0];
    let kind = cubic.sign_name("supercritical", "subcritical").to_string();
    Ok((cubic, kind))
}

/// The eigenvectors of a Hopf pair: A q = iωq, Aᵀp = −iωp, ⟨p, q⟩ = 1.
pub(crate) fn hopf_vectors(
    jx: &DMatrix<f64>,
    omega: f64,
) -> Result<(DVector<C64>, DVector<C64>), FieldError> {
    let n = jx.nrows();
    if omega.is_nan() || omega <= 0.0 {
        return Err(error("the Hopf frequency must be positive"));
    }
    let a: DMatrix<C64> = jx.map(|v| C64::new(v, 0.0));
    let shifted = &a - DMatrix::<C64>::identity(n, n) * C64::new(0.0, omega);
    let svd = eigen::svd(shifted).map_err(|e| FieldError(e.0))?;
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
    Ok((q, pl))
}

/// l₁, the size of its terms and what differences may have lost of it, from the forms given.
fn lyapunov<F: VectorField + ?Sized>(
    forms: &Forms<F>,
    jx: &DMatrix<f64>,
    omega: f64,
    (q, pl): (&DVector<C64>, &DVector<C64>),
) -> Result<(f64, f64, f64), FieldError> {
    let n = jx.nrows();
    let a: DMatrix<C64> = jx.map(|v| C64::new(v, 0.0));
    let iw = C64::new(0.0, omega);
    let qb = q.map(|z| z.conj());
    let bqqb = forms.b_complex(q, &qb)?;
    let bqq = forms.b_complex(q, q)?;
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
    let c = forms.c_complex(q, q, &qb)?;
    let b1 = forms.b_complex(q, &s1)?;
    let b2 = forms.b_complex(&qb, &s2)?;
    let conj = pl.map(|z| z.conj());
    let total = pl.dotc(&c) - pl.dotc(&b1) * 2.0 + pl.dotc(&b2);
    let terms = size_complex(&conj, &c) + 2.0 * size_complex(&conj, &b1) + size_complex(&conj, &b2);
    let p1: f64 = pl.iter().map(|z| z.norm()).sum();
    Ok((
        total.re / (2.0 * omega),
        terms / (2.0 * omega),
        lost(forms, p1, 1.0 / (2.0 * omega)),
    ))
}

/// The first Lyapunov coefficient l₁ at a Hopf point with eigenvalues ±iω, with its error.
pub fn hopf<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    jx: &DMatrix<f64>,
    omega: f64,
) -> Result<Estimate, FieldError> {
    let (q, pl) = hopf_vectors(jx, omega)?;
    Ok(estimate(field, x, p, jx, |forms| {
        Ok(vec![lyapunov(forms, jx, omega, (&q, &pl))?])
    })?[0])
}

/// l₁ alone, from the field's own forms (the test function of generalized Hopf points, at
/// every point of a Hopf curve).
pub fn first_lyapunov<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    jx: &DMatrix<f64>,
    omega: f64,
) -> Result<f64, FieldError> {
    let (q, pl) = hopf_vectors(jx, omega)?;
    let forms = Forms {
        field,
        x,
        p,
        step: 1.0,
        resolution: None,
        noise: std::cell::Cell::new(0.0),
    };
    Ok(lyapunov(&forms, jx, omega, (&q, &pl))?.0)
}

/// The Bogdanov–Takens coefficients (a, b), oriented so that a ≥ 0 (q₀ → −q₀ changes the sign
/// of both; the sign of ab is the invariant that sets the type of the point).
pub fn bogdanov_takens<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    jx: &DMatrix<f64>,
) -> Result<(Estimate, Estimate), FieldError> {
    let n = jx.nrows();
    let svd = eigen::svd(jx.clone()).map_err(|e| FieldError(e.0))?;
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
    let ab = estimate(field, x, p, jx, |forms| {
        let b00 = forms.b(q0.as_slice(), q0.as_slice())?;
        let b01 = forms.b(q0.as_slice(), q1.as_slice())?;
        let noise = forms.take_noise();
        Ok(vec![
            (
                0.5 * p1.dot(&b00),
                0.5 * size(&p1, &b00),
                1.5 * p1.lp_norm(1) * noise,
            ),
            (
                p0.dot(&b00) + p1.dot(&b01),
                size(&p0, &b00) + size(&p1, &b01),
                3.0 * (p0.lp_norm(1) + p1.lp_norm(1)) * noise,
            ),
        ])
    })?;
    let (a, b) = (ab[0], ab[1]);
    let flip = |e: Estimate| Estimate {
        value: -e.value,
        error: e.error,
    };
    Ok(if a.value < 0.0 {
        (flip(a), flip(b))
    } else {
        (a, b)
    })
}
