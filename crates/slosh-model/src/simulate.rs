//! Time responses of any generated model.
//!
//! The first-order system ẏ = f(y, p) is integrated by Verner's 9(8) method with its
//! ninth-order interpolant, from the `differential-equations` crate (adaptive steps, dense
//! output, event location by Brent's method); `docs/simulation.md` says why this solver and not
//! the crate's DOP853, whose dense output is wrong. Outputs come at the solver's steps, at a
//! fixed spacing, or at requested times; a run can stop when a state reaches a bound in
//! absolute value. A run that fails on the way (the equations stop being finite, the solver
//! gives up) keeps the trajectory up to the failure and says why in terms of the problem — in
//! particular when the problem looks stiff for an explicit method.

use crate::error::shown;
use crate::model::Model;
use bifurcation::roots;
use differential_equations::prelude::*;
use std::cell::RefCell;
use std::fmt;

/// Where the outputs of a simulation are.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// At every accepted step of the solver.
    Steps,
    /// Every `dt` from the start to the end (both included).
    Every(f64),
    /// At these times, within [0, t_end], increasing.
    Times(Vec<f64>),
}

/// Options of a simulation from t = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    pub t_end: f64,
    pub output: Output,
    /// Relative and absolute error tolerances per step.
    pub rtol: f64,
    pub atol: f64,
    /// Stop when |yᵢ| reaches the bound, for these (state index, bound) pairs.
    pub stop_when: Vec<(usize, f64)>,
    /// The solver gives up after this many steps.
    pub max_steps: usize,
}

impl Default for SimulationOptions {
    fn default() -> SimulationOptions {
        SimulationOptions {
            t_end: 10.0,
            output: Output::Steps,
            rtol: 1e-9,
            atol: 1e-12,
            stop_when: Vec::new(),
            max_steps: 1_000_000,
        }
    }
}

/// How a simulation ended.
#[derive(Debug, Clone, PartialEq)]
pub enum SimulationEnd {
    /// It reached t_end.
    Finished,
    /// State `state` reached `bound` in absolute value at `time` (the last output).
    Stopped { state: usize, bound: f64, time: f64 },
    /// It could not go on after `time`: the trajectory holds the outputs up to there.
    Failed { time: f64, reason: String },
}

impl SimulationEnd {
    /// Whether the run covered the whole time span (or stopped at a bound it was asked to).
    pub fn is_complete(&self) -> bool {
        !matches!(self, SimulationEnd::Failed { .. })
    }
}

/// A computed time response.
#[derive(Debug, Clone)]
pub struct Trajectory {
    pub times: Vec<f64>,
    /// The states at `times`, in the model's state order.
    pub states: Vec<Vec<f64>>,
    pub end: SimulationEnd,
    /// Accepted and rejected steps, and evaluations of f.
    pub steps: usize,
    pub rejected: usize,
    pub evaluations: usize,
}

/// Why a simulation could not start.
#[derive(Debug, Clone, PartialEq)]
pub enum SimulationError {
    /// Bad options or a state of the wrong length: what and why.
    Invalid(String),
    /// The equations are not finite (or the mass matrix is singular) at the start.
    NonFinite {
        time: f64,
        state: Vec<f64>,
        message: String,
    },
}

impl fmt::Display for SimulationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimulationError::Invalid(m) => f.write_str(m),
            SimulationError::NonFinite {
                time,
                state,
                message,
            } => write!(f, "at t = {}: {message} (state {state:?})", shown(*time)),
        }
    }
}

impl std::error::Error for SimulationError {}

/// A state the solver works on: a fixed-size array for the common sizes (no allocation in
/// the stages: the 100 s run of the paper's model takes 1.6 ms so, 2.1 ms with a Vec), a Vec
/// otherwise.
trait StateVector: differential_equations::traits::State<f64> + Clone {
    fn from_slice(y: &[f64]) -> Self;
    fn values(&self) -> &[f64];
    fn values_mut(&mut self) -> &mut [f64];
}

impl<const N: usize> StateVector for [f64; N] {
    fn from_slice(y: &[f64]) -> Self {
        y.try_into().expect("the state has the model's size")
    }
    fn values(&self) -> &[f64] {
        self
    }
    fn values_mut(&mut self) -> &mut [f64] {
        self
    }
}

impl StateVector for Vec<f64> {
    fn from_slice(y: &[f64]) -> Self {
        y.to_vec()
    }
    fn values(&self) -> &[f64] {
        self
    }
    fn values_mut(&mut self) -> &mut [f64] {
        self
    }
}

