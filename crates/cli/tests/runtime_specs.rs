//! Every command takes a spec file by path (`slosh continue ./my.toml ...`): derived when the
//! command starts, run on tapes, with the errors of the spec located.

use crate::common;
use common::*;

const VAN_DER_POL: &str = r#"[coordinates]
x = { doc = "displacement" }

[parameters]
mu = { doc = "linear damping, negative", default = 0.0 }

[energy]
T = "0.5*dt(x).powi(2)"
V = "0.5*x.powi(2)"

[forces]
x = "mu*dt(x) - x.powi(2)*dt(x)"
"#;

#[test]
fn a_spec_by_path_runs_in_every_command_without_a_rebuild() {
    let dir = scratch("runtime-specs");
    let spec = dir.join("vdp.toml");
    std::fs::write(&spec, VAN_DER_POL).unwrap();
    let spec = arg(&spec);
    let text = succeeds(&["model", &spec, "--equations"]);
    assert!(text.contains("= -x + mu*x_dot - x^2*x_dot"), "{text}");
    assert!(succeeds(&["model", &spec, "--latex"]).contains(r"\begin{align}"));
    let branch = json(&[
        "continue", &spec, "--vary", "mu", "--from", "-0.5", "--to", "0.5", "--format", "json",
    ]);
    let hopf = branch["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["kind"] == "HB")
        .expect("a Hopf point");
    // l₁ = −1/4 (Kuznetsov's formula by hand, ⟨q, q⟩ = 1), exact derivatives.
    let l1 = hopf["coefficient"].as_f64().unwrap();
    assert!((l1 + 0.25).abs() < 1e-12, "{hopf}");
    let v = json(&["linearize", &spec, "--set", "mu=0.5", "--format", "json"]);
    assert_eq!(v["stability"], "unstable", "{v}");
}

#[test]
fn a_spec_with_an_error_is_refused_with_its_place() {
    let dir = scratch("runtime-spec-errors");
    let spec = dir.join("bad.toml");
    std::fs::write(&spec, VAN_DER_POL.replace("0.5*x.powi(2)", "0.5*y.powi(2)")).unwrap();
    let o = slosh(&["linearize", &arg(&spec)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("bad.toml:9:10: unknown symbol `y`"),
        "{}",
        stderr(&o)
    );
    let o = slosh(&["linearize", &arg(&dir.join("missing.toml"))]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("cannot read the spec"),
        "{}",
        stderr(&o)
    );
}

/// The LP coefficient of a run, and of the same run on a copy of the spec given by path.
fn lp_coefficient(model: &str) -> f64 {
    let branch = json(&[
        "continue",
        model,
        "--vary",
        "eps",
        "--from",
        "0.6",
        "--to",
        "0.05",
        "--set",
        "Mbar=0.05",
        "--guess",
        "theta=-1.2,phi=1.2",
        "--format",
        "json",
    ]);
    let lp = branch["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["kind"] == "LP")
        .expect("the fold of the tumbled branch");
    lp["coefficient"].as_f64().expect("a coefficient")
}

#[test]
fn the_fold_coefficient_has_one_sign_for_the_paper_model_compiled_and_by_path() {
    // Its sign follows the null vector's orientation, which the SVD's rounding set, and the
    // two ways gave +8.826 and −8.826; now the largest entry of q is positive in both.
    let dir = scratch("fold-sign");
    let copy = dir.join("slosh_vehicle_copy.toml");
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../slosh-model/models/slosh_vehicle.toml"
    );
    std::fs::copy(spec, &copy).unwrap();
    let compiled = lp_coefficient("slosh_vehicle");
    let by_path = lp_coefficient(&arg(&copy));
    assert!(
        (compiled - by_path).abs() < 1e-9 * compiled.abs(),
        "{compiled} {by_path}"
    );
    assert!((compiled.abs() - 8.825992880).abs() < 1e-6, "{compiled}");
}

/// A user's two-coordinate model whose fold Jacobian nalgebra's SVD got wrong
/// (‖UΣVᴴ − A‖ = 7e-4): the coefficients were dropped with a note.
const TRANSCENDENTAL: &str = r#"[coordinates]
x = { doc = "x" }
y = { doc = "y" }

[parameters]
mu = { default = 0.0 }
F = { default = 0.0 }
k = { default = 1.0, range = "(0, inf)" }
c = { default = 0.2 }
e = { default = 0.1 }

[definitions]
w = "(1 + x.powi(2)).sqrt()"
s = "e*(x*y).sin()"

[energy]
T = "0.5*(1 + 0.1*y.cos().powi(2))*x_dot.powi(2) + 0.5*y_dot.powi(2) + 0.05*x_dot*y_dot*y.sin()"
V = "-k*(w - 1) + 0.25*x.powi(4)*(0.1*y).exp() + 0.5*y.powi(2) + s + 0.01*(0.5*x).tan()"

[forces]
x = "F + mu*x_dot - x_dot*(1 + x.powi(2)) + 0.01*diff(s, y)*y_dot"
y = "-c*y_dot + 0.1*(1 + x_dot.powi(2)).ln() + 0.01*x.recip().recip()"

[dissipation]
R = "0.1*(1 + y_dot.powi(2)).sqrt() + 0.05*(x*y_dot).powi(2)"
"#;

#[test]
fn folds_where_nalgebras_svd_is_wrong_keep_their_coefficients() {
    let dir = scratch("svd-fold");
    let spec = dir.join("transcendental.toml");
    std::fs::write(&spec, TRANSCENDENTAL).unwrap();
    let branch = json(&[
        "continue",
        &arg(&spec),
        "--vary",
        "F",
        "--from",
        "-1",
        "--to",
        "1",
        "--guess",
        "x=-1.3",
        "--format",
        "json",
    ]);
    let folds: Vec<&serde_json::Value> = branch["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["kind"] == "LP")
        .collect();
    assert_eq!(folds.len(), 2, "{branch}");
    for lp in folds {
        let a = lp["coefficient"].as_f64();
        assert!(a.is_some_and(|a| a.abs() > 1.0), "{lp}");
        assert!(lp["note"].is_null(), "{lp}");
    }
}

const NO_PARAMETERS: &str = r#"[coordinates]
x = { doc = "x" }

[energy]
T = "0.5*x_dot.powi(2)"
V = "0.5*x.powi(2)"

[forces]
x = "-0.2*x_dot"
"#;

#[test]
fn a_model_without_parameters_or_inputs_says_so() {
    let dir = scratch("no-parameters");
    let spec = dir.join("none.toml");
    std::fs::write(&spec, NO_PARAMETERS).unwrap();
    let spec = arg(&spec);
    fails(
        &["continue", &spec, "--vary", "x", "--from", "0", "--to", "1"],
        2,
        "has no parameter `x`; it has none",
    );
    let text = succeeds(&["linearize", &spec]);
    assert!(
        text.starts_with("δẋ = A δx about the steady state (the model has no inputs, so no B)"),
        "{text}"
    );
}
