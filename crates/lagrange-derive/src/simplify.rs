//! Simplification to a canonical, readable form.
//!
//! An expression becomes a polynomial over its non-polynomial atoms (symbols, π, functions
//! of simplified arguments, powers of sums with negative or symbolic exponents): products of
//! sums are multiplied out, like terms collected, and what cancels is gone. Sines and cosines
//! are then contracted pairwise by the angle-sum rules, each step removing a term:
//! c·X·sin A sin B + c·X·cos A cos B = c·X·cos(A − B), with the three sibling rules and, for
//! A = B, sin² A + cos² A = 1. Functions of negated arguments take their symmetry
//! ([`Graph::func`]). The result is one node of the same graph, as short as the rules make it.
//!
//! Expansion is bounded: a product of more than [`MAX_SUM_FACTORS`] sums, or whose expansion
//! would pass [`MAX_TERMS`] terms, stays a product of simplified factors, so that
//! simplification never costs more than the derivation it serves.

use crate::expr::{ExprId, Func, Graph, Node, Rational};
use rustc_hash::FxHashMap;
use std::rc::Rc;

/// The most terms a product is multiplied out into (counted before like terms merge); past
/// it the product stays a product of simplified factors, which is then the shorter form.
/// Physical products are short: the square of a velocity of a point has at most a few
/// dozen terms.
pub const MAX_TERMS: usize = 256;

/// The most sums (with multiplicity) a product may have to be multiplied out: two, which
/// covers the quadratic forms of kinetic energies, where terms cancel (sin² + cos² = 1).
/// Multiplying out longer products gains little and costs much: their derivatives multiply
/// out again (a chain rule through n nested functions is a product of n sums).
pub const MAX_SUM_FACTORS: i64 = 2;

/// The most sines and cosines a term may have for its pairs to be tried: physical terms have
/// a few, and the pairs of a term grow with the square of their number.
pub const MAX_TRIG_FACTORS: usize = 8;

/// Sorted atoms with their non-zero integer exponents.
type Monomial = Vec<(ExprId, i64)>;

/// Σ cᵢ·mᵢ with distinct monomials, sorted, every cᵢ non-zero.
#[derive(Debug, Clone, Default, PartialEq)]
struct Poly(Vec<(Monomial, Rational)>);

impl Poly {
    fn constant(c: Rational) -> Poly {
        if c.is_zero() {
            Poly::default()
        } else {
            Poly(vec![(Vec::new(), c)])
        }
    }

    fn atom(id: ExprId) -> Poly {
        Poly(vec![(vec![(id, 1)], Rational::ONE)])
    }

    fn from_map(map: FxHashMap<Monomial, Rational>) -> Poly {
        let mut terms: Vec<_> = map.into_iter().filter(|(_, c)| !c.is_zero()).collect();
        terms.sort_by(|a, b| a.0.cmp(&b.0));
        Poly(terms)
    }

    fn len(&self) -> usize {
        self.0.len()
    }
}

/// The product of two monomials.
fn times(a: &Monomial, b: &Monomial) -> Monomial {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        match (a.get(i), b.get(j)) {
            (Some(&(x, m)), Some(&(y, n))) if x == y => {
                if m + n != 0 {
                    out.push((x, m + n));
                }
                i += 1;
                j += 1;
            }
            (Some(&(x, m)), Some(&(y, _))) if x < y => {
                out.push((x, m));
                i += 1;
            }
            (Some(&(x, m)), None) => {
                out.push((x, m));
                i += 1;
            }
            (_, Some(&(y, n))) => {
                out.push((y, n));
                j += 1;
            }
            (None, None) => unreachable!("the loop condition"),
        }
    }
    out
}

fn add_into(map: &mut FxHashMap<Monomial, Rational>, m: Monomial, c: Rational) {
    let entry = map.entry(m).or_insert(Rational::ZERO);
    *entry += c;
}

/// Simplifies expressions of one graph, remembering every node it has seen.
#[derive(Default)]
pub struct Simplifier {
    polys: FxHashMap<ExprId, Rc<Poly>>,
    simplified: FxHashMap<ExprId, ExprId>,
    /// The graph size past which the current call gives up (see `simplify`).
    ceiling: Option<usize>,
}

/// How many times its own size simplifying an expression may grow the graph.
pub const GROWTH: usize = 8;

impl Simplifier {
    pub fn new() -> Simplifier {
        Simplifier::default()
    }

