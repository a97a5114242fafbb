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
    // Close to the limits: a sum of 1,900 terms and 500 nested calls, through the derivation
    // that runs one thread per variant.
    let sum = vec!["k*theta"; 1_900].join(" + ");
    lagrange_derive::generate_str("limits.toml", "limits", &with_potential(&sum)).unwrap();
    let calls = format!("theta{}", ".sin()".repeat(500));
    lagrange_derive::generate_str("limits.toml", "limits", &with_potential(&calls)).unwrap();
}

#[test]
fn coefficients_beyond_128_bits_are_an_error_with_advice() {
    let e = error(&with_potential(
        "0.12345678901234567*0.98765432109876543*0.19283746564738291*0.56473829101928374*theta.powi(2)",
    ));
    assert!(e.contains("overflowed 128-bit integers"), "{e}");
    assert!(e.contains("as parameters instead of literals"), "{e}");
}
