//! A model from a spec read at run time: derived in milliseconds by `lagrange-derive` and
//! evaluated on tapes of the same expressions the generated code evaluates
//! ([`lagrange_derive::tape`]), compiled to machine code ([`crate::native_tape`]), so that a
//! spec runs in every command without a rebuild. A model in `models/` stays the compiled path.

use crate::error::EvalError;
use crate::higher::HigherDerivatives;
use crate::lu;
use crate::model::{CoordinateInfo, DerivedInfo, Energies, Model, ModelInfo, ParameterInfo};
use crate::native_tape::NativeTape;
use lagrange_derive::mechanics::Equations;
use lagrange_derive::tape::Tape;
use nalgebra::DMatrix;
use std::cell::RefCell;
use std::path::Path;

/// The tapes of one model.
pub struct RuntimeModel {
    info: ModelInfo,
    nq: usize,
    np: usize,
    /// (q, v, p) → M (row-major) and F.
    mass_forcing: Evaluator,
    /// (q, v, q̈, p) → ∂R/∂q, ∂R/∂q̇ (row-major), ∂R/∂p (row-major NQ × NP).
    residual: Evaluator,
    /// (q, v, p) → the Jacobi integral, Q, and T and V if the spec gives them apart.
    energies_forces: Evaluator,
    /// p → the derived parameters.
    derived: Evaluator,
    /// The base model's parameters → this one's, if the spec says how.
    from_base: Option<Evaluator>,
    /// The tape of M and F over (q, v, p) in dual numbers, the state's layout, and the higher
    /// derivatives.
    higher: HigherDerivatives,
}

/// A tape over `f64`: run as machine code where this machine allows, else interpreted.
struct Evaluator {
    tape: Tape,
    native: Option<NativeTape>,
}

impl Evaluator {
    fn new(tape: Tape) -> Evaluator {
        let native = NativeTape::compile(&tape).ok();
        Evaluator { tape, native }
    }

    fn outputs(&self) -> usize {
        self.tape.outputs()
    }

    fn inputs(&self) -> usize {
        self.tape.inputs()
    }

    /// Evaluates into `out`; `values` is the interpreter's scratch.
    fn eval(&self, inputs: &[f64], values: &mut Vec<f64>, out: &mut [f64]) {
        match &self.native {
            Some(native) => native.eval(inputs, out),
            None => self.tape.eval(inputs, values, out),
        }
    }

    /// The outputs at `inputs`, in a new vector.
    fn values(&self, inputs: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.outputs()];
        self.eval(inputs, &mut Vec::new(), &mut out);
        out
    }
}

