//! A hash-consed expression DAG with canonical sums and products.
//!
//! Every node lives once in an arena ([`Graph`]) and is named by an [`ExprId`]; building an
//! expression that already exists returns the existing id, so structural equality is id equality
//! and shared subexpressions are shared nodes. Sums and products are kept canonical: flattened,
//! sorted by id, with exact rational coefficients and integer exponents collected, constants
//! folded. A child is always created before its parent, so ids are a topological order.

pub use crate::rational::Rational;
use indexmap::IndexSet;
use rustc_hash::{FxBuildHasher, FxHashMap};
use std::collections::HashMap;

/// Index of a node in a [`Graph`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct ExprId(u32);

impl ExprId {
    /// Position of the node in the arena (also its topological rank).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Index of a symbol in a [`Graph`]'s symbol table.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct SymbolId(pub u32);

/// Elementary functions of one argument.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Func {
    Sin,
    Cos,
    Tan,
    Exp,
    Ln,
    Sqrt,
}

impl Func {
    /// Every function, in a fixed order (a function's index in it is its code in
    /// [`crate::model_tapes`]).
    pub const ALL: [Func; 6] = [
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Exp,
        Func::Ln,
        Func::Sqrt,
    ];

    /// The Rust method name (`x.sin()`), also used when printing.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Sqrt => "sqrt",
        }
    }

    /// Looks a function up by any of its accepted spellings.
    pub fn from_name(name: &str) -> Option<Func> {
        Some(match name {
            "sin" => Func::Sin,
            "cos" => Func::Cos,
            "tan" => Func::Tan,
            "exp" => Func::Exp,
            "ln" | "log" => Func::Ln,
            "sqrt" => Func::Sqrt,
            _ => return None,
        })
    }

    fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Sqrt => x.sqrt(),
        }
    }
}

/// One node of the DAG.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// An exact rational constant.
    Const(Rational),
    /// A named symbol (coordinate, velocity, parameter, ...).
    Symbol(SymbolId),
    /// π, kept symbolic so that it prints and differentiates exactly.
    Pi,
    /// `constant + Σ cᵢ·termᵢ`: terms sorted by id, no term is a constant, a sum or a product
    /// with a coefficient other than one; every cᵢ is non-zero.
    Add(Rational, Vec<(Rational, ExprId)>),
    /// `coefficient · Π baseᵢ^expᵢ`: bases sorted by id, no base is a constant or a product;
    /// every expᵢ is a non-zero integer.
    Mul(Rational, Vec<(ExprId, i64)>),
    /// An elementary function of one argument.
    Func(Func, ExprId),
    /// `base^exponent` for an exponent that is not an integer constant.
    Pow(ExprId, ExprId),
    /// The result of an undefined operation (division by an exact zero).
    Undefined,
}

/// Bounds on what a graph may hold. Expressions can grow much faster than the text that
/// describes them (the product rule turns a product of n factors into n products of n
/// factors), so a graph refuses to grow past its budget rather than exhaust memory, and
/// bounds the depth of its nodes so that the recursions over them cannot exhaust the stack.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// The largest [`Graph::size`].
    pub size: usize,
    /// The largest depth of a node (a leaf has depth 1).
    pub depth: usize,
}

impl Budget {
    /// The budget of a new graph: a size of two million (the generator then holds about
    /// 40 MB; the 12-mode template needs 29 000, the 500 nested calls of `tests/limits.rs`
    /// 890 000) and a depth of 4 000,
    /// four times what a written expression may have ([`crate::parse::MAX_DEPTH`]), so that
    /// derivatives have room.
    pub const DEFAULT: Budget = Budget {
        size: 2_000_000,
        depth: 4 * crate::parse::MAX_DEPTH,
    };
}

impl Default for Budget {
    fn default() -> Budget {
        Budget::DEFAULT
    }
}

/// Which bound of its [`Budget`] a graph reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exhaustion {
    /// [`Graph::size`] passed [`Budget::size`].
    Size,
    /// A node deeper than [`Budget::depth`] was made.
    Depth,
}

