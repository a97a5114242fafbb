//! Specs that would exhaust the generator: each stops with a located error.

fn paper_spec() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../slosh-model/models/slosh_vehicle.toml"
    ))
    .unwrap()
}

fn with_potential(term: &str) -> String {
    paper_spec().replace(
        "V = \"m0*g*x + m*g*x_p + 0.5*k*theta.powi(2)\"",
        &format!("V = \"m0*g*x + m*g*x_p + 0.5*k*theta.powi(2) + {term}\""),
    )
}

fn error(spec: &str) -> String {
    match lagrange_derive::generate_str("limits.toml", "limits", spec) {
        Ok(_) => panic!("the spec built"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn deeply_nested_brackets_are_a_located_error_not_a_stack_overflow() {
    let line = paper_spec()
        .lines()
        .position(|l| l.starts_with("V = "))
        .unwrap()
        + 1;
    for depth in [65usize, 1_000, 9_000] {
        let term = format!("{}k{}", "(".repeat(depth), ")".repeat(depth));
        let e = error(&with_potential(&term));
        assert!(e.contains("nest deeper than 64"), "{e}");
        assert!(e.starts_with(&format!("limits.toml:{line}:")), "{e}");
    }
    // 64 levels still build.
    let term = format!("{}k{}", "(".repeat(64), ")".repeat(64));
    lagrange_derive::generate_str("limits.toml", "limits", &with_potential(&term)).unwrap();
}

#[test]
fn an_overlong_expression_is_an_error() {
    let term = vec!["k"; 12_000].join(" + ");
    let e = error(&with_potential(&term));
    assert!(
        e.contains("more than 20000") && e.contains("[definitions]"),
        "{e}"
    );
}

#[test]
fn long_chains_within_the_limit_build_on_the_threads_of_the_variants() {
    // Close to the limits: a sum of 1,900 terms and 300 nested calls (whose derivatives are
    // near the budget for generated code), through the derivation that runs one thread per
    // variant.
    let sum = vec!["k*theta"; 1_900].join(" + ");
    lagrange_derive::generate_str("limits.toml", "limits", &with_potential(&sum)).unwrap();
    let calls = format!("theta{}", ".sin()".repeat(300));
    lagrange_derive::generate_str("limits.toml", "limits", &with_potential(&calls)).unwrap();
}

#[test]
fn coefficients_beyond_128_bits_are_an_error_with_advice() {
    let e = error(&with_potential(
        "0.12345678901234567*0.98765432109876543*0.19283746564738291*0.56473829101928374*theta.powi(2)",
    ));
    assert!(e.contains("outgrew 128-bit integers"), "{e}");
    assert!(e.contains("as parameters instead of literals"), "{e}");
}

#[test]
fn integer_exponents_that_overflow_are_an_error_not_wrapped() {
    // 64^11 = 2^66: the exponent of x would wrap around to 0, and V lose the term silently.
    let e = error(&with_potential(&format!("theta{}", ".powi(64)".repeat(11))));
    assert!(e.contains("an integer exponent ±2³¹"), "{e}");
    // A chain of squarings does the same through definitions.
    let mut spec = paper_spec();
    let mut definitions = String::from("s0 = \"theta\"\n");
    for i in 1..40 {
        definitions.push_str(&format!("s{i} = \"s{}*s{}\"\n", i - 1, i - 1));
    }
    spec = spec.replacen(
        "[definitions]\n",
        &format!("[definitions]\n{definitions}"),
        1,
    );
    spec = spec.replace(
        "V = \"m0*g*x + m*g*x_p + 0.5*k*theta.powi(2)\"",
        "V = \"m0*g*x + m*g*x_p + 0.5*k*theta.powi(2) + s39\"",
    );
    let e = error(&spec);
    assert!(e.contains("an integer exponent ±2³¹"), "{e}");
}

#[test]
fn prefix_operators_closures_and_keywords_are_refused_before_parsing() {
    // Each of these made syn's parser recurse once per token: a stack overflow within the
    // length limit. They are refused at their first offending token.
    let line = paper_spec()
        .lines()
        .position(|l| l.starts_with("V = "))
        .unwrap()
        + 1;
    // The term starts at this column of the line: after `V = "... + (`.
    let start = "V = \"m0*g*x + m*g*x_p + 0.5*k*theta.powi(2) + (".len() + 1;
    for (term, offset, message) in [
        (
            format!("k*{}theta", "-".repeat(19_000)),
            9,
            "more than 8 operators in a row",
        ),
        (
            "|| ".repeat(6_000),
            0,
            "unsupported operator: use + - * / and the functions sin, cos, tan, exp, ln, sqrt, powi, powf",
        ),
        (
            format!("{}theta", "return ".repeat(2_800)),
            0,
            "unsupported expression: use numbers, names, + - * /, parentheses, and the functions sin, cos, tan, exp, ln, sqrt, powi, powf, dt, diff",
        ),
    ] {
        let e = error(&with_potential(&format!("({term})")));
        let expected = format!("limits.toml:{line}:{}: error: {message}", start + offset);
        assert_eq!(e, expected);
    }
}

#[test]
fn a_graph_stops_at_its_budget() {
    use lagrange_derive::expr::{Budget, Exhaustion, Func, Graph};
    // Depth: the eleventh nested sine is one level too many.
    let mut g = Graph::with_budget(Budget {
        size: 1_000,
        depth: 10,
    });
    let mut e = g.symbol("x");
    for _ in 0..9 {
        e = g.func(Func::Sin, e);
    }
    assert_eq!((g.depth(e), g.exhausted()), (10, None));
    let deeper = g.func(Func::Sin, e);
    assert_eq!(g.exhausted(), Some(Exhaustion::Depth));
    // From then on nothing new is made: new expressions are undefined, old ones stay.
    let x = g.symbol("x");
    let y = g.symbol("y");
    let sum = g.add(x, deeper);
    assert_eq!(g.display(sum), "undefined");
    assert_eq!(g.display(y), "undefined");
    let sine = g.func(Func::Sin, x);
    assert_eq!(g.display(sine), "sin(x)");

    // Size: nodes and operands, a product of 40 factors counting 41.
    let mut g = Graph::with_budget(Budget {
        size: 100,
        depth: 10,
    });
    let factors: Vec<_> = (0..40).map(|i| g.symbol(&format!("x{i}"))).collect();
    assert_eq!(g.size(), 40);
    let product = g.product(&factors);
    assert_eq!((g.size(), g.exhausted()), (81, None));
    let x0 = g.symbol_id("x0");
    let derivative = g.diff(product, x0);
    assert_eq!(g.exhausted(), Some(Exhaustion::Size));
    assert_eq!(g.display(derivative), "undefined");
}
