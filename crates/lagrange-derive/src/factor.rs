//! Sums with their common factors taken out, for the code that evaluates them.
//!
//! The simplified form multiplies every product out: canonical and readable, but
//! `ε θ̇² β sin θ + ε θ̇² sin(θ + φ)` multiplies `ε θ̇²` twice where
//! `ε θ̇² (β sin θ + sin(θ + φ))` does it once, and the compiled code's chains grow. The
//! generated code and the tapes evaluate this factored form; the equations shown to people keep
//! the expanded one. It is a greedy multivariate Horner scheme: the factor most terms of a sum
//! share moves out, and the same is done to what it multiplies and to the rest.
//!
//! Sines and cosines of sums of angles go the other way, where that saves calls: a sine and
//! cosine pair costs about as much as twenty multiplications, so when M and F need θ, φ and
//! θ + φ, the code computes those of θ and φ and forms sin(θ + φ) = sin θ cos φ + cos θ sin φ.

use crate::expr::{ExprId, Func, Graph, Node, Rational, SymbolId};
use crate::mechanics::Equations;
use std::cmp::Reverse;
use std::collections::{BTreeSet, HashMap};

/// Sums with more terms are left as they are: the greedy search is quadratic in the terms.
const MAX_FACTORED_TERMS: usize = 512;

/// A term of a sum: its weight and its factors (base, non-zero exponent).
type Term = (Rational, Vec<(ExprId, i64)>);

/// The equations with every expression the code evaluates (M, F, the Jacobians, the energies,
/// the forces, the derived parameters) in factored form, in a copy of the graph. If factoring
/// would exhaust the graph's budget, the equations are returned unfactored: the factored form
/// is only faster, never needed.
pub fn for_code(eq: &Equations) -> Equations {
    let mut code = eq.clone();
    let mut hot = eq.mass.clone();
    hot.extend(&eq.forcing);
    let mut factoring = Factoring {
        expand_angles: fewer_calls_expanded(&eq.graph, &hot),
        ..Factoring::default()
    };
    let graph = &mut code.graph;
    for roots in [
        &mut code.mass,
        &mut code.forcing,
        &mut code.generalized_forces,
        &mut code.residual_q,
        &mut code.residual_v,
        &mut code.residual_p,
        &mut code.from_base,
    ] {
        *roots = factoring.factored(graph, roots);
    }
    for (_, e) in &mut code.derived {
        *e = factoring.factored(graph, &[*e])[0];
    }
    for e in [&mut code.kinetic, &mut code.potential]
        .into_iter()
        .flatten()
    {
        *e = factoring.factored(graph, &[*e])[0];
    }
    code.energy = factoring.factored(graph, &[code.energy])[0];
    if code.graph.exhausted().is_some() {
        return eq.clone();
    }
    code
}

/// Factored forms of the nodes seen so far, so that shared subexpressions stay shared.
#[derive(Default)]
pub struct Factoring {
    done: HashMap<ExprId, ExprId>,
    /// Whether sines and cosines of sums of angles are formed from those of the angles.
    expand_angles: bool,
    /// (sin, cos) of the angles formed so far.
    sin_cos: HashMap<Vec<(SymbolId, bool)>, (ExprId, ExprId)>,
}

impl Factoring {
    /// The roots in factored form: every sum below them factored, bottom up.
    pub fn factored(&mut self, graph: &mut Graph, roots: &[ExprId]) -> Vec<ExprId> {
        for id in graph.reachable(roots) {
            if self.done.contains_key(&id) {
                continue;
            }
            let new = match graph.node(id).clone() {
                Node::Const(_) | Node::Symbol(_) | Node::Pi | Node::Undefined => id,
                Node::Add(c, terms) if terms.len() <= MAX_FACTORED_TERMS => {
                    let terms = terms
                        .iter()
                        .map(|(w, t)| term(graph, w, self.done[t]))
                        .collect();
                    horner(graph, c, terms)
                }
                Node::Add(c, terms) => {
                    let mut parts = vec![(Rational::ONE, graph.constant(c))];
                    parts.extend(terms.iter().map(|(w, t)| (*w, self.done[t])));
                    graph.linear_combination(&parts)
                }
                Node::Mul(c, factors) => {
                    let factors: Vec<_> =
                        factors.iter().map(|&(b, n)| (self.done[&b], n)).collect();
                    monomial(graph, &c, &factors)
                }
                Node::Func(f @ (Func::Sin | Func::Cos), a)
                    if self.expand_angles && angle_sum(graph, a).is_some() =>
                {
                    let terms = angle_sum(graph, a).expect("checked");
                    let (sin, cos) = self.sin_cos_of(graph, &terms);
                    if f == Func::Sin { sin } else { cos }
                }
                Node::Func(f, a) => graph.func(f, self.done[&a]),
                Node::Pow(a, b) => graph.pow(self.done[&a], self.done[&b]),
            };
            self.done.insert(id, new);
        }
        roots.iter().map(|r| self.done[r]).collect()
    }
}

