//! Pseudo-arclength continuation of equilibria in one parameter.
//!
//! The unknowns are u = (x, μ). From a point u₀ with unit tangent τ₀ (the null vector of
//! [f_x f_μ]) the predictor is u₀ + Δs τ₀ and the corrector solves f(u) = 0, τ₀·(u − u₀) = Δs
//! by Newton's method with the bordered Jacobian [f_x f_μ; τ₀ᵀ], which stays regular through
//! folds. Every point carries its eigenvalues. Folds, branch points and Hopf points are
//! detected by sign changes of test functions between consecutive points and located by a
//! safeguarded secant iteration on the arclength.

pub mod continuum;
pub mod normal_forms;

use crate::continuation::driver::{self, AtBound, Problem};
use crate::eigen::{self, Spectrum};
use crate::field::VectorField;
use crate::newton::{self, NewtonFailure, NewtonOptions};
use crate::roots;
use crate::stability::{Classification, Stability};
use nalgebra::{Complex, DMatrix, DVector};
use normal_forms::Estimate;
use serde::Serialize;
use std::fmt;

/// Options of a continuation run.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ContinuationOptions {
    /// The first step in arclength; its sign sets the direction in the parameter.
    pub initial_step: f64,
    pub min_step: f64,
    pub max_step: f64,
    /// The run stops when the parameter leaves [min, max].
    pub min: f64,
    pub max: f64,
    /// The run stops after this many points.
    pub max_points: usize,
    pub newton: NewtonOptions,
    /// Detect and locate folds, branch points and Hopf points.
    pub detect_special_points: bool,
}

impl ContinuationOptions {
    /// Why these options cannot be used, if they cannot: every step must be finite and
    /// positive in size (the sign of `initial_step` only sets the direction), the minimum no
    /// larger than the maximum, the bounds ordered and the point limit at least 2.
    pub fn check(&self) -> Result<(), String> {
        let positive = |name: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be a positive, finite number, not {x}"))
            }
        };
        positive("the initial step", self.initial_step.abs())?;
        positive("the minimum step", self.min_step)?;
        positive("the largest step", self.max_step)?;
        if self.min_step > self.max_step {
            return Err(format!(
                "the largest step {:e} is below the minimum step {:e}",
                self.max_step, self.min_step
            ));
        }
        if self.min.is_nan() || self.max.is_nan() || self.min > self.max {
            return Err(format!(
                "the parameter bounds [{}, {}] are not an interval",
                self.min, self.max
            ));
        }
        if self.max_points < 2 {
            return Err(format!(
                "a branch needs at least 2 points, not {}",
                self.max_points
            ));
        }
        Ok(())
    }
}

impl Default for ContinuationOptions {
    fn default() -> ContinuationOptions {
        ContinuationOptions {
            initial_step: 0.01,
            min_step: 1e-8,
            max_step: 0.1,
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
            max_points: 500,
            newton: NewtonOptions::default(),
            detect_special_points: true,
        }
    }
}

/// An equilibrium on a branch.
#[derive(Debug, Clone, Serialize)]
pub struct Point {
    pub state: Vec<f64>,
    /// The continuation parameter.
    pub parameter: f64,
    /// Eigenvalues of ∂f/∂x as (re, im), sorted by decreasing real part.
    pub eigenvalues: Vec<(f64, f64)>,
    /// Number of eigenvalues with positive real part, and on the imaginary axis (to
    /// [`crate::stability::band`]).
    pub unstable: usize,
    pub neutral: usize,
    pub stability: Stability,
    /// How far from the axis the eigenvalues counted on it may be (0 if none is).
    pub resolution: f64,
    /// Whether the point is stable (no eigenvalue on the axis or right of it).
    pub stable: bool,
    /// Arclength from the first point.
    pub arclength: f64,
}

/// Kinds of special points, named as AUTO-07p and MATCONT name them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum SpecialKind {
    /// Limit point (fold, saddle-node).
    LP,
    /// Branch point.
    BP,
    /// Hopf bifurcation.
    HB,
    /// End point of the run.
    EP,
    /// Cusp: a fold whose quadratic coefficient vanishes (on a fold curve).
    CP,
    /// Bogdanov–Takens: a double zero eigenvalue (on fold and Hopf curves).
    BT,
    /// Zero-Hopf (fold-Hopf): a zero eigenvalue and a pair ±iω (on fold and Hopf curves).
    ZH,
    /// Generalized Hopf (Bautin): the first Lyapunov coefficient vanishes (on a Hopf curve).
    GH,
    /// Double Hopf: two pairs ±iω₁, ±iω₂ (on a Hopf curve).
    HH,
    /// Hamiltonian–Hopf (Krein collision): two pairs of imaginary eigenvalues meet and leave
    /// the axis as a quadruple ±a ± iω, where the Hopf test function is identically zero —
    /// the flutter of undamped and circulatory systems.
    KC,
    /// A change in the number of unstable eigenvalues that no other special point explains,
    /// located between two points of the branch.
    SC,
    /// Fold of cycles (limit point of cycles).
    LPC,
    /// Branch point of cycles.
    BPC,
    /// Period doubling (flip): a Floquet multiplier at −1.
    PD,
    /// Neimark–Sacker (torus): a pair of Floquet multipliers e^{±iθ} on the unit circle.
    NS,
}

impl fmt::Display for SpecialKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

