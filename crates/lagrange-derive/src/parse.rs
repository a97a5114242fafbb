//! Rust expressions (parsed with `syn`) to nodes of the expression DAG.
//!
//! Accepted: `+ - * /`, unary minus, parentheses, integer and decimal literals (read exactly),
//! identifiers, the methods `sin cos tan exp ln sqrt powi powf` (`x.sin()`), the same as free
//! functions (`sin(x)`, `powi(x, 2)`), `pi` (also `PI`, `std::f64::consts::PI`), and `dt(e)`
//! for the total time derivative. Anything else is an error that points at the offending part.

use crate::expr::{ExprId, Func, Graph, Node, Rational};
use proc_macro2::{Span, TokenStream, TokenTree};
use syn::spanned::Spanned;
use syn::{BinOp, Expr, Lit, UnOp};

/// Largest integer exponent accepted in `powi`; larger ones only make expressions explode.
pub const MAX_POWI: i64 = 64;

/// Where in an expression's text an error is (1-based line, 0-based column in characters),
/// and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct ExprError {
    pub line: usize,
    pub column: usize,
    pub message: String,
    pub help: Option<String>,
}

impl ExprError {
    fn at(span: Span, message: impl Into<String>) -> ExprError {
        let start = span.start();
        ExprError {
            line: start.line.max(1),
            column: start.column,
            message: message.into(),
            help: None,
        }
    }

    fn with_help(mut self, help: impl Into<String>) -> ExprError {
        self.help = Some(help.into());
        self
    }
}

/// What names mean where an expression is parsed.
pub trait Scope {
    /// The node an identifier stands for, or a message (with optional help) if it is unknown.
    fn resolve(
        &mut self,
        graph: &mut Graph,
        name: &str,
    ) -> Result<ExprId, (String, Option<String>)>;

    /// The total time derivative of `e`, or a message explaining why it is not available here.
    fn time_derivative(&mut self, graph: &mut Graph, e: ExprId) -> Result<ExprId, String>;
}

/// The longest expression, in bytes.
pub const MAX_LENGTH: usize = 20_000;
/// The deepest nesting of brackets in an expression.
pub const MAX_NESTING: usize = 64;
/// The largest depth of an expression once the definitions it uses are substituted (`x` has
/// depth 1, `sin(x)` 2, `k*sin(x)` 3): a chain of definitions that each apply a function to
/// the previous one nests one level deeper per definition, past what brackets bound.
pub const MAX_DEPTH: usize = 1_000;

/// The longest run of operator characters (`- -x`, `std::f64::consts::PI` has runs of two);
/// syn parses each prefix operator by recursion.
pub const MAX_OPERATOR_RUN: usize = 8;

/// What the parser says about syntax outside the expression language, and about operators
/// other than `+ - * /`.
const UNSUPPORTED_EXPRESSION: &str = "unsupported expression: use numbers, names, + - * /, parentheses, and the functions sin, cos, tan, exp, ln, sqrt, powi, powf, dt, diff";
const UNSUPPORTED_OPERATOR: &str =
    "unsupported operator: use + - * / and the functions sin, cos, tan, exp, ln, sqrt, powi, powf";

/// Rust's keywords (strict and reserved, edition 2024): no name in a spec may be one, since
/// names become identifiers in the generated code.
pub const KEYWORDS: &[&str] = &[
    "_", "abstract", "as", "async", "await", "become", "box", "break", "const", "continue",
    "crate", "do", "dyn", "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if",
    "impl", "in", "let", "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub",
    "ref", "return", "Self", "self", "static", "struct", "super", "trait", "true", "try", "type",
    "typeof", "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
];

