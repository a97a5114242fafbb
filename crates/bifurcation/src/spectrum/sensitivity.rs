//! How far rounding can move one eigenvalue, where the matrix's norm overstates it.
//!
//! The eigenvalues of a matrix are computed exactly for one within about ε‖A‖ of it, so an
//! eigenvalue much smaller than ‖A‖ is known only to about ε‖A‖ in general. For a graded
//! matrix (a mode 1e14 times faster than the others, say) the slow eigenvalues can be far
//! better than that, and an a-posteriori check says how much better: with x and y the right
//! and left eigenvectors at the computed λ, the error of λ is, to first order, yᴴr / yᴴx
//! (r = Ax − λx, the residual), and evaluating r rounds its entry i by about
//! ε (|A||x| + |λ||x|)ᵢ, which moves the estimate by about ε |y|ᵀ(|A| + |λ|I)|x| / |yᴴx|: an
//! entry of A times a tiny component of x (the fast mode's, in a slow eigenvector) rounds
//! little, however large the entry.

use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

/// The size that the error of the computed eigenvalue `lambda` of `a` goes with: λ is within
/// about ε times it of an exact eigenvalue (to first order). None where the eigenvectors
/// cannot be found.
pub(crate) fn eigenvalue_scale(a: &DMatrix<f64>, lambda: C64) -> Option<f64> {
    let n = a.nrows();
    let complex = a.map(|x| C64::new(x, 0.0));
    // An exact eigenvalue makes the shifted matrix exactly singular: shifted by a few ulps
    // then, which inverse iteration does not mind. (Zero needs no scale: it is on the axis.)
    if lambda.norm() == 0.0 {
        return None;
    }
    let nudge = 8.0 * f64::EPSILON * lambda.norm();
    let (x, y) = [lambda, lambda + nudge].into_iter().find_map(|shift| {
        let shifted = &complex - DMatrix::identity(n, n) * shift;
        Some((
            inverse_iteration(shifted.clone())?,
            inverse_iteration(shifted.adjoint())?,
        ))
    })?;
    let residual = &complex * &x - &x * lambda;
    let overlap = y.dotc(&x).norm();
    let error = y.dotc(&residual).norm() / overlap;
    let abs_x = x.map(|z| z.norm());
    let abs_y = y.map(|z| z.norm());
    let rounding = abs_y.dot(&(a.abs() * &abs_x + &abs_x * lambda.norm())) / overlap;
    let scale = rounding + error / f64::EPSILON;
    (scale.is_finite() && overlap > 0.0).then_some(scale)
}

/// The eigenvector of the singular (to rounding) matrix `m`: two steps of inverse iteration
/// from the ones vector, normalized to largest entry 1.
fn inverse_iteration(m: DMatrix<C64>) -> Option<DVector<C64>> {
    let n = m.nrows();
    let lu = m.lu();
    let mut v = DVector::from_element(n, C64::new(1.0, 0.0));
    for _ in 0..2 {
        v = lu.solve(&v)?;
        let largest = v.iter().map(|z| z.norm()).fold(0.0, f64::max);
        if !(largest.is_finite() && largest > 0.0) {
            return None;
        }
        v /= C64::new(largest, 0.0);
    }
    Some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_graded_matrix_gives_its_slow_eigenvalues_a_small_scale() {
        // A fast damped mode (−1e20) coupled to a slow system with eigenvalues 1 and −2: the
        // slow ones are determined to about ε times their own size, not ε 1e20.
        let a = DMatrix::from_row_slice(3, 3, &[-1e20, 8.0, 3.0, 0.0, -0.5, 1.5, 0.0, 1.5, -0.5]);
        for lambda in [1.0, -2.0] {
            let scale = eigenvalue_scale(&a, C64::new(lambda, 0.0)).expect("a scale");
            assert!(scale < 100.0, "λ = {lambda}: scale {scale:e}");
        }
    }

    #[test]
    fn the_error_of_an_inexact_eigenvalue_is_its_scale() {
        // 1 + 1e-6 for the eigenvalue 1 of diag(1, −2); δ(1 + 1e-6) for the eigenvalue δ of an
        // ill-conditioned pair (condition about 1/δ): ε times the scale is the error.
        let delta = 1e-8;
        for (a, exact, computed) in [
            (
                DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -2.0]),
                1.0,
                1.0 + 1e-6,
            ),
            (
                DMatrix::from_row_slice(2, 2, &[0.0, 1.0, delta * delta, 0.0]),
                delta,
                delta * (1.0 + 1e-6),
            ),
        ] {
            let scale = eigenvalue_scale(&a, C64::new(computed, 0.0)).expect("a scale");
            let error = f64::EPSILON * scale;
            let actual = (computed - exact).abs();
            // The rounding of the residual adds a few ε to the estimate.
            assert!(
                (error - actual).abs() <= 0.05 * actual,
                "{error:e} for an error of {actual:e}"
            );
        }
    }
}