/// The right-hand side for the solver, remembering the first evaluation that failed (the
/// solver's interface has no error path).
struct Rhs<'a> {
    model: &'a dyn Model,
    parameters: &'a [f64],
    failure: RefCell<Option<(f64, Vec<f64>, String)>>,
    /// Evaluations of f, counted here because a run the solver abandons reports none.
    evaluations: std::cell::Cell<usize>,
}

impl<Y: StateVector> ODE<f64, Y> for Rhs<'_> {
    fn diff(&self, t: f64, y: &Y, dydt: &mut Y) {
        self.evaluations.set(self.evaluations.get() + 1);
        if let Err(e) = self
            .model
            .rhs(y.values(), self.parameters, dydt.values_mut())
        {
            dydt.values_mut().fill(f64::NAN);
            let mut failure = self.failure.borrow_mut();
            if failure.is_none() {
                *failure = Some((t, y.values().to_vec(), e.to_string()));
            }
        }
    }
}

/// The outputs recorded so far, and the last accepted step (for a failure report). They live
/// outside the solver, so that a run the solver abandons keeps them.
#[derive(Default)]
struct Samples {
    times: Vec<f64>,
    states: Vec<Vec<f64>>,
    last_step: Option<(f64, Vec<f64>)>,
    /// Accepted steps so far.
    steps: usize,
}

impl Samples {
    fn push(&mut self, t: f64, y: &[f64]) {
        // An output at a time already recorded (the solver's first call is at t = 0 twice).
        if self.times.last() == Some(&t) {
            return;
        }
        self.times.push(t);
        self.states.push(y.to_vec());
    }
}

/// Records the outputs and stops at the first bound reached. The crate's own event solout
/// ends its root search early (|g| ≈ 5e-4 left at a located event here), so the event is
/// located by Illinois regula falsi on the step's interpolant, to rounding in t.
struct Recorder<'a> {
    output: &'a Output,
    t_end: f64,
    bounds: &'a [(usize, f64)],
    /// The next output: its index k (t = k·dt) or its position in the list of times.
    next: usize,
    samples: &'a RefCell<Samples>,
    /// Where the run stopped at a bound (read after the solver has consumed the recorder).
    stop: &'a RefCell<Option<SimulationEnd>>,
}

/// min over the bounds of bound − |yᵢ|, which falls through zero at the first bound reached.
fn margin(bounds: &[(usize, f64)], y: &[f64]) -> f64 {
    bounds
        .iter()
        .map(|&(i, bound)| bound - y[i].abs())
        .fold(f64::INFINITY, f64::min)
}

impl Recorder<'_> {
    /// The output times in (from, to], and t = 0 when `from` is the start.
    fn outputs_until(&mut self, from: f64, to: f64, y: &mut dyn FnMut(f64) -> Vec<f64>) {
        let mut samples = self.samples.borrow_mut();
        match self.output {
            Output::Steps => {
                if from == 0.0 && samples.times.is_empty() {
                    samples.push(0.0, &y(0.0));
                }
                samples.push(to, &y(to));
            }
            Output::Every(dt) => loop {
                // k·dt, and t_end itself for the last output.
                let t = (self.next as f64 * dt).min(self.t_end);
                let last = self.t_end - t <= 1e-12 * dt;
                let t = if last { self.t_end } else { t };
                if t > to || (self.next > 0 && samples.times.last() == Some(&t)) {
                    break;
                }
                samples.push(t, &y(t));
                self.next += 1;
                if last {
                    break;
                }
            },
            Output::Times(times) => {
                while let Some(&t) = times.get(self.next) {
                    if t > to {
                        break;
                    }
                    samples.push(t, &y(t));
                    self.next += 1;
                }
            }
        }
    }
}

