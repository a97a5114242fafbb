//! The finds of the eighth outside trial (the normal form of folds of cycles), each as the
//! trial's command on its spec: ṙ = r(μ + νr² − r⁴), θ̇ = 1 + c r² in Cartesian velocities.
//! Its fold is at μ₀ = −ν²/4, r₀² = ν/2, with b = ν(1 + cν/2)/c and β = −cν/(1 + cν/2) (the
//! derivation in `bifurcation/tests/cycles/fold_normal_form.rs`, with Ω = 1 + c r²).

use super::common::{arg, fails, json, scratch, slosh, stderr, stdout};

const SPEC: &str = r#"[model]
doc = "quintic Bautin normal form in Cartesian velocities"
[coordinates]
x = { doc = "x", ignorable = true }
y = { doc = "y", ignorable = true }
[parameters]
mu = { default = -0.3 }
nu = { default = 1.0 }
c = { default = 1.0 }
[definitions]
r2 = "x_dot.powi(2) + y_dot.powi(2)"
g = "mu + nu*r2 - r2.powi(2)"
w = "1 + c*r2"
[energy]
T = "0.5*(x_dot.powi(2) + y_dot.powi(2))"
[forces]
x = "x_dot*g - y_dot*w"
y = "y_dot*g + x_dot*w"
"#;

fn spec(dir: &std::path::Path) -> String {
    let path = dir.join("quintic.toml");
    std::fs::write(&path, SPEC).unwrap();
    arg(&path)
}

fn closed_form(nu: f64, c: f64) -> f64 {
    nu * (1.0 + c * nu / 2.0) / c
}

/// The first LPC of the JSON run of `args` (appended to `cycles SPEC`).
fn fold(spec: &str, args: &[&str]) -> serde_json::Value {
    let mut all = vec!["cycles", spec];
    all.extend(args);
    all.extend(["--format", "json"]);
    let v = json(&all);
    let specials = v["branches"][0]["special_points"]
        .as_array()
        .unwrap()
        .clone();
    specials
        .into_iter()
        .find(|s| s["kind"] == "LPC")
        .unwrap_or_else(|| panic!("no LPC: {v}"))
}

/// b, its error, and the fold's parameter.
fn coefficient(fold: &serde_json::Value) -> (f64, f64) {
    let c = &fold["coefficient"];
    assert_eq!(c["name"], "b", "{fold}");
    (c["value"].as_f64().unwrap(), c["error"].as_f64().unwrap())
}

