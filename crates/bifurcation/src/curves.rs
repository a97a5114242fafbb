//! Two-parameter continuation of folds, branch points and Hopf points, with the codimension-two
//! points on them.
//!
//! Every curve uses a minimally augmented system (Govaerts; Kuznetsov §10.2): with A = f_x and
//! bordering vectors b, c, the scalar g of [A − iωI b; cᴴ 0] (v, g) = (0, 1) vanishes exactly
//! where A − iωI is singular. b and c are the left and right null vectors at the previous
//! point, which keeps the bordered matrix well conditioned.
//!
//! - A fold curve solves f(x, μ₁, μ₂) = 0, g = 0 (ω = 0) for (x, μ₁, μ₂).
//! - A Hopf curve solves f = 0, Re g = Im g = 0 for (x, μ₁, μ₂, ω) (BifurcationKit's form).
//! - A branch point of a branch that persists for all parameters (the symmetric branch of a
//!   pitchfork, such as the trivial equilibrium of a Z₂-symmetric system) is a singular point of
//!   {f = 0, g = 0}. It is regularized with an unfolding unknown a and a slice: f + a b = 0,
//!   g = 0, ⟨c, x − x_prev⟩ = 0 for (x, μ₁, μ₂, a), whose Jacobian is regular there; its
//!   solutions have a = 0, which every point reports.
//!
//! The derivative of g is −wᴴ(∂A/∂z)v with the null vectors v, w of the bordered system and its
//! adjoint. Both (∂A/∂x)v and (∂A/∂μ)v are derivatives along v, of f_x and of f_μ:
//! [`VectorField::jacobians_along`] gives them (exact for the generated models, central
//! differences of the exact first derivatives for fields written by hand; one more for the
//! imaginary part of v on a Hopf curve). The residual tolerance, not this Jacobian, sets the
//! accuracy of the points.
//!
//! Codimension-two points are zeros of test functions between consecutive points, located on
//! the arclength like the special points of equilibria (MATCONT's test functions):
//! - on a fold curve: cusp CP, ⟨w, B(v, v)⟩ = 0; Bogdanov–Takens BT, ⟨w, v⟩ = 0 (the zero
//!   eigenvalue becomes double); zero-Hopf ZH, Π (λᵢ + λⱼ) = 0 over the other eigenvalues;
//! - on a Hopf curve: BT, ω = 0 (where the curve ends: beyond it the equilibrium is a neutral
//!   saddle); ZH, det A = 0; generalized Hopf GH, l₁ = 0; double Hopf HH, Π (λᵢ + λⱼ) = 0 over
//!   the eigenvalues other than ±iω.
//!
//! A zero of a sum test where the summed pair is real is a neutral saddle, not a bifurcation,
//! and is not reported.

use crate::continuation::driver::{self, AtBound, Problem};
use crate::eigen;
use crate::equilibria::{SpecialKind, StartError, sorted};
use crate::field::VectorField;
use crate::newton::{self, NewtonFailure, NewtonOptions};
use crate::normal_forms::{self, Estimate};
use crate::roots;
use crate::stability::{Classification, Stability};
use nalgebra::{Complex, ComplexField, DMatrix, DVector, Dyn, LU};
use serde::Serialize;

type C64 = Complex<f64>;

/// Which singularity the curve follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum CurveKind {
    /// Limit points (saddle-node bifurcations), LP.
    Fold,
    /// Branch points of a persistent (symmetric) branch, BP.
    BranchPoint,
    /// Hopf points, HB.
    Hopf,
}

impl CurveKind {
    /// The label of the curve's points, as AUTO-07p and MATCONT name them.
    pub fn label(self) -> &'static str {
        match self {
            CurveKind::Fold => "LP",
            CurveKind::BranchPoint => "BP",
            CurveKind::Hopf => "HB",
        }
    }

    /// The codimension-two points detected along curves of this kind, in the order of the
    /// test functions.
    fn detected(self) -> &'static [SpecialKind] {
        match self {
            CurveKind::Fold => &[SpecialKind::CP, SpecialKind::BT, SpecialKind::ZH],
            CurveKind::Hopf => &[
                SpecialKind::BT,
                SpecialKind::ZH,
                SpecialKind::GH,
                SpecialKind::HH,
            ],
            CurveKind::BranchPoint => &[],
        }
    }
}

/// Options of a curve continuation.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct CurveOptions {
    /// First arclength step; its sign picks the direction (along increasing second parameter).
    pub initial_step: f64,
    pub min_step: f64,
    pub max_step: f64,
    /// The box of the two parameters: the run stops on its boundary.
    pub bounds: [(f64, f64); 2],
    pub max_points: usize,
    pub newton: NewtonOptions,
    /// Detect and locate codimension-two points.
    pub detect_special_points: bool,
}

impl CurveOptions {
    /// Why these options cannot be used, if they cannot (as
    /// [`crate::ContinuationOptions::check`], with a box of two finite intervals).
    pub fn check(&self) -> Result<(), String> {
        crate::ContinuationOptions {
            initial_step: self.initial_step,
            min_step: self.min_step,
            max_step: self.max_step,
            max_points: self.max_points,
            ..Default::default()
        }
        .check()?;
        for (lo, hi) in self.bounds {
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(format!("the box side [{lo}, {hi}] is not an interval"));
            }
        }
        Ok(())
    }
}

impl Default for CurveOptions {
    fn default() -> CurveOptions {
        CurveOptions {
            initial_step: 0.01,
            min_step: 1e-8,
            max_step: 0.05,
            bounds: [(f64::NEG_INFINITY, f64::INFINITY); 2],
            max_points: 1000,
            newton: NewtonOptions::default(),
            detect_special_points: true,
        }
    }
}

