//! Exact second and third derivatives of a model's first-order field, B(u, v) = D²f[u, v]
//! and C(u, v, w) = D³f[u, v, w], for the normal forms of bifurcations, and the derivatives
//! of the Jacobians ∂f/∂y and ∂f/∂p along a state direction, for the bifurcation curves.
//!
//! M(q) and F(q, q̇) are evaluated on a tape of the model's simplified equations
//! ([`lagrange_derive::tape`]) in hyper-dual numbers whose infinitesimal parts are the
//! directions: M̃ = M + ε₁ D M[u] + ε₂ D M[v] + ε₁ε₂ D² M[u, v], and F̃ likewise. The
//! accelerations a = M⁻¹F then follow by differentiating M a = F: D_u a = M⁻¹(F_u − M_u a),
//! D_uv a = M⁻¹(F_uv − M_uv a − M_u a_v − M_v a_u), and the third derivative alike, each a
//! solve with the one factorization of M. No step size, so no truncation error: they are
//! exact up to rounding.

use crate::error::EvalError;
use crate::native_tape::NativeTape;
use lagrange_derive::mechanics::Equations;
use lagrange_derive::model_tapes::ModelTapes;
use lagrange_derive::tape::Tape;
use nalgebra::{DMatrix, DVector};
use num_dual::{Dual64, HyperDual64, HyperHyperDual64};
use std::sync::OnceLock;

/// The tape of M and F of one model, and where its coordinates are in the state.
pub struct HigherDerivatives {
    tape: Tape,
    /// (q, q̇, q̈, p) → ∂R/∂q, ∂R/∂q̇ (row-major NQ × NQ), ∂R/∂p (row-major NQ × NP), whose
    /// solves with M are the accelerations' derivatives.
    residual: Tape,
    /// Both tapes with their tangents, compiled when first needed, where this machine allows.
    tangents: OnceLock<(Option<NativeTape>, Option<NativeTape>)>,
    nq: usize,
    np: usize,
    /// Per coordinate: its position's index in the state (none if ignorable) and its
    /// velocity's.
    layout: Vec<(Option<usize>, usize)>,
}

impl HigherDerivatives {
    /// From a model's derived equations; an error names a symbol M or F uses that is not a
    /// coordinate, velocity or parameter.
    pub fn new(eq: &Equations) -> Result<HigherDerivatives, String> {
        ModelTapes::new(eq).map(HigherDerivatives::from_tapes)
    }

    /// From a model's tapes (made when it was generated, or from its equations).
    pub fn from_tapes(tapes: ModelTapes) -> HigherDerivatives {
        HigherDerivatives {
            layout: crate::model::state_layout(tapes.ignorable.iter().copied()),
            nq: tapes.nq(),
            np: tapes.np,
            tape: tapes.mass_forcing,
            residual: tapes.residual,
            tangents: OnceLock::new(),
        }
    }

    /// The tape of M (row-major) and F over (q, q̇, p).
    pub fn tape(&self) -> &Tape {
        &self.tape
    }

    /// The tape of ∂R/∂q, ∂R/∂q̇, ∂R/∂p over (q, q̇, q̈, p).
    pub fn residual_tape(&self) -> &Tape {
        &self.residual
    }

    /// Per coordinate: its position's index in the state (none if ignorable), its velocity's.
    pub fn layout(&self) -> &[(Option<usize>, usize)] {
        &self.layout
    }

    /// Size of the first-order state.
    pub fn dim(&self) -> usize {
        self.layout.last().map_or(0, |&(_, v)| v + 1)
    }

    fn check(&self, y: &[f64], p: &[f64], directions: &[&[f64]]) -> Result<(), EvalError> {
        let dimension = |what, expected, found| EvalError::Dimension {
            what,
            expected,
            found,
        };
        if y.len() != self.dim() {
            return Err(dimension("state", self.dim(), y.len()));
        }
        if p.len() != self.np {
            return Err(dimension("parameters", self.np, p.len()));
        }
        for d in directions {
            if d.len() != self.dim() {
                return Err(dimension("direction", self.dim(), d.len()));
            }
        }
        Ok(())
    }