#[test]
fn t8_1_a_nearly_isochronous_fold_has_its_large_b_and_only_an_isochronous_one_has_none() {
    // The trial: c = 1e-4 (ν = 0.001) and c = 1e-7 were refused as isochronous; b is 10 and
    // 1e7 there. Only c = 0 has no b, and says why in words.
    let dir = scratch("t8-1");
    let spec = spec(&dir);
    for (nu, c) in [(0.001, 1e-4), (1.0, 1e-7), (0.01, 1e-5)] {
        let set = format!("nu={nu},c={c}");
        let fold = fold(
            &spec,
            &[
                "--vary", "mu", "--from", "-0.55", "--to", "0.2", "--set", &set,
            ],
        );
        let (b, error) = coefficient(&fold);
        let exact = closed_form(nu, c);
        // The estimate is a bound: rounding at worst linear in the mesh, amplified by 1/σ.
        assert!(
            (b - exact).abs() <= error && error < 1e-3 * exact,
            "{set}: {b} ± {error}"
        );
    }
    let fold = fold(
        &spec,
        &[
            "--vary", "mu", "--from", "-0.55", "--to", "0.2", "--set", "c=0",
        ],
    );
    assert!(fold["coefficient"].is_null(), "{fold}");
    let note = fold["note"].as_str().unwrap();
    assert!(
        note.contains("no Jordan block") && note.contains("rounding"),
        "{note}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t8_2_near_the_bautin_point_b_is_within_its_error_whatever_the_steps() {
    // The trial: b 120 times its ± off with the default steps (the fold located on the normal
    // planes of a distant cycle, a long stretch of the branch there).
    let dir = scratch("t8-2");
    let spec = spec(&dir);
    for (nu, c) in [(0.003, 0.1), (0.01, 0.01), (0.003, 0.03), (0.03, 0.003)] {
        let set = format!("nu={nu},c={c}");
        for max_step in ["0.5", "0.01"] {
            let args = [
                "--vary", "mu", "--from", "-0.1", "--to", "0.2", "--set", &set,
            ];
            let mut args = args.to_vec();
            args.extend(["--max-step", max_step]);
            let fold = fold(&spec, &args);
            let (b, error) = coefficient(&fold);
            let exact = closed_form(nu, c);
            assert!(
                (b - exact).abs() <= error,
                "{set} max step {max_step}: {b} ± {error}"
            );
            let mu = fold["params"]["mu"].as_f64().unwrap();
            assert!((mu + nu * nu / 4.0).abs() < 1e-13, "{set}: μ₀ {mu}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t8_3_an_odd_ntst_has_an_error_estimate_too() {
    let dir = scratch("t8-3");
    let spec = spec(&dir);
    for ntst in ["41", "5", "3"] {
        let args = [
            "--vary", "mu", "--from", "-0.55", "--to", "0.2", "--ntst", ntst,
        ];
        let fold = fold(&spec, &args);
        let (b, error) = coefficient(&fold);
        assert!((b - 1.5).abs() <= error, "NTST {ntst}: {b} ± {error}");
        assert!(
            fold["period_error"].as_f64().is_some(),
            "NTST {ntst}: {fold}"
        );
    }
    // NTST 2 has no coarser mesh: no estimate, and a note says so.
    let fold = fold(
        &spec,
        &[
            "--vary", "mu", "--from", "-0.55", "--to", "0.2", "--ntst", "2",
        ],
    );
    assert!(fold["coefficient"]["error"].is_null());
    assert!(
        fold["note"].as_str().unwrap().contains("no error estimate"),
        "{fold}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t8_4_csv_rows_carry_the_error_the_unfolding_and_the_note() {
    let dir = scratch("t8-4");
    let spec = spec(&dir);
    let csv = |set: &str| {
        let args = [
            "cycles", &spec, "--vary", "mu", "--from", "-0.55", "--to", "0.2",
        ];
        let mut args = args.to_vec();
        args.extend(["--set", set, "--format", "csv"]);
        stdout(&slosh(&args))
    };
    let table = csv("c=1");
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let row = table.lines().find(|l| l.contains(",LPC,")).unwrap();
    let cells: Vec<&str> = row.split(',').collect();
    let error: f64 = cells[column("coefficient error")].parse().unwrap();
    let beta: f64 = cells[column("unfolding")].parse().unwrap();
    assert!(error > 0.0 && error < 1e-8, "{row}");
    assert!((beta + 2.0 / 3.0).abs() < 1e-9, "{row}");
    // The isochronous fold's row says why it has no coefficient.
    let table = csv("c=0");
    let row = table.lines().find(|l| l.contains(",LPC,")).unwrap();
    assert!(row.contains("no Jordan block"), "{row}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t8_5_a_branch_that_turns_back_at_its_start_is_partial_and_says_why() {
    let dir = scratch("t8-5");
    let spec = spec(&dir);
    let orbit = arg(&dir.join("fold.csv"));
    let simulate = [
        "simulate",
        &spec,
        "--set",
        "mu=-0.25",
        "--init",
        "x_dot=0.7071067811865476",
        "--t-end",
        "60",
        "--every",
        "0.01",
        "--format",
        "csv",
        "--out",
        &orbit,
    ];
    assert!(slosh(&simulate).status.success());
    let args = [
        "cycles",
        &spec,
        "--vary",
        "mu",
        "--from",
        "-0.25",
        "--to",
        "-0.5",
        "--from-orbit",
        &orbit,
    ];
    let o = fails(&args, 1, "turned back at its start");
    assert!(
        stderr(&o).contains("no cycles towards -0.5"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t8_6_a_subcritical_hopf_point_whose_first_cycle_is_stable_says_a_fold_was_stepped_over() {
    let dir = scratch("t8-6");
    let spec = spec(&dir);
    let base = [
        "cycles", &spec, "--vary", "mu", "--from", "-0.01", "--to", "0.01",
    ];
    let mut args = base.to_vec();
    args.extend(["--set", "nu=1e-4,c=1", "--format", "json"]);
    let v = json(&args);
    let specials = v["branches"][0]["special_points"].as_array().unwrap();
    let sc = specials.iter().find(|s| s["kind"] == "SC").unwrap();
    assert!(sc["note"].as_str().unwrap().contains("subcritical"), "{sc}");
    // The second look: at ν = 2e-4 the first cycle lands at the fold, neutral: said too.
    let mut at_fold = base.to_vec();
    at_fold.extend(["--set", "nu=2e-4", "--format", "json"]);
    let v = json(&at_fold);
    let specials = v["branches"][0]["special_points"].as_array().unwrap();
    assert!(
        specials
            .iter()
            .any(|s| s["kind"] == "SC" || s["kind"] == "LPC"),
        "{v}"
    );
    // A smaller first step finds the fold, at μ₀ = −ν²/4 with b = ν(1 + ν/2).
    args.extend(["--step", "0.001"]);
    let v = json(&args);
    let specials = v["branches"][0]["special_points"].as_array().unwrap();
    let fold = specials.iter().find(|s| s["kind"] == "LPC").unwrap();
    let (b, error) = coefficient(fold);
    assert!((b - closed_form(1e-4, 1.0)).abs() <= error, "{b} ± {error}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t8_7_a_fold_beyond_the_range_ends_the_branch_at_the_bound_and_is_not_reported() {
    let dir = scratch("t8-7");
    let spec = spec(&dir);
    for from in ["-0.2495", "-0.24999", "-0.249"] {
        let args = [
            "cycles",
            &spec,
            "--vary",
            "mu",
            "--from",
            from,
            "--to",
            "0.2",
            "--max-step",
            "1.5",
            "--format",
            "json",
        ];
        let v = json(&args);
        let branch = &v["branches"][0];
        let specials = branch["special_points"].as_array().unwrap();
        assert!(
            specials.iter().all(|s| s["kind"] != "LPC"),
            "from {from}: {specials:?}"
        );
        assert_eq!(branch["end"]["kind"], "bound", "{}", branch["end"]);
        let bound: f64 = from.parse().unwrap();
        assert_eq!(branch["end"]["at"].as_f64().unwrap(), bound);
        let points = branch["points"].as_array().unwrap();
        assert!(
            points
                .iter()
                .all(|p| p["params"]["mu"].as_f64().unwrap() >= bound - 1e-12)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t8_2b_b_stays_within_its_error_near_the_bautin_point_on_fine_meshes() {
    // The second look: at ν = 0.003, c = 1 the error grew with NTST faster than the ± (its
    // rounding part now grows with the number of collocation points).
    let dir = scratch("t8-2b");
    let spec = spec(&dir);
    for ntst in ["40", "400"] {
        let args = [
            "--vary",
            "mu",
            "--from",
            "-0.0001",
            "--to",
            "0.0001",
            "--set",
            "nu=0.003,c=1",
            "--ntst",
            ntst,
        ];
        let fold = fold(&spec, &args);
        let (b, error) = coefficient(&fold);
        let exact = closed_form(0.003, 1.0);
        assert!((b - exact).abs() <= error, "NTST {ntst}: {b} ± {error}");
        assert!(error < 1e-6 * exact, "NTST {ntst}: {b} ± {error}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t8_7b_a_bound_just_inside_a_fold_ends_the_branch_there_without_a_false_sc() {
    // The second look: with the bound 1e-7 inside the fold the cycle at the bound (the
    // parameter held beside a fold) did not converge, and the branch went on past it.
    let dir = scratch("t8-7b");
    let spec = spec(&dir);
    for (set, from, max_step) in [
        ("nu=1", "-0.2499999", "0.5"),
        ("nu=2", "-0.999999", "1"),
        ("nu=3", "-2.24999", "2"),
    ] {
        let args = [
            "cycles",
            &spec,
            "--vary",
            "mu",
            "--from",
            from,
            "--to",
            "0.3",
            "--set",
            set,
            "--max-step",
            max_step,
            "--format",
            "json",
        ];
        let v = json(&args);
        let branch = &v["branches"][0];
        let bound: f64 = from.parse().unwrap();
        assert_eq!(
            branch["end"]["at"].as_f64(),
            Some(bound),
            "{set}: {}",
            branch["end"]
        );
        let specials = branch["special_points"].as_array().unwrap();
        assert!(
            specials
                .iter()
                .all(|s| s["kind"] != "SC" && s["kind"] != "LPC"),
            "{specials:?}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn t8_8_the_cycles_max_step_leaves_the_hopf_search_of_the_equilibria_alone() {
    // The second look: --max-step 0.25 (the cycles' documented default) made the equilibria of
    // the 3-mode model step over their Hopf point: "no Hopf point".
    let args = [
        "cycles",
        "slosh_vehicle_3modes",
        "--vary",
        "eps1",
        "--from",
        "0.5",
        "--to",
        "0.95",
        "--set",
        "beta1=-0.5,beta2=-0.5,beta3=-0.5",
        "--max-step",
        "0.25",
        "--max-points",
        "30",
        "--format",
        "json",
    ];
    let o = slosh(&args);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|_| {
        panic!("{}", stderr(&o));
    });
    assert_eq!(
        v["branches"].as_array().map(|b| b.len()),
        Some(1),
        "{}",
        stderr(&o)
    );
}
