//! The collocation equations of a periodic orbit of ẋ = f(x, μ) and their Jacobian.
//!
//! With time scaled by the period, x(t) on t ∈ [0, 1] solves x' = T f(x, μ). On interval j
//! (width hⱼ) the orbit is the polynomial through its NCOL + 1 nodes, and at each Gauss point
//! zₖ the equation Σᵢ ℓᵢ'(zₖ) xⱼ,ᵢ − hⱼ T f(Σᵢ ℓᵢ(zₖ) xⱼ,ᵢ, μ) = 0 holds. With x(0) = x(1) and
//! as many more equations as scalar unknowns (the integral phase condition against a reference
//! orbit, the arclength equation, other constraints) the unknowns — the nodes, T and the free
//! parameters μ — are determined. Components may be antiperiodic instead, x(0) = −x(1): the
//! eigenfunction of a period doubling is.

use super::condensed::{Elimination, Pool, Rhs, System};
use super::mesh::{Basis, Mesh};
use crate::field::VectorField;
use crate::newton::NewtonOptions;
use nalgebra::{DMatrix, DVector};

/// The orbits of `field` with the parameters `free` unknown (the first is the continuation
/// parameter), the others held at `parameters`, on one mesh.
pub(crate) struct Collocation<'a, F: VectorField + ?Sized> {
    pub field: &'a F,
    pub parameters: Vec<f64>,
    pub free: Vec<usize>,
    /// Per state, −1 when x(1) = x(0), +1 when x(1) = −x(0).
    pub end_signs: Vec<f64>,
    pub mesh: Mesh,
    pub basis: Basis,
    /// Buffers of the systems solved, reused by the next (shared by the meshes of one run).
    pub pool: std::rc::Rc<Pool>,
    /// Newton's method keeps its Jacobian for chord steps while they contract fast (see
    /// [`Collocation::solve_keeping`]): a branch's corrector, from a predictor near its cycle.
    pub chord: bool,
}

/// Chord steps contract by about |u − u₀| times the curvature, linearly: one that does not
/// shrink the step by this much is replaced by a Newton step (whose quadratic convergence is
/// then worth a new Jacobian).
const CHORD: f64 = 0.1;

/// The equations that close the system, one per scalar unknown, each row·u = target: the
/// phase condition and the arclength equation (or a fixed parameter, or a fixed amplitude),
/// the last being the one a tangent has unit component on.
#[derive(Debug, Clone)]
pub(crate) struct Border {
    pub rows: Vec<DVector<f64>>,
    pub targets: Vec<f64>,
}

impl<'a, F: VectorField + ?Sized> Collocation<'a, F> {
    /// Periodic orbits on `mesh` with the parameters `free` unknown.
    pub fn new(field: &'a F, parameters: Vec<f64>, free: Vec<usize>, mesh: Mesh) -> Self {
        Collocation {
            field,
            parameters,
            free,
            end_signs: vec![-1.0; field.dim()],
            basis: Basis::new(mesh.ncol),
            mesh,
            pool: Default::default(),
            chord: false,
        }
    }

    /// The same problem on another mesh of the same NCOL, sharing the buffers.
    pub fn on_mesh(&self, mesh: Mesh) -> Self {
        Collocation {
            field: self.field,
            parameters: self.parameters.clone(),
            free: self.free.clone(),
            end_signs: self.end_signs.clone(),
            basis: self.basis.clone(),
            mesh,
            pool: self.pool.clone(),
            chord: self.chord,
        }
    }

    pub fn n(&self) -> usize {
        self.field.dim()
    }

    /// The scalar unknowns: T and the free parameters.
    pub fn scalars(&self) -> usize {
        1 + self.free.len()
    }

    pub fn unknowns(&self) -> usize {
        self.mesh.nodes() * self.n() + self.scalars()
    }

    /// Where the period is among the unknowns (the free parameters follow it).
    pub fn period_index(&self) -> usize {
        self.mesh.nodes() * self.n()
    }