/// Parses `text` as a Rust expression and builds it in `graph`.
///
/// Everything that recurses here is bounded first: the parser, the builder and the drop of the
/// syntax tree recurse into brackets (at most [`MAX_NESTING`] deep) and into prefix operators
/// (at most [`MAX_OPERATOR_RUN`] in a row), and the tokens that would let syn recurse once per
/// token (closures, generics, references, assignments, keywords) are refused before it sees
/// them. Chains such as `a + b + c` and `x.sin().cos()` are built in a loop. The expression
/// built may be at most [`MAX_DEPTH`] deep with its definitions substituted.
pub fn parse_expression(
    graph: &mut Graph,
    text: &str,
    scope: &mut dyn Scope,
) -> Result<ExprId, ExprError> {
    check_length(text)?;
    check_nesting(text)?;
    check_tokens(lex(text)?, &mut 0)?;
    let expr = parse_syntax(text)?;
    let mut builder = Builder { graph, scope };
    builder.build(expr)
}

fn check_length(text: &str) -> Result<(), ExprError> {
    if text.trim().is_empty() {
        return Err(ExprError {
            line: 1,
            column: 0,
            message: "empty expression".into(),
            help: Some("write an expression such as `0.5*m*dt(x).powi(2)`".into()),
        });
    }
    if text.len() > MAX_LENGTH {
        return Err(ExprError {
            line: 1,
            column: 0,
            message: format!(
                "the expression is {} bytes long, more than {MAX_LENGTH}",
                text.len()
            ),
            help: Some("name its parts in [definitions] and combine them".into()),
        });
    }
    Ok(())
}

/// Checked on the characters, before the lexer, which recurses into brackets.
fn check_nesting(text: &str) -> Result<(), ExprError> {
    let mut depth = 0usize;
    for (line, content) in text.lines().enumerate() {
        for (column, c) in content.chars().enumerate() {
            match c {
                '(' | '[' | '{' => depth += 1,
                ')' | ']' | '}' => depth = depth.saturating_sub(1),
                _ => {}
            }
            if depth > MAX_NESTING {
                return Err(ExprError {
                    line: line + 1,
                    column,
                    message: format!("brackets nest deeper than {MAX_NESTING} levels here"),
                    help: Some("name inner parts in [definitions]".into()),
                });
            }
        }
    }
    Ok(())
}

/// The tokens of the text; a lexing failure points at its character (syn would only say
/// "cannot parse string into token stream").
fn lex(text: &str) -> Result<TokenStream, ExprError> {
    text.parse::<TokenStream>().map_err(|e| {
        let start = e.span().start();
        let at = text
            .lines()
            .nth(start.line.max(1) - 1)
            .and_then(|l| l.chars().nth(start.column));
        let message = match at {
            Some(c @ ('(' | '[' | '{')) => format!("this `{c}` is never closed"),
            Some(c @ (')' | ']' | '}')) => format!("unmatched `{c}`"),
            Some(c) => format!("unexpected character {c:?}"),
            None => "unbalanced parentheses".to_string(),
        };
        ExprError::at(e.span(), format!("not a valid expression: {message}"))
    })
}

/// Refuses the tokens with which syn's parser would recurse once per token, within the
/// length limit: long runs of operators (`- - - x`), the punctuation of closures, generics,
/// references, negation and assignment, and keywords (`return return x`, `else if`). None of
/// them has a meaning in an expression; `as` goes through, to be refused with advice.
/// `run` counts the operator characters just before this stream.
fn check_tokens(tokens: TokenStream, run: &mut usize) -> Result<(), ExprError> {
    for token in tokens {
        match token {
            TokenTree::Group(group) => {
                *run = 0;
                check_tokens(group.stream(), &mut 0)?;
            }
            TokenTree::Punct(punct) => {
                if matches!(punct.as_char(), '|' | '&' | '!' | '<' | '>' | '=' | '\'') {
                    return Err(ExprError::at(punct.span(), UNSUPPORTED_OPERATOR));
                }
                *run += 1;
                if *run > MAX_OPERATOR_RUN {
                    return Err(ExprError::at(
                        punct.span(),
                        format!("more than {MAX_OPERATOR_RUN} operators in a row"),
                    ));
                }
            }
            TokenTree::Ident(ident) => {
                *run = 0;
                let name = ident.to_string();
                if name != "as" && KEYWORDS.contains(&name.as_str()) {
                    return Err(ExprError::at(ident.span(), UNSUPPORTED_EXPRESSION));
                }
            }
            TokenTree::Literal(_) => *run = 0,
        }
    }
    Ok(())
}