/// A point of a bifurcation curve.
#[derive(Debug, Clone, Serialize)]
pub struct CurvePoint {
    pub state: Vec<f64>,
    /// The two free parameters.
    pub parameters: [f64; 2],
    /// The frequency ω of the critical pair ±iω on a Hopf curve.
    pub frequency: Option<f64>,
    /// Eigenvalues of ∂f/∂x as (re, im), sorted by decreasing real part.
    pub eigenvalues: Vec<(f64, f64)>,
    /// Number of eigenvalues with positive real part and on the imaginary axis (the critical
    /// ones are on it, so a curve point is never stable).
    pub unstable: usize,
    pub neutral: usize,
    pub stability: Stability,
    /// How far from the axis the eigenvalues counted on it may be (0 if none is).
    pub resolution: f64,
    /// The defining function |g| (zero to the tolerance) and, for branch points, |a|.
    pub residual: f64,
    /// Arclength from the first point, in (x, μ₁, μ₂).
    pub arclength: f64,
}

/// A codimension-two point located on a curve.
#[derive(Debug, Clone, Serialize)]
pub struct CurveSpecialPoint {
    pub kind: SpecialKind,
    pub point: CurvePoint,
    /// Normal-form coefficients where they are computed, with their error estimates: the cusp
    /// coefficient `c` at CP, the Bogdanov–Takens `a` and `b` at BT (oriented so that a > 0;
    /// the sign of ab is the type).
    pub coefficients: Vec<(String, Estimate)>,
    /// Where the point could not be located precisely, why.
    pub note: Option<String>,
}

/// How a curve ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum CurveEnd {
    /// It reached the boundary of the parameter box.
    Boundary,
    /// `max_points` points were computed.
    PointLimit,
    /// A Hopf curve reached a Bogdanov–Takens point, where ω = 0 and the Hopf points end.
    BogdanovTakens,
    /// The continuation could not go on: where and why.
    Failed(String),
}

/// A computed curve.
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    pub kind: CurveKind,
    pub indices: [usize; 2],
    pub points: Vec<CurvePoint>,
    pub special_points: Vec<CurveSpecialPoint>,
    pub end: CurveEnd,
}

impl Curve {
    /// The reason the curve stopped short, if it did.
    pub fn failure(&self) -> Option<&str> {
        match &self.end {
            CurveEnd::Failed(reason) => Some(reason),
            _ => None,
        }
    }
}

/// The continuation problem of a fold, branch-point or Hopf curve of `field` in the
/// parameters `indices`, the others held at `parameters`.
pub struct CurveContinuation<'a, F: VectorField + ?Sized> {
    pub field: &'a F,
    pub parameters: Vec<f64>,
    pub indices: [usize; 2],
    pub kind: CurveKind,
}

/// A corrected point, the system evaluated there, and the factorization of the corrector's
/// last step (of the system bordered by the direction of the arclength condition).
type Corrected = (DVector<f64>, Evaluated, Option<LU<f64, Dyn, Dyn>>);

/// f, f_x and the two columns of f_μ of the free parameters.
type Derivatives = (DVector<f64>, DMatrix<f64>, DMatrix<f64>);

/// The bordering vectors (real for folds and branch points) and the slice of branch points.
#[derive(Clone)]
struct Borders {
    b: DVector<C64>,
    c: DVector<C64>,
    x_prev: DVector<f64>,
}

/// The overlap |ψ·∂f/∂μ| (see `overlaps`) below which ∂f/∂μ is in the range of the Jacobian.
const SYMMETRY_TOLERANCE: f64 = 1e-6;

/// The defining system at a point: its m residuals and Jacobian rows (with one more, free row
/// for the caller's arclength condition), f_x and the null vectors.
#[derive(Clone)]
struct Evaluated {
    residual: DVector<f64>,
    jacobian: DMatrix<f64>,
    jx: DMatrix<f64>,
    v: DVector<C64>,
    w: DVector<C64>,
}

/// A converged point with its tangent and test functions.
#[derive(Clone)]
struct Solved {
    z: DVector<f64>,
    tangent: DVector<f64>,
    eval: Evaluated,
    eigenvalues: Vec<C64>,
    classification: Classification,
    tests: Vec<f64>,
    /// From the first point of the curve, over the state and the two parameters.
    arclength: f64,
}

/// The problem the driver continues: steps of one curve with its bordering vectors, the
/// curve they make, and its observer.
struct CurveStepper<'c, 'a, F: VectorField + ?Sized> {
    continuation: &'c CurveContinuation<'a, F>,
    options: &'c CurveOptions,
    borders: Borders,
    detect: bool,
    curve: Curve,
    observer: &'c mut dyn FnMut(&CurvePoint),
    /// The last point reported.
    last: Option<Solved>,
}

impl<F: VectorField + ?Sized> CurveStepper<'_, '_, F> {
    fn arclength(&self, from: &Solved, to: &Solved) -> f64 {
        let m = self.continuation.n() + 2;
        from.arclength + (to.z.rows(0, m) - from.z.rows(0, m)).norm()
    }
}

impl<F: VectorField + ?Sized> Problem for CurveStepper<'_, '_, F> {
    type Solved = Solved;

    fn position(&self, s: &Solved) -> DVector<f64> {
        s.z.clone()
    }

    fn tangent(&self, s: &Solved) -> DVector<f64> {
        s.tangent.clone()
    }

