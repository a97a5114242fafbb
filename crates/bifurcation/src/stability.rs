//! Stable, neutral or unstable: one rule, from the eigenvalues, for every result.
//!
//! An eigenvalue whose real part is within [`NEUTRAL_TOLERANCE`] × the matrix's scale of zero
//! is on the imaginary axis: rounding alone could move it to either side, so it decides
//! nothing. A point with such an eigenvalue and none in the right half-plane is *neutral* —
//! at a fold, branch or Hopf point, on an undamped oscillator — never reported as stable.

use crate::eigen::Spectrum;
use serde::Serialize;
use std::fmt;

/// Real parts within this fraction of the scale of the matrix (the Frobenius norm of the
/// balanced Jacobian) count as zero. Simple eigenvalues are computed to about 1e-15 of it;
/// the margin covers points on bifurcation curves, whose critical eigenvalues are zero only
/// to the tolerance of Newton's method, and nearly defective pairs.
pub const NEUTRAL_TOLERANCE: f64 = 1e-9;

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

impl Spectrum {
    /// The largest |Re λ| that counts as zero for this matrix.
    pub fn neutral_band(&self) -> f64 {
        NEUTRAL_TOLERANCE * self.scale
    }

    /// The stability that the eigenvalues give.
    pub fn classify(&self) -> Classification {
        let band = self.neutral_band();
        let unstable = self.eigenvalues.iter().filter(|z| z.re > band).count();
        let neutral = self
            .eigenvalues
            .iter()
            .filter(|z| z.re.abs() <= band)
            .count();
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
        let c = spectrum(&[(-1.0, 0.0), (1e-13, 2.0), (1e-13, -2.0)]).classify();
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