fn parse_syntax(text: &str) -> Result<Expr, ExprError> {
    syn::parse_str(text).map_err(|e| {
        let mut err = ExprError::at(e.span(), format!("not a valid expression: {e}"));
        let start = e.span().start();
        if e.to_string().starts_with("unexpected end of input")
            && (start.line, start.column) <= (1, 0)
        {
            // At the top level syn places this error at the start of the text (inside
            // parentheses, at the closing one); it belongs at the end.
            let end = text.trim_end();
            err.line = end.matches('\n').count() + 1;
            err.column = end[end.rfind('\n').map_or(0, |i| i + 1)..].chars().count();
        }
        if text.contains('^') {
            err = err.with_help("powers are written `x.powi(2)` or `x.powf(0.5)`, not `x^2`");
        }
        err
    })
}

struct Builder<'a> {
    graph: &'a mut Graph,
    scope: &'a mut dyn Scope,
}

/// What one link of a chain applies to the value built below it: `+ b` in `a + b`, `.sin()`
/// in `x.sin()`.
enum Link {
    Binary(BinOp, Box<Expr>),
    Method(syn::Ident, Vec<Expr>),
}

/// Splits a chain into its innermost operand and its links, outermost first: `a + b - c`
/// into `a` and [`- c`, `+ b`]. The syntax tree is taken apart on the way, so that dropping it
/// does not recurse down the chain either.
fn unchain(mut expr: Expr) -> (Expr, Vec<Link>) {
    let mut links = Vec::new();
    loop {
        expr = match expr {
            Expr::Binary(binary) => {
                links.push(Link::Binary(binary.op, binary.right));
                *binary.left
            }
            Expr::MethodCall(call) => {
                links.push(Link::Method(call.method, call.args.into_iter().collect()));
                *call.receiver
            }
            operand => return (operand, links),
        }
    }
}

