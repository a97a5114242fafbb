//! LU factorization with partial pivoting for the small fixed-size mass matrices.
//!
//! nalgebra's `lu()` needs a typenum dimension, which code generic over `const N: usize` cannot
//! name; this kernel works on plain arrays, allocates nothing and is what every model evaluation
//! runs once.

/// The factors of P·M = L·U, stored in one array (L below the diagonal, with unit diagonal),
/// with the reciprocals of U's diagonal.
pub struct Lu<const N: usize> {
    lu: [[f64; N]; N],
    inv: [f64; N],
    perm: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// Factors `m`; None if a pivot is zero or not finite, or below 1e-14 of the largest entry.
    #[allow(clippy::needless_range_loop)]
    pub fn new(mut m: [[f64; N]; N]) -> Option<Lu<N>> {
        let mut scale = 0.0f64;
        for row in &m {
            for x in row {
                scale = scale.max(x.abs());
            }
        }
        let threshold = 1e-14 * scale;
        let mut perm = [0; N];
        for i in 0..N {
            perm[i] = i;
        }
        for col in 0..N {
            let mut pivot = col;
            let mut best = m[col][col].abs();
            for row in col + 1..N {
                let a = m[row][col].abs();
                if a > best {
                    best = a;
                    pivot = row;
                }
            }
            // Written so that a NaN pivot (or scale) also fails.
            if best.is_nan() || best <= threshold || !scale.is_finite() {
                return None;
            }
            if pivot != col {
                m.swap(col, pivot);
                perm.swap(col, pivot);
            }
            let inv = 1.0 / m[col][col];
            for row in col + 1..N {
                let factor = m[row][col] * inv;
                m[row][col] = factor;
                for k in col + 1..N {
                    m[row][k] -= factor * m[col][k];
                }
            }
        }
        let mut inv = [0.0; N];
        for i in 0..N {
            inv[i] = 1.0 / m[i][i];
        }
        Some(Lu { lu: m, inv, perm })
    }

    /// Solves M x = b.
    pub fn solve(&self, b: &[f64; N]) -> [f64; N] {
        let mut x = [0.0; N];
        for (i, xi) in x.iter_mut().enumerate() {
            *xi = b[self.perm[i]];
        }
        for i in 0..N {
            for k in 0..i {
                x[i] -= self.lu[i][k] * x[k];
            }
        }
        for i in (0..N).rev() {
            for k in i + 1..N {
                x[i] -= self.lu[i][k] * x[k];
            }
            x[i] *= self.inv[i];
        }
        x
    }

    /// Solves M X = B for a matrix of C columns (rows of B are equation rows).
    pub fn solve_columns<const C: usize>(&self, b: &[[f64; C]; N]) -> [[f64; C]; N] {
        let mut x = [[0.0; C]; N];
        for i in 0..N {
            x[i] = b[self.perm[i]];
        }
        for i in 0..N {
            for k in 0..i {
                let l = self.lu[i][k];
                let xk = x[k];
                for (xi, xk) in x[i].iter_mut().zip(&xk) {
                    *xi -= l * xk;
                }
            }
        }
        for i in (0..N).rev() {
            for k in i + 1..N {
                let u = self.lu[i][k];
                let xk = x[k];
                for (xi, xk) in x[i].iter_mut().zip(&xk) {
                    *xi -= u * xk;
                }
            }
            let inv = self.inv[i];
            for xi in x[i].iter_mut() {
                *xi *= inv;
            }
        }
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
