//! Expressions written for people: infix text (`m*l^2*phi_ddot + 2*sin(theta)`) and LaTeX
//! (`m\,l^{2}\,\ddot{\phi} + 2\,\sin\left(\theta\right)`), one writer for both.
//!
//! Parentheses appear only where the binding of the operators needs them; a sum starts with
//! its constant when that is positive (`1 - beta*cos(phi)`) and ends with it otherwise; a
//! negated product with a sum factor that reads better negated is written that way
//! (`Fz*(1 - eps)`, not `-Fz*(eps - 1)`).

use crate::expr::{ExprId, Func, Graph, Node, Rational, SymbolId};
use std::collections::HashMap;

/// The longest rendering of an expression: it writes shared subexpressions out each time,
/// so it can be exponentially longer than the graph (`d1 = sin(d0) + cos(d0)`, `d2 = ...`).
pub const MAX_DISPLAY_LENGTH: usize = 200_000;

/// What a rendering is for.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Style {
    Text,
    Latex,
}

impl Graph {
    /// The readable infix text of an expression, cut after [`MAX_DISPLAY_LENGTH`] characters.
    pub fn display(&self, e: ExprId) -> String {
        render(self, e, Style::Text)
    }

    /// The LaTeX of an expression (math mode), cut like [`Graph::display`].
    pub fn latex(&self, e: ExprId) -> String {
        self.latex_with(e, &latex_symbols(self))
    }

    /// The LaTeX of an expression with the symbols' LaTeX given ([`latex_symbols`], computed
    /// once for many expressions).
    pub fn latex_with(&self, e: ExprId, symbols: &[String]) -> String {
        write_expression(self, e, Style::Latex, symbols)
    }
}

/// `e` written in `style`.
pub fn render(graph: &Graph, e: ExprId, style: Style) -> String {
    match style {
        Style::Text => write_expression(graph, e, style, &[]),
        Style::Latex => graph.latex(e),
    }
}

fn write_expression(graph: &Graph, e: ExprId, style: Style, symbols: &[String]) -> String {
    let mut writer = Writer {
        graph,
        style,
        symbols,
        out: String::new(),
    };
    writer.write(e, 0);
    let mut out = writer.out;
    if out.len() > MAX_DISPLAY_LENGTH {
        let mut end = MAX_DISPLAY_LENGTH;
        while !out.is_char_boundary(end) {
            end -= 1;
        }
        out.truncate(end);
        out.push_str(match style {
            Style::Text => " … (cut: the expression is longer than this)",
            Style::Latex => r" \ldots\ \text{(cut: the expression is longer than this)}",
        });
    }
    out
}

/// The LaTeX of a spec name: Greek letter names become letters, a trailing `bar` a bar,
/// `_dot` and `_ddot` dots, what follows `_` (or trailing digits) a subscript: `eps` → ε,
/// `kbar` → k̄, `theta_dot` → θ̇, `c_phi` → c_φ, `phi2` → φ₂; other names are upright (`cz`).
/// Distinct names of one model are distinct symbols (`cz` and `c_z` are not both c_z).
pub fn latex_name(name: &str) -> String {
    if let Some(base) = name.strip_suffix("_ddot") {
        return format!(r"\ddot{{{}}}", latex_name(base));
    }
    if let Some(base) = name.strip_suffix("_dot") {
        return format!(r"\dot{{{}}}", latex_name(base));
    }
    if let Some((base, subscript)) = name.split_once('_')
        && !base.is_empty()
        && !subscript.is_empty()
    {
        return format!("{}_{{{}}}", latex_name(base), latex_name(subscript));
    }
    let digits = name.trim_end_matches(|c: char| c.is_ascii_digit());
    if digits.len() < name.len() && !digits.is_empty() {
        return format!("{}_{{{}}}", latex_name(digits), &name[digits.len()..]);
    }
    if let Some(base) = name.strip_suffix("bar")
        && !base.is_empty()
    {
        return format!(r"\bar{{{}}}", latex_name(base));
    }
    if let Some(letter) = greek(name) {
        return letter.to_string();
    }
    if name.chars().count() == 1 {
        name.to_string()
    } else {
        format!(r"\mathrm{{{}}}", name.replace('_', r"\_"))
    }
}

/// The LaTeX of every symbol of `graph`, by id: [`latex_name`], or, where two symbols would
/// get the same (`m1` and `m_1` are both m₁), their names upright, so that distinct names stay
/// distinct symbols.
pub fn latex_symbols(graph: &Graph) -> Vec<String> {
    let names: Vec<&str> = (0..graph.symbol_count())
        .map(|i| graph.symbol_name(SymbolId(i as u32)))
        .collect();
    let mut symbols: Vec<String> = names.iter().map(|n| latex_name(n)).collect();
    let mut count: HashMap<&str, usize> = HashMap::new();
    for s in &symbols {
        *count.entry(s.as_str()).or_default() += 1;
    }
    let shared: Vec<bool> = symbols.iter().map(|s| count[s.as_str()] > 1).collect();
    for ((symbol, name), shared) in symbols.iter_mut().zip(&names).zip(shared) {
        if shared {
            *symbol = format!(r"\mathrm{{{}}}", name.replace('_', r"\_"));
        }
    }
    symbols
}