/// A located special point.
#[derive(Debug, Clone, Serialize)]
pub struct SpecialPoint {
    pub kind: SpecialKind,
    pub point: Point,
    /// The normal-form coefficient: the fold coefficient a (LP), the cubic coefficient of the
    /// reduced equation at a pitchfork (BP), the first Lyapunov coefficient l₁ (HB).
    pub coefficient: Option<f64>,
    /// An estimate of the coefficient's error (see [`normal_forms`]).
    pub coefficient_error: Option<f64>,
    /// "supercritical" or "subcritical" where that applies, "transcritical" at a branch point
    /// with a quadratic term, "undetermined" where the coefficient is not larger than its error.
    pub criticality: Option<String>,
    /// For SC and KC points: what changed, between which two points of the branch.
    pub note: Option<String>,
    /// The tangent of the branch at the point (state, parameter), for branch switching.
    #[serde(skip)]
    pub tangent: Vec<f64>,
}

/// How a run ended.
#[derive(Debug, Clone, Serialize)]
pub enum Termination {
    /// The parameter reached a bound of [min, max].
    Bound(f64),
    /// `max_points` points were computed.
    PointLimit,
    /// The continuation could not go on: where, why, and what may help.
    Failed {
        parameter: f64,
        state: Vec<f64>,
        reason: String,
        suggestion: String,
    },
}

/// The result of a run.
#[derive(Debug, Clone, Serialize)]
pub struct Branch {
    pub parameter_index: usize,
    pub points: Vec<Point>,
    pub special_points: Vec<SpecialPoint>,
    pub termination: Termination,
}

/// Why a run could not start.
#[derive(Debug, Clone, PartialEq)]
pub enum StartError {
    /// No equilibrium near the given start.
    NoEquilibrium(NewtonFailure),
    /// The parameter index or a vector length is wrong.
    Invalid(String),
    /// No periodic orbit near the given start (an orbit, a Hopf point): why.
    NoCycle(String),
    /// ∂f/∂x is singular at every point from `from` to `to`: the equilibria are not isolated,
    /// and special points cannot be detected. `null_space` spans the directions (in the
    /// state) along which the equilibria continue, at the last point; `states` names them.
    NotIsolated {
        from: f64,
        to: f64,
        null_space: Vec<Vec<f64>>,
        states: Vec<String>,
    },
    /// A branch-point curve was asked for in a parameter that breaks the symmetry behind the
    /// branch point: there, the point is a fold of that parameter. `start` holds the two
    /// parameters' values at the converged start, which may be far from the given one.
    SymmetryBroken {
        parameter: String,
        value: f64,
        start: [f64; 2],
    },
    /// The converged start of a curve is not the kind of point the curve is made of (a
    /// branch point given as a fold, a point off the branch-point system); `start` holds the
    /// two parameters' values there.
    NotSpecial { message: String, start: [f64; 2] },
}

impl fmt::Display for StartError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StartError::NoEquilibrium(e) => {
                write!(f, "no equilibrium near the starting point: {e}")
            }
            StartError::Invalid(m) | StartError::NoCycle(m) => f.write_str(m),
            StartError::NotSpecial { message, .. } => f.write_str(message),
            StartError::NotIsolated {
                from,
                to,
                null_space,
                states,
            } => write!(
                f,
                "the equilibria are not isolated: the Jacobian has a zero eigenvalue at every \
                 point from {} to {}, so branch points cannot be detected; {}",
                crate::text::number(*from),
                crate::text::number(*to),
                crate::continuum::continuum(null_space, states)
            ),
            StartError::SymmetryBroken {
                parameter, value, ..
            } => write!(
                f,
                "`{parameter}` breaks the symmetry that makes this a branch point (at \
                 {parameter} = {value}, ∂f/∂{parameter} is not orthogonal to the left null \
                 vector of the Jacobian): moving {parameter} unfolds the pitchfork into a fold \
                 with a cusp, so no branch-point curve runs in {parameter}; trace the fold curve \
                 instead, from an equilibrium on a folding branch"
            ),
        }
    }
}

impl std::error::Error for StartError {}

/// Continuation of the equilibria of `field` in the parameter `index`, the other parameters
/// held at `parameters`.
pub struct EquilibriumContinuation<'a, F: VectorField + ?Sized> {
    pub field: &'a F,
    pub parameters: Vec<f64>,
    pub index: usize,
}

/// f, [f_x f_μ] and f_x at a point.
type Linearized = (DVector<f64>, DMatrix<f64>, DMatrix<f64>);

/// A converged point with its tangent and test functions.
#[derive(Clone)]
struct Solved {
    u: DVector<f64>,
    tangent: DVector<f64>,
    jx: DMatrix<f64>,
    eigenvalues: Vec<Complex<f64>>,
    classification: Classification,
    /// The scale of each eigenvalue's rounding ([`Spectrum::scales`]).
    scales: Vec<f64>,
    /// LP: the parameter component of the tangent; BP: det of the bordered Jacobian;
    /// HB: Π_{i<j} (λᵢ + λⱼ).
    tests: [f64; 3],
    /// From the first point of the branch.
    arclength: f64,
}

impl<'a, F: VectorField + ?Sized> EquilibriumContinuation<'a, F> {
    fn n(&self) -> usize {
        self.field.dim()
    }

    fn params_at(&self, mu: f64) -> Vec<f64> {
        let mut p = self.parameters.clone();
        p[self.index] = mu;
        p
    }

    /// f(x, μ) and [f_x f_μ] at u = (x, μ).
    fn residual(&self, u: &DVector<f64>) -> Result<Linearized, String> {
        let n = self.n();
        let p = self.params_at(u[n]);
        let mut f = vec![0.0; n];
        let mut jx = DMatrix::zeros(n, n);
        let mut jp = DMatrix::zeros(n, p.len());
        self.field
            .jacobians(&u.as_slice()[..n], &p, &mut f, &mut jx, &mut jp)
            .map_err(|e| e.to_string())?;
        let mut hu = DMatrix::zeros(n, n + 1);
        hu.view_mut((0, 0), (n, n)).copy_from(&jx);
        hu.set_column(n, &jp.column(self.index));
        Ok((DVector::from_vec(f), hu, jx))
    }

