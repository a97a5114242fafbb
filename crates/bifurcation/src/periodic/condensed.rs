//! The linear systems of collocation, solved in O(NTST) by condensation (AUTO-07p's method).
//!
//! The unknowns are the orbit's values at the mesh nodes and k scalars (the period T and the
//! free parameters); the equations are the NCOL·n collocation equations of every interval, the
//! n boundary equations x(0) − x(1) = 0 (x(0) + x(1) = 0 for antiperiodic components) and k
//! dense rows (the phase condition and the arclength equation, or whatever else borders the
//! system). Each interval's equations involve only its own NCOL + 1 nodes and the scalars:
//!
//! 1. *condensation of the interior*: Gaussian elimination with partial pivoting within each
//!    interval removes its NCOL − 1 interior nodes, leaving n equations in its two boundary
//!    nodes and (T, μ);
//! 2. *the chain*: the boundary nodes x₁ … x_{NTST−1} are eliminated in turn, each from the
//!    2n equations that hold it (partial pivoting over both), leaving n equations in x₀, x_NTST
//!    and the scalars: P₀ x₀ + P₁ x_NTST + … = r;
//! 3. *the small system*: those n equations, the boundary rows and the k dense rows (whose
//!    coefficients on the eliminated nodes were eliminated along) form a (2n + k) system, solved
//!    by LU; back substitution then recovers every node.
//!
//! The same elimination gives the monodromy matrix of the linearized flow, −P₁⁻¹P₀ (the
//! discretized variational equation maps x₀ to x_NTST), and the sign of the whole system's
//! determinant (the product of the pivots), whose change marks a branch point.

use nalgebra::{DMatrix, DVector};

/// A bordered collocation system, assembled by [`super::collocation`].
#[derive(Debug, Clone)]
pub(crate) struct System {
    pub n: usize,
    pub ncol: usize,
    pub ntst: usize,
    /// The scalar unknowns after the nodes: T, then the free parameters.
    pub scalars: usize,
    /// Per interval, the (NCOL·n) × ((NCOL+1)·n + k + 1) rows, row-major: the coefficients of
    /// its nodes, of the scalars, then the right-hand side.
    pub blocks: Vec<Vec<f64>>,
    /// Right-hand side of the boundary rows x(0) + s∘x(1) = r.
    pub periodic: Vec<f64>,
    /// The signs s: −1 for a periodic component, +1 for an antiperiodic one.
    pub end_signs: Vec<f64>,
    /// k rows over all unknowns, with their right-hand sides.
    pub dense: Vec<Vec<f64>>,
    pub dense_rhs: Vec<f64>,
    /// Room for the chain's eliminated rows (see [`Elimination`]).
    chain: Vec<Vec<f64>>,
    /// The row exchanges of every interval's and every chain step's elimination, and the
    /// multiples of their pivot rows taken from each dense row: with the multipliers left in
    /// the eliminated rows, what [`Elimination::resolve`] replays on another right-hand side.
    block_pivots: Vec<Vec<usize>>,
    chain_pivots: Vec<Vec<usize>>,
    block_factors: Vec<Vec<f64>>,
    chain_factors: Vec<Vec<f64>>,
}

/// A right-hand side of a [`System`] alone: the NCOL·n rows of every interval in turn, the n
/// boundary rows and the dense rows.
#[derive(Debug, Clone)]
pub(crate) struct Rhs {
    pub blocks: Vec<f64>,
    pub periodic: Vec<f64>,
    pub dense: Vec<f64>,
}

/// Systems already solved, whose buffers the next system of the same shape reuses: Newton's
/// iterations allocate nothing (fresh buffers of this size cost as much as the elimination).
#[derive(Debug, Default)]
pub(crate) struct Pool(std::cell::RefCell<Vec<System>>);

impl Pool {
    /// A system of this shape, its entries to be overwritten.
    pub fn system(&self, n: usize, ncol: usize, ntst: usize, scalars: usize) -> System {
        let mut pool = self.0.borrow_mut();
        match pool
            .iter()
            .position(|s| (s.n, s.ncol, s.ntst, s.scalars) == (n, ncol, ntst, scalars))
        {
            Some(i) => pool.swap_remove(i),
            None => System::zeros(n, ncol, ntst, scalars),
        }
    }

