//! The runtime face of a generated model: its description ([`ModelInfo`]), its equations as
//! function pointers ([`GeneratedModel`]), and the object-safe [`Model`] trait through which
//! the rest of the workspace uses any model without knowing its size.

use crate::error::{EvalError, ParameterError};
use crate::higher::HigherDerivatives;
use crate::lu::Lu;
use lagrange_derive::model_tapes::ModelTapes;
use nalgebra::DMatrix;

/// A generalized coordinate as declared in the spec.
#[derive(Debug, Clone, Copy)]
pub struct CoordinateInfo {
    pub name: &'static str,
    pub doc: &'static str,
    pub unit: &'static str,
    /// Cyclic: the equations do not depend on its position, which the state omits.
    pub ignorable: bool,
}

/// A parameter with its default and allowed interval.
#[derive(Debug, Clone, Copy)]
pub struct ParameterInfo {
    pub name: &'static str,
    pub doc: &'static str,
    pub unit: &'static str,
    pub default: f64,
    pub min: f64,
    pub min_inclusive: bool,
    pub max: f64,
    pub max_inclusive: bool,
    /// A force-like parameter (the spec's `input = true`): an input u of the linearized
    /// model, the columns of B.
    pub input: bool,
}

impl ParameterInfo {
    /// Whether a value is allowed (finite and inside the interval).
    pub fn allows(&self, x: f64) -> bool {
        let above = if self.min_inclusive {
            x >= self.min
        } else {
            x > self.min
        };
        let below = if self.max_inclusive {
            x <= self.max
        } else {
            x < self.max
        };
        x.is_finite() && above && below
    }

    /// The interval in the usual notation, `[0, 1)`.
    pub fn range(&self) -> String {
        let bound = |x: f64| {
            if x.is_infinite() {
                if x > 0.0 {
                    "inf".to_string()
                } else {
                    "-inf".to_string()
                }
            } else {
                format!("{x}")
            }
        };
        format!(
            "{}{}, {}{}",
            if self.min_inclusive { '[' } else { '(' },
            bound(self.min),
            bound(self.max),
            if self.max_inclusive { ']' } else { ')' }
        )
    }
}

/// A quantity computed from the parameters (such as a trim force).
#[derive(Debug, Clone, Copy)]
pub struct DerivedInfo {
    pub name: &'static str,
    pub doc: &'static str,
    pub unit: &'static str,
    /// The defining expression as written in the spec.
    pub expression: &'static str,
}

/// Everything known about a model besides its equations.
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// Name in the registry: the spec's name for its default variant, `spec.variant` otherwise.
    pub name: &'static str,
    pub spec: &'static str,
    pub spec_file: &'static str,
    /// The parameter set (`dimensional`, `nondimensional`, ...).
    pub variant: &'static str,
    /// The model of the spec's own parameters, from which `Model::from_base` converts.
    pub base: &'static str,
    pub doc: &'static str,
    pub coordinates: &'static [CoordinateInfo],
    pub parameters: &'static [ParameterInfo],
    pub derived: &'static [DerivedInfo],
    /// Names of the first-order state: positions of non-ignorable coordinates, all velocities.
    pub state_names: &'static [&'static str],
    /// The derived equations, readable.
    pub equations: &'static str,
    /// The same as a LaTeX `align` environment.
    pub equations_latex: &'static str,
    /// The same as JSON: every entry of M and F as text and as LaTeX.
    pub equations_json: &'static str,
    /// The generated Rust source of the equations.
    pub source: &'static str,
    /// The text of the spec the model comes from.
    pub spec_text: &'static str,
}

impl ModelInfo {
    /// Number of coordinates.
    pub fn nq(&self) -> usize {
        self.coordinates.len()
    }

    /// Number of parameters.
    pub fn np(&self) -> usize {
        self.parameters.len()
    }

    /// Dimension of the first-order state.
    pub fn ny(&self) -> usize {
        self.state_names.len()
    }