    /// The unit tangent (null vector of [f_x f_μ]) oriented along `previous`, and the
    /// determinant of [f_x f_μ; previousᵀ] from the same factorization. That determinant is
    /// (previous·τ) det[f_x f_μ; τᵀ], so it has the sign of the branch-point test function.
    fn tangent(hu: &DMatrix<f64>, previous: &DVector<f64>) -> Option<(DVector<f64>, f64)> {
        let n = hu.nrows();
        let mut a = DMatrix::zeros(n + 1, n + 1);
        a.view_mut((0, 0), (n, n + 1)).copy_from(hu);
        a.set_row(n, &previous.transpose());
        let mut rhs = DVector::zeros(n + 1);
        rhs[n] = 1.0;
        let lu = a.lu();
        let det = lu.determinant();
        // Exactly at a branch point the tangent is not unique: keep the previous one.
        let Some(t) = lu.solve(&rhs).filter(|t| t.iter().all(|x| x.is_finite())) else {
            return Some((previous.normalize(), det));
        };
        let norm = t.norm();
        (norm > 0.0).then(|| {
            let t = t / norm;
            (if t.dot(previous) < 0.0 { -t } else { t }, det)
        })
    }

    /// The point at `u` with its tangent, eigenvalues and test functions; `hu` is [f_x f_μ]
    /// at `u` when the caller has it already.
    fn solved(
        &self,
        u: DVector<f64>,
        previous_tangent: &DVector<f64>,
        hu: Option<DMatrix<f64>>,
    ) -> Result<Solved, String> {
        let n = self.n();
        let hu = match hu {
            Some(hu) => hu,
            None => self.residual(&u)?.1,
        };
        let jx: DMatrix<f64> = hu.columns(0, n).into();
        let (tangent, det_bp) = Self::tangent(&hu, previous_tangent)
            .ok_or("the tangent is undefined (singular bordered Jacobian)")?;
        let spectrum: Spectrum = eigen::eigenvalues(&jx).map_err(|e| e.to_string())?;
        let classification = spectrum.classify();
        let Spectrum {
            eigenvalues,
            scales,
        } = spectrum;
        let mut hopf = Complex::new(1.0, 0.0);
        for i in 0..eigenvalues.len() {
            for j in i + 1..eigenvalues.len() {
                hopf *= eigenvalues[i] + eigenvalues[j];
            }
        }
        Ok(Solved {
            arclength: 0.0,
            tests: [tangent[n], det_bp, hopf.re],
            u,
            tangent,
            jx,
            eigenvalues,
            classification,
            scales,
        })
    }

    /// Newton on f(u) = 0, τ·(u − u₀) = s from the predictor u₀ + s τ.
    fn correct(
        &self,
        from: &DVector<f64>,
        tangent: &DVector<f64>,
        s: f64,
        options: &NewtonOptions,
    ) -> Result<(DVector<f64>, DMatrix<f64>), NewtonFailure> {
        let n = self.n();
        let predictor = from + tangent * s;
        let result = newton::solve(
            |u| {
                let (f, hu, _) = self.residual(u)?;
                let mut g = DVector::zeros(n + 1);
                g.rows_mut(0, n).copy_from(&f);
                g[n] = tangent.dot(&(u - from)) - s;
                let mut j = DMatrix::zeros(n + 1, n + 1);
                j.view_mut((0, 0), (n, n + 1)).copy_from(&hu);
                j.set_row(n, &tangent.transpose());
                Ok((g, j))
            },
            predictor,
            options,
        )?;
        // The first n rows of the corrector's Jacobian are [f_x f_μ] at the solution.
        let hu = result.jacobian.rows(0, n).into();
        Ok((result.solution, hu))
    }

    fn point(&self, s: &Solved, arclength: f64) -> Point {
        let n = self.n();
        let c = s.classification;
        Point {
            state: s.u.as_slice()[..n].to_vec(),
            parameter: s.u[n],
            eigenvalues: sorted(&s.eigenvalues),
            unstable: c.unstable,
            neutral: c.neutral,
            resolution: c.resolution,
            stability: c.stability,
            stable: c.stability == Stability::Stable,
            arclength,
        }
    }

    /// Runs the continuation from near the equilibrium `x0` at the current parameter value;
    /// `observer` sees every point as it is computed.
    pub fn run_with(
        &self,
        x0: &[f64],
        options: &ContinuationOptions,
        observer: &mut dyn FnMut(&Point),
    ) -> Result<Branch, StartError> {
        let n = self.n();
        options.check().map_err(StartError::Invalid)?;
        if x0.len() != n {
            return Err(StartError::Invalid(format!(
                "the start has {} states, the field {n}",
                x0.len()
            )));
        }
        if self.index >= self.parameters.len() {
            return Err(StartError::Invalid(format!(
                "parameter index {} out of range",
                self.index
            )));
        }
        let mu0 = self.parameters[self.index];
        // The first point: Newton in x at fixed μ.
        let start = newton::solve(
            |x| {
                let mut u = x.clone().insert_row(n, mu0);
                u[n] = mu0;
                let (f, _, jx) = self.residual(&u)?;
                Ok((f, jx))
            },
            DVector::from_column_slice(x0),
            &options.newton,
        )
        .map_err(StartError::NoEquilibrium)?;
        let u0 = start.solution.insert_row(n, mu0);
        let mut e_mu = DVector::zeros(n + 1);
        e_mu[n] = options.initial_step.signum();
        let mut current = self.solved(u0, &e_mu, None).map_err(|m| {
            StartError::NoEquilibrium(NewtonFailure::Evaluation {
                iteration: 0,
                message: m,
            })
        })?;
        // Point the first step towards the requested direction of the parameter.
        if current.tangent[n] * options.initial_step < 0.0 {
            current.tangent = -current.tangent.clone();
        }
        self.continue_from(current, options, observer)
    }

