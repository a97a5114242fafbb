//! The finds of the fourth and fifth outside trials (specs read at run time, simplified and
//! LaTeX equations, exact higher derivatives, compiled tapes), each kept as a test
//! (`docs/reliability.md`, "The fourth trial", "The fifth trial").

use crate::common;
use common::*;

const OSCILLATOR: &str = r#"[coordinates]
x = {}

[parameters]
p = { default = 4.0 }
cz = { default = 1.0 }
c_z = { default = 2.0 }

[energy]
T = "0.5*dt(x).powi(2)"
V = "0.5*x.powi(2) + x.powf(p)"

[forces]
x = "-cz*dt(x) - c_z*dt(x)"
"#;

fn spec(dir: &std::path::Path) -> String {
    let path = dir.join("osc.toml");
    std::fs::write(&path, OSCILLATOR).unwrap();
    arg(&path)
}

#[test]
fn h1_an_output_may_not_write_over_the_spec_it_reads() {
    let dir = scratch("h1");
    let path = spec(&dir);
    let o = slosh(&["linearize", &path, "--out", &path]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("is the spec this run reads"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(&path).unwrap(), OSCILLATOR);
}

#[test]
fn h3_a_real_power_has_its_derivative_where_the_base_is_zero() {
    let dir = scratch("h3");
    let path = spec(&dir);
    // d(x^p)/dx = p x^(p-1): 0 at x = 0, not 0/0.
    let text = succeeds(&["model", &path, "--equations"]);
    assert!(text.contains("p*x^(p - 1)"), "{text}");
    let o = slosh(&[
        "simulate", &path, "--init", "x=0.5", "--t-end", "1", "--format", "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // f at x = 0 is finite now; what is left is ∂(x^p)/∂p = x^p ln x, 0·∞ at x = 0: an
    // error that says so, never a null in the output (open: the limit 0 is not taken).
    let o = slosh(&["eval", &path, "--state", "x=0", "--format", "json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    assert!(stderr(&o).contains("NaN or infinity"), "{}", stderr(&o));
}

#[test]
fn h8_distinct_names_are_distinct_symbols_in_latex() {
    let dir = scratch("h8");
    let latex = succeeds(&["model", &spec(&dir), "--latex"]);
    assert!(
        latex.contains(r"\mathrm{cz}") && latex.contains("c_{z}"),
        "{latex}"
    );
}

#[test]
fn h9_too_fine_an_output_spacing_asks_for_a_larger_one() {
    let dir = scratch("h9");
    let o = slosh(&[
        "simulate",
        &spec(&dir),
        "--init",
        "x=1",
        "--t-end",
        "10",
        "--every",
        "1e-300",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("raise --every"), "{}", stderr(&o));
}

#[test]
fn h12_h13_paths_and_formats_are_checked() {
    let dir = scratch("h12");
    let text = dir.join("e1.txt");
    std::fs::write(&text, OSCILLATOR).unwrap();
    fails(
        &["model", &arg(&text)],
        2,
        "a spec file's name ends in `.toml`",
    );
    let path = spec(&dir);
    let upper = dir.join("OSC.TOML");
    std::fs::write(&upper, OSCILLATOR).unwrap();
    succeeds(&["model", &arg(&upper), "--equations"]);
    let o = slosh(&["model", &path, "--latex", "--format", "json"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    fails(
        &["model", &path, "--equations", "--format", "csv"],
        2,
        "--equations prints text",
    );
}

fn write_spec(dir: &std::path::Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    arg(&path)
}

/// M = 1 − x² vanishes at x = 1, which the equilibria x = F0 pass.
const VANISHING_MASS: &str = r#"[coordinates]
x = {}
[parameters]
F0 = { default = 0.0 }
[energy]
T = "0.5*(1 - x.powi(2))*x_dot.powi(2)"
V = "0.5*x.powi(2)"
[forces]
x = "F0"
"#;

#[test]
fn i1_a_singular_mass_along_a_branch_is_no_branch_point() {
    let dir = scratch("i1");
    let path = write_spec(&dir, "vanishing.toml", VANISHING_MASS);
    let v = json(&[
        "continue", &path, "--vary", "F0", "--from", "0", "--to", "3", "--format", "json",
    ]);
    let specials = v["special_points"].as_array().expect("special points");
    let kinds: Vec<&str> = specials
        .iter()
        .map(|s| s["kind"].as_str().unwrap())
        .collect();
    assert!(!kinds.contains(&"BP"), "{kinds:?}");
    let singular = specials
        .iter()
        .find(|s| s["kind"] == "SC")
        .unwrap_or_else(|| panic!("no SC among {kinds:?}"));
    let at = singular["params"]["F0"].as_f64().unwrap();
    assert!((at - 1.0).abs() < 1e-6, "at {at}");
    assert!(
        singular["note"]
            .as_str()
            .unwrap()
            .contains("growing without bound"),
        "{singular}"
    );
}

#[test]
fn i3_a_mass_that_vanishes_at_the_origin_is_reported_there_not_as_no_inertia() {
    let dir = scratch("i3");
    let text = "[coordinates]\nx = {}\n[energy]\nT = \"0.5*x.powi(2)*x_dot.powi(2)\"\nV = \"0.5*x.powi(2)\"\n";
    let path = write_spec(&dir, "sing0.toml", text);
    let o = fails(
        &["model", &path],
        2,
        "singular at the default parameters and x=0",
    );
    assert!(!stderr(&o).contains("no inertia"), "{}", stderr(&o));
}

#[test]
fn i7_names_that_would_share_a_latex_symbol_stay_distinct() {
    let dir = scratch("i7");
    let text = "[coordinates]\ntheta = {}\n[parameters]\nm1 = { default = 1.0 }\nm_1 = { default = 2.0 }\n[energy]\nT = \"0.5*(m1 + m_1)*theta_dot.powi(2)\"\nV = \"0.5*theta.powi(2)\"\n";
    let path = write_spec(&dir, "names.toml", text);
    let latex = succeeds(&["model", &path, "--latex"]);
    assert!(
        latex.contains(r"\mathrm{m1}") && latex.contains(r"\mathrm{m\_1}"),
        "{latex}"
    );
}

#[test]
fn i9_dimensional_on_a_spec_file_says_why_it_is_not_available() {
    let dir = scratch("i9");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../slosh-model/models/slosh_vehicle.toml"
    ))
    .unwrap();
    let path = write_spec(&dir, "copy.toml", &text);
    fails(
        &["eval", &path, "--dimensional", "m0=200"],
        2,
        "a spec read from a file gives its default model only",
    );
}

#[test]
fn i10_a_spec_error_says_error_once() {
    let dir = scratch("i10");
    let path = write_spec(
        &dir,
        "typo.toml",
        "[coordinates]\nx = {}\n[energy]\nT = \"0.5*x_dot.powi(2)*kk\"\n",
    );
    let o = fails(&["model", &path], 2, "typo.toml:4:24: unknown symbol `kk`");
    assert_eq!(stderr(&o).matches("error").count(), 1, "{}", stderr(&o));
}