    pub fn recycle(&self, system: System) {
        let mut pool = self.0.borrow_mut();
        if pool.len() < 8 {
            pool.push(system);
        }
    }
}

impl System {
    pub fn zeros(n: usize, ncol: usize, ntst: usize, scalars: usize) -> System {
        let unknowns = (ntst * ncol + 1) * n + scalars;
        System {
            n,
            ncol,
            ntst,
            scalars,
            blocks: vec![vec![0.0; ncol * n * System::block_columns(n, ncol, scalars)]; ntst],
            periodic: vec![0.0; n],
            end_signs: vec![-1.0; n],
            dense: vec![vec![0.0; unknowns]; scalars],
            dense_rhs: vec![0.0; scalars],
            chain: vec![
                vec![0.0; 2 * n * Elimination::chain_columns(n, scalars)];
                ntst.saturating_sub(1)
            ],
            block_pivots: vec![vec![0; (ncol - 1) * n]; ntst],
            chain_pivots: vec![vec![0; n]; ntst.saturating_sub(1)],
            block_factors: vec![vec![0.0; scalars * (ncol - 1) * n]; ntst],
            chain_factors: vec![vec![0.0; scalars * n]; ntst.saturating_sub(1)],
        }
    }

    /// Columns of an interval's rows: its NCOL + 1 nodes, the k scalars, the right-hand side.
    pub fn block_columns(n: usize, ncol: usize, scalars: usize) -> usize {
        (ncol + 1) * n + scalars + 1
    }

    pub fn unknowns(&self) -> usize {
        (self.ntst * self.ncol + 1) * self.n + self.scalars
    }
}

/// All bits of an f64 but its sign.
const MAGNITUDE: u64 = !(1 << 63);

/// Gaussian elimination with partial pivoting of the row-major `a` (`rows` × `cols`) on the
/// columns `first..first + k`: afterwards row s < k holds the pivot of column first + s, and
/// every row holds, in the pivot columns before its own (all of them for rows k..), the
/// multipliers of the pivot rows it was reduced by (as LAPACK's LU keeps them); `pivots[s]` is
/// the row exchanged with row s. Returns the sign of the product of the pivots (with the
/// exchanges), None if one is zero.
#[inline(always)]
fn eliminate(
    a: &mut [f64],
    rows: usize,
    cols: usize,
    first: usize,
    k: usize,
    pivots: &mut [usize],
) -> Option<f64> {
    let mut sign = 1.0;
    for s in 0..k {
        let c = first + s;
        // The last of the largest magnitudes; the bits of |x| order as total_cmp does (a NaN
        // above infinity), without its branches.
        let mut pivot = s;
        let mut largest = a[s * cols + c].to_bits() & MAGNITUDE;
        for r in s + 1..rows {
            let magnitude = a[r * cols + c].to_bits() & MAGNITUDE;
            if magnitude >= largest {
                (pivot, largest) = (r, magnitude);
            }
        }
        let value = a[pivot * cols + c];
        if value == 0.0 || !value.is_finite() {
            return None;
        }
        pivots[s] = pivot;
        if pivot != s {
            for col in 0..cols {
                a.swap(s * cols + col, pivot * cols + col);
            }
            sign = -sign;
        }
        if value < 0.0 {
            sign = -sign;
        }
        // The pivot row is zero in the pivot columns before c.
        let (top, bottom) = a.split_at_mut((s + 1) * cols);
        let pivot_row = &top[s * cols..];
        for row in bottom[..(rows - s - 1) * cols].chunks_exact_mut(cols) {
            // Tested before the division, which the test would otherwise wait for. A zero entry
            // keeps its own sign as its multiplier (0/pivot's could differ): no value changes.
            if row[c] != 0.0 {
                let factor = row[c] / value;
                for (x, p) in row[c + 1..].iter_mut().zip(&pivot_row[c + 1..]) {
                    *x -= factor * p;
                }
                for (x, p) in row[..first].iter_mut().zip(&pivot_row[..first]) {
                    *x -= factor * p;
                }
                row[c] = factor;
            }
        }
    }
    Some(sign)
}

