//! Stable, neutral or unstable: one rule, from the eigenvalues, for every result.
//!
//! An eigenvalue λ is on the imaginary axis when |Re λ| ≤ [`RELATIVE_TOLERANCE`] |λ| +
//! [`ABSOLUTE_TOLERANCE`] ‖A‖ (‖A‖ the Frobenius norm the matrix has balanced): within a small angle of the axis (a pair ±iω at a Hopf point,
//! the modes of an undamped system, resolved however fast they oscillate), or zero to the
//! rounding of the matrix (a fold or branch point). Rounding alone could move such an
//! eigenvalue to either side, so it decides nothing: a point with one and none in the
//! right half-plane is *neutral*, never reported as stable.

use crate::eigen::Spectrum;
use serde::Serialize;
use std::fmt;

/// The angle, in radians, within which an eigenvalue counts as on the axis. Eigenvalues are
/// computed to about 1e-15 of their size; the margin covers the critical pairs of points on
/// Hopf curves, zero only to the tolerance of Newton's method.
pub const RELATIVE_TOLERANCE: f64 = 1e-11;

/// The size, relative to the Frobenius norm of the matrix balanced ([`Spectrum::scale`]),
/// below which an eigenvalue counts as zero: rounding moves the eigenvalues of a matrix by about 1e-16 of its norm, and the
/// critical eigenvalue of a located fold or branch point is zero to about 1e-14 of it.
pub const ABSOLUTE_TOLERANCE: f64 = 1e-13;

/// The linear stability of an equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stability {
    /// Every eigenvalue in the open left half-plane.
    Stable,
    /// None in the right half-plane, some on the imaginary axis (to the tolerance).
    Neutral,
    /// Some in the right half-plane.
    Unstable,
}

impl fmt::Display for Stability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Stability::Stable => "stable",
            Stability::Neutral => "neutral",
            Stability::Unstable => "unstable",
        })
    }
}

/// How many eigenvalues lie right of the axis and on it, and what that makes the point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Classification {
    pub unstable: usize,
    pub neutral: usize,
    pub stability: Stability,
}

/// The largest |Re λ| that counts as zero for an eigenvalue λ of a matrix of balanced
/// Frobenius norm `scale` ([`Spectrum::scale`]).
pub fn band(lambda: nalgebra::Complex<f64>, scale: f64) -> f64 {
    RELATIVE_TOLERANCE * lambda.norm() + ABSOLUTE_TOLERANCE * scale
}

impl Spectrum {
    /// The largest |Re λ| that counts as zero for the eigenvalue λ of this matrix.
    pub fn neutral_band(&self, lambda: nalgebra::Complex<f64>) -> f64 {
        band(lambda, self.scale)
    }

    /// The stability that the eigenvalues give.
    pub fn classify(&self) -> Classification {
        let (mut unstable, mut neutral) = (0, 0);
        for &lambda in &self.eigenvalues {
            let band = self.neutral_band(lambda);
            if lambda.re > band {
                unstable += 1;
            } else if lambda.re.abs() <= band {
                neutral += 1;
            }
        }
        let stability = if unstable > 0 {
            Stability::Unstable
        } else if neutral > 0 {
            Stability::Neutral
        } else {
            Stability::Stable
        };
        Classification {
            unstable,
            neutral,
            stability,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Complex;

    fn spectrum(values: &[(f64, f64)]) -> Spectrum {
        Spectrum {
            eigenvalues: values
                .iter()
                .map(|&(re, im)| Complex::new(re, im))
                .collect(),
            scale: 1.0,
        }
    }

    #[test]
    fn the_axis_makes_a_point_neutral_never_stable() {
        let c = spectrum(&[(-1.0, 0.0), (1e-14, 2.0), (1e-14, -2.0)]).classify();
        assert_eq!(
            (c.stability, c.neutral, c.unstable),
            (Stability::Neutral, 2, 0)
        );
        let c = spectrum(&[(-1.0, 0.0), (-1e-3, 2.0)]).classify();
        assert_eq!(c.stability, Stability::Stable);
        let c = spectrum(&[(0.0, 0.0), (1e-6, 0.0)]).classify();
        assert_eq!(
            (c.stability, c.neutral, c.unstable),
            (Stability::Unstable, 1, 1)
        );
    }
}
