//! Stability as the commands report it: branch-point curves that are branch points, curves
//! from anywhere, non-isolated equilibria explained, and the eigenvalues and stability of
//! `trim`, `linearize` and `eval`; each checked against the paper's closed forms or the
//! library.

use crate::common;

use common::{json, scratch, slosh, stderr};

/// ε* = k̄/(k̄ + λβ) at the paper's baseline (eq. 20).
const CRITICAL: f64 = 10.0 / (10.0 + 19.6 * 1.5);

#[test]
fn a_branch_point_curve_in_a_parameter_that_breaks_the_symmetry_is_refused() {
    // M̄ ≠ 0 tilts the vehicle: the pitchfork of the trivial state unfolds into a fold.
    let o = slosh(&[
        "boundary",
        "slosh_vehicle",
        "--vary",
        "eps,Mbar",
        "--range",
        "Mbar=-0.5:0.5",
    ]);
    // A request the parameters cannot satisfy: an input error.
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let message = stderr(&o);
    assert!(message.contains("`Mbar` breaks the symmetry"), "{message}");
    assert!(message.contains("--kind lp"), "{message}");
    assert!(o.stdout.is_empty(), "no points that are not branch points");
    // In a parameter that keeps it, the curve is traced, on S = 0 (eq. 20).
    let v = json(&[
        "boundary",
        "slosh_vehicle",
        "--vary",
        "eps,beta",
        "--range",
        "beta=0.05:4",
        "--format",
        "json",
    ]);
    assert_eq!(v["complete"], true);
}

