//! Expressions compiled to a tape: a list of operations in topological order, evaluated at
//! run time over any scalar of `num-dual` (f64, or the hyper-dual numbers whose infinitesimal
//! parts carry exact second and third directional derivatives).
//!
//! It evaluates the same simplified expressions the generated code evaluates, without a
//! compiler: for specs read at run time, and for the higher derivatives of compiled models.

use crate::expr::{ExprId, Func, Graph, Node, SymbolId, rational_to_f64};
use num_dual::DualNum;
use std::collections::HashMap;

/// One operation; its value is the next slot, its operands are earlier slots.
#[derive(Clone, Copy, Debug)]
pub enum Op {
    /// The i-th input.
    Input(usize),
    Const(f64),
    /// constant + Σ wᵢ·slotᵢ over [`Tape::terms`]`[start..end]`.
    Sum(f64, usize, usize),
    /// coefficient · Π slotᵢ^nᵢ over [`Tape::factors`]`[start..end]`.
    Product(f64, usize, usize),
    Func(Func, usize),
    /// base^exponent.
    Pow(usize, usize),
}

/// A compiled set of expressions of the same inputs.
#[derive(Clone, Debug)]
pub struct Tape {
    ops: Vec<Op>,
    terms: Vec<(f64, usize)>,
    factors: Vec<(usize, i32)>,
    outputs: Vec<usize>,
    inputs: usize,
}

impl Tape {
    /// The tape of `roots`, whose symbols must all be among `inputs` (the order in which
    /// [`Tape::eval`] takes their values); else the name of one that is not.
    pub fn new(graph: &Graph, roots: &[ExprId], inputs: &[SymbolId]) -> Result<Tape, String> {
        let position: HashMap<SymbolId, usize> =
            inputs.iter().enumerate().map(|(i, &s)| (s, i)).collect();
        let mut slot: HashMap<ExprId, usize> = HashMap::new();
        let mut tape = Tape {
            ops: Vec::new(),
            terms: Vec::new(),
            factors: Vec::new(),
            outputs: Vec::new(),
            inputs: inputs.len(),
        };
        for id in graph.reachable(roots) {
            let op = match graph.node(id) {
                Node::Const(c) => Op::Const(rational_to_f64(c)),
                Node::Pi => Op::Const(std::f64::consts::PI),
                Node::Undefined => Op::Const(f64::NAN),
                Node::Symbol(s) => match position.get(s) {
                    Some(&i) => Op::Input(i),
                    None => return Err(graph.symbol_name(*s).to_string()),
                },
                Node::Add(c, terms) => {
                    let start = tape.terms.len();
                    tape.terms
                        .extend(terms.iter().map(|(w, t)| (rational_to_f64(w), slot[t])));
                    Op::Sum(rational_to_f64(c), start, tape.terms.len())
                }
                Node::Mul(c, factors) => {
                    let start = tape.factors.len();
                    tape.factors
                        .extend(factors.iter().map(|(b, n)| (slot[b], *n as i32)));
                    Op::Product(rational_to_f64(c), start, tape.factors.len())
                }
                Node::Func(f, a) => Op::Func(*f, slot[a]),
                Node::Pow(a, b) => Op::Pow(slot[a], slot[b]),
            };
            slot.insert(id, tape.ops.len());
            tape.ops.push(op);
        }
        tape.outputs = roots.iter().map(|r| slot[r]).collect();
        Ok(tape)
    }

    /// A tape from its parts (as [`Tape::ops`] and the other accessors give them), checked:
    /// every operand an earlier slot, every range inside its list, every output a slot.
    pub fn from_parts(
        ops: Vec<Op>,
        terms: Vec<(f64, usize)>,
        factors: Vec<(usize, i32)>,
        outputs: Vec<usize>,
        inputs: usize,
    ) -> Result<Tape, String> {
        let range = |start: usize, end: usize, len: usize| start <= end && end <= len;
        for (k, op) in ops.iter().enumerate() {
            let valid = match *op {
                Op::Input(i) => i < inputs,
                Op::Const(_) => true,
                Op::Sum(_, start, end) => {
                    range(start, end, terms.len()) && terms[start..end].iter().all(|t| t.1 < k)
                }
                Op::Product(_, start, end) => {
                    range(start, end, factors.len()) && factors[start..end].iter().all(|f| f.0 < k)
                }
                Op::Func(_, a) => a < k,
                Op::Pow(a, b) => a < k && b < k,
            };
            if !valid {
                return Err(format!("operation {k} ({op:?}) refers past its inputs"));
            }
        }
        if let Some(o) = outputs.iter().find(|&&o| o >= ops.len()) {
            return Err(format!(
                "output slot {o} of a tape of {} operations",
                ops.len()
            ));
        }
        Ok(Tape {
            ops,
            terms,
            factors,
            outputs,
            inputs,
        })
    }

    /// Number of values [`Tape::eval`] takes.
    pub fn inputs(&self) -> usize {
        self.inputs
    }

    /// Number of values [`Tape::eval`] writes.
    pub fn outputs(&self) -> usize {
        self.outputs.len()
    }

    /// The operations, in the order they are evaluated (for a compiler of the tape).
    pub fn ops(&self) -> &[Op] {
        &self.ops
    }

    /// The (weight, slot) terms the sums index.
    pub fn terms(&self) -> &[(f64, usize)] {
        &self.terms
    }

    /// The (slot, exponent) factors the products index.
    pub fn factors(&self) -> &[(usize, i32)] {
        &self.factors
    }

    /// The slot of each output.
    pub fn output_slots(&self) -> &[usize] {
        &self.outputs
    }

    /// Evaluates every root at `inputs` into `out`; `values` is scratch space (reused
    /// between calls to save the allocation).
    pub fn eval<T: DualNum<Primitive = f64> + Copy>(
        &self,
        inputs: &[T],
        values: &mut Vec<T>,
        out: &mut [T],
    ) {
        assert_eq!(inputs.len(), self.inputs, "one value per input");
        values.clear();
        values.reserve(self.ops.len());
        // Every operand is an earlier slot (ids are a topological order).
        for op in &self.ops {
            let v = match *op {
                Op::Input(i) => inputs[i],
                Op::Const(c) => T::from(c),
                Op::Sum(c, start, end) => self.terms[start..end]
                    .iter()
                    .fold(T::from(c), |acc, &(w, s)| acc + values[s] * w),
                Op::Product(c, start, end) => {
                    let mut acc = T::from(c);
                    for &(s, n) in &self.factors[start..end] {
                        acc *= match n {
                            1 => values[s],
                            -1 => values[s].recip(),
                            2 => values[s] * values[s],
                            _ => values[s].powi(n),
                        };
                    }
                    acc
                }
                Op::Func(f, a) => {
                    let a = values[a];
                    match f {
                        Func::Sin => a.sin(),
                        Func::Cos => a.cos(),
                        Func::Tan => a.tan(),
                        Func::Exp => a.exp(),
                        Func::Ln => a.ln(),
                        Func::Sqrt => a.sqrt(),
                    }
                }
                Op::Pow(a, b) => (values[b] * values[a].ln()).exp(),
            };
            values.push(v);
        }
        for (o, &s) in out.iter_mut().zip(&self.outputs) {
            *o = values[s];
        }
    }
}