    /// The simplified form of `e`, equal to it wherever it is defined; `e` itself where that
    /// is not shorter (in nodes), or where simplifying would grow the graph by more than
    /// [`GROWTH`] times the size of `e` (and 20 000), which only expressions far from the
    /// quadratic forms of mechanics do.
    pub fn simplify(&mut self, graph: &mut Graph, e: ExprId) -> ExprId {
        if let Some(&s) = self.simplified.get(&e) {
            return s;
        }
        let own: usize = graph.reachable(&[e]).len();
        let ceiling = graph.size() + (GROWTH * own).max(20_000);
        self.ceiling = Some(ceiling);
        let s = self.expanded(graph, e);
        self.ceiling = None;
        if graph.size() > ceiling || graph.reachable(&[s]).len() > own {
            self.simplified.insert(e, e);
            return e;
        }
        s
    }

    /// The canonical form of `e`, multiplied out within the bounds on expansion whether or
    /// not that is shorter (within the ceiling of a [`Simplifier::simplify`] call it serves:
    /// past that every node not yet simplified counts as an atom).
    pub fn expanded(&mut self, graph: &mut Graph, e: ExprId) -> ExprId {
        if let Some(&s) = self.simplified.get(&e) {
            return s;
        }
        let poly = self.poly(graph, e);
        let s = self.node(graph, &poly);
        self.simplified.insert(e, s);
        self.simplified.insert(s, s);
        self.polys.entry(s).or_insert(poly);
        s
    }

    /// The polynomial of `e`, memoized.
    fn poly(&mut self, graph: &mut Graph, e: ExprId) -> Rc<Poly> {
        if let Some(p) = self.polys.get(&e) {
            return p.clone();
        }
        // What simplification builds comes from `e` (so a budget error names its expression).
        if self.ceiling.is_some_and(|c| graph.size() > c) {
            // Abandoned (see `simplify`): quick, and still right.
            return Rc::new(Poly::atom(e));
        }
        let outer = graph.current_origin();
        graph.set_origin(graph.origin(e));
        let p = Rc::new(self.expand(graph, e));
        graph.set_origin(outer);
        self.polys.insert(e, p.clone());
        p
    }

    fn expand(&mut self, graph: &mut Graph, e: ExprId) -> Poly {
        match graph.node(e).clone() {
            Node::Const(c) => Poly::constant(c),
            Node::Symbol(_) | Node::Pi | Node::Undefined => Poly::atom(e),
            Node::Add(c, terms) => {
                let mut map = FxHashMap::default();
                if !c.is_zero() {
                    add_into(&mut map, Vec::new(), c);
                }
                for (w, t) in terms {
                    let p = self.poly(graph, t);
                    for (m, k) in &p.0 {
                        add_into(&mut map, m.clone(), w * *k);
                    }
                }
                self.contract(graph, Poly::from_map(map))
            }
            Node::Mul(c, factors) => {
                let mut product = Poly::constant(c);
                let (mut bound, mut sums) = (1usize, 0);
                let mut powers = Vec::with_capacity(factors.len());
                for &(b, n) in &factors {
                    let factor = self.power(graph, b, n);
                    if factor.len() > 1 {
                        sums += if self.poly(graph, b).len() > 1 { n } else { 1 };
                    }
                    bound = bound.saturating_mul(factor.len());
                    powers.push(factor);
                }
                if bound > MAX_TERMS || sums > MAX_SUM_FACTORS {
                    // Multiplied out it would be longer than it is: a product of simplified factors.
                    let mut kept = vec![graph.constant(c)];
                    for &(b, n) in &factors {
                        let b = self.expanded(graph, b);
                        kept.push(graph.powi(b, n));
                    }
                    let kept = graph.product(&kept);
                    return unexpanded(graph, kept);
                }
                for factor in &powers {
                    product = self.multiply(&product, factor);
                }
                self.contract(graph, product)
            }
            Node::Func(f, a) => {
                let a = self.expanded(graph, a);
                let r = graph.func(f, a);
                self.atom_or_poly(graph, r)
            }
            Node::Pow(a, b) => {
                let a = self.expanded(graph, a);
                let b = self.expanded(graph, b);
                let r = graph.pow(a, b);
                self.atom_or_poly(graph, r)
            }
        }
    }

    /// A function or power node just built from simplified operands: an atom itself, or (when
    /// a rule rewrote it: a negated argument, an exact value) the polynomial of what it became.
    fn atom_or_poly(&mut self, graph: &mut Graph, r: ExprId) -> Poly {
        match graph.node(r) {
            Node::Func(..) | Node::Pow(..) | Node::Undefined => Poly::atom(r),
            _ => (*self.poly(graph, r)).clone(),
        }
    }

