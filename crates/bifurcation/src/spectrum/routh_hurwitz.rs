//! How many eigenvalues lie right of the imaginary axis, without computing them: the
//! Routh–Hurwitz criterion on the characteristic polynomial of the matrix's Hessenberg form
//! (Gantmacher, *The Theory of Matrices*, vol. 2, §XV.6; the polynomial by the recurrence of
//! a Hessenberg determinant, Wilkinson, *The Algebraic Eigenvalue Problem*, §7.11). Where
//! only the stability is wanted (a stability map) this costs a fraction of the eigenvalues.
//!
//! Every number is carried with a bound on its rounding error, and the criterion is applied
//! to the polynomial shifted right and left by a strip wider than the neutral band and than
//! the split of a multiple eigenvalue (2e-7 of the matrix's scale). The same count on both
//! sides, each sign decided beyond its error, means no eigenvalue of the matrix (to the
//! rounding of its reduction) in the strip, and that count right of it: the classification
//! the eigenvalues give ([`crate::stability`]) wherever their own rounding cannot move one
//! across the strip. Only an eigenvalue so ill-conditioned that rounding moves it by more
//! than 1e-7 of the scale (a defective triple eigenvalue a few 1e-6 from the axis, whose
//! computed eigenvalues straddle it) can make the two differ; there the criterion's count is
//! the matrix's own (`a_defective_triple_eigenvalue_left_of_the_axis_is_stable`). Anything else (an eigenvalue near the axis, a graded or badly scaled matrix, a
//! Routh entry within its error of zero, a polynomial of too high a degree for its
//! coefficients to carry the count) gives None, and the caller computes the eigenvalues.

use super::eigen::Sizes;
use crate::stability::{
    ABSOLUTE_TOLERANCE, CLUSTER_TOLERANCE, Classification, RELATIVE_TOLERANCE, Stability,
};
use nalgebra::DMatrix;

/// Above this size the coefficients' rounding errors swamp the Routh array anyway (the
/// 4-mode vehicle, 12 states, is decided at its usual parameters; see the tests).
const LARGEST: usize = 24;

/// The classification of the equilibrium whose Jacobian is `a`, without its eigenvalues,
/// where the criterion decides it beyond rounding; None elsewhere.
pub fn classification(a: &DMatrix<f64>) -> Option<Classification> {
    let n = a.nrows();
    // A trace zero to rounding is most often a conservative system (an undamped model),
    // whose eigenvalues lie on the axis, where the criterion cannot decide: left at once to
    // the eigenvalues.
    if n == 0 || n != a.ncols() || n > LARGEST || a.trace().abs() <= 1e-12 * a.amax() {
        return None;
    }
    let sizes = Sizes::of(a);
    // The matrices the eigenvalue solvers prepare first, where the scale of the rounding
    // errors is not the balanced norm alone, are theirs.
    if sizes.prepared_first() {
        return None;
    }
    // Divided by a power of two near its norm (exact), the matrix has coefficients of order
    // one whatever its size.
    let unit = 2f64.powi(sizes.frobenius.log2().round() as i32);
    let mut h = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            h[i * n + j] = a[(i, j)] / unit;
        }
    }
    // The similarity is exact but for rounding of the order of the entries' growth.
    if eliminate_to_hessenberg(&mut h, n) > GROWTH {
        return None;
    }
    let mut p = [Bounded::ZERO; LARGEST + 1];
    characteristic_polynomial(&h, n, &mut p[..=n]);
    // Every eigenvalue the eigenvalues' rule would call neutral lies within 1e-7 s of the
    // axis (|λ| is at most the Frobenius norm; the members of a split multiple eigenvalue
    // are within half their split, at most 1e-7 s, of a mean on the axis): the strip is
    // twice that.
    let strip = ((2.0 * CLUSTER_TOLERANCE + ABSOLUTE_TOLERANCE) * sizes.balanced_norm
        + RELATIVE_TOLERANCE * sizes.frobenius)
        / unit;
    // Both sides at once: their operations interleave.
    let mut q = [[Bounded::ZERO; 2]; LARGEST + 1];
    for (q, &c) in q.iter_mut().zip(&p[..=n]) {
        *q = [c; 2];
    }
    shift(&mut q[..=n], [strip, -strip]);
    let [right_of_strip, right_of_its_left_edge] = right_half_plane_roots(&q[..=n])?;
    (right_of_strip == right_of_its_left_edge).then_some(Classification {
        unstable: right_of_strip,
        neutral: 0,
        stability: if right_of_strip == 0 {
            Stability::Stable
        } else {
            Stability::Unstable
        },
        resolution: 0.0,
    })
}