    /// The weight of each unknown in the norm of steps: ∫|x|² dt for the orbit, 1 for T and μ.
    pub fn weights(&self) -> DVector<f64> {
        let n = self.n();
        let w = self.mesh.node_weights();
        let mut out = DVector::from_element(self.unknowns(), 1.0);
        for (g, wg) in w.iter().enumerate() {
            out.rows_mut(g * n, n).fill(*wg);
        }
        out
    }

    /// The phase row of the reference orbit `reference`: ∫⟨x, x̂'⟩ dt = Σ row·x, zero when x is
    /// x̂ shifted by no time (to first order), by Gauss quadrature.
    pub fn phase_row(&self, reference: &DVector<f64>) -> DVector<f64> {
        self.phase_row_of(reference, 0..self.n(), 0)
    }

    /// ∫⟨y, x̂'⟩ dt as a row, with x̂ the components `of` of the reference and y the same
    /// number of components from `onto` on.
    pub fn phase_row_of(
        &self,
        reference: &DVector<f64>,
        of: std::ops::Range<usize>,
        onto: usize,
    ) -> DVector<f64> {
        let (n, m) = (self.n(), self.mesh.ncol);
        let width = of.len();
        let mut row = DVector::zeros(self.unknowns());
        let mut slope = vec![0.0; width];
        for j in 0..self.mesh.intervals() {
            for k in 0..m {
                // hⱼ x̂'(zₖ) = Σᵢ ℓᵢ'(zₖ) x̂ⱼ,ᵢ.
                slope.fill(0.0);
                for i in 0..=m {
                    let node = (j * m + i) * n + of.start;
                    for c in 0..width {
                        slope[c] += self.basis.slope[k][i] * reference[node + c];
                    }
                }
                for i in 0..=m {
                    let node = (j * m + i) * n + onto;
                    let weight = self.basis.weights[k] * self.basis.value[k][i];
                    for c in 0..width {
                        row[node + c] += weight * slope[c];
                    }
                }
            }
        }
        row
    }

    /// The closing rows of a cycle (one free parameter) that hold the parameter at `value`,
    /// the phase against `reference`.
    pub fn parameter_border(&self, reference: &DVector<f64>, value: f64) -> Border {
        debug_assert_eq!(self.free.len(), 1);
        let phase = self.phase_row(reference);
        let mut fixed = DVector::zeros(self.unknowns());
        fixed[self.unknowns() - 1] = 1.0;
        Border {
            targets: vec![phase.dot(reference), value],
            rows: vec![phase, fixed],
        }
    }

    /// The parameters at u.
    pub fn params_at(&self, u: &DVector<f64>) -> Vec<f64> {
        let mut p = self.parameters.clone();
        let first = self.period_index() + 1;
        for (i, &q) in self.free.iter().enumerate() {
            p[q] = u[first + i];
        }
        p
    }

    /// The orbit of u at collocation point k of interval j, into x.
    fn value_at_point(&self, u: &DVector<f64>, j: usize, k: usize, x: &mut [f64]) {
        let (n, m) = (self.n(), self.mesh.ncol);
        x.fill(0.0);
        for i in 0..=m {
            let node = (j * m + i) * n;
            for c in 0..n {
                x[c] += self.basis.value[k][i] * u[node + c];
            }
        }
    }