    /// The parameter names, in order.
    pub fn parameter_names(&self) -> Vec<&'static str> {
        self.parameters.iter().map(|p| p.name).collect()
    }

    /// The default parameter vector.
    pub fn defaults(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.default).collect()
    }

    /// The index of a parameter, or an error naming the closest parameters.
    pub fn parameter_index(&self, name: &str) -> Result<usize, ParameterError> {
        self.parameters
            .iter()
            .position(|p| p.name == name)
            .ok_or_else(|| ParameterError::Unknown {
                model: self.name.to_string(),
                name: name.to_string(),
                suggestions: crate::closest_names(name, &self.parameter_names()),
                known: self
                    .parameter_names()
                    .iter()
                    .map(|s| s.to_string())
                    .collect(),
            })
    }

    /// The index of a state variable, or an error naming the closest state names.
    pub fn state_index(&self, name: &str) -> Result<usize, ParameterError> {
        self.state_names
            .iter()
            .position(|s| *s == name)
            .ok_or_else(|| ParameterError::UnknownState {
                model: self.name.to_string(),
                name: name.to_string(),
                suggestions: crate::closest_names(name, self.state_names),
                known: self.state_names.iter().map(|s| s.to_string()).collect(),
            })
    }

    /// Checks that every parameter value is finite and inside its range.
    pub fn check_parameters(&self, p: &[f64]) -> Result<(), ParameterError> {
        if p.len() != self.np() {
            return Err(ParameterError::Count {
                model: self.name.to_string(),
                expected: self.np(),
                found: p.len(),
            });
        }
        for (info, &value) in self.parameters.iter().zip(p) {
            if !info.allows(value) {
                return Err(ParameterError::OutOfRange {
                    name: info.name.to_string(),
                    value,
                    range: info.range(),
                });
            }
        }
        Ok(())
    }

    /// For each coordinate, the index of its position in the state (None if ignorable) and
    /// the index of its velocity.
    /// Positions and velocities of all coordinates from a first-order state (ignorable
    /// positions, which the state does not hold, are zero).
    pub fn split_state(&self, y: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let nq = self.coordinates.len();
        let (mut q, mut v) = (vec![0.0; nq], vec![0.0; nq]);
        for (i, (position, velocity)) in self.state_layout().into_iter().enumerate() {
            if let Some(k) = position {
                q[i] = y[k];
            }
            v[i] = y[velocity];
        }
        (q, v)
    }

    pub fn state_layout(&self) -> Vec<(Option<usize>, usize)> {
        state_layout(self.coordinates.iter().map(|c| c.ignorable))
    }
}

/// Per coordinate, given whether each is ignorable: its position's index in the first-order
/// state (none if it is ignorable) and its velocity's.
pub(crate) fn state_layout(
    ignorable: impl IntoIterator<Item = bool>,
) -> Vec<(Option<usize>, usize)> {
    let mut next = 0;
    ignorable
        .into_iter()
        .map(|ignorable| {
            let position = (!ignorable).then_some(next);
            next += usize::from(!ignorable);
            let velocity = next;
            next += 1;
            (position, velocity)
        })
        .collect()
}

/// Energies at a configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energies {
    /// Kinetic energy T (NaN if the spec gives only L).
    pub kinetic: f64,
    /// Potential energy V (NaN if the spec gives only L).
    pub potential: f64,
    /// The Jacobi integral Σ q̇ ∂L/∂q̇ − L, equal to T + V for natural systems.
    pub total: f64,
}