    /// Pseudo-arclength steps from a solved point with its oriented tangent, by the shared
    /// driver.
    fn continue_from(
        &self,
        current: Solved,
        options: &ContinuationOptions,
        observer: &mut dyn FnMut(&Point),
    ) -> Result<Branch, StartError> {
        let n = self.n();
        let mut stepper = Stepper {
            continuation: self,
            options,
            branch: Branch {
                parameter_index: self.index,
                points: Vec::new(),
                special_points: Vec::new(),
                termination: Termination::PointLimit,
            },
            observer,
            last: None,
            bound: None,
        };
        let steps = driver::Steps {
            initial: options.initial_step,
            min: options.min_step,
            max: options.max_step,
            max_points: options.max_points,
        };
        let end = driver::run(&mut stepper, current, &steps);
        let current = stepper.last.take().expect("the first point is reported");
        let bound = stepper.bound;
        let mut branch = stepper.branch;
        match end {
            driver::End::Bound => {
                let bound = bound.expect("a bound reached is recorded");
                let point = branch.points.last().expect("reported").clone();
                branch.special_points.push(SpecialPoint {
                    kind: SpecialKind::EP,
                    point,
                    coefficient: None,
                    coefficient_error: None,
                    criticality: None,
                    note: None,
                    tangent: current.tangent.as_slice().to_vec(),
                });
                branch.termination = Termination::Bound(bound);
            }
            driver::End::PointLimit => branch.termination = Termination::PointLimit,
            driver::End::Stalled(reason) => {
                branch.termination = Termination::Failed {
                    parameter: current.u[n],
                    state: current.u.as_slice()[..n].to_vec(),
                    reason,
                    suggestion: "give a longer largest step".into(),
                };
            }
            driver::End::StepTooSmall(reason)
            | driver::End::Invalid(reason)
            | driver::End::Stopped(reason) => {
                branch.termination = Termination::Failed {
                    parameter: current.u[n],
                    state: current.u.as_slice()[..n].to_vec(),
                    reason,
                    suggestion: "lower the minimum step, or start closer to the branch; a \
                                 singular point of the field may be here"
                        .into(),
                };
            }
        }
        branch
            .special_points
            .sort_by(|a, b| a.point.arclength.total_cmp(&b.point.arclength));
        // A zero eigenvalue at every point: the branch is one of a continuum of equilibria,
        // the branch-point test is zero throughout, and a branch point would pass unseen.
        let singular = |p: &Point| {
            let scale = p
                .eigenvalues
                .iter()
                .fold(1.0f64, |m, &(re, im)| m.max(re.hypot(im)));
            p.eigenvalues
                .iter()
                .any(|&(re, im)| re.hypot(im) <= 1e-10 * scale)
        };
        if options.detect_special_points
            && branch.points.len() >= 3
            && branch.points.iter().all(singular)
        {
            let (first, last) = (&branch.points[0], &branch.points[branch.points.len() - 1]);
            return Err(StartError::NotIsolated {
                from: first.parameter,
                to: last.parameter,
                null_space: crate::continuum::null_space(&current.jx),
                states: self.field.state_names(),
            });
        }
        Ok(branch)
    }

    /// Checks that the special points located between `a` and `b` (those from index `found`
    /// on) account for the change in the number of unstable eigenvalues: a fold or branch
    /// point moves one eigenvalue across the axis, a Hopf point two. A change they leave
    /// unexplained is located and reported: as a Krein collision (KC) where two pairs of
    /// imaginary eigenvalues leave the axis together, otherwise as SC.
    fn account(&self, a: &Solved, b: &Solved, found: usize, branch: &mut Branch, arclength: f64) {
        let change = a
            .classification
            .unstable
            .abs_diff(b.classification.unstable);
        if change == 0 {
            return;
        }
        let explained: usize = branch.special_points[found..]
            .iter()
            .map(|s| match s.kind {
                // SC here is a singularity found by `detect`, where a determinant changed sign.
                SpecialKind::LP | SpecialKind::BP | SpecialKind::SC => 1,
                SpecialKind::HB => 2,
                _ => 0,
            })
            .sum();
        if explained >= change && (explained - change).is_multiple_of(2) {
            return;
        }
        // Bisect on the arclength for where the count leaves its value at `a`.
        let s_b = a.tangent.dot(&(&b.u - &a.u));
        let tight = NewtonOptions {
            tolerance: 1e-14,
            max_iterations: 20,
        };
        let solve = |s: f64| {
            let (u, hu) = self.correct(&a.u, &a.tangent, s, &tight).ok()?;
            self.solved(u, &a.tangent, Some(hu)).ok()
        };
        let (mut lo, mut hi) = ((0.0, a.clone()), (s_b, b.clone()));
        for _ in 0..48 {
            let mid = 0.5 * (lo.0 + hi.0);
            let Some(point) = solve(mid) else { break };
            if point.classification.unstable == a.classification.unstable {
                lo = (mid, point);
            } else {
                hi = (mid, point);
            }
            if (hi.0 - lo.0).abs() <= 1e-12 * (1.0 + s_b.abs()) {
                break;
            }
        }
        let (before, after) = (&lo.1, &hi.1);
        // The side with the unstable quadruple is the one after a collision, whichever way
        // the branch runs through it.
        let krein = if after.classification.unstable > before.classification.unstable {
            is_krein_collision(before, after)
        } else {
            is_krein_collision(after, before)
        };
        let kind = if krein {
            SpecialKind::KC
        } else {
            SpecialKind::SC
        };
        let describe = |p: &Solved| {
            format!(
                "{} unstable at parameter {} (largest Re λ {:.3e})",
                p.classification.unstable,
                p.u[self.n()],
                p.eigenvalues
                    .iter()
                    .map(|z| z.re)
                    .fold(f64::NEG_INFINITY, f64::max)
            )
        };
        let note = if krein {
            format!(
                "two pairs of imaginary eigenvalues collide and leave the axis (flutter): {} \
                 before, {} after",
                describe(before),
                describe(after)
            )
        } else {
            format!(
                "the number of unstable eigenvalues changes from {} to {} between parameter {} \
                 and {}, and no fold, branch or Hopf point found there explains it ({} before, \
                 {} after); several crossings within one step look like this: a smaller largest \
                 step may separate them",
                a.classification.unstable,
                b.classification.unstable,
                crate::text::number(a.u[self.n()]),
                crate::text::number(b.u[self.n()]),
                describe(before),
                describe(after)
            )
        };
        let point = self.point(after, arclength + (&after.u - &a.u).norm());
        branch.special_points.push(SpecialPoint {
            kind,
            point,
            coefficient: None,
            coefficient_error: None,
            criticality: None,
            note: Some(note),
            tangent: after.tangent.as_slice().to_vec(),
        });
    }