/// The largest integer exponent a product keeps: the generated code raises to `i32` powers,
/// and no physical expression needs more.
pub const MAX_EXPONENT: i64 = i32::MAX as i64;

/// The arena of nodes, the symbol table and the derivative cache.
#[derive(Default, Debug, Clone)]
pub struct Graph {
    /// The nodes; a node's position in the set is its id.
    nodes: IndexSet<Node, FxBuildHasher>,
    /// The depth of each node, by id.
    depths: Vec<u32>,
    /// Σ over the nodes of 1 + their number of operands.
    size: usize,
    budget: Budget,
    /// Set when the budget ran out: from then on no node is created (see `intern`).
    exhausted: Option<Exhaustion>,
    /// The origin of each node, by id, and the one new nodes get (see [`Graph::set_origin`]).
    origins: Vec<u32>,
    origin: u32,
    /// The origin of the node that exhausted the budget.
    exhausted_origin: Option<u32>,
    symbols: Vec<String>,
    symbol_index: HashMap<String, SymbolId>,
    derivatives: FxHashMap<(ExprId, SymbolId), ExprId>,
    /// Set when an exact coefficient overflowed: every result since is suspect.
    overflowed: bool,
}

fn rational(n: i64) -> Rational {
    Rational::integer(n)
}

/// The `f64` nearest to a rational.
pub fn rational_to_f64(r: &Rational) -> f64 {
    r.to_f64()
}

impl Graph {
    /// An empty graph with the default budget.
    pub fn new() -> Graph {
        Graph::default()
    }

    /// An empty graph with its own budget.
    pub fn with_budget(budget: Budget) -> Graph {
        Graph {
            budget,
            ..Graph::default()
        }
    }

    /// The measure of the graph its budget bounds: Σ over the nodes of 1 + their number of
    /// operands (terms, factors, arguments), proportional to the memory it holds.
    pub fn size(&self) -> usize {
        self.size
    }

    /// The bounds this graph keeps to.
    pub fn budget(&self) -> Budget {
        self.budget
    }

    /// The depth of a node: 1 for a leaf, else 1 + the largest depth of its operands.
    pub fn depth(&self, id: ExprId) -> usize {
        self.depths[id.index()] as usize
    }

    /// Labels the nodes created from now on with `origin` (a caller's number for, say, the
    /// expression of the spec being parsed); derivatives take the origin of what they
    /// differentiate. When the budget runs out, [`Graph::exhausted_origin`] tells where the
    /// growth came from.
    pub fn set_origin(&mut self, origin: u32) {
        self.origin = origin;
    }

    /// The origin new nodes get now (see [`Graph::set_origin`]).
    pub fn current_origin(&self) -> u32 {
        self.origin
    }

    /// The origin of a node (see [`Graph::set_origin`]).
    pub fn origin(&self, id: ExprId) -> u32 {
        self.origins[id.index()]
    }

    /// The origin of the node whose creation exhausted the budget.
    pub fn exhausted_origin(&self) -> Option<u32> {
        self.exhausted_origin
    }

    /// Which bound of the budget ran out, if one did. From then on every operation that would
    /// create a node gives the undefined value instead, so that a derivation that has grown
    /// too much finishes quickly; its results are meaningless and the caller reports the
    /// error.
    pub fn exhausted(&self) -> Option<Exhaustion> {
        self.exhausted
    }

    /// Number of nodes in the arena.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the arena holds no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind an id.
    pub fn node(&self, id: ExprId) -> &Node {
        &self.nodes[id.index()]
    }

    /// The id of a symbol, interning its name.
    pub fn symbol_id(&mut self, name: &str) -> SymbolId {
        if let Some(&id) = self.symbol_index.get(name) {
            return id;
        }
        let id = SymbolId(self.symbols.len() as u32);
        self.symbols.push(name.to_string());
        self.symbol_index.insert(name.to_string(), id);
        id
    }

    /// The name of a symbol.
    pub fn symbol_name(&self, id: SymbolId) -> &str {
        &self.symbols[id.0 as usize]
    }