/// The equations of a generated model with NQ coordinates, NP parameters and ND derived
/// parameters, as produced by `lagrange-derive`.
#[allow(clippy::type_complexity)]
pub struct GeneratedModel<const NQ: usize, const NP: usize, const ND: usize> {
    pub info: ModelInfo,
    /// M(q) and F(q, q̇) with M q̈ = F.
    pub mass_forcing: fn(&[f64; NQ], &[f64; NQ], &[f64; NP], &mut [[f64; NQ]; NQ], &mut [f64; NQ]),
    /// q̈ = M⁻¹F in one pass through the structured factorization; false if it needs pivoting.
    pub accelerations: fn(&[f64; NQ], &[f64; NQ], &[f64; NP], &mut [f64; NQ]) -> bool,
    /// Unpivoted LU factors of M that exploit its structure; false if a pivot is too small.
    pub factor_mass: fn(&[[f64; NQ]; NQ], &mut [[f64; NQ]; NQ], &mut [f64; NQ]) -> bool,
    /// Solves M x = b in place with the factors of `factor_mass`.
    pub solve_mass: fn(&[[f64; NQ]; NQ], &[f64; NQ], &mut [f64; NQ]),
    /// Solves M X = B in place for NQ, and for NP, right-hand sides.
    pub solve_mass_states: fn(&[[f64; NQ]; NQ], &[f64; NQ], &mut [[f64; NQ]; NQ]),
    pub solve_mass_parameters: fn(&[[f64; NQ]; NQ], &[f64; NQ], &mut [[f64; NP]; NQ]),
    /// ∂R/∂q, ∂R/∂q̇ and (if asked for) ∂R/∂p of R = F − M q̈ at given (q, q̇, q̈).
    pub residual_jacobians: fn(
        &[f64; NQ],
        &[f64; NQ],
        &[f64; NQ],
        &[f64; NP],
        &mut [[f64; NQ]; NQ],
        &mut [[f64; NQ]; NQ],
        Option<&mut [[f64; NP]; NQ]>,
    ),
    /// T, V and the Jacobi integral.
    pub energies: fn(&[f64; NQ], &[f64; NQ], &[f64; NP]) -> [f64; 3],
    /// This parameter set from the base model's parameters; false if the spec gives no
    /// conversion.
    pub from_base: fn(&[f64], &mut [f64]) -> bool,
    /// Q(q, q̇).
    pub generalized_forces: fn(&[f64; NQ], &[f64; NQ], &[f64; NP], &mut [f64; NQ]),
    /// Derived parameters from the parameters.
    pub derived_parameters: fn(&[f64; NP]) -> [f64; ND],
    /// The tapes of M, F and the residual's Jacobians, made when the model was generated
    /// (`lagrange_derive::model_tapes`).
    pub tapes: &'static [u8],
    /// The exact higher derivatives, read from `tapes` when first asked for (`Err` with the
    /// reason if there are none).
    pub higher: std::sync::OnceLock<Result<HigherDerivatives, String>>,
}

/// A factorization of the mass matrix: the generated one that exploits its structure, or the
/// pivoted fallback.
enum Factors<const N: usize> {
    Structured { lu: [[f64; N]; N], inv: [f64; N] },
    Pivoted(Lu<N>),
}

/// q̈ and its derivatives at a point, as fixed-size row-major arrays.
pub struct FixedJacobians<const NQ: usize, const NP: usize> {
    /// q̈.
    pub accelerations: [f64; NQ],
    /// ∂q̈/∂q (all coordinates) and ∂q̈/∂q̇.
    pub d_q: [[f64; NQ]; NQ],
    pub d_v: [[f64; NQ]; NQ],
    /// ∂q̈/∂p, when asked for.
    pub d_p: Option<[[f64; NP]; NQ]>,
}

impl<const NQ: usize, const NP: usize, const ND: usize> GeneratedModel<NQ, NP, ND> {
    /// Factors M: the generated structured factorization, or partial pivoting when that one
    /// meets a small pivot.
    fn factor(&self, m: [[f64; NQ]; NQ]) -> Result<Factors<NQ>, EvalError> {
        let mut lu = [[0.0; NQ]; NQ];
        let mut inv = [0.0; NQ];
        if (self.factor_mass)(&m, &mut lu, &mut inv) {
            return Ok(Factors::Structured { lu, inv });
        }
        // A NaN or infinite state or parameter makes M non-finite: say so, not "singular".
        if m.iter().flatten().any(|x| !x.is_finite()) {
            return Err(EvalError::NonFinite);
        }
        Lu::new(m)
            .map(Factors::Pivoted)
            .ok_or(EvalError::SingularMass)
    }

