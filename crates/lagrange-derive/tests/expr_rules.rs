//! Declarative rewrite tables, in the style of egg's `tests/math.rs`: each rule builds both
//! sides with the expression parser and checks that they are one node of the DAG (the
//! canonical form does the rewrite), or, for identities the canonical form does not know,
//! that they agree numerically.

use lagrange_derive::expr::{ExprId, Graph};
use lagrange_derive::parse::{Scope, parse_expression};

/// Every identifier is a symbol; `dt` is not available.
struct Symbols;

impl Scope for Symbols {
    fn resolve(
        &mut self,
        graph: &mut Graph,
        name: &str,
    ) -> Result<ExprId, (String, Option<String>)> {
        Ok(graph.symbol(name))
    }

    fn time_derivative(&mut self, _graph: &mut Graph, _e: ExprId) -> Result<ExprId, String> {
        Err("no time here".into())
    }
}

fn parse(g: &mut Graph, text: &str) -> ExprId {
    parse_expression(g, text, &mut Symbols)
        .unwrap_or_else(|e| panic!("cannot parse `{text}`: {e:?}"))
}

/// A graph in which x, y, z are symbols 0, 1, 2.
fn graph() -> Graph {
    let mut g = Graph::new();
    for s in ["x", "y", "z"] {
        g.symbol(s);
    }
    g
}

/// Positive points (so that ln and sqrt of symbols are defined), away from special values.
const POINTS: [[f64; 3]; 4] = [
    [0.7, 1.3, 2.1],
    [1.9, 0.45, 0.83],
    [3.2, 2.6, 0.31],
    [0.21, 4.4, 1.7],
];

/// Both sides are the same node.
fn assert_same(lhs: &str, rhs: &str) {
    let mut g = graph();
    let (l, r) = (parse(&mut g, lhs), parse(&mut g, rhs));
    assert_eq!(
        l,
        r,
        "`{lhs}` => `{rhs}`: got {} and {}",
        g.display(l),
        g.display(r)
    );
}

/// `d lhs / d var` is the same node as `rhs`.
fn assert_derivative(var: &str, lhs: &str, rhs: &str) {
    let mut g = graph();
    let l = parse(&mut g, lhs);
    let s = g.symbol_id(var);
    let d = g.diff(l, s);
    let r = parse(&mut g, rhs);
    assert_eq!(
        d,
        r,
        "d/d{var} `{lhs}` => `{rhs}`: got {} and {}",
        g.display(d),
        g.display(r)
    );
}

/// Both sides agree at every point (relative 1e-12), and `lhs - rhs` is not canonically zero
/// (otherwise the rule belongs in an id table).
fn assert_numeric(lhs: &str, rhs: &str) {
    let mut g = graph();
    let (l, r) = (parse(&mut g, lhs), parse(&mut g, rhs));
    assert_ne!(
        l, r,
        "`{lhs}` = `{rhs}` is canonical: move it to the id rules"
    );
    check_values(&g, l, r, &format!("`{lhs}` = `{rhs}`"));
}

/// `d lhs / d var` agrees numerically with `rhs`.
fn assert_derivative_numeric(var: &str, lhs: &str, rhs: &str) {
    let mut g = graph();
    let l = parse(&mut g, lhs);
    let s = g.symbol_id(var);
    let d = g.diff(l, s);
    let r = parse(&mut g, rhs);
    check_values(&g, d, r, &format!("d/d{var} `{lhs}` = `{rhs}`"));
}

fn check_values(g: &Graph, l: ExprId, r: ExprId, what: &str) {
    for p in POINTS {
        let v = g.eval(&[l, r], &p);
        assert!(
            v[0].is_finite() && (v[0] - v[1]).abs() <= 1e-12 * v[0].abs().max(v[1].abs()).max(1.0),
            "{what} at {p:?}: {} = {} but {} = {}",
            g.display(l),
            v[0],
            g.display(r),
            v[1]
        );
    }
}

