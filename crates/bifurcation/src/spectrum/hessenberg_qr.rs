//! The eigenvalues of a small real matrix by the textbook method, without the Schur vectors:
//! a Householder reduction to Hessenberg form, then Francis's implicit double-shift QR
//! iteration with exceptional shifts (Golub & Van Loan, *Matrix Computations*, §7.4–7.5; the
//! deflation and the two-small-subdiagonals test of EISPACK's `hqr`).
//!
//! This is the first solver of [`crate::eigen`] because it runs at every point of a
//! continuation: nalgebra's capped Schur form also computes the orthogonal factor, which
//! no caller needs (a tenth of the time of a 6×6 matrix), and its uncapped eigenvalue path
//! can iterate forever. Here every eigenvalue gets at most [`ITERATIONS_PER_EIGENVALUE`]
//! steps; `None` hands the matrix on to the other solvers.

use nalgebra::{Complex, DMatrix};

/// QR steps allowed for one eigenvalue (or pair) to split off, with exceptional shifts after
/// 10 and 20, as in EISPACK.
const ITERATIONS_PER_EIGENVALUE: usize = 30;

/// Matrices up to this size are worked on in a buffer on the stack.
const ON_STACK: usize = 12;

/// The eigenvalues of the square matrix `a / unit` (a power of two, so exact), or `None` if
/// the iteration did not converge.
pub fn eigenvalues(a: &DMatrix<f64>, unit: f64) -> Option<Vec<Complex<f64>>> {
    let n = a.nrows();
    let mut stack = [0.0; ON_STACK * ON_STACK + 3 * ON_STACK];
    let mut heap = Vec::new();
    let buffer: &mut [f64] = if n <= ON_STACK {
        &mut stack[..n * n + 3 * n]
    } else {
        heap.resize(n * n + 3 * n, 0.0);
        &mut heap
    };
    let (h, rest) = buffer.split_at_mut(n * n);
    let (v, rest) = rest.split_at_mut(n);
    let (real, imaginary) = rest.split_at_mut(n);
    // Row-major, so that the row operations of the iteration run along memory.
    for i in 0..n {
        for j in 0..n {
            h[i * n + j] = a[(i, j)] / unit;
        }
    }
    reduce_to_hessenberg(h, n, v);
    if !iterate(h, n, real, imaginary) {
        return None;
    }
    Some(
        real.iter()
            .zip(imaginary.iter())
            .map(|(&re, &im)| Complex::new(re, im))
            .collect(),
    )
}

/// Overwrites the row-major `h` (n×n) with an orthogonally similar upper Hessenberg matrix,
/// one Householder reflection per column; `v` is scratch of length n.
fn reduce_to_hessenberg(h: &mut [f64], n: usize, v: &mut [f64]) {
    for k in 0..n.saturating_sub(2) {
        // The reflection that maps the column below the subdiagonal onto its first entry,
        // computed on the column scaled by its 1-norm so that the squares cannot overflow.
        let scale: f64 = (k + 1..n).map(|i| h[i * n + k].abs()).sum();
        if scale == 0.0 {
            continue;
        }
        for i in k + 1..n {
            v[i] = h[i * n + k] / scale;
        }
        let sigma = (k + 1..n)
            .map(|i| v[i] * v[i])
            .sum::<f64>()
            .sqrt()
            .copysign(v[k + 1]);
        v[k + 1] += sigma;
        // P = I − v vᵀ/β with β = vᵀv/2 = σ v₁.
        let beta = sigma * v[k + 1];
        for j in k + 1..n {
            let f = (k + 1..n).map(|i| v[i] * h[i * n + j]).sum::<f64>() / beta;
            for i in k + 1..n {
                h[i * n + j] -= f * v[i];
            }
        }
        for i in 0..n {
            let row = &mut h[i * n..(i + 1) * n];
            let f = (k + 1..n).map(|j| row[j] * v[j]).sum::<f64>() / beta;
            for j in k + 1..n {
                row[j] -= f * v[j];
            }
        }
        h[(k + 1) * n + k] = -sigma * scale;
        for i in k + 2..n {
            h[i * n + k] = 0.0;
        }
    }
}