fn greek(name: &str) -> Option<&'static str> {
    Some(match name {
        "alpha" => r"\alpha",
        "beta" => r"\beta",
        "gamma" => r"\gamma",
        "Gamma" => r"\Gamma",
        "delta" => r"\delta",
        "Delta" => r"\Delta",
        "eps" => r"\varepsilon",
        "epsilon" => r"\epsilon",
        "zeta" => r"\zeta",
        "eta" => r"\eta",
        "theta" => r"\theta",
        "Theta" => r"\Theta",
        "kappa" => r"\kappa",
        "lambda" => r"\lambda",
        "Lambda" => r"\Lambda",
        "mu" => r"\mu",
        "nu" => r"\nu",
        "xi" => r"\xi",
        "Xi" => r"\Xi",
        "rho" => r"\rho",
        "sigma" => r"\sigma",
        "Sigma" => r"\Sigma",
        "tau" => r"\tau",
        "phi" => r"\phi",
        "Phi" => r"\Phi",
        "chi" => r"\chi",
        "psi" => r"\psi",
        "Psi" => r"\Psi",
        "omega" => r"\omega",
        "Omega" => r"\Omega",
        _ => return None,
    })
}

struct Writer<'g> {
    graph: &'g Graph,
    style: Style,
    /// The LaTeX of each symbol, by id (for the LaTeX style).
    symbols: &'g [String],
    out: String,
}