/// The growth of the entries in the reduction to Hessenberg form beyond which the rounding
/// of the similarity is not taken as negligible beside the strip (it is 1e-7 of the scale;
/// the rounding is about 1e-16 times the growth).
const GROWTH: f64 = 1e3;

/// Reduces the row-major `h` (n×n) to upper Hessenberg form by similarity with stabilized
/// elementary transformations (Gaussian elimination with row interchanges, each row
/// operation undone on the columns; Wilkinson, §6.8, EISPACK's `elmhes`): half the work of
/// Householder reflections and no square roots, and all a characteristic polynomial needs.
/// Returns how much the largest entry grew.
fn eliminate_to_hessenberg(h: &mut [f64], n: usize) -> f64 {
    let largest = |h: &[f64]| h.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let before = largest(h);
    for k in 0..n.saturating_sub(2) {
        let Some(pivot) =
            (k + 1..n).max_by(|&i, &j| h[i * n + k].abs().total_cmp(&h[j * n + k].abs()))
        else {
            continue;
        };
        if h[pivot * n + k] == 0.0 {
            continue;
        }
        let next = k + 1;
        if pivot != next {
            for j in 0..n {
                h.swap(pivot * n + j, next * n + j);
            }
            for i in 0..n {
                h.swap(i * n + pivot, i * n + next);
            }
        }
        for i in k + 2..n {
            let m = h[i * n + k] / h[next * n + k];
            if m == 0.0 {
                continue;
            }
            h[i * n + k] = 0.0;
            for j in next..n {
                h[i * n + j] -= m * h[next * n + j];
            }
            for r in 0..n {
                h[r * n + next] += m * h[r * n + i];
            }
        }
    }
    if before == 0.0 {
        1.0
    } else {
        largest(h) / before
    }
}

/// A computed number and a bound on its distance from the exact one.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Bounded {
    value: f64,
    error: f64,
}

/// The rounding of one operation, taken twice over so that the bounds' own rounding is
/// covered.
const ROUNDING: f64 = f64::EPSILON;

impl Bounded {
    const ZERO: Bounded = Bounded::exact(0.0);

    const fn exact(value: f64) -> Bounded {
        Bounded { value, error: 0.0 }
    }

    fn rounded(value: f64, error: f64) -> Bounded {
        Bounded {
            value,
            error: error + ROUNDING * value.abs(),
        }
    }

    fn plus(self, other: Bounded) -> Bounded {
        Bounded::rounded(self.value + other.value, self.error + other.error)
    }

    fn minus(self, other: Bounded) -> Bounded {
        Bounded::rounded(self.value - other.value, self.error + other.error)
    }

    fn times(self, other: Bounded) -> Bounded {
        Bounded::rounded(
            self.value * other.value,
            self.value.abs() * other.error
                + other.value.abs() * self.error
                + self.error * other.error,
        )
    }

    /// The product with an exact number.
    fn scaled(self, x: f64) -> Bounded {
        Bounded::rounded(self.value * x, self.error * x.abs())
    }

    /// None where the divisor may be zero.
    fn over(self, other: Bounded) -> Option<Bounded> {
        let least = other.value.abs() - other.error;
        (least > 0.0).then(|| {
            Bounded::rounded(
                self.value / other.value,
                (self.value.abs() * other.error + self.error * other.value.abs())
                    / (other.value.abs() * least),
            )
        })
    }