    /// Number of interned symbols.
    pub fn symbol_count(&self) -> usize {
        self.symbols.len()
    }

    fn intern(&mut self, node: Node) -> ExprId {
        let overflow = match &node {
            Node::Const(c) => c.is_overflow(),
            Node::Add(c, terms) => c.is_overflow() || terms.iter().any(|(w, _)| w.is_overflow()),
            Node::Mul(c, _) => c.is_overflow(),
            _ => false,
        };
        self.overflowed |= overflow;
        if self.exhausted.is_some() {
            return match self.nodes.get_index_of(&node) {
                Some(index) => ExprId(index as u32),
                None => self.undefined_past_budget(),
            };
        }
        let (index, new) = self.nodes.insert_full(node);
        if new {
            self.account(index);
        }
        ExprId(index as u32)
    }

    /// Records the depth and size of a new node, and whether the budget has run out.
    fn account(&mut self, index: usize) {
        let (deepest, count) = self
            .operands(ExprId(index as u32))
            .fold((0, 0), |(deepest, count), child| {
                (deepest.max(self.depths[child.index()]), count + 1)
            });
        let depth = deepest + 1;
        self.depths.push(depth);
        self.origins.push(self.origin);
        self.size += 1 + count;
        if self.size > self.budget.size {
            self.exhausted = Some(Exhaustion::Size);
        } else if depth as usize > self.budget.depth {
            self.exhausted = Some(Exhaustion::Depth);
        }
        if self.exhausted.is_some() {
            self.exhausted_origin = Some(self.origin);
        }
    }

    /// The undefined value, created even past the budget: it is a single node.
    fn undefined_past_budget(&mut self) -> ExprId {
        let (index, new) = self.nodes.insert_full(Node::Undefined);
        if new {
            self.depths.push(1);
            self.origins.push(self.origin);
            self.size += 1;
        }
        ExprId(index as u32)
    }

    /// Whether an exact coefficient has overflowed 128 bits since the graph was made.
    pub fn overflowed(&self) -> bool {
        self.overflowed
    }

    // ----- leaves -------------------------------------------------------------------------

    /// A rational constant.
    pub fn constant(&mut self, value: Rational) -> ExprId {
        self.intern(Node::Const(value))
    }

    /// An integer constant.
    pub fn int(&mut self, value: i64) -> ExprId {
        self.constant(rational(value))
    }

    /// The symbol with this name.
    pub fn symbol(&mut self, name: &str) -> ExprId {
        let id = self.symbol_id(name);
        self.intern(Node::Symbol(id))
    }

    /// The node of an interned symbol.
    pub fn symbol_expr(&mut self, id: SymbolId) -> ExprId {
        self.intern(Node::Symbol(id))
    }

    /// π.
    pub fn pi(&mut self) -> ExprId {
        self.intern(Node::Pi)
    }

    /// The undefined value.
    pub fn undefined(&mut self) -> ExprId {
        self.intern(Node::Undefined)
    }

    /// The constant value of a node, if it is a constant.
    pub fn as_const(&self, id: ExprId) -> Option<&Rational> {
        match self.node(id) {
            Node::Const(c) => Some(c),
            _ => None,
        }
    }

    /// Whether a node is the exact constant zero.
    pub fn is_zero(&self, id: ExprId) -> bool {
        self.as_const(id).is_some_and(|c| c.is_zero())
    }

    fn is_undefined(&self, id: ExprId) -> bool {
        matches!(self.node(id), Node::Undefined)
    }

    // ----- sums -----------------------------------------------------------------------------

    /// `a + b`.
    pub fn add(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.sum(&[a, b])
    }

