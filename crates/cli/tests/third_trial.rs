//! What a third outside trial found (`docs/reliability.md`, "The third trial"), each as the
//! trial's command with what it must do now.

mod common;

use common::{arg, fails, json, scratch, slosh, stderr};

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