/// Removes the pivot columns of the eliminated rows (as left by [`eliminate`]) from a dense row:
/// `global[col]` is where local column col (all but the right-hand side) is in the dense row;
/// `factors[s]` gets the multiple of pivot row s taken.
#[inline(always)]
fn eliminate_dense(
    a: &[f64],
    cols: usize,
    (first, k): (usize, usize),
    (row, rhs): (&mut [f64], &mut f64),
    global: &[usize],
    factors: &mut [f64],
) {
    for s in 0..k {
        let c = first + s;
        let pivot_row = &a[s * cols..(s + 1) * cols];
        let factor = row[global[c]] / pivot_row[c];
        factors[s] = factor;
        row[global[c]] = 0.0;
        if factor == 0.0 {
            continue;
        }
        // The pivot row's columns first..c hold multipliers, not coefficients.
        for (&g, v) in global[..first].iter().zip(&pivot_row[..first]) {
            row[g] -= factor * v;
        }
        for (&g, v) in global[c + 1..].iter().zip(&pivot_row[c + 1..cols - 1]) {
            row[g] -= factor * v;
        }
        *rhs -= factor * pivot_row[cols - 1];
    }
}

/// The row operations of [`eliminate`] (its `pivots` and the multipliers it left in `a`) on
/// another right-hand side b of its rows.
#[inline(always)]
fn forward(a: &[f64], cols: usize, (first, k): (usize, usize), pivots: &[usize], b: &mut [f64]) {
    // The multipliers moved with their rows at every later exchange: all exchanges first.
    for (s, &p) in pivots.iter().enumerate().take(k) {
        b.swap(s, p);
    }
    for s in 0..k {
        let (c, pivot) = (first + s, b[s]);
        if pivot != 0.0 {
            for (r, x) in b.iter_mut().enumerate().skip(s + 1) {
                *x -= a[r * cols + c] * pivot;
            }
        }
    }
}

/// The pivot columns of the eliminated rows, by back substitution, given every other column's
/// value in `x` (the right-hand side taken as zero when `homogeneous`). Several systems of one
/// shape at once, `x` holding their columns one after another: each row's sum waits on the
/// sum before it, and the processor overlaps the systems' independent sums.
#[inline(always)]
fn back_substitute(
    systems: &[impl AsRef<[f64]>],
    cols: usize,
    first: usize,
    k: usize,
    x: &mut [f64],
    homogeneous: bool,
) {
    for s in (0..k).rev() {
        let c = first + s;
        for (a, x) in systems.iter().zip(x.chunks_exact_mut(cols)) {
            let row = &a.as_ref()[s * cols..(s + 1) * cols];
            let mut sum = if homogeneous { 0.0 } else { row[cols - 1] };
            // Zero in the pivot columns before c; the rest of them are solved already.
            for (v, y) in row[..first].iter().zip(&x[..first]) {
                sum -= v * y;
            }
            for (v, y) in row[c + 1..cols - 1].iter().zip(&x[c + 1..cols - 1]) {
                sum -= v * y;
            }
            x[c] = sum / row[c];
        }
    }
}

/// A system after elimination: the pivot rows kept for back substitution.
#[derive(Debug, Clone)]
pub(crate) struct Elimination {
    n: usize,
    ncol: usize,
    ntst: usize,
    scalars: usize,
    /// Per interval, its rows after condensation (the first (NCOL−1)·n are pivot rows); per
    /// chain step j = 1 … NTST−1, 2n rows over [x₀ | xⱼ | xⱼ₊₁ | scalars | rhs].
    system: System,
    /// The n rows left in [x₀ | x_NTST | scalars | rhs].
    last: Vec<f64>,
    /// The solution of the small system: x₀, x_NTST, the scalars; and its factors.
    small: DVector<f64>,
    lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    /// The small system's determinant times the sign of the pivots before it: the sign of the
    /// whole system's determinant, from a factor that is continuous where it vanishes.
    pub small_det: f64,
}