impl Builder<'_> {
    /// Builds a chain in a loop and its operands by recursion, which brackets bound.
    fn build(&mut self, expr: Expr) -> Result<ExprId, ExprError> {
        let (operand, links) = unchain(expr);
        let mut value = self.operand(operand)?;
        for link in links.into_iter().rev() {
            value = match link {
                Link::Binary(op, right) => self.binary(value, op, right)?,
                Link::Method(method, args) => {
                    let value =
                        self.function(&method.to_string(), method.span(), value, args, 0)?;
                    self.grown(value, method.span())?
                }
            };
        }
        Ok(value)
    }

    /// `value`, unless building it exhausted the graph or nested it deeper than [`MAX_DEPTH`];
    /// then an error at `span`, where it was built.
    fn grown(&self, value: ExprId, span: Span) -> Result<ExprId, ExprError> {
        if self.graph.exhausted().is_some() {
            return Err(ExprError::at(
                span,
                format!(
                    "the expressions grew past the generator's budget ({} nodes and operands) here",
                    self.graph.budget().size
                ),
            )
            .with_help("the spec's expressions, with their definitions substituted, are too large: a chain of definitions that each add to the previous one (`d2 = \"d1 + c\"`) copies the sum each time, so add the parts in one expression (`d = \"a + b + c\"`), or split the model"));
        }
        let depth = self.graph.depth(value);
        if depth > MAX_DEPTH {
            return Err(ExprError::at(
                span,
                format!(
                    "the expression is nested {depth} operations deep here with its definitions substituted, more than {MAX_DEPTH}"
                ),
            )
            .with_help("a chain of definitions that each apply a function to the previous one nests one level per definition: shorten the chain"));
        }
        Ok(value)
    }

    fn binary(&mut self, a: ExprId, op: BinOp, right: Box<Expr>) -> Result<ExprId, ExprError> {
        let zero_divisor = matches!(op, BinOp::Div(_)).then(|| right.span());
        let b = self.build(*right)?;
        let g = &mut *self.graph;
        let value = match op {
            BinOp::Add(_) => g.add(a, b),
            BinOp::Sub(_) => g.sub(a, b),
            BinOp::Mul(_) => g.mul(a, b),
            BinOp::Div(_) => {
                if g.is_zero(b) {
                    let span = zero_divisor.expect("a division has a divisor");
                    return Err(ExprError::at(span, "division by zero"));
                }
                g.div(a, b)
            }
            BinOp::BitXor(_) => {
                return Err(
                    ExprError::at(op.span(), "`^` is exclusive-or in Rust, not a power")
                        .with_help("write `x.powi(2)` for an integer power, `x.powf(y)` otherwise"),
                );
            }
            _ => return Err(ExprError::at(op.span(), UNSUPPORTED_OPERATOR)),
        };
        self.grown(value, op.span())
    }

    /// Everything but a chain: these nest only inside brackets or prefix operators.
    fn operand(&mut self, expr: Expr) -> Result<ExprId, ExprError> {
        match expr {
            Expr::Paren(inner) => self.build(*inner.expr),
            Expr::Group(inner) => self.build(*inner.expr),
            Expr::Lit(lit) => self.literal(&lit.lit),
            Expr::Unary(unary) => match unary.op {
                UnOp::Neg(minus) => {
                    let a = self.build(*unary.expr)?;
                    let value = self.graph.neg(a);
                    self.grown(value, minus.span)
                }
                _ => Err(ExprError::at(unary.span(), "only unary minus is supported")),
            },
            Expr::Path(path) => {
                let name = path_name(&path.path);
                match name.as_str() {
                    "pi" | "PI" | "std::f64::consts::PI" | "f64::consts::PI" | "consts::PI" => {
                        return Ok(self.graph.pi());
                    }
                    _ => {}
                }
                self.scope
                    .resolve(self.graph, &name)
                    .map_err(|(message, help)| ExprError {
                        help,
                        ..ExprError::at(path.span(), message)
                    })
            }
            Expr::Call(call) => {
                let Expr::Path(path) = &*call.func else {
                    return Err(ExprError::at(call.func.span(), "expected a function name"));
                };
                let span = path.span();
                let name = path_name(&path.path);
                let name = name
                    .trim_start_matches("f64::")
                    .trim_start_matches("std::")
                    .to_string();
                let mut args: Vec<Expr> = call.args.into_iter().collect();
                if name == "dt" {
                    if args.len() != 1 {
                        return Err(ExprError::at(span, "`dt` takes one argument: dt(expr)"));
                    }
                    let inner = self.build(args.remove(0))?;
                    let value = self
                        .scope
                        .time_derivative(self.graph, inner)
                        .map_err(|m| ExprError::at(span, m))?;
                    return self.grown(value, span);
                }
                if name == "diff" {
                    return self.partial_derivative(span, args);
                }
                if args.is_empty() {
                    return Err(ExprError::at(span, format!("`{name}` needs an argument")));
                }
                let receiver = self.build(args.remove(0))?;
                let value = self.function(&name, span, receiver, args, 1)?;
                self.grown(value, span)
            }
            Expr::Cast(cast) => Err(ExprError::at(
                cast.span(),
                "casts are not needed: every value is f64",
            )
            .with_help("remove the `as ...`")),
            other => Err(ExprError::at(other.span(), UNSUPPORTED_EXPRESSION)),
        }
    }

    /// `diff(e, q)`: the partial derivative of `e` with respect to the coordinate, velocity
    /// or parameter `q`.
    fn partial_derivative(&mut self, span: Span, mut args: Vec<Expr>) -> Result<ExprId, ExprError> {
        const USE: &str = "`diff` takes an expression and a name: diff(expr, q)";
        if args.len() != 2 {
            return Err(ExprError::at(span, USE));
        }
        let wrt = args.pop().expect("two arguments");
        let wrt_span = wrt.span();
        let inner = self.build(args.pop().expect("two arguments"))?;
        let symbol = self.build(wrt)?;
        let Node::Symbol(s) = *self.graph.node(symbol) else {
            return Err(ExprError::at(wrt_span, USE).with_help(
                "differentiate with respect to a coordinate, a velocity (`x_dot`) or a parameter, not an expression or a definition",
            ));
        };
        let value = self.graph.diff(inner, s);
        self.grown(value, span)
    }

    /// Applies a named function to `receiver` and the remaining `args`; `offset` is how many
    /// arguments were consumed as the receiver (for error messages about arity).
    fn function(
        &mut self,
        name: &str,
        span: Span,
        receiver: ExprId,
        args: Vec<Expr>,
        offset: usize,
    ) -> Result<ExprId, ExprError> {
        let expect = |n: usize| -> Result<(), ExprError> {
            if args.len() == n {
                Ok(())
            } else {
                Err(ExprError::at(
                    span,
                    format!(
                        "`{name}` takes {} argument(s), found {}",
                        n + offset,
                        args.len() + offset
                    ),
                ))
            }
        };
        if let Some(f) = Func::from_name(name) {
            expect(0)?;
            return Ok(self.graph.func(f, receiver));
        }
        match name {
            "powi" => {
                expect(1)?;
                let exponent = match integer_literal(&args[0]) {
                    Some(n) if n.abs() <= MAX_POWI => n,
                    Some(n) => {
                        return Err(ExprError::at(
                            args[0].span(),
                            format!("exponent {n} is too large: powi accepts |n| <= {MAX_POWI}"),
                        ));
                    }
                    None => {
                        return Err(ExprError::at(args[0].span(), "`powi` needs an integer literal exponent")
                            .with_help("use `powf` for a non-integer or symbolic exponent"));
                    }
                };
                Ok(self.graph.powi(receiver, exponent))
            }
            "powf" => {
                expect(1)?;
                let exponent = self.build(args.into_iter().next().expect("one argument"))?;
                Ok(self.graph.pow(receiver, exponent))
            }
            "recip" => {
                expect(0)?;
                Ok(self.graph.powi(receiver, -1))
            }
            _ => Err(ExprError::at(span, format!("unknown function `{name}`")).with_help(
                "available: sin, cos, tan, exp, ln, sqrt, powi, powf, recip, dt (as `x.sin()` or `sin(x)`)",
            )),
        }
    }

    fn literal(&mut self, lit: &Lit) -> Result<ExprId, ExprError> {
        let (digits, suffix) = match lit {
            Lit::Int(int) => (int.base10_digits().to_string(), int.suffix().to_string()),
            Lit::Float(float) => (
                float.base10_digits().to_string(),
                float.suffix().to_string(),
            ),
            _ => return Err(ExprError::at(lit.span(), "expected a number")),
        };
        if !matches!(suffix.as_str(), "" | "f64" | "f32" | "i32" | "i64") {
            return Err(ExprError::at(
                lit.span(),
                format!("unexpected literal suffix `{suffix}`"),
            ));
        }
        match Rational::from_decimal(&digits) {
            Some(value) => Ok(self.graph.constant(value)),
            None => Err(ExprError::at(
                lit.span(),
                format!("number `{digits}` is out of range"),
            )),
        }
    }
}

fn path_name(path: &syn::Path) -> String {
    path.segments
        .iter()
        .map(|s| s.ident.to_string())
        .collect::<Vec<_>>()
        .join("::")
}

fn integer_literal(expr: &Expr) -> Option<i64> {
    match expr {
        Expr::Lit(lit) => match &lit.lit {
            Lit::Int(int) => int.base10_parse().ok(),
            _ => None,
        },
        Expr::Unary(unary) if matches!(unary.op, UnOp::Neg(_)) => {
            integer_literal(&unary.expr).map(|n| -n)
        }
        Expr::Paren(p) => integer_literal(&p.expr),
        _ => None,
    }
}
