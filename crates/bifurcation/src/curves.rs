//! Two-parameter continuation of folds and branch points: stability boundaries.
//!
//! Both use the minimally augmented system (Govaerts; Kuznetsov §10.2): with A = f_x and the
//! bordered matrix [A b; cᵀ 0], the scalar g defined by [A b; cᵀ 0] (v, g) = (0, 1) vanishes
//! exactly where A is singular. The bordering vectors b, c are the left and right null vectors
//! of A at the previous point, which keeps the bordered matrix well conditioned.
//!
//! - A fold curve solves f(x, μ₁, μ₂) = 0, g = 0 for (x, μ₁, μ₂).
//! - A branch point of a branch that persists for all parameters (the symmetric branch of a
//!   pitchfork, such as the trivial equilibrium of a Z₂-symmetric system) is a singular point of
//!   {f = 0, g = 0}. It is regularized with an unfolding unknown a and a slice: f + a b = 0,
//!   g = 0, ⟨c, x − x_prev⟩ = 0 for (x, μ₁, μ₂, a), whose Jacobian is regular there; its
//!   solutions have a = 0, which every point reports.
//!
//! The derivative of g is −wᵀ(∂A/∂z)v with the null vectors v, w of the bordered system; the
//! second derivatives in it are central differences of the exact Jacobian (two Jacobians for
//! all state directions, two per parameter). The residual tolerance, not the Jacobian, sets
//! the accuracy of the points.

use crate::field::VectorField;
use crate::newton::{self, NewtonFailure, NewtonOptions};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Which singularity the curve follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum CurveKind {
    /// Limit points (saddle-node bifurcations).
    Fold,
    /// Branch points of a persistent (symmetric) branch.
    BranchPoint,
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
        }
    }
}

/// A point of a bifurcation curve.
#[derive(Debug, Clone, Serialize)]
pub struct CurvePoint {
    pub state: Vec<f64>,
    /// The two free parameters.
    pub parameters: [f64; 2],
    /// The defining function g (zero to the tolerance) and, for branch points, the unfolding a.
    pub residual: f64,
}

/// A computed curve.
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    pub kind: CurveKind,
    pub indices: [usize; 2],
    pub points: Vec<CurvePoint>,
    /// None when the curve reached the boundary or the point limit; the reason otherwise.
    pub failure: Option<String>,
}

/// The continuation problem of a fold or branch-point curve of `field` in the parameters
/// `indices`, the others held at `parameters`.
pub struct CurveContinuation<'a, F: VectorField + ?Sized> {
    pub field: &'a F,
    pub parameters: Vec<f64>,
    pub indices: [usize; 2],
    pub kind: CurveKind,
}

/// f, ∂f/∂x and ∂f/∂p at a point.
type Derivatives = (DVector<f64>, DMatrix<f64>, DMatrix<f64>);

struct Borders {
    b: DVector<f64>,
    c: DVector<f64>,
    x_prev: DVector<f64>,
}

impl<'a, F: VectorField + ?Sized> CurveContinuation<'a, F> {
    fn n(&self) -> usize {
        self.field.dim()
    }

    /// Number of unknowns: x, the two parameters, and a for branch points.
    fn unknowns(&self) -> usize {
        self.n() + 2 + usize::from(self.kind == CurveKind::BranchPoint)
    }

    fn params(&self, z: &DVector<f64>) -> Vec<f64> {
        let n = self.n();
        let mut p = self.parameters.clone();
        p[self.indices[0]] = z[n];
        p[self.indices[1]] = z[n + 1];
        p
    }

    fn linearize(&self, z: &DVector<f64>) -> Result<Derivatives, String> {
        let n = self.n();
        let p = self.params(z);
        let x = &z.as_slice()[..n];
        let mut f = vec![0.0; n];
        let mut jx = DMatrix::zeros(n, n);
        let mut jp = DMatrix::zeros(n, p.len());
        self.field
            .jacobians(x, &p, &mut f, &mut jx, &mut jp)
            .map_err(|e| e.0)?;
        Ok((DVector::from_vec(f), jx, jp))
    }

    /// g(x, μ) of the bordered system, with its null vectors v (right) and w (left).
    fn g(&self, jx: &DMatrix<f64>, borders: &Borders) -> Option<(f64, DVector<f64>, DVector<f64>)> {
        let n = self.n();
        let mut m = DMatrix::zeros(n + 1, n + 1);
        m.view_mut((0, 0), (n, n)).copy_from(jx);
        m.view_mut((0, n), (n, 1)).copy_from(&borders.b);
        m.view_mut((n, 0), (1, n)).copy_from(&borders.c.transpose());
        let mut e = DVector::zeros(n + 1);
        e[n] = 1.0;
        let lu = m.clone().lu();
        let sol = lu.solve(&e)?;
        let left = m.transpose().lu().solve(&e)?;
        Some((sol[n], sol.rows(0, n).into(), left.rows(0, n).into()))
    }