    /// Follows the branch that crosses the current one at the branch point `bp` (found by a
    /// run of this continuation). The new branch starts along the null direction of [f_x f_μ]
    /// orthogonal to the old tangent, with the sign of `options.initial_step` applied to the
    /// direction whose largest state component is positive.
    pub fn switch_branch(
        &self,
        bp: &SpecialPoint,
        options: &ContinuationOptions,
        observer: &mut dyn FnMut(&Point),
    ) -> Result<Branch, StartError> {
        let n = self.n();
        options.check().map_err(StartError::Invalid)?;
        if bp.kind != SpecialKind::BP {
            return Err(StartError::Invalid(format!(
                "branch switching needs a branch point, not {}",
                bp.kind
            )));
        }
        let mut u_bp =
            DVector::from_column_slice(&bp.point.state).insert_row(n, bp.point.parameter);
        u_bp[n] = bp.point.parameter;
        let old_tangent = DVector::from_column_slice(&bp.tangent);
        let (_, hu, _) = self.residual(&u_bp).map_err(|m| {
            StartError::NoEquilibrium(NewtonFailure::Evaluation {
                iteration: 0,
                message: m,
            })
        })?;
        // The null space of the n × (n+1) matrix is two-dimensional at a branch point: take the
        // right singular vectors of the two smallest singular values of Hu padded to square.
        let mut square = DMatrix::zeros(n + 1, n + 1);
        square.view_mut((0, 0), (n, n + 1)).copy_from(&hu);
        let svd = eigen::svd(square).map_err(|e| StartError::Invalid(e.0))?;
        let v_t = svd
            .v_t
            .ok_or_else(|| StartError::Invalid("no SVD at the branch point".into()))?;
        let mut order: Vec<usize> = (0..n + 1).collect();
        order.sort_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]));
        let mut direction = DVector::zeros(n + 1);
        for &k in &order[..2] {
            let v: DVector<f64> = v_t.row(k).transpose();
            let candidate = &v - &old_tangent * old_tangent.dot(&v);
            if candidate.norm() > direction.norm() {
                direction = candidate;
            }
        }
        let norm = direction.norm();
        if norm < 1e-6 {
            return Err(StartError::Invalid(
                "no second branch direction at this branch point".into(),
            ));
        }
        direction /= norm;
        let largest = direction.rows(0, n).amax();
        let lead = (0..n)
            .find(|&i| direction[i].abs() >= 0.999 * largest)
            .unwrap_or(0);
        if direction[lead] * options.initial_step < 0.0 {
            direction = -direction;
        }
        let h = options.initial_step.abs().max(options.min_step);
        let (u, hu) = self
            .correct(&u_bp, &direction, h, &options.newton)
            .map_err(StartError::NoEquilibrium)?;
        let mut first = self.solved(u, &direction, Some(hu)).map_err(|m| {
            StartError::NoEquilibrium(NewtonFailure::Evaluation {
                iteration: 0,
                message: m,
            })
        })?;
        if first.tangent.dot(&direction) < 0.0 {
            first.tangent = -first.tangent.clone();
        }
        self.continue_from(first, options, observer)
    }

    /// Runs the continuation without an observer.
    pub fn run(&self, x0: &[f64], options: &ContinuationOptions) -> Result<Branch, StartError> {
        self.run_with(x0, options, &mut |_| {})
    }

    /// The point of the branch where the parameter equals `bound`, between `from` and the next.
    fn end_at(&self, from: &Solved, bound: f64, options: &ContinuationOptions) -> Option<Solved> {
        let n = self.n();
        let mut e = DVector::zeros(n + 1);
        e[n] = 1.0;
        // Constraint μ = bound: the same corrector with the parameter direction as "tangent".
        let (u, hu) = self
            .correct(&from.u, &e, bound - from.u[n], &options.newton)
            .ok()?;
        self.solved(u, &from.tangent, Some(hu)).ok()
    }

    /// Finds sign changes of the test functions between two consecutive points and locates them.
    fn detect(&self, a: &Solved, b: &Solved, branch: &mut Branch, arclength: f64) {
        for (k, kind) in [SpecialKind::LP, SpecialKind::BP, SpecialKind::HB]
            .into_iter()
            .enumerate()
        {
            let (ta, tb) = (a.tests[k], b.tests[k]);
            // A test function exactly zero at b (a step or a bound landing on the point, as on
            // a trivial branch with round steps) is a zero at b; one exactly zero at a was
            // reported with the previous interval (or a is the start).
            let at_b = tb == 0.0 && ta != 0.0 && ta.is_finite();
            if !(ta * tb < 0.0 || at_b) {
                continue;
            }
            // A zero that cannot be located is reported at the nearer of the two points, said
            // so, rather than dropped.
            let (located, unlocated) = if at_b {
                (b.clone(), false)
            } else {
                match self.locate(a, b, k) {
                    Some(located) => (located, false),
                    None if ta.abs() <= tb.abs() => (a.clone(), true),
                    None => (b.clone(), true),
                }
            };
            // A determinant that changes sign by growing without bound (a Jacobian unbounded
            // there: a mass matrix that becomes singular, say) has no zero eigenvalue: no fold
            // or branch point, and said so where it happens.
            let pole = kind != SpecialKind::HB
                && !unlocated
                && !at_b
                && located.tests[k].abs() > ta.abs().max(tb.abs());
            if pole {
                let point = self.point(&located, arclength + (&located.u - &a.u).norm());
                branch.special_points.push(SpecialPoint {
                    kind: SpecialKind::SC,
                    coefficient: None,
                    coefficient_error: None,
                    criticality: None,
                    note: Some(format!(
                        "the determinant of the Jacobian changes sign here by growing without \
                         bound, not through zero (largest |λ| {:.3e}): the field is singular \
                         here (a mass matrix that becomes singular, say), and this is no {}",
                        located
                            .eigenvalues
                            .iter()
                            .map(|z| z.norm())
                            .fold(0.0, f64::max),
                        if kind == SpecialKind::LP {
                            "fold"
                        } else {
                            "branch point"
                        }
                    )),
                    tangent: located.tangent.as_slice().to_vec(),
                    point,
                });
                continue;
            }
            if kind == SpecialKind::HB && !is_hopf(&located.eigenvalues) {
                continue; // a neutral saddle: real eigenvalues ±κ, not a bifurcation
            }
            if kind == SpecialKind::HB && !crosses_axis(a, b, &located, at_b) {
                continue; // pairs on the axis all along (an undamped system): rounding noise
            }
            if kind == SpecialKind::HB && double_pair(&located) {
                continue; // two pairs meeting on the axis: a Krein collision, reported as KC
            }
            let point = self.point(&located, arclength + (&located.u - &a.u).norm());
            let parameters = self.params_at(point.parameter);
            let (x, jx) = (&point.state, &located.jx);
            // A coefficient that cannot be computed says why (a zero eigenvalue that is not
            // simple, at the branch point of an undamped system, say).
            let mut missing = None;
            let mut keep = |r: Result<(Estimate, Option<String>), crate::FieldError>| match r {
                Ok((e, c)) => (Some(e), c),
                Err(e) => {
                    missing = Some(format!("no normal-form coefficient: {e}"));
                    (None, None)
                }
            };
            let (estimate, criticality): (Option<Estimate>, Option<String>) = match kind {
                SpecialKind::LP => {
                    keep(normal_forms::fold(self.field, x, &parameters, jx).map(|a| (a, None)))
                }
                SpecialKind::BP => keep(
                    normal_forms::pitchfork(self.field, x, &parameters, jx)
                        .map(|(c, kind)| (c, Some(kind))),
                ),
                SpecialKind::HB => match hopf_frequency(&located.eigenvalues) {
                    Some(omega) => keep(
                        normal_forms::hopf(self.field, x, &parameters, jx, omega).map(|l1| {
                            let name = l1.sign_name("supercritical", "subcritical").to_string();
                            (l1, Some(name))
                        }),
                    ),
                    None => (None, None),
                },
                _ => (None, None),
            };
            branch.special_points.push(SpecialPoint {
                kind,
                point,
                coefficient: estimate.map(|e| e.value),
                coefficient_error: estimate.map(|e| e.error),
                criticality,
                note: unlocated
                    .then(|| {
                        format!(
                            "not located: the corrector did not converge between parameter {} \
                             and {}; this is the nearer of the two points",
                            crate::text::number(a.u[self.n()]),
                            crate::text::number(b.u[self.n()])
                        )
                    })
                    .into_iter()
                    .chain(missing)
                    .reduce(|a, b| format!("{a}; {b}")),
                tangent: located.tangent.as_slice().to_vec(),
            });
        }
    }

    /// The zero of test function `k` between `a` and `b`, located on the arclength from `a`.
    fn locate(&self, a: &Solved, b: &Solved, k: usize) -> Option<Solved> {
        let s_b = a.tangent.dot(&(&b.u - &a.u));
        let tolerance = 1e-14 * (1.0 + b.u.amax());
        // Tight first; where rounding keeps the corrector from 1e-14, the tolerance of the
        // branch's own points.
        [1e-14, 1e-12].into_iter().find_map(|newton_tolerance| {
            let options = NewtonOptions {
                tolerance: newton_tolerance,
                max_iterations: 20,
            };
            roots::illinois((0.0, a.tests[k]), (s_b, b.tests[k]), tolerance, |s| {
                let (u, hu) = self.correct(&a.u, &a.tangent, s, &options).ok()?;
                let solved = self.solved(u, &a.tangent, Some(hu)).ok()?;
                Some((solved.tests[k], solved))
            })
        })
    }
}

