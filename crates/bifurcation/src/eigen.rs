//! Eigenvalues and singular value decompositions that always return.
//!
//! nalgebra's Schur iteration has no iteration cap in `complex_eigenvalues` and never returns
//! on some real matrices, for instance the Jacobian of an undamped circulatory system with two
//! pairs of imaginary eigenvalues near each other (about one in ten random matrices of that
//! class). Here nalgebra's Schur form is tried with a capped number of iterations, on the
//! matrix and then, where that fails, on the matrix balanced (a diagonal similarity, which
//! keeps the eigenvalues), and faer's
//! eigenvalue solver (itself capped) takes over where nalgebra gives up. Only a failure of
//! both is an error; every answer is checked against the trace. Every decomposition the crate
//! uses goes through here.

use nalgebra::{Complex, ComplexField, DMatrix, Dyn, SVD};
use std::fmt;

/// Why a decomposition failed.
#[derive(Debug, Clone, PartialEq)]
pub struct EigenError(pub String);

impl fmt::Display for EigenError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for EigenError {}

/// The eigenvalues of a real square matrix, and the size of their rounding errors.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// In no particular order; complex ones come in conjugate pairs.
    pub eigenvalues: Vec<Complex<f64>>,
    /// The Frobenius norm of the matrix balanced (see `Sizes::balanced_norm`): the
    /// eigenvalues are exact for a matrix within about ε times this of the given one.
    pub scale: f64,
}

/// Schur sweeps allowed to nalgebra per row before faer takes over (it needs 2–4 per
/// eigenvalue when it converges at all).
const SWEEPS_PER_ROW: usize = 30;

/// The eigenvalues of `a`, balanced first; an error only if both solvers fail or an entry is
/// not finite.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Spectrum, EigenError> {
    let n = a.nrows();
    if n != a.ncols() {
        return Err(EigenError(format!(
            "eigenvalues of a {n}×{} matrix: it is not square",
            a.ncols()
        )));
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(EigenError(
            "the matrix has entries that are NaN or infinite".into(),
        ));
    }
    if n == 0 {
        // nalgebra's Schur form of an empty matrix overflows a subtraction.
        return Ok(Spectrum {
            eigenvalues: Vec::new(),
            scale: 0.0,
        });
    }
    // Far from 1, scaled by a power of two to entries at most 1 (exact): nalgebra's Schur form
    // loses the eigenvalues of a matrix with entries near 1e-300 (its 2×2 blocks underflow),
    // and its balancing never ends on entries near 1e300 (the squared norms overflow).
    let largest = a.amax();
    let unit = if largest > 0.0 && !(1e-100..=1e100).contains(&largest) {
        2f64.powi((largest.log2().ceil() as i32).clamp(-1074, 1023))
    } else {
        1.0
    };
    let scaled = || if unit == 1.0 { a.clone() } else { a / unit };
    let first = scaled();
    let sizes = Sizes::of(&first);
    let size = sizes.balanced_norm();
    let scale = size * unit;
    let trace = first.trace();
    // The sum of the eigenvalues is the trace: a cheap check of either solver's answer.
    let consistent = |values: &[Complex<f64>]| {
        let sum: Complex<f64> = values.iter().sum();
        values.len() == n
            && (sum.re - trace).abs() <= 1e-10 * (size + trace.abs()) * n as f64
            && sum.im.abs() <= 1e-10 * size * n as f64
    };
    let schur = |m: DMatrix<f64>| {
        nalgebra::linalg::Schur::try_new(m, f64::EPSILON, SWEEPS_PER_ROW * n)
            .map(|schur| {
                schur
                    .complex_eigenvalues()
                    .iter()
                    .copied()
                    .collect::<Vec<_>>()
            })
            .filter(|values| consistent(values))
    };
    // A graded matrix (a mode 1e10 faster than the others, say) first to faer: nalgebra's
    // Schur form gets its slow eigenvalues wrong (1e-3 where faer and LAPACK agree on 1.08).
    if sizes.graded()
        && let Ok(values) = faer_eigenvalues(&first)
        && consistent(&values)
    {
        let eigenvalues = values.into_iter().map(|z| z * unit).collect();
        return Ok(Spectrum { eigenvalues, scale });
    }
    // The matrix as given first: balancing, which helps the iteration converge, costs
    // accuracy on the well-scaled matrices of mechanical models (the characteristic
    // polynomials built from the eigenvalues lose a digit), and time.
    let values = match schur(first) {
        Some(values) => values,
        None => {
            let mut balanced = scaled();
            if n > 1 {
                nalgebra::linalg::balancing::balance_parlett_reinsch(&mut balanced);
                if balanced.iter().any(|x| !x.is_finite()) {
                    balanced = scaled();
                }
            }
            match schur(balanced.clone()) {
                Some(values) => values,
                None => {
                    let values = faer_eigenvalues(&balanced)?;
                    if !consistent(&values) {
                        return Err(EigenError(format!(
                            "the eigenvalues of this {n}×{n} matrix do not sum to its trace"
                        )));
                    }
                    values
                }
            }
        }
    };
    let eigenvalues = if unit == 1.0 {
        values
    } else {
        values.into_iter().map(|z| z * unit).collect()
    };
    Ok(Spectrum { eigenvalues, scale })
}

