//! Whether a continuation step stays on its branch, for every kind of continuation.

use nalgebra::DVector;

/// The largest angle between the tangents at the two ends of a step (30°).
const MAX_TURN: f64 = std::f64::consts::FRAC_PI_6;
/// The largest angle between the secant of a step and either tangent (15°).
const MAX_SECANT: f64 = std::f64::consts::FRAC_PI_6 / 2.0;

fn angle(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    let cos = a.dot(b) / (a.norm() * b.norm());
    cos.clamp(-1.0, 1.0).acos()
}

/// Why the step of length `ds` from `from` (tangent `from_tangent`) to the corrected point
/// `to` (tangent `to_tangent`) must be refused, or None if it can be kept.
///
/// A corrector that lands on a neighbouring branch (across the two folds of an S, say)
/// moves far from the predictor or leaves the tangents and the secant disagreeing: on a
/// smooth arc the secant lies halfway between the two tangents, while on a jump to a
/// parallel branch the tangents stay parallel and the secant slants.
pub(crate) fn refused(
    from: &DVector<f64>,
    from_tangent: &DVector<f64>,
    to: &DVector<f64>,
    to_tangent: &DVector<f64>,
    ds: f64,
) -> Option<String> {
    let secant = to - from;
    if secant.norm() >= 2.0 * ds + 1e-12 {
        return Some(format!(
            "the corrector moved {:.2e}, more than twice the step",
            secant.norm()
        ));
    }
    let turn = angle(from_tangent, to_tangent);
    let slant = angle(&secant, from_tangent).max(angle(&secant, to_tangent));
    (turn >= MAX_TURN || slant >= MAX_SECANT).then(|| {
        format!(
            "the branch turns by {:.0}° within one step",
            turn.max(slant).to_degrees()
        )
    })
}
