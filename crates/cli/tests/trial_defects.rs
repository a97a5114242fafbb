//! The defects an adversarial trial found in `slosh` (`../shared/trials/reliability-2.md`,
//! D2–D33; the generator's D1 and D14–D17 are in `crates/lagrange-derive/tests/`), each as
//! the trial's command, run on the binary, with what it must do now. Each failed before.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;

use common::{
    arg, fails, interrupt_a_sweep, scratch, slosh, stderr, stdout, succeeds, temporaries,
};

/// Text printed as JSON.
fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).expect("valid JSON")
}

#[test]
fn d2_a_point_limit_is_an_error_with_the_points_kept() {
    let o = fails(
        &[
            "continue",
            "slosh_vehicle",
            "--vary",
            "eps",
            "--from",
            "0.05",
            "--to",
            "0.6",
            "--max-points",
            "5",
        ],
        1,
        "point limit (5 points)",
    );
    let text = stdout(&o);
    assert_eq!(
        text.lines().filter(|l| l.starts_with("1 ")).count(),
        5,
        "{text}"
    );
    assert!(
        text.contains("# partial: branch 1 stopped at the point limit"),
        "{text}"
    );
    // The default steps scale with the range: a mass in kg moves 490 kg within the limit.
    let v = json(&succeeds(&[
        "continue",
        "slosh_vehicle.dimensional",
        "--vary",
        "m",
        "--from",
        "10",
        "--to",
        "500",
        "--format",
        "json",
    ]));
    assert_eq!(v["complete"], true);
    assert_eq!(v["termination"][0]["kind"], "bound");
    let last = v["points"].as_array().unwrap().last().unwrap();
    assert_eq!(last["params"]["m"], 500.0);
}

#[test]
fn d3_a_boundary_at_its_point_limit_says_so() {
    let o = fails(
        &[
            "boundary",
            "slosh_vehicle",
            "--vary",
            "eps,beta",
            "--range",
            "beta=0.05:4",
            "--max-step",
            "1e-3",
            "--max-points",
            "50",
            "--format",
            "csv",
        ],
        1,
        "stopped at the point limit (50 points)",
    );
    let text = stdout(&o);
    assert!(text.lines().count() > 50, "{text}");
    assert!(text.contains("# partial:"), "{text}");
}

#[test]
fn d4_a_boundary_stays_in_its_box() {
    let o = slosh(&[
        "boundary",
        "slosh_vehicle",
        "--vary",
        "eps,beta",
        "--range",
        "beta=0.05:0.06",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("outside its box"), "{}", stderr(&o));
    let v = json(&stdout(&o));
    let points = v["curves"][0]["points"].as_array().unwrap();
    assert!(points.len() >= 2);
    for p in points {
        let (eps, beta) = (
            p["params"]["eps"].as_f64().unwrap(),
            p["params"]["beta"].as_f64().unwrap(),
        );
        assert!((0.05..=0.06).contains(&beta), "{p}");
        // On S = 0 (eq. 20) at the baseline k̄ = 10, λ = 19.6.
        let s = 10.0 - eps * 19.6 * beta / (1.0 - eps);
        assert!(s.abs() < 1e-8, "S = {s} at {p}");
    }
}

#[test]
fn d5_a_family_over_a_varied_parameter_is_refused() {
    fails(
        &[
            "boundary",
            "slosh_vehicle",
            "--vary",
            "eps,beta",
            "--range",
            "beta=0.05:4",
            "--family",
            "eps=0.1,0.2",
        ],
        2,
        "`eps` is varied by the run itself",
    );
}

#[test]
fn d6_a_parameter_twice_in_the_grid_is_refused() {
    fails(
        &[
            "sweep",
            "slosh_vehicle",
            "--grid",
            "eps=0:0.9:3",
            "--grid",
            "eps=0.5:0.5:1",
        ],
        2,
        "`eps` is given twice",
    );
}

#[test]
fn d7_grid_values_do_not_overflow() {
    let text = succeeds(&["sweep", "slosh_vehicle", "--grid", "kbar=-1e308:1e308:3"]);
    let values: Vec<f64> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("index"))
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(values, [-1e308, 0.0, 1e308]);
}