#[test]
fn the_fold_curve_of_the_unfolded_pitchfork_has_its_cusp_at_the_branch_point() {
    let dir = scratch("cusp");
    let fold = dir.join("fold.json");
    // At M̄ = 0.05 the tumbled branch with θ < 0 is cut off from the trivial one and folds.
    let o = slosh(&[
        "continue",
        "slosh_vehicle",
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
        "--out",
        fold.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&[
        "boundary",
        "slosh_vehicle",
        "--vary",
        "eps,Mbar",
        "--from-special",
        fold.to_str().unwrap(),
        "--range",
        "Mbar=-0.2:0.2",
        "--range",
        "eps=0:0.9",
        "--format",
        "json",
    ]);
    assert_eq!(v["curves"][0]["kind"], "LP");
    let cusps: Vec<&serde_json::Value> = v["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["kind"] == "CP")
        .collect();
    assert_eq!(cusps.len(), 1, "{}", v["special_points"]);
    let cp = cusps[0];
    // The cusp is the paper's branch point: ε = ε*, M̄ = 0.
    let (eps, mbar) = (
        cp["params"]["eps"].as_f64().unwrap(),
        cp["params"]["Mbar"].as_f64().unwrap(),
    );
    assert!((eps - CRITICAL).abs() < 1e-9, "ε = {eps}");
    assert!(mbar.abs() < 1e-9, "M̄ = {mbar}");
    // Its coefficient is the cubic coefficient of the pitchfork found by `continue` in ε.
    let branch = json(&[
        "continue",
        "slosh_vehicle",
        "--vary",
        "eps",
        "--from",
        "0.05",
        "--to",
        "0.6",
        "--format",
        "json",
    ]);
    let bp = &branch["special_points"][0];
    assert_eq!(bp["kind"], "BP");
    let (c, c_error) = (
        cp["coefficients"]["c"].as_f64().unwrap(),
        cp["coefficient_errors"]["c"].as_f64().unwrap(),
    );
    let (cubic, cubic_error) = (
        bp["coefficient"].as_f64().unwrap(),
        bp["coefficient_error"].as_f64().unwrap(),
    );
    assert!(
        (c - cubic).abs() <= 3.0 * (c_error + cubic_error) + 1e-8,
        "{c} ± {c_error} against {cubic} ± {cubic_error}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_guess_finds_the_folds_of_a_branch_that_is_not_the_zero_state() {
    let v = json(&[
        "boundary",
        "slosh_vehicle",
        "--vary",
        "eps,Mbar",
        "--set",
        "Mbar=0.05",
        "--guess",
        "theta=-1.2,phi=1.2",
        "--kind",
        "lp",
        "--range",
        "Mbar=0.01:0.2",
        "--range",
        "eps=0.05:0.9",
        "--format",
        "json",
    ]);
    let points = v["curves"][0]["points"].as_array().unwrap();
    assert_eq!(v["curves"][0]["kind"], "LP");
    assert!(points.len() > 10);
    for p in points {
        assert_eq!(p["stability"], "neutral", "{p}");
        assert!(p["state"]["theta"].as_f64().unwrap() < 0.0, "{p}");
    }
}

#[test]
fn direction_traces_one_side_of_the_start() {
    let side = |direction: &str| -> Vec<f64> {
        let v = json(&[
            "boundary",
            "slosh_vehicle",
            "--vary",
            "eps,beta",
            "--range",
            "beta=0.05:4",
            "--direction",
            direction,
            "--format",
            "json",
        ]);
        v["curves"][0]["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["params"]["beta"].as_f64().unwrap())
            .collect()
    };
    // The sweep in ε finds the boundary at the default β = 1.5.
    let (up, down) = (side("up"), side("down"));
    assert!(up.iter().all(|b| *b >= 1.5 - 1e-12), "{up:?}");
    assert!(down.iter().all(|b| *b <= 1.5 + 1e-12), "{down:?}");
    assert_eq!(*up.last().unwrap(), 4.0);
    assert_eq!(*down.first().unwrap(), 0.05);
}

#[test]
fn equilibria_that_are_not_isolated_name_what_is_free_and_the_fix() {
    let o = slosh(&[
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
    ]);
    assert_eq!(o.status.code(), Some(1));
    let message = stderr(&o);
    assert!(
        message.contains("the velocities of `z` and `x` are free"),
        "{message}"
    );
    assert!(message.contains("damp them"), "{message}");
    // A force on the undamped translation has no steady state: Newton meets the singular
    // direction away from any, and says so without claiming a continuum.
    let o = slosh(&["trim", "slosh_vehicle", "--set", "cz=0,Fz=0.1"]);
    assert_eq!(o.status.code(), Some(1));
    let message = stderr(&o);
    assert!(message.contains("singular along `z_dot`"), "{message}");
    assert!(message.contains("that is not one"), "{message}");
    assert!(!message.contains("is free"), "{message}");
    // At a steady state that is one of a continuum, the free coordinate is named.
    let o = slosh(&["trim", "slosh_vehicle", "--set", "cz=0"]);
    let message = stderr(&o);
    if !o.status.success() {
        assert!(message.contains("the velocity of `z` is free"), "{message}");
    }
}

#[test]
fn trim_and_linearize_report_eigenvalues_and_stability() {
    let model = slosh_model::find("slosh_vehicle").unwrap();
    let info = model.info();
    for (eps, stability, unstable) in [("0.1", "stable", 0), ("0.3", "unstable", 1)] {
        let set = format!("eps={eps}");
        for command in ["trim", "linearize"] {
            let v = json(&[command, "slosh_vehicle", "--set", &set, "--format", "json"]);
            assert_eq!(v["stability"], stability, "{command} at ε = {eps}");
            assert_eq!(v["unstable"], unstable);
            // The eigenvalues of the full linearization at the steady state, as the library
            // computes them.
            let mut p = info.defaults();
            p[0] = eps.parse().unwrap();
            let mut expected = slosh_model::linearize(model, &p, &[0.0; 6])
                .unwrap()
                .poles()
                .unwrap();
            expected.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
            let got = v["eigenvalues"].as_array().unwrap();
            assert_eq!(got.len(), 6);
            for (g, e) in got.iter().zip(&expected) {
                let (re, im) = (g[0].as_f64().unwrap(), g[1].as_f64().unwrap());
                assert!((re - e.re).abs() + (im - e.im).abs() < 1e-12, "{g} vs {e}");
            }
        }
        let o = slosh(&["trim", "slosh_vehicle", "--set", &set]);
        let table = String::from_utf8_lossy(&o.stdout);
        assert!(
            table.contains(&format!("stability: {stability}")),
            "{table}"
        );
    }
}

#[test]
fn eval_prints_the_mass_matrix_and_the_forcing() {
    let v = json(&[
        "eval",
        "slosh_vehicle",
        "--state",
        "theta=0.1,phi=-0.2,theta_dot=0.3",
        "--mass-forcing",
        "--format",
        "json",
    ]);
    let model = slosh_model::find("slosh_vehicle").unwrap();
    let p = model.info().defaults();
    let q = [0.0, 0.0, 0.1, -0.2];
    let dq = [0.0, 0.0, 0.3, 0.0];
    let (m, f) = model.mass_forcing(&q, &dq, &p).unwrap();
    for i in 0..4 {
        for j in 0..4 {
            assert_eq!(v["mass_matrix"][i][j].as_f64().unwrap(), m[(i, j)]);
        }
        assert_eq!(v["forcing"][i].as_f64().unwrap(), f[i]);
    }
    assert_eq!(
        v["coordinates"],
        serde_json::json!(["z", "x", "theta", "phi"])
    );
}