/// The scales of a matrix's rows and columns: each diagonal entry, and the norms of each row
/// and its column without it.
struct Sizes {
    diagonal: Vec<f64>,
    rows: Vec<f64>,
    columns: Vec<f64>,
}

impl Sizes {
    fn of(a: &DMatrix<f64>) -> Sizes {
        let n = a.nrows();
        let off = |values: &mut dyn Iterator<Item = (usize, f64)>, i: usize| {
            values
                .filter(|&(j, _)| j != i)
                .map(|(_, x)| x * x)
                .sum::<f64>()
                .sqrt()
        };
        Sizes {
            diagonal: (0..n).map(|i| a[(i, i)]).collect(),
            rows: (0..n)
                .map(|i| off(&mut a.row(i).iter().copied().enumerate(), i))
                .collect(),
            columns: (0..n)
                .map(|i| off(&mut a.column(i).iter().copied().enumerate(), i))
                .collect(),
        }
    }

    /// The Frobenius norm the matrix would have balanced (each row and its column scaled to
    /// the same size, as a diagonal similarity does): √Σᵢ (aᵢᵢ² + 2‖rowᵢ‖‖colᵢ‖). This is the
    /// size rounding errors of the eigenvalues go with: [[0, 1], [−1e14, 0]] has norm 1e14
    /// but eigenvalues ±1e7i, computed to about 1e-16 of 1e7.
    fn balanced_norm(&self) -> f64 {
        (0..self.diagonal.len())
            .map(|i| self.diagonal[i].powi(2) + 2.0 * self.rows[i] * self.columns[i])
            .sum::<f64>()
            .sqrt()
    }

    /// Whether the scales of the rows and columns (with the diagonal) span more than 1e12: the
    /// small eigenvalues of such a graded matrix are then at the mercy of how the solver
    /// deflates the large ones.
    fn graded(&self) -> bool {
        let sizes: Vec<f64> = (0..self.diagonal.len())
            .map(|i| self.diagonal[i].abs() + (self.rows[i] * self.columns[i]).sqrt())
            .filter(|&p| p > 0.0)
            .collect();
        let largest = sizes.iter().copied().fold(0.0, f64::max);
        let smallest = sizes.iter().copied().fold(f64::INFINITY, f64::min);
        largest > 1e12 * smallest
    }
}

/// The second solver.
fn faer_eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, EigenError> {
    let m = faer::Mat::<f64>::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)]);
    let values = m.eigenvalues().map_err(|_| {
        EigenError(format!(
            "no eigenvalues: neither nalgebra's nor faer's QR iteration converged on this {}×{} \
             matrix",
            a.nrows(),
            a.ncols()
        ))
    })?;
    Ok(values
        .into_iter()
        .map(|z| Complex::new(z.re, z.im))
        .collect())
}