    fn solve(&self, factors: &Factors<NQ>, mut x: [f64; NQ]) -> [f64; NQ] {
        match factors {
            Factors::Structured { lu, inv } => (self.solve_mass)(lu, inv, &mut x),
            Factors::Pivoted(lu) => x = lu.solve(&x),
        }
        x
    }

    fn solve_states(&self, factors: &Factors<NQ>, mut x: [[f64; NQ]; NQ]) -> [[f64; NQ]; NQ] {
        match factors {
            Factors::Structured { lu, inv } => (self.solve_mass_states)(lu, inv, &mut x),
            Factors::Pivoted(lu) => x = lu.solve_columns(&x),
        }
        x
    }

    fn solve_parameters(&self, factors: &Factors<NQ>, mut x: [[f64; NP]; NQ]) -> [[f64; NP]; NQ] {
        match factors {
            Factors::Structured { lu, inv } => (self.solve_mass_parameters)(lu, inv, &mut x),
            Factors::Pivoted(lu) => x = lu.solve_columns(&x),
        }
        x
    }

    /// q̈ = M⁻¹F.
    pub fn accelerations(
        &self,
        q: &[f64; NQ],
        v: &[f64; NQ],
        p: &[f64; NP],
    ) -> Result<[f64; NQ], EvalError> {
        let mut a = [0.0; NQ];
        if (self.accelerations)(q, v, p, &mut a) {
            return finite(a.iter()).map(|_| a);
        }
        let mut m = [[0.0; NQ]; NQ];
        let mut f = [0.0; NQ];
        (self.mass_forcing)(q, v, p, &mut m, &mut f);
        let a = self.solve(&self.factor(m)?, f);
        finite(a.iter()).map(|_| a)
    }

    /// q̈ and its exact derivatives with respect to q and q̇, and to p if `parameters` is set.
    pub fn jacobians_fixed(
        &self,
        q: &[f64; NQ],
        v: &[f64; NQ],
        p: &[f64; NP],
        parameters: bool,
    ) -> Result<FixedJacobians<NQ, NP>, EvalError> {
        let mut m = [[0.0; NQ]; NQ];
        let mut f = [0.0; NQ];
        (self.mass_forcing)(q, v, p, &mut m, &mut f);
        let lu = self.factor(m)?;
        let a = self.solve(&lu, f);
        finite(a.iter())?;
        let mut rq = [[0.0; NQ]; NQ];
        let mut rv = [[0.0; NQ]; NQ];
        let mut rp = [[0.0; NP]; NQ];
        (self.residual_jacobians)(q, v, &a, p, &mut rq, &mut rv, parameters.then_some(&mut rp));
        let d_p = parameters.then(|| self.solve_parameters(&lu, rp));
        let j = FixedJacobians {
            accelerations: a,
            d_q: self.solve_states(&lu, rq),
            d_v: self.solve_states(&lu, rv),
            d_p,
        };
        finite(j.d_q.iter().chain(&j.d_v).flatten())?;
        finite(j.d_p.iter().flatten().flatten())?;
        Ok(j)
    }

    /// `ModelInfo::state_layout` as an array (no allocation on the Jacobian's path).
    fn layout(&self) -> [(Option<usize>, usize); NQ] {
        let mut layout = [(None, 0); NQ];
        let mut next = 0;
        for (slot, c) in layout.iter_mut().zip(self.info.coordinates) {
            let position = (!c.ignorable).then_some(next);
            next += usize::from(!c.ignorable);
            *slot = (position, next);
            next += 1;
        }
        layout
    }

    /// Splits a state into positions and velocities (ignorable positions are zero).
    fn split(&self, y: &[f64]) -> ([f64; NQ], [f64; NQ]) {
        let mut q = [0.0; NQ];
        let mut v = [0.0; NQ];
        let mut k = 0;
        for (i, c) in self.info.coordinates.iter().enumerate() {
            if !c.ignorable {
                q[i] = y[k];
                k += 1;
            }
            v[i] = y[k];
            k += 1;
        }
        (q, v)
    }

