//! Floquet multipliers of a cycle: the eigenvalues of its monodromy matrix, one of them the
//! trivial multiplier 1 (the direction along the orbit), the others deciding its stability.

use crate::eigen;
use nalgebra::{Complex, DMatrix};

type C64 = Complex<f64>;

/// The smallest margin beyond the unit circle for a multiplier to count as off it.
const MIN_BAND: f64 = 1e-8;

/// The multipliers of one cycle.
#[derive(Debug, Clone)]
pub(crate) struct Floquet {
    /// By decreasing modulus.
    pub multipliers: Vec<C64>,
    /// Which one is the trivial multiplier (the nearest to 1).
    pub trivial: usize,
    /// |μ_trivial − 1|: how far the discretization leaves it from 1.
    pub trivial_error: f64,
    /// Nontrivial multipliers outside the unit circle, and on it (within the band).
    pub unstable: usize,
    pub neutral: usize,
}

impl Floquet {
    pub fn of(monodromy: &DMatrix<f64>) -> Result<Floquet, String> {
        let spectrum = eigen::eigenvalues(monodromy).map_err(|e| e.to_string())?;
        let mut multipliers = spectrum.eigenvalues;
        multipliers.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
        let one = C64::new(1.0, 0.0);
        let trivial = (0..multipliers.len())
            .min_by(|&a, &b| {
                (multipliers[a] - one)
                    .norm()
                    .total_cmp(&(multipliers[b] - one).norm())
            })
            .ok_or("a cycle of a field without states")?;
        let trivial_error = (multipliers[trivial] - one).norm();
        let band = Floquet::band_for(trivial_error);
        let others = || {
            multipliers
                .iter()
                .enumerate()
                .filter(move |(i, _)| *i != trivial)
                .map(|(_, z)| z.norm())
        };
        let unstable = others().filter(|r| *r > 1.0 + band).count();
        let neutral = others().filter(|r| (r - 1.0).abs() <= band).count();
        Ok(Floquet {
            multipliers,
            trivial,
            trivial_error,
            unstable,
            neutral,
        })
    }

    /// How far from the unit circle a multiplier must be to count as off it: ten times the
    /// error of the trivial multiplier (the discretization's), at least 1e-8.
    pub(crate) fn band_for(trivial_error: f64) -> f64 {
        (10.0 * trivial_error).max(MIN_BAND)
    }

    /// The nontrivial multipliers.
    pub fn others(&self) -> impl Iterator<Item = C64> + '_ {
        self.multipliers
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != self.trivial)
            .map(|(_, z)| *z)
    }

    /// Π (1 + μᵢ) over the nontrivial multipliers: zero where one of them is −1.
    pub fn period_doubling_test(&self) -> f64 {
        self.others()
            .fold(C64::new(1.0, 0.0), |p, z| p * (z + 1.0))
            .re
    }

    /// Π_{i<j} (μᵢ μⱼ − 1) over the nontrivial multipliers: zero where a pair e^{±iθ} is on the
    /// unit circle (or two real ones are reciprocal: a neutral saddle, told apart after).
    pub fn neimark_sacker_test(&self) -> f64 {
        let others: Vec<C64> = self.others().collect();
        let mut product = C64::new(1.0, 0.0);
        for i in 0..others.len() {
            for j in i + 1..others.len() {
                product *= others[i] * others[j] - 1.0;
            }
        }
        product.re
    }

    /// A real multiplier near −1, if there is one.
    pub fn near_minus_one(&self, tolerance: f64) -> Option<C64> {
        self.others()
            .find(|z| z.im.abs() <= tolerance && (z.re + 1.0).abs() <= tolerance)
    }

    /// A nontrivial multiplier near 1, if there is one (a fold or branch point of cycles).
    pub fn near_one(&self, tolerance: f64) -> Option<C64> {
        self.others().find(|z| (z - 1.0).norm() <= tolerance)
    }

    /// The angle θ ∈ (0, π) of a complex pair on the unit circle, if there is one.
    pub fn on_circle(&self, tolerance: f64) -> Option<f64> {
        self.others()
            .filter(|z| z.im > tolerance && (z.norm() - 1.0).abs() <= tolerance)
            .min_by(|a, b| (a.norm() - 1.0).abs().total_cmp(&(b.norm() - 1.0).abs()))
            .map(|z| z.arg())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trivial_multiplier_stability_and_tests() {
        // Multipliers 1, −0.5 and a pair 0.3 ± 0.4i: stable; no period doubling or torus.
        let m = DMatrix::from_row_slice(
            4,
            4,
            &[
                1.0, 0.0, 0.0, 0.0, //
                0.0, -0.5, 0.0, 0.0, //
                0.0, 0.0, 0.3, -0.4, //
                0.0, 0.0, 0.4, 0.3,
            ],
        );
        let f = Floquet::of(&m).unwrap();
        assert!(f.trivial_error < 1e-14);
        assert_eq!((f.unstable, f.neutral), (0, 0));
        // Π(1 + μ) = 0.5 · |1.3 + 0.4i|² = 0.5 · 1.85.
        assert!((f.period_doubling_test() - 0.925).abs() < 1e-14);
        assert!(f.near_minus_one(1e-6).is_none());
        let mut m2 = m.clone();
        m2[(1, 1)] = -1.0;
        let f2 = Floquet::of(&m2).unwrap();
        assert!(f2.period_doubling_test().abs() < 1e-14);
        assert!(f2.near_minus_one(1e-9).is_some());
    }
}
