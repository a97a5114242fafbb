//! `slosh cycles … --curve`: folds and period doublings of cycles followed in two parameters,
//! against a closed form and against the multipliers, in a job, and its errors.

use super::common::{arg, fails, json, scratch, succeeds};
use std::f64::consts::PI;

/// ṙ = r(μ + νr² − r⁴), θ̇ = 1 + r² as a spec (the states are the velocities of two ignorable
/// coordinates): for ν > 0 the subcritical cycles fold at μ = −ν²/4, r² = ν/2, with period
/// 2π/(1 + ν/2).
const QUINTIC: &str = r#"[coordinates]
X = { ignorable = true }
Y = { ignorable = true }
[parameters]
mu = { default = -0.5 }
nu = { default = 1.0 }
[energy]
T = "0.5*(dt(X).powi(2) + dt(Y).powi(2))"
[forces]
X = "(mu + nu*(dt(X).powi(2) + dt(Y).powi(2)) - (dt(X).powi(2) + dt(Y).powi(2)).powi(2))*dt(X) - (1 + dt(X).powi(2) + dt(Y).powi(2))*dt(Y)"
Y = "(1 + dt(X).powi(2) + dt(Y).powi(2))*dt(X) + (mu + nu*(dt(X).powi(2) + dt(Y).powi(2)) - (dt(X).powi(2) + dt(Y).powi(2)).powi(2))*dt(Y)"
"#;

fn quintic(dir: &std::path::Path) -> String {
    let spec = dir.join("quintic.toml");
    std::fs::write(&spec, QUINTIC).unwrap();
    arg(&spec)
}