impl Elimination {
    fn chain_columns(n: usize, scalars: usize) -> usize {
        3 * n + scalars + 1
    }

    /// Eliminates the system; None where it is singular. The row operations are compiled for
    /// the widest vectors the machine has (AVX2 and FMA on x86-64), chosen when run.
    pub fn new(system: System) -> Option<Elimination> {
        pulp::Arch::new().dispatch(|| Elimination::eliminated(system))
    }

    #[inline(always)]
    fn eliminated(mut system: System) -> Option<Elimination> {
        let (n, m, ntst, k) = (system.n, system.ncol, system.ntst, system.scalars);
        let cols = System::block_columns(n, m, k);
        let interior = (m - 1) * n;
        let first_scalar = system.unknowns() - k;
        let mut sign = 1.0;
        // Where each column of an interval's rows is among all the unknowns.
        let mut global = vec![0; cols - 1];
        for (i, g) in global[(m + 1) * n..].iter_mut().enumerate() {
            *g = first_scalar + i;
        }
        let System {
            blocks,
            dense,
            dense_rhs,
            block_pivots,
            block_factors,
            ..
        } = &mut system;
        for (j, block) in blocks.iter_mut().enumerate() {
            sign *= eliminate(block, m * n, cols, n, interior, &mut block_pivots[j])?;
            for (c, g) in global.iter_mut().enumerate().take((m + 1) * n) {
                *g = j * m * n + c;
            }
            let factors = block_factors[j].chunks_exact_mut(interior);
            for ((row, rhs), factors) in dense.iter_mut().zip(dense_rhs.iter_mut()).zip(factors) {
                eliminate_dense(block, cols, (n, interior), (row, rhs), &global, factors);
            }
        }
        // The condensed rows of interval j: [left | right | scalars | rhs].
        let condensed = |block: &[f64], r: usize, out: &mut [f64], left: usize, right: usize| {
            let row = &block[(interior + r) * cols..(interior + r + 1) * cols];
            for c in 0..n {
                out[left + c] = row[c];
                out[right + c] = row[m * n + c];
            }
            out[right + n..].copy_from_slice(&row[(m + 1) * n..]);
        };
        let chain_cols = Elimination::chain_columns(n, k);
        let small_cols = 2 * n + k + 1;
        // The running rows over [x₀ | x_current | scalars | rhs].
        let mut running = vec![0.0; n * small_cols];
        for r in 0..n {
            let row = &mut running[r * small_cols..(r + 1) * small_cols];
            condensed(&system.blocks[0], r, row, 0, n);
        }
        let mut chain = std::mem::take(&mut system.chain);
        let mut chain_global = vec![0; chain_cols - 1];
        for (i, g) in chain_global[3 * n..].iter_mut().enumerate() {
            *g = first_scalar + i;
        }
        for j in 1..ntst {
            let a = &mut chain[j - 1];
            a.fill(0.0);
            for r in 0..n {
                let old = &running[r * small_cols..(r + 1) * small_cols];
                let row = &mut a[r * chain_cols..(r + 1) * chain_cols];
                row[..2 * n].copy_from_slice(&old[..2 * n]);
                row[3 * n..].copy_from_slice(&old[2 * n..]);
                let row = &mut a[(n + r) * chain_cols..(n + r + 1) * chain_cols];
                condensed(&system.blocks[j], r, row, n, 2 * n);
            }
            sign *= eliminate(a, 2 * n, chain_cols, n, n, &mut system.chain_pivots[j - 1])?;
            for c in 0..n {
                chain_global[c] = c;
                chain_global[n + c] = j * m * n + c;
                chain_global[2 * n + c] = (j + 1) * m * n + c;
            }
            let factors = system.chain_factors[j - 1].chunks_exact_mut(n);
            let dense = system.dense.iter_mut().zip(system.dense_rhs.iter_mut());
            for ((row, rhs), factors) in dense.zip(factors) {
                eliminate_dense(a, chain_cols, (n, n), (row, rhs), &chain_global, factors);
            }
            for r in 0..n {
                let row = &a[(n + r) * chain_cols..(n + r + 1) * chain_cols];
                let new = &mut running[r * small_cols..(r + 1) * small_cols];
                new[..n].copy_from_slice(&row[..n]);
                new[n..2 * n].copy_from_slice(&row[2 * n..3 * n]);
                new[2 * n..].copy_from_slice(&row[3 * n..]);
            }
        }
        // The small system in [x₀ | x_NTST | scalars].
        let size = 2 * n + k;
        let last_node = ntst * m * n;
        let mut small = DMatrix::zeros(size, size);
        let mut rhs = DVector::zeros(size);
        for r in 0..n {
            for c in 0..size {
                small[(r, c)] = running[r * small_cols + c];
            }
            rhs[r] = running[r * small_cols + size];
            small[(n + r, r)] = 1.0;
            small[(n + r, n + r)] = system.end_signs[r];
            rhs[n + r] = system.periodic[r];
        }
        for (d, (row, value)) in system.dense.iter().zip(&system.dense_rhs).enumerate() {
            for c in 0..n {
                small[(2 * n + d, c)] = row[c];
                small[(2 * n + d, n + c)] = row[last_node + c];
            }
            for i in 0..k {
                small[(2 * n + d, 2 * n + i)] = row[first_scalar + i];
            }
            rhs[2 * n + d] = *value;
        }
        let lu = small.lu();
        let small_det = lu.determinant();
        let solution = lu.solve(&rhs).filter(|x| x.iter().all(|v| v.is_finite()))?;
        system.chain = chain;
        Some(Elimination {
            n,
            ncol: m,
            ntst,
            scalars: k,
            system,
            last: running,
            small: solution,
            lu,
            small_det: small_det * sign,
        })
    }