    /// The tape's inputs (positions, velocities, parameters) for the state `y`, with each
    /// state entry made by `seed` from its index.
    fn inputs<T: Copy + From<f64>>(&self, p: &[f64], seed: impl Fn(usize) -> T) -> Vec<T> {
        let mut inputs = vec![T::from(0.0); 2 * self.nq + self.np];
        self.fill_inputs(&mut inputs, p, seed);
        inputs
    }

    /// [`HigherDerivatives::inputs`] into `inputs`.
    fn fill_inputs<T: Copy + From<f64>>(
        &self,
        inputs: &mut [T],
        p: &[f64],
        seed: impl Fn(usize) -> T,
    ) {
        let n = self.nq;
        for (k, &(position, velocity)) in self.layout.iter().enumerate() {
            inputs[k] = position.map_or(T::from(0.0), &seed);
            inputs[n + k] = seed(velocity);
        }
        for (x, &v) in inputs[2 * n..].iter_mut().zip(p) {
            *x = T::from(v);
        }
    }

    /// The first-order field's derivative from the accelerations' one: zero in the position
    /// rows (ẋ = v is linear), the accelerations in the velocity rows.
    fn state(&self, accelerations: &DVector<f64>) -> Result<Vec<f64>, EvalError> {
        let mut out = vec![0.0; self.dim()];
        for (k, &(_, velocity)) in self.layout.iter().enumerate() {
            out[velocity] = accelerations[k];
        }
        if out.iter().all(|x| x.is_finite()) {
            Ok(out)
        } else {
            Err(EvalError::NonFinite)
        }
    }

    /// M and F of one infinitesimal part of a tape's values.
    fn part<T>(&self, values: &[T], part: impl Fn(&T) -> f64) -> (DMatrix<f64>, DVector<f64>) {
        let n = self.nq;
        let mass = DMatrix::from_fn(n, n, |i, j| part(&values[i * n + j]));
        let forcing = DVector::from_fn(n, |i, _| part(&values[n * n + i]));
        (mass, forcing)
    }