    fn parameters<'a>(&self, p: &'a [f64]) -> Result<&'a [f64; NP], EvalError> {
        p.try_into().map_err(|_| EvalError::Dimension {
            what: "parameter vector",
            expected: NP,
            found: p.len(),
        })
    }

    fn check_state(&self, y: &[f64]) -> Result<(), EvalError> {
        if y.len() != self.info.ny() {
            return Err(EvalError::Dimension {
                what: "state vector",
                expected: self.info.ny(),
                found: y.len(),
            });
        }
        Ok(())
    }
}

fn finite<'a>(mut values: impl Iterator<Item = &'a f64>) -> Result<(), EvalError> {
    if values.all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(EvalError::NonFinite)
    }
}

/// A model of any size: what the library and the command line work with.
pub trait Model: Sync {
    /// Names, docs, parameters, state layout, equations and source.
    fn info(&self) -> &ModelInfo;

    /// M(q) (row-major NQ × NQ) and F(q, q̇) at a full configuration.
    fn mass_forcing(
        &self,
        q: &[f64],
        v: &[f64],
        p: &[f64],
    ) -> Result<(DMatrix<f64>, Vec<f64>), EvalError>;

    /// q̈ = M⁻¹ F at a full configuration (all coordinates, ignorable ones included).
    fn accelerations(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Vec<f64>, EvalError>;

    /// T, V and the Jacobi integral at a full configuration.
    fn energies(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Energies, EvalError>;

    /// The generalized forces Q(q, q̇).
    fn generalized_forces(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Vec<f64>, EvalError>;

    /// The derived parameters (such as trim forces) for a parameter vector.
    fn derived_parameters(&self, p: &[f64]) -> Result<Vec<f64>, EvalError>;

    /// This model's parameters from those of its base model (`info().base`, the spec's own,
    /// dimensional parameters); None if the spec gives no conversion.
    fn parameters_from_base(&self, base: &[f64]) -> Option<Result<Vec<f64>, EvalError>>;

    /// The first-order vector field ẏ = f(y, p).
    fn rhs(&self, y: &[f64], p: &[f64], f: &mut [f64]) -> Result<(), EvalError>;

    /// f(y, p) with its exact Jacobians ∂f/∂y (NY × NY) and, if given, ∂f/∂p (NY × NP).
    fn jacobians(
        &self,
        y: &[f64],
        p: &[f64],
        f: &mut [f64],
        jy: &mut DMatrix<f64>,
        jp: Option<&mut DMatrix<f64>>,
    ) -> Result<(), EvalError>;

    /// The exact second and third derivatives of f, where the model has them.
    fn higher_derivatives(&self) -> Option<&HigherDerivatives> {
        None
    }
}

fn array<const N: usize>(x: &[f64], what: &'static str) -> Result<[f64; N], EvalError> {
    x.try_into().map_err(|_| EvalError::Dimension {
        what,
        expected: N,
        found: x.len(),
    })
}

impl<const NQ: usize, const NP: usize, const ND: usize> Model for GeneratedModel<NQ, NP, ND> {
    fn higher_derivatives(&self) -> Option<&HigherDerivatives> {
        self.higher
            .get_or_init(|| ModelTapes::from_bytes(self.tapes).map(HigherDerivatives::from_tapes))
            .as_ref()
            .ok()
    }

    fn info(&self) -> &ModelInfo {
        &self.info
    }

    fn mass_forcing(
        &self,
        q: &[f64],
        v: &[f64],
        p: &[f64],
    ) -> Result<(DMatrix<f64>, Vec<f64>), EvalError> {
        let (q, v) = (array(q, "positions")?, array(v, "velocities")?);
        let mut m = [[0.0; NQ]; NQ];
        let mut f = [0.0; NQ];
        (self.mass_forcing)(&q, &v, self.parameters(p)?, &mut m, &mut f);
        Ok((DMatrix::from_fn(NQ, NQ, |i, j| m[i][j]), f.to_vec()))
    }

    fn accelerations(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Vec<f64>, EvalError> {
        let (q, v) = (array(q, "positions")?, array(v, "velocities")?);
        Ok(GeneratedModel::accelerations(self, &q, &v, self.parameters(p)?)?.to_vec())
    }

    fn energies(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Energies, EvalError> {
        let (q, v) = (array(q, "positions")?, array(v, "velocities")?);
        let [kinetic, potential, total] = (self.energies)(&q, &v, self.parameters(p)?);
        Ok(Energies {
            kinetic,
            potential,
            total,
        })
    }

    fn generalized_forces(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Vec<f64>, EvalError> {
        let (q, v) = (array(q, "positions")?, array(v, "velocities")?);
        let mut out = [0.0; NQ];
        (self.generalized_forces)(&q, &v, self.parameters(p)?, &mut out);
        Ok(out.to_vec())
    }

    fn derived_parameters(&self, p: &[f64]) -> Result<Vec<f64>, EvalError> {
        Ok((self.derived_parameters)(self.parameters(p)?).to_vec())
    }

    fn parameters_from_base(&self, base: &[f64]) -> Option<Result<Vec<f64>, EvalError>> {
        let mut out = vec![0.0; NP];
        if !(self.from_base)(base, &mut out) {
            return None;
        }
        Some(if out.iter().all(|x| x.is_finite()) {
            Ok(out)
        } else {
            Err(EvalError::NonFinite)
        })
    }

    fn rhs(&self, y: &[f64], p: &[f64], f: &mut [f64]) -> Result<(), EvalError> {
        self.check_state(y)?;
        if f.len() != y.len() {
            return Err(EvalError::Dimension {
                what: "output vector",
                expected: y.len(),
                found: f.len(),
            });
        }
        let (q, v) = self.split(y);
        let a = GeneratedModel::accelerations(self, &q, &v, self.parameters(p)?)?;
        let mut k = 0;
        for (i, c) in self.info.coordinates.iter().enumerate() {
            if !c.ignorable {
                f[k] = v[i];
                k += 1;
            }
            f[k] = a[i];
            k += 1;
        }
        Ok(())
    }

    fn jacobians(
        &self,
        y: &[f64],
        p: &[f64],
        f: &mut [f64],
        jy: &mut DMatrix<f64>,
        jp: Option<&mut DMatrix<f64>>,
    ) -> Result<(), EvalError> {
        self.check_state(y)?;
        let ny = y.len();
        let jp_ok = jp.as_ref().is_none_or(|jp| jp.shape() == (ny, NP));
        if f.len() != ny || jy.shape() != (ny, ny) || !jp_ok {
            return Err(EvalError::Dimension {
                what: "output",
                expected: ny,
                found: f.len(),
            });
        }
        let (q, v) = self.split(y);
        let j = self.jacobians_fixed(&q, &v, self.parameters(p)?, jp.is_some())?;
        // Column-major storage written directly: this copy is a third of the call otherwise.
        let jy = jy.as_mut_slice();
        jy.fill(0.0);
        let layout = self.layout();
        for (i, &(position, velocity)) in layout.iter().enumerate() {
            if let Some(pos) = position {
                f[pos] = v[i];
                jy[velocity * ny + pos] = 1.0;
            }
            f[velocity] = j.accelerations[i];
            for (k, &(pk, vk)) in layout.iter().enumerate() {
                if let Some(pk) = pk {
                    jy[pk * ny + velocity] = j.d_q[i][k];
                }
                jy[vk * ny + velocity] = j.d_v[i][k];
            }
        }
        if let (Some(jp), Some(d_p)) = (jp, &j.d_p) {
            let jp = jp.as_mut_slice();
            jp.fill(0.0);
            for (i, &(_, velocity)) in layout.iter().enumerate() {
                for (col, value) in d_p[i].iter().enumerate() {
                    jp[col * ny + velocity] = *value;
                }
            }
        }
        Ok(())
    }
}
