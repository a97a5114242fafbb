//! The derived equations for people: `slosh model NAME --equations` as text, `--latex` as a
//! LaTeX `align` of M(q) q̈ = F ready for a paper, `--format json` as expression strings per
//! entry. All three show the simplified forms the generated code evaluates.

use crate::expr::{ExprId, Graph, Node};
use crate::mechanics::Equations;
use crate::render::latex_symbols;
use serde_json::{Value, json};

/// The readable equations of a variant, one row per coordinate.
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

/// Whether an expression is written as a sum at its top (and needs brackets as a factor).
fn is_sum(g: &Graph, e: ExprId) -> bool {
    match g.node(e) {
        Node::Add(..) => true,
        Node::Mul(_, factors) => {
            matches!(factors.as_slice(), [(t, 1)] if matches!(g.node(*t), Node::Add(..)))
        }
        _ => false,
    }
}

/// The left-hand side Σⱼ Mᵢⱼ q̈ⱼ of row `i` in LaTeX (`symbols`: [`latex_symbols`]).
fn latex_row(eq: &Equations, i: usize, symbols: &[String]) -> String {
    let g = &eq.graph;
    let nq = eq.nq();
    let mut out = String::new();
    for (j, c) in eq.coordinates.iter().enumerate() {
        let m = eq.mass[i * nq + j];
        if g.is_zero(m) {
            continue;
        }
        let acceleration = &symbols[c.acceleration.0 as usize];
        let coefficient = if g.as_const(m).is_some_and(|one| one.is_one()) {
            String::new()
        } else if is_sum(g, m) {
            format!(r"\left({}\right)", g.latex_with(m, symbols))
        } else {
            format!(r"{}\,", g.latex_with(m, symbols))
        };
        let term = format!("{coefficient}{acceleration}");
        match (out.is_empty(), term.strip_prefix('-')) {
            (true, _) => out.push_str(&term),
            (false, Some(rest)) => out.push_str(&format!(" - {rest}")),
            (false, None) => out.push_str(&format!(" + {term}")),
        }
    }
    if out.is_empty() { "0".to_string() } else { out }
}

/// The equations M(q) q̈ = F(q, q̇) as a LaTeX `align` environment, one row per coordinate
/// (amsmath), with a comment naming the model and the scaled rows.
pub fn equations_latex(eq: &Equations) -> String {
    let g = &eq.graph;
    let mut out = format!(
        "% {}: M(q) q'' = F(q, q'), derived from its Lagrangian (amsmath `align`).\n",
        eq.model_name
    );
    for (c, scale) in eq.coordinates.iter().zip(&eq.row_scale) {
        if let Some(s) = scale {
            out.push_str(&format!("% The row of `{}` is scaled by {s}.\n", c.name));
        }
    }
    out.push_str("\\begin{align}\n");
    let symbols = latex_symbols(g);
    let rows: Vec<String> = (0..eq.nq())
        .map(|i| {
            let right = g.latex_with(eq.forcing[i], &symbols);
            format!("  {} &= {right}", latex_row(eq, i, &symbols))
        })
        .collect();
    out.push_str(&rows.join(" \\\\\n"));
    out.push_str("\n\\end{align}\n");
    out
}

/// The equations as JSON: coordinates, parameters, T and V (or L), the derived parameters,
/// and every entry of M and F as text and as LaTeX.
pub fn equations_json(eq: &Equations) -> String {
    let g = &eq.graph;
    let nq = eq.nq();
    let symbols = latex_symbols(g);
    let both = |e: ExprId| json!({ "text": g.display(e), "latex": g.latex_with(e, &symbols) });
    let optional = |e: Option<ExprId>| e.map_or(Value::Null, both);
    let mass: Vec<Value> = (0..nq)
        .map(|i| Value::Array((0..nq).map(|j| both(eq.mass[i * nq + j])).collect()))
        .collect();
    let derived: serde_json::Map<String, Value> = eq
        .derived
        .iter()
        .map(|(d, e)| (d.name.text.clone(), both(*e)))
        .collect();
    let value = json!({
        "model": eq.model_name,
        "variant": eq.variant,
        "coordinates": eq.coordinates.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
        "parameters": eq.parameters.iter().map(|p| p.name.text.clone()).collect::<Vec<_>>(),
        "kinetic": optional(eq.kinetic),
        "potential": optional(eq.potential),
        "lagrangian": both(eq.lagrangian),
        "derived": derived,
        "mass": mass,
        "forcing": eq.forcing.iter().map(|&f| both(f)).collect::<Vec<_>>(),
        "row_scale": eq.row_scale,
    });
    serde_json::to_string_pretty(&value).expect("JSON of strings") + "\n"
}
