//! `slosh cycles`: the cycles of the paper's model for β < 0, from its Hopf point and from a
//! simulated orbit, their outputs, and its errors.

use super::common::{arg, fails, json, scratch, succeeds};

const HOPF: [&str; 10] = [
    "cycles",
    "slosh_vehicle",
    "--vary",
    "eps",
    "--from",
    "0.5",
    "--to",
    "0.95",
    "--set",
    "beta=-0.5",
];

fn hopf_run(extra: &[&str]) -> serde_json::Value {
    let mut args = HOPF.to_vec();
    args.extend(extra);
    json(&args)
}

#[test]
fn cycles_start_at_the_hopf_point_and_grow_stable_to_the_bound() {
    let v = hopf_run(&["--format", "json"]);
    assert_eq!(v["complete"], true, "{}", v["stopped"]);
    let branch = &v["branches"][0];
    assert!(
        branch["origin"]
            .as_str()
            .unwrap()
            .starts_with("HB at eps=0.88711")
    );
    assert_eq!(branch["end"]["kind"], "bound");
    let points = branch["points"].as_array().unwrap();
    let first = &points[0];
    // The first cycle is small (amplitude 0.01 in the L² norm) and at the Hopf frequency.
    assert!(first["l2_norm"].as_f64().unwrap() < 0.02, "{first}");
    let last = points.last().unwrap();
    assert_eq!(last["params"]["eps"], 0.95);
    assert_eq!(last["stable"], true);
    // Six multipliers, the trivial one at 1 to better than 1e-8.
    assert_eq!(last["multipliers"].as_array().unwrap().len(), 6);
    assert!(last["trivial_multiplier_error"].as_f64().unwrap() < 1e-8);
    // The period error estimate bounds the change to a mesh twice as fine.
    let fine = hopf_run(&["--format", "json", "--ntst", "80"]);
    let fine_last = fine["branches"][0]["points"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .clone();
    let change = (fine_last["period"].as_f64().unwrap() - last["period"].as_f64().unwrap()).abs();
    assert!(change <= last["period_error"].as_f64().unwrap(), "{change}");
    // Orbits only when asked for.
    assert!(last.get("orbit").is_none());
}

#[test]
fn a_simulated_orbit_continues_to_the_same_cycles() {
    let dir = scratch("cycles-orbit");
    let orbit = dir.join("orbit.csv");
    succeeds(&[
        "simulate",
        "slosh_vehicle",
        "--set",
        "eps=0.92,beta=-0.5",
        "--init",
        "theta=0.1",
        "--t-end",
        "400",
        "--every",
        "0.005",
        "--rtol",
        "1e-11",
        "--format",
        "csv",
        "--out",
        &arg(&orbit),
    ]);
    let v = json(&[
        "cycles",
        "slosh_vehicle",
        "--vary",
        "eps",
        "--from",
        "0.92",
        "--to",
        "0.95",
        "--set",
        "beta=-0.5",
        "--from-orbit",
        &arg(&orbit),
        "--format",
        "json",
        "--orbits",
    ]);
    let branch = &v["branches"][0];
    let first = &branch["points"][0];
    assert_eq!(first["params"]["eps"], 0.92);
    // The same cycle as the one continued from the Hopf point to ε = 0.92.
    let mut to = HOPF.to_vec();
    to[7] = "0.92";
    to.extend(["--format", "json"]);
    let from_hopf = json(&to);
    let last = from_hopf["branches"][0]["points"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .clone();
    assert_eq!(last["params"]["eps"], 0.92);
    let (period, expected) = (
        first["period"].as_f64().unwrap(),
        last["period"].as_f64().unwrap(),
    );
    assert!((period - expected).abs() < 1e-9, "{period} {expected}");
    let amplitude = |p: &serde_json::Value| p["amplitude"]["theta"].as_f64().unwrap();
    // Extremes from the interpolant sampled at 8·NCOL points per interval: to about 1e-4.
    let (a, b) = (amplitude(first), amplitude(&last));
    assert!((a - b).abs() < 1e-4 * b, "{a} {b}");
    let orbit = &first["orbit"];
    assert_eq!(orbit["times"].as_array().unwrap().len(), 161);
    assert_eq!(orbit["states"][0].as_array().unwrap().len(), 6);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_job_simulates_then_continues_the_orbit_it_wrote() {
    let dir = scratch("cycles-job");
    let job = dir.join("job.toml");
    std::fs::write(
        &job,
        r#"model = "slosh_vehicle"
set = { beta = -0.5 }

[[study]]
name = "settle"
command = "simulate"
set = { eps = 0.92, beta = -0.5 }
init = { theta = 0.1 }
t_end = 400
every = 0.005
format = "csv"
out = "orbit.csv"

[[study]]
name = "cycles"
command = "cycles"
vary = "eps"
from = 0.92
to = 0.95
set = { beta = -0.5 }
from_orbit = "orbit.csv"
format = "csv"
out = "cycles.csv"
plot_multipliers = ["multipliers.svg"]
"#,
    )
    .unwrap();
    succeeds(&["run", &arg(&job), "--out", &arg(&dir), "--quiet"]);
    let csv = std::fs::read_to_string(dir.join("cycles.csv")).unwrap();
    assert!(csv.starts_with("branch,label,eps,period,period error,amplitude z_dot,min z_dot"));
    assert!(csv.lines().count() > 3);
    assert!(
        std::fs::read_to_string(dir.join("multipliers.svg"))
            .unwrap()
            .contains("<svg")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_inputs_are_refused_before_any_work() {
    let with = |extra: &[&str]| {
        let mut args = HOPF.to_vec();
        args.extend(extra);
        args.iter().map(|s| s.to_string()).collect::<Vec<String>>()
    };
    let run = |extra: &[&str], code: i32, message: &str| {
        let args = with(extra);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        fails(&refs, code, message);
    };
    run(
        &["--ncol", "9"],
        2,
        "NCOL must be from 2 to 7 collocation points per interval, not 9",
    );
    run(&["--ntst", "1"], 2, "NTST must be from 2");
    run(
        &["--max-period", "0"],
        2,
        "the largest period must be positive",
    );
    run(&["--plot-orbits", "orbits.txt"], 2, "--plot-orbits");
    run(
        &["--from-orbit", "/nonexistent/orbit.csv"],
        2,
        "cannot read it",
    );
    let dir = scratch("cycles-bad");
    let header = dir.join("header.csv");
    std::fs::write(&header, "t,theta\n0,0\n1,1\n").unwrap();
    run(
        &["--from-orbit", &arg(&header)],
        2,
        "no column for the state `z_dot`",
    );
    let still = dir.join("still.csv");
    let mut text = String::from("t,z_dot,x_dot,theta,theta_dot,phi,phi_dot\n");
    for k in 0..10 {
        text.push_str(&format!("{k},0,0,0,0,0,0\n"));
    }
    std::fs::write(&still, &text).unwrap();
    run(
        &["--from-orbit", &arg(&still)],
        2,
        "does not move: an equilibrium",
    );
    // No Hopf point where the trivial state only loses stability at a branch point.
    fails(
        &[
            "cycles",
            "slosh_vehicle",
            "--vary",
            "eps",
            "--from",
            "0.1",
            "--to",
            "0.3",
        ],
        1,
        "no Hopf point on the equilibria from eps=0.1 to eps=0.3",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Rössler's system as a spec (its states the velocities of three ignorable coordinates).
pub const ROSSLER: &str = r#"[coordinates]
X = { ignorable = true }
Y = { ignorable = true }
Z = { ignorable = true }
[parameters]
a = { default = 0.2 }
b = { default = 0.2 }
c = { default = 2.5 }
[energy]
T = "0.5*(dt(X).powi(2) + dt(Y).powi(2) + dt(Z).powi(2))"
[forces]
X = "-dt(Y) - dt(Z)"
Y = "dt(X) + a*dt(Y)"
Z = "b + dt(Z)*(dt(X) - c)"
"#;

#[test]
fn a_spec_of_rossler_doubles_its_period_twice_with_period_doubling() {
    let dir = scratch("cycles-rossler");
    let spec = dir.join("rossler.toml");
    std::fs::write(&spec, ROSSLER).unwrap();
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
        "4",
        "--from-orbit",
        &arg(&orbit),
        "--period-doubling",
        "--format",
        "json",
    ]);
    let branches = v["branches"].as_array().unwrap();
    assert_eq!(branches.len(), 2, "{v}");
    let pd = |b: &serde_json::Value| -> Vec<f64> {
        b["special_points"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| s["kind"] == "PD")
            .map(|s| s["params"]["c"].as_f64().unwrap())
            .collect()
    };
    // The literature's c = 2.8324 and 3.8374 (a = b = 0.2); the library's test checks the
    // first against shooting.
    let first = pd(&branches[0]);
    assert!((first[0] - 2.83245).abs() < 1e-4, "{first:?}");
    assert!(
        branches[1]["origin"]
            .as_str()
            .unwrap()
            .starts_with("PD of branch 1")
    );
    let period = |b: &serde_json::Value| b["points"][0]["period"].as_f64().unwrap();
    let special_period = branches[0]["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["kind"] == "PD")
        .unwrap()["period"]
        .as_f64()
        .unwrap();
    assert!((period(&branches[1]) - 2.0 * special_period).abs() < 1e-3 * special_period);
    let second = pd(&branches[1]);
    assert!((second[0] - 3.8374).abs() < 1e-3, "{second:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
