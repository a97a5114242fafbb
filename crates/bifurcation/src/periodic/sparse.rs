//! The collocation system as one sparse matrix, solved by faer's sparse LU (with its fill-reducing
//! ordering): a second solver to check the condensation against, and to compare their speed on
//! long meshes and many-mode models (`slosh-model`'s `cycles` benchmark, `docs/performance.md`).

use super::CyclePoint;
use super::collocation::Collocation;
use super::condensed::{Elimination, System};
use super::mesh::Mesh;
use crate::field::VectorField;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMat, Triplet};
use nalgebra::DVector;

impl System {
    /// The whole system as (row, column, value) entries and its right-hand side: the
    /// collocation rows interval by interval, the boundary rows, then the dense rows.
    pub fn triplets(&self) -> (Vec<(usize, usize, f64)>, Vec<f64>) {
        let (n, m, k) = (self.n, self.ncol, self.scalars);
        let cols = System::block_columns(n, m, k);
        let first_scalar = self.unknowns() - k;
        let mut entries = Vec::new();
        let mut rhs = Vec::with_capacity(self.unknowns());
        for (j, block) in self.blocks.iter().enumerate() {
            for (r, row) in block.chunks(cols).enumerate() {
                let at = j * m * n + r;
                for (c, &v) in row[..cols - 1].iter().enumerate() {
                    let column = if c < (m + 1) * n {
                        j * m * n + c
                    } else {
                        first_scalar + c - (m + 1) * n
                    };
                    if v != 0.0 {
                        entries.push((at, column, v));
                    }
                }
                rhs.push(row[cols - 1]);
            }
        }
        let last_node = self.ntst * m * n;
        for c in 0..n {
            let at = rhs.len();
            entries.push((at, c, 1.0));
            entries.push((at, last_node + c, self.end_signs[c]));
            rhs.push(self.periodic[c]);
        }
        for (row, value) in self.dense.iter().zip(&self.dense_rhs) {
            let at = rhs.len();
            entries.extend(
                row.iter()
                    .enumerate()
                    .filter(|(_, v)| **v != 0.0)
                    .map(|(c, &v)| (at, c, v)),
            );
            rhs.push(*value);
        }
        (entries, rhs)
    }
}

/// One Newton system of a cycle (its parameter held), to be solved both ways.
#[doc(hidden)]
pub struct SolverComparison {
    system: System,
    matrix: SparseColMat<usize, f64>,
    rhs: faer::Mat<f64>,
}

#[doc(hidden)]
impl SolverComparison {
    /// The system of the cycle `cycle` of `field` (parameter `index`, the others at
    /// `parameters`) on its own mesh, closed by the phase condition and the fixed parameter.
    pub fn at<F: VectorField + ?Sized>(
        field: &F,
        parameters: &[f64],
        index: usize,
        cycle: &CyclePoint,
    ) -> Result<SolverComparison, String> {
        let mut p = parameters.to_vec();
        p[index] = cycle.parameter;
        let mesh = Mesh {
            tau: cycle.mesh.clone(),
            ncol: cycle.ncol,
        };
        let colloc = Collocation::new(field, p, vec![index], mesh);
        let mut u: Vec<f64> = cycle.orbit.iter().flatten().copied().collect();
        u.extend([cycle.period, cycle.parameter]);
        let u = DVector::from_vec(u);
        let border = colloc.parameter_border(&u, cycle.parameter);
        let (system, _) = colloc.assemble(&u, &border)?;
        let (entries, rhs) = system.triplets();
        let size = rhs.len();
        let triplets: Vec<Triplet<usize, usize, f64>> = entries
            .iter()
            .map(|&(r, c, v)| Triplet::new(r, c, v))
            .collect();
        let matrix = SparseColMat::try_new_from_triplets(size, size, &triplets)
            .map_err(|e| format!("{e:?}"))?;
        let rhs = faer::Mat::from_fn(size, 1, |r, _| rhs[r]);
        Ok(SolverComparison {
            system,
            matrix,
            rhs,
        })
    }

    /// The unknowns.
    pub fn size(&self) -> usize {
        self.rhs.nrows()
    }

    /// The solution by condensation.
    pub fn condensed(&self) -> Option<DVector<f64>> {
        Elimination::new(self.system.clone()).map(|e| e.solution())
    }

    /// The symbolic analysis of the sparse LU (ordering and structure), which a continuation
    /// would do once per mesh.
    pub fn symbolic(&self) -> Option<SymbolicLu<usize>> {
        SymbolicLu::try_new(self.matrix.symbolic()).ok()
    }

    /// The solution by sparse LU, its symbolic analysis given.
    pub fn sparse_lu(&self, symbolic: &SymbolicLu<usize>) -> Option<DVector<f64>> {
        let lu = Lu::try_new_with_symbolic(symbolic.clone(), self.matrix.as_ref()).ok()?;
        let x = lu.solve(&self.rhs);
        Some(DVector::from_fn(self.size(), |r, _| x[(r, 0)]))
    }
}
