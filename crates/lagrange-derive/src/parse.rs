//! Rust expressions (parsed with `syn`) to nodes of the expression DAG.
//!
//! Accepted: `+ - * /`, unary minus, parentheses, integer and decimal literals (read exactly),
//! identifiers, the methods `sin cos tan exp ln sqrt powi powf` (`x.sin()`), the same as free
//! functions (`sin(x)`, `powi(x, 2)`), `pi` (also `PI`, `std::f64::consts::PI`), and `dt(e)`
//! for the total time derivative. Anything else is an error that points at the offending part.

use crate::expr::{ExprId, Func, Graph, Rational};
use proc_macro2::Span;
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

/// Parses `text` as a Rust expression and builds it in `graph`.
pub fn parse_expression(
    graph: &mut Graph,
    text: &str,
    scope: &mut dyn Scope,
) -> Result<ExprId, ExprError> {
    if text.trim().is_empty() {
        return Err(ExprError {
            line: 1,
            column: 0,
            message: "empty expression".into(),
            help: Some("write an expression such as `0.5*m*dt(x).powi(2)`".into()),
        });
    }
    // Bounded before parsing: the parser, the builder and the drop of the syntax tree all
    // recurse, and a pathological expression must be an error, not a stack overflow.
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
    // Lex first: syn reports a lexing failure only as "cannot parse string into token stream".
    if let Err(e) = text.parse::<proc_macro2::TokenStream>() {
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
        return Err(ExprError::at(
            e.span(),
            format!("not a valid expression: {message}"),
        ));
    }
    let expr: Expr = syn::parse_str(text).map_err(|e| {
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
    })?;
    let mut builder = Builder { graph, scope };
    builder.build(&expr)
}

struct Builder<'a> {
    graph: &'a mut Graph,
    scope: &'a mut dyn Scope,
}

impl Builder<'_> {
    fn build(&mut self, expr: &Expr) -> Result<ExprId, ExprError> {
        match expr {
            Expr::Paren(inner) => self.build(&inner.expr),
            Expr::Group(inner) => self.build(&inner.expr),
            Expr::Lit(lit) => self.literal(&lit.lit),
            Expr::Unary(unary) => match unary.op {
                UnOp::Neg(_) => {
                    let a = self.build(&unary.expr)?;
                    Ok(self.graph.neg(a))
                }
                _ => Err(ExprError::at(unary.span(), "only unary minus is supported")),
            },
            Expr::Binary(binary) => {
                let a = self.build(&binary.left)?;
                let b = self.build(&binary.right)?;
                let g = &mut *self.graph;
                match binary.op {
                    BinOp::Add(_) => Ok(g.add(a, b)),
                    BinOp::Sub(_) => Ok(g.sub(a, b)),
                    BinOp::Mul(_) => Ok(g.mul(a, b)),
                    BinOp::Div(_) => {
                        if g.is_zero(b) {
                            return Err(ExprError::at(binary.right.span(), "division by zero"));
                        }
                        Ok(g.div(a, b))
                    }
                    BinOp::BitXor(_) => Err(ExprError::at(
                        binary.op.span(),
                        "`^` is exclusive-or in Rust, not a power",
                    )
                    .with_help("write `x.powi(2)` for an integer power, `x.powf(y)` otherwise")),
                    _ => Err(ExprError::at(
                        binary.op.span(),
                        "unsupported operator: use + - * / and the functions sin, cos, tan, exp, ln, sqrt, powi, powf",
                    )),
                }
            }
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
            Expr::MethodCall(call) => {
                let receiver = self.build(&call.receiver)?;
                let args: Vec<&Expr> = call.args.iter().collect();
                self.function(
                    &call.method.to_string(),
                    call.method.span(),
                    receiver,
                    &args,
                    0,
                )
            }
            Expr::Call(call) => {
                let Expr::Path(path) = &*call.func else {
                    return Err(ExprError::at(call.func.span(), "expected a function name"));
                };
                let name = path_name(&path.path);
                let name = name
                    .trim_start_matches("f64::")
                    .trim_start_matches("std::")
                    .to_string();
                let args: Vec<&Expr> = call.args.iter().collect();
                if name == "dt" {
                    if args.len() != 1 {
                        return Err(ExprError::at(
                            call.span(),
                            "`dt` takes one argument: dt(expr)",
                        ));
                    }
                    let inner = self.build(args[0])?;
                    return self
                        .scope
                        .time_derivative(self.graph, inner)
                        .map_err(|m| ExprError::at(call.span(), m));
                }
                let Some((first, rest)) = args.split_first() else {
                    return Err(ExprError::at(
                        call.span(),
                        format!("`{name}` needs an argument"),
                    ));
                };
                let receiver = self.build(first)?;
                self.function(&name, path.span(), receiver, rest, 1)
            }
            Expr::Cast(cast) => Err(ExprError::at(
                cast.span(),
                "casts are not needed: every value is f64",
            )
            .with_help("remove the `as ...`")),
            other => Err(ExprError::at(
                other.span(),
                "unsupported expression: use numbers, names, + - * /, parentheses, and the functions sin, cos, tan, exp, ln, sqrt, powi, powf, dt",
            )),
        }
    }

    /// Applies a named function to `receiver` and the remaining `args`; `offset` is how many
    /// arguments were consumed as the receiver (for error messages about arity).
    fn function(
        &mut self,
        name: &str,
        span: Span,
        receiver: ExprId,
        args: &[&Expr],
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
                let exponent = match integer_literal(args[0]) {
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
                let exponent = self.build(args[0])?;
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
