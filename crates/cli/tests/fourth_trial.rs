//! The finds of the fourth outside trial (specs read at run time, simplified and LaTeX
//! equations, exact higher derivatives), each kept as a test (`docs/reliability.md`, "The
//! fourth trial").

mod common;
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
