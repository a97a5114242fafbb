//! The derived equations of `slosh_vehicle`, symbolically, against eqs. (12)–(15) of the
//! paper term for term: every entry of M and F, in the project's conventions (row order
//! z, x, θ, φ; F = right-hand side minus the left-hand terms without accelerations), is
//! the paper's expression re-typed here by hand. Each entry must equal it exactly (their
//! difference simplifies to zero, and it vanishes at random points, which does not rely on
//! the simplifier) and must have no more terms than the paper's written out as a sum of
//! monomials: no terms that cancel are left.

use lagrange_derive::expr::{ExprId, Graph, Node};
use lagrange_derive::parse::{Scope, parse_expression};
use lagrange_derive::simplify::Simplifier;
use slosh_suite::Rng;

/// Eqs. (12)–(15): M row by row (columns z̈, ẍ, θ̈, φ̈), then F, as printed, with (15) as
/// it stands (the project's φ row is eq. (8) divided by m l², which is (15)).
const PAPER_MASS: [[&str; 4]; 4] = [
    [
        "1",
        "0",
        "eps*((theta + phi).cos() - beta*theta.cos())",
        "eps*(theta + phi).cos()",
    ],
    [
        "0",
        "1",
        "eps*((theta + phi).sin() - beta*theta.sin())",
        "eps*(theta + phi).sin()",
    ],
    [
        "eps*((theta + phi).cos() - beta*theta.cos())",
        "eps*((theta + phi).sin() - beta*theta.sin())",
        "rho.powi(2)*(1 - eps) + eps*beta.powi(2) + eps - 2*eps*beta*phi.cos()",
        "eps*(1 - beta*phi.cos())",
    ],
    [
        "(theta + phi).cos()",
        "(theta + phi).sin()",
        "1 - beta*phi.cos()",
        "1",
    ],
];

const PAPER_FORCING: [&str; 4] = [
    "-cz*(1 - eps)*z_dot + Fz*(1 - eps) - eps*beta*theta_dot.powi(2)*theta.sin() + eps*(theta_dot + phi_dot).powi(2)*(theta + phi).sin()",
    "-cx*(1 - eps)*x_dot + Fx*(1 - eps) + eps*beta*theta_dot.powi(2)*theta.cos() - eps*(theta_dot + phi_dot).powi(2)*(theta + phi).cos() - lambda",
    "-ctheta*(1 - eps)*theta_dot - eps*cphi*phi_dot + Mbar*(1 - eps) - eps*beta*phi_dot.powi(2)*phi.sin() - 2*eps*beta*theta_dot*phi_dot*phi.sin() + eps*lambda*beta*theta.sin() - eps*lambda*(theta + phi).sin() - kbar*(1 - eps)*theta",
    "-cphi*phi_dot + beta*theta_dot.powi(2)*phi.sin() - lambda*(theta + phi).sin()",
];

/// Names are the graph's symbols; `Fx` is the trim (21), F̄x = λ/(1 − ε).
struct Symbols;

impl Scope for Symbols {
    fn resolve(
        &mut self,
        graph: &mut Graph,
        name: &str,
    ) -> Result<ExprId, (String, Option<String>)> {
        if name == "Fx" {
            let lambda = graph.symbol("lambda");
            let one = graph.int(1);
            let eps = graph.symbol("eps");
            let e = graph.sub(one, eps);
            return Ok(graph.div(lambda, e));
        }
        Ok(graph.symbol(name))
    }

    fn time_derivative(&mut self, _: &mut Graph, _: ExprId) -> Result<ExprId, String> {
        Err("no time derivatives here".into())
    }
}

/// Number of terms of an expression as a sum.
fn terms(graph: &Graph, e: ExprId) -> usize {
    match graph.node(e) {
        Node::Const(c) if c.is_zero() => 0,
        Node::Add(c, terms) => terms.len() + usize::from(!c.is_zero()),
        Node::Mul(_, factors) => match factors.as_slice() {
            [(t, 1)] if matches!(graph.node(*t), Node::Add(..)) => terms(graph, *t),
            _ => 1,
        },
        _ => 1,
    }
}

#[test]
fn the_derived_equations_are_eqs_12_to_15_term_for_term() {
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/crates/slosh-model/models/slosh_vehicle.toml"
    );
    let generated = lagrange_derive::generate_file(std::path::Path::new(spec)).expect("derives");
    let variant = generated
        .variants
        .into_iter()
        .find(|v| v.equations.variant == "nondimensional")
        .expect("the nondimensional variant");
    let mut eq = variant.equations;
    let nq = eq.nq();
    let names: Vec<String> = eq.coordinates.iter().map(|c| c.name.clone()).collect();
    let mut simplifier = Simplifier::new();
    let mut entries = Vec::new();
    for i in 0..nq {
        for j in 0..nq {
            entries.push((
                format!("M[{}][{}]", names[i], names[j]),
                eq.mass[i * nq + j],
                PAPER_MASS[i][j],
            ));
        }
        entries.push((format!("F[{}]", names[i]), eq.forcing[i], PAPER_FORCING[i]));
    }
    let mut rng = Rng::new(12);
    let points: Vec<Vec<f64>> = (0..50)
        .map(|_| rng.vector(eq.graph.symbol_count() + 64, -2.0, 2.0))
        .collect();
    for (what, ours, text) in entries {
        let graph = &mut eq.graph;
        let paper = parse_expression(graph, text, &mut Symbols).expect("the paper's entry parses");
        let expanded = simplifier.expanded(graph, paper);
        let difference = graph.sub(ours, paper);
        let difference = simplifier.expanded(graph, difference);
        assert!(
            graph.is_zero(difference),
            "{what}: ours {} differs from the paper's {text} by {}",
            graph.display(ours),
            graph.display(difference)
        );
        for point in &points {
            let values = graph.eval(&[ours, paper], point);
            let scale = 1.0 + values[1].abs();
            assert!(
                (values[0] - values[1]).abs() <= 1e-13 * scale,
                "{what}: {} against {} at a random point",
                values[0],
                values[1]
            );
        }
        assert!(
            terms(graph, ours) <= terms(graph, expanded),
            "{what}: ours has {} terms, the paper's {} ({} against {text})",
            terms(graph, ours),
            terms(graph, expanded),
            graph.display(ours)
        );
    }
}