    fn step(&mut self, from: &Solved, ds: f64) -> Result<Solved, String> {
        let c = self.continuation;
        let corrected = c
            .correct(
                &from.z,
                &from.tangent,
                ds,
                &self.borders,
                &self.options.newton,
            )
            .map_err(|e| e.to_string())?;
        let mut next = c.solved(corrected, &from.tangent, self.detect)?;
        next.arclength = self.arclength(from, &next);
        Ok(next)
    }

    fn invalid(&mut self, s: &Solved) -> Option<String> {
        let c = self.continuation;
        c.not_a_branch_point(s)
            .map(|reason| format!("at {}: {reason}", c.at(&s.z)))
    }

    fn outside(&self, s: &Solved) -> bool {
        let n = self.continuation.n();
        let bounds = &self.options.bounds;
        !(0..2).all(|j| s.z[n + j] >= bounds[j].0 && s.z[n + j] <= bounds[j].1)
    }

    fn at_bound(&mut self, from: &Solved, next: &Solved) -> AtBound<Solved> {
        let c = self.continuation;
        match c.end_on_boundary(from, next, &self.borders, self.options, self.detect) {
            // A start on the boundary, stepping out: it is the end point already.
            Some(end) if (&end.z - &from.z).norm() <= 1e-12 * (1.0 + from.z.amax()) => {
                AtBound::Here
            }
            Some(mut end) => {
                end.arclength = self.arclength(from, &end);
                AtBound::Point(end)
            }
            None => AtBound::Failed(format!(
                "the point where the curve leaves the box after {} did not converge",
                c.at(&from.z)
            )),
        }
    }

    fn accepted(&mut self, from: &Solved, to: &mut Solved) -> Option<String> {
        let c = self.continuation;
        if self.detect
            && let Some(bt) = c.detect(from, to, &self.borders, &mut self.curve)
        {
            // A Hopf curve ends at its Bogdanov–Takens point.
            *to = bt;
            return Some("a Bogdanov–Takens point".into());
        }
        c.refresh(&to.z, &to.eval, &mut self.borders);
        None
    }

    fn report(&mut self, s: &Solved) {
        let point = self.continuation.point(s, s.arclength);
        (self.observer)(&point);
        self.curve.points.push(point);
        self.last = Some(s.clone());
    }
}

/// The bordered system [A b; cᴴ 0](v, g) = (0, 1) and its adjoint [A b; cᴴ 0]ᴴ(w, h) = (0, 1):
/// g, v and w.
fn bordered<T: ComplexField<RealField = f64> + Copy>(
    a: &DMatrix<T>,
    b: &DVector<T>,
    c: &DVector<T>,
) -> Option<(T, DVector<T>, DVector<T>)> {
    let n = a.nrows();
    let mut m = DMatrix::zeros(n + 1, n + 1);
    m.view_mut((0, 0), (n, n)).copy_from(a);
    m.view_mut((0, n), (n, 1)).copy_from(b);
    m.view_mut((n, 0), (1, n)).copy_from(&c.adjoint());
    let mut e = DVector::zeros(n + 1);
    e[n] = T::one();
    // One factorization for both: P M = L U, so M v = e is L U v = P e, and Mᴴ w = e is
    // Uᴴ Lᴴ (P w) = e.
    let (permutation, l, u) = m.lu().unpack();
    let mut right = e.clone();
    permutation.permute_rows(&mut right);
    l.solve_lower_triangular_with_diag_mut(&mut right, T::one());
    let mut left = e;
    if !u.solve_upper_triangular_mut(&mut right) || !u.ad_solve_upper_triangular_mut(&mut left) {
        return None;
    }
    l.ad_solve_lower_triangular_mut(&mut left);
    permutation.inv_permute_rows(&mut left);
    let finite = |v: &DVector<T>| v.iter().all(|z| z.is_finite());
    (finite(&right) && finite(&left))
        .then(|| (right[n], right.rows(0, n).into(), left.rows(0, n).into()))
}

fn real(v: &DVector<C64>) -> DVector<f64> {
    v.map(|z| z.re)
}

fn complex(v: &DVector<f64>) -> DVector<C64> {
    v.map(|x| C64::new(x, 0.0))
}

/// Π_{i<j} (λᵢ + λⱼ) over `eigenvalues`, the test function of a pair ±iω, and whether the
/// pair nearest to summing to zero is complex (a Hopf pair rather than a neutral saddle).
fn pair_sum_test(eigenvalues: &[C64]) -> (f64, bool) {
    let mut product = C64::new(1.0, 0.0);
    let mut nearest = (f64::INFINITY, false);
    for i in 0..eigenvalues.len() {
        for j in i + 1..eigenvalues.len() {
            let sum = eigenvalues[i] + eigenvalues[j];
            product *= sum;
            if sum.norm() < nearest.0 {
                let scale = 1.0 + eigenvalues[i].norm();
                nearest = (sum.norm(), eigenvalues[i].im.abs() > 1e-8 * scale);
            }
        }
    }
    (product.re, nearest.1)
}

/// The positions of the `count` eigenvalues nearest to `target` (and, for a complex target,
/// its conjugate).
fn nearest(eigenvalues: &[C64], target: C64, count: usize) -> Vec<usize> {
    let mut taken: Vec<usize> = Vec::with_capacity(count);
    for k in 0..count {
        let aim = if k % 2 == 0 { target } else { target.conj() };
        if let Some(i) = (0..eigenvalues.len())
            .filter(|i| !taken.contains(i))
            .min_by(|&i, &j| {
                (eigenvalues[i] - aim)
                    .norm()
                    .total_cmp(&(eigenvalues[j] - aim).norm())
            })
        {
            taken.push(i);
        }
    }
    taken
}