impl<Y: StateVector> Solout<f64, Y> for Recorder<'_> {
    fn solout<I>(
        &mut self,
        t_curr: f64,
        t_prev: f64,
        y_curr: &Y,
        y_prev: &Y,
        interpolator: &mut I,
        _solution: &mut Solution<f64, Y>,
    ) -> ControlFlag<f64, Y>
    where
        I: Interpolation<f64, Y> + ?Sized,
    {
        let (g_prev, g_curr) = (
            margin(self.bounds, y_prev.values()),
            margin(self.bounds, y_curr.values()),
        );
        let event = (g_prev > 0.0 && g_curr <= 0.0).then(|| {
            let tolerance = 4.0 * f64::EPSILON * t_curr.abs().max(1.0);
            roots::illinois((t_prev, g_prev), (t_curr, g_curr), tolerance, |t| {
                let y = interpolator.interpolate(t).ok()?;
                Some((margin(self.bounds, y.values()), (t, y)))
            })
            .unwrap_or((t_curr, y_curr.clone()))
        });
        let until = event.as_ref().map_or(t_curr, |(t, _)| *t);
        let mut at = |t: f64| {
            if t == t_curr {
                y_curr.values().to_vec()
            } else if t == t_prev {
                y_prev.values().to_vec()
            } else {
                interpolator
                    .interpolate(t)
                    .map(|y| y.values().to_vec())
                    .unwrap_or_else(|_| vec![f64::NAN; y_curr.values().len()])
            }
        };
        self.outputs_until(t_prev, until, &mut at);
        if y_curr.values().iter().all(|v| v.is_finite()) {
            let mut samples = self.samples.borrow_mut();
            samples.last_step = Some((t_curr, y_curr.values().to_vec()));
            // The solver's first call is the start itself.
            samples.steps += usize::from(t_curr > t_prev);
        }
        match event {
            Some((time, y)) => {
                self.samples.borrow_mut().push(time, y.values());
                let (state, bound) = self
                    .bounds
                    .iter()
                    .copied()
                    .min_by(|a, b| {
                        let y = y.values();
                        (a.1 - y[a.0].abs()).total_cmp(&(b.1 - y[b.0].abs()))
                    })
                    .expect("an event needs a bound");
                *self.stop.borrow_mut() = Some(SimulationEnd::Stopped { state, bound, time });
                ControlFlag::Terminate
            }
            None => ControlFlag::Continue,
        }
    }
}

/// The most outputs of `Output::Every` (each a state vector in memory).
const MAX_OUTPUTS: f64 = 1e8;

/// Why `options` cannot be used for a model with `ny` states, if they cannot.
pub fn check_options(options: &SimulationOptions, ny: usize) -> Result<(), SimulationError> {
    let invalid = |m: String| Err(SimulationError::Invalid(m));
    if !(options.t_end.is_finite() && options.t_end > 0.0) {
        return invalid(format!(
            "the end time must be positive and finite, not {}",
            shown(options.t_end)
        ));
    }
    if options.max_steps == 0 {
        return invalid("the step limit must be at least 1".into());
    }
    // Below about 1e-14 a relative error cannot be met in double precision; above 0.1 it
    // controls nothing. An absolute error per step above 1 is no control either.
    if !(1e-14..=0.1).contains(&options.rtol) {
        return invalid(format!(
            "rtol {} is outside [1e-14, 0.1]: a relative error per step",
            shown(options.rtol)
        ));
    }
    if !(options.atol > 0.0 && options.atol <= 1.0) {
        return invalid(format!(
            "atol {} is outside (0, 1]: an absolute error per step (give states of a large scale \
             a relative tolerance)",
            shown(options.atol)
        ));
    }
    match &options.output {
        Output::Every(dt) if !(dt.is_finite() && *dt > 0.0) => {
            return invalid(format!(
                "the output spacing must be positive, not {}",
                shown(*dt)
            ));
        }
        // Every output is kept in memory: a spacing far below the end time is a mistake.
        Output::Every(dt) if options.t_end / dt > MAX_OUTPUTS => {
            return invalid(format!(
                "an output every {} up to t = {} is {:.3e} outputs, more than {MAX_OUTPUTS:e}; \
                 give a larger spacing",
                shown(*dt),
                shown(options.t_end),
                options.t_end / dt
            ));
        }
        Output::Times(times) => {
            if let Some(t) = times
                .iter()
                .find(|t| !(t.is_finite() && **t >= 0.0 && **t <= options.t_end))
            {
                return invalid(format!("output time {t} is outside [0, {}]", options.t_end));
            }
            if times.windows(2).any(|w| w[1] <= w[0]) {
                return invalid("the output times must increase".into());
            }
        }
        _ => {}
    }
    for &(i, bound) in &options.stop_when {
        if i >= ny {
            return invalid(format!("state index {i} out of range (the model has {ny})"));
        }
        if !(bound.is_finite() && bound > 0.0) {
            return invalid(format!("a stopping bound must be positive, not {bound}"));
        }
    }
    Ok(())
}