#[test]
fn the_fold_curve_of_a_spec_is_mu_equals_minus_nu_squared_over_four() {
    let dir = scratch("cycle-curves-lpc");
    let spec = quintic(&dir);
    let plot = dir.join("lpc.svg");
    let args = [
        "cycles",
        spec.as_str(),
        "--vary",
        "mu",
        "--from",
        "-1",
        "--to",
        "1",
        "--curve",
        "lpc",
        "--second",
        "nu=0.2:1.8",
        "--plot",
        &arg(&plot),
        "--format",
        "json",
    ];
    let v = json(&args);
    assert_eq!(v["complete"], true, "{}", v["stopped"]);
    let curve = &v["curves"][0];
    assert_eq!(curve["kind"], "LPC");
    assert_eq!(curve["parameters"], serde_json::json!(["mu", "nu"]));
    let ends = curve["ends"].as_array().unwrap();
    assert!(ends.iter().all(|e| e["kind"] == "bound"), "{ends:?}");
    let points = curve["points"].as_array().unwrap();
    assert!(points.len() > 10);
    for p in points {
        let (mu, nu) = (
            p["params"]["mu"].as_f64().unwrap(),
            p["params"]["nu"].as_f64().unwrap(),
        );
        assert!((mu + nu * nu / 4.0).abs() < 1e-9, "{p}");
        let period = p["period"].as_f64().unwrap();
        assert!((period - 2.0 * PI / (1.0 + nu / 2.0)).abs() < 1e-9, "{p}");
        let amplitude = p["amplitude"]["X_dot"].as_f64().unwrap();
        assert!((amplitude - (nu / 2.0).sqrt()).abs() < 1e-6, "{p}");
        assert!(p["critical_multiplier_error"].as_f64().unwrap() < 1e-4);
    }
    // From ν = 0.2 to 1.8 in order, through the fold found at ν = 1.
    let nus: Vec<f64> = points
        .iter()
        .map(|p| p["params"]["nu"].as_f64().unwrap())
        .collect();
    assert!(nus.windows(2).all(|w| w[0] < w[1]), "{nus:?}");
    assert_eq!((nus[0], nus[nus.len() - 1]), (0.2, 1.8));
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.contains("LPC curve 1"));
    // The table: one row per point and a line naming the curve's start.
    let mut table_args = args[..10].to_vec();
    table_args.extend(["--second", "nu=0.2:1.8"]);
    let table = succeeds(&table_args);
    assert!(
        table.contains("LPC curve 1 from the LPC of branch 1 at mu=-0.2"),
        "{table}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_fold_of_a_spec_has_the_closed_form_normal_form_coefficients() {
    // At ν = 1: b = ν(1 + ν/2) = 3/2 and β = −ν/(1 + ν/2) = −2/3 (the derivation in
    // `bifurcation/tests/cycles/fold_normal_form.rs`); the spec's derivatives are exact, so
    // both hold to the collocation's accuracy, and the text says on which side the cycles are.
    let dir = scratch("cycle-fold-normal-form");
    let spec = quintic(&dir);
    let args = [
        "cycles",
        spec.as_str(),
        "--vary",
        "mu",
        "--from",
        "-1",
        "--to",
        "1",
    ];
    let mut with_json = args.to_vec();
    with_json.extend(["--format", "json"]);
    let v = json(&with_json);
    let specials = v["branches"][0]["special_points"].as_array().unwrap();
    let fold = specials.iter().find(|s| s["kind"] == "LPC").unwrap();
    let coefficient = &fold["coefficient"];
    assert_eq!(coefficient["name"], "b");
    let (b, error) = (
        coefficient["value"].as_f64().unwrap(),
        coefficient["error"].as_f64().unwrap(),
    );
    let beta = fold["unfolding"].as_f64().unwrap();
    assert!((b - 1.5).abs() < 1e-9 && error < 1e-8, "{coefficient}");
    assert!((beta + 2.0 / 3.0).abs() < 1e-9, "{beta}");
    let table = succeeds(&args);
    let after = |label: &str| -> f64 {
        let rest = &table[table.find(label).unwrap_or_else(|| panic!("{table}")) + label.len()..];
        let end = rest.find([' ', ')']).unwrap();
        rest[..end].parse().unwrap()
    };
    assert!((after(", b = ") - 1.5).abs() < 1e-9, "{table}");
    assert!(
        (after("(two cycles for mu > ") + 0.25).abs() < 1e-9,
        "{table}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_period_doubling_curve_keeps_a_multiplier_at_minus_one() {
    let dir = scratch("cycle-curves-pd");
    let spec = dir.join("rossler.toml");
    std::fs::write(&spec, super::cycles::ROSSLER).unwrap();
    let orbit = dir.join("orbit.csv");
    succeeds(&[
        "simulate",
        &arg(&spec),
        "--init",
        "X_dot=1,Y_dot=1",
        "--t-end",
        "300",
        "--every",
        "0.01",
        "--format",
        "csv",
        "--out",
        &arg(&orbit),
    ]);
    let v = json(&[
        "cycles",
        &arg(&spec),
        "--vary",
        "c",
        "--from",
        "2.5",
        "--to",
        "6",
        "--from-orbit",
        &arg(&orbit),
        "--curve",
        "pd",
        "--second",
        "a=0.15:0.3",
        "--max-step",
        "0.05",
        "--format",
        "json",
    ]);
    assert_eq!(v["complete"], true, "{}", v["stopped"]);
    let curve = &v["curves"][0];
    assert_eq!(curve["kind"], "PD");
    let points = curve["points"].as_array().unwrap();
    for p in points {
        // The cycle's own multipliers (not the extended system's): one at −1.
        let nearest = p["multipliers"]
            .as_array()
            .unwrap()
            .iter()
            .map(|z| (z[0].as_f64().unwrap() + 1.0).hypot(z[1].as_f64().unwrap()))
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-7, "{p}");
        assert_eq!(p["params"]["b"], 0.2);
    }
    // Through the doubling of the branch at a = 0.2 (c = 2.83245, checked by shooting in the
    // library's tests), to the bound a = 0.15 one way and to c = 2.5 (--from) the other.
    let at = |a: f64| {
        points
            .iter()
            .find(|p| p["params"]["a"] == a)
            .map(|p| p["params"]["c"].as_f64().unwrap())
    };
    assert!((at(0.2).unwrap() - 2.83245).abs() < 1e-4);
    let ends = curve["ends"].as_array().unwrap();
    assert!(ends.iter().all(|e| e["kind"] == "bound"), "{ends:?}");
    assert!(at(0.15).is_some(), "{ends:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_job_follows_a_fold_curve() {
    let dir = scratch("cycle-curves-job");
    let spec = quintic(&dir);
    let job = dir.join("job.toml");
    std::fs::write(
        &job,
        format!(
            r#"model = "{}"

[[study]]
name = "fold"
command = "cycles"
vary = "mu"
from = -1
to = 1
curve = "lpc"
second = "nu=0.5:1.5"
format = "csv"
out = "fold.csv"
"#,
            spec.replace('\\', "/")
        ),
    )
    .unwrap();
    succeeds(&["run", &arg(&job), "--out", &arg(&dir), "--quiet"]);
    let csv = std::fs::read_to_string(dir.join("fold.csv")).unwrap();
    assert!(
        csv.starts_with("curve,kind,mu,nu,period,amplitude X_dot"),
        "{csv}"
    );
    assert!(csv.lines().count() > 5);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn curve_options_are_checked_before_any_work() {
    let dir = scratch("cycle-curves-bad");
    let spec = quintic(&dir);
    let base = [
        "cycles",
        spec.as_str(),
        "--vary",
        "mu",
        "--from",
        "-1",
        "--to",
        "1",
    ];
    let run = |extra: &[&str], code: i32, message: &str| {
        let mut args = base.to_vec();
        args.extend(extra);
        fails(&args, code, message);
    };
    run(&["--second", "nu=0:2"], 2, "give --curve lpc or --curve pd");
    run(&["--curve", "lpc"], 2, "--second");
    run(
        &["--curve", "lpc", "--second", "nu=2:3"],
        2,
        "the range must hold the value nu=1",
    );
    run(
        &["--curve", "lpc", "--second", "mu=0:1"],
        2,
        "must differ from --vary",
    );
    run(
        &["--curve", "lpc", "--second", "nu=1"],
        2,
        "expected NAME=LO:HI",
    );
    run(
        &["--curve", "lpc", "--second", "xi=0:1"],
        2,
        "--second xi=0:1: model",
    );
    // No period doubling on the quintic's cycles: said so, exit 1.
    run(
        &["--curve", "pd", "--second", "nu=0:2"],
        1,
        "cycle branch 1 has no PD",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t7_3_a_job_checks_its_curve_options_before_its_first_study_runs() {
    let dir = scratch("cycle-curves-t7-3");
    let spec = quintic(&dir);
    let job = dir.join("job.toml");
    std::fs::write(
        &job,
        format!(
            r#"model = "{}"

[[study]]
name = "settle"
command = "simulate"
init = {{ X_dot = 0.8 }}
set = {{ mu = -0.2 }}
t_end = 50
every = 0.01
format = "csv"
out = "orbit.csv"

[[study]]
name = "fold"
command = "cycles"
vary = "mu"
from = -0.2
to = 1
from_orbit = "orbit.csv"
curve = "lpc"
second = "nu=1.5:0.5"
"#,
            spec.replace('\\', "/")
        ),
    )
    .unwrap();
    let out = dir.join("out");
    fails(
        &["run", &arg(&job), "--out", &arg(&out)],
        2,
        "the lower bound must be below the upper",
    );
    assert!(!out.join("orbit.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t7_5_the_point_limit_counts_both_ways_of_a_curve_and_says_where() {
    let dir = scratch("cycle-curves-t7-5");
    let spec = quintic(&dir);
    let output = fails(
        &[
            "cycles",
            spec.as_str(),
            "--vary",
            "mu",
            "--from",
            "-1",
            "--to",
            "1",
            "--curve",
            "lpc",
            "--second",
            "nu=0.2:1.8",
            "--max-points",
            "30",
            "--format",
            "json",
        ],
        1,
        "stopped at the point limit",
    );
    let v: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(v["complete"], false);
    let stopped = v["stopped"].as_str().unwrap();
    assert!(stopped.contains("stopped at the point limit"), "{stopped}");
    assert!(stopped.contains("at mu="), "{stopped}");
    let curve = &v["curves"][0];
    assert!(curve["points"].as_array().unwrap().len() <= 30, "{curve}");
    let limited = curve["ends"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["kind"] == "point_limit")
        .unwrap();
    assert_eq!(limited["parameters"].as_array().unwrap().len(), 2);
    // Both ways at the limit: still no more points than it.
    let args = vec![
        "cycles",
        spec.as_str(),
        "--vary",
        "mu",
        "--from",
        "-1",
        "--to",
        "1",
        "--curve",
        "lpc",
        "--second",
        "nu=0:2",
        "--max-step",
        "0.5",
        "--max-points",
        "18",
        "--format",
        "csv",
    ];
    let output = fails(&args, 1, "stopped at the point limit");
    let csv = String::from_utf8(output.stdout).unwrap();
    let rows = csv.lines().filter(|l| l.contains(",LPC,")).count();
    assert!(rows <= 18, "{rows}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t7_6_a_curve_of_a_bifurcation_the_branch_lacks_still_writes_the_branch() {
    let dir = scratch("cycle-curves-t7-6");
    let spec = quintic(&dir);
    let out = dir.join("cycles.csv");
    fails(
        &[
            "cycles",
            spec.as_str(),
            "--vary",
            "mu",
            "--from",
            "-1",
            "--to",
            "1",
            "--curve",
            "pd",
            "--second",
            "nu=0:2",
            "--format",
            "csv",
            "--out",
            &arg(&out),
        ],
        1,
        "cycle branch 1 has no PD",
    );
    let csv = std::fs::read_to_string(&out).unwrap();
    assert!(csv.starts_with("branch,label,mu,period"), "{csv}");
    assert!(csv.contains(",LPC,"), "{csv}");
    assert!(
        csv.trim_end().ends_with("cycle branch 1 has no PD"),
        "{csv}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t7_7_a_field_of_one_state_is_told_it_has_no_cycles() {
    let dir = scratch("cycle-curves-t7-7");
    let spec = dir.join("one.toml");
    std::fs::write(
        &spec,
        "[coordinates]\nX = { ignorable = true }\n[parameters]\nmu = { default = 1.0 }\n\
         [energy]\nT = \"0.5*dt(X).powi(2)\"\n[forces]\nX = \"mu - dt(X)\"\n",
    )
    .unwrap();
    let orbit = dir.join("orbit.csv");
    let mut text = String::from("t,X_dot\n");
    for k in 0..100 {
        let t = k as f64 * 0.1;
        text.push_str(&format!("{t},{}\n", t.sin()));
    }
    std::fs::write(&orbit, text).unwrap();
    fails(
        &[
            "cycles",
            &arg(&spec),
            "--vary",
            "mu",
            "--from",
            "0",
            "--to",
            "1",
            "--from-orbit",
            &arg(&orbit),
        ],
        1,
        "a field of one state has no periodic orbits",
    );
    let _ = std::fs::remove_dir_all(&dir);
}
