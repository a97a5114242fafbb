//! The finds of the second outside trial of numbers for people, each as the trial's command
//! on the trial's specs: a mass–spring–damper and two decoupled scales.

use super::common::{json, scratch, slosh, stderr, stdout, succeeds};

const MSD: &str = r#"[model]
doc = "mass-spring-damper"
[coordinates]
x = { doc = "x", unit = "m" }
[parameters]
m = { default = 2.0, range = "(0, inf)" }
c = { default = 0.3 }
k = { default = 5.0 }
F = { default = 0.0, input = true }
[energy]
T = "0.5*m*x_dot.powi(2)"
V = "0.5*k*x.powi(2)"
[forces]
x = "F - c*x_dot"
"#;

const SCALES: &str = r#"[model]
doc = "a stiff and a soft oscillator, weakly coupled"
[coordinates]
a = { doc = "a" }
b = { doc = "b" }
[parameters]
ka = { default = 1e8 }
kb = { default = 1e-8 }
ca = { default = 1e-3 }
cb = { default = 1e-9 }
Fa = { default = 1e-6, input = true }
Fb = { default = 1e-6, input = true }
eps = { default = 1e-12 }
[energy]
T = "0.5*a_dot.powi(2) + 0.5*b_dot.powi(2)"
V = "0.5*ka*a.powi(2) + 0.5*kb*b.powi(2) + 0.5*eps*(a - b).powi(2)"
[forces]
a = "Fa - ca*a_dot"
b = "Fb - cb*b_dot"
"#;

fn spec(name: &str, text: &str) -> String {
    let path = scratch(name).join(format!("{}.toml", name.replace('-', "_")));
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// The row of `table` whose first cell is `name`.
fn row<'a>(table: &'a str, name: &str) -> Vec<&'a str> {
    table
        .lines()
        .find(|l| l.split_whitespace().next() == Some(name))
        .unwrap_or_else(|| panic!("no row {name} in\n{table}"))
        .split_whitespace()
        .collect()
}

/// The coefficients of one polynomial span more than 12 decades: none is shown as 0 (D's s¹
/// was, and the table read as undamped).
#[test]
fn polynomial_coefficients_are_never_judged_noise() {
    let msd = spec("msd-coefficients", MSD);
    let table = succeeds(&[
        "tf",
        &msd,
        "--input",
        "F",
        "--output",
        "x",
        "--set",
        "m=1,k=1e10,c=1e-3",
    ]);
    assert_eq!(row(&table, "s^1")[1], "0.001", "{table}");
    assert_eq!(row(&table, "s^0")[2], "1e10", "{table}");
}

/// A real eigenvalue of −1e-9 beside −1e5 is shown with its sign (it was 0: stable and
/// unstable looked alike).
#[test]
fn a_tiny_eigenvalue_keeps_its_value_and_sign() {
    let msd = spec("msd-tiny", MSD);
    let table = succeeds(&[
        "rootlocus",
        &msd,
        "--set",
        "m=1,c=1e5",
        "--vary",
        "k",
        "--from",
        "-1e-4",
        "--to",
        "2e-4",
        "--points",
        "4",
    ]);
    let first = table.lines().nth(1).unwrap();
    assert!(first.contains("1.0") && first.contains("e-9"), "{table}");
    assert!(!first.split_whitespace().any(|c| c == "0"), "{table}");
}

/// A symmetric coupling of 1e-12 in columns of 1e8 is shown on both sides (its rows are of
/// 1e-8); the defaults of a spec are shown, whatever their spread.
#[test]
fn small_values_in_small_rows_are_shown() {
    let scales = spec("scales", SCALES);
    let table = succeeds(&["linearize", &scales]);
    assert_eq!(row(&table, "a_dot")[3], "1e-12", "{table}");
    assert_eq!(row(&table, "b_dot")[1], "1e-12", "{table}");
    let second = succeeds(&["linearize", &scales, "--second-order"]);
    assert_eq!(row(&second, "a")[6], "-1e-12", "{second}");
    assert_eq!(row(&second, "b")[5], "-1e-12", "{second}");
    let model = succeeds(&["model", &scales]);
    for (name, default) in [("kb", "1e-8"), ("cb", "1e-9"), ("eps", "1e-12")] {
        assert_eq!(row(&model, name)[1], default, "{model}");
    }
}

/// A given initial state of 1e-13 is shown at t = 0 (it was 0 beside t).
#[test]
fn a_small_initial_state_is_shown() {
    let msd = spec("msd-initial", MSD);
    let table = succeeds(&[
        "simulate", &msd, "--set", "k=-1", "--init", "x=1e-13", "--t-end", "50", "--every", "10",
    ]);
    assert_eq!(
        table.lines().nth(1).unwrap().split_whitespace().nth(1),
        Some("1e-13"),
        "{table}"
    );
}

/// A numerator coefficient that cancels to rounding is said to (G(0) = 0 is then within the
/// resolution, not proved).
#[test]
fn a_cancelled_numerator_coefficient_is_reported() {
    let o = slosh(&[
        "tf",
        "slosh_vehicle",
        "--input",
        "Mbar",
        "--output",
        "z_dot",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("N's coefficient of s^1, s^0 cancels to the rounding of its terms"),
        "{}",
        stderr(&o)
    );
    assert!(stdout(&o).contains("zeros: -588, 0, 0"), "{}", stdout(&o));
    let v = json(&[
        "tf",
        "slosh_vehicle",
        "--input",
        "Mbar",
        "--output",
        "z_dot",
        "--format",
        "json",
    ]);
    assert_eq!(v["cancelled_powers"], serde_json::json!([1, 0]));
    let v = json(&[
        "tf",
        "slosh_vehicle",
        "--input",
        "Mbar",
        "--output",
        "theta",
        "--format",
        "json",
    ]);
    assert_eq!(v["cancelled_powers"], serde_json::json!([]));
}

/// The parameter of a crossing is noise next to the grid where it is 1e-12 of its span.
#[test]
fn a_crossing_at_zero_reads_zero() {
    let msd = spec("msd-crossing", MSD);
    let table = succeeds(&[
        "rootlocus",
        &msd,
        "--vary",
        "k",
        "--from",
        "-1",
        "--to",
        "1",
        "--points",
        "4",
    ]);
    assert!(
        table.contains("a pole crosses the imaginary axis at k=0 "),
        "{table}"
    );
}

/// Re λ = −p²/2 touches the axis at p = 0 and never crosses: no crossing (there were two).
#[test]
fn a_pole_that_touches_the_axis_does_not_cross_it() {
    let tangent = spec(
        "tangent",
        r#"[model]
doc = "damping p² that vanishes at p = 0"
[coordinates]
x = { doc = "x" }
[parameters]
p = { default = 0.0 }
F = { default = 0.0, input = true }
[energy]
T = "0.5*x_dot.powi(2)"
V = "2*x.powi(2)"
[forces]
x = "F - p*p*x_dot"
"#,
    );
    let v = json(&[
        "rootlocus",
        &tangent,
        "--vary",
        "p",
        "--from",
        "-1",
        "--to",
        "1",
        "--points",
        "5",
        "--format",
        "json",
    ]);
    assert_eq!(v["crossings"], serde_json::json!([]), "{v}");
}
