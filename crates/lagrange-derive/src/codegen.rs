//! Rust source for the equations of a variant, and the registry of all models.
//!
//! Each function evaluates a set of root expressions. Nodes of the DAG that are used more
//! than once become `let` bindings, emitted once in topological (= id) order; the rest are
//! inlined, unless a statement would nest too deep (see `MAX_STATEMENT_DEPTH`). Where both
//! the sine and the cosine of one argument are needed they come from one `sin_cos` call. The
//! text is formatted with `prettyplease` and is the same for the same spec.

use crate::expr::{ExprId, Func, Graph, Node, Rational, SymbolId, rational_to_f64};
use crate::mechanics::Equations;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use rustc_hash::{FxHashMap as HashMap, FxHashSet};
use syn::{BinOp, Expr, Pat, Stmt};

/// How a symbol is read from the function's inputs: `theta = _q[2]`.
struct Input {
    symbol: SymbolId,
    array: &'static str,
    index: usize,
}

/// How strongly an expression binds: 1 sum, 2 product or negation, 3 atom.
///
/// Expressions are built as `syn` syntax trees, not token streams: re-parsing thousands of
/// generated operators was most of the generation time.
fn strength(e: &Expr) -> u8 {
    match e {
        Expr::Binary(b) if matches!(b.op, BinOp::Add(_) | BinOp::Sub(_)) => 1,
        Expr::Binary(_) | Expr::Unary(_) => 2,
        _ => 3,
    }
}

/// The expression, parenthesized if it binds weaker than `needed`.
fn at_least(e: Expr, needed: u8) -> Expr {
    if strength(&e) >= needed {
        e
    } else {
        Expr::Paren(syn::ExprParen {
            attrs: Vec::new(),
            paren_token: Default::default(),
            expr: Box::new(e),
        })
    }
}

fn path(name: &Ident) -> Expr {
    Expr::Path(syn::ExprPath {
        attrs: Vec::new(),
        qself: None,
        path: name.clone().into(),
    })
}

fn binary(left: Expr, op: BinOp, right: Expr) -> Expr {
    Expr::Binary(syn::ExprBinary {
        attrs: Vec::new(),
        left: Box::new(left),
        op,
        right: Box::new(right),
    })
}

/// Applies `f` to the leading factor of a product (`a` in `a * b / c`) or to an atom, so that
/// the result reads, and rounds, like the product written out left to right: `-2.0 * x * y`.
fn on_leading_factor(e: Expr, f: impl FnOnce(Expr) -> Expr) -> Expr {
    match e {
        Expr::Binary(mut b) if matches!(b.op, BinOp::Mul(_) | BinOp::Div(_)) => {
            let leading = std::mem::replace(&mut *b.left, Expr::Verbatim(TokenStream::new()));
            *b.left = on_leading_factor(leading, f);
            Expr::Binary(b)
        }
        e => f(e),
    }
}

/// −e of a product or an atom (exact in floating point, whichever factor carries the sign).
fn negate(e: Expr) -> Expr {
    on_leading_factor(e, |lead| {
        Expr::Unary(syn::ExprUnary {
            attrs: Vec::new(),
            op: syn::UnOp::Neg(Default::default()),
            expr: Box::new(at_least(lead, 3)),
        })
    })
}

/// c·e of a product or an atom, written `c * e`.
fn scale(c: Expr, e: Expr) -> Expr {
    on_leading_factor(e, |lead| binary(c, BinOp::Mul(Default::default()), lead))
}

fn method_call(receiver: Expr, method: &str, args: Vec<Expr>) -> Expr {
    Expr::MethodCall(syn::ExprMethodCall {
        attrs: Vec::new(),
        receiver: Box::new(receiver),
        dot_token: Default::default(),
        method: Ident::new(method, Span::call_site()),
        turbofish: None,
        paren_token: Default::default(),
        args: args.into_iter().collect(),
    })
}

fn number(x: f64) -> Expr {
    Expr::Lit(syn::ExprLit {
        attrs: Vec::new(),
        lit: syn::Lit::new(Literal::f64_unsuffixed(x)),
    })
}

/// `array[i][j]...`
fn element(array: &str, indices: &[usize]) -> Expr {
    let mut e = path(&Ident::new(array, Span::call_site()));
    for &i in indices {
        e = Expr::Index(syn::ExprIndex {
            attrs: Vec::new(),
            expr: Box::new(e),
            bracket_token: Default::default(),
            index: Box::new(Expr::Lit(syn::ExprLit {
                attrs: Vec::new(),
                lit: syn::Lit::new(Literal::usize_unsuffixed(i)),
            })),
        });
    }
    e
}

fn pattern(name: &Ident) -> Pat {
    Pat::Ident(syn::PatIdent {
        attrs: Vec::new(),
        by_ref: None,
        mutability: None,
        ident: name.clone(),
        subpat: None,
    })
}

fn let_statement(pat: Pat, value: Expr) -> Stmt {
    Stmt::Local(syn::Local {
        attrs: Vec::new(),
        let_token: Default::default(),
        modifiers: Default::default(),
        pat,
        init: Some(syn::LocalInit {
            eq_token: Default::default(),
            expr: Box::new(value),
            diverge: None,
        }),
        semi_token: Default::default(),
    })
}

fn assign_statement(place: Expr, value: Expr) -> Stmt {
    let assign = Expr::Assign(syn::ExprAssign {
        attrs: Vec::new(),
        left: Box::new(place),
        eq_token: Default::default(),
        right: Box::new(value),
    });
    Stmt::Expr(assign, Some(Default::default()))
}