/// The eigenvalues without the `count` nearest to `target` (and, for a complex target, its
/// conjugate).
fn without_nearest(eigenvalues: &[C64], target: C64, count: usize) -> Vec<C64> {
    without(eigenvalues, &nearest(eigenvalues, target, count))
}

/// `values` without those at the positions `taken`.
fn without<T: Copy>(values: &[T], taken: &[usize]) -> Vec<T> {
    (0..values.len())
        .filter(|i| !taken.contains(i))
        .map(|i| values[i])
        .collect()
}

impl<'a, F: VectorField + ?Sized> CurveContinuation<'a, F> {
    fn n(&self) -> usize {
        self.field.dim()
    }

    /// Number of unknowns: x, the two parameters, and a (branch points) or ω (Hopf).
    fn unknowns(&self) -> usize {
        self.n() + 2 + usize::from(self.kind != CurveKind::Fold)
    }

    fn params(&self, z: &DVector<f64>) -> Vec<f64> {
        let n = self.n();
        let mut p = self.parameters.clone();
        p[self.indices[0]] = z[n];
        p[self.indices[1]] = z[n + 1];
        p
    }

    fn frequency(&self, z: &DVector<f64>) -> f64 {
        if self.kind == CurveKind::Hopf {
            z[self.n() + 2]
        } else {
            0.0
        }
    }

    /// f, f_x and the two columns of f_μ at (x, p).
    fn derivatives(&self, x: &[f64], p: &[f64]) -> Result<Derivatives, String> {
        let n = self.n();
        let mut f = vec![0.0; n];
        let mut jx = DMatrix::zeros(n, n);
        let mut jp = DMatrix::zeros(n, p.len());
        self.field
            .jacobians(x, p, &mut f, &mut jx, &mut jp)
            .map_err(|e| e.0)?;
        let jmu = DMatrix::from_columns(&[jp.column(self.indices[0]), jp.column(self.indices[1])]);
        Ok((DVector::from_vec(f), jx, jmu))
    }

    /// The row vectors wᵀ(∂f_x/∂v) and wᵀ(∂f_μ/∂v): the derivatives of the Jacobians along the
    /// real direction v, contracted with w (exact where the field has exact derivatives).
    fn along<T: ComplexField<RealField = f64> + Copy>(
        &self,
        x: &[f64],
        p: &[f64],
        v: &DVector<f64>,
        w: &DVector<T>,
    ) -> Result<(DVector<T>, DVector<T>), String> {
        let (djx, djp) = self
            .field
            .jacobians_along(x, p, v.as_slice())
            .map_err(|e| e.0)?;
        // Σᵢ wᵢ Dᵢₖ for each of the columns k.
        let contract = |d: &DMatrix<f64>, columns: &[usize]| {
            DVector::from_fn(columns.len(), |k, _| {
                w.iter()
                    .enumerate()
                    .fold(T::zero(), |sum, (i, wi)| sum + wi.scale(d[(i, columns[k])]))
            })
        };
        let all: Vec<usize> = (0..djx.ncols()).collect();
        let gx = contract(&djx, &all);
        let gmu = contract(&djp, &self.indices);
        Ok((gx, gmu))
    }

    /// The defining equations and their Jacobian at z.
    fn evaluate(&self, z: &DVector<f64>, borders: &Borders) -> Result<Evaluated, String> {
        let n = self.n();
        let m = self.unknowns() - 1;
        let p = self.params(z);
        let x = &z.as_slice()[..n];
        let (f, jx, jmu) = self.derivatives(x, &p)?;
        let mut residual = DVector::zeros(m + 1);
        let mut jacobian = DMatrix::zeros(m + 1, m + 1);
        residual.rows_mut(0, n).copy_from(&f);
        jacobian.view_mut((0, 0), (n, n)).copy_from(&jx);
        jacobian.view_mut((0, n), (n, 2)).copy_from(&jmu);
        let singular = || "singular bordered matrix".to_string();
        let (v, w) = if self.kind == CurveKind::Hopf {
            let omega = z[n + 2];
            let a = jx.map(|x| C64::new(x, 0.0)) - DMatrix::identity(n, n) * C64::new(0.0, omega);
            let (g, v, w) = bordered(&a, &borders.b, &borders.c).ok_or_else(singular)?;
            residual[n] = g.re;
            residual[n + 1] = g.im;
            // ∂g/∂z = −wᴴ(∂A/∂z)v with (∂A/∂z)v the derivative along v = v_r + i v_i.
            let wc = w.map(|z| z.conj());
            let (gx_re, gmu_re) = self.along(x, &p, &real(&v), &wc)?;
            let (gx_im, gmu_im) = self.along(x, &p, &v.map(|z| z.im), &wc)?;
            let i = C64::new(0.0, 1.0);
            let gx = -(gx_re + gx_im * i);
            let gmu = -(gmu_re + gmu_im * i);
            let gomega = C64::new(0.0, 1.0) * w.dotc(&v);
            for k in 0..n {
                jacobian[(n, k)] = gx[k].re;
                jacobian[(n + 1, k)] = gx[k].im;
            }
            for j in 0..2 {
                jacobian[(n, n + j)] = gmu[j].re;
                jacobian[(n + 1, n + j)] = gmu[j].im;
            }
            jacobian[(n, n + 2)] = gomega.re;
            jacobian[(n + 1, n + 2)] = gomega.im;
            (v, w)
        } else {
            let (b, c) = (real(&borders.b), real(&borders.c));
            let (g, v, w) = bordered(&jx, &b, &c).ok_or_else(singular)?;
            residual[n] = g;
            let (gx, gmu) = self.along(x, &p, &v, &w)?;
            for k in 0..n {
                jacobian[(n, k)] = -gx[k];
            }
            for j in 0..2 {
                jacobian[(n, n + j)] = -gmu[j];
            }
            if self.kind == CurveKind::BranchPoint {
                let a = z[n + 2];
                residual.rows_mut(0, n).axpy(a, &b, 1.0);
                jacobian.view_mut((0, n + 2), (n, 1)).copy_from(&b);
                residual[n + 1] = c.dot(&(z.rows(0, n) - &borders.x_prev));
                jacobian
                    .view_mut((n + 1, 0), (1, n))
                    .copy_from(&c.transpose());
            }
            (complex(&v), complex(&w))
        };
        Ok(Evaluated {
            residual,
            jacobian,
            jx,
            v,
            w,
        })
    }