/// A spec error as `file:line:column: message` and its help, for a caller that says "error"
/// itself.
fn located(e: lagrange_derive::error::SpecError) -> String {
    let mut text = format!("{}: {}", e.location, e.message);
    if let Some(help) = &e.help {
        text.push_str(&format!("\n  help: {help}"));
    }
    text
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
) -> Result<Evaluator, String> {
    Tape::new(&eq.graph, roots, inputs)
        .map(Evaluator::new)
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
        let spec = lagrange_derive::spec::parse_spec(file, name, text).map_err(located)?;
        let all = lagrange_derive::mechanics::derive_all(&spec).map_err(located)?;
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
        let state_inputs: Vec<_> = positions
            .iter()
            .chain(&velocities)
            .chain(&eq.parameter_symbols)
            .copied()
            .collect();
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
        let mass_forcing = Evaluator::new(higher.tape().clone());
        let residual = Evaluator::new(higher.residual_tape().clone());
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
                input: p.input,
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
            source: if mass_forcing.native.is_some() {
                "(a spec read at run time has no generated code: its tapes are compiled to machine code when it is read)"
            } else {
                "(a spec read at run time has no generated code: its tapes are interpreted, this processor has no code generator)"
            },
            spec_text: text,
        };
        Ok(RuntimeModel {
            info,
            nq,
            np,
            mass_forcing,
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

    /// (q, v, p) of the state `y` into `inputs`: ignorable positions are zero (M and F do not
    /// depend on them).
    fn load_state(&self, y: &[f64], p: &[f64], inputs: &mut Vec<f64>) -> Result<(), EvalError> {
        self.check("state", y, self.info.ny())?;
        self.check("parameters", p, self.np)?;
        let layout = self.higher.layout();
        inputs.clear();
        inputs.extend(
            layout
                .iter()
                .map(|&(position, _)| position.map_or(0.0, |k| y[k])),
        );
        inputs.extend(layout.iter().map(|&(_, velocity)| y[velocity]));
        inputs.extend_from_slice(p);
        Ok(())
    }

    /// M and F at `s.inputs` into `s.mass`, M factored in place, and q̈ into `s.a`.
    fn accelerations_into(&self, s: &mut Scratch) -> Result<(), EvalError> {
        let n = self.nq;
        s.mass.resize(n * n + n, 0.0);
        self.mass_forcing
            .eval(&s.inputs, &mut s.values, &mut s.mass);
        finite(&s.mass)?;
        s.perm.resize(n, 0);
        s.inv.resize(n, 0.0);
        s.a.resize(n, 0.0);
        let (m, forcing) = s.mass.split_at_mut(n * n);
        if !lu::factor(m, n, &mut s.perm, &mut s.inv) {
            return Err(EvalError::SingularMass);
        }
        lu::solve(m, &s.perm, &s.inv, forcing, &mut s.a, 1);
        finite(&s.a)
    }

    /// M (row-major) and F.
    fn evaluated(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Vec<f64>, EvalError> {
        let out = self.mass_forcing.values(&self.inputs(q, v, p)?);
        finite(&out)?;
        Ok(out)
    }
}

/// Buffers of the evaluations, kept between calls on a thread so that they allocate nothing.
#[derive(Default)]
struct Scratch {
    /// The tapes' inputs.
    inputs: Vec<f64>,
    /// M (row-major, factored in place) and F.
    mass: Vec<f64>,
    perm: Vec<usize>,
    inv: Vec<f64>,
    /// q̈.
    a: Vec<f64>,
    /// ∂R/∂q, ∂R/∂q̇, ∂R/∂p, and their solves.
    residual: Vec<f64>,
    solved: Vec<f64>,
    /// The interpreter's values.
    values: Vec<f64>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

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
        let inputs = self.inputs(q, v, p)?;
        SCRATCH.with_borrow_mut(|s| {
            s.inputs = inputs;
            self.accelerations_into(s)?;
            Ok(s.a.clone())
        })
    }

    fn energies(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Energies, EvalError> {
        let out = self.energies_forces.values(&self.inputs(q, v, p)?);
        let split = out.get(1 + self.nq..).filter(|tv| tv.len() == 2);
        Ok(Energies {
            kinetic: split.map_or(f64::NAN, |tv| tv[0]),
            potential: split.map_or(f64::NAN, |tv| tv[1]),
            total: out[0],
        })
    }

    fn generalized_forces(&self, q: &[f64], v: &[f64], p: &[f64]) -> Result<Vec<f64>, EvalError> {
        let out = self.energies_forces.values(&self.inputs(q, v, p)?);
        Ok(out[1..1 + self.nq].to_vec())
    }

    fn derived_parameters(&self, p: &[f64]) -> Result<Vec<f64>, EvalError> {
        self.check("parameters", p, self.np)?;
        Ok(self.derived.values(p))
    }

    fn parameters_from_base(&self, base: &[f64]) -> Option<Result<Vec<f64>, EvalError>> {
        let tape = self.from_base.as_ref()?;
        if base.len() != tape.inputs() {
            return Some(Err(EvalError::Dimension {
                what: "base parameters",
                expected: tape.inputs(),
                found: base.len(),
            }));
        }
        let out = tape.values(base);
        Some(finite(&out).map(|()| out))
    }

    fn rhs(&self, y: &[f64], p: &[f64], f: &mut [f64]) -> Result<(), EvalError> {
        self.check("output vector", f, y.len())?;
        SCRATCH.with_borrow_mut(|s| {
            self.load_state(y, p, &mut s.inputs)?;
            self.accelerations_into(s)?;
            for (i, &(position, velocity)) in self.higher.layout().iter().enumerate() {
                if let Some(k) = position {
                    f[k] = y[velocity];
                }
                f[velocity] = s.a[i];
            }
            Ok(())
        })
    }

    fn jacobians(
        &self,
        y: &[f64],
        p: &[f64],
        f: &mut [f64],
        jy: &mut DMatrix<f64>,
        jp: Option<&mut DMatrix<f64>>,
    ) -> Result<(), EvalError> {
        let ny = y.len();
        self.check("output vector", f, ny)?;
        if jy.shape() != (ny, ny) || jp.as_ref().is_some_and(|jp| jp.shape() != (ny, self.np)) {
            return Err(EvalError::Dimension {
                what: "Jacobian",
                expected: ny,
                found: jy.nrows(),
            });
        }
        let (n, np) = (self.nq, self.np);
        let layout = self.higher.layout();
        SCRATCH.with_borrow_mut(|s| {
            self.load_state(y, p, &mut s.inputs)?;
            self.accelerations_into(s)?;
            // The residual's inputs are (q, v, q̈, p).
            let p_start = 2 * n;
            s.inputs.splice(p_start..p_start, s.a.iter().copied());
            s.residual.resize(self.residual.outputs(), 0.0);
            self.residual
                .eval(&s.inputs, &mut s.values, &mut s.residual);
            let m = &s.mass[..n * n];
            let columns = if jp.is_some() { 2 * n + np } else { 2 * n };
            s.solved.resize(n * columns, 0.0);
            // ∂q̈/∂q = M⁻¹ ∂R/∂q, and likewise for q̇ and p: one solve per block.
            let blocks = [(0, n), (n * n, n), (2 * n * n, np)];
            let mut offset = 0;
            for &(start, width) in blocks.iter().take(if jp.is_some() { 3 } else { 2 }) {
                lu::solve(
                    m,
                    &s.perm,
                    &s.inv,
                    &s.residual[start..start + n * width],
                    &mut s.solved[offset..offset + n * width],
                    width,
                );
                offset += n * width;
            }
            let (d_q, rest) = s.solved.split_at(n * n);
            let (d_v, d_p) = rest.split_at(n * n);
            jy.fill(0.0);
            for (i, &(position, velocity)) in layout.iter().enumerate() {
                if let Some(k) = position {
                    f[k] = y[velocity];
                    jy[(k, velocity)] = 1.0;
                }
                f[velocity] = s.a[i];
                for (k, &(pk, vk)) in layout.iter().enumerate() {
                    if let Some(pk) = pk {
                        jy[(velocity, pk)] = d_q[i * n + k];
                    }
                    jy[(velocity, vk)] = d_v[i * n + k];
                }
            }
            if let Some(jp) = jp {
                jp.fill(0.0);
                for (i, &(_, velocity)) in layout.iter().enumerate() {
                    for col in 0..np {
                        jp[(velocity, col)] = d_p[i * np + col];
                    }
                }
                finite(jp.as_slice())?;
            }
            finite(f)?;
            finite(jy.as_slice())
        })
    }

    fn higher_derivatives(&self) -> Option<&HigherDerivatives> {
        Some(&self.higher)
    }
}