/// The statements that evaluate a set of roots: the required ones, and those that assign the
/// optional roots (see `BlockWriter::block`).
struct Body {
    required: Vec<Stmt>,
    optional: Vec<Stmt>,
}

/// The deepest syntax one statement may have, as a bound on its depth (see [`Piece`]): below
/// half of it every subexpression is written inline, past it a part is bound to a `let`
/// first. It bounds the recursion of `prettyplease`, of rustc and of dropping the syntax
/// trees, which a long sum (written `a + b + c`, each `+` one level deeper) or a deeply nested
/// expression would otherwise carry as deep as it is long. The equations of the paper's models
/// and of the templates up to 16 modes stay below it, and come out as they did without it.
const MAX_STATEMENT_DEPTH: usize = 256;

/// Rendered syntax with an upper bound on its depth, carried along as it is built: measuring
/// the syntax tree would be a recursion as deep as the tree.
struct Piece {
    expr: Expr,
    depth: usize,
}

impl Piece {
    fn new(expr: Expr, depth: usize) -> Piece {
        Piece { expr, depth }
    }

    /// The syntax, parenthesized if it binds weaker than `needed`.
    fn at_least(self, needed: u8) -> Piece {
        Piece::new(at_least(self.expr, needed), self.depth + 1)
    }

    /// `f` applied to the syntax, which it makes `extra` levels deeper at most.
    fn map(self, extra: usize, f: impl FnOnce(Expr) -> Expr) -> Piece {
        Piece::new(f(self.expr), self.depth + extra)
    }

    /// `self op right`.
    fn binary(self, op: BinOp, right: Piece) -> Piece {
        let depth = self.depth.max(right.depth) + 1;
        Piece::new(binary(self.expr, op, right.expr), depth)
    }
}

/// Emits the body that evaluates `roots` and stores root k into the place `place(k)`.
struct BlockWriter<'g> {
    graph: &'g Graph,
    names: HashMap<ExprId, Ident>,
    /// How many `_t` names have been given.
    counter: usize,
    /// `let` statements made while rendering the statement that comes next.
    pending: Vec<Stmt>,
}

impl<'g> BlockWriter<'g> {
    /// The roots from index `optional_from` on are assigned by separate statements, which the
    /// caller wraps (in `if let Some(x) = x`, say) so that computing them is optional; the
    /// shared subexpressions of all roots come first.
    fn block(
        graph: &'g Graph,
        inputs: &[Input],
        roots: &[ExprId],
        place: impl Fn(usize) -> Expr,
        optional_from: usize,
    ) -> Body {
        let mut writer = BlockWriter {
            graph,
            names: HashMap::default(),
            counter: 0,
            pending: Vec::new(),
        };
        let reachable = graph.reachable(roots);
        let mut uses: HashMap<ExprId, usize> = HashMap::default();
        for &id in &reachable {
            for child in graph.children(id) {
                *uses.entry(child).or_default() += 1;
            }
        }
        for &r in roots {
            *uses.entry(r).or_default() += 1;
        }
        let mut required = Vec::new();
        // Inputs that are used.
        let used: FxHashSet<SymbolId> = reachable
            .iter()
            .filter_map(|&id| match graph.node(id) {
                Node::Symbol(s) => Some(*s),
                _ => None,
            })
            .collect();
        for input in inputs.iter().filter(|i| used.contains(&i.symbol)) {
            let name = format_ident!("{}", graph.symbol_name(input.symbol));
            required.push(let_statement(
                pattern(&name),
                element(input.array, &[input.index]),
            ));
            let id = reachable
                .iter()
                .copied()
                .find(|&id| graph.node(id) == &Node::Symbol(input.symbol))
                .expect("used symbol is reachable");
            writer.names.insert(id, name);
        }
        // Sines and cosines of the same argument, computed together.
        let mut trig: HashMap<ExprId, (Option<ExprId>, Option<ExprId>)> = HashMap::default();
        for &id in &reachable {
            match graph.node(id) {
                Node::Func(Func::Sin, a) => trig.entry(*a).or_default().0 = Some(id),
                Node::Func(Func::Cos, a) => trig.entry(*a).or_default().1 = Some(id),
                _ => {}
            }
        }
        let mut paired: HashMap<ExprId, (ExprId, ExprId)> = HashMap::default();
        for &(s, c) in trig.values() {
            if let (Some(s), Some(c)) = (s, c) {
                // Emitted where the first of the two would be.
                paired.insert(s.min(c), (s, c));
            }
        }
        let in_pair: FxHashSet<ExprId> = paired.values().flat_map(|&(s, c)| [s, c]).collect();
        for &id in &reachable {
            if writer.names.contains_key(&id) {
                continue;
            }
            if let Some(&(s, c)) = paired.get(&id) {
                let Node::Func(_, arg) = graph.node(s) else {
                    unreachable!("paired nodes are sines")
                };
                let receiver = writer.render(*arg).at_least(3);
                let (ns, nc) = (writer.fresh(), writer.fresh());
                let pair = Pat::Tuple(syn::PatTuple {
                    attrs: Vec::new(),
                    paren_token: Default::default(),
                    elems: [pattern(&ns), pattern(&nc)].into_iter().collect(),
                });
                required.append(&mut writer.pending);
                required.push(let_statement(
                    pair,
                    method_call(receiver.expr, "sin_cos", Vec::new()),
                ));
                writer.names.insert(s, ns);
                writer.names.insert(c, nc);
                continue;
            }
            let is_leaf = matches!(graph.node(id), Node::Const(_) | Node::Symbol(_) | Node::Pi);
            if uses.get(&id).copied().unwrap_or(0) >= 2 && !is_leaf && !in_pair.contains(&id) {
                let value = writer.render(id);
                let name = writer.fresh();
                required.append(&mut writer.pending);
                required.push(let_statement(pattern(&name), value.expr));
                writer.names.insert(id, name);
            }
        }
        let mut optional = Vec::new();
        for (k, &r) in roots.iter().enumerate() {
            let value = writer.render(r);
            let statements = if k < optional_from {
                &mut required
            } else {
                &mut optional
            };
            statements.append(&mut writer.pending);
            statements.push(assign_statement(place(k), value.expr));
        }
        Body { required, optional }
    }