    /// `b^n` for an integer n: multiplied out for a positive n, an atom (with the content of
    /// the sum split off) for a negative one unless b is a single term.
    fn power(&mut self, graph: &mut Graph, b: ExprId, n: i64) -> Poly {
        let base = self.poly(graph, b);
        if let [(m, c)] = base.0.as_slice() {
            return match c.pow(n) {
                Some(c) => Poly(vec![(
                    m.iter()
                        .map(|&(a, e)| (a, e * n))
                        .filter(|t| t.1 != 0)
                        .collect(),
                    c,
                )]),
                None => Poly::atom(graph.undefined()),
            };
        }
        let terms = u32::try_from(n)
            .ok()
            .filter(|&n| n as usize <= MAX_SUM_FACTORS as usize)
            .and_then(|n| base.len().checked_pow(n))
            .filter(|&t| t <= MAX_TERMS);
        if terms.is_some() {
            let mut result = Poly::constant(Rational::ONE);
            for _ in 0..n {
                result = self.multiply(&result, &base);
            }
            return result;
        }
        let b = self.expanded(graph, b);
        let kept = graph.powi(b, n);
        unexpanded(graph, kept)
    }

    /// The expanded product (its callers bound its length by [`MAX_TERMS`]).
    fn multiply(&self, a: &Poly, b: &Poly) -> Poly {
        let mut map = FxHashMap::default();
        for (m, c) in &a.0 {
            for (n, d) in &b.0 {
                add_into(&mut map, times(m, n), *c * *d);
            }
        }
        Poly::from_map(map)
    }

    /// The node of a polynomial. A term takes the latest origin of its atoms, so that terms
    /// merged from several expressions keep pointing at the one that made them grow.
    fn node(&mut self, graph: &mut Graph, p: &Poly) -> ExprId {
        let outer = graph.current_origin();
        let mut items = Vec::with_capacity(p.len());
        for (m, c) in &p.0 {
            let origin = m.iter().map(|&(a, _)| graph.origin(a)).max();
            graph.set_origin(origin.unwrap_or(outer));
            let mut factors = Vec::with_capacity(m.len() + 1);
            factors.push(graph.constant(*c));
            for &(a, e) in m {
                factors.push(graph.powi(a, e));
            }
            items.push(graph.product(&factors));
        }
        graph.set_origin(outer);
        graph.sum(&items)
    }

    /// Applies the angle-sum contractions until none applies.
    fn contract(&mut self, graph: &mut Graph, mut p: Poly) -> Poly {
        while let Some(next) = self.contract_once(graph, &p) {
            p = next;
        }
        p
    }

    /// One pass of pairwise contractions, or `None` if no pair contracts.
    fn contract_once(&mut self, graph: &mut Graph, p: &Poly) -> Option<Poly> {
        if p.len() < 2 {
            return None;
        }
        let index: FxHashMap<&Monomial, usize> =
            p.0.iter().enumerate().map(|(i, (m, _))| (m, i)).collect();
        let mut used = vec![false; p.len()];
        let mut added: Vec<(Monomial, Rational, Poly)> = Vec::new();
        for (i, (m, c)) in p.0.iter().enumerate() {
            if used[i] {
                continue;
            }
            let trig: Vec<(usize, Func, ExprId)> = m
                .iter()
                .enumerate()
                .filter_map(|(k, &(a, e))| match graph.node(a) {
                    Node::Func(f @ (Func::Sin | Func::Cos), arg)
                        if e > 0 && is_angle(graph, *arg) =>
                    {
                        Some((k, *f, *arg))
                    }
                    _ => None,
                })
                .collect();
            if trig.len() > MAX_TRIG_FACTORS {
                continue;
            }
            'pairs: for (x, &(ka, fa, a)) in trig.iter().enumerate() {
                for &(kb, fb, b) in &trig[x..] {
                    if ka == kb && m[ka].1 < 2 {
                        continue;
                    }
                    let Some(partner) = swapped(graph, m, ka, kb) else {
                        continue;
                    };
                    if partner == *m {
                        continue;
                    }
                    let Some(&j) = index.get(&partner) else {
                        continue;
                    };
                    if used[j] {
                        continue;
                    }
                    let Some((f, arg, k)) = contraction(graph, (fa, a), (fb, b), *c, p.0[j].1)
                    else {
                        continue;
                    };
                    used[i] = true;
                    used[j] = true;
                    let rest = without(m, ka, kb);
                    let arg = self.expanded(graph, arg);
                    let r = graph.func(f, arg);
                    let value = self.atom_or_poly(graph, r);
                    added.push((rest, k, value));
                    break 'pairs;
                }
            }
        }
        if added.is_empty() {
            return None;
        }
        let mut map = FxHashMap::default();
        for (i, (m, c)) in p.0.iter().enumerate() {
            if !used[i] {
                add_into(&mut map, m.clone(), *c);
            }
        }
        for (rest, k, value) in added {
            for (m, c) in &value.0 {
                add_into(&mut map, times(&rest, m), k * *c);
            }
        }
        Some(Poly::from_map(map))
    }
}

