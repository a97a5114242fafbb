//! The generator's output is a function of the spec alone, is valid Rust, and for the paper's
//! model has the expected shape.

use lagrange_derive::{Generated, generate_str};

const SLOSH_VEHICLE: &str = include_str!("../../slosh-model/models/slosh_vehicle.toml");
const SLOSH_FILE: &str = "crates/slosh-model/models/slosh_vehicle.toml";

/// A small spec with a definition, forces, a parameterization with a derived parameter and a
/// row scale, so that every part of the output is exercised.
const PENDULUM_CART: &str = r#"
[model]
doc = "A pendulum on a cart."
default = "unit"

[coordinates]
x = { doc = "cart position", unit = "m", ignorable = true }
phi = { doc = "pendulum angle", unit = "rad" }

[parameters]
M = { default = 2.0, range = "(0, inf)" }
m = { default = 0.5, range = "(0, inf)" }
l = { default = 0.8, range = "(0, inf)" }
g = { default = 9.81 }
c = { default = 0.1, range = "[0, inf)" }

[definitions]
xp = "x + l*phi.sin()"
zp = "-l*phi.cos()"

[energy]
T = "0.5*M*dt(x).powi(2) + 0.5*m*(dt(xp).powi(2) + dt(zp).powi(2))"
V = "m*g*zp"

[forces]
x = "-c*dt(x)"

[parameterizations.unit]
parameters = { mu = { default = 0.2, range = "(0, 1)" }, w2 = { default = 12.0 } }
derived = { total = { value = "1/(1 - mu)" } }
map = { M = "total*(1 - mu)", m = "mu", l = "1", g = "w2", c = "0" }
scale = { phi = "1/mu" }
"#;

fn generate(file: &str, name: &str, text: &str) -> Generated {
    generate_str(file, name, text).unwrap_or_else(|e| panic!("{e}"))
}

fn assert_deterministic(file: &str, name: &str, text: &str) {
    let first = generate(file, name, text);
    for _ in 0..3 {
        let again = generate(file, name, text);
        assert_eq!(first.variants.len(), again.variants.len());
        for (a, b) in first.variants.iter().zip(&again.variants) {
            assert_eq!(a.equations.model_name, b.equations.model_name);
            assert!(
                a.functions == b.functions,
                "functions of `{}` differ between runs",
                a.equations.model_name
            );
            assert!(
                a.equations_text == b.equations_text,
                "equations of `{}` differ between runs",
                a.equations.model_name
            );
        }
    }
}

fn assert_parses_as_rust(g: &Generated) {
    for v in &g.variants {
        if let Err(e) = syn::parse_file(&v.functions) {
            panic!(
                "functions of `{}` are not valid Rust: {e} at {:?}\n{}",
                v.equations.model_name,
                e.span().start(),
                v.functions
            );
        }
    }
}

#[test]
fn slosh_vehicle_is_deterministic() {
    assert_deterministic(SLOSH_FILE, "slosh_vehicle", SLOSH_VEHICLE);
}

#[test]
fn pendulum_cart_is_deterministic() {
    assert_deterministic("pendulum_cart.toml", "pendulum_cart", PENDULUM_CART);
}

#[test]
fn generated_functions_parse_as_rust() {
    assert_parses_as_rust(&generate(SLOSH_FILE, "slosh_vehicle", SLOSH_VEHICLE));
    assert_parses_as_rust(&generate(
        "pendulum_cart.toml",
        "pendulum_cart",
        PENDULUM_CART,
    ));
}

#[test]
fn generated_functions_have_the_expected_items() {
    let g = generate(SLOSH_FILE, "slosh_vehicle", SLOSH_VEHICLE);
    for v in &g.variants {
        let file = syn::parse_file(&v.functions).expect("valid Rust");
        let mut names: Vec<String> = file
            .items
            .iter()
            .filter_map(|item| match item {
                syn::Item::Fn(f) => Some(f.sig.ident.to_string()),
                syn::Item::Const(c) => Some(c.ident.to_string()),
                _ => None,
            })
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                "ND",
                "NP",
                "NQ",
                "accelerations",
                "derived_parameters",
                "energies",
                "factor_mass",
                "from_base",
                "generalized_forces",
                "mass_forcing",
                "residual_jacobians",
                "solve_mass",
                "solve_mass_columns"
            ],
            "items of `{}`",
            v.equations.model_name
        );
    }
}

#[test]
fn slosh_vehicle_shape() {
    let g = generate(SLOSH_FILE, "slosh_vehicle", SLOSH_VEHICLE);
    assert_eq!(g.spec.base, "dimensional");
    assert_eq!(g.spec.default.as_deref(), Some("nondimensional"));
    let shapes: Vec<(&str, &str, usize, usize, usize)> = g
        .variants
        .iter()
        .map(|v| {
            let eq = &v.equations;
            (
                eq.model_name.as_str(),
                eq.variant.as_str(),
                eq.nq(),
                eq.np(),
                eq.derived.len(),
            )
        })
        .collect();
    assert_eq!(
        shapes,
        [
            ("slosh_vehicle.dimensional", "dimensional", 4, 14, 0),
            ("slosh_vehicle", "nondimensional", 4, 11, 2),
        ]
    );
    let expected_state = ["z_dot", "x_dot", "theta", "theta_dot", "phi", "phi_dot"];
    for v in &g.variants {
        let eq = &v.equations;
        assert_eq!(eq.state_names(), expected_state, "{}", eq.model_name);
        let coordinates: Vec<&str> = eq.coordinates.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(coordinates, ["z", "x", "theta", "phi"]);
        let ignorable: Vec<bool> = eq.coordinates.iter().map(|c| c.ignorable).collect();
        assert_eq!(ignorable, [true, true, false, false]);
        let (nq, np) = (eq.nq(), eq.np());
        assert_eq!(eq.mass.len(), nq * nq);
        assert_eq!(eq.forcing.len(), nq);
        assert_eq!(eq.generalized_forces.len(), nq);
        assert_eq!(eq.residual_q.len(), nq * nq);
        assert_eq!(eq.residual_v.len(), nq * nq);
        assert_eq!(eq.residual_p.len(), nq * np);
        assert!(
            v.functions
                .contains(&format!("pub const NQ: usize = {nq};"))
        );
        assert!(
            v.functions
                .contains(&format!("pub const NP: usize = {np};"))
        );
        assert!(
            v.functions
                .contains(&format!("pub const ND: usize = {};", eq.derived.len()))
        );
    }
    let nondimensional = &g.variants[1].equations;
    let parameters: Vec<&str> = nondimensional
        .parameters
        .iter()
        .map(|p| p.name.text.as_str())
        .collect();
    assert_eq!(
        parameters,
        [
            "eps", "rho", "beta", "kbar", "lambda", "cz", "cx", "ctheta", "cphi", "Fz", "Mbar"
        ]
    );
    assert_eq!(nondimensional.derived[0].0.name.text, "Fx");
    assert_eq!(
        nondimensional.row_scale,
        [None, None, None, Some("1/eps".to_string())]
    );
}

/// The file name only appears in messages: the generated text does not depend on it.
#[test]
fn output_does_not_depend_on_the_file_name() {
    let a = generate("a/pendulum_cart.toml", "pendulum_cart", PENDULUM_CART);
    let b = generate("b/other.toml", "pendulum_cart", PENDULUM_CART);
    for (a, b) in a.variants.iter().zip(&b.variants) {
        assert!(a.functions == b.functions);
        assert!(a.equations_text == b.equations_text);
    }
}
