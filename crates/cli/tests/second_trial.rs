//! What a second outside trial found in the fixes of the first (`docs/reliability.md`, "The
//! second trial", T1–T23), each as the trial's command with what it must do now.

use std::path::Path;
use std::process::Command;

use crate::common;

use common::{
    arg, branch_to, fails, interrupt_a_sweep, json, scratch, slosh, stderr, stdout, temporaries,
};

/// The largest real part among the eigenvalues of `trim` at `set`, and the stability.
fn trim(set: &str) -> (f64, String) {
    let v = json(&["trim", "slosh_vehicle", "--set", set, "--format", "json"]);
    let largest = v["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e[0].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    (largest, v["stability"].as_str().unwrap().to_string())
}

#[test]
fn t1_t2_a_large_transverse_damping_leaves_the_slow_eigenvalues_right() {
    // With the transverse damping cz large, z_dot dies out at once and the unstable
    // eigenvalue tends to a limit as λ(cz) = λ∞ + c/cz + O(1/cz²). The two moderate dampings,
    // where the matrix is well scaled, give λ∞ and c; every larger one must lie on that line
    // (the graded matrices of cz ≥ 1e8 lost the eigenvalue: 1e-3 instead of 1.08, or
    // "stable").
    let (at4, _) = trim("eps=0.3,cz=1e4");
    let (at5, _) = trim("eps=0.3,cz=1e5");
    let c = (at4 - at5) / (1e-4 - 1e-5);
    let limit = at5 - c * 1e-5;
    assert!((limit - 1.0849546848936).abs() < 1e-9, "λ∞ = {limit}");
    for cz in [1e6, 1e8, 1e9, 1e10, 1e14, 1e20] {
        let (lambda, stability) = trim(&format!("eps=0.3,cz={cz:e}"));
        assert_eq!(stability, "unstable", "cz = {cz:e}");
        let expected = limit + c / cz;
        assert!(
            (lambda - expected).abs() < 1e-9,
            "cz = {cz:e}: λ = {lambda}, expected {expected}"
        );
    }
    // Past what a double resolves, the slow eigenvalues are neutral with the resolution said.
    let o = slosh(&["trim", "slosh_vehicle", "--set", "eps=0.3,cz=1e40"]);
    let text = stdout(&o);
    assert!(
        text.contains("neutral") && text.contains("to within"),
        "{text}{}",
        stderr(&o)
    );
}

#[cfg(unix)]
#[test]
fn t8_out_through_a_link_a_read_only_file_and_a_pipe() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("second-out");
    let expected = stdout(&slosh(&["linearize", "slosh_vehicle"]));
    let linearize = |out: &Path| slosh(&["linearize", "slosh_vehicle", "--out", &arg(out)]);
    // A link is followed: the target is written, the link and the target's mode stay.
    let target = dir.join("target.txt");
    std::fs::write(&target, "old\n").unwrap();
    std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o640)).unwrap();
    let link = dir.join("link.txt");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    assert!(linearize(&link).status.success());
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_to_string(&target).unwrap(), expected);
    let mode = std::fs::metadata(&target).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o640);
    // A read-only file is refused before the run (root could write it; the user said no).
    let locked = dir.join("locked.txt");
    std::fs::write(&locked, "keep\n").unwrap();
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o444)).unwrap();
    let o = linearize(&locked);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("is read-only"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&locked).unwrap(), "keep\n");
    // A named pipe is written into, not replaced by a file.
    let fifo = dir.join("pipe");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    assert!(linearize(&fifo).status.success());
    assert_eq!(reader.join().unwrap(), expected);
    assert!(
        !std::fs::metadata(&fifo).unwrap().is_file(),
        "the pipe is still a pipe"
    );
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(unix)]
#[test]
fn t9_a_job_output_may_not_escape_through_a_link() {
    let dir = scratch("second-escape");
    let (out, elsewhere) = (dir.join("out"), dir.join("elsewhere"));
    std::fs::create_dir_all(&out).unwrap();
    std::fs::create_dir_all(&elsewhere).unwrap();
    std::os::unix::fs::symlink(&elsewhere, out.join("sub")).unwrap();
    let job = dir.join("job.toml");
    std::fs::write(
        &job,
        "model = \"slosh_vehicle\"\n[[study]]\ncommand = \"trim\"\nout = \"sub/a.csv\"\n",
    )
    .unwrap();
    let o = slosh(&["run", &arg(&job), "--out", &arg(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("leads out of the --out folder through a link"),
        "{}",
        stderr(&o)
    );
    assert!(!elsewhere.join("a.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t10_a_switch_with_no_branch_point_in_the_range_is_partial() {
    let o = fails(
        &[
            "continue",
            "slosh_vehicle",
            "--vary",
            "eps",
            "--from",
            "0.05",
            "--to",
            "0.2",
            "--switch",
        ],
        1,
        "no branch point (BP) to switch at",
    );
    let text = stdout(&o);
    assert!(text.lines().any(|l| l.starts_with("1 ")), "{text}");
    assert!(
        text.contains("# partial: --switch: branch 1 has no branch point (BP) to switch at"),
        "{text}"
    );
}

#[test]
fn t11_an_edited_start_is_not_taken_for_the_branch_point() {
    let dir = scratch("second-edited");
    let file = dir.join("branch.json");
    let mut v = branch_to(&file);
    let bp = v["special_points"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|s| s["kind"] == "BP")
        .expect("a BP");
    bp["params"]["eps"] = serde_json::json!(0.3);
    std::fs::write(&file, v.to_string()).unwrap();
    fails(
        &[
            "boundary",
            "slosh_vehicle",
            "--vary",
            "eps,beta",
            "--range",
            "beta=0.05:4",
            "--from-special",
            &arg(&file),
        ],
        2,
        "is not a BP at eps = 0.3",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t12_a_job_chains_a_branch_point_into_its_boundary() {
    let dir = scratch("second-chain");
    let job = dir.join("job.toml");
    std::fs::write(
        &job,
        "model = \"slosh_vehicle\"\n\
         [[study]]\nname = \"branch\"\ncommand = \"continue\"\nvary = \"eps\"\nfrom = 0.05\n\
         to = 0.6\nformat = \"json\"\nout = \"branch.json\"\n\
         [[study]]\nname = \"edge\"\ncommand = \"boundary\"\nvary = \"eps,beta\"\n\
         range = [\"beta=0.05:4\"]\nfrom_special = \"branch.json\"\nformat = \"json\"\nout = \"edge.json\"\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = slosh(&["run", &arg(&job), "--out", &arg(&out), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("edge.json")).unwrap()).unwrap();
    let points = v["curves"][0]["points"].as_array().unwrap();
    assert!(points.len() > 20);
    // Every point on S = k̄ − ελβ/(1 − ε) = 0, the first at the branch point of the branch:
    // ε = k̄/(k̄ + λβ).
    for pt in points {
        let q = &pt["params"];
        let (eps, beta, kbar, lambda) = (
            q["eps"].as_f64().unwrap(),
            q["beta"].as_f64().unwrap(),
            q["kbar"].as_f64().unwrap(),
            q["lambda"].as_f64().unwrap(),
        );
        let s = kbar - eps * lambda * beta / (1.0 - eps);
        assert!(s.abs() < 1e-10 * kbar, "S = {s} at {q}");
    }
    let q = &points[0]["params"];
    let (kbar, lambda, beta) = (
        q["kbar"].as_f64().unwrap(),
        q["lambda"].as_f64().unwrap(),
        q["beta"].as_f64().unwrap(),
    );
    let eps = q["eps"].as_f64().unwrap();
    assert!((eps - kbar / (kbar + lambda * beta)).abs() < 1e-10, "{q}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t13_a_header_edited_in_every_slice_is_still_caught() {
    let dir = scratch("second-header");
    let parts: Vec<_> = (0..2).map(|i| dir.join(format!("p{i}.csv"))).collect();
    for (i, part) in parts.iter().enumerate() {
        let o = slosh(&[
            "sweep",
            "slosh_vehicle",
            "--grid",
            "eps=0:0.9:10",
            "--grid",
            "beta=0:4:10",
            "--shard",
            &format!("{i}/2"),
            "--out",
            &arg(part),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    // The same edit of the parameters' line in both slices: they agree with each other, but
    // not with their checksums.
    for part in &parts {
        let text = std::fs::read_to_string(part).unwrap();
        let line = text
            .lines()
            .find(|l| l.starts_with("# parameters:"))
            .expect("a parameters line")
            .to_string();
        let edited = line.replacen("kbar=", "kbar=9", 1);
        assert_ne!(edited, line);
        std::fs::write(part, text.replace(&line, &edited)).unwrap();
    }
    fails(
        &["sweep-merge", &arg(&parts[0]), &arg(&parts[1])],
        2,
        "was edited or cut",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t14_a_stiff_simulation_says_so_and_keeps_its_trajectory() {
    let o = fails(
        &[
            "simulate",
            "slosh_vehicle",
            "--set",
            "cz=1e8,eps=0.1",
            "--init",
            "theta=0.01,z_dot=1",
            "--t-end",
            "1",
            "--max-steps",
            "2000",
        ],
        1,
        "looks stiff",
    );
    let text = stdout(&o);
    let rows: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert!(rows.len() > 10, "{text}");
    assert!(
        !text.contains("NaN") && !text.contains("inf"),
        "the kept trajectory is finite"
    );
    assert!(text.contains("# partial"), "{text}");
}

#[test]
fn t15_tolerances_outside_their_ranges_are_refused() {
    for (option, value, message) in [
        ("--rtol", "10", "outside [1e-14, 0.1]"),
        ("--rtol", "1e-20", "outside [1e-14, 0.1]"),
        ("--atol", "0", "outside (0, 1]"),
    ] {
        fails(
            &["simulate", "slosh_vehicle", "--t-end", "1", option, value],
            2,
            message,
        );
    }
}

#[test]
fn t17_a_force_on_an_undamped_translation_names_the_singular_direction() {
    let o = fails(
        &["trim", "slosh_vehicle", "--set", "Fz=1,cz=0"],
        1,
        "singular Jacobian at an iterate that is not one",
    );
    assert!(stderr(&o).contains("`z_dot`"), "{}", stderr(&o));
}

#[test]
fn t18_huge_inputs_are_shown_short_in_messages() {
    for args in [
        vec![
            "continue",
            "slosh_vehicle",
            "--vary",
            "eps",
            "--from",
            "1e300",
            "--to",
            "-1e300",
        ],
        vec!["trim", "slosh_vehicle", "--set", "eps=1e300"],
        vec![
            "simulate",
            "slosh_vehicle",
            "--t-end",
            "1",
            "--rtol",
            "1e300",
        ],
    ] {
        let o = slosh(&args);
        assert!(!o.status.success(), "{args:?}");
        let message = stderr(&o);
        assert!(!message.contains("panicked"), "{message}");
        let longest = message
            .split(|c: char| !c.is_ascii_digit())
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(longest < 30, "{args:?}: {message}");
    }
}

#[test]
fn t21_a_terminated_sweep_keeps_the_old_file() {
    let dir = scratch("second-term");
    let keep = dir.join("keep.csv");
    std::fs::write(&keep, "precious\n").unwrap();
    assert_eq!(interrupt_a_sweep(&keep, "TERM"), Some(130));
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "precious\n");
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t22_a_value_given_twice_is_refused() {
    fails(
        &[
            "boundary",
            "slosh_vehicle",
            "--vary",
            "eps,beta",
            "--range",
            "beta=0.05:4",
            "--family",
            "kbar=5,5",
        ],
        2,
        "5 is given twice",
    );
    fails(
        &["linearize", "slosh_vehicle", "--inputs", "Fz,Fz"],
        2,
        "`Fz` is given twice",
    );
}

#[test]
fn t23_the_branch_point_of_an_undamped_vehicle_has_no_coefficient_and_says_why() {
    let v = json(&[
        "continue",
        "slosh_vehicle",
        "--vary",
        "eps",
        "--from",
        "0.05",
        "--to",
        "0.6",
        "--set",
        "ctheta=0,cphi=0",
        "--format",
        "json",
    ]);
    let bp = v["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["kind"] == "BP")
        .expect("a BP");
    // ε* = k̄/(k̄ + λβ), damping or not.
    let q = &bp["params"];
    let [eps, kbar, lambda, beta] =
        ["eps", "kbar", "lambda", "beta"].map(|name| q[name].as_f64().unwrap());
    let critical = kbar / (kbar + lambda * beta);
    assert!(
        (eps - critical).abs() < 1e-10,
        "ε* = {eps}, expected {critical}"
    );
    assert_eq!(bp["stability"], "neutral");
    assert!(bp["coefficient"].is_null(), "{bp}");
    assert!(
        bp["note"]
            .as_str()
            .unwrap()
            .contains("the zero eigenvalue is not simple"),
        "{bp}"
    );
}

#[test]
fn t20_a_set_of_the_varied_parameter_is_refused() {
    for args in [
        vec![
            "continue",
            "slosh_vehicle",
            "--vary",
            "eps",
            "--from",
            "0.05",
            "--to",
            "0.6",
            "--set",
            "eps=0.3",
        ],
        vec![
            "sweep",
            "slosh_vehicle",
            "--grid",
            "eps=0:0.9:5",
            "--grid",
            "beta=0:4:5",
            "--set",
            "beta=2",
        ],
    ] {
        fails(&args, 2, "which would override it; leave it out of --set");
    }
}
