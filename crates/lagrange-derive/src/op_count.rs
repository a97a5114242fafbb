//! Operation counts of generated code: how much arithmetic each emitted function does.
//!
//! An operation is a binary or unary arithmetic operator (`+ - * /`, compound assignments
//! included) or a call of an elementary method (`sin_cos` counts once). Counting tokens of the
//! emitted source, rather than nodes of the graph, measures what the compiler is given.

use proc_macro2::{Delimiter, TokenStream, TokenTree};
use std::str::FromStr;

/// The methods counted as one operation each.
const METHODS: &[&str] = &[
    "sin", "cos", "sin_cos", "tan", "exp", "ln", "sqrt", "powi", "powf", "recip", "abs",
];

/// The operations of every function of a generated source, by function name, in order; an
/// empty list if the source does not parse as tokens.
pub fn operation_counts(source: &str) -> Vec<(String, usize)> {
    let Ok(tokens) = TokenStream::from_str(source) else {
        return Vec::new();
    };
    let mut counts = Vec::new();
    let mut name: Option<String> = None;
    let mut after_fn = false;
    for token in tokens {
        match &token {
            TokenTree::Ident(i) if i == "fn" => after_fn = true,
            TokenTree::Ident(i) if after_fn => {
                name = Some(i.to_string());
                after_fn = false;
            }
            TokenTree::Group(g) if g.delimiter() == Delimiter::Brace => {
                if let Some(n) = name.take() {
                    counts.push((n, operations(g.stream())));
                }
            }
            _ => {}
        }
    }
    counts
}

/// The operations in a token stream, groups included.
fn operations(tokens: TokenStream) -> usize {
    let tokens: Vec<TokenTree> = tokens.into_iter().collect();
    let mut count = 0;
    for (k, token) in tokens.iter().enumerate() {
        let next = tokens.get(k + 1);
        match token {
            TokenTree::Group(g) => count += operations(g.stream()),
            TokenTree::Punct(p) if matches!(p.as_char(), '+' | '-' | '*' | '/') => {
                // `->` is no operation; `+=` counts once (the `=` is not an operator here).
                let arrow = p.as_char() == '-'
                    && matches!(next, Some(TokenTree::Punct(q)) if q.as_char() == '>');
                if !arrow {
                    count += 1;
                }
            }
            TokenTree::Ident(i) if METHODS.iter().any(|m| i == m) => {
                let dot =
                    k > 0 && matches!(&tokens[k - 1], TokenTree::Punct(q) if q.as_char() == '.');
                if dot {
                    count += 1;
                }
            }
            _ => {}
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_operators_and_methods_per_function() {
        let source = "fn a(x: f64) -> f64 { let (s, c) = x.sin_cos(); -s * c + x.powi(2) / 3.0 }\n\
                      fn b(y: &mut f64) { *y += 1.0; }";
        assert_eq!(
            operation_counts(source),
            vec![("a".to_string(), 6), ("b".to_string(), 2)]
        );
    }
}
