//! The finds of the outside trial of numbers for people, inputs and figures, each as the
//! trial's command. The model is theirs: a Duffing oscillator with two inputs.

use super::common::{fails, json, scratch, slosh, stderr, succeeds};

const DUFFING: &str = r#"[model]
doc = "Duffing"
[coordinates]
q = { doc = "displacement", unit = "m" }
[parameters]
m = { default = 1.0, unit = "kg", range = "(0, inf)" }
omega_n = { default = 2.0, unit = "1/s" }
zeta = { default = 0.05 }
kbar = { default = 0.5, unit = "1/(m^2 s^2)" }
phi1 = { default = 0.0, unit = "N", input = true }
u2 = { default = 0.0, unit = "N^2", input = true }
[energy]
T = "0.5*m*dt(q).powi(2)"
V = "0.5*m*omega_n.powi(2)*q.powi(2) + 0.25*m*kbar*q.powi(4)"
[forces]
q = "phi1 + u2.powi(2) - 2*zeta*omega_n*m*dt(q)"
"#;

fn duffing(name: &str) -> String {
    let path = scratch(name).join("msd.toml");
    std::fs::write(&path, DUFFING).unwrap();
    path.to_str().unwrap().to_string()
}

/// The poles of a JSON `tf` as (re, im) pairs.
fn pairs(v: &serde_json::Value) -> Vec<(f64, f64)> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|z| (z[0].as_f64().unwrap(), z[1].as_f64().unwrap()))
        .collect()
}

/// Poles of a stiff model are the eigenvalues, not the roots of coefficients that span 1e14
/// (two of them were one, −1e8).
#[test]
fn the_poles_of_a_stiff_model_are_its_eigenvalues() {
    let spec = duffing("stiff-poles");
    let v = json(&[
        "tf",
        &spec,
        "--input",
        "phi1",
        "--output",
        "q",
        "--set",
        "omega_n=1e7",
        "--format",
        "json",
    ]);
    let poles = pairs(&v["poles"]);
    assert_eq!(poles.len(), 2, "{v}");
    // s² + 2ζω s + ω²: −ζω ± iω√(1 − ζ²).
    let (re, im) = (-0.05e7, 1e7 * (1.0f64 - 0.05 * 0.05).sqrt());
    for (a, b) in poles {
        assert!(
            (a - re).abs() <= 1e-9 * 1e7 && (b.abs() - im).abs() <= 1e-9 * 1e7,
            "{a} {b}"
        );
    }
    let v = json(&[
        "tf",
        "slosh_vehicle",
        "--input",
        "Mbar",
        "--output",
        "theta",
        "--set",
        "kbar=1e7,lambda=1.96e7,eps=0.1",
        "--format",
        "json",
    ]);
    assert_eq!(pairs(&v["poles"]).len(), 5, "{v}");
}

/// A grid value exactly on the crossing: the crossing is there (it was reported at the next
/// value, with that value's pole).
#[test]
fn a_crossing_on_a_grid_value_is_found_there() {
    let spec = duffing("grid-crossing");
    let v = json(&[
        "rootlocus",
        &spec,
        "--input",
        "phi1",
        "--vary",
        "zeta",
        "--from",
        "-0.1",
        "--to",
        "0.1",
        "--points",
        "5",
        "--format",
        "json",
    ]);
    let crossings = v["crossings"].as_array().unwrap();
    assert_eq!(crossings.len(), 1, "{v}");
    assert_eq!(crossings[0]["zeta"], 0.0, "{v}");
    let pole = &crossings[0]["pole"];
    assert!(
        pole[0].as_f64().unwrap().abs() < 1e-12
            && (pole[1].as_f64().unwrap().abs() - 2.0).abs() < 1e-12,
        "{v}"
    );
    // The output defaults to the model's first coordinate; of two inputs, neither is taken
    // for the user (Fz or Mbar, until this find Mbar for every model).
    assert_eq!(v["output"], "q");
    fails(
        &[
            "rootlocus",
            &spec,
            "--vary",
            "zeta",
            "--from",
            "-0.1",
            "--to",
            "0.1",
        ],
        2,
        "--input: msd has 2 inputs, phi1, u2: name the one of the transfer function",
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
            "0.6",
        ],
        2,
        "has 2 inputs, Fz, Mbar",
    );
}

