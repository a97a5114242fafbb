//! A model from a spec read at run time: derived in milliseconds by `lagrange-derive` and
//! evaluated on tapes of the same simplified expressions the generated code evaluates
//! ([`lagrange_derive::tape`]), so that a spec runs in every command without a rebuild.
//! A model in `models/` stays the compiled, faster path.

use crate::error::EvalError;
use crate::higher::HigherDerivatives;
use crate::model::{CoordinateInfo, DerivedInfo, Energies, Model, ModelInfo, ParameterInfo};
use lagrange_derive::mechanics::Equations;
use lagrange_derive::tape::Tape;
use nalgebra::{DMatrix, DVector};
use std::path::Path;

/// The tapes of one model.
pub struct RuntimeModel {
    info: ModelInfo,
    nq: usize,
    np: usize,
    /// (q, v, q̈, p) → ∂R/∂q, ∂R/∂q̇ (row-major), ∂R/∂p (row-major NQ × NP).
    residual: Tape,
    /// (q, v, p) → the Jacobi integral, Q, and T and V if the spec gives them apart.
    energies_forces: Tape,
    /// p → the derived parameters.
    derived: Tape,
    /// The base model's parameters → this one's, if the spec says how.
    from_base: Option<Tape>,
    /// The tape of M and F over (q, v, p), the state's layout, and the higher derivatives.
    higher: HigherDerivatives,
}

fn leak(s: &str) -> &'static str {
    Box::leak(s.to_string().into_boxed_str())
}

fn leak_slice<T>(items: Vec<T>) -> &'static [T] {
    Box::leak(items.into_boxed_slice())
}

fn tape(
    eq: &Equations,
    roots: &[lagrange_derive::expr::ExprId],
    inputs: &[lagrange_derive::expr::SymbolId],
) -> Result<Tape, String> {
    Tape::new(&eq.graph, roots, inputs)
        .map_err(|s| format!("an equation depends on `{s}`, which is no input"))
}