/// A sweep slice of the paper's model, written to `path`.
fn slice(path: &Path, extra: &[&str]) {
    let mut args = vec![
        "sweep",
        "slosh_vehicle",
        "--grid",
        "eps=0:0.9:20",
        "--grid",
        "beta=0:4:20",
    ];
    args.extend(extra);
    let out = arg(path);
    args.extend(["--out", &out]);
    succeeds(&args);
}

#[test]
fn d9_sweep_merge_joins_only_the_slices_of_one_sweep() {
    let dir = scratch("merge");
    let parts: Vec<PathBuf> = (0..3).map(|i| dir.join(format!("p{i}.csv"))).collect();
    for (i, part) in parts.iter().enumerate() {
        slice(part, &["--shard", &format!("{i}/3")]);
    }
    let merge = |middle: &Path| {
        slosh(&[
            "sweep-merge",
            &arg(&parts[0]),
            &arg(middle),
            &arg(&parts[2]),
        ])
    };
    assert!(merge(&parts[1]).status.success());
    let other = dir.join("other.csv");
    for (extra, what) in [
        (
            vec![
                "--grid",
                "eps=0:0.5:20",
                "--grid",
                "beta=0:4:20",
                "--shard",
                "1/3",
            ],
            "grid",
        ),
        (vec!["--set", "kbar=30", "--shard", "1/3"], "parameters"),
        (vec!["--guess", "theta=1", "--shard", "1/3"], "guess"),
    ] {
        if extra[0] == "--grid" {
            let out = arg(&other);
            let mut args = vec!["sweep", "slosh_vehicle"];
            args.extend(&extra);
            args.extend(["--out", &out]);
            succeeds(&args);
        } else {
            slice(&other, &extra);
        }
        let o = merge(&other);
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains(what), "{}", stderr(&o));
    }
    // Another model with the same parameter names.
    let shard = |model: &str, i: &str, path: &Path| {
        succeeds(&[
            "sweep",
            model,
            "--grid",
            "kbar=5:15:4",
            "--grid",
            "lambda=10:20:4",
            "--shard",
            i,
            "--out",
            &arg(path),
        ]);
    };
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    shard("slosh_vehicle", "0/2", &a);
    shard("slosh_vehicle_2modes", "1/2", &b);
    let o = slosh(&["sweep-merge", &arg(&a), &arg(&b)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("model"), "{}", stderr(&o));
    // Edited, garbage and cut slices.
    let text = std::fs::read_to_string(&parts[1]).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    let data = rows.iter().position(|l| l.starts_with("index")).unwrap() + 1;
    let edit = |f: &dyn Fn(&mut Vec<String>)| {
        let mut lines: Vec<String> = rows.iter().map(|s| s.to_string()).collect();
        f(&mut lines);
        std::fs::write(&other, lines.join("\n") + "\n").unwrap();
        merge(&other)
    };
    for (change, message) in [
        (
            Box::new(|l: &mut Vec<String>| {
                // More unstable eigenvalues than the model has states.
                let mut cells: Vec<String> = l[data + 3].split(',').map(String::from).collect();
                let n = cells.len();
                cells[n - 2] = "9".into();
                l[data + 3] = cells.join(",");
            }) as Box<dyn Fn(&mut Vec<String>)>,
            "contradict",
        ),
        (
            Box::new(|l: &mut Vec<String>| {
                // A plausible value: the same sign, half again as large.
                let last = l[data + 4].rfind(',').unwrap();
                let value: f64 = l[data + 4][last + 1..].parse().unwrap();
                l[data + 4].replace_range(last + 1.., &format!("{:e}", 1.5 * value));
            }),
            "was edited or cut",
        ),
        (
            Box::new(|l: &mut Vec<String>| {
                let cells: Vec<String> = l[data + 5].split(',').map(String::from).collect();
                l[data + 5] = l[data + 5].replacen(&cells[1], "7e0", 1);
            }),
            "is not the grid's value",
        ),
        (
            Box::new(|l: &mut Vec<String>| l[data + 6] = "142,garbage".into()),
            "cells, not",
        ),
        (
            Box::new(|l: &mut Vec<String>| l.truncate(data + 10)),
            "cut short",
        ),
    ] {
        let o = edit(&*change);
        assert_eq!(o.status.code(), Some(2), "{message}: {}", stderr(&o));
        assert!(stderr(&o).contains(message), "{message}: {}", stderr(&o));
    }
    // A trailing blank line is not a defect of the slice.
    std::fs::write(&other, format!("{text}\n")).unwrap();
    assert!(merge(&other).status.success());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn d10_out_is_atomic() {
    let dir = scratch("atomic");
    let keep = dir.join("keep.csv");
    std::fs::write(&keep, "precious\n").unwrap();
    // A sweep far too long to finish, interrupted once it is writing its output.
    assert_eq!(interrupt_a_sweep(&keep, "INT"), Some(130));
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "precious\n");
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    // A run that fails (no partial result) leaves the old file too.
    fails(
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
            "--out",
            &arg(&keep),
        ],
        1,
        "not isolated",
    );
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "precious\n");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn d11_a_failing_study_keeps_what_earlier_studies_printed() {
    let dir = scratch("printed");
    let job = dir.join("k2.toml");
    std::fs::write(
        &job,
        "model = \"slosh_vehicle\"\n\
         [[study]]\nname = \"printed\"\ncommand = \"trim\"\n\
         [[study]]\nname = \"withfile\"\ncommand = \"trim\"\nout = \"trim.txt\"\n\
         [[study]]\nname = \"fails\"\ncommand = \"continue\"\nvary = \"eps\"\nfrom = 0.05\nto = 0.6\n\
         set = { cz = 0, cx = 0, ctheta = 0, cphi = 0 }\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = fails(
        &["run", &arg(&job), "--out", &arg(&out)],
        1,
        "study `fails`",
    );
    assert!(stdout(&o).starts_with("# printed\n"), "{}", stdout(&o));
    assert!(stdout(&o).contains("det K"), "{}", stdout(&o));
    assert!(out.join("trim.txt").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn d12_step_options_are_checked_not_a_panic() {
    let continuation = [
        "continue",
        "slosh_vehicle",
        "--vary",
        "eps",
        "--from",
        "0.05",
        "--to",
        "0.6",
    ];
    for bad in [
        ["--max-step", "0"],
        ["--max-step", "-1"],
        ["--max-step", "nan"],
    ] {
        let mut args = continuation.to_vec();
        args.extend(bad);
        fails(&args, 2, "a step is a length");
    }
    let mut args = continuation.to_vec();
    args.extend(["--max-step", "1e-9"]);
    fails(&args, 1, "point limit");
    let boundary = [
        "boundary",
        "slosh_vehicle",
        "--vary",
        "eps,beta",
        "--range",
        "beta=0.05:4",
    ];
    for bad in [
        ["--max-step", "0"],
        ["--max-step", "-1"],
        ["--max-step", "nan"],
    ] {
        let mut args = boundary.to_vec();
        args.extend(bad);
        fails(&args, 2, "a step is a length");
    }
    // A very narrow box gets steps to its size.
    let o = slosh(&[
        "boundary",
        "slosh_vehicle",
        "--vary",
        "eps,beta",
        "--range",
        "eps=0.3:0.3000001",
        "--range",
        "beta=0.05:4",
    ]);
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    assert!(
        o.status.code() == Some(0) || o.status.code() == Some(1),
        "{}",
        stderr(&o)
    );
}

#[test]
fn d13_a_nan_step_is_refused_at_once() {
    fails(
        &[
            "continue",
            "slosh_vehicle",
            "--vary",
            "eps",
            "--from",
            "0.05",
            "--to",
            "0.6",
            "--step",
            "nan",
        ],
        2,
        "--step NaN",
    );
}

#[test]
fn d18_a_simulation_larger_than_memory_is_refused_before_it_runs() {
    fails(
        &[
            "simulate",
            "slosh_vehicle",
            "--init",
            "theta=1e-3",
            "--t-end",
            "100",
            "--every",
            "1e-9",
        ],
        2,
        "of memory",
    );
}

#[test]
fn d19_a_continuation_larger_than_memory_is_refused_before_it_runs() {
    fails(
        &[
            "continue",
            "slosh_vehicle",
            "--vary",
            "eps",
            "--from",
            "0.05",
            "--to",
            "0.6",
            "--max-points",
            "1000000000000",
        ],
        2,
        "lower --max-points",
    );
}

#[test]
fn d21_outputs_are_checked_before_computing_and_written_all_or_none() {
    let dir = scratch("early");
    let sweep = [
        "sweep",
        "slosh_vehicle",
        "--grid",
        "eps=0:0.9:50",
        "--grid",
        "beta=0:4:50",
    ];
    let mut args = sweep.to_vec();
    let pdf = arg(&dir.join("m.pdf"));
    args.extend(["--plot", &pdf]);
    fails(&args, 2, "must end in .svg or .png");
    let mut args = sweep.to_vec();
    let (svg, missing) = (arg(&dir.join("ok.svg")), arg(&dir.join("nodir/x.csv")));
    args.extend(["--plot", &svg, "--out", &missing]);
    fails(&args, 2, "does not exist");
    assert!(!dir.join("ok.svg").exists());
    // The same mistake in --plot is the same error, with the same exit code.
    fails(
        &[
            "tf",
            "slosh_vehicle",
            "--input",
            "Mbar",
            "--output",
            "theta",
            "--plot",
            &arg(&dir.join("missing/pz.png")),
        ],
        2,
        "does not exist",
    );
    assert!(temporaries(&dir).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn d22_job_mistakes_are_found_before_the_first_study_runs() {
    let dir = scratch("late");
    let head = "model = \"slosh_vehicle\"\n[[study]]\nname = \"first\"\ncommand = \"sweep\"\n\
                grid = [\"eps=0:0.9:200\", \"beta=0:4:200\"]\nout = \"first.csv\"\n\
                [[study]]\nname = \"second\"\ncommand = \"continue\"\nvary = \"eps\"\nfrom = 0.05\n\
                to = 0.6\n";
    for (line, message) in [
        (
            "set = { rho = 0 }",
            "job.toml:13:1: study `second`: parameter `rho` = 0",
        ),
        (
            "plot = \"fig.pdf\"",
            "job.toml:13:1: study `second`: --plot",
        ),
        (
            "model = \"slosh_vehicl\"",
            "job.toml:13:1: study `second`: unknown model",
        ),
        (
            "switch = \"yes\"",
            "job.toml:13:1: study `second` (continue): `switch` is a switch",
        ),
    ] {
        let job = dir.join("job.toml");
        std::fs::write(&job, format!("{head}{line}\n")).unwrap();
        let out = dir.join("out");
        fails(&["run", &arg(&job), "--out", &arg(&out)], 2, message);
        assert!(
            !out.join("first.csv").exists(),
            "{line}: the first study ran"
        );
    }
    let job = dir.join("job.toml");
    std::fs::write(&job, head.replace("vary = \"eps\"", "vary = \"epss\"")).unwrap();
    fails(
        &["run", &arg(&job), "--out", &arg(&dir.join("out"))],
        2,
        "job.toml:10:1: study `second`: model `slosh_vehicle` has no parameter `epss`",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn d23_a_full_standard_output_is_an_error() {
    let full = std::fs::File::create("/dev/full").expect("/dev/full");
    let o = Command::new(env!("CARGO_BIN_EXE_slosh"))
        .args(["sweep", "slosh_vehicle", "--grid", "eps=0:0.9:100"])
        .stdout(full)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("cannot write to standard output"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn d24_a_leading_coefficient_that_breaks_the_numbers_is_refused() {
    let tf = |leading: &str| {
        slosh(&[
            "tf",
            "slosh_vehicle",
            "--input",
            "Mbar",
            "--output",
            "theta",
            "--leading",
            leading,
            "--format",
            "json",
        ])
    };
    for extreme in ["1e308", "1e-320"] {
        let o = tf(extreme);
        assert_eq!(o.status.code(), Some(2), "{extreme}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("give a magnitude between"),
            "{}",
            stderr(&o)
        );
    }
    // Within the range, the poles do not depend on the scale.
    let poles = |leading: &str| json(&stdout(&tf(leading)))["poles"].clone();
    assert_eq!(poles("1e-200"), poles("1"));
}

#[test]
fn d25_a_negative_step_is_refused() {
    fails(
        &[
            "continue",
            "slosh_vehicle",
            "--vary",
            "eps",
            "--from",
            "0.05",
            "--to",
            "0.6",
            "--step=-0.01",
        ],
        2,
        "the direction is set by the run",
    );
}

#[test]
fn d26_negative_numbers_are_values() {
    let v = json(&succeeds(&[
        "continue",
        "slosh_vehicle",
        "--vary",
        "beta",
        "--from",
        "-1",
        "--to",
        "2",
        "--format",
        "json",
    ]));
    let first = &v["points"][0]["params"]["beta"];
    assert_eq!(first, -1.0);
    // The paper's branch point in β, β* = k̄(1 − ε)/(ελ).
    let bp = v["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["kind"] == "BP")
        .unwrap();
    let beta = bp["params"]["beta"].as_f64().unwrap();
    assert!((beta - 10.0 * 0.7 / (0.3 * 19.6)).abs() < 1e-10, "{beta}");
    succeeds(&[
        "boundary",
        "slosh_vehicle",
        "--vary",
        "eps,beta",
        "--range",
        "beta=-1:2",
    ]);
    fails(
        &[
            "continue",
            "slosh_vehicle",
            "--vary",
            "beta",
            "--from",
            "-inf",
            "--to",
            "2",
        ],
        2,
        "must lie in",
    );
}

#[test]
fn d27_a_failed_simulation_keeps_its_trajectory_and_says_why() {
    // Stiff: a slosh damping of 3e4 makes a fast, strongly damped mode. A step limit below the
    // default (1e6 steps, 30 s in the tests' build) gives the same diagnosis sooner.
    let o = fails(
        &[
            "simulate",
            "slosh_vehicle",
            "--set",
            "cphi=3e4",
            "--init",
            "theta=1e-3",
            "--t-end",
            "100",
            "--every",
            "1",
            "--max-steps",
            "20000",
        ],
        1,
        "the problem looks stiff",
    );
    assert!(stdout(&o).contains("# partial:"), "{}", stdout(&o));
    assert!(
        stdout(&o).contains("0.001"),
        "the start is kept: {}",
        stdout(&o)
    );
    // The step limit is an option, and the steps taken are kept.
    let o = fails(
        &[
            "simulate",
            "slosh_vehicle",
            "--init",
            "theta=1e-3",
            "--t-end",
            "100",
            "--max-steps",
            "50",
            "--format",
            "csv",
        ],
        1,
        "the step limit (--max-steps) was reached",
    );
    let rows = stdout(&o).lines().filter(|l| !l.starts_with('#')).count();
    assert!(rows > 40, "{}", stdout(&o));
    // Extreme parameters: the reason in the problem's terms, not the solver's internals alone.
    fails(
        &[
            "simulate",
            "slosh_vehicle",
            "--set",
            "kbar=1e300",
            "--init",
            "theta=1e-3",
            "--t-end",
            "1",
            "--max-steps",
            "20000",
        ],
        1,
        "the fastest mode oscillates",
    );
}

#[test]
fn d28_reproduce_changes_nothing_when_it_fails() {
    let dir = scratch("reproduce");
    std::fs::write(dir.join("report.md"), "STALE").unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    // A folder where the job writes a file: the run cannot complete.
    std::fs::create_dir(dir.join("fig5.csv")).unwrap();
    let o = slosh(&["reproduce", "--out", &arg(&dir)]);
    assert!(!o.status.success());
    assert_eq!(
        std::fs::read_to_string(dir.join("report.md")).unwrap(),
        "STALE"
    );
    assert!(
        !dir.join("fig3.csv").exists(),
        "a figure was written by a failed run"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(temporaries(&dir).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn d29_job_outputs_stay_inside_the_out_folder() {
    let dir = scratch("confined");
    let run = |body: &str, job: &Path| {
        std::fs::write(job, format!("model = \"slosh_vehicle\"\n{body}")).unwrap();
        slosh(&["run", &arg(job), "--out", &arg(&dir.join("out"))])
    };
    let job = dir.join("job.toml");
    for (body, message) in [
        (
            "[[study]]\ncommand = \"trim\"\nout = \"/tmp/ABSOLUTE_ESCAPE.txt\"\n",
            "absolute path",
        ),
        (
            "[[study]]\ncommand = \"trim\"\nout = \"../DOTDOT_ESCAPE.txt\"\n",
            "leaves the --out folder",
        ),
        (
            "[[study]]\ncommand = \"trim\"\nout = \"same.txt\"\n[[study]]\ncommand = \"trim\"\nout = \"same.txt\"\n",
            "writes too",
        ),
    ] {
        let o = run(body, &job);
        assert_eq!(o.status.code(), Some(2), "{body}");
        assert!(stderr(&o).contains(message), "{}", stderr(&o));
    }
    assert!(!dir.join("DOTDOT_ESCAPE.txt").exists());
    // A job that would write over itself.
    let own = dir.join("out").join("self.toml");
    std::fs::create_dir_all(dir.join("out")).unwrap();
    let o = run("[[study]]\ncommand = \"trim\"\nout = \"self.toml\"\n", &own);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("over the job file itself"),
        "{}",
        stderr(&o)
    );
    assert!(std::fs::read_to_string(&own).unwrap().contains("[[study]]"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn d30_a_branch_that_stops_short_of_its_bound_says_so() {
    let o = slosh(&[
        "continue",
        "slosh_vehicle",
        "--vary",
        "eps",
        "--from",
        "0.05",
        "--to",
        "0.9999999",
        "--switch",
        "--format",
        "json",
    ]);
    let v = json(&stdout(&o));
    let termination = &v["termination"][1];
    let last = v["points"]
        .as_array()
        .unwrap()
        .iter()
        .rfind(|p| p["branch"] == 2)
        .unwrap();
    let eps = last["params"]["eps"].as_f64().unwrap();
    if termination["kind"] == "bound" {
        assert_eq!(eps, 0.9999999, "{last}");
        assert!(o.status.success());
    } else {
        // Short of the bound: an error, with the points kept and marked.
        assert_eq!(o.status.code(), Some(1));
        assert_eq!(v["complete"], false);
        assert!(eps < 0.9999999);
        assert!(stderr(&o).contains("branch 2 stopped"), "{}", stderr(&o));
    }
}

#[test]
fn d31_concurrent_writers_leave_one_whole_file() {
    let dir = scratch("concurrent");
    let target = arg(&dir.join("same.csv"));
    let sweep = |kbar: &str, out: &str| {
        Command::new(env!("CARGO_BIN_EXE_slosh"))
            .args([
                "sweep",
                "slosh_vehicle",
                "--grid",
                "eps=0:0.9:300",
                "--grid",
                "beta=0:4:300",
                "--set",
                kbar,
                "--out",
                out,
            ])
            .spawn()
            .unwrap()
    };
    let (mut a, mut b) = (sweep("kbar=10", &target), sweep("kbar=15", &target));
    assert!(a.wait().unwrap().success() && b.wait().unwrap().success());
    let written = std::fs::read_to_string(&target).unwrap();
    let alone: Vec<String> = ["kbar=10", "kbar=15"]
        .iter()
        .enumerate()
        .map(|(k, kbar)| {
            let out = arg(&dir.join(format!("alone{k}.csv")));
            assert!(sweep(kbar, &out).wait().unwrap().success());
            std::fs::read_to_string(&out).unwrap()
        })
        .collect();
    assert!(alone.contains(&written), "a mixture of the two outputs");
    assert!(temporaries(&dir).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn d32_no_repeated_rows_and_a_bound_reached_at_the_start_stops_there() {
    let text = succeeds(&[
        "simulate",
        "slosh_vehicle",
        "--init",
        "theta=1e-3",
        "--format",
        "csv",
    ]);
    let times: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(times[0], "0");
    assert_ne!(times[1], "0", "t = 0 twice");
    let text = succeeds(&[
        "boundary",
        "slosh_vehicle",
        "--vary",
        "beta,eps",
        "--range",
        "beta=0:4",
        "--range",
        "eps=0.1:0.3",
        "--format",
        "csv",
    ]);
    let rows: Vec<&str> = text.lines().collect();
    for pair in rows.windows(2) {
        assert_ne!(pair[0], pair[1], "a repeated row");
    }
    let v = json(&succeeds(&[
        "simulate",
        "slosh_vehicle",
        "--init",
        "theta=2",
        "--stop-when",
        "theta=1",
        "--format",
        "json",
    ]));
    assert_eq!(v["times"], serde_json::json!([0.0]));
    assert!(v["stopped"].as_str().unwrap().contains("at t = 0"));
}

#[test]
fn d33_job_keys_get_clear_messages() {
    let dir = scratch("keys");
    let job = dir.join("job.toml");
    for (key, message) in [
        ("version = true", "`version` is not an option of a study"),
        ("\"--set\" = 1", "`--set` is not an option name"),
        ("help = true", "`help` is not an option of a study"),
        ("quiet = true", "`quiet` is an option of slosh itself"),
    ] {
        std::fs::write(
            &job,
            format!("model = \"slosh_vehicle\"\n[[study]]\ncommand = \"trim\"\n{key}\n"),
        )
        .unwrap();
        let o = fails(&["run", &arg(&job)], 2, message);
        assert!(stderr(&o).contains("job.toml:4:1"), "{}", stderr(&o));
    }
    std::fs::write(
        &job,
        "model = \"slosh_vehicle\"\n[[study]]\ncommand = \"contineu\"\n",
    )
    .unwrap();
    fails(&["run", &arg(&job)], 2, "did you mean `continue`?");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A largest step below the rounding of the parameter's values converged to the starting
/// point again and again: `continue` wrote two copies of it and said the branch was complete,
/// at a bound it never reached. Now the run stops there and says why.
#[test]
fn a_step_below_rounding_stops_the_run_and_says_so() {
    let dir = scratch("tiny-step");
    let out = dir.join("branch.json");
    let args = [
        "continue",
        "slosh_vehicle",
        "--vary",
        "eps",
        "--from",
        "0.05",
        "--to",
        "0.6",
        "--max-step",
        "1e-20",
        "--format",
        "json",
        "--out",
        &arg(&out),
    ];
    fails(&args, 1, "does not move the point at all");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["complete"], false);
    assert_eq!(v["termination"][0]["kind"], "failed");
    assert!(
        v["termination"][0]["suggestion"]
            .as_str()
            .unwrap()
            .contains("longer largest step")
    );
    fails(
        &[
            "boundary",
            "slosh_vehicle",
            "--vary",
            "eps,beta",
            "--range",
            "beta=0.05:4",
            "--max-step",
            "1e-20",
        ],
        1,
        "does not move the point at all",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Branch switching at a branch point of a user's model, where nalgebra's SVD of the bordered
/// 5×5 Jacobian failed its check on A and on Aᴴ (‖UΣVᴴ − A‖ = 2.4e-2): "cannot switch
/// branches". The decomposition of A reversed serves, and the branches are traced.
#[test]
fn a_branch_point_whose_svd_fails_both_ways_still_switches() {
    let dir = scratch("svd-reversed");
    let spec = dir.join("bautin.toml");
    std::fs::write(
        &spec,
        r#"[coordinates]
x = {}
y = {}
[parameters]
mu = { default = -0.2 }
nu = { default = 0.5 }
a = { default = 1.0 }
F = { default = 0.0 }
[energy]
T = "0.5*x_dot.powi(2) + 0.5*y_dot.powi(2)"
V = "0.5*a*x.powi(2) + 0.25*x.powi(4) + 0.5*y.powi(2) + 0.3*x*y - F*x"
[forces]
x = "mu*x_dot + nu*x.powi(2)*x_dot - x.powi(4)*x_dot"
y = "-0.3*y_dot"
"#,
    )
    .unwrap();
    let v = json(&succeeds(&[
        "continue",
        &arg(&spec),
        "--vary",
        "a",
        "--from",
        "1",
        "--to",
        "-1",
        "--switch",
        "--format",
        "json",
    ]));
    assert_eq!(v["complete"], true, "{}", v["stopped"]);
    let branches = v["termination"].as_array().unwrap().len();
    assert!(branches >= 2, "{branches} branches");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A parameter given two ranges took the last silently; now the second is refused, naming
/// the first.
#[test]
fn a_second_range_of_one_parameter_is_refused() {
    fails(
        &[
            "boundary",
            "slosh_vehicle",
            "--vary",
            "eps,beta",
            "--range",
            "beta=0.05:4",
            "--range",
            "beta=1:2",
        ],
        2,
        "--range beta=1:2: `beta` has a range already (--range beta=0.05:4)",
    );
}

/// Where a curve could not go on, its two parameters were printed in full decimal: 7.6e-161
/// as "0." and 160 zeros. Now with an exponent below 1e-4.
#[test]
fn where_a_curve_stopped_is_printed_with_exponents() {
    let dir = scratch("curve-stop");
    let spec = dir.join("transc.toml");
    std::fs::write(
        &spec,
        r#"[coordinates]
x = {}
y = {}
[parameters]
a = { default = 1.0 }
b = { default = 1.0 }
q = { default = 2.0 }
mu = { default = -0.2 }
F = { default = 0.0 }
[energy]
T = "0.5*(1 + 0.1*x.exp().recip())*x_dot.powi(2) + 0.5*y_dot.powi(2)"
V = "0.5*a.sqrt()*x.powi(2) + 0.25*x.powi(4) - F*x + 0.5*y.powi(2)*(1 + b.ln().powi(2)) + 0.1*(0.3*y).tan()*x + 0.05*(1 + y.powi(2)).powf(q)"
[forces]
x = "mu*x_dot - x.powi(2)*x_dot"
y = "-0.1*y_dot*(1+ x_dot.powi(2)).sqrt() + 0.01*(b).ln()"
"#,
    )
    .unwrap();
    let o = fails(
        &[
            "boundary",
            &arg(&spec),
            "--vary",
            "mu,b",
            "--range",
            "mu=-1:1",
            "--range",
            "b=-1:3",
            "--kind",
            "hb",
        ],
        1,
        "could not be traced to the edge of the box: at (",
    );
    let message = stderr(&o);
    assert!(!message.contains("0.0000000000"), "{message}");
    assert!(message.contains("e-13, "), "{message}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A count with a sign or decimals got clap's "invalid digit found in string"; now what a
/// count is.
#[test]
fn a_count_that_is_not_one_says_what_a_count_is() {
    for (args, option) in [
        (
            vec![
                "cycles",
                "slosh_vehicle",
                "--vary",
                "eps",
                "--from",
                "0.5",
                "--to",
                "0.95",
                "--ntst",
                "-3",
            ],
            "'--ntst <NTST>': `-3` is not a count",
        ),
        (
            vec![
                "continue",
                "slosh_vehicle",
                "--vary",
                "eps",
                "--from",
                "0.05",
                "--to",
                "0.6",
                "--max-points",
                "2.5",
            ],
            "'--max-points <MAX_POINTS>': `2.5` is not a count",
        ),
    ] {
        let o = fails(&args, 2, option);
        assert!(stderr(&o).contains("give a whole number"), "{}", stderr(&o));
    }
}