    /// The system's Jacobian at u with −residual as its right-hand side, and the residual's
    /// largest entry.
    pub fn assemble(&self, u: &DVector<f64>, border: &Border) -> Result<(System, f64), String> {
        let (n, m, ntst) = (self.n(), self.mesh.ncol, self.mesh.intervals());
        let k = self.scalars();
        let period = u[self.period_index()];
        let p = self.params_at(u);
        let mut system = self.pool.system(n, m, ntst, k);
        system.end_signs.copy_from_slice(&self.end_signs);
        let cols = System::block_columns(n, m, k);
        let mut x = vec![0.0; n];
        let mut f = vec![0.0; n];
        let mut jx = DMatrix::zeros(n, n);
        let mut jp = DMatrix::zeros(n, p.len());
        // −h T ℓᵢ(z_k) of each node, and a row of ∂f/∂x, for the rows of one point.
        let mut scaled = vec![0.0; m + 1];
        let mut jx_row = vec![0.0; n];
        let mut largest = 0.0f64;
        for j in 0..ntst {
            let h = self.mesh.width(j);
            let block = &mut system.blocks[j];
            for k in 0..m {
                self.value_at_point(u, j, k, &mut x);
                self.field
                    .jacobians(&x, &p, &mut f, &mut jx, &mut jp)
                    .map_err(|e| e.to_string())?;
                if f.iter().any(|v| !v.is_finite()) {
                    return Err(format!(
                        "the field is not finite on the orbit at {}",
                        crate::text::number(self.mesh.tau[j])
                    ));
                }
                for (s, l) in scaled.iter_mut().zip(&self.basis.value[k]) {
                    *s = -h * period * l;
                }
                for a in 0..n {
                    let row = &mut block[(k * n + a) * cols..(k * n + a + 1) * cols];
                    for (x, y) in jx_row.iter_mut().zip(jx.row(a).iter()) {
                        *x = *y;
                    }
                    let mut residual = -h * period * f[a];
                    for i in 0..=m {
                        let d = self.basis.slope[k][i];
                        residual += d * u[(j * m + i) * n + a];
                        let node = &mut row[i * n..(i + 1) * n];
                        for (x, y) in node.iter_mut().zip(&jx_row) {
                            *x = scaled[i] * y;
                        }
                        node[a] += d;
                    }
                    row[(m + 1) * n] = -h * f[a];
                    for (i, &q) in self.free.iter().enumerate() {
                        row[(m + 1) * n + 1 + i] = -h * period * jp[(a, q)];
                    }
                    row[cols - 1] = -residual;
                    largest = largest.max(residual.abs());
                }
            }
        }
        let last = self.period_index() - n;
        for c in 0..n {
            let r = u[c] + self.end_signs[c] * u[last + c];
            system.periodic[c] = -r;
            largest = largest.max(r.abs());
        }
        debug_assert_eq!(border.rows.len(), k);
        for d in 0..k {
            system.dense[d].copy_from_slice(border.rows[d].as_slice());
            let r = border.rows[d].dot(u) - border.targets[d];
            system.dense_rhs[d] = -r;
            largest = largest.max(r.abs());
        }
        if !largest.is_finite() {
            return Err("the collocation residual is not finite".into());
        }
        Ok((system, largest))
    }

    /// −(the residual) of the system at u closed by `border`, as a right-hand side of its
    /// Jacobian (what [`Collocation::assemble`] puts in its last column, from f alone), and
    /// the residual's largest entry.
    pub fn residual(&self, u: &DVector<f64>, border: &Border) -> Result<(Rhs, f64), String> {
        let (n, m, ntst) = (self.n(), self.mesh.ncol, self.mesh.intervals());
        let period = u[self.period_index()];
        let p = self.params_at(u);
        let mut blocks = vec![0.0; ntst * m * n];
        let mut x = vec![0.0; n];
        let mut f = vec![0.0; n];
        let mut largest = 0.0f64;
        for j in 0..ntst {
            let h = self.mesh.width(j);
            for k in 0..m {
                self.value_at_point(u, j, k, &mut x);
                self.field.eval(&x, &p, &mut f).map_err(|e| e.to_string())?;
                for a in 0..n {
                    let mut residual = -h * period * f[a];
                    for i in 0..=m {
                        residual += self.basis.slope[k][i] * u[(j * m + i) * n + a];
                    }
                    blocks[(j * m + k) * n + a] = -residual;
                    largest = largest.max(residual.abs());
                }
            }
        }
        let last = self.period_index() - n;
        let periodic = (0..n)
            .map(|c| -(u[c] + self.end_signs[c] * u[last + c]))
            .collect::<Vec<f64>>();
        let dense = (border.rows.iter().zip(&border.targets))
            .map(|(row, target)| target - row.dot(u))
            .collect::<Vec<f64>>();
        largest = periodic
            .iter()
            .chain(&dense)
            .fold(largest, |l, r| l.max(r.abs()));
        if !largest.is_finite() {
            return Err("the collocation residual is not finite".into());
        }
        Ok((
            Rhs {
                blocks,
                periodic,
                dense,
            },
            largest,
        ))
    }

