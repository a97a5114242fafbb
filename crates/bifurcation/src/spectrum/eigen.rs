//! Eigenvalues and singular value decompositions that always return.
//!
//! nalgebra's Schur iteration has no iteration cap in `complex_eigenvalues` and never returns
//! on some real matrices, for instance the Jacobian of an undamped circulatory system with two
//! pairs of imaginary eigenvalues near each other (about one in ten random matrices of that
//! class). Here the crate's own capped Hessenberg QR iteration (`hessenberg_qr`)
//! comes first; where it gives up, nalgebra's Schur form with a capped number of iterations,
//! on the matrix and then on the matrix balanced (a diagonal similarity, which keeps the
//! eigenvalues); and faer's eigenvalue solver (itself capped) last, and first on graded
//! matrices. A matrix graded, far from balanced or far from 1 in size loses first the rows
//! and columns a permutation isolates, and is balanced where that shrinks it. Only a failure
//! of all is an error; every answer is checked against the trace.
//! Every decomposition the crate uses goes through here.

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
    /// For each eigenvalue, the size its rounding error goes with: it is within about ε
    /// times this of the exact one. The Frobenius norm of the matrix balanced (see
    /// `Sizes::balanced_norm`), or, for an eigenvalue within the neutral band of that,
    /// the smaller scale its own sensitivity gives (`sensitivity`).
    pub scales: Vec<f64>,
}

/// Schur sweeps allowed to nalgebra per row before faer takes over (it needs 2–4 per
/// eigenvalue when it converges at all).
const SWEEPS_PER_ROW: usize = 30;

/// The eigenvalues of `a`; an error only if both solvers fail or an entry is not finite.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Spectrum, EigenError> {
    let n = a.nrows();
    if n != a.ncols() {
        return Err(EigenError(format!(
            "eigenvalues of a {n}×{} matrix: it is not square",
            a.ncols()
        )));
    }
    let sizes = Sizes::of(a);
    if sizes.frobenius.is_nan() {
        return Err(non_finite());
    }
    // A matrix graded, far from balanced (its norm far above the balanced one: a stiff
    // spring) or far from 1 in size is prepared first. A state that no other state drives,
    // or that drives none (a huge damping of a velocity nothing else depends on, say), has
    // its diagonal entry as an eigenvalue exactly; taken out, it no longer sets the scale
    // the others are computed to.
    if sizes.prepared_first() {
        if let Some(spectrum) = without_isolated(a)? {
            return Ok(spectrum);
        }
        // Off-diagonal entries far apart in size (a stiff spring) come together when the
        // matrix is balanced, and the solvers' errors shrink with them (a pitch spring 1e20
        // stiff gave 5e10 for ±9e9i unbalanced); a large diagonal entry does not move.
        if let Some(balanced) = balanced(a) {
            return spectrum_of(&balanced, &Sizes::of(&balanced));
        }
    }
    spectrum_of(a, &sizes)
}

/// The spectrum of the square matrix `a` of sizes `sizes`, isolated and balanced already if
/// that was to be done.
fn spectrum_of(a: &DMatrix<f64>, sizes: &Sizes) -> Result<Spectrum, EigenError> {
    let n = a.nrows();
    // Far from 1, scaled by a power of two to entries at most 1 (exact): nalgebra's Schur form
    // loses the eigenvalues of a matrix with entries near 1e-300 (its 2×2 blocks underflow),
    // its balancing never ends on entries near 1e300 (the squared norms overflow), and the
    // products of squared norms in `Sizes` must stay finite.
    // (A Frobenius norm of 0 may be squares that underflowed.)
    let rescaled;
    let (sizes, unit) = if (1e-50..=1e50).contains(&sizes.frobenius) {
        (sizes, 1.0)
    } else {
        let largest = a.amax();
        if !largest.is_finite() {
            return Err(non_finite());
        }
        if largest == 0.0 {
            (sizes, 1.0)
        } else {
            let unit = 2f64.powi((largest.log2().ceil() as i32).clamp(-1074, 1023));
            rescaled = Sizes::of(&(a / unit));
            (&rescaled, unit)
        }
    };
    // nalgebra's Schur form of an empty matrix overflows a subtraction.
    let values = if n == 0 {
        Vec::new()
    } else {
        solve(a, unit, sizes.balanced_norm, sizes.graded)?
    };
    Ok(Spectrum::of(
        a,
        values,
        sizes.balanced_norm * unit,
        sizes.graded,
    ))
}