impl RuntimeModel {
    /// Reads, derives and compiles the default model of the spec file at `path` (named
    /// after its file stem); the error is the spec's, with file, line and column.
    pub fn from_file(path: &Path) -> Result<RuntimeModel, String> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{file}: cannot read the spec: {e}"))?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        RuntimeModel::from_text(&file, &name, &text)
    }

    /// The default model of a spec given as text; `file` names it in messages.
    pub fn from_text(file: &str, name: &str, text: &str) -> Result<RuntimeModel, String> {
        let spec =
            lagrange_derive::spec::parse_spec(file, name, text).map_err(|e| e.to_string())?;
        let all = lagrange_derive::mechanics::derive_all(&spec).map_err(|e| e.to_string())?;
        let base = all
            .iter()
            .find(|e| e.variant == spec.base)
            .map_or(name.to_string(), |e| e.model_name.clone());
        let eq = all
            .into_iter()
            .find(|e| e.model_name == spec.name)
            .ok_or_else(|| format!("{file}: the spec has no default model"))?;
        RuntimeModel::new(&eq, file, leak(name), leak(&base), leak(text))
    }

    /// `shown` are the equations as derived (for `--equations`); the tapes evaluate their
    /// factored form, as the generated code does.
    fn new(
        shown: &Equations,
        file: &str,
        spec: &'static str,
        base: &'static str,
        text: &'static str,
    ) -> Result<RuntimeModel, String> {
        let eq = &lagrange_derive::factor::for_code(shown);
        let nq = eq.nq();
        let np = eq.np();
        let positions: Vec<_> = eq.coordinates.iter().map(|c| c.position).collect();
        let velocities: Vec<_> = eq.coordinates.iter().map(|c| c.velocity).collect();
        let accelerations: Vec<_> = eq.coordinates.iter().map(|c| c.acceleration).collect();
        let state_inputs: Vec<_> = positions
            .iter()
            .chain(&velocities)
            .chain(&eq.parameter_symbols)
            .copied()
            .collect();
        let residual_inputs: Vec<_> = positions
            .iter()
            .chain(&velocities)
            .chain(&accelerations)
            .chain(&eq.parameter_symbols)
            .copied()
            .collect();
        let mut roots = eq.residual_q.clone();
        roots.extend(&eq.residual_v);
        roots.extend(&eq.residual_p);
        let residual = tape(eq, &roots, &residual_inputs)?;
        // The Jacobi integral, Q, then T and V where the spec gives them apart.
        let mut graph_roots = vec![eq.energy];
        graph_roots.extend(&eq.generalized_forces);
        if let (Some(t), Some(v)) = (eq.kinetic, eq.potential) {
            graph_roots.extend([t, v]);
        }
        let energies_forces = tape(eq, &graph_roots, &state_inputs)?;
        let derived_roots: Vec<_> = eq.derived.iter().map(|(_, e)| *e).collect();
        let derived = tape(eq, &derived_roots, &eq.parameter_symbols)?;
        let from_base = (!eq.from_base.is_empty())
            .then(|| tape(eq, &eq.from_base, &eq.base_symbols))
            .transpose()?;
        let higher = HigherDerivatives::new(eq)?;
        let coordinates = eq
            .coordinates
            .iter()
            .map(|c| CoordinateInfo {
                name: leak(&c.name),
                doc: leak(&c.doc),
                unit: leak(&c.unit),
                ignorable: c.ignorable,
            })
            .collect();
        let parameters = eq
            .parameters
            .iter()
            .map(|p| ParameterInfo {
                name: leak(&p.name.text),
                doc: leak(&p.doc),
                unit: leak(&p.unit),
                default: p.default,
                min: p.range.min,
                min_inclusive: p.range.min_inclusive,
                max: p.range.max,
                max_inclusive: p.range.max_inclusive,
            })
            .collect();
        let derived_info = eq
            .derived
            .iter()
            .map(|(d, _)| DerivedInfo {
                name: leak(&d.name.text),
                doc: leak(&d.doc),
                unit: leak(&d.unit),
                expression: leak(&d.value.text),
            })
            .collect();
        let state_names = eq.state_names().iter().map(|s| leak(s)).collect();
        let info = ModelInfo {
            name: leak(&eq.model_name),
            spec,
            spec_file: leak(file),
            variant: leak(&eq.variant),
            base,
            doc: leak(&eq.doc),
            coordinates: leak_slice(coordinates),
            parameters: leak_slice(parameters),
            derived: leak_slice(derived_info),
            state_names: leak_slice(state_names),
            equations: leak(&lagrange_derive::readable::equations_text(shown)),
            equations_latex: leak(&lagrange_derive::readable::equations_latex(shown)),
            equations_json: leak(&lagrange_derive::readable::equations_json(shown)),
            source: "(a spec read at run time has no generated code: it runs on a tape)",
            spec_text: text,
        };
        Ok(RuntimeModel {
            info,
            nq,
            np,
            residual,
            energies_forces,
            derived,
            from_base,
            higher,
        })
    }

    fn check(&self, what: &'static str, x: &[f64], expected: usize) -> Result<(), EvalError> {
        if x.len() == expected {
            Ok(())
        } else {
            Err(EvalError::Dimension {
                what,
                expected,
                found: x.len(),
            })
        }
    }

    fn inputs(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Vec<f64>, EvalError> {
        self.check("positions", q, self.nq)?;
        self.check("velocities", v, self.nq)?;
        self.check("parameters", p, self.np)?;
        Ok(q.iter().chain(v).chain(p).copied().collect())
    }

    fn split(&self, y: &[f64]) -> Result<(Vec<f64>, Vec<f64>), EvalError> {
        self.check("state", y, self.info.ny())?;
        let mut q = vec![0.0; self.nq];
        let mut v = vec![0.0; self.nq];
        for (i, &(position, velocity)) in self.higher.layout().iter().enumerate() {
            if let Some(k) = position {
                q[i] = y[k];
            }
            v[i] = y[velocity];
        }
        Ok((q, v))
    }

    /// M (row-major) and F.
    fn evaluated(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Vec<f64>, EvalError> {
        let inputs = self.inputs(q, v, p)?;
        let n = self.nq;
        let mut out = vec![0.0; n * n + n];
        SCRATCH.with_borrow_mut(|values| self.higher.tape().eval(&inputs, values, &mut out));
        finite(&out)?;
        Ok(out)
    }

    /// The LU factors of M, and F.
    fn factored(
        &self,
        q: &[f64],
        v: &[f64],
        p: &[f64],
    ) -> Result<(Factors, DVector<f64>), EvalError> {
        let out = self.evaluated(q, v, p)?;
        let n = self.nq;
        let lu = DMatrix::from_row_slice(n, n, &out[..n * n]).lu();
        Ok((lu, DVector::from_column_slice(&out[n * n..])))
    }
}

thread_local! {
    /// The values of a tape's operations, kept between calls on this thread.
    static SCRATCH: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// The LU factors of M.
type Factors = nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>;

fn finite(x: &[f64]) -> Result<(), EvalError> {
    if x.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(EvalError::NonFinite)
    }
}

impl Model for RuntimeModel {
    fn info(&self) -> &ModelInfo {
        &self.info
    }

    fn mass_forcing(
        &self,
        q: &[f64],
        v: &[f64],
        p: &[f64],
    ) -> Result<(DMatrix<f64>, Vec<f64>), EvalError> {
        let out = self.evaluated(q, v, p)?;
        let n = self.nq;
        Ok((
            DMatrix::from_row_slice(n, n, &out[..n * n]),
            out[n * n..].to_vec(),
        ))
    }

    fn accelerations(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Vec<f64>, EvalError> {
        let (lu, f) = self.factored(q, v, p)?;
        let a = lu.solve(&f).ok_or(EvalError::SingularMass)?;
        finite(a.as_slice())?;
        Ok(a.as_slice().to_vec())
    }

    fn energies(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Energies, EvalError> {
        let inputs = self.inputs(q, v, p)?;
        let mut out = vec![0.0; self.energies_forces.outputs()];
        self.energies_forces
            .eval(&inputs, &mut Vec::new(), &mut out);
        let split = out.get(1 + self.nq..).filter(|tv| tv.len() == 2);
        Ok(Energies {
            kinetic: split.map_or(f64::NAN, |tv| tv[0]),
            potential: split.map_or(f64::NAN, |tv| tv[1]),
            total: out[0],
        })
    }

    fn generalized_forces(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Vec<f64>, EvalError> {
        let inputs = self.inputs(q, v, p)?;
        let mut out = vec![0.0; self.energies_forces.outputs()];
        self.energies_forces
            .eval(&inputs, &mut Vec::new(), &mut out);
        Ok(out[1..1 + self.nq].to_vec())
    }

    fn derived_parameters(&self, p: &[f64]) -> Result<Vec<f64>, EvalError> {
        self.check("parameters", p, self.np)?;
        let mut out = vec![0.0; self.derived.outputs()];
        self.derived.eval(p, &mut Vec::new(), &mut out);
        Ok(out)
    }

    fn parameters_from_base(&self, base: &[f64]) -> Option<Result<Vec<f64>, EvalError>> {
        let tape = self.from_base.as_ref()?;
        let mut out = vec![0.0; tape.outputs()];
        if base.len() != tape.inputs() {
            return Some(Err(EvalError::Dimension {
                what: "base parameters",
                expected: tape.inputs(),
                found: base.len(),
            }));
        }
        tape.eval(base, &mut Vec::new(), &mut out);
        Some(finite(&out).map(|()| out))
    }

    fn rhs(&self, y: &[f64], p: &[f64], f: &mut [f64]) -> Result<(), EvalError> {
        let (q, v) = self.split(y)?;
        self.check("output vector", f, y.len())?;
        let a = self.accelerations(&q, &v, p)?;
        for (i, &(position, velocity)) in self.higher.layout().iter().enumerate() {
            if let Some(k) = position {
                f[k] = v[i];
            }
            f[velocity] = a[i];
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
        let (q, v) = self.split(y)?;
        let ny = y.len();
        self.check("output vector", f, ny)?;
        if jy.shape() != (ny, ny) || jp.as_ref().is_some_and(|jp| jp.shape() != (ny, self.np)) {
            return Err(EvalError::Dimension {
                what: "Jacobian",
                expected: ny,
                found: jy.nrows(),
            });
        }
        let (lu, forcing) = self.factored(&q, &v, p)?;
        let a = lu.solve(&forcing).ok_or(EvalError::SingularMass)?;
        let (n, np) = (self.nq, self.np);
        let inputs: Vec<f64> = q
            .iter()
            .chain(&v)
            .chain(a.iter())
            .chain(p)
            .copied()
            .collect();
        let mut out = vec![0.0; self.residual.outputs()];
        SCRATCH.with_borrow_mut(|values| self.residual.eval(&inputs, values, &mut out));
        let d_q = lu
            .solve(&DMatrix::from_row_slice(n, n, &out[..n * n]))
            .ok_or(EvalError::SingularMass)?;
        let d_v = lu
            .solve(&DMatrix::from_row_slice(n, n, &out[n * n..2 * n * n]))
            .ok_or(EvalError::SingularMass)?;
        jy.fill(0.0);
        for (i, &(position, velocity)) in self.higher.layout().iter().enumerate() {
            if let Some(k) = position {
                f[k] = v[i];
                jy[(k, velocity)] = 1.0;
            }
            f[velocity] = a[i];
            for (k, &(pk, vk)) in self.higher.layout().iter().enumerate() {
                if let Some(pk) = pk {
                    jy[(velocity, pk)] = d_q[(i, k)];
                }
                jy[(velocity, vk)] = d_v[(i, k)];
            }
        }
        if let Some(jp) = jp {
            let d_p = lu
                .solve(&DMatrix::from_row_slice(n, np, &out[2 * n * n..]))
                .ok_or(EvalError::SingularMass)?;
            jp.fill(0.0);
            for (i, &(_, velocity)) in self.higher.layout().iter().enumerate() {
                for col in 0..np {
                    jp[(velocity, col)] = d_p[(i, col)];
                }
            }
            finite(jp.as_slice())?;
        }
        finite(f)?;
        finite(jy.as_slice())
    }

    fn higher_derivatives(&self) -> Option<&HigherDerivatives> {
        Some(&self.higher)
    }
}