    /// New borders from the null vectors at an accepted point.
    fn refresh(&self, z: &DVector<f64>, eval: &Evaluated, borders: &mut Borders) {
        if eval.v.norm() > 0.0 && eval.w.norm() > 0.0 {
            borders.c = eval.v.normalize();
            borders.b = eval.w.normalize();
        }
        borders.x_prev = z.rows(0, self.n()).into();
    }

    /// The unit tangent: the null vector of the Jacobian of the defining system (the first
    /// m rows of `jac`, whose last row is free), oriented along `previous`. `factored`, the
    /// corrector's last factorization with `previous` as its last row, gives it at the iterate
    /// before the solution without another factorization (a predictor needs no more).
    fn tangent(
        jac: &DMatrix<f64>,
        previous: &DVector<f64>,
        factored: Option<LU<f64, Dyn, Dyn>>,
    ) -> Option<DVector<f64>> {
        let m = jac.nrows() - 1;
        let mut e = DVector::zeros(m + 1);
        e[m] = 1.0;
        let lu = factored.unwrap_or_else(|| {
            let mut a = jac.clone();
            a.set_row(m, &previous.transpose());
            a.lu()
        });
        let t = lu.solve(&e)?.normalize();
        t.iter()
            .all(|x| x.is_finite())
            .then(|| if t.dot(previous) < 0.0 { -t } else { t })
    }

    /// Newton on the defining system with ⟨direction, z − from⟩ = s, from the predictor
    /// from + s·direction; the solution with the system evaluated there.
    fn correct(
        &self,
        from: &DVector<f64>,
        direction: &DVector<f64>,
        s: f64,
        borders: &Borders,
        options: &NewtonOptions,
    ) -> Result<Corrected, NewtonFailure> {
        let m = self.unknowns() - 1;
        let mut last: Option<Evaluated> = None;
        let result = newton::solve(
            |z| {
                let eval = self.evaluate(z, borders)?;
                let mut g = eval.residual.clone();
                g[m] = direction.dot(&(z - from)) - s;
                let mut j = eval.jacobian.clone();
                j.set_row(m, &direction.transpose());
                last = Some(eval);
                Ok((g, j))
            },
            from + direction * s,
            options,
        )?;
        // The last evaluation is at the solution.
        let eval = last.expect("Newton evaluates the system");
        Ok((result.solution, eval, result.factorization))
    }

    /// The point at z with its tangent (oriented along `previous`), eigenvalues and tests.
    fn solved(
        &self,
        (z, eval, factored): Corrected,
        previous: &DVector<f64>,
        detect: bool,
    ) -> Result<Solved, String> {
        let tangent = Self::tangent(&eval.jacobian, previous, factored)
            .ok_or("no tangent (singular Jacobian of the defining system)")?;
        let spectrum = eigen::eigenvalues(&eval.jx).map_err(|e| e.to_string())?;
        let classification = self.classify(&z, &spectrum);
        let eigenvalues = spectrum.eigenvalues;
        let tests = if detect {
            self.tests(&z, &eval, &eigenvalues)
        } else {
            Vec::new()
        };
        Ok(Solved {
            z,
            tangent,
            eval,
            eigenvalues,
            classification,
            tests,
            arclength: 0.0,
        })
    }

    /// The test functions of the codimension-two points (see the module documentation).
    fn tests(&self, z: &DVector<f64>, eval: &Evaluated, eigenvalues: &[C64]) -> Vec<f64> {
        let n = self.n();
        let x = &z.as_slice()[..n];
        let p = self.params(z);
        match self.kind {
            CurveKind::Fold => {
                let (v, w) = (real(&eval.v), real(&eval.w));
                let (nv, nw) = (v.norm(), w.norm());
                let cusp = self
                    .field
                    .hessian_product(x, &p, v.as_slice(), v.as_slice())
                    .map_or(f64::NAN, |b| w.dot(&b) / (nw * nv * nv));
                let bt = w.dot(&v) / (nw * nv);
                let zh = pair_sum_test(&without_nearest(eigenvalues, C64::new(0.0, 0.0), 1)).0;
                vec![cusp, bt, zh]
            }
            CurveKind::Hopf => {
                let omega = z[n + 2];
                let det = eigenvalues.iter().fold(C64::new(1.0, 0.0), |d, l| d * l).re;
                let l1 = normal_forms::first_lyapunov(self.field, x, &p, &eval.jx, omega)
                    .unwrap_or(f64::NAN);
                let rest = without_nearest(eigenvalues, C64::new(0.0, omega), 2);
                vec![omega, det, l1, pair_sum_test(&rest).0]
            }
            CurveKind::BranchPoint => Vec::new(),
        }
    }