    fn g_at(&self, z: &DVector<f64>, borders: &Borders) -> Result<f64, String> {
        let n = self.n();
        let mut f = vec![0.0; n];
        let mut jx = DMatrix::zeros(n, n);
        self.field
            .jacobian(&z.as_slice()[..n], &self.params(z), &mut f, &mut jx)
            .map_err(|e| e.0)?;
        self.g(&jx, borders)
            .map(|r| r.0)
            .ok_or_else(|| "singular bordered matrix".into())
    }

    /// The defining equations G(z) and their Jacobian (m × (m + 1)).
    fn system(
        &self,
        z: &DVector<f64>,
        borders: &Borders,
    ) -> Result<(DVector<f64>, DMatrix<f64>), String> {
        let n = self.n();
        let m = self.unknowns() - 1;
        let (f, jx, jp) = self.linearize(z)?;
        let (g, _, _) = self.g(&jx, borders).ok_or("singular bordered matrix")?;
        let mut res = DVector::zeros(m);
        let mut jac = DMatrix::zeros(m, m + 1);
        res.rows_mut(0, n).copy_from(&f);
        jac.view_mut((0, 0), (n, n)).copy_from(&jx);
        jac.view_mut((0, n), (n, 1))
            .copy_from(&jp.column(self.indices[0]));
        jac.view_mut((0, n + 1), (n, 1))
            .copy_from(&jp.column(self.indices[1]));
        if self.kind == CurveKind::BranchPoint {
            let a = z[n + 2];
            res.rows_mut(0, n).axpy(a, &borders.b, 1.0);
            jac.view_mut((0, n + 2), (n, 1)).copy_from(&borders.b);
            res[n + 1] = borders.c.dot(&(z.rows(0, n) - &borders.x_prev));
            jac.view_mut((n + 1, 0), (1, n))
                .copy_from(&borders.c.transpose());
        }
        res[n] = g;
        // ∂g/∂z = −wᵀ (∂A/∂z) v. Along x, (∂A/∂x)·v is the directional derivative of the
        // Jacobian along v (a central difference of two Jacobians gives all n components);
        // along each parameter a central difference of the Jacobian in that parameter.
        let (_, v, w) = self.g(&jx, borders).ok_or("singular bordered matrix")?;
        let x = &z.as_slice()[..n];
        let p = self.params(z);
        let jacobian_at = |x: &[f64], p: &[f64]| -> Result<DMatrix<f64>, String> {
            let mut f = vec![0.0; n];
            let mut j = DMatrix::zeros(n, n);
            self.field.jacobian(x, p, &mut f, &mut j).map_err(|e| e.0)?;
            Ok(j)
        };
        let h = 1e-6 * (1.0 + x.iter().fold(0.0f64, |m, a| m.max(a.abs()))) / v.norm().max(1e-300);
        let xp: Vec<f64> = x.iter().zip(v.iter()).map(|(a, b)| a + h * b).collect();
        let xm: Vec<f64> = x.iter().zip(v.iter()).map(|(a, b)| a - h * b).collect();
        let directional = (jacobian_at(&xp, &p)? - jacobian_at(&xm, &p)?) / (2.0 * h);
        let gx = -(directional.transpose() * &w);
        jac.view_mut((n, 0), (1, n)).copy_from(&gx.transpose());
        for (j, &index) in self.indices.iter().enumerate() {
            let hp = 1e-6 * (1.0 + p[index].abs());
            let (mut pp, mut pm) = (p.clone(), p.clone());
            pp[index] += hp;
            pm[index] -= hp;
            let d = (jacobian_at(x, &pp)? - jacobian_at(x, &pm)?) / (2.0 * hp);
            jac[(n, n + j)] = -w.dot(&(d * &v));
        }
        Ok((res, jac))
    }

    fn refresh(&self, z: &DVector<f64>, borders: &mut Borders) {
        let n = self.n();
        if let Ok((_, jx, _)) = self.linearize(z)
            && let Some((_, v, w)) = self.g(&jx, borders)
            && v.norm() > 0.0
            && w.norm() > 0.0
        {
            borders.c = v.normalize();
            borders.b = w.normalize();
        }
        borders.x_prev = z.rows(0, n).into();
    }

    fn tangent(jac: &DMatrix<f64>, previous: &DVector<f64>) -> Option<DVector<f64>> {
        let m = jac.nrows();
        let mut a = DMatrix::zeros(m + 1, m + 1);
        a.view_mut((0, 0), (m, m + 1)).copy_from(jac);
        a.set_row(m, &previous.transpose());
        let mut e = DVector::zeros(m + 1);
        e[m] = 1.0;
        let t = a.lu().solve(&e)?.normalize();
        t.iter()
            .all(|x| x.is_finite())
            .then(|| if t.dot(previous) < 0.0 { -t } else { t })
    }

