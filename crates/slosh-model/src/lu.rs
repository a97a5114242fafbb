//! LU factorization with partial pivoting for the small mass matrices.
//!
//! nalgebra's `lu()` needs a typenum dimension, which code generic over `const N: usize` cannot
//! name, and allocates; these kernels work in storage the caller gives (row-major slices),
//! allocate nothing and are what every model evaluation runs once: [`Lu`] for the compiled
//! models' fixed sizes, [`factor`] and [`solve`] directly for the sizes of specs read at run
//! time.

/// Runs `$body` (an expression of `n`) with `n` a constant for the small sizes, so that the
/// compiler unrolls its loops, and as a variable beyond.
macro_rules! with_constant_size {
    ($n:expr, $body:expr) => {
        match $n {
            1 => ($body)(1),
            2 => ($body)(2),
            3 => ($body)(3),
            4 => ($body)(4),
            5 => ($body)(5),
            6 => ($body)(6),
            7 => ($body)(7),
            8 => ($body)(8),
            n => ($body)(n),
        }
    };
}

/// Factors the n × n row-major `m` in place into P·M = L·U (L below the diagonal, with unit
/// diagonal), with the row permutation in `perm` and the reciprocals of U's diagonal in `inv`;
/// false if a pivot is zero or not finite, or below 1e-14 of the largest entry.
pub fn factor(m: &mut [f64], n: usize, perm: &mut [usize], inv: &mut [f64]) -> bool {
    with_constant_size!(n, |n| factor_sized(m, n, perm, inv))
}

#[inline(always)]
fn factor_sized(m: &mut [f64], n: usize, perm: &mut [usize], inv: &mut [f64]) -> bool {
    assert!(
        m.len() == n * n && perm.len() == n && inv.len() == n,
        "an n × n matrix"
    );
    let scale = m.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    let threshold = 1e-14 * scale;
    for (i, p) in perm.iter_mut().enumerate() {
        *p = i;
    }
    for col in 0..n {
        let mut pivot = col;
        let mut best = m[col * n + col].abs();
        for row in col + 1..n {
            let a = m[row * n + col].abs();
            if a > best {
                best = a;
                pivot = row;
            }
        }
        // Written so that a NaN pivot (or scale) also fails.
        if best.is_nan() || best <= threshold || !scale.is_finite() {
            return false;
        }
        if pivot != col {
            for k in 0..n {
                m.swap(col * n + k, pivot * n + k);
            }
            perm.swap(col, pivot);
        }
        let inverse = 1.0 / m[col * n + col];
        // Rows as slices, so that the inner loops run without index checks.
        let (above, below) = m.split_at_mut((col + 1) * n);
        let pivot_row = &above[col * n + col + 1..];
        for row in below.chunks_exact_mut(n) {
            let factor = row[col] * inverse;
            row[col] = factor;
            for (x, p) in row[col + 1..].iter_mut().zip(pivot_row) {
                *x -= factor * p;
            }
        }
    }
    for (i, x) in inv.iter_mut().enumerate() {
        *x = 1.0 / m[i * n + i];
    }
    true
}

/// Solves M X = B with the factors of [`factor`], for B and X row-major with `columns`
/// columns (one for a vector).
pub fn solve(lu: &[f64], perm: &[usize], inv: &[f64], b: &[f64], x: &mut [f64], columns: usize) {
    with_constant_size!(perm.len(), |n| solve_sized(n, lu, perm, inv, b, x, columns))
}

#[inline(always)]
fn solve_sized(
    n: usize,
    lu: &[f64],
    perm: &[usize],
    inv: &[f64],
    b: &[f64],
    x: &mut [f64],
    columns: usize,
) {
    assert!(
        b.len() == n * columns && x.len() == n * columns,
        "n rows of `columns`"
    );
    if columns == 0 {
        return;
    }
    for (row, &p) in x.chunks_exact_mut(columns).zip(perm) {
        row.copy_from_slice(&b[p * columns..(p + 1) * columns]);
    }
    // Forward substitution with L (unit diagonal), then back substitution with U; rows as
    // slices, so that the inner loops run without index checks.
    for i in 1..n {
        let (done, rest) = x.split_at_mut(i * columns);
        let xi = &mut rest[..columns];
        for (&l, xk) in lu[i * n..i * n + i].iter().zip(done.chunks_exact(columns)) {
            for (a, b) in xi.iter_mut().zip(xk) {
                *a -= l * b;
            }
        }
    }
    for i in (0..n).rev() {
        let (head, done) = x.split_at_mut((i + 1) * columns);
        let xi = &mut head[i * columns..];
        for (&u, xk) in lu[i * n + i + 1..(i + 1) * n]
            .iter()
            .zip(done.chunks_exact(columns))
        {
            for (a, b) in xi.iter_mut().zip(xk) {
                *a -= u * b;
            }
        }
        for a in xi.iter_mut() {
            *a *= inv[i];
        }
    }
}

/// The factors of a fixed-size matrix (see [`factor`]).
pub struct Lu<const N: usize> {
    lu: [[f64; N]; N],
    inv: [f64; N],
    perm: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// Factors `m`; None if a pivot is zero or not finite, or below 1e-14 of the largest entry.
    pub fn new(mut m: [[f64; N]; N]) -> Option<Lu<N>> {
        let mut perm = [0; N];
        let mut inv = [0.0; N];
        factor(m.as_flattened_mut(), N, &mut perm, &mut inv).then_some(Lu { lu: m, inv, perm })
    }

    /// Solves M x = b.
    pub fn solve(&self, b: &[f64; N]) -> [f64; N] {
        let mut x = [0.0; N];
        solve(self.lu.as_flattened(), &self.perm, &self.inv, b, &mut x, 1);
        x
    }

    /// Solves M X = B for a matrix of C columns (rows of B are equation rows).
    pub fn solve_columns<const C: usize>(&self, b: &[[f64; C]; N]) -> [[f64; C]; N] {
        let mut x = [[0.0; C]; N];
        solve(
            self.lu.as_flattened(),
            &self.perm,
            &self.inv,
            b.as_flattened(),
            x.as_flattened_mut(),
            C,
        );
        x
    }
}

#[cfg(test)]
mod tests {
    use super::Lu;

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        let m = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let x_true = [1.0, -2.0, 3.0];
        let b: [f64; 3] = std::array::from_fn(|i| (0..3).map(|k| m[i][k] * x_true[k]).sum());
        let x = Lu::new(m).expect("regular").solve(&b);
        for (a, e) in x.iter().zip(x_true) {
            assert!((a - e).abs() < 1e-14, "{a} vs {e}");
        }
        let cols = Lu::new(m).expect("regular").solve_columns(&[
            [b[0], 2.0 * b[0]],
            [b[1], 2.0 * b[1]],
            [b[2], 2.0 * b[2]],
        ]);
        for i in 0..3 {
            assert!((cols[i][0] - x_true[i]).abs() < 1e-14);
            assert!((cols[i][1] - 2.0 * x_true[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn rejects_a_singular_matrix() {
        assert!(Lu::new([[1.0, 2.0], [2.0, 4.0]]).is_none());
        assert!(Lu::new([[0.0, 0.0], [0.0, 0.0]]).is_none());
        assert!(Lu::new([[f64::NAN, 0.0], [0.0, 1.0]]).is_none());
    }
}
