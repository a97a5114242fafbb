//! Stability maps: the steady state and its stability at every point of a parameter grid.
//!
//! Every grid point is computed on its own, from the same guess (Newton's method on the full
//! equations, as `trim`), so the result does not depend on the order of the points, on the
//! number of threads or on how the grid is split into shards: the slices of a sharded sweep,
//! merged, equal the whole sweep exactly.

use crate::model::Model;
use bifurcation::Classification;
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
    /// The k-th value. As a weighted mean of the ends it cannot overflow (`to − from` can:
    /// from −1e308 to 1e308), and it stays between them.
    pub fn value(&self, k: usize) -> f64 {
        if self.points == 1 || k == 0 {
            self.from
        } else if k + 1 == self.points {
            self.to
        } else {
            let t = k as f64 / (self.points - 1) as f64;
            self.from * (1.0 - t) + self.to * t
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
    /// The stability of the steady state (None without one, or without eigenvalues).
    pub classification: Option<Classification>,
    /// The largest real part of the eigenvalues (NaN without them).
    pub largest_real_part: f64,
}

/// The number of points of a grid (saturating at `usize::MAX`, never overflowing).
pub fn grid_size(axes: &[Axis]) -> usize {
    axes.iter().fold(1usize, |n, a| n.saturating_mul(a.points))
}

/// The indices of shard `shard` of `shards` (contiguous, as even as possible), computed in
/// 128 bits: `size × shard` overflows 64 for grids of 10¹² points in 10⁸ shards.
pub fn shard_range(size: usize, shard: usize, shards: usize) -> std::ops::Range<usize> {
    let at = |k: usize| (size as u128 * k as u128 / shards.max(1) as u128) as usize;
    at(shard)..at(shard + 1)
}

/// The grid's parameter values at a flat index, the first axis varying slowest.
pub fn values_at(axes: &[Axis], mut index: usize) -> Vec<f64> {
    let mut values = vec![0.0; axes.len()];
    for (k, axis) in axes.iter().enumerate().rev() {
        values[k] = axis.value(index % axis.points);
        index /= axis.points;
    }
    values
}

/// What a stability map computes at each steady state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Measure {
    /// The eigenvalues: the stability and the largest real part.
    #[default]
    Eigenvalues,
    /// The stability alone, without the eigenvalues where the Routh–Hurwitz criterion
    /// decides it (`bifurcation::stability::without_eigenvalues`), from them elsewhere; the
    /// largest real part is not computed (NaN).
    Stability,
}

/// The steady state found from `guess` at `parameters` (None if Newton's method fails), its
/// stability and the largest real part of its eigenvalues (NaN without them, or if `measure`
/// is only the stability).
pub fn stability(
    model: &dyn Model,
    parameters: &[f64],
    guess: &[f64],
    measure: Measure,
) -> (Option<Vec<f64>>, Option<Classification>, f64) {
    let Ok((state, _, jacobian)) = crate::steady_state_with_jacobian(model, parameters, guess)
    else {
        return (None, None, f64::NAN);
    };
    match measure {
        Measure::Stability => {
            let classification = bifurcation::stability::without_eigenvalues(&jacobian)
                .or_else(|| Some(crate::linear::spectrum(&jacobian).ok()?.classify()));
            (Some(state), classification, f64::NAN)
        }
        Measure::Eigenvalues => match crate::linear::spectrum(&jacobian) {
            Ok(s) => {
                let largest = s
                    .eigenvalues
                    .iter()
                    .map(|z| z.re)
                    .fold(f64::NEG_INFINITY, f64::max);
                (Some(state), Some(s.classify()), largest)
            }
            Err(_) => (Some(state), None, f64::NAN),
        },
    }
}

/// A stability map: `model` over the grid `axes`, the other parameters at `parameters`,
/// steady states from `guess`, each with what `measure` asks.
#[derive(Clone, Copy)]
pub struct Sweep<'a> {
    pub model: &'a dyn Model,
    pub parameters: &'a [f64],
    pub axes: &'a [Axis],
    pub guess: &'a [f64],
    pub measure: Measure,
}

/// The points computed (in parallel) and handed over at a time: memory stays bounded
/// whatever the grid's size.
pub const CHUNK: usize = 1 << 14;

impl Sweep<'_> {
    /// The points `range` of the grid (all of them for `0..grid_size(axes)`), computed in
    /// parallel, in the order of their indices.
    pub fn points(&self, range: std::ops::Range<usize>) -> Vec<SweepPoint> {
        let mut points = Vec::with_capacity(range.len());
        let _ = self.in_chunks::<()>(range, &|| {}, &mut |chunk| {
            points.extend(chunk);
            Ok(())
        });
        points
    }

    /// Like `points`, but hands the points to `sink` in order, [`CHUNK`] at a time, so that
    /// a caller can write them out as they come; `done` is called (from any thread) after
    /// each point, for progress reports. Stops at the first error of `sink`.
    pub fn in_chunks<E>(
        &self,
        range: std::ops::Range<usize>,
        done: &(dyn Fn() + Sync),
        sink: &mut dyn FnMut(Vec<SweepPoint>) -> Result<(), E>,
    ) -> Result<(), E> {
        let mut start = range.start;
        while start < range.end {
            let end = start.saturating_add(CHUNK).min(range.end);
            let chunk: Vec<SweepPoint> = (start..end)
                .into_par_iter()
                .map(|index| {
                    let values = values_at(self.axes, index);
                    let mut p = self.parameters.to_vec();
                    for (axis, v) in self.axes.iter().zip(&values) {
                        p[axis.parameter] = *v;
                    }
                    let (state, classification, largest_real_part) =
                        stability(self.model, &p, self.guess, self.measure);
                    done();
                    SweepPoint {
                        index,
                        values,
                        state,
                        classification,
                        largest_real_part,
                    }
                })
                .collect();
            sink(chunk)?;
            start = end;
        }
        Ok(())
    }
}
