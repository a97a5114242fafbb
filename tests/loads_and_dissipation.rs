//! `[loads]` (a follower force at a point, a moment on a body) and `[dissipation]` (a
//! Rayleigh function) give the generalized forces by virtual work and −∂R/∂q̇: the same
//! equations as the model with the forces worked out by hand — symbolically (the simplified
//! equations print the same) and at random points (f, ∂f/∂y, ∂f/∂p) — and the power balance
//! d(T + V)/dt = Q·q̇. `diff(e, q)` is the partial derivative.

use nalgebra::DMatrix;
use slosh_model::{Model, RuntimeModel};
use slosh_suite::Rng;

/// A cart (x) carrying a pendulum (theta from the downward vertical) of length l.
const COMMON: &str = r#"[coordinates]
x = {}
theta = {}

[parameters]
M = { default = 2.0, range = "(0, inf)" }
m = { default = 0.5, range = "(0, inf)" }
l = { default = 0.8, range = "(0, inf)" }
g = { default = 9.8 }
c = { default = 0.3 }
k = { default = 0.1 }
P = { default = 1.5 }
Mo = { default = 0.2 }

[definitions]
xp = "x + l*theta.sin()"
zp = "-l*theta.cos()"

[energy]
T = "0.5*M*dt(x).powi(2) + 0.5*m*(dt(xp).powi(2) + dt(zp).powi(2))"
V = "m*g*zp"
"#;

/// The follower force P, perpendicular to the rod at its tip, a moment Mo on the pendulum,
/// and dampings of the cart and of the hinge, by the spec.
const DERIVED: &str = r#"
[loads]
tip = { at = ["xp", "zp"], force = ["P*theta.cos()", "P*theta.sin()"] }
hinge = { angle = "theta", moment = "Mo" }

[dissipation]
R = "0.5*c*dt(x).powi(2) + 0.5*k*diff(dt(theta).powi(2), theta_dot)*dt(theta)/2"
"#;

/// The same by hand: Q_x = P cos θ − c ẋ; Q_θ = P cos θ · l cos θ + P sin θ · l sin θ + Mo − k θ̇.
const BY_HAND: &str = r#"
[forces]
x = "P*theta.cos() - c*dt(x)"
theta = "P*l + Mo - k*dt(theta)"
"#;

/// The terms of a printed sum with their signs, split where brackets are balanced.
fn signed_terms(line: &str) -> Vec<String> {
    let line = line
        .trim()
        .trim_start_matches("= ")
        .trim_start_matches("+ ");
    let (sign, line) = match line.strip_prefix('-') {
        Some(rest) => ("-", rest),
        None => ("+", line),
    };
    let (mut terms, mut current, mut depth) = (Vec::new(), String::from(sign), 0);
    let chars: Vec<char> = line.chars().collect();
    let mut k = 0;
    while k < chars.len() {
        let c = chars[k];
        depth += i32::from(c == '(') - i32::from(c == ')');
        if depth == 0
            && c == ' '
            && matches!(chars.get(k + 1), Some('+' | '-'))
            && chars.get(k + 2) == Some(&' ')
        {
            terms.push(std::mem::replace(&mut current, chars[k + 1].to_string()));
            k += 3;
            continue;
        }
        current.push(c);
        k += 1;
    }
    terms.push(current);
    terms
}

fn model(extra: &str) -> RuntimeModel {
    RuntimeModel::from_text("cart.toml", "cart", &format!("{COMMON}{extra}"))
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn loads_and_dissipation_give_the_hand_derived_equations() {
    let (derived, by_hand) = (model(DERIVED), model(BY_HAND));
    // The equations as printed, each line's terms as a sorted list (sums are printed in the
    // order their terms were made, which differs between the two).
    let equations = |m: &RuntimeModel| {
        let text = m.info().equations;
        text[text.find("M(q)").unwrap()..]
            .lines()
            .map(|line| {
                let mut terms = signed_terms(line);
                terms.sort();
                terms
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(equations(&derived), equations(&by_hand));
    let mut rng = Rng::new(3);
    for _ in 0..50 {
        let y = rng.vector(4, -2.0, 2.0);
        let p = rng.vector(8, 0.2, 2.0);
        let mut results = Vec::new();
        for m in [&derived, &by_hand] {
            let mut f = vec![0.0; 4];
            let mut jy = DMatrix::zeros(4, 4);
            let mut jp = DMatrix::zeros(4, 8);
            m.jacobians(&y, &p, &mut f, &mut jy, Some(&mut jp)).unwrap();
            f.extend(jy.iter());
            f.extend(jp.iter());
            results.push(f);
        }
        for (a, b) in results[0].iter().zip(&results[1]) {
            assert!((a - b).abs() <= 1e-13 * (1.0 + b.abs()), "{a} against {b}");
        }
    }
}

#[test]
fn the_power_of_the_loads_and_the_dissipation_is_the_change_of_energy() {
    let m = model(DERIVED);
    let mut rng = Rng::new(4);
    for _ in 0..20 {
        let y = rng.vector(4, -1.5, 1.5);
        let p = rng.vector(8, 0.2, 2.0);
        let (q, v) = m.info().split_state(&y);
        let mut f = vec![0.0; 4];
        m.rhs(&y, &p, &mut f).unwrap();
        let energy = |s: f64| {
            let moved: Vec<f64> = y.iter().zip(&f).map(|(a, b)| a + s * b).collect();
            let (q, v) = m.info().split_state(&moved);
            m.energies(&q, &v, &p).unwrap().total
        };
        let h = 1e-5;
        let rate = (energy(h) - energy(-h)) / (2.0 * h);
        let forces = m.generalized_forces(&q, &v, &p).unwrap();
        let power: f64 = forces.iter().zip(&v).map(|(a, b)| a * b).sum();
        assert!(
            (rate - power).abs() < 1e-7 * (1.0 + power.abs()),
            "{rate} against {power}"
        );
    }
}

#[test]
fn a_load_is_refused_where_it_is_wrong() {
    let error = |extra: &str| match RuntimeModel::from_text(
        "cart.toml",
        "cart",
        &format!("{COMMON}{extra}"),
    ) {
        Ok(_) => panic!("accepted: {extra}"),
        Err(e) => e,
    };
    let e = error("\n[loads]\ntip = { at = [\"xp\", \"zp\"], force = [\"P\"] }\n");
    assert!(
        e.contains("cart.toml:24:1: the load `tip` has a point of 2 components and a force of 1"),
        "{e}"
    );
    let e = error("\n[loads]\ntip = { at = [\"xp + dt(x)\"], force = [\"P\"] }\n");
    assert!(e.contains("depends on the velocity `x_dot`"), "{e}");
    let e = error("\n[loads]\ntip = { moment = \"P\" }\n");
    assert!(e.contains("is neither a force nor a moment"), "{e}");
    let e = error("\n[forces]\nx = \"diff(P, xp)\"\n");
    assert!(e.contains("`diff` takes an expression and a name"), "{e}");
}