    /// Solves the same matrix for another right-hand side (`rhs`, laid out as an assembled
    /// system's: the NCOL·n rows of every interval, the boundary rows, the dense rows) by the
    /// row operations the elimination recorded: a forward and a back substitution, no new
    /// elimination. Afterwards [`Elimination::solution`] is that right-hand side's solution.
    pub fn resolve(&mut self, rhs: &Rhs) -> Result<(), String> {
        pulp::Arch::new().dispatch(|| self.resolved(rhs))
    }

    #[inline(always)]
    fn resolved(&mut self, rhs: &Rhs) -> Result<(), String> {
        let (n, m, ntst, k) = (self.n, self.ncol, self.ntst, self.scalars);
        let cols = System::block_columns(n, m, k);
        let interior = (m - 1) * n;
        let system = &mut self.system;
        let mut dense_rhs = rhs.dense.clone();
        let mut b = vec![0.0; m * n];
        let mut condensed = vec![0.0; ntst * n];
        for j in 0..ntst {
            b.copy_from_slice(&rhs.blocks[j * m * n..(j + 1) * m * n]);
            let block = &mut system.blocks[j];
            forward(block, cols, (n, interior), &system.block_pivots[j], &mut b);
            let factors = system.block_factors[j].chunks_exact(interior);
            for (d, factors) in dense_rhs.iter_mut().zip(factors) {
                *d -= factors.iter().zip(&b).map(|(f, x)| f * x).sum::<f64>();
            }
            for (r, x) in b.iter().enumerate() {
                block[r * cols + cols - 1] = *x;
            }
            condensed[j * n..(j + 1) * n].copy_from_slice(&b[interior..]);
        }
        let chain_cols = Elimination::chain_columns(n, k);
        let mut running = condensed[..n].to_vec();
        let mut c = vec![0.0; 2 * n];
        for j in 1..ntst {
            c[..n].copy_from_slice(&running);
            c[n..].copy_from_slice(&condensed[j * n..(j + 1) * n]);
            let a = &mut system.chain[j - 1];
            forward(a, chain_cols, (n, n), &system.chain_pivots[j - 1], &mut c);
            let factors = system.chain_factors[j - 1].chunks_exact(n);
            for (d, factors) in dense_rhs.iter_mut().zip(factors) {
                *d -= factors.iter().zip(&c).map(|(f, x)| f * x).sum::<f64>();
            }
            for (r, x) in c.iter().enumerate() {
                a[r * chain_cols + chain_cols - 1] = *x;
            }
            running.copy_from_slice(&c[n..]);
        }
        let small = DVector::from_iterator(
            2 * n + k,
            running
                .iter()
                .chain(&rhs.periodic)
                .chain(&dense_rhs)
                .copied(),
        );
        self.small = self
            .lu
            .solve(&small)
            .filter(|x| x.iter().all(|v| v.is_finite()))
            .ok_or("the collocation system is singular")?;
        Ok(())
    }