/// The problem the driver continues: steps of one equilibrium continuation, the branch they
/// make, and its observer.
struct Stepper<'c, 'a, F: VectorField + ?Sized> {
    continuation: &'c EquilibriumContinuation<'a, F>,
    options: &'c ContinuationOptions,
    branch: Branch,
    observer: &'c mut dyn FnMut(&Point),
    /// The last point reported, and the bound it is on.
    last: Option<Solved>,
    bound: Option<f64>,
}

impl<F: VectorField + ?Sized> Problem for Stepper<'_, '_, F> {
    type Solved = Solved;

    fn position(&self, s: &Solved) -> DVector<f64> {
        s.u.clone()
    }

    fn tangent(&self, s: &Solved) -> DVector<f64> {
        s.tangent.clone()
    }

    fn step(&mut self, from: &Solved, ds: f64) -> Result<Solved, String> {
        let c = self.continuation;
        let (u, hu) = c
            .correct(&from.u, &from.tangent, ds, &self.options.newton)
            .map_err(|e| e.to_string())?;
        let mut next = c.solved(u, &from.tangent, Some(hu))?;
        next.arclength = from.arclength + (&next.u - &from.u).norm();
        Ok(next)
    }

    fn outside(&self, s: &Solved) -> bool {
        let mu = s.u[self.continuation.n()];
        mu >= self.options.max || mu <= self.options.min
    }

