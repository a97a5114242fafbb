//! Property tests of the expression DAG against a naive tree evaluator.
//!
//! Random expression trees over four symbols are evaluated directly in `f64` (with a
//! first-order bound on their rounding error) and built through the [`Graph`] API; the
//! canonical DAG must agree with the tree, its derivatives with finite differences, and
//! building, reordering and substituting must behave as the algebra says.

use lagrange_derive::expr::{ExprId, Func, Graph, Rational, SymbolId};
use proptest::prelude::*;
use std::collections::HashMap;

const NSYM: usize = 4;
const EPS: f64 = f64::EPSILON;

/// A plain expression tree, evaluated without any simplification.
#[derive(Clone, Debug)]
enum Tree {
    Sym(usize),
    /// p / q
    Const(i64, i64),
    Neg(Box<Tree>),
    Add(Box<Tree>, Box<Tree>),
    Sub(Box<Tree>, Box<Tree>),
    Mul(Box<Tree>, Box<Tree>),
    Div(Box<Tree>, Box<Tree>),
    Sin(Box<Tree>),
    Cos(Box<Tree>),
    Exp(Box<Tree>),
    /// ln(t² + 1)
    LnPos(Box<Tree>),
    /// sqrt(t² + 1)
    SqrtPos(Box<Tree>),
    /// (t² + 1)^(p/q)
    PowfPos(Box<Tree>, i64, i64),
    Powi(Box<Tree>, i64),
}

use Tree::*;

/// A value with a first-order bound on its absolute rounding error.
#[derive(Clone, Copy, Debug)]
struct Approx {
    v: f64,
    err: f64,
}

impl Approx {
    fn exact(v: f64) -> Approx {
        Approx { v, err: 0.0 }
    }
}

/// `t² + 1` with its error bound.
fn square_plus_one(a: Approx) -> Approx {
    let v = a.v * a.v + 1.0;
    Approx {
        v,
        err: 2.0 * a.v.abs() * a.err + 2.0 * EPS * v,
    }
}

fn naive(t: &Tree, x: &[f64]) -> Approx {
    match t {
        Sym(i) => Approx::exact(x[*i]),
        Const(p, q) => {
            let v = *p as f64 / *q as f64;
            Approx {
                v,
                err: EPS * v.abs(),
            }
        }
        Neg(a) => {
            let a = naive(a, x);
            Approx {
                v: -a.v,
                err: a.err,
            }
        }
        Add(a, b) | Sub(a, b) => {
            let (a, b) = (naive(a, x), naive(b, x));
            let v = if matches!(t, Add(..)) {
                a.v + b.v
            } else {
                a.v - b.v
            };
            Approx {
                v,
                err: a.err + b.err + EPS * v.abs(),
            }
        }
        Mul(a, b) => {
            let (a, b) = (naive(a, x), naive(b, x));
            let v = a.v * b.v;
            Approx {
                v,
                err: a.v.abs() * b.err + b.v.abs() * a.err + EPS * v.abs(),
            }
        }
        Div(a, b) => {
            let (a, b) = (naive(a, x), naive(b, x));
            let v = a.v / b.v;
            Approx {
                v,
                err: (a.err + v.abs() * b.err) / b.v.abs() + EPS * v.abs(),
            }
        }
        Sin(a) | Cos(a) => {
            let a = naive(a, x);
            let v = if matches!(t, Sin(_)) {
                a.v.sin()
            } else {
                a.v.cos()
            };
            Approx {
                v,
                err: a.err + EPS * (1.0 + a.v.abs()),
            }
        }
        Exp(a) => {
            let a = naive(a, x);
            let v = a.v.exp();
            Approx {
                v,
                err: v * (a.err + 2.0 * EPS * (1.0 + a.v.abs())),
            }
        }
        LnPos(a) => {
            let u = square_plus_one(naive(a, x));
            let v = u.v.ln();
            Approx {
                v,
                err: u.err / u.v + EPS * v.abs(),
            }
        }
        SqrtPos(a) => {
            let u = square_plus_one(naive(a, x));
            let v = u.v.sqrt();
            Approx {
                v,
                err: u.err / (2.0 * v) + EPS * v,
            }
        }
        PowfPos(a, p, q) => {
            let u = square_plus_one(naive(a, x));
            let c = *p as f64 / *q as f64;
            let v = u.v.powf(c);
            Approx {
                v,
                err: v * (c.abs() * u.err / u.v + 4.0 * EPS * (1.0 + (c * u.v.ln()).abs())),
            }
        }
        Powi(a, n) => {
            let a = naive(a, x);
            let v = a.v.powi(*n as i32);
            let n = n.unsigned_abs() as f64;
            Approx {
                v,
                err: n * v.abs() * (a.err / a.v.abs() + 2.0 * EPS),
            }
        }
    }
}