    /// The stability of a curve point: its critical eigenvalues (the zero one of a fold or
    /// branch point, the pair ±iω of a Hopf point) are on the axis by the curve's definition,
    /// whatever rounding and Newton's tolerance leave of them; the others are classified as
    /// at any equilibrium.
    fn classify(&self, z: &DVector<f64>, spectrum: &crate::eigen::Spectrum) -> Classification {
        let (target, count) = match self.kind {
            CurveKind::Hopf => (C64::new(0.0, self.frequency(z)), 2),
            _ => (C64::new(0.0, 0.0), 1),
        };
        let taken = nearest(&spectrum.eigenvalues, target, count);
        let rest = crate::eigen::Spectrum {
            eigenvalues: without(&spectrum.eigenvalues, &taken),
            scales: without(&spectrum.scales, &taken),
        };
        let mut c = rest.classify();
        c.neutral += count;
        if c.stability == Stability::Stable {
            c.stability = Stability::Neutral;
        }
        c
    }

    fn point(&self, s: &Solved, arclength: f64) -> CurvePoint {
        let n = self.n();
        let c = s.classification;
        let residual = match self.kind {
            CurveKind::Fold => s.eval.residual[n].abs(),
            CurveKind::Hopf => s.eval.residual[n].hypot(s.eval.residual[n + 1]),
            CurveKind::BranchPoint => s.eval.residual[n].abs().max(s.z[n + 2].abs()),
        };
        CurvePoint {
            state: s.z.as_slice()[..n].to_vec(),
            parameters: [s.z[n], s.z[n + 1]],
            frequency: (self.kind == CurveKind::Hopf).then(|| s.z[n + 2]),
            eigenvalues: sorted(&s.eigenvalues),
            unstable: c.unstable,
            neutral: c.neutral,
            resolution: c.resolution,
            stability: c.stability,
            residual,
            arclength,
        }
    }

    /// Traces the curve from a singular point: the state `x` at the current parameter values
    /// (typically a special point found by a one-parameter run).
    pub fn run(&self, x: &[f64], options: &CurveOptions) -> Result<Curve, StartError> {
        self.run_with(x, options, &mut |_| {})
    }

    /// Like `run`; `observer` sees every point as it is computed.
    pub fn run_with(
        &self,
        x: &[f64],
        options: &CurveOptions,
        observer: &mut dyn FnMut(&CurvePoint),
    ) -> Result<Curve, StartError> {
        let n = self.n();
        let k = self.unknowns();
        let fail = |message: String| {
            StartError::NoEquilibrium(NewtonFailure::Evaluation {
                iteration: 0,
                message,
            })
        };
        options.check().map_err(StartError::Invalid)?;
        if x.len() != n || self.indices.iter().any(|&i| i >= self.parameters.len()) {
            return Err(StartError::Invalid(format!(
                "the start has {} states for a field of {n}, or a parameter index is out of range",
                x.len()
            )));
        }
        let mut z = DVector::zeros(k);
        z.rows_mut(0, n).copy_from_slice(x);
        z[n] = self.parameters[self.indices[0]];
        z[n + 1] = self.parameters[self.indices[1]];
        let mut borders = self.initial_borders(&mut z).map_err(fail)?;
        // Converge the start with the first parameter free (the second held).
        let mut e2 = DVector::zeros(k);
        e2[n + 1] = 1.0;
        let (z0, eval, _) = self
            .correct(&z, &e2, 0.0, &borders, &options.newton)
            .map_err(StartError::NoEquilibrium)?;
        let names = self.field.parameter_names();
        let start = [z0[n], z0[n + 1]];
        if self.kind == CurveKind::BranchPoint {
            let a = z0[n + 2];
            if a.abs() > 1e-8 * (1.0 + eval.jx.norm()) {
                return Err(StartError::NotSpecial {
                    message: format!(
                        "the start is not a branch point: the nearest solution of the \
                         branch-point system has its unfolding term a = {a:.3e}, not 0"
                    ),
                    start,
                });
            }
            let overlaps = self.overlaps(&z0, &eval)?;
            if overlaps[0] > SYMMETRY_TOLERANCE {
                let name = &names[self.indices[0]];
                return Err(StartError::NotSpecial {
                    message: format!(
                        "the start is not a branch point: ∂f/∂{name} is not in the range of the \
                         Jacobian at the point Newton finds (there it is a fold; trace it as one, \
                         LP)"
                    ),
                    start,
                });
            }
            if overlaps[1] > SYMMETRY_TOLERANCE {
                return Err(StartError::SymmetryBroken {
                    parameter: names[self.indices[1]].clone(),
                    value: z0[n + 1],
                    start,
                });
            }
        }
        if self.kind == CurveKind::Fold && self.overlaps(&z0, &eval)?[0] <= SYMMETRY_TOLERANCE {
            let name = &names[self.indices[0]];
            return Err(StartError::NotSpecial {
                message: format!(
                    "the start is a branch point, not a fold: ∂f/∂{name} is in the range of the \
                     Jacobian there (at a fold it is not), so the curve from it is a branch-point \
                     curve; trace it as one (BP)"
                ),
                start,
            });
        }
        self.refresh(&z0, &eval, &mut borders);
        let mut direction = DVector::zeros(k);
        direction[n + 1] = options.initial_step.signum();
        let detect = options.detect_special_points && !self.kind.detected().is_empty();
        let current = self
            .solved((z0, eval, None), &direction, detect)
            .map_err(|m| fail(format!("at the start: {m}")))?;
        let mut stepper = CurveStepper {
            continuation: self,
            options,
            borders,
            detect,
            curve: Curve {
                kind: self.kind,
                indices: self.indices,
                points: Vec::new(),
                special_points: Vec::new(),
                end: CurveEnd::PointLimit,
            },
            observer,
            last: None,
        };
        let steps = driver::Steps {
            initial: options.initial_step,
            min: options.min_step,
            max: options.max_step,
            max_points: options.max_points,
        };
        let end = driver::run(&mut stepper, current, &steps);
        let at = stepper
            .last
            .as_ref()
            .map_or(String::new(), |s| self.at(&s.z));
        let mut curve = stepper.curve;
        curve.end = match end {
            driver::End::Bound => CurveEnd::Boundary,
            driver::End::PointLimit => CurveEnd::PointLimit,
            driver::End::Stopped(_) => CurveEnd::BogdanovTakens,
            driver::End::Invalid(reason) => CurveEnd::Failed(reason),
            driver::End::StepTooSmall(reason) | driver::End::Stalled(reason) => {
                CurveEnd::Failed(format!("at {at}: {reason}"))
            }
        };
        Ok(curve)
    }