    fn at_bound(&mut self, from: &Solved, next: &Solved) -> AtBound<Solved> {
        let bound = if next.u[self.continuation.n()] >= self.options.max {
            self.options.max
        } else {
            self.options.min
        };
        match self.continuation.end_at(from, bound, self.options) {
            Some(mut end) => {
                end.arclength = from.arclength + (&end.u - &from.u).norm();
                self.bound = Some(bound);
                AtBound::Point(end)
            }
            None => AtBound::Failed(format!(
                "the point at the bound {bound} of the parameter did not converge"
            )),
        }
    }

    fn accepted(&mut self, from: &Solved, to: &mut Solved) -> Option<String> {
        if self.options.detect_special_points {
            let found = self.branch.special_points.len();
            let c = self.continuation;
            c.detect(from, to, &mut self.branch, from.arclength);
            c.account(from, to, found, &mut self.branch, from.arclength);
        }
        None
    }

    fn report(&mut self, s: &Solved) {
        let point = self.continuation.point(s, s.arclength);
        (self.observer)(&point);
        self.branch.points.push(point);
        self.last = Some(s.clone());
    }
}

/// Eigenvalues as (re, im), by decreasing real part (then imaginary part).
pub(crate) fn sorted(eigenvalues: &[Complex<f64>]) -> Vec<(f64, f64)> {
    let mut sorted: Vec<(f64, f64)> = eigenvalues.iter().map(|l| (l.re, l.im)).collect();
    sorted.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.total_cmp(&a.1)));
    sorted
}

/// The frequency ω > 0 of the pair nearest the imaginary axis.
pub(crate) fn hopf_frequency(eigenvalues: &[Complex<f64>]) -> Option<f64> {
    eigenvalues
        .iter()
        .filter(|l| l.im > 0.0)
        .min_by(|a, b| a.re.abs().total_cmp(&b.re.abs()))
        .map(|l| l.im)
}

/// Whether the change from `before` to `after` is two pairs of imaginary eigenvalues leaving
/// the axis together: the eigenvalues that become unstable are complex, and before there were
/// at least two pairs on the axis, the nearest two of them close to each other.
fn is_krein_collision(before: &Solved, after: &Solved) -> bool {
    let on_axis = |z: &Complex<f64>, scale: &f64| z.re.abs() <= crate::stability::band(*z, *scale);
    let leaving: Vec<&Complex<f64>> = after
        .eigenvalues
        .iter()
        .zip(&after.scales)
        .filter(|(z, scale)| z.re > 0.0 && !on_axis(z, scale))
        .map(|(z, _)| z)
        .collect();
    if leaving.is_empty() || leaving.iter().any(|z| z.im.abs() <= 1e-8 * z.norm()) {
        return false;
    }
    // Near the collision the pair is nearly defective: its real parts are off by √ε.
    let mut pairs: Vec<f64> = before
        .eigenvalues
        .iter()
        .zip(&before.scales)
        .filter(|(z, scale)| z.im > 0.0 && (on_axis(z, scale) || z.re.abs() <= 1e-7 * z.norm()))
        .map(|(z, _)| z.im)
        .collect();
    pairs.sort_by(f64::total_cmp);
    let frequency = leaving[0].im.abs();
    pairs.windows(2).any(|w| {
        let gap = w[1] - w[0];
        gap <= 1e-3 * (1.0 + frequency)
            && (0.5 * (w[0] + w[1]) - frequency).abs() <= 1e-2 * (1.0 + frequency)
    })
}

/// Whether the pair nearest the imaginary axis is double: another eigenvalue within 1e-6 of
/// it (two pairs colliding), which no Hopf point has.
fn double_pair(located: &Solved) -> bool {
    let Some(omega) = hopf_frequency(&located.eigenvalues) else {
        return false;
    };
    let target = Complex::new(0.0, omega);
    located
        .eigenvalues
        .iter()
        .filter(|z| (**z - target).norm() <= 1e-6 * (1.0 + omega))
        .count()
        >= 2
}