fn rational(p: i64, q: i64) -> Rational {
    Rational::new(p as i128, q as i128)
}

/// A graph with the symbols x0..x3 interned first, so that their ids index the values.
fn new_graph() -> (Graph, Vec<SymbolId>) {
    let mut g = Graph::new();
    let syms = (0..NSYM).map(|i| g.symbol_id(&format!("x{i}"))).collect();
    (g, syms)
}

fn build(g: &mut Graph, t: &Tree) -> ExprId {
    match t {
        Sym(i) => g.symbol(&format!("x{i}")),
        Const(p, q) => g.constant(rational(*p, *q)),
        Neg(a) => {
            let a = build(g, a);
            g.neg(a)
        }
        Add(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.add(a, b)
        }
        Sub(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.sub(a, b)
        }
        Mul(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.mul(a, b)
        }
        Div(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.div(a, b)
        }
        Sin(a) => {
            let a = build(g, a);
            g.func(Func::Sin, a)
        }
        Cos(a) => {
            let a = build(g, a);
            g.func(Func::Cos, a)
        }
        Exp(a) => {
            let a = build(g, a);
            g.func(Func::Exp, a)
        }
        LnPos(a) => {
            let u = build_square_plus_one(g, a);
            g.func(Func::Ln, u)
        }
        SqrtPos(a) => {
            let u = build_square_plus_one(g, a);
            g.func(Func::Sqrt, u)
        }
        PowfPos(a, p, q) => {
            let u = build_square_plus_one(g, a);
            let c = g.constant(rational(*p, *q));
            g.pow(u, c)
        }
        Powi(a, n) => {
            let a = build(g, a);
            g.powi(a, *n)
        }
    }
}

fn build_square_plus_one(g: &mut Graph, a: &Tree) -> ExprId {
    let a = build(g, a);
    let square = g.powi(a, 2);
    let one = g.int(1);
    g.add(square, one)
}

/// `t` with every `Sym(s)` replaced by `r`.
fn substitute_tree(t: &Tree, s: usize, r: &Tree) -> Tree {
    let sub = |a: &Tree| Box::new(substitute_tree(a, s, r));
    match t {
        Sym(i) if *i == s => r.clone(),
        Sym(_) | Const(..) => t.clone(),
        Neg(a) => Neg(sub(a)),
        Add(a, b) => Add(sub(a), sub(b)),
        Sub(a, b) => Sub(sub(a), sub(b)),
        Mul(a, b) => Mul(sub(a), sub(b)),
        Div(a, b) => Div(sub(a), sub(b)),
        Sin(a) => Sin(sub(a)),
        Cos(a) => Cos(sub(a)),
        Exp(a) => Exp(sub(a)),
        LnPos(a) => LnPos(sub(a)),
        SqrtPos(a) => SqrtPos(sub(a)),
        PowfPos(a, p, q) => PowfPos(sub(a), *p, *q),
        Powi(a, n) => Powi(sub(a), *n),
    }
}

fn leaf() -> impl Strategy<Value = Tree> {
    prop_oneof![
        3 => (0..NSYM).prop_map(Sym),
        1 => (-5i64..=5, 1i64..=4).prop_map(|(p, q)| Const(p, q)),
    ]
}

fn tree() -> impl Strategy<Value = Tree> {
    leaf().prop_recursive(4, 32, 2, |inner| {
        let b = || inner.clone().prop_map(Box::new);
        prop_oneof![
            1 => b().prop_map(Neg),
            3 => (b(), b()).prop_map(|(a, c)| Add(a, c)),
            2 => (b(), b()).prop_map(|(a, c)| Sub(a, c)),
            3 => (b(), b()).prop_map(|(a, c)| Mul(a, c)),
            1 => (b(), b()).prop_map(|(a, c)| Div(a, c)),
            1 => b().prop_map(Sin),
            1 => b().prop_map(Cos),
            1 => b().prop_map(Exp),
            1 => b().prop_map(LnPos),
            1 => b().prop_map(SqrtPos),
            1 => (b(), prop_oneof![Just((1, 3)), Just((3, 2)), Just((-1, 2)), Just((5, 4))])
                .prop_map(|(a, (p, q))| PowfPos(a, p, q)),
            2 => (b(), -3i64..=4).prop_map(|(a, n)| Powi(a, n)),
        ]
    })
}