    /// The scalar unknowns.
    pub fn scalars(&self) -> usize {
        self.scalars
    }

    /// The buffers, for the next system of the same shape ([`Pool`]).
    pub fn recycle(self) -> System {
        self.system
    }

    /// The solution of the whole system: every node, then the scalars.
    pub fn solution(&self) -> DVector<f64> {
        let n = self.n;
        let x0 = self.small.rows(0, n).clone_owned();
        let xn = self.small.rows(n, n).clone_owned();
        let scalars: Vec<f64> = self
            .small
            .rows(2 * n, self.scalars)
            .iter()
            .copied()
            .collect();
        self.fill(&x0, &xn, &scalars, false)
    }

    /// Every node of the solution of the homogeneous variational problem (no right-hand side,
    /// the scalars fixed) with x(0) = x0 and x(1) = x1: an eigenfunction of the monodromy
    /// matrix, with x1 = μ x0.
    pub fn propagate(&self, x0: &DVector<f64>, x1: &DVector<f64>) -> DVector<f64> {
        let v = self.fill(x0, x1, &vec![0.0; self.scalars], true);
        v.rows(0, v.len() - self.scalars).clone_owned()
    }

    /// Every node by back substitution, from the two end nodes and the scalars; the
    /// right-hand side taken as zero when `homogeneous`.
    fn fill(
        &self,
        x0: &DVector<f64>,
        xn: &DVector<f64>,
        scalars: &[f64],
        homogeneous: bool,
    ) -> DVector<f64> {
        pulp::Arch::new().dispatch(|| self.filled(x0, xn, scalars, homogeneous))
    }

    #[inline(always)]
    fn filled(
        &self,
        x0: &DVector<f64>,
        xn: &DVector<f64>,
        scalars: &[f64],
        homogeneous: bool,
    ) -> DVector<f64> {
        let (n, m, k) = (self.n, self.ncol, self.scalars);
        let ntst = self.ntst;
        let unknowns = (ntst * m + 1) * n + k;
        let mut u = DVector::zeros(unknowns);
        u.rows_mut(0, n).copy_from(x0);
        u.rows_mut(ntst * m * n, n).copy_from(xn);
        u.rows_mut(unknowns - k, k).copy_from_slice(scalars);
        // Boundary nodes, from the last chain step back.
        let chain_cols = Elimination::chain_columns(n, k);
        let mut local = vec![0.0; chain_cols];
        local[3 * n..3 * n + k].copy_from_slice(scalars);
        for j in (1..ntst).rev() {
            local[..n].copy_from_slice(x0.as_slice());
            local[2 * n..3 * n]
                .copy_from_slice(&u.as_slice()[(j + 1) * m * n..(j + 1) * m * n + n]);
            back_substitute(
                std::slice::from_ref(&self.system.chain[j - 1]),
                chain_cols,
                n,
                n,
                &mut local,
                homogeneous,
            );
            u.rows_mut(j * m * n, n).copy_from_slice(&local[n..2 * n]);
        }
        // Interior nodes of every interval, four intervals at a time.
        const AT_ONCE: usize = 4;
        let cols = System::block_columns(n, m, k);
        let mut local = vec![0.0; AT_ONCE * cols];
        for x in local.chunks_exact_mut(cols) {
            x[(m + 1) * n..(m + 1) * n + k].copy_from_slice(scalars);
        }
        for (group, systems) in self.system.blocks.chunks(AT_ONCE).enumerate() {
            let local = &mut local[..systems.len() * cols];
            for (i, x) in local.chunks_exact_mut(cols).enumerate() {
                let j = group * AT_ONCE + i;
                x[..(m + 1) * n].fill(0.0);
                x[..n].copy_from_slice(&u.as_slice()[j * m * n..j * m * n + n]);
                x[m * n..(m + 1) * n]
                    .copy_from_slice(&u.as_slice()[(j + 1) * m * n..(j + 1) * m * n + n]);
            }
            back_substitute(systems, cols, n, (m - 1) * n, local, homogeneous);
            for (i, x) in local.chunks_exact(cols).enumerate() {
                let j = group * AT_ONCE + i;
                u.rows_mut(j * m * n + n, (m - 1) * n)
                    .copy_from_slice(&x[n..m * n]);
            }
        }
        u
    }

