//! Stability maps: the steady state and its stability at every point of a parameter grid.
//!
//! Every grid point is computed on its own, from the same guess (Newton's method on the full
//! equations, as `trim`), so the result does not depend on the order of the points, on the
//! number of threads or on how the grid is split into shards: the slices of a sharded sweep,
//! merged, equal the whole sweep exactly.

use crate::model::Model;
use rayon::prelude::*;

/// One axis of a grid: a parameter from `from` to `to` in `points` values (both ends included).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub parameter: usize,
    pub from: f64,
    pub to: f64,
    pub points: usize,
}

impl Axis {
    pub fn value(&self, k: usize) -> f64 {
        if self.points == 1 {
            self.from
        } else {
            self.from + (self.to - self.from) * k as f64 / (self.points - 1) as f64
        }
    }
}

/// The result at one grid point.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// Position in the grid, the first axis varying slowest.
    pub index: usize,
    /// The values of the grid's parameters.
    pub values: Vec<f64>,
    /// The steady state, if Newton's method found one from the guess.
    pub state: Option<Vec<f64>>,
    /// Eigenvalues with positive real part, and the largest real part (NaN without a state).
    pub unstable: usize,
    pub largest_real_part: f64,
}

/// The number of points of a grid (saturating at `usize::MAX`, never overflowing).
pub fn grid_size(axes: &[Axis]) -> usize {
    axes.iter().fold(1usize, |n, a| n.saturating_mul(a.points))
}

/// The indices of shard `shard` of `shards` (contiguous, as even as possible).
pub fn shard_range(size: usize, shard: usize, shards: usize) -> std::ops::Range<usize> {
    (size * shard / shards)..(size * (shard + 1) / shards)
}

/// The grid's parameter values at a flat index, the first axis varying slowest.
fn values_at(axes: &[Axis], mut index: usize) -> Vec<f64> {
    let mut values = vec![0.0; axes.len()];
    for (k, axis) in axes.iter().enumerate().rev() {
        values[k] = axis.value(index % axis.points);
        index /= axis.points;
    }
    values
}

/// The steady state found from `guess` at `parameters` (None if Newton's method fails), its
/// number of eigenvalues with positive real part and the largest real part (NaN without one).
pub fn stability(
    model: &dyn Model,
    parameters: &[f64],
    guess: &[f64],
) -> (Option<Vec<f64>>, usize, f64) {
    let state = crate::steady_state(model, parameters, guess)
        .ok()
        .map(|(y, _)| y);
    let eigenvalues = state.as_ref().and_then(|y| {
        let n = y.len();
        let (mut f, mut jy) = (vec![0.0; n], nalgebra::DMatrix::zeros(n, n));
        model.jacobians(y, parameters, &mut f, &mut jy, None).ok()?;
        Some(jy.complex_eigenvalues())
    });
    let (unstable, largest_real_part) = match &eigenvalues {
        Some(e) => {
            let scale = 1.0 + e.iter().fold(0.0f64, |m, z| m.max(z.norm()));
            (
                e.iter().filter(|z| z.re > 1e-9 * scale).count(),
                e.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max),
            )
        }
        None => (0, f64::NAN),
    };
    (state, unstable, largest_real_part)
}

/// The stability map of `model` over the points `range` of the grid `axes` (all of them for
/// `0..grid_size(axes)`), the other parameters at `parameters`, steady states from `guess`.
/// Runs in parallel; the order of the result is the order of the indices.
pub fn sweep(
    model: &dyn Model,
    parameters: &[f64],
    axes: &[Axis],
    guess: &[f64],
    range: std::ops::Range<usize>,
) -> Vec<SweepPoint> {
    sweep_with(model, parameters, axes, guess, range, &|| {})
}

/// Like `sweep`; `done` is called (from any thread) after each point, for progress reports.
pub fn sweep_with(
    model: &dyn Model,
    parameters: &[f64],
    axes: &[Axis],
    guess: &[f64],
    range: std::ops::Range<usize>,
    done: &(dyn Fn() + Sync),
) -> Vec<SweepPoint> {
    range
        .into_par_iter()
        .map(|index| {
            let values = values_at(axes, index);
            let mut p = parameters.to_vec();
            for (axis, v) in axes.iter().zip(&values) {
                p[axis.parameter] = *v;
            }
            let (state, unstable, largest_real_part) = stability(model, &p, guess);
            done();
            SweepPoint {
                index,
                values,
                state,
                unstable,
                largest_real_part,
            }
        })
        .collect()
}