    /// B(u, v) = D²f(y)[u, v].
    pub fn second(
        &self,
        y: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> Result<Vec<f64>, EvalError> {
        self.check(y, p, &[u, v])?;
        let inputs = self.inputs(p, |i| HyperDual64::new(y[i], u[i], v[i], 0.0));
        let mut out = vec![HyperDual64::from(0.0); self.tape.outputs()];
        self.tape.eval(&inputs, &mut Vec::new(), &mut out);
        let (m0, f0) = self.part(&out, |x| x.re);
        let (m1, f1) = self.part(&out, |x| x.eps1);
        let (m2, f2) = self.part(&out, |x| x.eps2);
        let (m12, f12) = self.part(&out, |x| x.eps1eps2);
        let lu = m0.lu();
        let solve = |b: DVector<f64>| lu.solve(&b).ok_or(EvalError::SingularMass);
        let a = solve(f0)?;
        let a1 = solve(f1 - &m1 * &a)?;
        let a2 = solve(f2 - &m2 * &a)?;
        let a12 = solve(f12 - &m12 * &a - &m1 * &a2 - &m2 * &a1)?;
        self.state(&a12)
    }

    /// C(u, v, w) = D³f(y)[u, v, w].
    pub fn third(
        &self,
        y: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
    ) -> Result<Vec<f64>, EvalError> {
        self.check(y, p, &[u, v, w])?;
        let inputs = self.inputs(p, |i| {
            HyperHyperDual64::new(y[i], u[i], v[i], w[i], 0.0, 0.0, 0.0, 0.0)
        });
        let mut out = vec![HyperHyperDual64::from(0.0); self.tape.outputs()];
        self.tape.eval(&inputs, &mut Vec::new(), &mut out);
        let (m0, f0) = self.part(&out, |x| x.re);
        let (m1, f1) = self.part(&out, |x| x.eps1);
        let (m2, f2) = self.part(&out, |x| x.eps2);
        let (m3, f3) = self.part(&out, |x| x.eps3);
        let (m12, f12) = self.part(&out, |x| x.eps1eps2);
        let (m13, f13) = self.part(&out, |x| x.eps1eps3);
        let (m23, f23) = self.part(&out, |x| x.eps2eps3);
        let (m123, f123) = self.part(&out, |x| x.eps1eps2eps3);
        let lu = m0.lu();
        let solve = |b: DVector<f64>| lu.solve(&b).ok_or(EvalError::SingularMass);
        let a = solve(f0)?;
        let a1 = solve(f1 - &m1 * &a)?;
        let a2 = solve(f2 - &m2 * &a)?;
        let a3 = solve(f3 - &m3 * &a)?;
        let a12 = solve(f12 - &m12 * &a - &m1 * &a2 - &m2 * &a1)?;
        let a13 = solve(f13 - &m13 * &a - &m1 * &a3 - &m3 * &a1)?;
        let a23 = solve(f23 - &m23 * &a - &m2 * &a3 - &m3 * &a2)?;
        let rest = f123
            - &m123 * &a
            - &m12 * &a3
            - &m13 * &a2
            - &m23 * &a1
            - &m1 * &a23
            - &m2 * &a13
            - &m3 * &a12;
        self.state(&solve(rest)?)
    }

    /// The derivatives of the Jacobians ∂f/∂y (NY × NY) and ∂f/∂p (NY × NP) along the state
    /// direction u. Forward mode along u: M, F and their tangents, then q̈ and its tangent
    /// M⁻¹(F_u − M_u q̈), then the residual's Jacobians R and R_u at (q, q̇, q̈), and the
    /// accelerations' Jacobians X = M⁻¹R with X_u = M⁻¹(R_u − M_u X).
    pub fn jacobians_along(
        &self,
        y: &[f64],
        p: &[f64],
        u: &[f64],
    ) -> Result<(DMatrix<f64>, DMatrix<f64>), EvalError> {
        self.check(y, p, &[u])?;
        let (n, np) = (self.nq, self.np);
        let compiled = self.tangents.get_or_init(|| {
            (
                NativeTape::compile_tangent(&self.tape).ok(),
                NativeTape::compile_tangent(&self.residual).ok(),
            )
        });
        // Every intermediate in one allocation: a curve's corrector asks for this three times
        // a point, and separate vectors cost a fifth of it.
        let outputs = self.residual.outputs();
        let width = n.max(np);
        let (mass_inputs, residual_inputs) = (2 * (2 * n + np), 2 * (3 * n + np));
        let mut buffer =
            vec![
                0.0;
                mass_inputs + residual_inputs + 2 * (n * n + n) + 2 * outputs + 3 * n * width
            ];
        let (inputs, rest) = buffer.split_at_mut(mass_inputs);
        let (residual_in, rest) = rest.split_at_mut(residual_inputs);
        let (mf, rest) = rest.split_at_mut(2 * (n * n + n));
        let (r, rest) = rest.split_at_mut(2 * outputs);
        let (x, rest) = rest.split_at_mut(n * width);
        let (rhs, solved) = rest.split_at_mut(n * width);
        // (q, q̇, p), then their tangents (u's, and none for the parameters).
        let (values, tangents) = inputs.split_at_mut(2 * n + np);
        self.fill_inputs(values, p, |i| y[i]);
        self.fill_inputs(tangents, &[], |i| u[i]); // the parameters' tangents stay zero
        along(&self.tape, compiled.0.as_ref(), inputs, mf);
        let (values, tangents) = mf.split_at_mut(n * n + n);
        let (mass, forcing) = values.split_at_mut(n * n);
        let (mass_u, forcing_u) = tangents.split_at(n * n);
        let (mut perm, mut inv) = (vec![0; n], vec![0.0; n]);
        if !mass.iter().all(|x| x.is_finite()) {
            return Err(EvalError::NonFinite);
        }
        if !crate::lu::factor(mass, n, &mut perm, &mut inv) {
            return Err(EvalError::SingularMass);
        }
        let solve = |b: &[f64], x: &mut [f64], columns: usize| {
            crate::lu::solve(mass, &perm, &inv, b, x, columns);
        };
        // out = b − M_u·x for x with `columns` columns (rows as slices: no index checks inside).
        let minus_mass_u = |b: &[f64], x: &[f64], out: &mut [f64], columns: usize| {
            out.copy_from_slice(b);
            if columns == 0 {
                return; // a model without parameters has no ∂f/∂p block
            }
            for (row, m_row) in out.chunks_exact_mut(columns).zip(mass_u.chunks_exact(n)) {
                for (&m, x_row) in m_row.iter().zip(x.chunks_exact(columns)) {
                    for (r, x) in row.iter_mut().zip(x_row) {
                        *r -= m * x;
                    }
                }
            }
        };
        // (q, q̇, q̈, p) and their tangents: q̈ = M⁻¹F, its tangent M⁻¹(F_u − M_u q̈).
        let tangent_start = 3 * n + np;
        let (state, inputs) = (&inputs[..2 * n + np], &inputs[2 * n + np..]);
        residual_in[..2 * n].copy_from_slice(&state[..2 * n]);
        residual_in[3 * n..tangent_start].copy_from_slice(&state[2 * n..]);
        residual_in[tangent_start..tangent_start + 2 * n].copy_from_slice(&inputs[..2 * n]);
        residual_in[tangent_start + 3 * n..].copy_from_slice(&inputs[2 * n..]);
        {
            let (values, tangents) = residual_in.split_at_mut(tangent_start);
            let a = &mut values[2 * n..3 * n];
            solve(forcing, a, 1);
            minus_mass_u(forcing_u, a, &mut rhs[..n], 1);
            solve(&rhs[..n], &mut tangents[2 * n..3 * n], 1);
        }
        along(&self.residual, compiled.1.as_ref(), residual_in, r);
        // One block of R (`width` columns from `start`), solved: X_u.
        let mut block = |start: usize, width: usize, solved: &mut [f64]| {
            let (x, rhs) = (&mut x[..n * width], &mut rhs[..n * width]);
            solve(&r[start..start + n * width], x, width);
            minus_mass_u(
                &r[outputs + start..outputs + start + n * width],
                x,
                rhs,
                width,
            );
            solve(rhs, &mut solved[..n * width], width);
        };
        let ny = self.dim();
        let mut djy = DMatrix::zeros(ny, ny);
        let mut djp = DMatrix::zeros(ny, np);
        block(0, n, solved);
        for (i, &(_, velocity)) in self.layout.iter().enumerate() {
            for (k, &(position, _)) in self.layout.iter().enumerate() {
                if let Some(position) = position {
                    djy[(velocity, position)] = solved[i * n + k];
                }
            }
        }
        block(n * n, n, solved);
        for (i, &(_, velocity)) in self.layout.iter().enumerate() {
            for (k, &(_, velocity_k)) in self.layout.iter().enumerate() {
                djy[(velocity, velocity_k)] = solved[i * n + k];
            }
        }
        block(2 * n * n, np, solved);
        for (i, &(_, velocity)) in self.layout.iter().enumerate() {
            for j in 0..np {
                djp[(velocity, j)] = solved[i * np + j];
            }
        }
        if djy.iter().chain(djp.iter()).all(|x| x.is_finite()) {
            Ok((djy, djp))
        } else {
            Err(EvalError::NonFinite)
        }
    }
}

/// The tape's values and their tangents (`out`: values, then tangents) at the inputs and
/// their tangents (`inputs`: values, then tangents): compiled where it is, else in dual
/// numbers through the interpreter.
fn along(tape: &Tape, compiled: Option<&NativeTape>, inputs: &[f64], out: &mut [f64]) {
    if let Some(compiled) = compiled {
        return compiled.eval(inputs, out);
    }
    let (values, tangents) = inputs.split_at(tape.inputs());
    let duals: Vec<Dual64> = values
        .iter()
        .zip(tangents)
        .map(|(&v, &d)| Dual64::new(v, d))
        .collect();
    let mut result = vec![Dual64::from(0.0); tape.outputs()];
    tape.eval(&duals, &mut Vec::new(), &mut result);
    let (re, eps) = out.split_at_mut(tape.outputs());
    for ((r, e), d) in re.iter_mut().zip(eps).zip(&result) {
        *r = d.re;
        *e = d.eps;
    }
}