/// Simulates `model` at `parameters` from the state `y0` at t = 0. An error only for bad
/// options or a start where the equations are not finite; a run that fails on the way ends
/// as [`SimulationEnd::Failed`] with the outputs up to the failure.
pub fn simulate(
    model: &dyn Model,
    parameters: &[f64],
    y0: &[f64],
    options: &SimulationOptions,
) -> Result<Trajectory, SimulationError> {
    let ny = model.info().ny();
    if y0.len() != ny {
        return Err(SimulationError::Invalid(format!(
            "the initial state has {} entries, the model {ny}",
            y0.len()
        )));
    }
    check_options(options, ny)?;
    let rhs = Rhs {
        model,
        parameters,
        failure: RefCell::new(None),
        evaluations: std::cell::Cell::new(0),
    };
    // The start itself must be a valid point.
    let mut f0 = vec![0.0; ny];
    model
        .rhs(y0, parameters, &mut f0)
        .map_err(|e| SimulationError::NonFinite {
            time: 0.0,
            state: y0.to_vec(),
            message: e.to_string(),
        })?;
    // A bound already reached at the start stops the run there.
    if let Some(&(state, bound)) = options
        .stop_when
        .iter()
        .find(|&&(i, bound)| y0[i].abs() >= bound)
    {
        return Ok(Trajectory {
            times: vec![0.0],
            states: vec![y0.to_vec()],
            end: SimulationEnd::Stopped {
                state,
                bound,
                time: 0.0,
            },
            steps: 0,
            rejected: 0,
            evaluations: 1,
        });
    }
    // Fixed-size states for the usual sizes; the solver is compiled once per size listed.
    macro_rules! integrate_with {
        ($($n:literal)*) => {
            match ny {
                $($n => integrate::<[f64; $n]>(&rhs, y0, options),)*
                _ => integrate::<Vec<f64>>(&rhs, y0, options),
            }
        };
    }
    Ok(integrate_with!(2 4 6 8 10 12))
}

fn integrate<Y: StateVector>(rhs: &Rhs, y0: &[f64], options: &SimulationOptions) -> Trajectory {
    let stop = RefCell::new(None);
    let samples = RefCell::new(Samples::default());
    let recorder = Recorder {
        output: &options.output,
        t_end: options.t_end,
        bounds: &options.stop_when,
        next: 0,
        samples: &samples,
        stop: &stop,
    };
    let mut method = ExplicitRungeKutta::rkv988e()
        .rtol(options.rtol)
        .atol(options.atol)
        .max_steps(options.max_steps);
    // The crate's guess of a first step ignores stability: with a fast damped mode it takes a
    // step that blows up at once. A step within the mode's stability limit starts the run.
    if let Some(h0) = first_step(rhs, y0, options.t_end) {
        method = method.h0(h0);
    }
    let result = IVP::ode(rhs, 0.0, options.t_end, Y::from_slice(y0))
        .solout(recorder)
        .method(method)
        .solve();
    let failure = rhs.failure.borrow().clone();
    let mut samples = samples.into_inner();
    let (steps, rejected, evaluations) = match &result {
        Ok(solution) => (
            solution.steps.accepted,
            solution.steps.rejected,
            solution.evals.function,
        ),
        Err(_) => (samples.steps, 0, rhs.evaluations.get()),
    };
    // Outputs interpolated past the last good step are not part of the answer.
    let finite = samples
        .states
        .iter()
        .position(|y| y.iter().any(|v| !v.is_finite()));
    if let Some(k) = finite {
        samples.times.truncate(k);
        samples.states.truncate(k);
    }
    // A run that fails between two output times keeps its last good step as its last output,
    // so that the trajectory written goes up to where the solver stopped.
    let failed = result.is_err() || finite.is_some();
    if failed
        && let Some((t, y)) = &samples.last_step
        && *t > samples.times.last().copied().unwrap_or(f64::NEG_INFINITY)
        && y.iter().all(|v| v.is_finite())
    {
        samples.times.push(*t);
        samples.states.push(y.clone());
    }
    let end = match (result, finite) {
        (Ok(_), None) => stop.into_inner().unwrap_or(SimulationEnd::Finished),
        (outcome, _) => {
            let time = samples
                .last_step
                .as_ref()
                .map_or(0.0, |(t, _)| *t)
                .max(samples.times.last().copied().unwrap_or(0.0));
            let reason =
                failure_reason(rhs, y0, &samples, outcome.err().as_ref(), failure, options);
            SimulationEnd::Failed { time, reason }
        }
    };
    Trajectory {
        times: samples.times,
        states: samples.states,
        end,
        steps,
        rejected,
        evaluations,
    }
}