impl Factoring {
    /// (sin, cos) of `±s₁ ± s₂ ± …` by the addition formulas, from those of the symbols.
    fn sin_cos_of(&mut self, graph: &mut Graph, terms: &[(SymbolId, bool)]) -> (ExprId, ExprId) {
        if let Some(&pair) = self.sin_cos.get(terms) {
            return pair;
        }
        let pair = match terms {
            [(s, positive)] => {
                let x = graph.symbol_expr(*s);
                let angle = if *positive { x } else { graph.neg(x) };
                (graph.func(Func::Sin, angle), graph.func(Func::Cos, angle))
            }
            [first, rest @ ..] => {
                let (s1, c1) = self.sin_cos_of(graph, std::slice::from_ref(first));
                let (s2, c2) = self.sin_cos_of(graph, rest);
                let (s1c2, c1s2) = (graph.mul(s1, c2), graph.mul(c1, s2));
                let (c1c2, s1s2) = (graph.mul(c1, c2), graph.mul(s1, s2));
                (graph.add(s1c2, c1s2), graph.sub(c1c2, s1s2))
            }
            [] => (graph.int(0), graph.int(1)),
        };
        self.sin_cos.insert(terms.to_vec(), pair);
        pair
    }
}

/// `a` as `±s₁ ± s₂ ± …` (two or more symbols, unit weights, no constant), if it is one.
fn angle_sum(graph: &Graph, a: ExprId) -> Option<Vec<(SymbolId, bool)>> {
    let Node::Add(c, terms) = graph.node(a) else {
        return None;
    };
    if !c.is_zero() || terms.len() < 2 {
        return None;
    }
    terms
        .iter()
        .map(|(w, t)| match graph.node(*t) {
            Node::Symbol(s) if w.is_one() => Some((*s, true)),
            Node::Symbol(s) if (-*w).is_one() => Some((*s, false)),
            _ => None,
        })
        .collect()
}

/// Whether forming the sines and cosines of sums of angles from those of the angles takes
/// fewer sine-cosine evaluations in `roots` than evaluating each argument's.
fn fewer_calls_expanded(graph: &Graph, roots: &[ExprId]) -> bool {
    let arguments: BTreeSet<ExprId> = graph
        .reachable(roots)
        .into_iter()
        .filter_map(|id| match graph.node(id) {
            Node::Func(Func::Sin | Func::Cos, a) => Some(*a),
            _ => None,
        })
        .collect();
    let mut after: BTreeSet<Result<ExprId, SymbolId>> = BTreeSet::new();
    for &a in &arguments {
        match (angle_sum(graph, a), graph.node(a)) {
            (Some(terms), _) => after.extend(terms.iter().map(|&(s, _)| Err(s))),
            (None, Node::Symbol(s)) => {
                after.insert(Err(*s));
            }
            (None, _) => {
                after.insert(Ok(a));
            }
        }
    }
    after.len() < arguments.len()
}

/// `weight · t` as a term: a product's factors, or `t` as its only factor.
fn term(graph: &Graph, weight: &Rational, t: ExprId) -> Term {
    match graph.node(t) {
        Node::Mul(c, factors) => (weight * c, factors.clone()),
        Node::Const(c) => (weight * c, Vec::new()),
        _ => (*weight, vec![(t, 1)]),
    }
}

fn monomial(graph: &mut Graph, c: &Rational, factors: &[(ExprId, i64)]) -> ExprId {
    let mut items = vec![graph.constant(*c)];
    for &(b, n) in factors {
        items.push(graph.powi(b, n));
    }
    graph.product(&items)
}

/// `c + Σ terms` with the most shared factor taken out, repeatedly: each pass splits off the
/// terms that have it, factors what they leave recursively, and goes on with the others.
fn horner(graph: &mut Graph, constant: Rational, mut terms: Vec<Term>) -> ExprId {
    let mut parts = vec![(Rational::ONE, graph.constant(constant))];
    while let Some((base, exponent)) = most_shared(&terms) {
        let (mut with, without): (Vec<Term>, Vec<Term>) = terms
            .into_iter()
            .partition(|(_, fs)| fs.iter().any(|&(b, n)| b == base && n.signum() == exponent));
        // The smallest power of the factor the terms share (with its sign) moves out.
        let power = with
            .iter()
            .filter_map(|(_, fs)| fs.iter().find(|&&(b, _)| b == base).map(|&(_, n)| n.abs()))
            .min()
            .unwrap_or(1)
            * exponent;
        for (_, fs) in &mut with {
            for f in fs.iter_mut().filter(|f| f.0 == base) {
                f.1 -= power;
            }
            fs.retain(|f| f.1 != 0);
        }
        let inner = horner(graph, Rational::ZERO, with);
        let pulled = graph.powi(base, power);
        parts.push((Rational::ONE, graph.mul(pulled, inner)));
        terms = without;
    }
    for (w, fs) in &terms {
        let t = monomial(graph, w, fs);
        parts.push((Rational::ONE, t));
    }
    graph.linear_combination(&parts)
}

/// The factor (base, sign of its exponent) most terms have, if two or more have it; ties go to
/// the earliest node, so that the result does not depend on hashing.
fn most_shared(terms: &[Term]) -> Option<(ExprId, i64)> {
    let mut counts: HashMap<(ExprId, i64), usize> = HashMap::new();
    for (_, fs) in terms {
        for &(b, n) in fs {
            *counts.entry((b, n.signum())).or_default() += 1;
        }
    }
    counts
        .into_iter()
        .filter(|&(_, count)| count >= 2)
        .max_by_key(|&((b, sign), count)| (count, Reverse(b), sign))
        .map(|(key, _)| key)
}