    /// The sign, where the error cannot change it (false: negative); None otherwise or if
    /// either is not finite.
    fn sign(self) -> Option<bool> {
        (self.value.abs() > 2.0 * self.error && self.value.is_finite() && self.error.is_finite())
            .then_some(self.value > 0.0)
    }
}

/// The coefficients, lowest power first, of det(λI − H) for the upper Hessenberg row-major
/// `h` (n×n): with P₀ = 1, Pₖ = (λ − hₖₖ) Pₖ₋₁ − Σᵢ<ₖ hᵢₖ (hᵢ₊₁,ᵢ ⋯ hₖ,ₖ₋₁) Pᵢ₋₁ (1-based), the
/// expansion of the leading k×k block's determinant along its last column.
fn characteristic_polynomial(h: &[f64], n: usize, p: &mut [Bounded]) {
    // Pₖ's k + 1 coefficients start at k(k + 1)/2.
    let start = |k: usize| k * (k + 1) / 2;
    let mut polys = vec![Bounded::ZERO; start(n + 1)];
    polys[0] = Bounded::exact(1.0);
    for k in 1..=n {
        let (before, rest) = polys.split_at_mut(start(k));
        let current = &mut rest[..=k];
        let previous = &before[start(k - 1)..];
        let diagonal = h[(k - 1) * n + k - 1];
        for j in 0..=k {
            let raised = if j > 0 {
                previous[j - 1]
            } else {
                Bounded::ZERO
            };
            let scaled = if j < k {
                previous[j].scaled(diagonal)
            } else {
                Bounded::ZERO
            };
            current[j] = raised.minus(scaled);
        }
        let mut subdiagonals = Bounded::exact(1.0);
        for i in (1..k).rev() {
            subdiagonals = subdiagonals.scaled(h[i * n + i - 1]);
            if subdiagonals == Bounded::ZERO {
                break;
            }
            let factor = subdiagonals.scaled(h[(i - 1) * n + k - 1]);
            let lower = &before[start(i - 1)..start(i)];
            for (c, &q) in current.iter_mut().zip(lower) {
                *c = c.minus(factor.times(q));
            }
        }
    }
    p.copy_from_slice(&polys[start(n)..]);
}

/// The coefficients of polynomials p(λ) made those of q(μ) = p(μ + s), by repeated synthetic
/// division; each of the L lanes is one polynomial and its shift.
fn shift<const L: usize>(q: &mut [[Bounded; L]], s: [f64; L]) {
    let n = q.len() - 1;
    for i in 0..n {
        for j in (i..n).rev() {
            for l in 0..L {
                q[j][l] = q[j][l].plus(q[j + 1][l].scaled(s[l]));
            }
        }
    }
}