/// The eigenvalues of the nonempty matrix `m`, of balanced norm `size` once divided by
/// `unit`: the crate's own Hessenberg QR iteration, then nalgebra's Schur form with a capped
/// number of iterations on the matrix balanced, then faer's (first, on a `graded` matrix),
/// each answer checked against the trace.
fn solve(
    m: &DMatrix<f64>,
    unit: f64,
    size: f64,
    graded: bool,
) -> Result<Vec<Complex<f64>>, EigenError> {
    let n = m.nrows();
    let scaled = || if unit == 1.0 { m.clone() } else { m / unit };
    let trace = m.trace() / unit;
    // The sum of the eigenvalues is the trace: a cheap check of either solver's answer.
    let consistent = |values: &[Complex<f64>]| {
        let sum: Complex<f64> = values.iter().sum();
        values.len() == n
            && (sum.re - trace).abs() <= 1e-10 * (size + trace.abs()) * n as f64
            && sum.im.abs() <= 1e-10 * size * n as f64
    };
    let schur = |m: DMatrix<f64>| {
        nalgebra::linalg::Schur::try_new(m, f64::EPSILON, SWEEPS_PER_ROW * n)
            .map(|schur| Vec::from(schur.complex_eigenvalues().data))
            .filter(|values| consistent(values))
    };
    let unscaled = |values: Vec<Complex<f64>>| {
        if unit == 1.0 {
            values
        } else {
            values.into_iter().map(|z| z * unit).collect()
        }
    };
    // A graded matrix (a mode 1e10 faster than the others, say) first to faer: nalgebra's
    // Schur form gets its slow eigenvalues wrong (1e-3 where faer and LAPACK agree on 1.08).
    if graded
        && let Ok(values) = faer_eigenvalues(m, unit)
        && consistent(&values)
    {
        return Ok(unscaled(values));
    }
    // The matrix as given first: balancing, which helps the iteration converge, costs
    // accuracy on the well-scaled matrices of mechanical models (the characteristic
    // polynomials built from the eigenvalues lose a digit), and time.
    if let Some(values) = super::hessenberg_qr::eigenvalues(m, unit).filter(|v| consistent(v)) {
        return Ok(unscaled(values));
    }
    if let Some(values) = schur(scaled()) {
        return Ok(unscaled(values));
    }
    let mut balanced = balance(&scaled());
    if balanced.iter().any(|x| !x.is_finite()) {
        balanced = scaled();
    }
    if let Some(values) = schur(balanced.clone()) {
        return Ok(unscaled(values));
    }
    let values = faer_eigenvalues(&balanced, 1.0)?;
    if !consistent(&values) {
        return Err(EigenError(format!(
            "the eigenvalues of this {n}×{n} matrix do not sum to its trace"
        )));
    }
    Ok(unscaled(values))
}

/// `a` balanced where that shrinks its largest entry by a factor of 1e3 or more (a large
/// diagonal entry does not move) and no entry leaves the doubles; None otherwise.
fn balanced(a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let m = balance(a);
    let nonzero = |m: &DMatrix<f64>| m.iter().filter(|x| **x != 0.0).count();
    let kept = m.iter().all(|x| x.is_finite()) && nonzero(&m) == nonzero(a);
    (kept && m.amax() * 1e3 < a.amax()).then_some(m)
}

/// D⁻¹AD with D a diagonal of powers of two (exact unless an entry leaves the doubles),
/// chosen so that each row's and column's largest entries off the diagonal are alike
/// (Parlett & Reinsch, with maxima rather than sums, and the factors from exponents, so that
/// nothing overflows on the way: nalgebra's balancing never ends on entries near 1e300).
fn balance(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut m = a.clone();
    for _ in 0..64 {
        let mut changed = false;
        for i in 0..n {
            let (mut column, mut row) = (0.0f64, 0.0f64);
            for j in (0..n).filter(|&j| j != i) {
                column = column.max(m[(j, i)].abs());
                row = row.max(m[(i, j)].abs());
            }
            if column == 0.0 || row == 0.0 {
                continue;
            }
            // Row i divided by f and column i multiplied by f brings both to √(row·column).
            let k = ((row.log2() - column.log2()) / 2.0)
                .round()
                .clamp(-1000.0, 1000.0) as i32;
            if k == 0 {
                continue;
            }
            let f = 2f64.powi(k);
            for j in (0..n).filter(|&j| j != i) {
                m[(j, i)] *= f;
                m[(i, j)] /= f;
            }
            changed = true;
        }
        if !changed {
            break;
        }
    }
    m
}

