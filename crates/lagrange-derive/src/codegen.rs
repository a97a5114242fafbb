//! Rust source for the equations of a variant, and the registry of all models.
//!
//! Each function evaluates a set of root expressions. Nodes of the DAG that are used more
//! than once become `let` bindings, emitted once in topological (= id) order; the rest are
//! inlined. Where both the sine and the cosine of one argument are needed they come from one
//! `sin_cos` call. The text is formatted with `prettyplease` and is the same for the same spec.

use crate::expr::{ExprId, Func, Graph, Node, Rational, SymbolId, rational_to_f64};
use crate::mechanics::Equations;
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use rustc_hash::{FxHashMap as HashMap, FxHashSet};

/// How a symbol is read from the function's inputs: `theta = _q[2]`.
struct Input {
    symbol: SymbolId,
    array: &'static str,
    index: usize,
}

/// Rendered expression with its binding strength: 1 sum, 2 product or negation, 3 atom.
struct Rendered {
    tokens: TokenStream,
    strength: u8,
}

impl Rendered {
    fn atom(tokens: TokenStream) -> Rendered {
        Rendered {
            tokens,
            strength: 3,
        }
    }

    /// The tokens, parenthesized if they bind weaker than `needed`.
    fn at_least(self, needed: u8) -> TokenStream {
        if self.strength >= needed {
            self.tokens
        } else {
            let t = self.tokens;
            quote!((#t))
        }
    }
}

/// Emits the body that evaluates `roots` and hands each to `assign`.
struct BlockWriter<'g> {
    graph: &'g Graph,
    names: HashMap<ExprId, Ident>,
}

impl<'g> BlockWriter<'g> {
    fn block(
        graph: &'g Graph,
        inputs: &[Input],
        roots: &[ExprId],
        assign: impl Fn(usize, TokenStream) -> TokenStream,
    ) -> TokenStream {
        Self::block_with_tail(graph, inputs, roots, assign, None)
    }