    /// `a - b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let minus_b = self.neg(b);
        self.sum(&[a, minus_b])
    }

    /// `-a`.
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        self.scale(&rational(-1), a)
    }

    /// The sum of several expressions.
    pub fn sum(&mut self, items: &[ExprId]) -> ExprId {
        let mut constant = Rational::ZERO;
        let mut terms: Vec<(Rational, ExprId)> = Vec::new();
        for &item in items {
            if self.is_undefined(item) {
                return item;
            }
            self.collect_term(&Rational::ONE, item, &mut constant, &mut terms);
        }
        self.make_sum(constant, terms)
    }

    /// `Σ cᵢ·eᵢ` with rational weights.
    pub fn linear_combination(&mut self, items: &[(Rational, ExprId)]) -> ExprId {
        let mut constant = Rational::ZERO;
        let mut terms = Vec::new();
        for (weight, item) in items {
            if self.is_undefined(*item) {
                return *item;
            }
            self.collect_term(weight, *item, &mut constant, &mut terms);
        }
        self.make_sum(constant, terms)
    }

    /// Adds `weight·item` to a sum under construction, flattening nested sums and splitting
    /// the coefficient off products.
    fn collect_term(
        &self,
        weight: &Rational,
        item: ExprId,
        constant: &mut Rational,
        terms: &mut Vec<(Rational, ExprId)>,
    ) {
        if weight.is_zero() {
            return;
        }
        match self.node(item) {
            Node::Const(c) => *constant += weight * c,
            Node::Add(c, inner) => {
                *constant += weight * c;
                for (w, t) in inner {
                    terms.push((weight * w, *t));
                }
            }
            // A scaled sum, `c·(a + b)`, is flattened like the sum itself.
            Node::Mul(c, factors) if matches!(factors.as_slice(), [(t, 1)] if matches!(self.node(*t), Node::Add(..))) =>
            {
                self.collect_term(&(weight * c), factors[0].0, constant, terms);
            }
            Node::Mul(c, factors) if !c.is_one() => {
                terms.push((weight * c, self.unit_product(factors)));
            }
            _ => terms.push((*weight, item)),
        }
    }

    /// The id of `Π bᵢ^eᵢ` (coefficient one) for the factors of an interned scaled product.
    fn unit_product(&self, factors: &[(ExprId, i64)]) -> ExprId {
        if let [(base, 1)] = factors {
            return *base;
        }
        // `make_product` interns the unit product before any scaled copy of it.
        let unit = Node::Mul(Rational::ONE, factors.to_vec());
        ExprId(
            self.nodes
                .get_index_of(&unit)
                .expect("interned before its scaled copies") as u32,
        )
    }

    fn make_sum(&mut self, constant: Rational, mut terms: Vec<(Rational, ExprId)>) -> ExprId {
        terms.sort_by_key(|(_, t)| *t);
        let mut merged: Vec<(Rational, ExprId)> = Vec::with_capacity(terms.len());
        for (w, t) in terms {
            match merged.last_mut() {
                Some((lw, lt)) if *lt == t => *lw += w,
                _ => merged.push((w, t)),
            }
        }
        merged.retain(|(w, _)| !w.is_zero());
        match (merged.len(), constant.is_zero()) {
            (0, _) => self.constant(constant),
            (1, true) => {
                let (w, t) = merged.pop().expect("one term");
                self.scale(&w, t)
            }
            _ => {
                // Keep sums primitive: the common factor of the coefficients, with the sign of
                // the first term, moves out (2a − 2b = 2·(a − b)), so that proportional sums
                // share one node.
                let content = sum_content(&constant, &merged);
                if content.is_one() {
                    return self.intern(Node::Add(constant, merged));
                }
                let inverse = content.recip();
                let primitive = Node::Add(
                    constant * inverse,
                    merged.into_iter().map(|(w, t)| (w * inverse, t)).collect(),
                );
                let primitive = self.intern(primitive);
                let c = self.constant(content);
                self.product(&[c, primitive])
            }
        }
    }

    // ----- products -----------------------------------------------------------------------

    /// `a · b`.
    pub fn mul(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.product(&[a, b])
    }

    /// `a / b`.
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let inv = self.powi(b, -1);
        self.product(&[a, inv])
    }

    /// `c · a` for a rational c.
    pub fn scale(&mut self, c: &Rational, a: ExprId) -> ExprId {
        if c.is_one() {
            return a;
        }
        let c = self.constant(*c);
        self.product(&[c, a])
    }

    /// The product of several expressions.
    pub fn product(&mut self, items: &[ExprId]) -> ExprId {
        let mut coefficient = Rational::ONE;
        let mut factors: Vec<(ExprId, i64)> = Vec::new();
        for &item in items {
            if self.is_undefined(item)
                || !self.collect_factor(item, 1, &mut coefficient, &mut factors)
            {
                return self.undefined();
            }
        }
        self.make_product(coefficient, factors)
    }

    /// Multiplies `item^exponent` into a product under construction; false when that is
    /// undefined (an exact zero to a negative power, or an exponent out of range).
    fn collect_factor(
        &mut self,
        item: ExprId,
        exponent: i64,
        coefficient: &mut Rational,
        factors: &mut Vec<(ExprId, i64)>,
    ) -> bool {
        let mut in_range = true;
        match self.node(item) {
            Node::Const(c) => match rational_pow(c, exponent) {
                Some(p) => *coefficient *= p,
                None => return false,
            },
            Node::Mul(c, inner) => {
                match rational_pow(c, exponent) {
                    Some(p) => *coefficient *= p,
                    None => return false,
                }
                for (b, e) in inner {
                    match e.checked_mul(exponent).filter(|e| e.abs() <= MAX_EXPONENT) {
                        Some(e) => factors.push((*b, e)),
                        None => in_range = false,
                    }
                }
            }
            _ => factors.push((item, exponent)),
        }
        if !in_range {
            // `x.powi(64).powi(64)...` or a chain of squarings would otherwise wrap around.
            self.overflowed = true;
        }
        in_range
    }

    fn make_product(&mut self, coefficient: Rational, mut factors: Vec<(ExprId, i64)>) -> ExprId {
        if coefficient.is_zero() {
            return self.int(0);
        }
        factors.sort_by_key(|(b, _)| *b);
        let mut merged: Vec<(ExprId, i64)> = Vec::with_capacity(factors.len());
        for (b, e) in factors {
            match merged.last_mut() {
                Some((lb, le)) if *lb == b => {
                    match le.checked_add(e).filter(|e| e.abs() <= MAX_EXPONENT) {
                        Some(sum) => *le = sum,
                        None => {
                            self.overflowed = true;
                            return self.undefined();
                        }
                    }
                }
                _ => merged.push((b, e)),
            }
        }
        merged.retain(|(_, e)| *e != 0);
        if merged.is_empty() {
            return self.constant(coefficient);
        }
        if merged.len() == 1 && merged[0].1 == 1 && coefficient.is_one() {
            return merged[0].0;
        }
        // Intern the unit product first so that sums can split the coefficient off.
        let unit = if merged.len() == 1 && merged[0].1 == 1 {
            merged[0].0
        } else {
            self.intern(Node::Mul(Rational::ONE, merged.clone()))
        };
        if coefficient.is_one() {
            unit
        } else {
            self.intern(Node::Mul(coefficient, merged))
        }
    }

    /// `a^n` for an integer n.
    pub fn powi(&mut self, a: ExprId, n: i64) -> ExprId {
        if self.is_undefined(a) {
            return a;
        }
        let mut coefficient = Rational::ONE;
        let mut factors = Vec::new();
        if !self.collect_factor(a, n, &mut coefficient, &mut factors) {
            return self.undefined();
        }
        self.make_product(coefficient, factors)
    }

    /// `a^b` for any exponent; integer constant exponents become products, one half a square root.
    pub fn pow(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let Some(e) = self.as_const(b) {
            if e.is_integer()
                && let Ok(n) = i64::try_from(e.numer())
            {
                return self.powi(a, n);
            }
            if *e == Rational::new(1, 2) {
                return self.func(Func::Sqrt, a);
            }
        }
        if self.is_undefined(a) || self.is_undefined(b) {
            return self.undefined();
        }
        self.intern(Node::Pow(a, b))
    }

    // ----- functions ------------------------------------------------------------------------

    /// `f(a)`, with exact values at the points where they are rational and the odd/even
    /// symmetries of sine, cosine and tangent applied to negated arguments.
    pub fn func(&mut self, f: Func, a: ExprId) -> ExprId {
        if self.is_undefined(a) {
            return a;
        }
        if let Some(c) = self.as_const(a) {
            let c = *c;
            match f {
                Func::Sin | Func::Tan if c.is_zero() => return self.int(0),
                Func::Cos | Func::Exp if c.is_zero() => return self.int(1),
                Func::Ln if c.is_one() => return self.int(0),
                Func::Ln if !c.is_positive() => return self.undefined(),
                Func::Sqrt if c.is_negative() => return self.undefined(),
                Func::Sqrt => {
                    if let Some(root) = exact_sqrt(&c) {
                        return self.constant(root);
                    }
                }
                _ => {}
            }
        }
        if let Some(negated) = self.negated(a) {
            match f {
                Func::Cos => return self.func(Func::Cos, negated),
                Func::Sin | Func::Tan => {
                    let inner = self.func(f, negated);
                    return self.neg(inner);
                }
                _ => {}
            }
        }
        match (f, self.node(a).clone()) {
            (Func::Exp, Node::Func(Func::Ln, inner)) => return inner,
            (Func::Ln, Node::Func(Func::Exp, inner)) => return inner,
            _ => {}
        }
        self.intern(Node::Func(f, a))
    }

    /// The node `f(a)` if the graph holds it, without creating it.
    pub fn find_func(&self, f: Func, a: ExprId) -> Option<ExprId> {
        self.nodes
            .get_index_of(&Node::Func(f, a))
            .map(|i| ExprId(i as u32))
    }

    /// If `a` is `-b` with b in canonical form (a product with a negative coefficient, or a sum
    /// whose first term has a negative coefficient and whose constant is not positive), returns b.
    fn negated(&mut self, a: ExprId) -> Option<ExprId> {
        match self.node(a).clone() {
            Node::Mul(c, _) if c.is_negative() => Some(self.neg(a)),
            Node::Add(c, terms) if !c.is_positive() && terms[0].0.is_negative() => {
                Some(self.neg(a))
            }
            _ => None,
        }
    }

    // ----- analysis -------------------------------------------------------------------------

    /// The ids of the direct children of a node.
    pub fn children(&self, id: ExprId) -> Vec<ExprId> {
        self.operands(id).collect()
    }

    /// The direct children of a node, without allocating.
    fn operands(&self, id: ExprId) -> impl Iterator<Item = ExprId> + '_ {
        let no_terms: &[(Rational, ExprId)] = &[];
        let no_factors: &[(ExprId, i64)] = &[];
        let (terms, factors, arguments) = match self.node(id) {
            Node::Const(_) | Node::Symbol(_) | Node::Pi | Node::Undefined => {
                (no_terms, no_factors, [None, None])
            }
            Node::Add(_, terms) => (terms.as_slice(), no_factors, [None, None]),
            Node::Mul(_, factors) => (no_terms, factors.as_slice(), [None, None]),
            Node::Func(_, a) => (no_terms, no_factors, [Some(*a), None]),
            Node::Pow(a, b) => (no_terms, no_factors, [Some(*a), Some(*b)]),
        };
        terms
            .iter()
            .map(|(_, t)| *t)
            .chain(factors.iter().map(|(b, _)| *b))
            .chain(arguments.into_iter().flatten())
    }

    /// Every node reachable from the roots, in increasing id (= topological) order.
    pub fn reachable(&self, roots: &[ExprId]) -> Vec<ExprId> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<ExprId> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            stack.extend(self.operands(id));
        }
        (0..self.nodes.len())
            .filter(|&i| seen[i])
            .map(|i| ExprId(i as u32))
            .collect()
    }

    /// The symbols an expression depends on, sorted.
    pub fn free_symbols(&self, roots: &[ExprId]) -> Vec<SymbolId> {
        let mut symbols: Vec<SymbolId> = self
            .reachable(roots)
            .into_iter()
            .filter_map(|id| match self.node(id) {
                Node::Symbol(s) => Some(*s),
                _ => None,
            })
            .collect();
        symbols.sort();
        symbols.dedup();
        symbols
    }

    /// Whether an expression contains the undefined value.
    pub fn contains_undefined(&self, root: ExprId) -> bool {
        self.reachable(&[root])
            .into_iter()
            .any(|id| self.is_undefined(id))
    }

    // ----- calculus ---------------------------------------------------------------------------

    /// The partial derivative ∂e/∂s, memoized.
    pub fn diff(&mut self, e: ExprId, s: SymbolId) -> ExprId {
        if let Some(&d) = self.derivatives.get(&(e, s)) {
            return d;
        }
        if self.exhausted.is_some() {
            // Meaningless now (see `exhausted`): stop rather than walk the rest.
            return self.undefined_past_budget();
        }
        let outer = std::mem::replace(&mut self.origin, self.origins[e.index()]);
        let d = self.derivative(e, s);
        self.origin = outer;
        self.derivatives.insert((e, s), d);
        d
    }

    /// ∂e/∂s by the rules of differentiation, through [`Graph::diff`] for the operands.
    fn derivative(&mut self, e: ExprId, s: SymbolId) -> ExprId {
        match self.node(e).clone() {
            Node::Const(_) | Node::Pi => self.int(0),
            Node::Undefined => e,
            Node::Symbol(t) => self.int(if t == s { 1 } else { 0 }),
            Node::Add(_, terms) => {
                let parts: Vec<(Rational, ExprId)> =
                    terms.iter().map(|(w, t)| (*w, self.diff(*t, s))).collect();
                self.linear_combination(&parts)
            }
            Node::Mul(c, factors) => {
                // d(c Π bᵢ^eᵢ) = Σ eᵢ · (c Π bⱼ^eⱼ) · bᵢ⁻¹ · dbᵢ
                let mut parts = Vec::new();
                for &(b, exponent) in &factors {
                    let db = self.diff(b, s);
                    if self.is_zero(db) {
                        continue;
                    }
                    let inv = self.powi(b, -1);
                    let term = self.product(&[e, inv, db]);
                    parts.push((rational(exponent), term));
                }
                let _ = c;
                self.linear_combination(&parts)
            }
            Node::Func(f, a) => {
                let da = self.diff(a, s);
                if self.is_zero(da) {
                    self.int(0)
                } else {
                    let outer = match f {
                        Func::Sin => self.func(Func::Cos, a),
                        Func::Cos => {
                            let sin = self.func(Func::Sin, a);
                            self.neg(sin)
                        }
                        Func::Tan => {
                            let cos = self.func(Func::Cos, a);
                            self.powi(cos, -2)
                        }
                        Func::Exp => e,
                        Func::Ln => self.powi(a, -1),
                        Func::Sqrt => {
                            let inv = self.powi(e, -1);
                            self.scale(&Rational::new(1, 2), inv)
                        }
                    };
                    self.mul(outer, da)
                }
            }
            Node::Pow(a, b) => {
                // d(a^b) = a^b (b' ln a + b a'/a), and b a^(b−1) a' for a constant b, which is
                // also defined at a = 0 (x^4 has the derivative 0 there, not 0/0).
                let da = self.diff(a, s);
                let db = self.diff(b, s);
                if self.is_zero(db) {
                    let one = self.int(1);
                    let lowered = self.sub(b, one);
                    let power = self.pow(a, lowered);
                    return self.product(&[b, power, da]);
                }
                let ln_a = self.func(Func::Ln, a);
                let first = self.mul(db, ln_a);
                let inv_a = self.powi(a, -1);
                let second = self.product(&[b, da, inv_a]);
                let inner = self.add(first, second);
                self.mul(e, inner)
            }
        }
    }

    /// Replaces symbols by expressions everywhere in `e`; `cache` may be shared between calls
    /// that use the same substitution.
    pub fn substitute(
        &mut self,
        e: ExprId,
        map: &HashMap<SymbolId, ExprId>,
        cache: &mut HashMap<ExprId, ExprId>,
    ) -> ExprId {
        if let Some(&r) = cache.get(&e) {
            return r;
        }
        let result = match self.node(e).clone() {
            Node::Const(_) | Node::Pi | Node::Undefined => e,
            Node::Symbol(s) => map.get(&s).copied().unwrap_or(e),
            Node::Add(c, terms) => {
                let mut parts = vec![(Rational::ONE, self.constant(c))];
                for (w, t) in terms {
                    parts.push((w, self.substitute(t, map, cache)));
                }
                self.linear_combination(&parts)
            }
            Node::Mul(c, factors) => {
                let mut items = vec![self.constant(c)];
                for (b, n) in factors {
                    let b = self.substitute(b, map, cache);
                    items.push(self.powi(b, n));
                }
                self.product(&items)
            }
            Node::Func(f, a) => {
                let a = self.substitute(a, map, cache);
                self.func(f, a)
            }
            Node::Pow(a, b) => {
                let a = self.substitute(a, map, cache);
                let b = self.substitute(b, map, cache);
                self.pow(a, b)
            }
        };
        cache.insert(e, result);
        result
    }

    /// `factor · e`, distributing over the terms of a top-level sum so that a factor such as
    /// `1/eps` cancels against the `eps` in each term.
    pub fn scale_distributed(&mut self, factor: ExprId, e: ExprId) -> ExprId {
        match self.node(e).clone() {
            Node::Add(c, terms) => {
                let mut items = Vec::with_capacity(terms.len() + 1);
                let constant = self.constant(c);
                items.push(self.mul(factor, constant));
                for (w, t) in terms {
                    let scaled = self.scale(&w, t);
                    items.push(self.scale_distributed(factor, scaled));
                }
                self.sum(&items)
            }
            Node::Mul(c, factors) if matches!(factors.as_slice(), [(t, 1)] if matches!(self.node(*t), Node::Add(..))) =>
            {
                let inner = self.scale_distributed(factor, factors[0].0);
                self.scale(&c, inner)
            }
            _ => self.mul(factor, e),
        }
    }

    /// Evaluates expressions with symbol values indexed by [`SymbolId`]; unknown symbols are NaN.
    pub fn eval(&self, roots: &[ExprId], symbols: &[f64]) -> Vec<f64> {
        let order = self.reachable(roots);
        let mut value: HashMap<ExprId, f64> = HashMap::with_capacity(order.len());
        for id in order {
            let v = match self.node(id) {
                Node::Const(c) => rational_to_f64(c),
                Node::Symbol(s) => symbols.get(s.0 as usize).copied().unwrap_or(f64::NAN),
                Node::Pi => std::f64::consts::PI,
                Node::Undefined => f64::NAN,
                Node::Add(c, terms) => terms.iter().fold(rational_to_f64(c), |acc, (w, t)| {
                    acc + rational_to_f64(w) * value[t]
                }),
                Node::Mul(c, factors) => factors.iter().fold(rational_to_f64(c), |acc, (b, n)| {
                    acc * value[b].powi(*n as i32)
                }),
                Node::Func(f, a) => f.apply(value[a]),
                Node::Pow(a, b) => value[a].powf(value[b]),
            };
            value.insert(id, v);
        }
        roots.iter().map(|r| value[r]).collect()
    }
}

/// `c^n` for an integer n; `None` for zero to a negative power.
fn rational_pow(c: &Rational, n: i64) -> Option<Rational> {
    c.pow(n)
}

/// The greatest common divisor of the coefficients and the constant of a sum (as a positive
/// rational), signed like the first term's coefficient.
fn sum_content(constant: &Rational, terms: &[(Rational, ExprId)]) -> Rational {
    let content = terms
        .iter()
        .map(|(w, _)| *w)
        .fold(*constant, |g, w| g.gcd(w));
    if terms[0].0.is_negative() {
        -content
    } else {
        content
    }
}

fn exact_sqrt(c: &Rational) -> Option<Rational> {
    let root = |n: i128| -> Option<i128> {
        let r = (n as f64).sqrt().round() as i128;
        (r.checked_mul(r) == Some(n)).then_some(r)
    };
    Some(Rational::new(root(c.numer())?, root(c.denom())?))
}