/// The spectrum of `a` with the eigenvalues that a permutation isolates taken out first:
/// repeatedly, a row or a column whose entries off the diagonal are all zero (among the rows
/// and columns left) gives its diagonal entry; the rest is the spectrum of what remains.
/// None if nothing is isolated.
fn without_isolated(a: &DMatrix<f64>) -> Result<Option<Spectrum>, EigenError> {
    let n = a.nrows();
    let mut left: Vec<usize> = (0..n).collect();
    let mut isolated = Vec::new();
    while let Some(k) = left.iter().position(|&i| {
        let row = left.iter().all(|&j| j == i || a[(i, j)] == 0.0);
        let column = left.iter().all(|&j| j == i || a[(j, i)] == 0.0);
        row || column
    }) {
        isolated.push(a[(left[k], left[k])]);
        left.remove(k);
    }
    if isolated.is_empty() {
        return Ok(None);
    }
    let rest = eigenvalues(&a.select_rows(&left).select_columns(&left))?;
    // An isolated eigenvalue is exact: its scale is its own size.
    let scales = isolated.iter().map(|x| x.abs()).chain(rest.scales);
    let values = isolated.iter().map(|&x| Complex::new(x, 0.0));
    Ok(Some(Spectrum {
        eigenvalues: values.chain(rest.eigenvalues).collect(),
        scales: scales.collect(),
    }))
}

impl Spectrum {
    /// The spectrum of `a` from its eigenvalues `values`, with `norm` its balanced norm. If
    /// `a` is graded, every eigenvalue the neutral band of that norm would put on the
    /// imaginary axis gets the scale of its own sensitivity, where that is smaller (on a
    /// well-scaled matrix, the two are alike).
    fn of(a: &DMatrix<f64>, eigenvalues: Vec<Complex<f64>>, norm: f64, graded: bool) -> Spectrum {
        let scales = if graded {
            eigenvalues
                .iter()
                .map(|&lambda| {
                    // Off the axis however it rounds, or on it whatever its scale.
                    if lambda.re.abs() > crate::stability::band(lambda, norm) || lambda.re == 0.0 {
                        return norm;
                    }
                    super::sensitivity::eigenvalue_scale(a, lambda).map_or(norm, |s| s.min(norm))
                })
                .collect()
        } else {
            vec![norm; eigenvalues.len()]
        };
        Spectrum {
            eigenvalues,
            scales,
        }
    }
}

/// The error for a matrix with NaN or infinite entries.
fn non_finite() -> EigenError {
    EigenError("the matrix has entries that are NaN or infinite".into())
}

/// The two sizes of a matrix that the solvers' errors go with, from the scales of its rows
/// and columns (each diagonal entry, and the norms of each row and its column without it).
pub(super) struct Sizes {
    /// The Frobenius norm the matrix would have balanced (each row and its column scaled to
    /// the same size, as a diagonal similarity does): √Σᵢ (aᵢᵢ² + 2‖rowᵢ‖‖colᵢ‖). This is the
    /// size rounding errors of the eigenvalues go with: [[0, 1], [−1e14, 0]] has norm 1e14
    /// but eigenvalues ±1e7i, computed to about 1e-16 of 1e7.
    pub(super) balanced_norm: f64,
    /// Whether the scales of the rows and columns (with the diagonal) span more than 1e6: the
    /// small eigenvalues of such a graded matrix are then at the mercy of how the solver
    /// deflates the large ones (nalgebra's are off by 1e-8 at a span of 3e8), and the norm
    /// overstates their rounding error. The models' matrices span less than 1e3 at the
    /// parameters of the paper.
    pub(super) graded: bool,
    /// The Frobenius norm: NaN if an entry is, infinite if one is or the squares overflow.
    pub(super) frobenius: f64,
}

impl Sizes {
    /// Whether a matrix of these sizes is graded, far from balanced (its norm far above the
    /// balanced one: a stiff spring) or far from 1 in size: then its rows and columns that a
    /// permutation isolates are taken out, and it is balanced, before the solvers see it, and
    /// the balanced norm alone is not the scale of its rounding errors.
    pub(super) fn prepared_first(&self) -> bool {
        self.graded
            || self.frobenius > 1e3 * self.balanced_norm
            || !(1e-50..=1e50).contains(&self.frobenius)
    }