/// Whether an argument is an angle: a linear combination of symbols (and π) with a
/// constant. Only sines and cosines of angles are contracted: the sum or difference of two
/// angles is an angle again, no longer than they are, while contracting functions of other
/// expressions (`sin(sin x)`) would make new and longer arguments without end.
fn is_angle(graph: &Graph, arg: ExprId) -> bool {
    let atom = |id: ExprId| matches!(graph.node(id), Node::Symbol(_) | Node::Pi);
    match graph.node(arg) {
        Node::Symbol(_) | Node::Pi => true,
        Node::Add(_, terms) => terms.iter().all(|&(_, t)| atom(t)),
        Node::Mul(_, factors) => match factors.as_slice() {
            [(t, 1)] => atom(*t) || is_angle(graph, *t),
            _ => false,
        },
        _ => false,
    }
}

/// A product kept as it is (its expansion would be too long), as a single term.
fn unexpanded(graph: &Graph, kept: ExprId) -> Poly {
    match graph.node(kept) {
        Node::Const(c) => Poly::constant(*c),
        Node::Mul(c, factors) => Poly(vec![(factors.clone(), *c)]),
        _ => Poly::atom(kept),
    }
}

/// The monomial with the trigonometric factors at `ka` and `kb` (the same one, squared,
/// when equal) each turned into its sibling (sin ↔ cos); `None` if a sibling is not in the
/// graph, so that no term can hold it.
fn swapped(graph: &Graph, m: &Monomial, ka: usize, kb: usize) -> Option<Monomial> {
    let sibling = |graph: &Graph, id: ExprId| -> Option<ExprId> {
        let Node::Func(f, arg) = graph.node(id).clone() else {
            return None;
        };
        let other = if f == Func::Sin { Func::Cos } else { Func::Sin };
        graph.find_func(other, arg)
    };
    let mut out: Monomial = Vec::with_capacity(m.len() + 2);
    let mut extra = Vec::new();
    for (k, &(a, e)) in m.iter().enumerate() {
        let taken = i64::from(k == ka) + i64::from(k == kb);
        if taken > 0 {
            extra.push((sibling(graph, a)?, taken));
        }
        if e - taken != 0 {
            out.push((a, e - taken));
        }
    }
    let mut result = out;
    for (s, n) in extra {
        result = times(&result, &vec![(s, n)]);
    }
    Some(result)
}

/// The monomial without one power of the factors at `ka` and `kb`.
fn without(m: &Monomial, ka: usize, kb: usize) -> Monomial {
    m.iter()
        .enumerate()
        .filter_map(|(k, &(a, e))| {
            let e = e - i64::from(k == ka) - i64::from(k == kb);
            (e != 0).then_some((a, e))
        })
        .collect()
}

/// The contraction of c·f(A)·g(B)·X with its sibling term k·f'(A)·g'(B)·X (sin ↔ cos in
/// both): the function, its argument and its coefficient, or `None` unless k = ±c.
fn contraction(
    graph: &mut Graph,
    (fa, a): (Func, ExprId),
    (fb, b): (Func, ExprId),
    c: Rational,
    k: Rational,
) -> Option<(Func, ExprId, Rational)> {
    let same = k == c;
    if !same && k != -c {
        return None;
    }
    Some(match (fa, fb) {
        // sin A sin B with cos A cos B: cos(A − B) when the signs agree, else cos(A + B).
        (Func::Sin, Func::Sin) => {
            if same {
                (Func::Cos, graph.sub(a, b), c)
            } else {
                (Func::Cos, graph.add(a, b), k)
            }
        }
        (Func::Cos, Func::Cos) => {
            if same {
                (Func::Cos, graph.sub(a, b), c)
            } else {
                (Func::Cos, graph.add(a, b), c)
            }
        }
        // sin A cos B with cos A sin B: sin(A + B) when the signs agree, else sin(A − B).
        (Func::Sin, Func::Cos) => {
            if same {
                (Func::Sin, graph.add(a, b), c)
            } else {
                (Func::Sin, graph.sub(a, b), c)
            }
        }
        (Func::Cos, Func::Sin) => {
            if same {
                (Func::Sin, graph.add(b, a), c)
            } else {
                (Func::Sin, graph.sub(b, a), c)
            }
        }
        _ => return None,
    })
}
