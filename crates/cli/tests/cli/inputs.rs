//! Inputs of the linear models: the spec's force-like parameters (`input = true`).

use super::common::{fails, json, scratch, succeeds};

#[test]
fn linearize_takes_the_spec_inputs_as_the_columns_of_b() {
    let v = json(&["linearize", "slosh_vehicle", "--format", "json"]);
    assert_eq!(v["inputs"], serde_json::json!(["Fz", "Mbar"]));
    let table = succeeds(&["linearize", "slosh_vehicle", "--second-order"]);
    assert!(
        table.starts_with("M δq̈ + C δq̇ + K δq = B δu"),
        "the table says what it stands for: {table}"
    );
    let header = table.lines().nth(1).unwrap();
    assert!(header.ends_with("B:Fz  B:Mbar"), "{header}");
    // Any parameter may still be named: its column is ∂f/∂p.
    let v = json(&[
        "linearize",
        "slosh_vehicle",
        "--inputs",
        "eps,Mbar",
        "--format",
        "json",
    ]);
    assert_eq!(v["inputs"], serde_json::json!(["eps", "Mbar"]));
    let dimensional = json(&["linearize", "slosh_vehicle.dimensional", "--format", "json"]);
    assert_eq!(
        dimensional["inputs"],
        serde_json::json!(["F_z", "F_x", "M"])
    );
}

#[test]
fn a_transfer_function_from_a_parameter_that_is_not_an_input_is_refused() {
    fails(
        &["tf", "slosh_vehicle", "--input", "eps", "--output", "theta"],
        2,
        "--input: `eps` is not an input of slosh_vehicle",
    );
    fails(
        &[
            "rootlocus",
            "slosh_vehicle",
            "--vary",
            "eps",
            "--from",
            "0",
            "--to",
            "0.5",
            "--input",
            "kbar",
        ],
        2,
        "here Fz, Mbar",
    );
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
    assert_eq!(v["numerator"].as_array().map(Vec::len), Some(4));
}

#[test]
fn a_model_that_marks_no_input_linearizes_in_every_parameter() {
    let dir = scratch("inputs-none");
    let spec = dir.join("oscillator.toml");
    std::fs::write(
        &spec,
        r#"[model]
doc = "a damped oscillator"
[coordinates]
x = { doc = "displacement" }
[parameters]
k = { doc = "stiffness", default = 4.0 }
c = { doc = "damping", default = 0.5 }
[energy]
T = "0.5*dt(x).powi(2)"
V = "0.5*k*x.powi(2)"
[forces]
x = "-c*dt(x)"
"#,
    )
    .unwrap();
    let spec = spec.to_str().unwrap();
    let v = json(&["linearize", spec, "--format", "json"]);
    assert_eq!(v["inputs"], serde_json::json!(["k", "c"]));
    let v = json(&[
        "tf", spec, "--input", "c", "--output", "x", "--format", "json",
    ]);
    assert!(v["denominator"].is_array(), "{v}");
}
