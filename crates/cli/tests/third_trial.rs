//! What a third outside trial found (`docs/reliability.md`, "The third trial"), each as the
//! trial's command with what it must do now.

use crate::common;

use common::{arg, boundary_from_special, branch_to, fails, json, scratch, slosh, stderr};

/// The stability and the eigenvalues of `command` (trim or linearize) at `set`.
fn spectrum(command: &str, set: &str) -> (String, Vec<(f64, f64)>) {
    let v = json(&[command, "slosh_vehicle", "--set", set, "--format", "json"]);
    let eigenvalues = v["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e[0].as_f64().unwrap(), e[1].as_f64().unwrap()))
        .collect();
    (v["stability"].as_str().unwrap().to_string(), eigenvalues)
}

#[test]
fn f1_a_stiff_pitch_spring_does_not_make_the_vehicle_unstable() {
    // k̄ = 1e20: the eigenvalues of the printed A by numpy (LAPACK, balanced) are
    // −0.0546 ± 9.0909e9i, −0.0700, −0.0864 ± 5.2906i; it gave 5.13e10 and "unstable".
    for kbar in ["1e18", "1e20", "1e22"] {
        let (stability, eigenvalues) = spectrum("trim", &format!("kbar={kbar}"));
        assert_ne!(stability, "unstable", "k̄ = {kbar}: {eigenvalues:?}");
        assert!(eigenvalues.iter().all(|e| e.0 < 0.0), "{eigenvalues:?}");
    }
    let (_, eigenvalues) = spectrum("trim", "kbar=1e20");
    let slow: Vec<_> = eigenvalues.iter().filter(|e| e.1.abs() < 1e3).collect();
    for (re, im) in [(-0.0700052, 0.0), (-0.0864259, 5.290598)] {
        assert!(
            slow.iter()
                .any(|e| (e.0 - re).abs() < 1e-5 && (e.1.abs() - im).abs() < 1e-5),
            "{re} ± {im}i not in {eigenvalues:?}"
        );
    }
}

#[test]
fn f3_a_state_nothing_depends_on_leaves_the_others_right() {
    // cx = 1e300 damps x_dot, which nothing else depends on: the other eigenvalues are those
    // of the model without it (numpy: 1.1536, −0.07, −0.1093 ± 6.55i, −1.217), unstable.
    let v = json(&[
        "linearize",
        "slosh_vehicle",
        "--set",
        "cx=1e300",
        "--format",
        "json",
    ]);
    assert_eq!(v["stability"], "unstable", "{v}");
    let largest = v["eigenvalues"][0][0].as_f64().unwrap();
    let (_, default) = spectrum("linearize", "cx=0.1");
    assert!(
        (largest - default[0].0).abs() < 1e-12,
        "{largest} vs {default:?}"
    );
}

#[test]
fn f4_continuation_and_boundary_points_carry_their_resolution() {
    let v = json(&[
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
    let points = v["points"].as_array().unwrap();
    assert!(points.iter().all(|p| p["resolution"].is_number()));
    // Every point of a boundary has a zero eigenvalue: neutral, with the field.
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
    let points = v["curves"][0]["points"].as_array().unwrap();
    assert!(
        points
            .iter()
            .all(|p| p["stability"] == "neutral"
                && p["resolution"].as_f64().is_some_and(|r| r >= 0.0))
    );
}

#[test]
fn f6_a_step_longer_than_the_whole_range_is_refused() {
    for option in ["--step", "--max-step"] {
        fails(
            &[
                "continue",
                "slosh_vehicle",
                "--vary",
                "beta",
                "--from",
                "0",
                "--to",
                "4",
                option,
                "1e308",
            ],
            2,
            "is longer than the whole range",
        );
    }
}

#[test]
fn f8_a_study_may_not_read_what_a_later_study_writes() {
    let dir = scratch("third-stale");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    // A stale file from an earlier run is there.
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
        "kbar=12",
        "--format",
        "json",
        "--out",
        &arg(&out.join("br.json")),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let job = dir.join("job.toml");
    std::fs::write(
        &job,
        "model = \"slosh_vehicle\"\n\
         [[study]]\nname = \"edge\"\ncommand = \"boundary\"\nvary = \"eps,beta\"\n\
         range = [\"beta=0.05:4\"]\nfrom_special = \"br.json\"\nout = \"bd.csv\"\n\
         [[study]]\nname = \"branch\"\ncommand = \"continue\"\nvary = \"eps\"\nfrom = 0.05\n\
         to = 0.6\nformat = \"json\"\nout = \"br.json\"\n",
    )
    .unwrap();
    let o = slosh(&["run", &arg(&job), "--out", &arg(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("which the later study `branch`"),
        "{}",
        stderr(&o)
    );
    assert!(!out.join("bd.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn f5_an_edited_start_is_checked_for_its_kind_and_its_place() {
    let dir = scratch("third-edited");
    let original = branch_to(&dir.join("branch.json"));
    let boundary = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut v = original.clone();
        let bp = v["special_points"]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .find(|s| s["kind"] == "BP")
            .expect("a BP");
        edit(bp);
        let edited = dir.join("edited.json");
        std::fs::write(&edited, v.to_string()).unwrap();
        boundary_from_special(&edited)
    };
    // Moved by 1e-11: still the branch point (it was taken for a broken symmetry).
    let o = boundary(&|bp| {
        let eps = bp["params"]["eps"].as_f64().unwrap();
        bp["params"]["eps"] = serde_json::json!(eps + 1e-11);
    });
    assert!(o.status.success(), "{}", stderr(&o));
    // Relabelled a fold: a branch point is not one.
    let o = boundary(&|bp| bp["kind"] = serde_json::json!("LP"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the start is a branch point, not a fold"),
        "{}",
        stderr(&o)
    );
    // Moved off the branch in the state: exit 2 naming both points (it was exit 1).
    let o = boundary(&|bp| bp["state"]["theta"] = serde_json::json!(0.1));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        // eps = 10/39.4 (S = 0), to the last digits rounding leaves.
        stderr(&o).contains("is not a BP at eps = 0.253807106598984"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn f9_a_partial_simulation_keeps_its_last_good_step() {
    // With outputs every 10 s, the solver stops at the step limit near t = 23.9: the last
    // row is that step (it was t = 20, and the stretch after it was lost).
    let o = fails(
        &[
            "simulate",
            "slosh_vehicle",
            "--init",
            "theta=1e-3",
            "--t-end",
            "100",
            "--every",
            "10",
            "--max-steps",
            "300",
            "--format",
            "csv",
        ],
        1,
        "accepted steps",
    );
    let text = common::stdout(&o);
    let last = text
        .lines()
        .rfind(|l| !l.starts_with('#') && !l.starts_with('t'))
        .unwrap();
    let t: f64 = last.split(',').next().unwrap().parse().unwrap();
    assert!(t > 20.0 && t < 100.0, "{text}");
    let stopped = format!("stopped at t = {t} after");
    assert!(stderr(&o).contains(&stopped), "{}", stderr(&o));
}

#[test]
fn f7_huge_and_tiny_values_are_short_in_messages() {
    let o = slosh(&[
        "continue",
        "slosh_vehicle",
        "--vary",
        "beta",
        "--from",
        "0",
        "--to",
        "4",
        "--step",
        "1e-300",
        "--max-points",
        "3",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("at beta=2.3000000000000003e-300"),
        "{}",
        stderr(&o)
    );
}

/// The largest real part among the eigenvalues of `trim` at `set`, and the stability.
fn largest(set: &str) -> (f64, String) {
    let (stability, eigenvalues) = spectrum("trim", set);
    let re = eigenvalues
        .iter()
        .map(|e| e.0)
        .fold(f64::NEG_INFINITY, f64::max);
    (re, stability)
}

#[test]
fn g1_g2_extreme_stiffnesses_and_tiny_dampings_keep_the_verdict() {
    // The largest real parts of the printed A by numpy and by mpmath at 400 digits (they
    // agree): the vehicle is unstable at all of them; it was "stable" at the first, and
    // "neutral" with all eigenvalues 0 at the third.
    for (set, expected) in [
        ("lambda=8.29e216,cx=3.53e18", 1.747e108),
        ("lambda=1.1e228,cx=0.00326", 6.36e113),
        ("lambda=1e16,cphi=1e-200", 6.067e7),
        ("kbar=-1e200", 9.091e99),
    ] {
        let (re, stability) = largest(set);
        assert_eq!(stability, "unstable", "{set}");
        assert!(
            (re / expected - 1.0).abs() < 1e-3,
            "{set}: {re} vs {expected}"
        );
    }
    // The branch in λ through the third is unstable, not "not isolated".
    let v = json(&[
        "continue",
        "slosh_vehicle",
        "--vary",
        "lambda",
        "--from",
        "1e16",
        "--to",
        "2e16",
        "--set",
        "cphi=1e-200",
        "--format",
        "json",
    ]);
    let points = v["points"].as_array().unwrap();
    assert!(points.iter().all(|p| p["stability"] == "unstable"));
}

#[test]
fn g5_a_start_a_hair_off_the_branch_point_traces_and_one_further_is_refused() {
    let dir = scratch("fourth-edited");
    let file = dir.join("branch.json");
    let mut v = branch_to(&file);
    // Special points carry their resolution, like every point.
    assert!(
        v["special_points"]
            .as_array()
            .unwrap()
            .iter()
            .all(|s| s["resolution"].is_number())
    );
    let mut run = |theta: f64| {
        let bp = v["special_points"]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .find(|s| s["kind"] == "BP")
            .unwrap();
        bp["state"]["theta"] = serde_json::json!(theta);
        std::fs::write(&file, v.to_string()).unwrap();
        boundary_from_special(&file)
    };
    assert!(run(1e-12).status.success());
    let o = run(1e-6);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("the start is not a branch point"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(unix)]
#[test]
fn g7_the_order_of_studies_is_checked_whatever_the_path_says() {
    let dir = scratch("fourth-order");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::os::unix::fs::symlink(&out, out.join("link")).unwrap();
    std::fs::write(out.join("br.json"), "{}").unwrap();
    let job = dir.join("job.toml");
    for read in ["link/br.json", "../out/br.json", &arg(&out.join("br.json"))] {
        std::fs::write(
            &job,
            format!(
                "model = \"slosh_vehicle\"\n\
                 [[study]]\nname = \"edge\"\ncommand = \"boundary\"\nvary = \"eps,beta\"\n\
                 range = [\"beta=0.05:4\"]\nfrom_special = \"{read}\"\nout = \"bd.csv\"\n\
                 [[study]]\nname = \"branch\"\ncommand = \"continue\"\nvary = \"eps\"\n\
                 from = 0.05\nto = 0.6\nformat = \"json\"\nout = \"br.json\"\n"
            ),
        )
        .unwrap();
        let o = slosh(&["run", &arg(&job), "--out", &arg(&out)]);
        assert_eq!(o.status.code(), Some(2), "{read}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("which the later study `branch`"),
            "{read}: {}",
            stderr(&o)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn g8_g9_messages_are_short_and_a_partial_simulation_counts_its_evaluations() {
    let o = slosh(&[
        "continue",
        "slosh_vehicle",
        "--vary",
        "beta",
        "--from",
        "1e-300",
        "--to",
        "2e-300",
        "--set",
        "cz=0",
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("from 1e-300 to 2e-300"),
        "{}",
        stderr(&o)
    );
    let o = slosh(&[
        "simulate",
        "slosh_vehicle",
        "--init",
        "theta=1e-3",
        "--t-end",
        "1",
        "--stop-when",
        "theta=1e-300",
    ]);
    let text = format!("{}{}", common::stdout(&o), stderr(&o));
    assert!(text.contains("reached 1e-300"), "{text}");
    let o = slosh(&[
        "simulate",
        "slosh_vehicle",
        "--init",
        "theta=1e-3",
        "--t-end",
        "10",
        "--max-steps",
        "50",
        "--every",
        "0.5",
        "--format",
        "json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_str(&common::stdout(&o)).unwrap();
    assert!(
        v["evaluations"].as_u64().unwrap() > 0,
        "{}",
        v["evaluations"]
    );
}

#[test]
fn g4_a_stiff_spring_with_a_large_damping_counts_its_unstable_eigenvalues() {
    // numpy and mpmath on the printed A: one eigenvalue right of the axis, 8.0056e8; it was
    // three (286, 1116 and 3.4e9), the matrix unbalanced but not graded.
    let v = json(&[
        "linearize",
        "slosh_vehicle_2modes",
        "--set",
        "lambda=1.79e18,cz=2.06e11",
        "--format",
        "json",
    ]);
    assert_eq!(v["unstable"], 1, "{}", v["eigenvalues"]);
    let largest = v["eigenvalues"][0][0].as_f64().unwrap();
    assert!((largest / 8.0056e8 - 1.0).abs() < 1e-4, "{largest}");
}

#[test]
fn f2_a_huge_damping_on_the_diagonal_leaves_the_point_neutral_with_its_band() {
    // Open: no QR solver here resolves the slow eigenvalues beside such a damping (LAPACK
    // does not either); the point is neutral, with a band wide enough to cover their error,
    // never a verdict on them.
    // The band must cover the slow eigenvalues it cannot resolve: in the limit of each
    // damping they tend to those of the system with that motion frozen, |λ| ≈ 1.08 for z
    // (`t1_t2_...`), 2.1 for φ (pitch with the pendulum locked: ω² = 4.06/0.922) and 5.3
    // for θ (the pendulum on a vehicle that does not pitch: ω² = λ/(1 − ε) = 28).
    for set in ["ctheta=1e20", "cphi=1e20", "cz=1e33", "cz=1e40"] {
        let v = json(&["trim", "slosh_vehicle", "--set", set, "--format", "json"]);
        assert_eq!(v["stability"], "neutral", "{set}: {v}");
        assert!(v["resolution"].as_f64().unwrap() > 6.0, "{set}: {v}");
    }
}