    fn correct(
        &self,
        from: &DVector<f64>,
        direction: &DVector<f64>,
        s: f64,
        borders: &Borders,
        options: &NewtonOptions,
    ) -> Result<DVector<f64>, NewtonFailure> {
        let m = self.unknowns() - 1;
        let result = newton::solve(
            |z| {
                let (res, jac) = self.system(z, borders)?;
                let mut g = DVector::zeros(m + 1);
                g.rows_mut(0, m).copy_from(&res);
                g[m] = direction.dot(&(z - from)) - s;
                let mut j = DMatrix::zeros(m + 1, m + 1);
                j.view_mut((0, 0), (m, m + 1)).copy_from(&jac);
                j.set_row(m, &direction.transpose());
                Ok((g, j))
            },
            from + direction * s,
            options,
        )?;
        Ok(result.solution)
    }

    fn point(&self, z: &DVector<f64>, borders: &Borders) -> CurvePoint {
        let n = self.n();
        CurvePoint {
            state: z.as_slice()[..n].to_vec(),
            parameters: [z[n], z[n + 1]],
            residual: self.g_at(z, borders).unwrap_or(f64::NAN).abs().max(
                if self.kind == CurveKind::BranchPoint {
                    z[n + 2].abs()
                } else {
                    0.0
                },
            ),
        }
    }

    /// Traces the curve from a singular point: the state `x` at the current parameter values
    /// (typically a special point found by a one-parameter run).
    pub fn run(&self, x: &[f64], options: &CurveOptions) -> Result<Curve, NewtonFailure> {
        let n = self.n();
        let k = self.unknowns();
        let mut z = DVector::zeros(k);
        z.rows_mut(0, n).copy_from_slice(x);
        z[n] = self.parameters[self.indices[0]];
        z[n + 1] = self.parameters[self.indices[1]];
        let fail = |message: String| NewtonFailure::Evaluation {
            iteration: 0,
            message,
        };
        // Initial borders: the null vectors of f_x at the start.
        let (_, jx, _) = self.linearize(&z).map_err(fail)?;
        let svd = jx.clone().svd(true, true);
        let i = svd.singular_values.imin();
        let mut borders = Borders {
            b: svd.u.as_ref().expect("computed").column(i).into(),
            c: svd.v_t.as_ref().expect("computed").row(i).transpose(),
            x_prev: DVector::from_column_slice(x),
        };
        // Converge the start with the first parameter free (the second held).
        let mut e1 = DVector::zeros(k);
        e1[n + 1] = 1.0;
        z = self.correct(&z, &e1, 0.0, &borders, &options.newton)?;
        self.refresh(&z, &mut borders);
        let mut direction = DVector::zeros(k);
        direction[n + 1] = options.initial_step.signum();
        let (_, jac) = self.system(&z, &borders).map_err(fail)?;
        let mut tangent = Self::tangent(&jac, &direction)
            .ok_or_else(|| fail("no tangent at the start".into()))?;
        let mut curve = Curve {
            kind: self.kind,
            indices: self.indices,
            points: vec![self.point(&z, &borders)],
            failure: None,
        };
        let mut ds = options
            .initial_step
            .abs()
            .clamp(options.min_step, options.max_step);
        let inside = |z: &DVector<f64>| {
            (0..2).all(|j| z[n + j] >= options.bounds[j].0 && z[n + j] <= options.bounds[j].1)
        };
        while curve.points.len() < options.max_points {
            let next = self.correct(&z, &tangent, ds, &borders, &options.newton);
            let next = match next {
                Ok(next) if (&next - &z).norm() < 2.0 * ds + 1e-12 => next,
                other => {
                    ds *= 0.5;
                    if ds < options.min_step {
                        curve.failure = Some(format!(
                            "the step fell below {:.1e} at ({}, {}): {}",
                            options.min_step,
                            z[n],
                            z[n + 1],
                            other
                                .err()
                                .map_or("the corrector jumped away".to_string(), |e| e.to_string())
                        ));
                        break;
                    }
                    continue;
                }
            };
            if !inside(&next) {
                // End exactly on the boundary that was crossed.
                for j in 0..2 {
                    let (lo, hi) = options.bounds[j];
                    let bound = if next[n + j] > hi {
                        hi
                    } else if next[n + j] < lo {
                        lo
                    } else {
                        continue;
                    };
                    let mut e = DVector::zeros(k);
                    e[n + j] = 1.0;
                    if let Ok(end) =
                        self.correct(&z, &e, bound - z[n + j], &borders, &options.newton)
                        && inside(&end)
                    {
                        curve.points.push(self.point(&end, &borders));
                        break;
                    }
                }
                break;
            }
            self.refresh(&next, &mut borders);
            let Ok((_, jac)) = self.system(&next, &borders) else {
                curve.failure = Some(format!(
                    "cannot evaluate the curve at ({}, {})",
                    next[n],
                    next[n + 1]
                ));
                break;
            };
            let Some(t) = Self::tangent(&jac, &tangent) else {
                curve.failure = Some(format!(
                    "no tangent at ({}, {}): a codimension-two point?",
                    next[n],
                    next[n + 1]
                ));
                break;
            };
            curve.points.push(self.point(&next, &borders));
            z = next;
            tangent = t;
            ds = (ds * 1.3).min(options.max_step);
        }
        Ok(curve)
    }
}