    /// Like `block`, with the assignments of the roots from index `tail.0` on wrapped in the
    /// block opened by `tail.1` (such as `if let Some(x) = x`), so that they are optional.
    fn block_with_tail(
        graph: &'g Graph,
        inputs: &[Input],
        roots: &[ExprId],
        assign: impl Fn(usize, TokenStream) -> TokenStream,
        tail: Option<(usize, TokenStream)>,
    ) -> TokenStream {
        let mut writer = BlockWriter {
            graph,
            names: HashMap::default(),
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
        let mut statements = Vec::new();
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
            let array = format_ident!("{}", input.array);
            let index = Literal::usize_unsuffixed(input.index);
            statements.push(quote!(let #name = #array[#index];));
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
        let mut counter = 0usize;
        let mut fresh = || {
            counter += 1;
            format_ident!("_t{}", counter)
        };
        for &id in &reachable {
            if writer.names.contains_key(&id) {
                continue;
            }
            if let Some(&(s, c)) = paired.get(&id) {
                let Node::Func(_, arg) = graph.node(s) else {
                    unreachable!("paired nodes are sines")
                };
                let receiver = writer.render(*arg).at_least(3);
                let (ns, nc) = (fresh(), fresh());
                statements.push(quote!(let (#ns, #nc) = #receiver.sin_cos();));
                writer.names.insert(s, ns);
                writer.names.insert(c, nc);
                continue;
            }
            let is_leaf = matches!(graph.node(id), Node::Const(_) | Node::Symbol(_) | Node::Pi);
            if uses.get(&id).copied().unwrap_or(0) >= 2 && !is_leaf && !in_pair.contains(&id) {
                let value = writer.render(id).tokens;
                let name = fresh();
                statements.push(quote!(let #name = #value;));
                writer.names.insert(id, name);
            }
        }
        let split = tail.as_ref().map_or(roots.len(), |(from, _)| *from);
        for (k, &r) in roots.iter().enumerate().take(split) {
            let value = writer.render(r).tokens;
            statements.push(assign(k, value));
        }
        if let Some((from, opening)) = tail {
            let optional: Vec<TokenStream> = roots
                .iter()
                .enumerate()
                .skip(from)
                .map(|(k, &r)| assign(k, writer.render(r).tokens))
                .collect();
            statements.push(quote!(#opening { #(#optional)* }));
        }
        quote!(#(#statements)*)
    }

    fn render(&self, id: ExprId) -> Rendered {
        if let Some(name) = self.names.get(&id) {
            return Rendered::atom(quote!(#name));
        }
        let g = self.graph;
        match g.node(id) {
            Node::Const(c) => constant(c),
            Node::Symbol(s) => {
                let name = format_ident!("{}", g.symbol_name(*s));
                Rendered::atom(quote!(#name))
            }
            Node::Pi => Rendered::atom(quote!(::core::f64::consts::PI)),
            Node::Undefined => Rendered::atom(quote!(f64::NAN)),
            Node::Func(f, a) => {
                let receiver = self.render(*a).at_least(3);
                let method = format_ident!("{}", f.name());
                Rendered::atom(quote!(#receiver.#method()))
            }
            Node::Pow(a, b) => {
                let receiver = self.render(*a).at_least(3);
                let exponent = self.render(*b).tokens;
                Rendered::atom(quote!(#receiver.powf(#exponent)))
            }
            Node::Mul(c, factors) => self.product(c, factors),
            Node::Add(c, terms) => {
                let mut tokens = TokenStream::new();
                for (k, (w, t)) in terms.iter().enumerate() {
                    let magnitude = w.abs();
                    let term = if magnitude.is_one() {
                        self.render(*t).at_least(2)
                    } else {
                        let lit = literal(&magnitude);
                        let t = self.render(*t).at_least(2);
                        quote!(#lit * #t)
                    };
                    tokens.extend(match (k == 0, w.is_negative()) {
                        (true, false) => term,
                        (true, true) => quote!(-#term),
                        (false, false) => quote!(+ #term),
                        (false, true) => quote!(- #term),
                    });
                }
                if !c.is_zero() {
                    let lit = literal(&c.abs());
                    tokens.extend(if c.is_negative() {
                        quote!(- #lit)
                    } else {
                        quote!(+ #lit)
                    });
                }
                Rendered {
                    tokens,
                    strength: 1,
                }
            }
        }
    }

    fn power(&self, base: ExprId, n: i64) -> Rendered {
        let b = self.render(base);
        if n == 1 {
            return b;
        }
        let receiver = b.at_least(3);
        let n = Literal::i32_unsuffixed(n as i32);
        Rendered::atom(quote!(#receiver.powi(#n)))
    }

    fn product(&self, c: &Rational, factors: &[(ExprId, i64)]) -> Rendered {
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
            return if c.is_negative() {
                let t = r.at_least(3);
                Rendered {
                    tokens: quote!(-#t),
                    strength: 2,
                }
            } else {
                r
            };
        }
        let mut tokens = TokenStream::new();
        let mut first = true;
        if !magnitude.is_one() || numerator.is_empty() {
            tokens.extend(literal(&magnitude));
            first = false;
        }
        for (b, n) in numerator {
            if !first {
                tokens.extend(quote!(*));
            }
            tokens.extend(self.power(b, n).at_least(2));
            first = false;
        }
        if !denominator.is_empty() {
            let single = denominator.len() == 1;
            let mut den = TokenStream::new();
            for (k, (b, n)) in denominator.into_iter().enumerate() {
                if k > 0 {
                    den.extend(quote!(*));
                }
                den.extend(self.power(b, n).at_least(if single { 3 } else { 2 }));
            }
            tokens.extend(if single {
                quote!(/ #den)
            } else {
                quote!(/ (#den))
            });
        }
        if c.is_negative() {
            tokens = quote!(-(#tokens));
        }
        Rendered {
            tokens,
            strength: 2,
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
fn factor_body(eq: &Equations) -> (TokenStream, Vec<Vec<Structure>>) {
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
    let idx = |i: usize| Literal::usize_unsuffixed(i);
    let mut statements = vec![quote!(*_lu = *_mass;)];
    for k in 0..n {
        let kk = idx(k);
        match structure[k][k] {
            Structure::Zero => return (quote!(let _ = (_mass, _lu, _inv); false), structure),
            Structure::One => statements.push(quote!(_inv[#kk] = 1.0;)),
            Structure::General => statements.push(quote! {
                if !(_lu[#kk][#kk].abs() > 1e-14 * _mass[#kk][#kk].abs()) {
                    return false;
                }
                _inv[#kk] = 1.0 / _lu[#kk][#kk];
            }),
        }
        for i in k + 1..n {
            if structure[i][k] == Structure::Zero {
                continue;
            }
            let ii = idx(i);
            if structure[k][k] != Structure::One {
                statements.push(quote!(_lu[#ii][#kk] *= _inv[#kk];));
            }
            for j in k + 1..n {
                if structure[k][j] == Structure::Zero {
                    continue;
                }
                let jj = idx(j);
                statements.push(quote!(_lu[#ii][#jj] -= _lu[#ii][#kk] * _lu[#kk][#jj];));
                structure[i][j] = Structure::General;
            }
        }
    }
    (quote!(#(#statements)* true), structure)
}

/// Forward and back substitution with the factors of `factor_mass`, skipping the entries that
/// are structurally zero and the unit pivots. `columns` selects the form that solves for
/// several right-hand sides at once (`_x[i][c]`) instead of one vector (`_x[i]`).
#[allow(clippy::needless_range_loop)]
fn solve_body(structure: &[Vec<Structure>], columns: bool) -> TokenStream {
    let n = structure.len();
    let idx = |i: usize| Literal::usize_unsuffixed(i);
    let mut statements = Vec::new();
    let update = |i: usize, k: usize| {
        let (ii, kk) = (idx(i), idx(k));
        if columns {
            quote!(for _c in 0..C { _x[#ii][_c] -= _lu[#ii][#kk] * _x[#kk][_c]; })
        } else {
            quote!(_x[#ii] -= _lu[#ii][#kk] * _x[#kk];)
        }
    };
    for i in 0..n {
        for k in 0..i {
            if structure[i][k] != Structure::Zero {
                statements.push(update(i, k));
            }
        }
    }
    for i in (0..n).rev() {
        for k in i + 1..n {
            if structure[i][k] != Structure::Zero {
                statements.push(update(i, k));
            }
        }
        if structure[i][i] != Structure::One {
            let ii = idx(i);
            statements.push(if columns {
                quote!(for _c in 0..C { _x[#ii][_c] *= _inv[#ii]; })
            } else {
                quote!(_x[#ii] *= _inv[#ii];)
            });
        }
    }
    quote!(let _ = (_lu, _inv); #(#statements)*)
}

fn literal(r: &Rational) -> TokenStream {
    let lit = Literal::f64_unsuffixed(rational_to_f64(r));
    quote!(#lit)
}

fn constant(c: &Rational) -> Rendered {
    let lit = literal(&c.abs());
    if c.is_negative() {
        Rendered {
            tokens: quote!(-#lit),
            strength: 2,
        }
    } else {
        Rendered::atom(lit)
    }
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

    let matrix_assign = |name: &'static str, cols: usize| {
        move |k: usize, value: TokenStream| {
            let array = format_ident!("{}", name);
            let (i, j) = (
                Literal::usize_unsuffixed(k / cols),
                Literal::usize_unsuffixed(k % cols),
            );
            quote!(#array[#i][#j] = #value;)
        }
    };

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
    let mf_body = BlockWriter::block(g, &state_inputs(), &mf_roots, |k, value| {
        if k < nq * nq {
            matrix_assign("_mass", nq)(k, value)
        } else {
            let i = Literal::usize_unsuffixed(k - nq * nq);
            quote!(_forcing[#i] = #value;)
        }
    });

    let mut rj_roots = eq.residual_q.clone();
    rj_roots.extend(&eq.residual_v);
    rj_roots.extend(&eq.residual_p);
    let rj_body = BlockWriter::block_with_tail(
        g,
        &all_inputs,
        &rj_roots,
        |k, value| {
            if k < nq * nq {
                matrix_assign("_rq", nq)(k, value)
            } else if k < 2 * nq * nq {
                matrix_assign("_rv", nq)(k - nq * nq, value)
            } else {
                matrix_assign("_rp", np)(k - 2 * nq * nq, value)
            }
        },
        Some((2 * nq * nq, quote!(if let Some(_rp) = _rp))),
    );

    let energy_roots: Vec<ExprId> = [eq.kinetic, eq.potential, Some(eq.energy)]
        .iter()
        .flatten()
        .copied()
        .collect();
    let has_tv = eq.kinetic.is_some();
    let energy_body = BlockWriter::block(g, &state_inputs(), &energy_roots, |k, value| {
        let k = if has_tv { k } else { 2 };
        let k = Literal::usize_unsuffixed(k);
        quote!(_energies[#k] = #value;)
    });

    let q_body = BlockWriter::block(g, &state_inputs(), &eq.generalized_forces, |k, value| {
        let k = Literal::usize_unsuffixed(k);
        quote!(_out[#k] = #value;)
    });

    let derived_roots: Vec<ExprId> = eq.derived.iter().map(|(_, e)| *e).collect();
    let d_body = BlockWriter::block(g, &parameters, &derived_roots, |k, value| {
        let k = Literal::usize_unsuffixed(k);
        quote!(_out[#k] = #value;)
    });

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
            #mf_body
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
            #factor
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
            #solve_vector
        }

        /// Solves M X = B in place for C right-hand sides with the factors of `factor_mass`.
        pub fn solve_mass_columns<const C: usize>(
            _lu: &[[f64; #nq_lit]; #nq_lit],
            _inv: &[f64; #nq_lit],
            _x: &mut [[f64; C]; #nq_lit],
        ) {
            #solve_columns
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
            #rj_body
        }

        /// Kinetic energy T, potential energy V (NaN when the spec gives only L) and the
        /// Jacobi integral Σ q̇ ∂L/∂q̇ − L.
        pub fn energies(_q: &[f64; #nq_lit], _v: &[f64; #nq_lit], _p: &[f64; #np_lit]) -> [f64; 3] {
            let mut _energies = [f64::NAN; 3];
            #energy_body
            _energies
        }

        /// The generalized forces Q(q, q̇) (unscaled), whose power Σ Qᵢ q̇ᵢ changes the energy.
        pub fn generalized_forces(
            _q: &[f64; #nq_lit],
            _v: &[f64; #nq_lit],
            _p: &[f64; #np_lit],
            _out: &mut [f64; #nq_lit],
        ) {
            #q_body
        }

        /// Derived parameters of this parameter set, from the parameters.
        pub fn derived_parameters(_p: &[f64; #np_lit]) -> [f64; #nd_lit] {
            let mut _out = [0.0; #nd_lit];
            #d_body
            _out
        }
    };
    format_tokens(tokens)
}

fn format_tokens(tokens: TokenStream) -> String {
    let file: syn::File = syn::parse2(tokens).expect("generated code is valid Rust");
    prettyplease::unparse(&file)
}

/// The readable equations of a variant, one row per coordinate, for `slosh model NAME --equations`.
pub fn equations_text(eq: &Equations) -> String {
    let g = &eq.graph;
    let nq = eq.nq();
    let mut out = String::new();
    if let (Some(t), Some(v)) = (eq.kinetic, eq.potential) {
        out.push_str(&format!("T = {}\nV = {}\n", g.display(t), g.display(v)));
    } else {
        out.push_str(&format!("L = {}\n", g.display(eq.lagrangian)));
    }
    for (d, e) in &eq.derived {
        out.push_str(&format!("{} = {}\n", d.name.text, g.display(*e)));
    }
    out.push_str("\nM(q) q̈ = F(q, q̇):\n");
    for (i, c) in eq.coordinates.iter().enumerate() {
        let mut lhs = Vec::new();
        for (j, cj) in eq.coordinates.iter().enumerate() {
            let m = eq.mass[i * nq + j];
            if !g.is_zero(m) {
                lhs.push(match g.as_const(m) {
                    Some(one) if one.is_one() => format!("{}_ddot", cj.name),
                    _ => format!("({})*{}_ddot", g.display(m), cj.name),
                });
            }
        }
        let scale = eq.row_scale[i]
            .as_ref()
            .map_or_else(String::new, |s| format!("   [row scaled by {s}]"));
        out.push_str(&format!(
            "[{}]{scale}\n    {}\n  = {}\n",
            c.name,
            lhs.join("\n    + "),
            g.display(eq.forcing[i])
        ));
    }
    out
}

/// Location of a variant's function file, by convention `<model>.<variant>.rs`.
pub fn functions_file_name(eq: &Equations) -> String {
    format!("{}.rs", eq.model_name.replace('.', "__"))
}

/// Where a generated model is in the registry (module path).
pub struct RegistryEntry<'a> {
    pub spec_name: &'a str,
    pub spec_file: &'a str,
    pub equations: &'a Equations,
    pub functions_file: String,
    pub equations_file: String,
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
        for e in variants {
            let eq = e.equations;
            let variant_ident = format_ident!("{}", eq.variant);
            let nq = Literal::usize_unsuffixed(eq.nq());
            let np = Literal::usize_unsuffixed(eq.np());
            let nd = Literal::usize_unsuffixed(eq.derived.len());
            let functions_file = format!("/{}", e.functions_file);
            let equations_file = format!("/{}", e.equations_file);
            let name = &eq.model_name;
            let variant = &eq.variant;
            let spec_file = e.spec_file;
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
                quote!(#rt::ParameterInfo {
                    name: #n, doc: #d, unit: #u, default: #default,
                    min: #min, min_inclusive: #mi, max: #max, max_inclusive: #ma,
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
                            doc: #model_doc,
                            coordinates: &[#(#coordinates),*],
                            parameters: &[#(#parameters),*],
                            derived: &[#(#derived),*],
                            state_names: &[#(#states),*],
                            equations: include_str!(concat!(env!("OUT_DIR"), #equations_file)),
                            source: include_str!(concat!(env!("OUT_DIR"), #functions_file)),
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