/// Symbol values away from zero, of either sign.
fn point() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(
        (0.2f64..2.5, any::<bool>()).prop_map(|(v, neg)| if neg { -v } else { v }),
        NSYM,
    )
}

/// Whether a reference value is worth comparing against.
fn usable(a: Approx) -> bool {
    a.v.is_finite() && a.err.is_finite() && a.v.abs() < 1e8
}

/// `value` agrees with the naive `reference` to a relative 1e-9, loosened by the rounding the
/// reference itself may carry (cancellation in the tree, which the canonical form may avoid).
fn close(value: f64, reference: Approx) -> bool {
    (value - reference.v).abs()
        <= 1e-9 * reference.v.abs().max(value.abs()) + 64.0 * reference.err + 1e-300
}

fn eval1(g: &Graph, e: ExprId, x: &[f64]) -> f64 {
    g.eval(&[e], x)[0]
}

/// The fourth-order central difference of the naive tree in symbol `s` with an estimate of
/// its rounding noise, or None when it is not trustworthy (non-finite values nearby, or
/// disagreement between two step sizes).
fn finite_difference(t: &Tree, x: &[f64], s: usize) -> Option<(f64, f64)> {
    let at = |h: f64| {
        let mut y = x.to_vec();
        y[s] += h;
        naive(t, &y)
    };
    let stencil = |h: f64| {
        let f = [at(-2.0 * h), at(-h), at(h), at(2.0 * h)];
        let value = (f[0].v - 8.0 * f[1].v + 8.0 * f[2].v - f[3].v) / (12.0 * h);
        let noise = f
            .iter()
            .map(|a| a.err + EPS * a.v.abs())
            .fold(0.0, f64::max)
            * 4.0
            / h;
        (value, noise)
    };
    let h = 1e-3 * x[s].abs().max(1.0);
    let ((coarse, _), (fine, noise)) = (stencil(h), stencil(h / 2.0));
    if !coarse.is_finite() || !fine.is_finite() || !noise.is_finite() {
        return None;
    }
    // Ill-conditioned (near a pole, steep exponentials): the two estimates disagree.
    if (coarse - fine).abs() > 1e-7 * fine.abs().max(1.0) + 4.0 * noise {
        return None;
    }
    // Rounding larger than a thousandth of the difference: it says nothing (a sine of an
    // argument near 1e27 has an error of 1e11 radians, and two stencils of noise can agree).
    if noise > 1e-3 * fine.abs().max(1.0) {
        return None;
    }
    Some((fine, noise))
}

/// `diff` of the tree's DAG at `x` against the finite differences of the naive tree, in each
/// symbol where those are trustworthy.
fn diff_agrees(t: &Tree, x: &[f64]) -> Result<(), TestCaseError> {
    let (mut g, syms) = new_graph();
    let e = build(&mut g, t);
    for (s, &sym) in syms.iter().enumerate() {
        let Some((fd, noise)) = finite_difference(t, x, s) else {
            continue;
        };
        let d = g.diff(e, sym);
        let exact = eval1(&g, d, x);
        let scale = exact.abs().max(fd.abs()).max(1e-3);
        prop_assert!(
            (exact - fd).abs() <= 1e-5 * scale + noise,
            "d/dx{s} of {} is {} = {exact}, finite differences give {fd}",
            g.display(e),
            g.display(d)
        );
    }
    Ok(())
}