    /// A new name for a `let`: `_t1`, `_t2`, ...
    fn fresh(&mut self) -> Ident {
        self.counter += 1;
        format_ident!("_t{}", self.counter)
    }

    /// `piece`, or, when it is deeper than half of [`MAX_STATEMENT_DEPTH`], the name of a
    /// `let` that computes it, so that what is built from it stays below the bound. The
    /// operations and their order stay the same, except that a coefficient written onto the
    /// leading factor of a product (`2.0 * x * y`) then multiplies the bound part as a whole.
    fn shallow(&mut self, piece: Piece) -> Piece {
        if piece.depth <= MAX_STATEMENT_DEPTH / 2 {
            return piece;
        }
        let name = self.fresh();
        self.pending.push(let_statement(pattern(&name), piece.expr));
        Piece::new(path(&name), 1)
    }

    /// The expression of a node, at most half of [`MAX_STATEMENT_DEPTH`] deep.
    fn render(&mut self, id: ExprId) -> Piece {
        if let Some(name) = self.names.get(&id) {
            return Piece::new(path(name), 1);
        }
        let g = self.graph;
        let piece = match g.node(id) {
            Node::Const(c) => Piece::new(constant(c), 2),
            Node::Symbol(s) => Piece::new(path(&format_ident!("{}", g.symbol_name(*s))), 1),
            Node::Pi => Piece::new(syn::parse_quote!(::core::f64::consts::PI), 1),
            Node::Undefined => Piece::new(syn::parse_quote!(f64::NAN), 1),
            Node::Func(f, a) => self
                .render(*a)
                .at_least(3)
                .map(1, |receiver| method_call(receiver, f.name(), Vec::new())),
            Node::Pow(a, b) => {
                let receiver = self.render(*a).at_least(3);
                let exponent = self.render(*b);
                let depth = receiver.depth.max(exponent.depth) + 1;
                Piece::new(
                    method_call(receiver.expr, "powf", vec![exponent.expr]),
                    depth,
                )
            }
            Node::Mul(c, factors) => self.product(c, factors),
            Node::Add(c, terms) => self.sum(c, terms),
        };
        self.shallow(piece)
    }

    /// `c + Σ wᵢ·tᵢ`, written left to right.
    fn sum(&mut self, c: &Rational, terms: &[(Rational, ExprId)]) -> Piece {
        let mut sum: Option<Piece> = None;
        for (w, t) in terms {
            let magnitude = w.abs();
            let term = self.render(*t).at_least(2);
            let term = if magnitude.is_one() {
                term
            } else {
                term.map(2, |term| scale(literal(&magnitude), term))
            };
            let next = match sum {
                None if w.is_negative() => term.map(2, negate),
                None => term,
                Some(s) if w.is_negative() => s.binary(BinOp::Sub(Default::default()), term),
                Some(s) => s.binary(BinOp::Add(Default::default()), term),
            };
            sum = Some(self.shallow(next));
        }
        let sum = sum.expect("a sum has terms");
        let constant = Piece::new(literal(&c.abs()), 1);
        if c.is_zero() {
            sum
        } else if c.is_negative() {
            sum.binary(BinOp::Sub(Default::default()), constant)
        } else {
            sum.binary(BinOp::Add(Default::default()), constant)
        }
    }

    fn power(&mut self, base: ExprId, n: i64) -> Piece {
        let b = self.render(base);
        if n == 1 {
            return b;
        }
        let n = Expr::Lit(syn::ExprLit {
            attrs: Vec::new(),
            lit: syn::Lit::new(Literal::i32_unsuffixed(n as i32)),
        });
        b.at_least(3)
            .map(1, |receiver| method_call(receiver, "powi", vec![n]))
    }

    /// `first` times the product of `factors` (each a power), written left to right.
    fn factors(
        &mut self,
        first: Option<Piece>,
        factors: &[(ExprId, i64)],
        needed: u8,
    ) -> Option<Piece> {
        let mut product = first;
        for &(b, n) in factors {
            let factor = self.power(b, n).at_least(needed);
            let next = match product {
                None => factor,
                Some(p) => p.binary(BinOp::Mul(Default::default()), factor),
            };
            product = Some(self.shallow(next));
        }
        product
    }