/// The eigenvalues of the upper Hessenberg row-major `h` (destroyed) into `real` and
/// `imaginary`, complex pairs with the negative imaginary part first; false if one of them
/// does not split off within its allowed steps (or an entry is not finite).
fn iterate(h: &mut [f64], n: usize, real: &mut [f64], imaginary: &mut [f64]) -> bool {
    let at = |i: usize, j: usize| i * n + j;
    let norm: f64 = (0..n)
        .map(|i| {
            (i.saturating_sub(1)..n)
                .map(|j| h[at(i, j)].abs())
                .sum::<f64>()
        })
        .sum();
    // The shifts subtracted from the diagonal by exceptional steps, added back at the end.
    let mut shift = 0.0;
    // The active block is rows and columns first..=last, with `last` counting down.
    let mut last = n;
    while last > 0 {
        let end = last - 1;
        let mut steps = 0;
        loop {
            // The lowest negligible subdiagonal entry of the active block splits it.
            let mut first = end;
            while first > 0 {
                let mut size = h[at(first - 1, first - 1)].abs() + h[at(first, first)].abs();
                if size == 0.0 {
                    size = norm;
                }
                if h[at(first, first - 1)].abs() + size == size {
                    h[at(first, first - 1)] = 0.0;
                    break;
                }
                first -= 1;
            }
            let x = h[at(end, end)];
            if first == end {
                real[end] = x + shift;
                imaginary[end] = 0.0;
                last -= 1;
                break;
            }
            let y = h[at(end - 1, end - 1)];
            let w = h[at(end, end - 1)] * h[at(end - 1, end)];
            if first == end - 1 {
                // A 2×2 block: its eigenvalues in closed form.
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                let x = x + shift;
                if q >= 0.0 {
                    let z = p + z.copysign(p);
                    real[end - 1] = x + z;
                    real[end] = if z != 0.0 { x - w / z } else { x + z };
                    imaginary[end - 1] = 0.0;
                    imaginary[end] = 0.0;
                } else {
                    real[end - 1] = x + p;
                    real[end] = x + p;
                    imaginary[end - 1] = -z;
                    imaginary[end] = z;
                }
                last -= 2;
                break;
            }
            if steps == ITERATIONS_PER_EIGENVALUE || !x.is_finite() {
                return false;
            }
            let (mut x, mut y, mut w) = (x, y, w);
            if steps == 10 || steps == 20 {
                // An exceptional shift breaks the cycles the standard one can fall into.
                shift += x;
                for i in 0..=end {
                    h[at(i, i)] -= x;
                }
                let s = h[at(end, end - 1)].abs() + h[at(end - 1, end - 2)].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            steps += 1;
            // The first column of (H − σ₁)(H − σ₂), started where two consecutive
            // subdiagonal entries are small enough to let the step begin there.
            let mut m = end - 2;
            let (mut p, mut q, mut r);
            loop {
                let z = h[at(m, m)];
                let r0 = x - z;
                let s0 = y - z;
                p = (r0 * s0 - w) / h[at(m + 1, m)] + h[at(m, m + 1)];
                q = h[at(m + 1, m + 1)] - z - r0 - s0;
                r = h[at(m + 2, m + 1)];
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == first {
                    break;
                }
                let u = h[at(m, m - 1)].abs() * (q.abs() + r.abs());
                let v = p.abs() * (h[at(m - 1, m - 1)].abs() + z.abs() + h[at(m + 1, m + 1)].abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            for i in m + 2..=end {
                h[at(i, i - 2)] = 0.0;
                if i != m + 2 {
                    h[at(i, i - 3)] = 0.0;
                }
            }
            // Chase the bulge down with 3×3 reflections (2×2 at the bottom).
            for k in m..end {
                if k != m {
                    p = h[at(k, k - 1)];
                    q = h[at(k + 1, k - 1)];
                    r = if k != end - 1 {
                        h[at(k + 2, k - 1)]
                    } else {
                        0.0
                    };
                    x = p.abs() + q.abs() + r.abs();
                    if x != 0.0 {
                        p /= x;
                        q /= x;
                        r /= x;
                    }
                }
                let s = (p * p + q * q + r * r).sqrt().copysign(p);
                if s == 0.0 {
                    continue;
                }
                if k == m {
                    if first != m {
                        h[at(k, k - 1)] = -h[at(k, k - 1)];
                    }
                } else {
                    h[at(k, k - 1)] = -s * x;
                }
                p += s;
                x = p / s;
                y = q / s;
                let z = r / s;
                q /= p;
                r /= p;
                // The reflection from the left on rows k..k+2 (k..k+1 at the bottom), and from
                // the right on columns k..k+2, on slices so that the loops run unchecked.
                let (upper, lower) = h.split_at_mut((k + 1) * n);
                let row_k = &mut upper[k * n + k..k * n + end + 1];
                let (next, after) = lower.split_at_mut(n);
                let row_k1 = &mut next[k..end + 1];
                if k != end - 1 {
                    let row_k2 = &mut after[k..end + 1];
                    for ((a, b), c) in row_k.iter_mut().zip(row_k1.iter_mut()).zip(row_k2) {
                        let f = *a + q * *b + r * *c;
                        *c -= f * z;
                        *b -= f * y;
                        *a -= f * x;
                    }
                } else {
                    for (a, b) in row_k.iter_mut().zip(row_k1.iter_mut()) {
                        let f = *a + q * *b;
                        *b -= f * y;
                        *a -= f * x;
                    }
                }
                for i in first..=end.min(k + 3) {
                    let row = &mut h[i * n + k..i * n + k + 3.min(n - k)];
                    let mut f = x * row[0] + y * row[1];
                    if k != end - 1 {
                        f += z * row[2];
                        row[2] -= f * r;
                    }
                    row[1] -= f * q;
                    row[0] -= f;
                }
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(mut values: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
        values.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        values
    }

    #[test]
    fn a_companion_matrix_gives_the_roots_of_its_polynomial() {
        // (λ − 1)(λ − 2)(λ + 3)(λ² + 2λ + 5) = λ⁵ + 2λ⁴ − 2λ³ − 8λ² − 23λ + 30 has the roots
        // −3, 1, 2 and −1 ± 2i.
        let c = [2.0, -2.0, -8.0, -23.0, 30.0];
        let a = DMatrix::from_fn(5, 5, |i, j| {
            if i == 0 {
                -c[j]
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        });
        let values = sorted(eigenvalues(&a, 1.0).expect("converges"));
        let expected = [
            Complex::new(-3.0, 0.0),
            Complex::new(-1.0, -2.0),
            Complex::new(-1.0, 2.0),
            Complex::new(1.0, 0.0),
            Complex::new(2.0, 0.0),
        ];
        for (z, e) in values.iter().zip(expected) {
            assert!((z - e).norm() < 1e-12, "{values:?}");
        }
    }

    #[test]
    fn a_permutation_cycle_needs_the_exceptional_shifts() {
        // The cyclic shift of 4 entries: eigenvalues ±1, ±i, on which the standard shift
        // alone makes no progress.
        let a = DMatrix::from_fn(4, 4, |i, j| if (j + 1) % 4 == i { 1.0 } else { 0.0 });
        let values = sorted(eigenvalues(&a, 1.0).expect("converges"));
        let expected = [
            Complex::new(-1.0, 0.0),
            Complex::new(0.0, -1.0),
            Complex::new(0.0, 1.0),
            Complex::new(1.0, 0.0),
        ];
        for (z, e) in values.iter().zip(expected) {
            assert!((z - e).norm() < 1e-12, "{values:?}");
        }
    }

    #[test]
    fn larger_than_the_stack_buffer_and_non_finite() {
        // A 20×20 upper triangular matrix: its diagonal.
        let a = DMatrix::from_fn(20, 20, |i, j| {
            if i == j {
                i as f64 + 1.0
            } else if j > i {
                0.5
            } else {
                0.0
            }
        });
        let values = sorted(eigenvalues(&a, 1.0).expect("converges"));
        for (i, z) in values.iter().enumerate() {
            assert!(
                (z - Complex::new(i as f64 + 1.0, 0.0)).norm() < 1e-10,
                "{z}"
            );
        }
        let mut nan = DMatrix::from_element(3, 3, 1.0);
        nan[(2, 0)] = f64::NAN;
        assert!(eigenvalues(&nan, 1.0).is_none());
    }
}