/// Found by (b): sin(exp((1 + 4 x0²)^(3/2))) at x0 = 1.92 has a derivative of 3e28, where the
/// function's rounding is larger than its range; the finite difference must be set aside,
/// not compared.
#[test]
fn diff_skips_a_finite_difference_that_is_all_rounding() {
    let t = Sin(Box::new(Exp(Box::new(PowfPos(
        Box::new(Add(Box::new(Sym(0)), Box::new(Sym(0)))),
        3,
        2,
    )))));
    let x = [1.9158123846995188, 0.2, 0.2, 0.2];
    assert!(usable(naive(&t, &x)));
    assert!(finite_difference(&t, &x, 0).is_none());
    diff_agrees(&t, &x).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 512,
        // Keep the source tree clean: failures print their minimal input instead.
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// (a) The canonical DAG evaluates to the value of the naive tree.
    #[test]
    fn dag_evaluates_like_the_tree(t in tree(), x in point()) {
        let reference = naive(&t, &x);
        prop_assume!(usable(reference));
        let (mut g, _) = new_graph();
        let e = build(&mut g, &t);
        let value = eval1(&g, e, &x);
        prop_assert!(
            close(value, reference),
            "DAG {} = {value}, tree {t:?} = {} (± {})",
            g.display(e), reference.v, reference.err
        );
    }

    /// (b) `diff` agrees with central finite differences of the naive tree.
    #[test]
    fn diff_matches_finite_differences(t in tree(), x in point()) {
        prop_assume!(usable(naive(&t, &x)));
        diff_agrees(&t, &x)?;
    }

    /// (c) Structural equality is id equality: the same tree built twice, and sums and
    /// products commuted or reassociated, give one id.
    #[test]
    fn building_is_canonical(a in tree(), b in tree(), c in tree()) {
        let (mut g, _) = new_graph();
        let first = build(&mut g, &a);
        let nodes = g.len();
        prop_assert_eq!(build(&mut g, &a), first);
        prop_assert_eq!(g.len(), nodes, "rebuilding created new nodes");

        let (ea, eb, ec) = (build(&mut g, &a), build(&mut g, &b), build(&mut g, &c));
        prop_assert_eq!(g.add(ea, eb), g.add(eb, ea));
        prop_assert_eq!(g.mul(ea, eb), g.mul(eb, ea));
        let ab = g.add(ea, eb);
        let bc = g.add(eb, ec);
        prop_assert_eq!(g.add(ab, ec), g.add(ea, bc));
        prop_assert_eq!(g.add(ab, ec), g.sum(&[ec, eb, ea]));
        let ab = g.mul(ea, eb);
        let bc = g.mul(eb, ec);
        prop_assert_eq!(g.mul(ab, ec), g.mul(ea, bc));
        prop_assert_eq!(g.mul(ab, ec), g.product(&[ec, ea, eb]));

        // The same operations through fresh trees: (a + b) + c and c + (b + a).
        let left = build(&mut g, &Add(Box::new(Add(Box::new(a.clone()), Box::new(b.clone()))), Box::new(c.clone())));
        let right = build(&mut g, &Add(Box::new(c.clone()), Box::new(Add(Box::new(b.clone()), Box::new(a.clone())))));
        prop_assert_eq!(left, right);
        let left = build(&mut g, &Mul(Box::new(Mul(Box::new(a.clone()), Box::new(b.clone()))), Box::new(c.clone())));
        let right = build(&mut g, &Mul(Box::new(c), Box::new(Mul(Box::new(b), Box::new(a)))));
        prop_assert_eq!(left, right);
    }

    /// (c') Subtracting an expression from itself and dividing it by itself are exact.
    #[test]
    fn self_cancellation(a in tree()) {
        let (mut g, _) = new_graph();
        let e = build(&mut g, &a);
        // Undefined (an exact division by zero somewhere) stays undefined.
        prop_assume!(!g.contains_undefined(e));
        let zero = g.int(0);
        prop_assert_eq!(g.sub(e, e), zero);
        if !g.is_zero(e) {
            let one = g.int(1);
            prop_assert_eq!(g.div(e, e), one, "{} / itself", g.display(e));
        }
    }

    /// (d) Substituting then evaluating equals evaluating with the substituted value.
    #[test]
    fn substitution_commutes_with_evaluation(t in tree(), r in tree(), s in 0..NSYM, x in point()) {
        let reference = naive(&substitute_tree(&t, s, &r), &x);
        prop_assume!(usable(reference));
        let (mut g, syms) = new_graph();
        let e = build(&mut g, &t);
        let er = build(&mut g, &r);
        let map: HashMap<SymbolId, ExprId> = [(syms[s], er)].into_iter().collect();
        let substituted = g.substitute(e, &map, &mut HashMap::new());
        let value = eval1(&g, substituted, &x);
        prop_assert!(
            close(value, reference),
            "{} with x{s} := {} is {} = {value}, expected {}",
            g.display(e), g.display(er), g.display(substituted), reference.v
        );
        // The same through evaluating the replacement first.
        let mut y = x.clone();
        y[s] = eval1(&g, er, &x);
        let direct = eval1(&g, e, &y);
        prop_assert!(
            close(direct, reference),
            "{} at x{s} = {} is {direct}, expected {}",
            g.display(e), y[s], reference.v
        );
        // Substituting a symbol by itself changes nothing.
        let own = g.symbol_expr(syms[s]);
        let identity: HashMap<SymbolId, ExprId> = [(syms[s], own)].into_iter().collect();
        prop_assert_eq!(g.substitute(e, &identity, &mut HashMap::new()), e);
    }
}