    /// The two parameters of a point, for messages.
    fn at(&self, z: &DVector<f64>) -> String {
        let n = self.n();
        let number = crate::text::number;
        format!("({}, {})", number(z[n]), number(z[n + 1]))
    }

    /// A branch point of a one-parameter family persists in a second parameter only if that
    /// parameter keeps the symmetry behind it: the left null vector ψ of f_x must stay
    /// orthogonal to ∂f/∂μ for both parameters (otherwise the point is a fold in that
    /// parameter, and moving it unfolds the pitchfork into a fold with a cusp). At a fold it
    /// is not orthogonal for the free parameter. These are the overlaps |ψ·∂f/∂μⱼ|, relative
    /// to |ψ| and to |∂f/∂μⱼ| or, where that is zero to rounding, the Jacobian's size.
    fn overlaps(&self, z: &DVector<f64>, eval: &Evaluated) -> Result<[f64; 2], StartError> {
        let n = self.n();
        let p = self.params(z);
        let (_, _, jmu) = self
            .derivatives(&z.as_slice()[..n], &p)
            .map_err(StartError::Invalid)?;
        let psi = real(&eval.w);
        let floor = 1e-4 * (1.0 + eval.jx.norm());
        Ok([0, 1].map(|j| {
            let column: DVector<f64> = jmu.column(j).into();
            psi.dot(&column).abs() / (psi.norm() * column.norm().max(floor))
        }))
    }

    /// Why a point of a branch-point curve is not one, if it is not: its unfolding term a and
    /// f itself must vanish (to 1e-8 of the Jacobian's size), or the point is no equilibrium.
    fn not_a_branch_point(&self, s: &Solved) -> Option<String> {
        if self.kind != CurveKind::BranchPoint {
            return None;
        }
        let n = self.n();
        let a = s.z[n + 2];
        let tolerance = 1e-8 * (1.0 + s.eval.jx.norm());
        (a.abs() > tolerance).then(|| {
            format!(
                "the branch-point system's unfolding term is a = {a:.3e}, not 0: the points are no \
                 longer equilibria, so the branch point does not persist here (a parameter \
                 breaks the symmetry behind it; trace the fold curve instead)"
            )
        })
    }

    /// Bordering vectors from the null vectors of A − iωI at the start; on a Hopf curve ω is
    /// set to the eigenvalue pair nearest the imaginary axis.
    fn initial_borders(&self, z: &mut DVector<f64>) -> Result<Borders, String> {
        let n = self.n();
        let p = self.params(z);
        let (_, jx, _) = self.derivatives(&z.as_slice()[..n], &p)?;
        let mut a = jx.map(|x| C64::new(x, 0.0));
        if self.kind == CurveKind::Hopf {
            let spectrum = eigen::eigenvalues(&jx).map_err(|e| e.0)?;
            let omega = crate::equilibria::hopf_frequency(&spectrum.eigenvalues)
                .ok_or("no complex eigenvalue pair at the start of a Hopf curve")?;
            z[n + 2] = omega;
            a -= DMatrix::identity(n, n) * C64::new(0.0, omega);
        }
        let svd = eigen::svd(a).map_err(|e| e.0)?;
        let i = svd.singular_values.imin();
        let u = svd.u.ok_or("no SVD at the start")?;
        let v_t = svd.v_t.ok_or("no SVD at the start")?;
        Ok(Borders {
            b: u.column(i).into(),
            c: v_t.row(i).adjoint(),
            x_prev: z.rows(0, n).into(),
        })
    }

    /// The point where the curve leaves the box between `from` (inside) and `next` (outside).
    fn end_on_boundary(
        &self,
        from: &Solved,
        next: &Solved,
        borders: &Borders,
        options: &CurveOptions,
        detect: bool,
    ) -> Option<Solved> {
        let n = self.n();
        let k = self.unknowns();
        for j in 0..2 {
            let (lo, hi) = options.bounds[j];
            let bound = if next.z[n + j] > hi {
                hi
            } else if next.z[n + j] < lo {
                lo
            } else {
                continue;
            };
            let mut e = DVector::zeros(k);
            e[n + j] = 1.0;
            let Ok((z, eval, _)) =
                self.correct(&from.z, &e, bound - from.z[n + j], borders, &options.newton)
            else {
                continue;
            };
            let inside =
                (0..2).all(|i| z[n + i] >= options.bounds[i].0 && z[n + i] <= options.bounds[i].1);
            // The corrector's factorization has the boundary's direction, not the tangent.
            if inside && let Ok(end) = self.solved((z, eval, None), &from.tangent, detect) {
                return Some(end);
            }
        }
        None
    }