    /// The monodromy matrix −P₁⁻¹P₀ of the discretized variational equation; None when P₁ is
    /// singular (a multiplier at infinity).
    pub fn monodromy(&self) -> Option<DMatrix<f64>> {
        let n = self.n;
        let cols = 2 * n + self.scalars + 1;
        let p0 = DMatrix::from_fn(n, n, |r, c| self.last[r * cols + c]);
        let p1 = DMatrix::from_fn(n, n, |r, c| self.last[r * cols + n + c]);
        let m = p1.lu().solve(&p0)?;
        m.iter().all(|v| v.is_finite()).then(|| -m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A system of random entries (a fixed linear congruential sequence) of this shape.
    fn random_system(n: usize, ncol: usize, ntst: usize, scalars: usize, seed: u64) -> System {
        let mut state = seed;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut system = System::zeros(n, ncol, ntst, scalars);
        for block in &mut system.blocks {
            block.iter_mut().for_each(|x| *x = next());
        }
        system.periodic.iter_mut().for_each(|x| *x = next());
        for row in &mut system.dense {
            row.iter_mut().for_each(|x| *x = next());
        }
        system.dense_rhs.iter_mut().for_each(|x| *x = next());
        system
    }

    /// The right-hand side of `system`, as [`Elimination::resolve`] takes it.
    fn rhs_of(system: &System) -> Rhs {
        let cols = System::block_columns(system.n, system.ncol, system.scalars);
        Rhs {
            blocks: system
                .blocks
                .iter()
                .flat_map(|b| b.chunks_exact(cols).map(|row| row[cols - 1]))
                .collect(),
            periodic: system.periodic.clone(),
            dense: system.dense_rhs.clone(),
        }
    }

    #[test]
    fn a_second_right_hand_side_solved_by_the_recorded_operations_is_a_fresh_elimination() {
        for (n, ncol, ntst, scalars) in [(2, 3, 5, 2), (3, 4, 7, 3), (6, 4, 40, 2)] {
            let first = random_system(n, ncol, ntst, scalars, 1);
            let second = {
                let other = random_system(n, ncol, ntst, scalars, 2);
                let mut s = first.clone();
                let cols = System::block_columns(n, ncol, scalars);
                for (block, from) in s.blocks.iter_mut().zip(&other.blocks) {
                    for (row, f) in block.chunks_exact_mut(cols).zip(from.chunks_exact(cols)) {
                        row[cols - 1] = f[cols - 1];
                    }
                }
                s.periodic = other.periodic.clone();
                s.dense_rhs = other.dense_rhs.clone();
                s
            };
            let fresh = Elimination::new(second.clone()).unwrap().solution();
            let mut replayed = Elimination::new(first).unwrap();
            replayed.resolve(&rhs_of(&second)).unwrap();
            let replayed = replayed.solution();
            let error = (&replayed - &fresh).amax() / fresh.amax();
            assert!(error < 1e-12, "n {n}, NTST {ntst}: {error:e}");
        }
    }
}