/// `name: "lhs" => "rhs";` becomes a test that both sides are one node.
macro_rules! same {
    ($($name:ident: $lhs:literal => $rhs:literal;)*) => {
        $(#[test] fn $name() { assert_same($lhs, $rhs); })*
    };
}

/// `name: d/dvar "lhs" => "rhs";` becomes a test of `diff`.
macro_rules! derivative {
    ($($name:ident: d / $var:ident $lhs:literal => $rhs:literal;)*) => {
        $(#[test] fn $name() { assert_derivative(stringify!($var), $lhs, $rhs); })*
    };
}

/// `name: "lhs" == "rhs";` becomes a test of numeric equality.
macro_rules! numeric {
    ($($name:ident: $lhs:literal == $rhs:literal;)*) => {
        $(#[test] fn $name() { assert_numeric($lhs, $rhs); })*
    };
}

/// `name: d/dvar "lhs" == "rhs";` becomes a numeric test of `diff`.
macro_rules! derivative_numeric {
    ($($name:ident: d / $var:ident $lhs:literal == $rhs:literal;)*) => {
        $(#[test] fn $name() { assert_derivative_numeric(stringify!($var), $lhs, $rhs); })*
    };
}

// Sums: flattened, sorted, like terms collected, constants folded, common factors pulled out.
same! {
    sub_self: "x - x" => "0";
    add_zero: "x + 0" => "x";
    add_commutes: "x + y" => "y + x";
    add_associates: "(x + y) + z" => "x + (y + z)";
    like_terms: "2*x + 3*x" => "5*x";
    like_terms_cancel: "2*x + y - 2*x" => "y";
    double_negation: "-(-x)" => "x";
    sub_negative: "x - -x" => "2*x";
    sub_is_add_neg: "x - y" => "x + (-1)*y";
    distribute_constant: "2*(x + y)" => "2*x + 2*y";
    factor_content: "6*x - 4*y" => "2*(3*x - 2*y)";
    negated_sum: "y - x" => "-(x - y)";
    flatten_scaled_sum: "3*(x + 1) - 3*x" => "3";
    constant_fold: "1 + 2*3 - 4/2" => "5";
    exact_decimals: "0.1 + 0.2" => "0.3";
    exact_fractions: "1/3 + 1/6" => "0.5";
    exponent_literal: "1e-3*x" => "x/1000";
}

// Products: flattened, sorted, integer exponents collected.
same! {
    mul_zero: "0*x" => "0";
    mul_one: "1*x" => "x";
    mul_commutes: "x*y" => "y*x";
    mul_associates: "(x*y)*z" => "x*(y*z)";
    mul_reorders: "x*y*z" => "z*(y*x)";
    square: "x*x" => "x.powi(2)";
    cube_over_x: "x*x/x" => "x";
    div_self: "x/x" => "1";
    div_self_sum: "(x + y)/(y + x)" => "1";
    div_negated_sum: "(x - y)/(y - x)" => "-1";
    powers_add: "x.powi(2)*x.powi(3)" => "x.powi(5)";
    powers_multiply: "x.powi(2).powi(3)" => "x.powi(6)";
    power_of_product: "(x*y).powi(2)" => "x.powi(2)*y.powi(2)";
    negative_power: "x.powi(-2)" => "1/(x*x)";
    power_zero: "x.powi(0)" => "1";
    recip: "x.recip()" => "1/x";
    powf_integer: "x.powf(2)" => "x.powi(2)";
    powf_half: "x.powf(0.5)" => "x.sqrt()";
    powf_free_function: "powf(x, y)" => "x.powf(y)";
    powi_free_function: "powi(x, 3)" => "x*x*x";
    scaled_product: "(2*x)*(3*y)" => "6*x*y";
    constant_power: "(2*x).powi(-2)" => "0.25/x.powi(2)";
}

// Elementary functions: exact values, symmetries, inverses.
same! {
    sin_odd: "sin(-x)" => "-sin(x)";
    sin_odd_method: "(-x).sin()" => "-x.sin()";
    cos_even: "cos(-x)" => "cos(x)";
    tan_odd: "tan(-x)" => "-tan(x)";
    sin_odd_difference: "sin(y - x)" => "-sin(x - y)";
    cos_even_difference: "cos(y - x)" => "cos(x - y)";
    sin_odd_scaled: "sin(-2*x)" => "-sin(2*x)";
    exp_ln: "exp(ln(x))" => "x";
    ln_exp: "ln(exp(x))" => "x";
    log_is_ln: "log(x)" => "ln(x)";
    sin_zero: "sin(0)" => "0";
    cos_zero: "cos(0)" => "1";
    tan_zero: "tan(x - x)" => "0";
    exp_zero: "exp(0)" => "1";
    ln_one: "ln(1)" => "0";
    sqrt_square: "sqrt(4)" => "2";
    sqrt_fraction: "sqrt(9/4)" => "1.5";
    pi_constant: "pi" => "std::f64::consts::PI";
    pi_upper: "2*PI - pi" => "pi";
}

// Derivatives, compared as nodes.
derivative! {
    d_constant: d/x "3" => "0";
    d_symbol: d/x "x" => "1";
    d_other_symbol: d/x "y" => "0";
    d_linear: d/x "2*x + 3*y" => "2";
    d_square: d/x "x.powi(2) + y" => "2*x";
    d_cube: d/x "x.powi(3)" => "3*x.powi(2)";
    d_inverse: d/x "1/x" => "-x.powi(-2)";
    d_product: d/x "x*y" => "y";
    d_sin: d/x "sin(x)" => "cos(x)";
    d_cos: d/x "cos(x)" => "-sin(x)";
    d_tan: d/x "tan(x)" => "1/cos(x).powi(2)";
    d_exp: d/x "exp(x)" => "exp(x)";
    d_exp_chain: d/x "exp(2*x)" => "2*exp(2*x)";
    d_ln: d/x "ln(x)" => "1/x";
    d_sqrt: d/x "sqrt(x)" => "0.5/sqrt(x)";
    d_sin_squared: d/x "sin(x).powi(2)" => "2*sin(x)*cos(x)";
    d_sin_chain: d/x "sin(x*y)" => "y*cos(x*y)";
    d_powf_base: d/x "x.powf(y)" => "y*x.powf(y - 1)";
    d_powf_exponent: d/y "x.powf(y)" => "x.powf(y)*ln(x)";
    d_pi: d/x "pi*x" => "pi";
}

// Identities that the canonical form does not apply: numeric equality at a few points.
numeric! {
    pythagoras: "sin(x).powi(2) + cos(x).powi(2)" == "1";
    exp_sum: "exp(x)*exp(y)" == "exp(x + y)";
    ln_product: "ln(x*y)" == "ln(x) + ln(y)";
    difference_of_squares: "(x + 1)*(x - 1)" == "x.powi(2) - 1";
    sqrt_squared: "sqrt(x).powi(2)" == "x";
    double_angle: "sin(2*x)" == "2*sin(x)*cos(x)";
    powf_product: "x.powf(y)*x.powf(z)" == "x.powf(y + z)";
    tan_ratio: "tan(x)" == "sin(x)/cos(x)";
}

// Derivatives whose canonical form differs from the textbook one.
derivative_numeric! {
    d_powf_textbook: d/x "x.powf(y)" == "y*x.powf(y - 1)";
    d_powf_both: d/x "x.powf(x)" == "x.powf(x)*(ln(x) + 1)";
    d_quotient: d/x "sin(x)/x" == "(x*cos(x) - sin(x))/x.powi(2)";
    d_ln_sqrt: d/x "ln(sqrt(x.powi(2) + y))" == "x/(x.powi(2) + y)";
    d_sqrt_half_power: d/x "x.powf(1.5)" == "1.5*sqrt(x)";
    d_nested: d/z "exp(sin(x*z)).powi(2)" == "2*x*cos(x*z)*exp(2*sin(x*z))";
}

/// The derivative of a derivative is memoized and consistent with differentiating twice.
#[test]
fn second_derivative() {
    let mut g = graph();
    let e = parse(&mut g, "x.powi(3)*y");
    let x = g.symbol_id("x");
    let d1 = g.diff(e, x);
    let d2 = g.diff(d1, x);
    assert_eq!(d2, parse(&mut g, "6*x*y"));
    assert_eq!(g.diff(e, x), d1, "memoized");
}

/// Exact division by zero is undefined, not a panic, and evaluates to NaN; the parser refuses
/// it where it can see it.
#[test]
fn division_by_exact_zero_is_undefined() {
    let mut g = graph();
    let x = parse(&mut g, "x");
    let zero = parse(&mut g, "y - y");
    let e = g.div(x, zero);
    assert!(g.contains_undefined(e));
    assert!(g.eval(&[e], &[1.0, 2.0, 3.0])[0].is_nan());
    assert_eq!(g.display(e), "undefined");
    let sum = g.add(e, x);
    assert_eq!(sum, e, "undefined absorbs");
    let ln0 = parse(&mut g, "ln(x - x)");
    assert_eq!(g.display(ln0), "undefined");
    let err = parse_expression(&mut g, "x/(y - y)", &mut Symbols).unwrap_err();
    assert_eq!(
        (err.line, err.column, err.message.as_str()),
        (1, 2, "division by zero")
    );
}

/// A few renderings, which the readable equations files rely on.
#[test]
fn display() {
    let cases = [
        ("2*x + 2*y", "2*x + 2*y"),
        ("1 - y", "1 - y"),
        ("y - 1", "y - 1"),
        ("-a*(y - 1)", "a*(1 - y)"),
        ("x.powi(2)*y/z", "x^2*y/z"),
        ("-sin(x)", "-sin(x)"),
        ("x.powf(y)", "x^y"),
        ("0.5*x", "x/2"),
    ];
    for (text, shown) in cases {
        let mut g = graph();
        let e = parse(&mut g, text);
        assert_eq!(g.display(e), shown, "display of `{text}`");
    }
}

/// The same renderings in LaTeX, and the names of a spec as symbols.
#[test]
fn latex() {
    let cases = [
        ("1 - y", "1 - y"),
        ("-a*(y - 1)", r"a\,\left(1 - y\right)"),
        ("0.5*x", r"\frac{x}{2}"),
        ("x/(y*z)", r"\frac{x}{y\,z}"),
        ("sin(x).powi(2)", r"\sin^{2}\left(x\right)"),
        ("sqrt(x)", r"\sqrt{x}"),
        ("x.powf(y)", "x^{y}"),
    ];
    for (text, shown) in cases {
        let mut g = graph();
        let e = parse(&mut g, text);
        assert_eq!(g.latex(e), shown, "LaTeX of `{text}`");
    }
    for (name, shown) in [
        ("eps", r"\varepsilon"),
        ("kbar", r"\bar{k}"),
        ("theta_dot", r"\dot{\theta}"),
        ("phi2_ddot", r"\ddot{\phi_{2}}"),
        ("c_phi", r"c_{\phi}"),
        ("Fz", r"\mathrm{Fz}"),
        ("cphi", r"\mathrm{cphi}"),
        ("epsilon", r"\epsilon"),
        ("mass", r"\mathrm{mass}"),
        ("m0", "m_{0}"),
    ] {
        assert_eq!(lagrange_derive::render::latex_name(name), shown, "{name}");
    }
}

// ----- factored for the code (`factor.rs`) -------------------------------------------------

#[test]
fn common_factors_move_out_for_the_code_and_the_value_stays() {
    use lagrange_derive::factor::Factoring;
    let mut g = Graph::new();
    let e = parse(
        &mut g,
        "e*w*w*b*t.sin() + e*w*w*(t + f).sin() + e*k*x + 3.0",
    );
    let factored = Factoring::default().factored(&mut g, &[e])[0];
    assert_eq!(
        g.display(factored),
        "3 + e*(w^2*(sin(t + f) + b*sin(t)) + k*x)"
    );
    let symbols: Vec<f64> = (0..g.symbol_count())
        .map(|i| 0.3 + 0.7 * i as f64)
        .collect();
    let (a, b) = (g.eval(&[e], &symbols)[0], g.eval(&[factored], &symbols)[0]);
    assert!((a - b).abs() <= 1e-14 * a.abs(), "{a} against {b}");
}

#[test]
fn a_sum_without_shared_factors_is_not_factored() {
    use lagrange_derive::factor::Factoring;
    let mut g = Graph::new();
    let e = parse(&mut g, "a*b + c*d + 1.0");
    assert_eq!(Factoring::default().factored(&mut g, &[e]), vec![e]);
}
