//! The `slosh` binary, run as a user would.

use std::process::Output;

use crate::common;

use common::{slosh, stderr, stdout};

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "failed: {}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("valid JSON")
}

#[test]
fn models_lists_every_generated_model_with_its_parameters() {
    let v = json(&slosh(&["models", "--format", "json"]));
    let models = v["models"].as_array().expect("a list");
    assert_eq!(models.len(), slosh_model::models().len());
    let paper = models
        .iter()
        .find(|m| m["name"] == "slosh_vehicle")
        .expect("the paper's model");
    let names: Vec<&str> = paper["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "eps", "rho", "beta", "kbar", "lambda", "cz", "cx", "ctheta", "cphi", "Fz", "Mbar"
        ]
    );
    let eps = &paper["parameters"][0];
    assert_eq!(eps["default"], 0.3);
    assert_eq!(eps["range"], "[0, 1)");
    assert_eq!(
        paper["state_names"],
        serde_json::json!(["z_dot", "x_dot", "theta", "theta_dot", "phi", "phi_dot"])
    );
    let table = stdout(&slosh(&["models"]));
    assert!(table.contains("slosh_vehicle.dimensional"));
    assert!(table.contains("slosh mass fraction"));
}

#[test]
fn eval_json_matches_the_library() {
    let v = json(&slosh(&[
        "eval",
        "slosh_vehicle",
        "--state",
        "theta=0.1,phi=-0.2",
        "--set",
        "eps=0.25",
        "--set",
        "beta=1.2",
        "--format",
        "json",
    ]));
    for key in [
        "model",
        "state_names",
        "param_names",
        "params",
        "state",
        "f",
        "jacobian",
        "param_jacobian",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(v["params"]["eps"], 0.25);
    assert_eq!(v["params"]["beta"], 1.2);
    assert_eq!(v["params"]["kbar"], 10.0);

    let model = slosh_model::find("slosh_vehicle").unwrap();
    let mut p = model.info().defaults();
    p[0] = 0.25;
    p[2] = 1.2;
    let y = [0.0, 0.0, 0.1, 0.0, -0.2, 0.0];
    let mut f = [0.0; 6];
    let mut jy = nalgebra::DMatrix::zeros(6, 6);
    model.jacobians(&y, &p, &mut f, &mut jy, None).unwrap();
    let printed: Vec<f64> = v["f"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(printed, f, "JSON carries the full-precision values");
    let jacobian = v["jacobian"].as_array().unwrap();
    assert_eq!(jacobian.len(), 6);
    assert_eq!(jacobian[2][3], 1.0, "dtheta/dt = theta_dot");
    assert_eq!(v["param_jacobian"][0].as_array().unwrap().len(), 11);
}

#[test]
fn eval_table_and_csv_show_the_state_and_the_jacobians() {
    let table = stdout(&slosh(&["eval", "slosh_vehicle", "--state", "theta=0.1"]));
    assert!(table.contains("jacobian ∂f/∂y"));
    assert!(table.contains("theta_dot"));
    let csv = stdout(&slosh(&[
        "eval",
        "slosh_vehicle.dimensional",
        "--format",
        "csv",
    ]));
    assert_eq!(
        csv.lines().count(),
        7,
        "a header and six state rows:\n{csv}"
    );
    assert!(csv.starts_with("state,value,f,d/dz_dot"));
}

#[test]
fn model_shows_equations_and_code() {
    let eq = stdout(&slosh(&["model", "slosh_vehicle", "--equations"]));
    for row in ["[z]", "[x]", "[theta]", "[phi]"] {
        assert!(eq.contains(row), "no row {row} in\n{eq}");
    }
    let code = stdout(&slosh(&["model", "slosh_vehicle", "--code"]));
    assert!(code.contains("pub fn mass_forcing"));
    assert!(code.contains("pub fn residual_jacobians"));
}

fn fails_with(args: &[&str], code: i32, message: &str) {
    common::fails(args, code, message);
}

#[test]
fn bad_input_gets_a_clear_error_and_exit_code_2() {
    fails_with(
        &["eval", "slosh_vehicel"],
        2,
        "unknown model `slosh_vehicel`; did you mean",
    );
    fails_with(
        &["eval", "slosh_vehicle", "--set", "epsilon=0.2"],
        2,
        "no parameter `epsilon`; did you mean",
    );
    fails_with(
        &["eval", "slosh_vehicle", "--set", "eps=1"],
        2,
        "`eps` = 1 is outside its allowed range [0, 1)",
    );
    fails_with(&["eval", "slosh_vehicle", "--set", "eps=-0.1"], 2, "[0, 1)");
    fails_with(
        &["eval", "slosh_vehicle", "--set", "eps=NaN"],
        2,
        "finite number",
    );
    fails_with(
        &["eval", "slosh_vehicle", "--state", "theta"],
        2,
        "malformed --state entry `theta`",
    );
    fails_with(
        &["eval", "slosh_vehicle", "--state", "theta=x"],
        2,
        "`x` is not a number",
    );
    fails_with(
        &["eval", "slosh_vehicle", "--state", "psi=1"],
        2,
        "no state variable `psi`",
    );
    fails_with(
        &["eval", "slosh_vehicle", "--state", "z=1"],
        2,
        "no state variable `z`; did you mean",
    );
    fails_with(&["model", "nope"], 2, "unknown model `nope`");
}

#[test]
fn continue_finds_the_branch_point_and_switches() {
    let v = json(&slosh(&[
        "continue",
        "slosh_vehicle",
        "--vary",
        "eps",
        "--from",
        "0.05",
        "--to",
        "0.3",
        "--switch",
        "--format",
        "json",
    ]));
    let special = v["special_points"].as_array().unwrap();
    let bp = special.iter().find(|s| s["kind"] == "BP").expect("a BP");
    let eps = bp["params"]["eps"].as_f64().unwrap();
    let critical = 10.0 / (10.0 + 19.6 * 1.5);
    assert!((eps - critical).abs() < 1e-11 * critical, "BP at {eps}");
    assert_eq!(bp["criticality"], "supercritical");
    let points = v["points"].as_array().unwrap();
    let last = points.last().unwrap();
    assert_eq!(last["branch"], 2);
    assert!((last["params"]["eps"].as_f64().unwrap() - 0.3).abs() < 1e-14);
    assert!((last["state"]["theta"].as_f64().unwrap() - 1.1501700950).abs() < 1e-9);
    assert_eq!(last["stable"], true);
    assert_eq!(last["eigenvalues"].as_array().unwrap().len(), 6);
    let table = stdout(&slosh(&[
        "continue",
        "slosh_vehicle",
        "--vary",
        "eps",
        "--from",
        "0.05",
        "--to",
        "0.6",
    ]));
    assert!(table.contains("BP at eps = 0.253807,"), "{table}");
}

#[test]
fn continue_rejects_bad_ranges() {
    fails_with(
        &[
            "continue",
            "slosh_vehicle",
            "--vary",
            "eps",
            "--from",
            "0.1",
            "--to",
            "1.2",
        ],
        2,
        "--to 1.2: parameter `eps` must lie in [0, 1)",
    );
    fails_with(
        &[
            "continue",
            "slosh_vehicle",
            "--vary",
            "epz",
            "--from",
            "0.1",
            "--to",
            "0.2",
        ],
        2,
        "no parameter `epz`",
    );
    fails_with(
        &[
            "continue",
            "slosh_vehicle",
            "--vary",
            "eps",
            "--from",
            "0.1",
            "--to",
            "0.2",
            "--switch",
        ],
        1,
        "no branch point",
    );
}

#[test]
fn boundary_traces_the_papers_stability_boundaries_on_s_equal_zero() {
    let v = json(&slosh(&[
        "boundary",
        "slosh_vehicle",
        "--vary",
        "eps,beta",
        "--range",
        "beta=0.05:4",
        "--range",
        "eps=0:0.95",
        "--family",
        "kbar=5,10,15,20",
        "--format",
        "json",
    ]));
    let curves = v["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 4);
    assert_eq!(v["special_points"].as_array().unwrap().len(), 0);
    for c in curves {
        assert_eq!(c["kind"], "BP");
        let points = c["points"].as_array().unwrap();
        assert!(points.len() > 20);
        for pt in points {
            // On the boundary one eigenvalue is zero and the others are stable.
            let eigenvalues = pt["eigenvalues"].as_array().unwrap();
            assert_eq!(eigenvalues.len(), 6);
            let nearest = eigenvalues
                .iter()
                .map(|e| e[0].as_f64().unwrap().hypot(e[1].as_f64().unwrap()))
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-8, "no zero eigenvalue: {pt}");
            // A zero eigenvalue and the rest stable: neutral, never stable.
            assert_eq!(pt["stability"], "neutral", "{pt}");
            assert_eq!(pt["unstable"], 0, "{pt}");
            let q = &pt["params"];
            let (eps, beta, kbar, lambda) = (
                q["eps"].as_f64().unwrap(),
                q["beta"].as_f64().unwrap(),
                q["kbar"].as_f64().unwrap(),
                q["lambda"].as_f64().unwrap(),
            );
            let s = kbar - eps * lambda * beta / (1.0 - eps);
            assert!(
                s.abs() < 1e-10 * kbar,
                "S = {s} at eps={eps}, beta={beta}, kbar={kbar}"
            );
        }
    }
    let v = json(&slosh(&[
        "boundary",
        "slosh_vehicle",
        "--vary",
        "kbar,lambda",
        "--range",
        "kbar=0.5:40",
        "--range",
        "lambda=1:40",
        "--family",
        "eps=0.1,0.2,0.3,0.4",
        "--format",
        "json",
    ]));
    for c in v["curves"].as_array().unwrap() {
        for pt in c["points"].as_array().unwrap() {
            let q = &pt["params"];
            let (eps, beta, kbar, lambda) = (
                q["eps"].as_f64().unwrap(),
                q["beta"].as_f64().unwrap(),
                q["kbar"].as_f64().unwrap(),
                q["lambda"].as_f64().unwrap(),
            );
            let s = kbar - eps * lambda * beta / (1.0 - eps);
            assert!(
                s.abs() < 1e-10 * kbar.max(1.0),
                "S = {s} at kbar={kbar}, lambda={lambda}, eps={eps}"
            );
        }
    }
}

#[test]
fn boundary_says_when_the_sweep_finds_no_point_of_the_kind_asked_for() {
    fails_with(
        &[
            "boundary",
            "slosh_vehicle",
            "--vary",
            "eps,beta",
            "--range",
            "beta=0.05:4",
            "--kind",
            "hb",
        ],
        1,
        "no Hopf point for eps in [0, 0.999998] at beta=1.5",
    );
}

#[test]
fn boundary_rejects_bad_input() {
    fails_with(
        &["boundary", "slosh_vehicle", "--vary", "eps"],
        2,
        "give two parameters",
    );
    fails_with(
        &["boundary", "slosh_vehicle", "--vary", "eps,beta"],
        2,
        "give --range beta=LO:HI",
    );
    fails_with(
        &[
            "boundary",
            "slosh_vehicle",
            "--vary",
            "eps,beta",
            "--range",
            "beta=4:0",
        ],
        2,
        "lower bound must be below",
    );
    fails_with(
        &[
            "boundary",
            "slosh_vehicle",
            "--vary",
            "eps,beta",
            "--range",
            "beta=0:4",
            "--family",
            "kbar=x",
        ],
        2,
        "not a number",
    );
}

#[test]
fn simulate_reproduces_figure_5_and_stops_at_a_bound() {
    // ε = 0.3: from θ₀ = 1e-3 the vehicle tumbles to the non-trivial equilibrium.
    let v = json(&slosh(&[
        "simulate",
        "slosh_vehicle",
        "--set",
        "eps=0.3",
        "--init",
        "theta=1e-3",
        "--t-end",
        "1000",
        "--every",
        "250",
        "--format",
        "json",
    ]));
    let times: Vec<f64> = v["times"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_f64().unwrap())
        .collect();
    assert_eq!(times, [0.0, 250.0, 500.0, 750.0, 1000.0]);
    let names: Vec<&str> = v["state_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    let theta = names.iter().position(|s| *s == "theta").unwrap();
    let last = v["states"].as_array().unwrap().last().unwrap().clone();
    let theta_end = last[theta].as_f64().unwrap();
    assert!(
        (theta_end.abs() - 1.1501700950).abs() < 1e-8,
        "theta(1000) = {theta_end}"
    );
    assert!(v["stopped"].is_null());
    // The same run stopped where |θ| reaches 0.5.
    let text = stdout(&slosh(&[
        "simulate",
        "slosh_vehicle",
        "--set",
        "eps=0.3",
        "--init",
        "theta=1e-3",
        "--t-end",
        "100",
        "--stop-when",
        "theta=0.5",
        "--format",
        "csv",
    ]));
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((last[1 + theta].abs() - 0.5).abs() < 1e-9, "{last:?}");
}

#[test]
fn simulate_rejects_bad_input() {
    fails_with(
        &["simulate", "slosh_vehicle", "--init", "thta=1"],
        2,
        "did you mean `theta`",
    );
    fails_with(
        &["simulate", "slosh_vehicle", "--t-end=0"],
        2,
        "end time must be positive",
    );
    fails_with(&["simulate", "slosh_vehicle", "--set", "eps=1.5"], 2, "eps");
    fails_with(
        &["simulate", "slosh_vehicle", "--every=-0.1"],
        2,
        "output spacing must be positive",
    );
}

#[test]
fn trim_tf_and_rootlocus_report_the_paper_s_linear_model() {
    // Trim with a moment: θ* ≈ M/S for a small one, φ* = −θ*.
    let v = json(&slosh(&[
        "trim",
        "slosh_vehicle",
        "--set",
        "eps=0.1,Mbar=1e-6",
        "--format",
        "json",
    ]));
    let s = v["derived"]["S"].as_f64().unwrap();
    let theta = v["state"]["theta"].as_f64().unwrap();
    assert!(
        ((theta - 1e-6 / s) / theta).abs() < 1e-6,
        "{theta} vs M/S = {}",
        1e-6 / s
    );
    assert!((v["state"]["phi"].as_f64().unwrap() + theta).abs() < 1e-15);
    // G_θ at the baseline: N_θ = s³ + (c_z + c_φ/(1−ε))s² + (λ/(1−ε) + c_z c_φ)s + λc_z (28).
    let v = json(&slosh(&[
        "tf",
        "slosh_vehicle",
        "--input",
        "Mbar",
        "--output",
        "theta",
        "--leading",
        "1.21",
        "--format",
        "json",
    ]));
    let numerator: Vec<f64> = v["numerator"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_f64().unwrap())
        .collect();
    let expected = [1.0, 0.1 + 0.1 / 0.7, 19.6 / 0.7 + 0.01, 19.6 * 0.1];
    for (a, b) in numerator.iter().zip(expected) {
        assert!((a - b).abs() < 1e-10 * b, "{numerator:?}");
    }
    assert_eq!(v["denominator"][0].as_f64().unwrap(), 1.21);
    assert_eq!(v["poles"].as_array().unwrap().len(), 5);
    // Fig. 6: the pole at the origin at ε* = k̄/(k̄ + λβ).
    let v = json(&slosh(&[
        "rootlocus",
        "slosh_vehicle",
        "--input",
        "Mbar",
        "--vary",
        "eps",
        "--from",
        "0",
        "--to",
        "0.6",
        "--format",
        "json",
    ]));
    let crossings = v["crossings"].as_array().unwrap();
    assert_eq!(crossings.len(), 1);
    let eps = crossings[0]["eps"].as_f64().unwrap();
    assert!((eps - 10.0 / (10.0 + 19.6 * 1.5)).abs() < 1e-10, "{eps}");
    fails_with(
        &[
            "tf",
            "slosh_vehicle",
            "--input",
            "Mbar",
            "--output",
            "thetta",
        ],
        2,
        "did you mean `theta`",
    );
    fails_with(
        &[
            "rootlocus",
            "slosh_vehicle",
            "--input",
            "Mbar",
            "--vary",
            "eps",
            "--from",
            "0",
            "--to",
            "1.5",
        ],
        2,
        "must lie in [0, 1)",
    );
}

#[test]
fn dimensional_input_is_converted_and_checked() {
    // m = m0 = 500 kg: ε = 0.5, k̄ = 1750/(500·0.5²) = 14, S = 14 − 0.5·19.6·1.5/0.5 = −15.4.
    let v = json(&slosh(&[
        "eval",
        "slosh_vehicle",
        "--dimensional",
        "m=500,m0=500",
        "--format",
        "json",
    ]));
    assert!((v["params"]["eps"].as_f64().unwrap() - 0.5).abs() < 1e-15);
    assert!((v["params"]["kbar"].as_f64().unwrap() - 14.0).abs() < 1e-12);
    assert!((v["derived"]["S"].as_f64().unwrap() + 15.4).abs() < 1e-12);
    // --set applies after the conversion.
    let v = json(&slosh(&[
        "eval",
        "slosh_vehicle",
        "--dimensional",
        "m=500,m0=500",
        "--set",
        "kbar=20",
        "--format",
        "json",
    ]));
    assert_eq!(v["params"]["kbar"].as_f64().unwrap(), 20.0);
    fails_with(
        &["eval", "slosh_vehicle", "--dimensional", "m0=0"],
        2,
        "parameter `m0` = 0 is outside its allowed range (0, inf)",
    );
    fails_with(
        &["eval", "slosh_vehicle", "--dimensional", "mass=3"],
        2,
        "did you mean `m`",
    );
    fails_with(
        &["eval", "slosh_vehicle", "--dimensional", "F_x=100"],
        2,
        "does not depend on `F_x`",
    );
}

#[test]
fn sweep_shards_merge_into_the_whole_sweep() {
    let dir = std::env::temp_dir().join(format!("slosh-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let grid = ["--grid", "eps=0:0.9:23", "--grid", "beta=0:4:17"];
    let whole = dir.join("whole.csv");
    let mut args = vec!["sweep", "slosh_vehicle"];
    args.extend(grid);
    let whole_arg = whole.to_str().unwrap().to_string();
    let whole_svg = dir.join("whole.svg").to_str().unwrap().to_string();
    let mut a = args.clone();
    a.extend(["--out", &whole_arg, "--plot", &whole_svg]);
    assert!(slosh(&a).status.success());
    let mut parts = Vec::new();
    for shard in ["0/3", "1/3", "2/3"] {
        let path = dir.join(format!("part{}.csv", &shard[..1]));
        let path_arg = path.to_str().unwrap().to_string();
        let mut a = args.clone();
        a.extend(["--shard", shard, "--out", &path_arg]);
        assert!(slosh(&a).status.success());
        parts.push(path_arg);
    }
    let merged_svg = dir.join("merged.svg").to_str().unwrap().to_string();
    let merged = stdout(&slosh(&[
        "sweep-merge",
        &parts[1],
        &parts[2],
        &parts[0],
        "--plot",
        &merged_svg,
    ]));
    assert_eq!(merged, std::fs::read_to_string(&whole).unwrap());
    // The merged map is drawn as the whole one: the same cells (only the labels differ, the
    // merge knowing no units).
    let shapes = |path: &str| {
        let svg = std::fs::read_to_string(path).unwrap();
        let mut kept = String::new();
        for piece in svg.split("<text").enumerate().map(|(k, p)| {
            if k == 0 {
                p
            } else {
                p.split_once("</text>").map_or("", |x| x.1)
            }
        }) {
            kept.push_str(piece);
        }
        kept
    };
    assert!(shapes(&whole_svg).matches("<rect").count() > 17);
    assert_eq!(shapes(&merged_svg), shapes(&whole_svg));
    // The provenance lines, the columns, the rows and the trailer.
    assert_eq!(merged.lines().count(), 8 + 1 + 23 * 17 + 1);
    assert_eq!(
        merged.lines().filter(|l| !l.starts_with('#')).count(),
        1 + 23 * 17
    );
    fails_with(
        &["sweep-merge", &parts[0], &parts[2]],
        2,
        "slice 1/3 is missing",
    );
    fails_with(
        &["sweep", "slosh_vehicle", "--grid", "eps=0:1.2:10"],
        2,
        "1.2 is outside the allowed range [0, 1) of `eps`",
    );
    fails_with(
        &["sweep", "slosh_vehicle", "--grid", "eps=0:0.5"],
        2,
        "expected NAME=FROM:TO:POINTS",
    );
    fails_with(
        &[
            "sweep",
            "slosh_vehicle",
            "--grid",
            "eps=0:0.5:5",
            "--shard",
            "3/3",
        ],
        2,
        "expected I/N with 0 ≤ I < N",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_registered_model_is_in_every_command_by_itself() {
    let v = json(&slosh(&["models", "--format", "json"]));
    let names: Vec<String> = v["models"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap().to_string())
        .collect();
    assert!(
        names.iter().any(|n| n == "slosh_vehicle_3modes"),
        "{names:?}"
    );
    for name in &names {
        let eval = json(&slosh(&["eval", name, "--format", "json"]));
        assert!(
            eval["f"].as_array().is_some_and(|f| !f.is_empty()),
            "{name}: {eval}"
        );
        let o = slosh(&["linearize", name, "--format", "json"]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
    }
    // A multi-mode model through continuation, by its own parameter names.
    let table = stdout(&slosh(&[
        "continue",
        "slosh_vehicle_2modes",
        "--vary",
        "eps1",
        "--from",
        "0.05",
        "--to",
        "0.6",
    ]));
    assert!(table.contains("BP at eps1 = 0.230051,"), "{table}");
}

#[test]
fn a_continuation_of_non_isolated_equilibria_fails_with_the_reason() {
    fails_with(
        &[
            "continue",
            "slosh_vehicle",
            "--vary",
            "eps",
            "--from",
            "0.05",
            "--to",
            "0.6",
            "--set",
            "cz=0,cx=0,ctheta=0,cphi=0",
        ],
        1,
        "the equilibria are not isolated",
    );
    fails_with(
        &[
            "rootlocus",
            "slosh_vehicle",
            "--input",
            "Mbar",
            "--vary",
            "eps",
            "--from",
            "0",
            "--to",
            "0.5",
            "--points",
            "100000000",
        ],
        2,
        "at most 1000000 values",
    );
    fails_with(
        &[
            "simulate",
            "slosh_vehicle",
            "--t-end",
            "1e10",
            "--every",
            "1e-3",
        ],
        2,
        "of memory, more than half",
    );
    fails_with(
        &[
            "sweep",
            "slosh_vehicle",
            "--grid",
            "eps=0:0.5:100000000000",
            "--grid",
            "beta=0:1:1000000000",
        ],
        2,
        "more than 10^12",
    );
}

#[path = "cli/cycle_curves.rs"]
mod cycle_curves;
#[path = "cli/cycles.rs"]
mod cycles;
#[path = "cli/eighth_trial.rs"]
mod eighth_trial;
#[path = "cli/inputs.rs"]
mod inputs;
#[path = "cli/numbers.rs"]
mod numbers;
#[path = "cli/output_trial.rs"]
mod output_trial;
#[path = "cli/second_output_trial.rs"]
mod second_output_trial;
#[path = "cli/stability_only.rs"]
mod stability_only;

/// `slosh --help` says what the tool does, not the crate's description (newcomer trial, item 4).
#[test]
fn help_says_what_the_tool_does() {
    let o = slosh(&["--help"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let first = stdout(&o).lines().next().unwrap_or_default().to_string();
    assert!(
        first.contains("sloshing liquid") && stdout(&o).contains("Lagrangian"),
        "{first}"
    );
    assert!(!stdout(&o).contains("The `slosh` command line"));
}

#[test]
fn the_nondimensional_coordinates_are_dimensionless_and_the_dimensional_in_metres() {
    let unit = |model: &str, coordinate: &str| {
        let v = json(&slosh(&["model", model, "--format", "json"]));
        v["coordinates"]
            .as_array()
            .expect("coordinates")
            .iter()
            .find(|c| c["name"] == coordinate)
            .unwrap_or_else(|| panic!("{model} has no {coordinate}"))["unit"]
            .as_str()
            .expect("a unit")
            .to_string()
    };
    for model in [
        "slosh_vehicle",
        "slosh_vehicle_2modes",
        "slosh_vehicle_4modes",
    ] {
        // h_z = z/l and h_x = x/l: lengths in units of the pendulum's.
        assert_eq!(unit(model, "z"), "", "{model}");
        assert_eq!(unit(model, "x"), "", "{model}");
        assert_eq!(unit(model, "theta"), "rad", "{model}");
        let dimensional = format!("{model}.dimensional");
        assert_eq!(unit(&dimensional, "z"), "m");
        assert_eq!(unit(&dimensional, "x"), "m");
    }
    let table = stdout(&slosh(&["models"]));
    let first = table.split("\n\n").next().expect("the first model");
    assert!(
        first
            .lines()
            .any(|l| l.split_whitespace().take(2).eq(["z", "ignorable"])),
        "{first}"
    );
}