/// Whether the pair at the Hopf point `located` (between `a` and `b`) crosses the imaginary
/// axis: its real part goes from one side to the other beyond the neutral band (or, when the
/// point is `b` itself, from off the axis onto it). On an undamped system the pairs stay on
/// the axis and the Hopf test function changes sign through rounding alone.
fn crosses_axis(a: &Solved, b: &Solved, located: &Solved, at_b: bool) -> bool {
    let Some(omega) = hopf_frequency(&located.eigenvalues) else {
        return false;
    };
    // The real part of the pair nearest ω, and whether it is off the axis and alone: a pair
    // α + iβ with its mirror −α + iβ beside it is half of the quadruple ±α ± iβ that two
    // pairs form once they have collided on the axis (a Krein collision, not a Hopf point).
    let pair_near = |s: &Solved| {
        s.eigenvalues
            .iter()
            .zip(&s.scales)
            .filter(|(z, _)| z.im > 0.0)
            .min_by(|(x, _), (y, _)| (x.im - omega).abs().total_cmp(&(y.im - omega).abs()))
            .map_or((0.0, false), |(z, scale)| {
                let mirrored = s.eigenvalues.iter().any(|w| {
                    w.re * z.re < 0.0
                        && (w.re + z.re).abs() <= 1e-6 * z.norm()
                        && (w.im - z.im).abs() <= 1e-6 * z.norm()
                });
                (
                    z.re,
                    z.re.abs() > crate::stability::band(*z, *scale) && !mirrored,
                )
            })
    };
    let ((ra, a_off), (rb, b_off)) = (pair_near(a), pair_near(b));
    if at_b {
        a_off
    } else {
        a_off && b_off && ra * rb < 0.0
    }
}

/// Whether the eigenvalues contain a purely imaginary pair ±iω, ω > 0 (to rounding).
fn is_hopf(eigenvalues: &[Complex<f64>]) -> bool {
    let scale = 1.0 + eigenvalues.iter().fold(0.0f64, |m, l| m.max(l.norm()));
    eigenvalues
        .iter()
        .any(|l| l.im > 1e-8 * scale && l.re.abs() < 1e-6 * scale)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::FieldError;

    /// ẋ = μ x + s x³ (s = −1 supercritical, +1 subcritical) and the fold ẋ = μ − x².
    struct Scalar {
        kind: u8,
    }

    impl VectorField for Scalar {
        fn dim(&self) -> usize {
            1
        }
        fn parameter_names(&self) -> Vec<String> {
            vec!["mu".into()]
        }
        fn eval(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
            out[0] = match self.kind {
                0 => p[0] - x[0] * x[0],
                1 => p[0] * x[0] - x[0].powi(3),
                _ => p[0] * x[0] + x[0].powi(3),
            };
            Ok(())
        }
        fn jacobian(
            &self,
            x: &[f64],
            p: &[f64],
            out: &mut [f64],
            jx: &mut DMatrix<f64>,
        ) -> Result<(), FieldError> {
            self.eval(x, p, out)?;
            jx[(0, 0)] = match self.kind {
                0 => -2.0 * x[0],
                1 => p[0] - 3.0 * x[0] * x[0],
                _ => p[0] + 3.0 * x[0] * x[0],
            };
            Ok(())
        }
        fn parameter_jacobian(
            &self,
            x: &[f64],
            _p: &[f64],
            jp: &mut DMatrix<f64>,
        ) -> Result<(), FieldError> {
            jp[(0, 0)] = if self.kind == 0 { 1.0 } else { x[0] };
            Ok(())
        }
    }

    fn options(min: f64, max: f64) -> ContinuationOptions {
        ContinuationOptions {
            min,
            max,
            initial_step: 0.01,
            max_step: 0.05,
            ..Default::default()
        }
    }

    #[test]
    fn fold_of_the_saddle_node_normal_form() {
        let c = EquilibriumContinuation {
            field: &Scalar { kind: 0 },
            parameters: vec![1.0],
            index: 0,
        };
        let branch = c
            .run(
                &[1.0],
                &ContinuationOptions {
                    initial_step: -0.01,
                    ..options(-1.0, 2.0)
                },
            )
            .unwrap();
        let folds: Vec<_> = branch
            .special_points
            .iter()
            .filter(|s| s.kind == SpecialKind::LP)
            .collect();
        assert_eq!(folds.len(), 1, "{:?}", branch.special_points);
        assert!(
            folds[0].point.parameter.abs() < 1e-10,
            "{}",
            folds[0].point.parameter
        );
        assert!((folds[0].coefficient.unwrap() + 1.0).abs() < 1e-6);
        // The branch turns: it ends on the lower half x = −√μ.
        let last = branch.points.last().unwrap();
        assert!(last.state[0] < 0.0);
        assert!(matches!(branch.termination, Termination::Bound(b) if b == 2.0));
    }

    #[test]
    fn pitchforks_are_located_and_classified() {
        for (kind, expected) in [(1, "supercritical"), (2, "subcritical")] {
            let c = EquilibriumContinuation {
                field: &Scalar { kind },
                parameters: vec![-0.5],
                index: 0,
            };
            let branch = c.run(&[0.0], &options(-1.0, 1.0)).unwrap();
            let bps: Vec<_> = branch
                .special_points
                .iter()
                .filter(|s| s.kind == SpecialKind::BP)
                .collect();
            assert_eq!(bps.len(), 1);
            assert!(
                bps[0].point.parameter.abs() < 1e-12,
                "{}",
                bps[0].point.parameter
            );
            assert_eq!(bps[0].criticality.as_deref(), Some(expected));
            let c3 = bps[0].coefficient.unwrap();
            assert!((c3.abs() - 1.0).abs() < 1e-4, "{c3}");
            assert!(branch.points.first().unwrap().stable);
            assert!(!branch.points.last().unwrap().stable);
        }
    }
}