    /// Newton's method on the system closed by `border`, from u.
    pub fn solve(
        &self,
        u: DVector<f64>,
        border: &Border,
        options: &NewtonOptions,
    ) -> Result<DVector<f64>, String> {
        let (u, system) = self.solve_keeping(u, border, options)?;
        self.pool.recycle(system);
        Ok(u)
    }

    /// Newton's method on the system closed by `border`, from u: the solution, and the system
    /// assembled there (its Jacobian gives the tangent, see [`Collocation::linearized`]).
    /// With [`Collocation::chord`], the Jacobian of one iterate serves the next (chord steps: a
    /// residual and a substitution instead of an assembly and an elimination) while the steps
    /// shrink fast; a new one when they do not.
    pub fn solve_keeping(
        &self,
        mut u: DVector<f64>,
        border: &Border,
        options: &NewtonOptions,
    ) -> Result<(DVector<f64>, System), String> {
        let mut previous = f64::INFINITY;
        let mut last_step = f64::INFINITY;
        let mut factors: Option<Elimination> = None;
        let converged_at = |u: DVector<f64>, factors: Option<Elimination>| {
            if let Some(e) = factors {
                self.pool.recycle(e.recycle());
            }
            let (system, _) = self.assemble(&u, border)?;
            Ok((u, system))
        };
        let mut iterations = 0;
        while iterations < options.max_iterations.max(1) {
            let size = 1.0 + u.amax();
            // After a step in the quadratic regime a residual far below the tolerance is
            // converged: no further solve needed to see it.
            let tiny = |residual: f64| {
                residual <= 1e-3 * options.tolerance * size && last_step <= 1e-2 * size
            };
            let (delta, residual) = match factors.as_mut() {
                Some(elimination) => {
                    let (rhs, residual) = self.residual(&u, border)?;
                    if tiny(residual) {
                        return converged_at(u, factors);
                    }
                    elimination.resolve(&rhs)?;
                    let delta = elimination.solution();
                    // A chord step that contracts less than CHORD is not taken: a Newton step
                    // from the same iterate instead.
                    if delta.amax().is_nan() || delta.amax() > CHORD * last_step {
                        if let Some(e) = factors.take() {
                            self.pool.recycle(e.recycle());
                        }
                        continue;
                    }
                    (delta, residual)
                }
                None => {
                    let (system, residual) = self.assemble(&u, border)?;
                    if tiny(residual) {
                        return Ok((u, system));
                    }
                    let elimination =
                        Elimination::new(system).ok_or("the collocation system is singular")?;
                    let delta = elimination.solution();
                    if self.chord {
                        factors = Some(elimination);
                    } else {
                        self.pool.recycle(elimination.recycle());
                    }
                    (delta, residual)
                }
            };
            u += &delta;
            if !u.iter().all(|v| v.is_finite()) {
                if let Some(e) = factors {
                    self.pool.recycle(e.recycle());
                }
                return Err("Newton's iterate is not finite".into());
            }
            // With the contraction θ of the last two steps, the error left after this one is
            // about θ|δ|/(1 − θ): converged when that is below the tolerance (one solve fewer
            // than waiting for a step below it).
            let step = delta.amax();
            let theta = step / last_step;
            let left = if last_step.is_finite() && theta < 0.5 {
                theta * step / (1.0 - theta)
            } else {
                step
            };
            if left <= options.tolerance * size && step <= options.tolerance.sqrt() * size {
                return converged_at(u, factors);
            }
            if residual > 1e3 * previous && residual > 1e-6 {
                if let Some(e) = factors {
                    self.pool.recycle(e.recycle());
                }
                return Err(format!("Newton diverges (residual {residual:.3e})"));
            }
            previous = residual;
            iterations += 1;
            last_step = step;
        }
        if let Some(e) = factors {
            self.pool.recycle(e.recycle());
        }
        Err(format!(
            "Newton did not converge in {} iterations",
            options.max_iterations
        ))
    }