impl Writer<'_> {
    fn latex(&self) -> bool {
        self.style == Style::Latex
    }

    fn open(&mut self) {
        self.out
            .push_str(if self.latex() { r"\left(" } else { "(" });
    }

    fn close(&mut self) {
        self.out
            .push_str(if self.latex() { r"\right)" } else { ")" });
    }

    fn paren(&mut self, needed: bool, body: impl FnOnce(&mut Self)) {
        if needed {
            self.open();
        }
        body(self);
        if needed {
            self.close();
        }
    }

    fn times(&mut self) {
        self.out.push_str(if self.latex() { r"\," } else { "*" });
    }

    /// A non-negative rational.
    fn magnitude(&mut self, r: &Rational) {
        let r = r.abs();
        if r.is_integer() || !self.latex() {
            self.out.push_str(&r.to_string());
        } else {
            self.out
                .push_str(&format!(r"\frac{{{}}}{{{}}}", r.numer(), r.denom()));
        }
    }

    /// Writes `e`; `context` is the binding strength of the surrounding operator (0 none,
    /// 1 sum, 2 product, 3 power). Nothing is written past [`MAX_DISPLAY_LENGTH`].
    fn write(&mut self, e: ExprId, context: u8) {
        if self.out.len() > MAX_DISPLAY_LENGTH {
            return;
        }
        let graph = self.graph;
        match graph.node(e) {
            Node::Const(c) => {
                let fraction = !c.is_integer() && !self.latex();
                let needs = (c.is_negative() && context >= 1) || (fraction && context >= 2);
                self.paren(needs, |w| {
                    if c.is_negative() {
                        w.out.push('-');
                    }
                    w.magnitude(c);
                });
            }
            Node::Symbol(s) => {
                let name = graph.symbol_name(*s);
                if self.latex() {
                    self.out.push_str(&self.symbols[s.0 as usize]);
                } else {
                    self.out.push_str(name);
                }
            }
            Node::Pi => self.out.push_str(if self.latex() { r"\pi" } else { "pi" }),
            Node::Undefined => self.out.push_str(if self.latex() {
                r"\mathrm{undefined}"
            } else {
                "undefined"
            }),
            Node::Add(c, terms) => self.write_sum(c, terms, context),
            Node::Mul(c, factors) if matches!(factors.as_slice(), [(t, 1)] if matches!(graph.node(*t), Node::Add(..))) =>
            {
                // c·(a + b) reads best distributed: 2*a + 2*b, 1 - eps.
                let Node::Add(k, terms) = graph.node(factors[0].0) else {
                    unreachable!("matched a sum")
                };
                let terms: Vec<_> = terms.iter().map(|(w, t)| (*c * *w, *t)).collect();
                self.write_sum(&(*c * *k), &terms, context);
            }
            Node::Mul(c, factors) => self.write_product(*c, factors, context),
            Node::Func(f, a) => self.write_function(*f, *a, 1),
            Node::Pow(a, b) => self.paren(context >= 3, |w| {
                w.write(*a, 3);
                if w.latex() {
                    w.out.push_str("^{");
                    w.write(*b, 0);
                    w.out.push('}');
                } else {
                    w.out.push('^');
                    w.write(*b, 3);
                }
            }),
        }
    }

    fn write_product(&mut self, c: Rational, factors: &[(ExprId, i64)], context: u8) {
        let graph = self.graph;
        // -a*(eps - 1) reads better as a*(1 - eps): the sign moves into a sum factor whose
        // constant is negative.
        let flipped = c
            .is_negative()
            .then(|| {
                factors.iter().position(|(b, n)| {
                    n.abs() == 1 && matches!(graph.node(*b), Node::Add(k, _) if k.is_negative())
                })
            })
            .flatten();
        let negative = c.is_negative() && flipped.is_none();
        self.paren(context >= 2 && negative || context >= 3, |w| {
            if negative {
                w.out.push('-');
            }
            let magnitude = c.abs();
            let numerator: Vec<(usize, ExprId, i64)> = factors
                .iter()
                .enumerate()
                .filter(|(_, (_, n))| *n > 0)
                .map(|(k, (b, n))| (k, *b, *n))
                .collect();
            let denominator: Vec<(usize, ExprId, i64)> = factors
                .iter()
                .enumerate()
                .filter(|(_, (_, n))| *n < 0)
                .map(|(k, (b, n))| (k, *b, -n))
                .collect();
            let integer = (magnitude.denom() != 1).then(|| magnitude.denom());
            let fraction = w.latex() && (integer.is_some() || !denominator.is_empty());
            if fraction {
                w.out.push_str(r"\frac{");
            }
            let mut first = true;
            if magnitude.numer() != 1 || numerator.is_empty() {
                w.out.push_str(&magnitude.numer().to_string());
                first = false;
            }
            for (k, b, n) in numerator {
                if !first {
                    w.times();
                }
                if Some(k) == flipped {
                    w.write_negated_sum(b);
                } else {
                    w.write_power(b, n);
                }
                first = false;
            }
            let count = usize::from(integer.is_some()) + denominator.len();
            if count > 0 {
                if fraction {
                    w.out.push_str("}{");
                } else {
                    w.out.push('/');
                }
                w.paren(count > 1 && !fraction, |w| {
                    let mut first = true;
                    if let Some(integer) = integer {
                        w.out.push_str(&integer.to_string());
                        first = false;
                    }
                    for (k, b, n) in denominator {
                        if !first {
                            w.times();
                        }
                        if Some(k) == flipped {
                            w.write_negated_sum(b);
                        } else if fraction && count == 1 && n == 1 {
                            // The fraction bar groups it: \frac{x}{a + b}.
                            w.write(b, 0);
                        } else {
                            w.write_power(b, n);
                        }
                        first = false;
                    }
                });
                if fraction {
                    w.out.push('}');
                }
            }
        });
    }

    /// `(-(a + b))`, bracketed: the sum `b` with every sign turned.
    fn write_negated_sum(&mut self, b: ExprId) {
        let Node::Add(constant, terms) = self.graph.node(b) else {
            unreachable!("a sum")
        };
        let negated: Vec<_> = terms.iter().map(|(v, t)| (-*v, *t)).collect();
        self.open();
        self.write_sum(&-*constant, &negated, 0);
        self.close();
    }

    fn write_sum(&mut self, c: &Rational, terms: &[(Rational, ExprId)], context: u8) {
        self.paren(context >= 2, |w| {
            let mut first = true;
            if c.is_positive() {
                w.magnitude(c);
                first = false;
            }
            for (v, t) in terms {
                let negative = v.is_negative();
                if first {
                    if negative {
                        w.out.push('-');
                    }
                } else {
                    w.out.push_str(if negative { " - " } else { " + " });
                }
                if v.abs().is_one() {
                    w.write(*t, 1);
                } else {
                    w.magnitude(v);
                    w.times();
                    w.write(*t, 2);
                }
                first = false;
            }
            if c.is_negative() {
                w.out.push_str(" - ");
                w.magnitude(c);
            }
        })
    }

    fn write_power(&mut self, base: ExprId, n: i64) {
        if n == 1 {
            return self.write(base, 2);
        }
        if self.latex() {
            if let Node::Func(f @ (Func::Sin | Func::Cos | Func::Tan), a) = self.graph.node(base) {
                // \sin^{2}\left(\theta\right)
                return self.write_function(*f, *a, n);
            }
            self.write(base, 3);
            self.out.push_str(&format!("^{{{n}}}"));
        } else {
            self.write(base, 3);
            self.out.push_str(&format!("^{n}"));
        }
    }

    /// `f(a)^n` (n = 1 for the function alone; n > 1 only for LaTeX's `\sin^{n}`).
    fn write_function(&mut self, f: Func, a: ExprId, n: i64) {
        if !self.latex() {
            self.out.push_str(f.name());
            self.out.push('(');
            self.write(a, 0);
            self.out.push(')');
            return;
        }
        if f == Func::Sqrt {
            self.out.push_str(r"\sqrt{");
            self.write(a, 0);
            self.out.push('}');
            return;
        }
        self.out.push('\\');
        self.out.push_str(f.name());
        if n != 1 {
            self.out.push_str(&format!("^{{{n}}}"));
        }
        self.open();
        self.write(a, 0);
        self.close();
    }
}