    pub(super) fn of(a: &DMatrix<f64>) -> Sizes {
        let n = a.nrows();
        // The squared norms of the rows and columns without their diagonal entries, in one
        // pass over the (column-major) entries without a branch; on the stack for the small
        // matrices of most models, since this runs at every point of a continuation.
        let mut stack = [0.0; 32];
        let mut heap = Vec::new();
        let squares: &mut [f64] = if 2 * n <= stack.len() {
            &mut stack[..2 * n]
        } else {
            heap.resize(2 * n, 0.0);
            &mut heap
        };
        let (rows, columns) = squares.split_at_mut(n);
        let data = a.as_slice();
        // An entry whose fourth power underflows leaves the comparison of scales below: its
        // matrix is graded by more than any comparison of squares can see.
        let mut tiny = false;
        for j in 0..n {
            let column = &data[j * n..(j + 1) * n];
            let mut sum = 0.0;
            for (i, &x) in column.iter().enumerate() {
                let square = x * x;
                tiny |= (x != 0.0) & (square < 1e-150);
                let off = if i == j { 0.0 } else { square };
                rows[i] += off;
                sum += off;
            }
            columns[j] = sum;
        }
        // The scale of row i is max(|aᵢᵢ|, √(‖rowᵢ‖‖colᵢ‖)), compared by its fourth power.
        let (mut norm, mut total, mut most, mut least) = (0.0, 0.0, 0.0f64, f64::INFINITY);
        for i in 0..n {
            let square = a[(i, i)] * a[(i, i)];
            let product = rows[i] * columns[i];
            norm += square + 2.0 * product.sqrt();
            total += square + rows[i];
            let fourth = (square * square).max(product);
            if fourth > 0.0 {
                most = most.max(fourth);
                least = least.min(fourth);
            }
        }
        Sizes {
            balanced_norm: norm.sqrt(),
            graded: most > 1e24 * least || tiny,
            frobenius: total.sqrt(),
        }
    }
}

/// The eigenvalues of `a / unit` by faer.
fn faer_eigenvalues(a: &DMatrix<f64>, unit: f64) -> Result<Vec<Complex<f64>>, EigenError> {
    let m = faer::Mat::<f64>::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] / unit);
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
/// number of iterations, checked. nalgebra's iteration is sometimes wrong in the last
/// singular values (‖UΣVᴴ − A‖ = 7e-4 for a 4×4 Jacobian of entries below 1.13, one
/// singular value off by 4e-7) where the same iteration on Aᴴ is right to rounding, so a
/// decomposition that fails its check is made again from Aᴴ = V Σ Uᴴ, and where that fails too
/// (a 5×5 bordered Jacobian, 2.4e-2), from A with its rows and columns reversed.
pub fn svd<T: ComplexField<RealField = f64>>(
    a: DMatrix<T>,
) -> Result<SVD<T, Dyn, Dyn>, EigenError> {
    if a.iter().any(|x| !x.is_finite()) {
        return Err(EigenError(
            "singular values of a matrix with NaN or infinite entries".into(),
        ));
    }
    checked_svd(&a).or_else(|first| {
        let from_adjoint = || {
            let mut flipped = checked_svd(&a.adjoint())?;
            let (u, v_t) = (flipped.u.take(), flipped.v_t.take());
            flipped.u = v_t.map(|m| m.adjoint());
            flipped.v_t = u.map(|m| m.adjoint());
            Ok::<_, EigenError>(flipped)
        };
        // Rows and columns in reverse order, another path through the same iteration:
        // P A Q = U Σ Vᴴ gives A = (Pᵀ U) Σ (Vᴴ Qᵀ), P and Q the reversals (their own inverses).
        let reversed = || {
            let (rows, columns) = a.shape();
            let flipped = DMatrix::from_fn(rows, columns, |i, j| {
                a[(rows - 1 - i, columns - 1 - j)].clone()
            });
            let mut svd = checked_svd(&flipped)?;
            svd.u = svd.u.take().map(|u| {
                DMatrix::from_fn(u.nrows(), u.ncols(), |i, j| u[(rows - 1 - i, j)].clone())
            });
            svd.v_t = svd.v_t.take().map(|v| {
                DMatrix::from_fn(v.nrows(), v.ncols(), |i, j| v[(i, columns - 1 - j)].clone())
            });
            Ok::<_, EigenError>(svd)
        };
        from_adjoint().or_else(|_| reversed()).map_err(|_| first)
    })
}

