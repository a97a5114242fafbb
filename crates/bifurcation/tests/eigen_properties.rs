//! Eigenvalues always return: thousands of random matrices of the classes on which
//! nalgebra's Schur iteration is known to stall (undamped circulatory and gyroscopic systems,
//! with purely imaginary pairs that collide; defective matrices; exact zero eigenvalues), each
//! answered with every eigenvalue right, all of it under a timeout that a hang would exceed.

use bifurcation::eigenvalues;
use nalgebra::{Complex, DMatrix};
use std::sync::mpsc;
use std::time::Duration;

/// A small deterministic generator (xorshift64*), so that a failure can be replayed.
struct Random(u64);

impl Random {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in [-1, 1).
    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// A multiple of 1/4 in [-2, 2]: coincidences (colliding pairs) are then common.
    fn quarter(&mut self) -> f64 {
        (self.uniform() * 8.0).round() / 4.0
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// [[0, I], [−K, −G]] for a random stiffness K (not symmetric: circulatory forces) and, if
/// `gyroscopic`, a random skew-symmetric G; undamped, so eigenvalues pair up as ±λ.
fn mechanical(r: &mut Random, dofs: usize, gyroscopic: bool) -> DMatrix<f64> {
    let n = 2 * dofs;
    let mut a = DMatrix::zeros(n, n);
    for i in 0..dofs {
        a[(i, dofs + i)] = 1.0;
        for j in 0..dofs {
            a[(dofs + i, j)] = -r.quarter();
        }
    }
    if gyroscopic {
        for i in 0..dofs {
            for j in i + 1..dofs {
                let g = r.quarter();
                a[(dofs + i, dofs + j)] = -g;
                a[(dofs + j, dofs + i)] = g;
            }
        }
    }
    a
}

/// S D S⁻¹ with D block diagonal of known blocks (zeros, rotations ±iω, 2×2 and 3×3 Jordan
/// blocks, real values) and S a product of unit triangular matrices with small entries; the
/// known eigenvalues, with how accurately they can be computed (defective ones only to about
/// ε^(1/k)).
fn known_spectrum(r: &mut Random, size: usize) -> (DMatrix<f64>, Vec<(Complex<f64>, f64)>) {
    let mut d = DMatrix::zeros(size, size);
    let mut known = Vec::new();
    let mut i = 0;
    while i < size {
        let room = size - i;
        match r.below(5) {
            0 => {
                known.push((Complex::new(0.0, 0.0), 1e-9));
                i += 1;
            }
            1 if room >= 2 => {
                let omega = 0.25 + r.below(8) as f64 * 0.25;
                d[(i, i + 1)] = omega;
                d[(i + 1, i)] = -omega;
                known.push((Complex::new(0.0, omega), 1e-9));
                known.push((Complex::new(0.0, -omega), 1e-9));
                i += 2;
            }
            2 if room >= 2 => {
                let lambda = r.quarter();
                d[(i, i)] = lambda;
                d[(i + 1, i + 1)] = lambda;
                d[(i, i + 1)] = 1.0;
                known.extend([(Complex::new(lambda, 0.0), 1e-6); 2]);
                i += 2;
            }
            3 if room >= 3 => {
                let lambda = r.quarter();
                for k in 0..3 {
                    d[(i + k, i + k)] = lambda;
                }
                d[(i, i + 1)] = 1.0;
                d[(i + 1, i + 2)] = 1.0;
                known.extend([(Complex::new(lambda, 0.0), 1e-4); 3]);
                i += 3;
            }
            _ => {
                let lambda = r.quarter();
                d[(i, i)] = lambda;
                known.push((Complex::new(lambda, 0.0), 1e-9));
                i += 1;
            }
        }
    }
    let mut lower = DMatrix::identity(size, size);
    let mut upper = DMatrix::identity(size, size);
    for i in 0..size {
        for j in 0..i {
            lower[(i, j)] = r.quarter() * 0.5;
            upper[(j, i)] = r.quarter() * 0.5;
        }
    }
    let s = lower * upper;
    let s_inverse = s.clone().try_inverse().expect("unit triangular factors");
    (&s * d * s_inverse, known)
}

/// The smallest singular value of A − λI relative to ‖A‖: λ is an eigenvalue of a matrix
/// within that distance of A.
fn backward_error(a: &DMatrix<f64>, lambda: Complex<f64>) -> f64 {
    let n = a.nrows();
    let shifted = a.map(|x| Complex::new(x, 0.0)) - DMatrix::identity(n, n) * lambda;
    let smallest = shifted.singular_values().min();
    smallest / a.norm().max(1.0)
}

/// Checks one matrix: every eigenvalue returned, each a backward-stable one, and the known
/// ones (if any) matched one to one within their accuracy.
fn check(a: &DMatrix<f64>, known: Option<&[(Complex<f64>, f64)]>) -> Result<(), String> {
    let spectrum = eigenvalues(a).map_err(|e| format!("{e} for {a}"))?;
    if spectrum.eigenvalues.len() != a.nrows() {
        return Err(format!("{} eigenvalues of {a}", spectrum.eigenvalues.len()));
    }
    for &lambda in &spectrum.eigenvalues {
        let e = backward_error(a, lambda);
        if e > 1e-9 {
            return Err(format!("λ = {lambda} has backward error {e:e} for {a}"));
        }
    }
    if let Some(known) = known {
        let scale = a.norm().max(1.0);
        let mut left = spectrum.eigenvalues.clone();
        for &(value, _) in known {
            // Equal eigenvalues of different blocks make one larger defective group, computed
            // only as accurately as its worst member.
            let accuracy = known
                .iter()
                .filter(|(other, _)| (other - value).norm() == 0.0)
                .map(|&(_, accuracy)| accuracy)
                .fold(0.0, f64::max);
            let nearest = (0..left.len())
                .min_by(|&i, &j| {
                    (left[i] - value)
                        .norm()
                        .total_cmp(&(left[j] - value).norm())
                })
                .expect("as many as known");
            if (left[nearest] - value).norm() > accuracy * scale {
                return Err(format!(
                    "expected {value}, nearest {} in {:?} for {a}",
                    left[nearest], spectrum.eigenvalues
                ));
            }
            left.swap_remove(nearest);
        }
    }
    Ok(())
}

/// Runs `cases` checks on a thread; a hang fails the test at the timeout instead of
/// stalling the suite.
fn under_timeout(cases: usize, seed: u64, make: fn(&mut Random) -> Result<(), String>) {
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        let mut r = Random(seed);
        let result =
            (0..cases).try_for_each(|k| make(&mut r).map_err(|e| format!("case {k}: {e}")));
        let _ = send.send(result);
    });
    match receive.recv_timeout(Duration::from_secs(300)) {
        Ok(Ok(())) => {}
        Ok(Err(e)) => panic!("{e}"),
        Err(_) => panic!("the eigenvalues of {cases} matrices took more than 300 s: a hang"),
    }
}

#[test]
fn undamped_circulatory_systems() {
    under_timeout(4000, 0x5eed_0001, |r| {
        let dofs = 2 + r.below(4);
        check(&mechanical(r, dofs, false), None)
    });
}

#[test]
fn undamped_gyroscopic_systems() {
    under_timeout(3000, 0x5eed_0002, |r| {
        let dofs = 2 + r.below(4);
        check(&mechanical(r, dofs, true), None)
    });
}

#[test]
fn defective_imaginary_and_zero_eigenvalues_are_found() {
    under_timeout(3000, 0x5eed_0003, |r| {
        let size = 2 + r.below(9);
        let (a, known) = known_spectrum(r, size);
        check(&a, Some(&known))
    });
}

#[test]
fn random_dense_matrices() {
    under_timeout(2000, 0x5eed_0004, |r| {
        let n = 1 + r.below(12);
        let a = DMatrix::from_fn(n, n, |_, _| r.uniform());
        check(&a, None)
    });
}
