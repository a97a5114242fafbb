//! The pseudo-arclength loop: predictor and corrector (given by the problem), step control and
//! acceptance, the end at a bound of the parameter, special points between accepted points,
//! and how a run ends.

use nalgebra::DVector;

/// A defining system continued by [`run`]; `Solved` is a converged point with its tangent.
pub(crate) trait Problem {
    type Solved: Clone;

    /// The point and its unit tangent, in the norm that steps are measured in.
    fn position(&self, s: &Self::Solved) -> DVector<f64>;
    fn tangent(&self, s: &Self::Solved) -> DVector<f64>;
    /// The continuation parameter of a point.
    fn parameter(&self, s: &Self::Solved) -> f64;
    /// The point at arclength `ds` from `from` along its tangent, converged, with its tangent.
    fn step(&mut self, from: &Self::Solved, ds: f64) -> Result<Self::Solved, String>;
    /// The point after `from` where the parameter equals `bound`.
    fn at_bound(&mut self, from: &Self::Solved, bound: f64) -> Option<Self::Solved>;
    /// Called with every accepted step (after `from`, before `to` is reported): special points
    /// between the two are found here. Some(reason) ends the run after `to`.
    fn accepted(&mut self, from: &Self::Solved, to: &Self::Solved) -> Option<String>;
    /// Every point of the run, the first included, as it is accepted.
    fn report(&mut self, s: &Self::Solved);
    /// Called before each step from `current`, which the problem may replace (on a new mesh,
    /// say); the default keeps it.
    fn before_step(&mut self, _current: &mut Self::Solved, _steps_taken: usize) {}
}

/// Step sizes, bounds of the parameter and the point limit.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Steps {
    pub initial: f64,
    pub min: f64,
    pub max: f64,
    pub bounds: (f64, f64),
    pub max_points: usize,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum End {
    /// The parameter reached this bound; the last point is on it.
    Bound(f64),
    PointLimit,
    /// The step fell below the minimum; why the last step failed.
    StepTooSmall(String),
    /// The problem ended the run (see [`Problem::accepted`]).
    Stopped(String),
}

/// Continues from `first` until a bound, the point limit, a step too small or the problem's
/// own end.
pub(crate) fn run<P: Problem>(problem: &mut P, first: P::Solved, steps: &Steps) -> End {
    let mut current = first;
    problem.report(&current);
    let mut points = 1;
    let mut ds = steps.initial.abs().clamp(steps.min, steps.max);
    let mut taken = 0;
    while points < steps.max_points {
        problem.before_step(&mut current, taken);
        let next = problem.step(&current, ds).and_then(|next| {
            match crate::step::refused(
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
        let parameter = next.as_ref().map_or(f64::NAN, |s| problem.parameter(s));
        let bound = if parameter >= steps.bounds.1 {
            Some(steps.bounds.1)
        } else if parameter <= steps.bounds.0 {
            Some(steps.bounds.0)
        } else {
            None
        };
        let next = match (next, bound) {
            (Ok(_), Some(bound)) => problem.at_bound(&current, bound).ok_or_else(|| {
                format!("the point at the bound {bound} of the parameter did not converge")
            }),
            (next, _) => next,
        };
        let next = match next {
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
        let stop = problem.accepted(&current, &next);
        problem.report(&next);
        points += 1;
        taken += 1;
        if let Some(bound) = bound {
            return End::Bound(bound);
        }
        if let Some(reason) = stop {
            return End::Stopped(reason);
        }
        current = next;
        ds = (ds * 1.3).min(steps.max);
    }
    End::PointLimit
}
