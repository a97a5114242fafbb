//! The pseudo-arclength loop shared by every continuation (equilibria, bifurcation curves,
//! cycles): predictor and corrector (given by the problem), step control and acceptance, the
//! end at the bounds of the parameters, special points between accepted points, and how a run
//! ends.

use nalgebra::DVector;

/// A defining system continued by [`run`]; `Solved` is a converged point with its tangent.
pub(crate) trait Problem {
    type Solved: Clone;

    /// The point and its unit tangent, in the norm that steps are measured in.
    fn position(&self, s: &Self::Solved) -> DVector<f64>;
    fn tangent(&self, s: &Self::Solved) -> DVector<f64>;
    /// The point at arclength `ds` from `from` along its tangent, converged, with its tangent.
    fn step(&mut self, from: &Self::Solved, ds: f64) -> Result<Self::Solved, String>;
    /// Why a converged point ends the run before it is reported, if it does (a point that is
    /// no longer of the kind the problem follows).
    fn invalid(&mut self, _s: &Self::Solved) -> Option<String> {
        None
    }
    /// Whether a point is beyond the bounds of the parameters.
    fn outside(&self, s: &Self::Solved) -> bool;
    /// The point on the bound crossed between `from` (inside) and `next` (outside).
    fn at_bound(&mut self, from: &Self::Solved, next: &Self::Solved) -> AtBound<Self::Solved>;
    /// Called with every accepted step before anything else: Some(reason) ends the run at
    /// `from`, `to` not reported (a step that went past where the problem ends, and would be
    /// wrong to show).
    fn ends_before(&mut self, _from: &Self::Solved, _to: &Self::Solved) -> Option<String> {
        None
    }
    /// Called with every accepted step (after `from`, before `to` is reported): special points
    /// between the two are found here, and `to` may be replaced by the point where the run
    /// ends. Some(reason) ends the run after `to`.
    fn accepted(&mut self, from: &Self::Solved, to: &mut Self::Solved) -> Option<String>;
    /// Every point of the run, the first included, as it is accepted.
    fn report(&mut self, s: &Self::Solved);
    /// Called before each step from `current`, which the problem may replace (on a new mesh,
    /// say); the default keeps it.
    fn before_step(&mut self, _current: &mut Self::Solved, _steps_taken: usize) {}
}

/// Where a step that left the bounds ends.
pub(crate) enum AtBound<S> {
    /// The point on the bound: reported, and the run ends there.
    Point(S),
    /// The current point is on the bound already (a start on it, stepping out): the run ends.
    Here,
    /// The point on the bound did not converge: a shorter step is tried.
    Failed(String),
}

/// Step sizes and the point limit.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Steps {
    pub initial: f64,
    pub min: f64,
    pub max: f64,
    pub max_points: usize,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum End {
    /// A bound of the parameters was reached; the last point is on it.
    Bound,
    PointLimit,
    /// The step fell below the minimum; why the last step failed.
    StepTooSmall(String),
    /// A step converged to the point it started from: steps this short cannot advance.
    Stalled(String),
    /// A converged point was not of the kind followed ([`Problem::invalid`]).
    Invalid(String),
    /// The problem ended the run ([`Problem::accepted`]).
    Stopped(String),
}

/// Continues from `first` until a bound, the point limit, a step too small or the problem's
/// own end. Steps grow by 1.3 after each accepted point up to the largest, and are halved
/// after each refused one: where the corrector fails, or where the step turns too sharply
/// ([`super::step::refused`]).
pub(crate) fn run<P: Problem>(problem: &mut P, first: P::Solved, steps: &Steps) -> End {
    let mut current = first;
    problem.report(&current);
    let mut points = 1;
    let mut ds = steps.initial.abs().clamp(steps.min, steps.max);
    let mut taken = 0;
    while points < steps.max_points {
        problem.before_step(&mut current, taken);
        let next = problem.step(&current, ds).and_then(|next| {
            match super::step::refused(
                &problem.position(&current),
                &problem.tangent(&current),
                &problem.position(&next),
                &problem.tangent(&next),
                ds,
            ) {
                None => Ok(next),
                Some(reason) => Err(reason),
            }
        });
        if let Ok(next) = &next
            && let Some(reason) = problem.invalid(next)
        {
            return End::Invalid(reason);
        }
        // A step below the rounding of the point's values converges to the point itself: the
        // run would repeat it (or take it for a bound) instead of advancing.
        if let Ok(next) = &next
            && problem.position(next) == problem.position(&current)
        {
            return End::Stalled(format!(
                "a step of {ds:.1e} does not move the point at all (it is below the rounding of \
                 the point's values)"
            ));
        }
        let mut on_bound = false;
        let next = match next {
            Ok(next) if problem.outside(&next) => match problem.at_bound(&current, &next) {
                AtBound::Point(end) => {
                    on_bound = true;
                    Ok(end)
                }
                AtBound::Here => return End::Bound,
                AtBound::Failed(reason) => Err(reason),
            },
            next => next,
        };
        let mut next = match next {
            Ok(next) => next,
            Err(reason) => {
                ds *= 0.5;
                if ds < steps.min {
                    return End::StepTooSmall(format!(
                        "the step fell below the minimum {:.1e}: {reason}",
                        steps.min
                    ));
                }
                continue;
            }
        };
        if let Some(reason) = problem.ends_before(&current, &next) {
            return End::Stopped(reason);
        }
        let stop = problem.accepted(&current, &mut next);
        problem.report(&next);
        points += 1;
        taken += 1;
        if let Some(reason) = stop {
            return End::Stopped(reason);
        }
        if on_bound {
            return End::Bound;
        }
        current = next;
        ds = (ds * 1.3).min(steps.max);
    }
    End::PointLimit
}