    fn product(&mut self, c: &Rational, factors: &[(ExprId, i64)]) -> Piece {
        let magnitude = c.abs();
        let numerator: Vec<(ExprId, i64)> =
            factors.iter().copied().filter(|(_, n)| *n > 0).collect();
        let denominator: Vec<(ExprId, i64)> = factors
            .iter()
            .filter(|(_, n)| *n < 0)
            .map(|&(b, n)| (b, -n))
            .collect();
        if magnitude.is_one() && denominator.is_empty() && numerator.len() == 1 {
            // A single factor: `x`, `x.powi(3)` or `-x`.
            let (b, n) = numerator[0];
            let r = self.power(b, n);
            return if c.is_negative() { r.map(2, negate) } else { r };
        }
        let coefficient = (!magnitude.is_one() || numerator.is_empty())
            .then(|| Piece::new(literal(&magnitude), 1));
        let mut product = self
            .factors(coefficient, &numerator, 2)
            .expect("a product has a factor or a coefficient");
        if !denominator.is_empty() {
            let single = denominator.len() == 1;
            let den = self
                .factors(None, &denominator, if single { 3 } else { 2 })
                .expect("a denominator has factors")
                .at_least(3);
            product = product.binary(BinOp::Div(Default::default()), den);
        }
        if c.is_negative() {
            product.map(2, negate)
        } else {
            product
        }
    }
}

/// What is known at generation time about an entry of the mass matrix during elimination.
#[derive(Clone, Copy, PartialEq)]
enum Structure {
    Zero,
    One,
    General,
}

/// Straight-line LU factorization of the mass matrix without pivoting, skipping the operations
/// that its structure makes trivial (zero entries, unit pivots). A mass matrix is symmetric
/// positive definite up to the positive row scales, so elimination without pivoting is stable;
/// a pivot below 1e-14 of its diagonal entry makes the function return false, and the caller
/// then uses a pivoted factorization.
#[allow(clippy::needless_range_loop)] // indices are the matrix positions written into the code
fn factor_body(eq: &Equations) -> (Vec<Stmt>, Vec<Vec<Structure>>) {
    let g = &eq.graph;
    let n = eq.nq();
    let mut structure: Vec<Vec<Structure>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let e = eq.mass[i * n + j];
                    match g.as_const(e) {
                        Some(c) if c.is_zero() => Structure::Zero,
                        Some(c) if c.is_one() => Structure::One,
                        _ => Structure::General,
                    }
                })
                .collect()
        })
        .collect();
    // Built as syntax trees: for many coordinates these are most of the generated lines,
    // and parsing them back from tokens was most of the emission time.
    let lu = |i: usize, j: usize| element("_lu", &[i, j]);
    let inv = |k: usize| element("_inv", &[k]);
    let mut statements: Vec<Stmt> = vec![syn::parse_quote!(*_lu = *_mass;)];
    for k in 0..n {
        match structure[k][k] {
            Structure::Zero => {
                return (
                    vec![
                        syn::parse_quote!(let _ = (_mass, _lu, _inv);),
                        Stmt::Expr(syn::parse_quote!(false), None),
                    ],
                    structure,
                );
            }
            Structure::One => statements.push(assign_statement(inv(k), number(1.0))),
            Structure::General => {
                let kk = Literal::usize_unsuffixed(k);
                statements.push(syn::parse_quote! {
                    if !(_lu[#kk][#kk].abs() > 1e-14 * _mass[#kk][#kk].abs()) {
                        return false;
                    }
                });
                statements.push(assign_statement(
                    inv(k),
                    binary(number(1.0), BinOp::Div(Default::default()), lu(k, k)),
                ));
            }
        }
        for i in k + 1..n {
            if structure[i][k] == Structure::Zero {
                continue;
            }
            if structure[k][k] != Structure::One {
                statements.push(compound(
                    lu(i, k),
                    BinOp::MulAssign(Default::default()),
                    inv(k),
                ));
            }
            for j in k + 1..n {
                if structure[k][j] == Structure::Zero {
                    continue;
                }
                let product = binary(lu(i, k), BinOp::Mul(Default::default()), lu(k, j));
                statements.push(compound(
                    lu(i, j),
                    BinOp::SubAssign(Default::default()),
                    product,
                ));
                structure[i][j] = Structure::General;
            }
        }
    }
    statements.push(Stmt::Expr(syn::parse_quote!(true), None));
    (statements, structure)
}

/// `place op= value;`
fn compound(place: Expr, op: BinOp, value: Expr) -> Stmt {
    Stmt::Expr(binary(place, op, value), Some(Default::default()))
}