/// The numbers of roots of polynomials `p` (lowest power first, leading coefficient
/// positive; one in each of the L lanes) with positive real part: the sign changes down the
/// first column of their Routh arrays; None if an entry of that column may be zero.
fn right_half_plane_roots<const L: usize>(p: &[[Bounded; L]]) -> Option<[usize; L]> {
    let n = p.len() - 1;
    // Two rows of the array, in one buffer at offsets `above` and `row`: first the
    // coefficients of λⁿ, λⁿ⁻², … and of λⁿ⁻¹, λⁿ⁻³, …, then each row made from the two
    // above it; their last entry stays zero.
    const WIDTH: usize = LARGEST / 2 + 2;
    let width = n / 2 + 2;
    let mut rows = [[Bounded::ZERO; L]; 2 * WIDTH];
    let (mut above, mut row) = (0, WIDTH);
    for j in 0..width {
        if let Some(power) = n.checked_sub(2 * j) {
            rows[above + j] = p[power];
        }
        if let Some(power) = n.checked_sub(2 * j + 1) {
            rows[row + j] = p[power];
        }
    }
    let mut signs = [false; L];
    for l in 0..L {
        signs[l] = rows[above][l].sign()?;
    }
    let mut changes = [0; L];
    for _ in 0..n {
        let mut ratios = [Bounded::ZERO; L];
        for l in 0..L {
            let sign = rows[row][l].sign()?;
            changes[l] += usize::from(sign != signs[l]);
            signs[l] = sign;
            ratios[l] = rows[above][l].over(rows[row][l])?;
        }
        // The row below, above[j + 1] − ratio · row[j + 1], in place of `above`.
        for j in 0..width - 1 {
            for l in 0..L {
                rows[above + j][l] =
                    rows[above + j + 1][l].minus(ratios[l].times(rows[row + j + 1][l]));
            }
        }
        std::mem::swap(&mut above, &mut row);
    }
    Some(changes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The companion matrix of the monic polynomial with these roots (conjugate pairs given
    /// once, as (re, im) with im > 0).
    fn companion(real: &[f64], pairs: &[(f64, f64)]) -> DMatrix<f64> {
        // Coefficients highest power first, built by multiplying out the factors.
        let mut c = vec![1.0];
        let multiply = |c: &mut Vec<f64>, factor: &[f64]| {
            let mut out = vec![0.0; c.len() + factor.len() - 1];
            for (i, a) in c.iter().enumerate() {
                for (j, b) in factor.iter().enumerate() {
                    out[i + j] += a * b;
                }
            }
            *c = out;
        };
        for &r in real {
            multiply(&mut c, &[1.0, -r]);
        }
        for &(re, im) in pairs {
            multiply(&mut c, &[1.0, -2.0 * re, re * re + im * im]);
        }
        let n = c.len() - 1;
        DMatrix::from_fn(n, n, |i, j| {
            if i == 0 {
                -c[j + 1]
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        })
    }

    #[test]
    fn the_polynomial_of_a_hessenberg_matrix_is_its_characteristic_polynomial() {
        // (λ − 1)(λ + 2)(λ² + 2λ + 5) = λ⁴ + 3λ³ + 5λ² + λ − 10, from a matrix that is not
        // Hessenberg to start with: the companion matrix transposed and permuted.
        let a = companion(&[1.0, -2.0], &[(-1.0, 2.0)]).transpose();
        let n = 4;
        let mut h = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                h[i * n + j] = a[(n - 1 - i, n - 1 - j)];
            }
        }
        assert!(eliminate_to_hessenberg(&mut h, n) < GROWTH);
        for i in 2..n {
            for j in 0..i - 1 {
                assert_eq!(h[i * n + j], 0.0);
            }
        }
        let mut p = [Bounded::ZERO; 5];
        characteristic_polynomial(&h, n, &mut p);
        for (c, expected) in p.iter().zip([-10.0, 1.0, 5.0, 3.0, 1.0]) {
            assert!((c.value - expected).abs() < 1e-13, "{p:?}");
            assert!(c.error < 1e-13 && c.error >= 0.0, "{p:?}");
            // The bound covers the error actually made.
            assert!((c.value - expected).abs() <= c.error + 1e-300, "{p:?}");
        }
    }

    #[test]
    fn the_count_of_roots_right_of_the_axis_is_exact_away_from_it() {
        for (real, pairs, unstable) in [
            (vec![-1.0, -2.0], vec![(-0.5, 3.0)], 0),
            (vec![-1.0, 2.0], vec![(0.5, 3.0)], 3),
            (vec![1e-3], vec![(-1e-3, 10.0), (-4.0, 0.1)], 1),
            (vec![-3.0], vec![(2e-3, 40.0)], 2),
            (vec![5.0, 6.0, 7.0, 8.0], vec![], 4),
        ] {
            let a = companion(&real, &pairs);
            let c = classification(&a).expect("decided");
            assert_eq!(c.unstable, unstable, "{real:?} {pairs:?}");
            assert_eq!(c, crate::eigenvalues(&a).unwrap().classify());
        }
    }

    #[test]
    fn an_eigenvalue_near_the_axis_is_left_to_the_eigenvalues() {
        // A pair on the axis (a Hopf point), a zero eigenvalue, a root 1e-12 right of it,
        // a double zero (a Jordan block, split by rounding into ±3e-8).
        for a in [
            companion(&[-1.0], &[(0.0, 2.0)]),
            companion(&[0.0, -1.0], &[]),
            companion(&[1e-12, -1.0], &[]),
            DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]),
        ] {
            assert_eq!(classification(&a), None, "{a}");
        }
        // Graded, unbalanced or far from 1 in size: prepared by the eigenvalue solvers first.
        let graded = DMatrix::from_row_slice(2, 2, &[-1e10, 1.0, 0.0, -1e-10]);
        let huge = companion(&[-1.0, -2.0], &[]) * 1e200;
        assert_eq!(classification(&graded), None);
        assert_eq!(classification(&huge), None);
        assert_eq!(classification(&DMatrix::zeros(0, 0)), None);
        assert_eq!(classification(&DMatrix::zeros(2, 3)), None);
        let mut nan = DMatrix::identity(3, 3);
        nan[(1, 2)] = f64::NAN;
        assert_eq!(classification(&nan), None);
    }

    #[test]
    fn a_defective_triple_eigenvalue_left_of_the_axis_is_stable() {
        // A 3×3 Jordan block at −2.5e-6 and −1.03 under an orthogonal similarity: at 60
        // digits the stored matrix has the eigenvalues −1.71e-6 ± 1.41e-6i, −4.15e-6 and
        // about −1.03, all left of the axis; the QR iteration's come out with one at +2.1e-6.
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.49234490075236903,
                -0.33688803505886566,
                0.1869840845352758,
                -0.7804743420962214,
                -0.13863084152898797,
                -0.7296820933408825,
                0.21670860557219027,
                0.2808021920430714,
                -0.5070863816244352,
                -0.08182020146764626,
                -0.7030820583292904,
                -0.45295685286165016,
                0.2498235540266606,
                0.5852958693174659,
                0.03244058257713597,
                -0.08637387648092833,
            ],
        );
        let c = classification(&a).expect("decided");
        assert_eq!((c.stability, c.unstable), (Stability::Stable, 0));
    }

    #[test]
    fn it_agrees_with_the_eigenvalues_on_random_matrices() {
        // Random matrices of 1 to 12 rows with entries in [−1, 1], shifted so that their
        // spectra straddle the axis: wherever the criterion decides, the classification is
        // the eigenvalues' own, and it decides most of them.
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let (mut decided, mut total) = (0, 0);
        for n in 1..=12 {
            for _ in 0..400 {
                let shift = uniform() * 2.0;
                let a = DMatrix::from_fn(n, n, |i, j| uniform() + if i == j { shift } else { 0.0 });
                let by_eigenvalues = crate::eigenvalues(&a).unwrap().classify();
                total += 1;
                if let Some(c) = classification(&a) {
                    decided += 1;
                    assert_eq!(c, by_eigenvalues, "{a}");
                }
            }
        }
        assert!(decided * 100 > total * 95, "{decided} of {total}");
        // Lightly damped mechanical systems, ẍ = −Kx − cẋ with K random (so some modes
        // unstable) and c from 1 down to 1e-8: eigenvalues ever nearer the axis, which the
        // criterion must count right or leave to the eigenvalues.
        let (mut decided, mut total) = (0, 0);
        for m in 1..=8 {
            for e in 0..=16 {
                let damping = 10f64.powf(-(e as f64) / 2.0);
                let k = DMatrix::from_fn(m, m, |_, _| uniform() * 4.0);
                let n = 2 * m;
                let a = DMatrix::from_fn(n, n, |i, j| match (i < m, j < m) {
                    (true, false) if j - m == i => 1.0,
                    (false, true) => -k[(i - m, j)],
                    (false, false) if i == j => -damping,
                    _ => 0.0,
                });
                let by_eigenvalues = crate::eigenvalues(&a).unwrap().classify();
                total += 1;
                if let Some(c) = classification(&a) {
                    decided += 1;
                    assert_eq!(c, by_eigenvalues, "damping {damping}: {a}");
                }
            }
        }
        assert!(decided * 2 > total, "{decided} of {total}");
    }
}