/// A double zero at the origin is exact (it was ±4e-7, a zero in the right half-plane).
#[test]
fn zeros_at_the_origin_are_exact() {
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
    let zeros = pairs(&v["zeros"]);
    assert_eq!(zeros.len(), 3, "{v}");
    assert_eq!(zeros.iter().filter(|z| **z == (0.0, 0.0)).count(), 2, "{v}");
    assert!(zeros.iter().all(|z| z.0 <= 0.0), "{v}");
}

/// A table of quantities of different kinds does not judge one noise next to another: θ of
/// 1.5e-13 beside Fx = 28 is a value, not 0.
#[test]
fn a_small_state_beside_a_large_derived_quantity_is_shown() {
    let table = succeeds(&["trim", "slosh_vehicle", "--set", "Mbar=1e-12,eps=0.1"]);
    assert!(
        table.contains("theta                     1.48515e-13"),
        "{table}"
    );
    let table = succeeds(&[
        "--digits",
        "2",
        "trim",
        "slosh_vehicle",
        "--set",
        "kbar=123456",
    ]);
    assert!(table.contains("S (derived)               1.2e5"), "{table}");
}

#[test]
fn marks_and_branch_names_are_checked() {
    let dir = scratch("marks");
    let plot = dir.join("m.svg");
    let plot = plot.to_str().unwrap();
    fails(
        &[
            "boundary",
            "slosh_vehicle",
            "--vary",
            "eps,beta",
            "--range",
            "beta=0.05:4",
            "--family",
            "kbar=10",
            "--mark",
            "kbar=10,eps=5,beta=1",
            "--plot",
            plot,
        ],
        2,
        "--mark: eps = 5 is outside its range [0, 1)",
    );
    let vary = [
        "continue",
        "slosh_vehicle",
        "--vary",
        "eps",
        "--from",
        "0.05",
        "--to",
        "0.6",
    ];
    fails(
        &[&vary[..], &["--branch-names", "a,,b", "--plot", plot]].concat(),
        2,
        "--branch-names: name 2 is empty",
    );
    fails(
        &[&vary[..], &["--branch-names", "trivial"]].concat(),
        2,
        "give --plot too",
    );
    let o = slosh(
        &[
            &vary[..],
            &["--switch", "--branch-names", "a,b,c", "--plot", plot],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("3 names for 2 branches; c unused"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_models_say_which_parameters_are_inputs() {
    let spec = duffing("models-inputs");
    let table = succeeds(&["model", &spec]);
    assert!(
        table
            .lines()
            .any(|l| l.contains("phi1") && l.split_whitespace().any(|w| w == "input")),
        "{table}"
    );
    let v = json(&["model", &spec, "--format", "json"]);
    assert_eq!(v["parameters"][4]["input"], true, "{v}");
    assert_eq!(v["parameters"][0]["input"], false, "{v}");
}

/// Every figure's title names what `--set` fixed (it did for sweep, boundary and continue
/// only).
#[test]
fn every_figure_title_names_the_fixed_parameters() {
    let dir = scratch("fixed-titles");
    let svg = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let runs: [(&str, Vec<&str>); 4] = [
        (
            "simulate.svg",
            vec![
                "simulate",
                "slosh_vehicle",
                "--init",
                "theta=0.01",
                "--t-end",
                "1",
            ],
        ),
        (
            "tf.svg",
            vec![
                "tf",
                "slosh_vehicle",
                "--input",
                "Mbar",
                "--output",
                "theta",
            ],
        ),
        (
            "locus.svg",
            vec![
                "rootlocus",
                "slosh_vehicle",
                "--input",
                "Mbar",
                "--vary",
                "beta",
                "--from",
                "0",
                "--to",
                "3",
                "--points",
                "5",
            ],
        ),
        ("linearize.svg", vec!["linearize", "slosh_vehicle"]),
    ];
    for (name, args) in runs {
        let path = svg(name);
        succeeds(&[&args[..], &["--set", "eps=0.1,kbar=15", "--plot", &path]].concat());
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("(ε = 0.1, k̄ = 15)"), "{name}: {text}");
    }
}

#[test]
fn an_output_folder_that_is_a_file_is_named_as_such() {
    let file = scratch("out-file").join("afile");
    std::fs::write(&file, "mine").unwrap();
    let path = file.to_str().unwrap();
    fails(&["reproduce", "--out", path], 2, "is a file, not a folder");
    fails(
        &[
            "run",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/paper.toml"),
            "--out",
            path,
        ],
        2,
        "is a file, not a folder",
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
}