/// Forward and back substitution with the factors of `factor_mass`, skipping the entries that
/// are structurally zero and the unit pivots. `columns` selects the form that solves for
/// several right-hand sides at once (`_x[i][c]`) instead of one vector (`_x[i]`).
fn solve_body(structure: &[Vec<Structure>], columns: bool) -> Vec<Stmt> {
    let n = structure.len();
    let index = Literal::usize_unsuffixed;
    let x = |i: usize| -> Expr {
        let i = index(i);
        if columns {
            syn::parse_quote!(_x[#i][_c])
        } else {
            syn::parse_quote!(_x[#i])
        }
    };
    // Row i in one assignment: `_x[i] - _lu[i][k] * _x[k] - …` over the structurally nonzero
    // k, times the pivot's inverse unless the pivot is one. The forward pass takes the rows
    // down, the back pass up.
    let forward = (0..n).map(|i| (i, (0..i).collect::<Vec<_>>(), false));
    let back = (0..n).rev().map(|i| (i, (i + 1..n).collect(), true));
    let mut statements: Vec<Stmt> = vec![syn::parse_quote!(let _ = (_lu, _inv);)];
    for (i, ks, pivot) in forward.chain(back) {
        let ks: Vec<usize> = ks
            .into_iter()
            .filter(|&k| structure[i][k] != Structure::Zero)
            .collect();
        let scale = pivot && structure[i][i] != Structure::One;
        if ks.is_empty() && !scale {
            continue;
        }
        let (row, place) = (index(i), x(i));
        let mut value = place.clone();
        let updated = !ks.is_empty();
        for k in ks {
            let (column, xk) = (index(k), x(k));
            value = syn::parse_quote!(#value - _lu[#row][#column] * #xk);
        }
        if scale && updated {
            value = syn::parse_quote!((#value) * _inv[#row]);
        } else if scale {
            value = syn::parse_quote!(#value * _inv[#row]);
        }
        let assignment: Stmt = syn::parse_quote!(#place = #value;);
        // The columns form: one loop over the columns per row. A loop per update was most of
        // the compilation of a large model (docs/performance.md, "Several slosh modes"); the
        // arithmetic, and so every bit of the result, is the same.
        statements.push(if columns {
            syn::parse_quote!(for _c in 0..C { #assignment })
        } else {
            assignment
        });
    }
    statements
}

fn literal(r: &Rational) -> Expr {
    number(rational_to_f64(r))
}

fn constant(c: &Rational) -> Expr {
    let lit = literal(&c.abs());
    if c.is_negative() { negate(lit) } else { lit }
}

fn doc(text: &str) -> TokenStream {
    let lines: Vec<TokenStream> = text
        .lines()
        .map(|l| {
            let l = format!(" {l}");
            quote!(#[doc = #l])
        })
        .collect();
    quote!(#(#lines)*)
}

/// The source of the functions of one variant: `mass_forcing`, `factor_mass`, the residual Jacobians,
/// `energies`, `generalized_forces` and `derived_parameters`, over fixed-size arrays.
pub fn functions_source(eq: &Equations) -> String {
    let eq = &crate::factor::for_code(eq);
    let g = &eq.graph;
    let nq = eq.nq();
    let np = eq.np();
    let nd = eq.derived.len();
    let nq_lit = Literal::usize_unsuffixed(nq);
    let np_lit = Literal::usize_unsuffixed(np);
    let nd_lit = Literal::usize_unsuffixed(nd);
    let positions: Vec<Input> = eq
        .coordinates
        .iter()
        .enumerate()
        .map(|(i, c)| Input {
            symbol: c.position,
            array: "_q",
            index: i,
        })
        .collect();
    let velocities: Vec<Input> = eq
        .coordinates
        .iter()
        .enumerate()
        .map(|(i, c)| Input {
            symbol: c.velocity,
            array: "_v",
            index: i,
        })
        .collect();
    let accelerations: Vec<Input> = eq
        .coordinates
        .iter()
        .enumerate()
        .map(|(i, c)| Input {
            symbol: c.acceleration,
            array: "_a",
            index: i,
        })
        .collect();
    let parameters: Vec<Input> = eq
        .parameter_symbols
        .iter()
        .enumerate()
        .map(|(i, &s)| Input {
            symbol: s,
            array: "_p",
            index: i,
        })
        .collect();
    let state_inputs = || -> Vec<Input> {
        positions
            .iter()
            .chain(&velocities)
            .chain(&parameters)
            .map(|i| Input {
                symbol: i.symbol,
                array: i.array,
                index: i.index,
            })
            .collect()
    };
    let all_inputs: Vec<Input> = positions
        .iter()
        .chain(&velocities)
        .chain(&accelerations)
        .chain(&parameters)
        .map(|i| Input {
            symbol: i.symbol,
            array: i.array,
            index: i.index,
        })
        .collect();

    let coordinate_list = eq
        .coordinates
        .iter()
        .map(|c| c.name.as_str())
        .collect::<Vec<_>>()
        .join(", ");
    let parameter_list = eq
        .parameters
        .iter()
        .map(|p| p.name.text.as_str())
        .collect::<Vec<_>>()
        .join(", ");
    let header = doc(&format!(
        "Equations of `{}` (parameter set `{}`), generated from its Lagrangian.\n\n\
         Coordinates `q` = [{coordinate_list}], velocities `v` = q̇, accelerations `a` = q̈;\n\
         parameters `p` = [{parameter_list}].",
        eq.model_name, eq.variant
    ));

    let mut mf_roots = eq.mass.clone();
    mf_roots.extend(&eq.forcing);
    let mf_body = BlockWriter::block(
        g,
        &state_inputs(),
        &mf_roots,
        |k| {
            if k < nq * nq {
                element("_mass", &[k / nq, k % nq])
            } else {
                element("_forcing", &[k - nq * nq])
            }
        },
        mf_roots.len(),
    );

    let mut rj_roots = eq.residual_q.clone();
    rj_roots.extend(&eq.residual_v);
    rj_roots.extend(&eq.residual_p);
    let rj_body = BlockWriter::block(
        g,
        &all_inputs,
        &rj_roots,
        |k| {
            let (array, k, cols) = match k / (nq * nq) {
                0 => ("_rq", k, nq),
                1 => ("_rv", k - nq * nq, nq),
                _ => ("_rp", k - 2 * nq * nq, np),
            };
            element(array, &[k / cols, k % cols])
        },
        2 * nq * nq,
    );

    let energy_roots: Vec<ExprId> = [eq.kinetic, eq.potential, Some(eq.energy)]
        .iter()
        .flatten()
        .copied()
        .collect();
    let has_tv = eq.kinetic.is_some();
    let energy_body = BlockWriter::block(
        g,
        &state_inputs(),
        &energy_roots,
        |k| element("_energies", &[if has_tv { k } else { 2 }]),
        energy_roots.len(),
    );

    let q_body = BlockWriter::block(
        g,
        &state_inputs(),
        &eq.generalized_forces,
        |k| element("_out", &[k]),
        eq.generalized_forces.len(),
    );

    let derived_roots: Vec<ExprId> = eq.derived.iter().map(|(_, e)| *e).collect();
    let d_body = BlockWriter::block(
        g,
        &parameters,
        &derived_roots,
        |k| element("_out", &[k]),
        derived_roots.len(),
    );

    let base_inputs: Vec<Input> = eq
        .base_symbols
        .iter()
        .enumerate()
        .map(|(i, &s)| Input {
            symbol: s,
            array: "_b",
            index: i,
        })
        .collect();
    let from_base_body = BlockWriter::block(
        g,
        &base_inputs,
        &eq.from_base,
        |k| element("_out", &[k]),
        eq.from_base.len(),
    );
    let has_from_base = !eq.from_base.is_empty();

    let (factor, structure) = factor_body(eq);
    let solve_vector = solve_body(&structure, false);
    let solve_columns = solve_body(&structure, true);
    let tokens = quote! {
        #header
        ///
        /// Numbers of coordinates, parameters and derived parameters.
        pub const NQ: usize = #nq_lit;
        pub const NP: usize = #np_lit;
        pub const ND: usize = #nd_lit;

        /// The mass matrix M(q) and the forcing F(q, q̇) of the equations M q̈ = F.
        #[inline]
        pub fn mass_forcing(
            _q: &[f64; #nq_lit],
            _v: &[f64; #nq_lit],
            _p: &[f64; #np_lit],
            _mass: &mut [[f64; #nq_lit]; #nq_lit],
            _forcing: &mut [f64; #nq_lit],
        ) {
            mass_forcing_body!();
        }

        /// LU factors of the mass matrix without pivoting (L below the diagonal with unit
        /// diagonal, U on and above it, and the reciprocals of U's diagonal), skipping what
        /// the structure of M makes trivial. False if a pivot is too small: then factor with
        /// pivoting instead.
        #[inline]
        pub fn factor_mass(
            _mass: &[[f64; #nq_lit]; #nq_lit],
            _lu: &mut [[f64; #nq_lit]; #nq_lit],
            _inv: &mut [f64; #nq_lit],
        ) -> bool {
            factor_body!();
        }

        /// q̈ = M⁻¹F in one pass (M, F, the structured factorization and the solve inlined
        /// together); false if the factorization needs pivoting.
        pub fn accelerations(
            _q: &[f64; #nq_lit],
            _v: &[f64; #nq_lit],
            _p: &[f64; #np_lit],
            _a: &mut [f64; #nq_lit],
        ) -> bool {
            let mut _mass = [[0.0; #nq_lit]; #nq_lit];
            mass_forcing(_q, _v, _p, &mut _mass, _a);
            let mut _lu = [[0.0; #nq_lit]; #nq_lit];
            let mut _inv = [0.0; #nq_lit];
            if !factor_mass(&_mass, &mut _lu, &mut _inv) {
                return false;
            }
            solve_mass(&_lu, &_inv, _a);
            true
        }

        /// Solves M x = b in place with the factors of `factor_mass`.
        #[inline]
        pub fn solve_mass(_lu: &[[f64; #nq_lit]; #nq_lit], _inv: &[f64; #nq_lit], _x: &mut [f64; #nq_lit]) {
            solve_vector_body!();
        }

        /// Solves M X = B in place for C right-hand sides with the factors of `factor_mass`.
        pub fn solve_mass_columns<const C: usize>(
            _lu: &[[f64; #nq_lit]; #nq_lit],
            _inv: &[f64; #nq_lit],
            _x: &mut [[f64; C]; #nq_lit],
        ) {
            solve_columns_body!();
        }

        /// Derivatives of the residual R = F − M q̈ with respect to q and q̇ and, if `_rp` is
        /// given, p, at the given q̈. At q̈ = M⁻¹F: ∂q̈/∂q = M⁻¹ ∂R/∂q, ∂q̈/∂q̇ = M⁻¹ ∂R/∂q̇ and
        /// ∂q̈/∂p = M⁻¹ ∂R/∂p (the (∂M/∂p)·q̈ term included).
        pub fn residual_jacobians(
            _q: &[f64; #nq_lit],
            _v: &[f64; #nq_lit],
            _a: &[f64; #nq_lit],
            _p: &[f64; #np_lit],
            _rq: &mut [[f64; #nq_lit]; #nq_lit],
            _rv: &mut [[f64; #nq_lit]; #nq_lit],
            _rp: Option<&mut [[f64; #np_lit]; #nq_lit]>,
        ) {
            residual_body!();
            if let Some(_rp) = _rp {
                residual_parameter_body!();
            }
        }

        /// Kinetic energy T, potential energy V (NaN when the spec gives only L) and the
        /// Jacobi integral Σ q̇ ∂L/∂q̇ − L.
        pub fn energies(_q: &[f64; #nq_lit], _v: &[f64; #nq_lit], _p: &[f64; #np_lit]) -> [f64; 3] {
            let mut _energies = [f64::NAN; 3];
            energies_body!();
            _energies
        }

        /// The generalized forces Q(q, q̇) (unscaled), whose power Σ Qᵢ q̇ᵢ changes the energy.
        pub fn generalized_forces(
            _q: &[f64; #nq_lit],
            _v: &[f64; #nq_lit],
            _p: &[f64; #np_lit],
            _out: &mut [f64; #nq_lit],
        ) {
            generalized_forces_body!();
        }

        /// This parameter set from the model's own parameters `_b` (in the order of the base
        /// variant), written to `_out`; false when the spec gives no such conversion.
        pub fn from_base(_b: &[f64], _out: &mut [f64]) -> bool {
            from_base_body!();
            #has_from_base
        }

        /// Derived parameters of this parameter set, from the parameters.
        pub fn derived_parameters(_p: &[f64; #np_lit]) -> [f64; #nd_lit] {
            let mut _out = [0.0; #nd_lit];
            derived_parameters_body!();
            _out
        }
    };
    let mut file: syn::File = syn::parse2(tokens).expect("generated code is valid Rust");
    let mut bodies: HashMap<String, Vec<Stmt>> = HashMap::default();
    bodies.insert("mass_forcing_body".into(), mf_body.required);
    bodies.insert("residual_body".into(), rj_body.required);
    bodies.insert("residual_parameter_body".into(), rj_body.optional);
    bodies.insert("energies_body".into(), energy_body.required);
    bodies.insert("generalized_forces_body".into(), q_body.required);
    bodies.insert("derived_parameters_body".into(), d_body.required);
    bodies.insert("from_base_body".into(), from_base_body.required);
    bodies.insert("factor_body".into(), factor);
    bodies.insert("solve_vector_body".into(), solve_vector);
    bodies.insert("solve_columns_body".into(), solve_columns);
    for item in &mut file.items {
        if let syn::Item::Fn(f) = item {
            splice(&mut f.block.stmts, &mut bodies);
        }
    }
    assert!(bodies.is_empty(), "every body has its place");
    prettyplease::unparse(&file)
}

/// Replaces each marker statement `name!();` by the statements `bodies[name]`, also inside
/// `if` blocks.
fn splice(statements: &mut Vec<Stmt>, bodies: &mut HashMap<String, Vec<Stmt>>) {
    for statement in std::mem::take(statements) {
        match statement {
            Stmt::Macro(m) if m.mac.path.get_ident().is_some() => {
                let name = m.mac.path.get_ident().expect("checked").to_string();
                match bodies.remove(&name) {
                    Some(body) => statements.extend(body),
                    None => statements.push(Stmt::Macro(m)),
                }
            }
            Stmt::Expr(Expr::If(mut e), semi) => {
                splice(&mut e.then_branch.stmts, bodies);
                statements.push(Stmt::Expr(Expr::If(e), semi));
            }
            other => statements.push(other),
        }
    }
}

fn format_tokens(tokens: TokenStream) -> String {
    let file: syn::File = syn::parse2(tokens).expect("generated code is valid Rust");
    prettyplease::unparse(&file)
}

/// The folder, in the output folder, of the files generated for each model; the registry
/// (`models.rs`) is beside it, so that no model's file can be the registry.
pub const MODELS_FOLDER: &str = "models";

/// The name of the registry file in the output folder.
pub const REGISTRY_FILE: &str = "models.rs";

/// Where a variant's functions go, relative to the output folder: `models/<model>.rs`, the
/// model's name as it is (`models/slosh_vehicle.dimensional.rs`). Spec and variant names
/// contain no `.`, so that distinct models have distinct files.
pub fn functions_file_name(eq: &Equations) -> String {
    format!("{MODELS_FOLDER}/{}.rs", eq.model_name)
}

/// Where a variant's tapes go ([`crate::model_tapes`]): `models/<model>.tapes`.
pub fn tapes_file_name(eq: &Equations) -> String {
    format!("{MODELS_FOLDER}/{}.tapes", eq.model_name)
}

/// Where the text of a spec goes: `models/<spec>.spec.toml`.
pub fn spec_copy_name(spec: &str) -> String {
    format!("{MODELS_FOLDER}/{spec}.spec.toml")
}

/// Where a variant's readable equations go: `models/<model>.equations.<extension>` (`txt`,
/// `tex`, `json`).
pub fn equations_file_name(eq: &Equations, extension: &str) -> String {
    format!("{MODELS_FOLDER}/{}.equations.{extension}", eq.model_name)
}

/// Where a generated model is in the registry (module path).
pub struct RegistryEntry<'a> {
    pub spec_name: &'a str,
    pub spec_file: &'a str,
    /// Where the spec's text is, relative to the output folder ([`spec_copy_name`]).
    pub spec_copy: String,
    pub equations: &'a Equations,
    pub functions_file: String,
    /// The readable equations as text, LaTeX and JSON.
    pub equations_files: [String; 3],
    /// The tapes of its higher derivatives ([`tapes_file_name`]).
    pub tapes_file: String,
}

/// The registry: a module per spec with a submodule per variant (the functions included from
/// their files, and a `MODEL` static describing them), and `MODELS`, every model in order.
/// `runtime` is the path of the module that defines `GeneratedModel`, `ModelInfo`, ...
pub fn registry_source(entries: &[RegistryEntry], runtime: &str) -> String {
    let rt: syn::Path = syn::parse_str(runtime).expect("runtime path is a Rust path");
    let mut specs: Vec<(&str, Vec<&RegistryEntry>)> = Vec::new();
    for e in entries {
        match specs.iter_mut().find(|(s, _)| *s == e.spec_name) {
            Some((_, list)) => list.push(e),
            None => specs.push((e.spec_name, vec![e])),
        }
    }
    let mut modules = Vec::new();
    let mut all = Vec::new();
    for (spec_name, variants) in &specs {
        let spec_ident = format_ident!("{}", spec_name);
        let mut inner = Vec::new();
        let (mut first, mut rest) = (Vec::new(), Vec::new());
        // The base variant (the spec's own parameters) is derived first.
        let base_model = variants[0].equations.model_name.clone();
        for e in variants {
            let eq = e.equations;
            let variant_ident = format_ident!("{}", eq.variant);
            let nq = Literal::usize_unsuffixed(eq.nq());
            let np = Literal::usize_unsuffixed(eq.np());
            let nd = Literal::usize_unsuffixed(eq.derived.len());
            let functions_file = format!("/{}", e.functions_file);
            let [equations_file, latex_file, json_file] =
                e.equations_files.clone().map(|f| format!("/{f}"));
            let name = &eq.model_name;
            let variant = &eq.variant;
            let spec_file = e.spec_file;
            let spec_copy = format!("/{}", e.spec_copy);
            let tapes_file = format!("/{}", e.tapes_file);
            let model_doc = &eq.doc;
            let coordinates = eq.coordinates.iter().map(|c| {
                let (n, d, u, ig) = (&c.name, &c.doc, &c.unit, c.ignorable);
                quote!(#rt::CoordinateInfo { name: #n, doc: #d, unit: #u, ignorable: #ig })
            });
            let parameters = eq.parameters.iter().map(|p| {
                let (n, d, u) = (&p.name.text, &p.doc, &p.unit);
                let default = float(p.default);
                let (min, max) = (float(p.range.min), float(p.range.max));
                let (mi, ma) = (p.range.min_inclusive, p.range.max_inclusive);
                let input = p.input;
                quote!(#rt::ParameterInfo {
                    name: #n, doc: #d, unit: #u, default: #default,
                    min: #min, min_inclusive: #mi, max: #max, max_inclusive: #ma,
                    input: #input,
                })
            });
            let derived = eq.derived.iter().map(|(d, _)| {
                let (n, doc, u, value) = (&d.name.text, &d.doc, &d.unit, &d.value.text);
                quote!(#rt::DerivedInfo { name: #n, doc: #doc, unit: #u, expression: #value })
            });
            let states = eq.state_names();
            let doc_attr = doc(&format!("`{}`: {}", eq.model_name, first_line(&eq.doc)));
            inner.push(quote! {
                #doc_attr
                pub mod #variant_ident {
                    include!(concat!(env!("OUT_DIR"), #functions_file));

                    /// This model, as the library and the command line see it.
                    pub static MODEL: #rt::GeneratedModel<#nq, #np, #nd> = #rt::GeneratedModel {
                        info: #rt::ModelInfo {
                            name: #name,
                            spec: #spec_name,
                            spec_file: #spec_file,
                            variant: #variant,
                            base: #base_model,
                            doc: #model_doc,
                            coordinates: &[#(#coordinates),*],
                            parameters: &[#(#parameters),*],
                            derived: &[#(#derived),*],
                            state_names: &[#(#states),*],
                            equations: include_str!(concat!(env!("OUT_DIR"), #equations_file)),
                            equations_latex: include_str!(concat!(env!("OUT_DIR"), #latex_file)),
                            equations_json: include_str!(concat!(env!("OUT_DIR"), #json_file)),
                            source: include_str!(concat!(env!("OUT_DIR"), #functions_file)),
                            spec_text: include_str!(concat!(env!("OUT_DIR"), #spec_copy)),
                        },
                        mass_forcing,
                        accelerations,
                        factor_mass,
                        solve_mass,
                        solve_mass_states: solve_mass_columns::<#nq>,
                        solve_mass_parameters: solve_mass_columns::<#np>,
                        residual_jacobians,
                        energies,
                        generalized_forces,
                        derived_parameters,
                        from_base,
                        tapes: include_bytes!(concat!(env!("OUT_DIR"), #tapes_file)),
                        higher: ::std::sync::OnceLock::new(),
                    };
                }
            });
            let model_ref = quote!(&#spec_ident::#variant_ident::MODEL);
            // The variant named like the spec comes first.
            if eq.model_name == *spec_name {
                first.push(model_ref);
            } else {
                rest.push(model_ref);
            }
        }
        all.append(&mut first);
        all.append(&mut rest);
        let spec_doc = doc(&format!("Models generated from `{spec_name}.toml`."));
        modules.push(quote! {
            #spec_doc
            pub mod #spec_ident {
                #(#inner)*
            }
        });
    }
    let tokens = quote! {
        #(#modules)*

        /// Every generated model, the default variant of each spec first.
        pub static MODELS: &[&dyn #rt::Model] = &[#(#all),*];
    };
    format_tokens(tokens)
}

fn first_line(text: &str) -> &str {
    text.lines().next().unwrap_or("")
}

fn float(x: f64) -> TokenStream {
    if x == f64::INFINITY {
        quote!(f64::INFINITY)
    } else if x == f64::NEG_INFINITY {
        quote!(f64::NEG_INFINITY)
    } else {
        let lit = Literal::f64_unsuffixed(x);
        if x < 0.0 {
            let lit = Literal::f64_unsuffixed(-x);
            quote!(-#lit)
        } else {
            quote!(#lit)
        }
    }
}