/// nalgebra's SVD of `a`, or why it cannot serve: no convergence, or factors whose product
/// is not `a` to 1e-10 of its norm.
fn checked_svd<T: ComplexField<RealField = f64>>(
    a: &DMatrix<T>,
) -> Result<SVD<T, Dyn, Dyn>, EigenError> {
    let (rows, columns) = a.shape();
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
    let error = ((u * sigma * v_t - a) / unit.clone()).norm();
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

    /// The Jacobian at a fold of a user's two-coordinate model (column-major), on which
    /// nalgebra's SVD returned ‖UΣVᴴ − A‖ = 7e-4 for entries of at most 1.13.
    fn fold_jacobian() -> DMatrix<f64> {
        DMatrix::from_column_slice(
            4,
            4,
            &[
                0.0,
                -0.006077430560247397,
                0.0,
                -0.07793514033773027,
                1.0,
                -1.129642612413991,
                0.0,
                0.0024180575824808916,
                0.0,
                -0.07801895040472252,
                0.0,
                -1.0004915380797645,
                0.0,
                0.00018350825371877993,
                1.0,
                -0.324239858674807,
            ],
        )
    }

    #[test]
    fn an_svd_nalgebra_gets_wrong_is_made_again_from_the_adjoint() {
        let a = fold_jacobian();
        let svd = super::svd(a.clone()).expect("accurate");
        // The singular values by faer (an independent implementation).
        let faer_values = [
            1.5107373636021917,
            1.176567492742262,
            0.8530958019497834,
            2.339745003375887e-16,
        ];
        let mut values = svd.singular_values.as_slice().to_vec();
        values.sort_by(|x, y| y.total_cmp(x));
        for (x, y) in values.iter().zip(faer_values) {
            assert!((x - y).abs() < 1e-14, "{values:?}");
        }
        let product = svd.u.as_ref().unwrap()
            * DMatrix::from_diagonal(&svd.singular_values)
            * svd.v_t.as_ref().unwrap();
        assert!((product - &a).norm() < 1e-14);
        // The case itself: nalgebra alone fails the check on A.
        assert!(checked_svd(&a).is_err());
    }

    /// Two Jacobians at a branch point of a user's two-coordinate model (with its bordered
    /// 5×5), on which nalgebra's SVD fails its check on A and on Aᴴ alike (‖UΣVᴴ − A‖ = 2.4e-2
    /// for the 5×5): the same iteration on A with rows and columns reversed is right. Its
    /// factors reproduce A and are orthogonal; its singular values are faer's.
    #[test]
    fn an_svd_nalgebra_gets_wrong_both_ways_is_made_from_the_matrix_reversed() {
        let four = DMatrix::from_column_slice(
            4,
            4,
            &[
                0.0,
                -0.09000000000000001,
                0.0,
                -0.3,
                1.0,
                -0.2,
                0.0,
                0.0,
                0.0,
                -0.3,
                0.0,
                -1.0,
                0.0,
                0.0,
                1.0,
                -0.3,
            ],
        );
        // Bordered by a zero row and column (the −0 as the Jacobian had it).
        let mut five = DMatrix::zeros(5, 5);
        five.view_mut((0, 0), (4, 4)).copy_from(&four);
        five[(1, 4)] = -0.0;
        for a in [four, five] {
            let n = a.nrows();
            assert!(checked_svd(&a).is_err() && checked_svd(&a.adjoint()).is_err());
            let svd = super::svd(a.clone()).expect("accurate");
            let (u, v_t) = (svd.u.as_ref().unwrap(), svd.v_t.as_ref().unwrap());
            let product = u * DMatrix::from_diagonal(&svd.singular_values) * v_t;
            assert!((product - &a).norm() < 1e-14 * a.norm(), "{n}×{n}");
            let identity = DMatrix::<f64>::identity(n, n);
            assert!((u.transpose() * u - &identity).norm() < 1e-14);
            assert!((v_t * v_t.transpose() - &identity).norm() < 1e-14);
            let mut values = svd.singular_values.as_slice().to_vec();
            values.sort_by(|x, y| y.total_cmp(x));
            let faer = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)])
                .singular_values()
                .expect("faer's singular values");
            for (x, y) in values.iter().zip(&faer) {
                assert!((x - y).abs() < 1e-14, "{values:?} against faer's {faer:?}");
            }
        }
    }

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
            assert!(spectrum.scales.iter().all(|s| s.is_finite() && *s > 0.0));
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