/// The singular value decomposition of `a` (real or complex), with U and Vᴴ, in a capped
/// number of iterations.
pub fn svd<T: ComplexField<RealField = f64>>(
    a: DMatrix<T>,
) -> Result<SVD<T, Dyn, Dyn>, EigenError> {
    let (rows, columns) = a.shape();
    if a.iter().any(|x| !x.is_finite()) {
        return Err(EigenError(
            "singular values of a matrix with NaN or infinite entries".into(),
        ));
    }
    // nalgebra's own tolerance, 5ε: with ε itself its SVD of some complex 2×2 matrices is
    // wrong (‖UΣVᴴ − A‖ = 0.2‖A‖), so the factors are checked as well.
    let svd = SVD::try_new(
        a.clone(),
        true,
        true,
        5.0 * f64::EPSILON,
        SWEEPS_PER_ROW * rows.max(columns).max(1) * 4,
    )
    .ok_or_else(|| {
        EigenError(format!(
            "the singular value iteration did not converge on this {rows}×{columns} matrix"
        ))
    })?;
    let (Some(u), Some(v_t)) = (&svd.u, &svd.v_t) else {
        return Err(EigenError("the SVD has no singular vectors".into()));
    };
    let sigma = DMatrix::from_fn(u.ncols(), v_t.nrows(), |i, j| {
        if i == j {
            T::from_real(svd.singular_values[i])
        } else {
            T::zero()
        }
    });
    // Relative to the largest entry, so that the norms of huge matrices do not overflow.
    let largest = a.iter().map(|x| x.clone().modulus()).fold(0.0, f64::max);
    let unit = T::from_real(if largest > 0.0 { largest } else { 1.0 });
    let error = ((u * sigma * v_t - &a) / unit.clone()).norm();
    let accurate = error <= 1e-10 * (a.clone() / unit).norm().max(f64::MIN_POSITIVE);
    if !accurate {
        return Err(EigenError(format!(
            "the singular value decomposition of this {rows}×{columns} matrix is inaccurate \
             (‖UΣVᴴ − A‖ = {error:.2e})"
        )));
    }
    Ok(svd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_circulatory_matrix_on_which_nalgebra_never_returns() {
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 1.0, 0.0, 0.0, -0.25, 0.0, -0.25, 0.0, 0.0, 0.0, 0.0, 1.0, 1.25, 0.0, -0.75,
                0.0,
            ],
        );
        let spectrum = eigenvalues(&a).expect("eigenvalues");
        // λ⁴ + λ² + 1/2 = 0: λ² = (−1 ± i)/2, so λ = ±0.3217971 ± 0.7768870i.
        for z in &spectrum.eigenvalues {
            let l2 = z * z;
            let residual = l2 * l2 + l2 + 0.5;
            assert!(residual.norm() < 1e-14, "{z}: {residual}");
            assert!((z.re.abs() - 0.32179712645279).abs() < 1e-12, "{z}");
        }
    }

    #[test]
    fn the_complex_matrix_whose_svd_nalgebra_gets_wrong_at_tolerance_epsilon() {
        // A − iωI at a Hopf point near a Bogdanov–Takens point: with ε as its tolerance,
        // nalgebra returns factors with ‖UΣVᴴ − A‖ = 0.23 for this matrix.
        let omega = 0.05256893361938263;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -0.002763492781879027, 0.0])
            .map(|x| Complex::new(x, 0.0))
            - DMatrix::identity(2, 2) * Complex::new(0.0, omega);
        let svd = svd(a.clone()).expect("an accurate SVD");
        let sigma = DMatrix::from_diagonal(&svd.singular_values.map(|s| Complex::new(s, 0.0)));
        let product = svd.u.unwrap() * sigma * svd.v_t.unwrap();
        assert!((product - a).norm() < 1e-14);
    }

    #[test]
    fn extreme_magnitudes_return_and_scale_back() {
        for unit in [1e300, 1e-300, 1.0] {
            let a =
                DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -4.0, 0.0, 1e-20, 0.0, 0.0, -1.0])
                    * unit;
            let spectrum = eigenvalues(&a).expect("eigenvalues");
            let mut values = spectrum.eigenvalues.clone();
            values.sort_by(|x, y| x.im.total_cmp(&y.im));
            // ±2i and −1, times the unit.
            assert!((values[0] - Complex::new(0.0, -2.0 * unit)).norm() <= 1e-12 * unit);
            assert!((values[1] - Complex::new(-unit, 0.0)).norm() <= 1e-12 * unit);
            assert!((values[2] - Complex::new(0.0, 2.0 * unit)).norm() <= 1e-12 * unit);
            assert!(spectrum.scale.is_finite() && spectrum.scale > 0.0);
        }
    }

    #[test]
    fn the_slow_eigenvalues_of_a_graded_matrix_are_right() {
        // A fast damped mode (−1e20) coupled to a slow 2×2 system with eigenvalues 1 and −2.
        let a = DMatrix::from_row_slice(3, 3, &[-1e20, 8.0, 3.0, 0.0, -0.5, 1.5, 0.0, 1.5, -0.5]);
        let spectrum = eigenvalues(&a).expect("eigenvalues");
        let mut slow: Vec<f64> = spectrum
            .eigenvalues
            .iter()
            .map(|z| z.re)
            .filter(|x| x.abs() < 10.0)
            .collect();
        slow.sort_by(f64::total_cmp);
        assert!(
            (slow[0] + 2.0).abs() < 1e-12 && (slow[1] - 1.0).abs() < 1e-12,
            "{slow:?}"
        );
    }

    #[test]
    fn empty_one_by_one_and_non_finite() {
        assert!(
            eigenvalues(&DMatrix::zeros(0, 0))
                .unwrap()
                .eigenvalues
                .is_empty()
        );
        let one = eigenvalues(&DMatrix::from_element(1, 1, -2.5)).unwrap();
        assert_eq!(one.eigenvalues, vec![Complex::new(-2.5, 0.0)]);
        let nan = DMatrix::from_element(2, 2, f64::NAN);
        assert!(eigenvalues(&nan).unwrap_err().0.contains("NaN"));
        assert!(eigenvalues(&DMatrix::zeros(2, 3)).is_err());
    }
}
