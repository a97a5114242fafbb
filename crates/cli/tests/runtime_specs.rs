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
