//! The step options of a continuation: defaults that scale with the range of the varied
//! parameters (a mass in kg moves 40 kg in as many points as a mass fraction moves 0.4), and
//! values checked before anything runs.

use crate::Failure;

/// `--step`, `--max-step` and `--max-points`.
#[derive(clap::Args)]
pub struct Steps {
    /// First step in arclength (default: a fifth of the largest step; for `cycles`, at most
    /// 0.01, the first cycle's amplitude). A length, so positive: the direction is the run's
    /// (from --from to --to for `continue` and `cycles`, --direction for `boundary`).
    #[arg(long, allow_hyphen_values = true)]
    pub step: Option<f64>,
    /// Largest step in arclength (default: 1/50 of the parameter's range for `continue`,
    /// 1/100 of the box's diagonal for `boundary`, 1/25 of the range but at least 0.25 for
    /// `cycles`, whose steps also measure the orbit and the period).
    #[arg(long, allow_hyphen_values = true)]
    pub max_step: Option<f64>,
    /// Most points per branch or curve; one that needs more stops there, says so and exits
    /// with status 1, its points written and marked partial.
    #[arg(long, default_value_t = 2000, value_parser = super::count)]
    pub max_points: usize,
}

/// Steps ready for the continuation: first, smallest and largest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolved {
    pub first: f64,
    pub min: f64,
    pub max: f64,
    pub max_points: usize,
}

/// The smallest step, as a fraction of the largest: where halving a refused step goes below
/// it, the run fails with where and why.
const MIN_STEP_FRACTION: f64 = 1e-7;

/// Memory per point of a branch kept for the output (its state, eigenvalues and the rows
/// printed from them), for `dim` states: generous, from the sizes of the structures.
pub fn bytes_per_point(dim: usize) -> f64 {
    2000.0 + 200.0 * dim as f64
}

impl Steps {
    /// The steps for a run over a parameter range of size `span`, with `default_max` the
    /// largest step unless --max-step is given.
    pub fn resolve(&self, default_max: f64, dim: usize) -> Result<Resolved, Failure> {
        let positive = |option: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(x)
            } else {
                Err(Failure::input(format!(
                    "{option} {}: a step is a length in arclength, a positive finite number (the \
                     direction is set by the run)",
                    crate::output::number(x)
                ))
                .at(option))
            }
        };
        let first = self.step.map(|s| positive("--step", s)).transpose()?;
        let given_max = self
            .max_step
            .map(|s| positive("--max-step", s))
            .transpose()?;
        if default_max.is_infinite() {
            return Err(Failure::input(
                "the range of the varied parameters is wider than a double can hold (its length \
                 overflows): give a narrower range",
            ));
        }
        if default_max.is_nan() || default_max <= 0.0 {
            return Err(Failure::input(
                "the range of the varied parameters is empty: give a range with two different, \
                 finite ends",
            ));
        }
        // Steps are a fiftieth of the range by default (a hundredth of a box's diagonal):
        // one longer than the whole range would make the smallest step longer than it too.
        let whole = 100.0 * default_max;
        for (option, step) in [("--step", first), ("--max-step", given_max)] {
            if let Some(step) = step.filter(|&step| step > whole) {
                return Err(Failure::input(format!(
                    "{option} {} is longer than the whole range of the run (about {}): give a \
                     step within it",
                    crate::output::number(step),
                    crate::output::number(whole)
                ))
                .at(option));
            }
        }
        let max = match (given_max, first) {
            (Some(max), Some(first)) if first > max => {
                return Err(Failure::input(format!(
                    "--step {first} is larger than --max-step {max}"
                ))
                .at("--step"));
            }
            (Some(max), _) => max,
            (None, Some(first)) => default_max.max(first),
            (None, None) => default_max,
        };
        let first = first.unwrap_or(0.2 * max);
        let min = (MIN_STEP_FRACTION * max).min(first);
        if self.max_points < 2 {
            return Err(Failure::input(format!(
                "--max-points {}: a branch needs at least 2 points",
                self.max_points
            ))
            .at("--max-points"));
        }
        crate::budget::check(
            self.max_points as f64 * bytes_per_point(dim),
            self.max_points as f64,
            "points",
            "--max-points",
        )?;
        Ok(Resolved {
            first,
            min,
            max,
            max_points: self.max_points,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn steps(step: Option<f64>, max_step: Option<f64>) -> Steps {
        Steps {
            step,
            max_step,
            max_points: 2000,
        }
    }

    #[test]
    fn defaults_scale_with_the_range() {
        let r = steps(None, None).resolve(9.8, 6).unwrap();
        assert_eq!((r.first, r.max), (0.2 * 9.8, 9.8));
        assert!(r.min > 0.0 && r.min <= r.first);
    }

    #[test]
    fn bad_steps_are_refused_with_their_option() {
        for (s, m, option) in [
            (Some(f64::NAN), None, "--step"),
            (Some(-0.01), None, "--step"),
            (Some(0.0), None, "--step"),
            (None, Some(0.0), "--max-step"),
            (None, Some(-1.0), "--max-step"),
            (None, Some(f64::NAN), "--max-step"),
            (Some(0.5), Some(0.1), "--step"),
        ] {
            let failure = steps(s, m).resolve(0.02, 6).unwrap_err();
            assert_eq!(
                failure.option.as_deref(),
                Some(option),
                "{}",
                failure.message
            );
            assert_eq!(failure.code, 2);
        }
        assert!(steps(None, None).resolve(f64::NAN, 6).is_err());
    }
}