    /// The elimination of a system assembled by [`Collocation::assemble`], with the
    /// right-hand side e (1 on the last border row): its solution is the direction along
    /// which the other equations hold to first order, with unit component on that row.
    pub fn linearized(&self, mut system: System) -> Result<Elimination, String> {
        let cols = System::block_columns(system.n, system.ncol, system.scalars);
        for block in &mut system.blocks {
            for row in block.chunks_mut(cols) {
                row[cols - 1] = 0.0;
            }
        }
        system.periodic.fill(0.0);
        system.dense_rhs.fill(0.0);
        *system.dense_rhs.last_mut().expect("a border row") = 1.0;
        Elimination::new(system).ok_or_else(|| "the collocation system is singular".into())
    }

    /// [`Collocation::linearized`] of the system at u closed by `border`.
    pub fn linearized_at(&self, u: &DVector<f64>, border: &Border) -> Result<Elimination, String> {
        self.linearized(self.assemble(u, border)?.0)
    }

    /// The orbit part of the unknowns w as the right-hand side of the collocation rows (their
    /// values at the collocation points, times each interval's width, as the field enters
    /// them), zero on the boundary and border rows: J v = (this of w) is a step of inverse
    /// iteration for the linearized equation v' = T f_x v.
    pub fn mass_times(&self, w: &DVector<f64>) -> Rhs {
        let (n, m, ntst) = (self.n(), self.mesh.ncol, self.mesh.intervals());
        let mut blocks = vec![0.0; ntst * m * n];
        for j in 0..ntst {
            let h = self.mesh.width(j);
            for k in 0..m {
                for i in 0..=m {
                    let l = h * self.basis.value[k][i];
                    for a in 0..n {
                        blocks[(j * m + k) * n + a] += l * w[(j * m + i) * n + a];
                    }
                }
            }
        }
        Rhs {
            blocks,
            periodic: vec![0.0; n],
            dense: vec![0.0; self.scalars()],
        }
    }

    /// The node values of u as states.
    pub fn orbit(&self, u: &DVector<f64>) -> Vec<Vec<f64>> {
        let n = self.n();
        (0..self.mesh.nodes())
            .map(|g| u.as_slice()[g * n..(g + 1) * n].to_vec())
            .collect()
    }

    /// Each state's least and greatest value on the orbit, from 8·NCOL + 1 points of every
    /// interval: within about 1e-4 of the exact extremes relative to the amplitude (the nodes
    /// alone, NCOL per interval, can miss a peak by far more).
    pub fn extremes(&self, u: &DVector<f64>) -> (Vec<f64>, Vec<f64>) {
        let (n, m) = (self.n(), self.mesh.ncol);
        let per = 8 * m;
        let values: Vec<Vec<f64>> = (0..per)
            .map(|k| self.basis.values_at(k as f64 / per as f64))
            .collect();
        let (mut min, mut max) = (u.as_slice()[..n].to_vec(), u.as_slice()[..n].to_vec());
        let mut x = vec![0.0; n];
        for j in 0..self.mesh.intervals() {
            let nodes = &u.as_slice()[j * m * n..(j * m + m + 1) * n];
            for l in &values {
                x.fill(0.0);
                for (li, node) in l.iter().zip(nodes.chunks_exact(n)) {
                    for (x, v) in x.iter_mut().zip(node) {
                        *x += li * v;
                    }
                }
                for c in 0..n {
                    min[c] = min[c].min(x[c]);
                    max[c] = max[c].max(x[c]);
                }
            }
        }
        (min, max)
    }

    /// u moved onto the mesh `other` (same NCOL): the orbit interpolated, the scalars kept.
    pub fn moved(&self, u: &DVector<f64>, other: &Mesh) -> DVector<f64> {
        let n = self.n();
        let nodes = self.period_index();
        let mut x = self
            .mesh
            .interpolate(&self.basis, &u.as_slice()[..nodes], n, other);
        x.extend_from_slice(&u.as_slice()[nodes..]);
        DVector::from_vec(x)
    }
}