    /// Locates the zeros of the test functions between `a` and `b` and records them; the
    /// Bogdanov–Takens point where a Hopf curve ends, if one is among them (recorded last).
    fn detect(
        &self,
        a: &Solved,
        b: &Solved,
        borders: &Borders,
        curve: &mut Curve,
    ) -> Option<Solved> {
        let arclength = a.arclength;
        let n = self.n();
        let mut found = Vec::new();
        for (k, &kind) in self.kind.detected().iter().enumerate() {
            let (ta, tb) = (a.tests[k], b.tests[k]);
            let at_b = tb == 0.0 && ta != 0.0 && ta.is_finite();
            if !(ta * tb < 0.0 || at_b) {
                continue;
            }
            // A zero that cannot be located is reported at the nearer of the two points, said
            // so, rather than dropped.
            let (located, unlocated) = if at_b {
                (b.clone(), false)
            } else {
                match self.locate(a, b, k, borders) {
                    Some(located) => (located, false),
                    None if ta.abs() <= tb.abs() => (a.clone(), true),
                    None => (b.clone(), true),
                }
            };
            // A sign change through a pole (l₁ at a zero-Hopf point, where A is singular) is
            // not a zero: the located value must be small.
            let small = located.tests[k].abs() <= 1e-3 * ta.abs().max(tb.abs());
            if !at_b && !unlocated && !small {
                continue;
            }
            let genuine = match (self.kind, kind) {
                (CurveKind::Fold, SpecialKind::ZH) => {
                    pair_sum_test(&without_nearest(
                        &located.eigenvalues,
                        C64::new(0.0, 0.0),
                        1,
                    ))
                    .1
                }
                (CurveKind::Hopf, SpecialKind::HH) => {
                    let omega = self.frequency(&located.z);
                    pair_sum_test(&without_nearest(
                        &located.eigenvalues,
                        C64::new(0.0, omega),
                        2,
                    ))
                    .1
                }
                _ => true,
            };
            if genuine {
                found.push((kind, located, unlocated));
            }
        }
        // In the order of the curve, the Bogdanov–Takens end of a Hopf curve last of all.
        found.sort_by(|(_, p, _), (_, q, _)| {
            a.tangent
                .dot(&(&p.z - &a.z))
                .total_cmp(&a.tangent.dot(&(&q.z - &a.z)))
        });
        let ends_at_bt =
            self.kind == CurveKind::Hopf && found.iter().any(|(k, _, _)| *k == SpecialKind::BT);
        if ends_at_bt {
            let bt = found
                .iter()
                .position(|(k, _, _)| *k == SpecialKind::BT)
                .expect("present");
            found.truncate(bt + 1);
        }
        let mut end = None;
        for (kind, mut located, unlocated) in found {
            let coefficients = self.coefficients(kind, &located);
            let s = arclength + (located.z.rows(0, n + 2) - a.z.rows(0, n + 2)).norm();
            if ends_at_bt && kind == SpecialKind::BT {
                located.arclength = s;
                end = Some(located.clone());
            }
            curve.special_points.push(CurveSpecialPoint {
                kind,
                point: self.point(&located, s),
                coefficients,
                note: unlocated.then(|| {
                    "not located: the corrector did not converge between two points of the \
                     curve, where a test function changes sign (a zero, or a pole); this is the \
                     nearer of the two"
                        .to_string()
                }),
            });
        }
        end
    }

    fn coefficients(&self, kind: SpecialKind, s: &Solved) -> Vec<(String, Estimate)> {
        let n = self.n();
        let x = &s.z.as_slice()[..n];
        let p = self.params(&s.z);
        match kind {
            SpecialKind::CP => normal_forms::pitchfork(self.field, x, &p, &s.eval.jx)
                .ok()
                .filter(|(_, kind)| kind != "transcritical")
                .map_or(Vec::new(), |(c, _)| vec![("c".into(), c)]),
            SpecialKind::BT => normal_forms::bogdanov_takens(self.field, x, &p, &s.eval.jx)
                .map_or(Vec::new(), |(a, b)| vec![("a".into(), a), ("b".into(), b)]),
            _ => Vec::new(),
        }
    }

    /// The zero of test function `k` between `a` and `b`, located on the arclength from `a`.
    fn locate(&self, a: &Solved, b: &Solved, k: usize, borders: &Borders) -> Option<Solved> {
        let s_b = a.tangent.dot(&(&b.z - &a.z));
        let tolerance = 1e-13 * (1.0 + b.z.amax());
        // Tight first; where rounding keeps the corrector from 1e-13, the curve's own.
        [1e-13, 1e-11].into_iter().find_map(|newton_tolerance| {
            let options = NewtonOptions {
                tolerance: newton_tolerance,
                max_iterations: 20,
            };
            roots::illinois((0.0, a.tests[k]), (s_b, b.tests[k]), tolerance, |s| {
                let corrected = self.correct(&a.z, &a.tangent, s, borders, &options).ok()?;
                let solved = self.solved(corrected, &a.tangent, true).ok()?;
                Some((solved.tests[k], solved))
            })
        })
    }
}