/// A first step within the stability limit of the fastest mode at the start (about 3/|λ| for
/// this method), where that limit is below what the solver would try.
fn first_step(rhs: &Rhs, y0: &[f64], t_end: f64) -> Option<f64> {
    let n = y0.len();
    let mut f = vec![0.0; n];
    let mut jy = nalgebra::DMatrix::zeros(n, n);
    rhs.model
        .jacobians(y0, rhs.parameters, &mut f, &mut jy, None)
        .ok()?;
    let fastest = crate::linear::spectrum(&jy)
        .ok()?
        .eigenvalues
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    let h = 1.0 / fastest;
    (h.is_finite() && h > 0.0 && h < 1e-3 * t_end).then_some(h)
}

/// Why the run failed, in terms of the problem. The fastest mode at the last good state (the
/// start if no step was taken) says whether the explicit method was held back by stiffness —
/// a strongly damped fast mode that forces steps below about 3/|λ| long after it has decayed —
/// or by a fast oscillation it must resolve.
fn failure_reason<Y: StateVector>(
    rhs: &Rhs,
    y0: &[f64],
    samples: &Samples,
    error: Option<&differential_equations::error::Error<f64, Y>>,
    failure: Option<(f64, Vec<f64>, String)>,
    options: &SimulationOptions,
) -> String {
    let (t_last, y_last) = samples
        .last_step
        .clone()
        .unwrap_or_else(|| (0.0, y0.to_vec()));
    let what = match (error.map(solver_failure), &failure) {
        (Some((_, m)), _) => m,
        // The solver's trial state, not the problem, is what could not be evaluated.
        (None, Some((_, _, m))) => format!(
            "the solver's trial states grew until the equations could not be evaluated ({m})"
        ),
        (None, None) => "the solution stopped being finite".into(),
    };
    let n = y_last.len();
    let mut f = vec![0.0; n];
    let mut jy = nalgebra::DMatrix::zeros(n, n);
    let finite_there = rhs
        .model
        .jacobians(&y_last, rhs.parameters, &mut f, &mut jy, None)
        .is_ok();
    let fastest = crate::linear::spectrum(&jy).ok().and_then(|s| {
        s.eigenvalues
            .into_iter()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
    });
    let span = t_last.max(options.t_end);
    let explanation = match fastest {
        _ if !finite_there => format!(
            "; the equations themselves stop being finite near t = {} (a singularity of the \
             model)",
            shown(t_last)
        ),
        Some(lambda) if lambda.norm() * span >= 1e3 && lambda.re <= -0.5 * lambda.norm() => {
            format!(
                "; the problem looks stiff: its fastest mode (λ = {:.3e} 1/s) is strongly damped, yet \
             it holds an explicit method to steps below about {:.1e} s, some {} steps to \
             t = {}; raise --max-steps, shorten --t-end, or remove that mode from the model",
                lambda.re,
                3.0 / lambda.norm(),
                count(lambda.norm() * options.t_end / 3.0),
                shown(options.t_end)
            )
        }
        Some(lambda) if lambda.norm() * span >= 1e3 => format!(
            "; the fastest mode oscillates at {:.3e} rad/s, and the method resolves every one of \
             its periods, some {} steps to t = {}; raise --max-steps or shorten --t-end",
            lambda.im.abs(),
            count(lambda.norm() * options.t_end / 3.0),
            shown(options.t_end)
        ),
        _ => String::new(),
    };
    format!(
        "the explicit method (Verner 9(8)) stopped at t = {} after {} accepted steps: \
         {what}{explanation}",
        shown(t_last),
        samples.steps
    )
}

/// A number of steps for a message, which may be past what a double holds.
fn count(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.1e}")
    } else {
        "more than 1e308".into()
    }
}

/// When and why the solver gave up.
fn solver_failure<Y: StateVector>(
    e: &differential_equations::error::Error<f64, Y>,
) -> (f64, String) {
    use differential_equations::error::Error;
    match e {
        Error::MaxSteps { t, .. } => (*t, "the step limit (--max-steps) was reached".into()),
        Error::StepSize { t, .. } => (
            *t,
            "the step size became too small (a singularity, or a very stiff response)".into(),
        ),
        Error::Stiffness { t, .. } => (*t, "the problem became stiff".into()),
        Error::BadInput { msg } => (
            0.0,
            format!("the solver could not choose a first step ({msg})"),
        ),
        other => (f64::NAN, format!("{other:?}")),
    }
}
