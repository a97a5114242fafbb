//! `slosh reproduce`, `slosh run` with the job files of `examples/`, and `--plot`: the files
//! they write, checked against closed forms.

use slosh_model::paper;
use std::path::{Path, PathBuf};

use crate::common;
use crate::golden;

use common::{scratch, slosh, succeeds};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// The file parses as SVG (well-formed XML with an `svg` root) holding drawn paths and text.
fn check_svg(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let doc = roxmltree::Document::parse(&text)
        .unwrap_or_else(|e| panic!("{} is not XML: {e}", path.display()));
    assert_eq!(
        doc.root_element().tag_name().name(),
        "svg",
        "{}",
        path.display()
    );
    let count = |tag: &str| {
        doc.descendants()
            .filter(|n| n.tag_name().name() == tag)
            .count()
    };
    assert!(count("text") > 5, "{}: no labels", path.display());
    assert!(
        count("polyline") + count("path") + count("rect") + count("circle") > 3,
        "{}",
        path.display()
    );
}

/// The file decodes as a PNG of the figure size that is not blank.
fn check_png(path: &Path) {
    let image = common::read_png(path);
    assert_eq!(
        (image.width(), image.height()),
        (900, 640),
        "{}",
        path.display()
    );
    let dark = image
        .pixels()
        .iter()
        .filter(|p| p.red() < 100 && p.green() < 100 && p.blue() < 100)
        .count();
    assert!(dark > 1000, "{}: nearly blank", path.display());
}

fn check_figure(path: &Path) {
    match path.extension().and_then(|e| e.to_str()) {
        Some("svg") => check_svg(path),
        Some("png") => check_png(path),
        other => panic!("unexpected figure type {other:?}"),
    }
}

/// Rows of a CSV file as maps from column name to text.
fn csv(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("a header")
        .split(',')
        .map(String::from)
        .collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

fn value(row: &std::collections::HashMap<String, String>, column: &str) -> f64 {
    row[column]
        .parse()
        .unwrap_or_else(|_| panic!("`{column}` = `{}` is not a number", row[column]))
}

/// `family` holds `name=value`.
fn family_value(row: &std::collections::HashMap<String, String>) -> f64 {
    row["family"]
        .split_once('=')
        .expect("name=value")
        .1
        .parse()
        .expect("a number")
}

#[test]
fn reproduce_writes_the_papers_data_figures_and_report() {
    let dir = scratch("reproduce");
    let out = succeeds(&["reproduce", "--out", dir.to_str().unwrap(), "--quiet"]);
    assert!(
        out.contains("critical slosh mass fraction 0.253807 (S = 0: 0.253807; the paper: 0.253)"),
        "{out}"
    );
    for figure in [
        "critical", "fig3", "fig4", "fig5", "fig6", "fig7", "cycles", "orbits",
    ] {
        check_svg(&dir.join(format!("{figure}.svg")));
        check_png(&dir.join(format!("{figure}.png")));
    }
    // Fig. 3 marks the paper's example point, named in its legend.
    let fig3 = std::fs::read_to_string(dir.join("fig3.svg")).expect("fig3.svg");
    assert!(fig3.contains("k̄ = 10, ε = 0.253, β = 1.5"));
    assert_eq!(
        fig3.matches("<polygon opacity=\"1\" fill=\"#C80000\"")
            .count(),
        2
    );
    // The critical branches are named.
    let critical = std::fs::read_to_string(dir.join("critical.svg")).expect("critical.svg");
    assert!(critical.contains("\ntrivial\n") && critical.contains("\ntumbled\n"));
    let b = paper::BASELINE;
    // Figs. 3 and 4: every boundary point on S = 0 (eq. 20), to the precision of the CSV.
    let fig3 = csv(&dir.join("fig3.csv"));
    assert!(fig3.len() > 400);
    for row in &fig3 {
        let q = paper::Parameters {
            eps: value(row, "eps"),
            beta: value(row, "beta"),
            kbar: family_value(row),
            ..b
        };
        assert!(
            paper::stability_factor(&q).abs() < 1e-9 * (1.0 + q.kbar),
            "{row:?}"
        );
    }
    let fig4 = csv(&dir.join("fig4.csv"));
    assert!(fig4.len() > 300);
    for row in &fig4 {
        let q = paper::Parameters {
            kbar: value(row, "kbar"),
            lambda: value(row, "lambda"),
            eps: family_value(row),
            ..b
        };
        assert!(
            paper::stability_factor(&q).abs() < 1e-9 * (1.0 + q.kbar),
            "{row:?}"
        );
    }
    // The critical fraction: the branch point at ε* = k̄/(k̄ + λβ).
    let critical = csv(&dir.join("critical.csv"));
    let bp: Vec<_> = critical.iter().filter(|r| r["label"] == "BP").collect();
    assert_eq!(bp.len(), 1, "one branch point");
    let closed = b.kbar / (b.kbar + b.lambda * b.beta);
    assert!((value(bp[0], "eps") - closed).abs() < 1e-9);
    // Fig. 5: decays below ε*, settles towards the tumbled state above it.
    let fig5 = csv(&dir.join("fig5.csv"));
    let last = |eps: &str| {
        fig5.iter()
            .rfind(|r| r["eps"] == eps)
            .expect("rows")
            .clone()
    };
    assert_eq!(value(&last("0.1"), "t"), 100.0);
    assert!(value(&last("0.1"), "theta").abs() < 1e-4);
    let tumbled = paper::tumbled_pitch(0.3, b.kbar, b.lambda, b.beta).unwrap();
    assert!((value(&last("0.3"), "theta") - tumbled).abs() < 0.05);
    // Eq. (28) is printed correctly: N_θ equals it.
    let tf = csv(&dir.join("tf_theta.csv"));
    let printed = paper::transfer_functions_as_printed(&b);
    let numerator: Vec<f64> = tf
        .iter()
        .filter(|r| !r["numerator"].is_empty())
        .map(|r| value(r, "numerator"))
        .collect();
    assert_eq!(numerator.len(), printed.n_theta.len());
    for (ours, theirs) in numerator.iter().zip(&printed.n_theta) {
        assert!(
            (ours - theirs).abs() < 1e-10 * (1.0 + theirs.abs()),
            "{ours} vs {theirs}"
        );
    }
    // The report: four misprints marked, every figure inline in the HTML.
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert_eq!(report.matches("**misprint**").count(), 4, "{report}");
    assert!(
        !report.contains("| **no** |"),
        "a failed check in the report:\n{report}"
    );
    // Beyond the paper: the cycles for β = −0.5 agree with long simulations (two rows, both
    // "yes": period and amplitude of θ to 1e-6), and they are stable away from the Hopf point.
    let beyond = &report[report.find("## Beyond the paper").expect("the section")..];
    assert_eq!(beyond.matches("| yes |").count(), 2, "{beyond}");
    let cycles = csv(&dir.join("cycles.csv"));
    assert!(cycles.len() > 20);
    for row in cycles.iter().filter(|r| value(r, "amplitude theta") > 0.01) {
        assert_eq!(row["stability"], "stable", "{row:?}");
    }
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert_eq!(html.matches("<svg").count(), 8);
    check_report_markdown(&report, &dir);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The report as a reviewer reads it on GitHub: every table as many cells per row as its
/// header (GFM drops a table otherwise), links that resolve from the report's folder, the
/// corrected formulas beside the printed ones, the baseline and where each study's values come
/// from, and numbers of six digits.
fn check_report_markdown(report: &str, dir: &Path) {
    let mut tables = 0;
    let mut header_cells = None;
    for line in report.lines() {
        if !line.starts_with('|') {
            header_cells = None;
            continue;
        }
        // Cells split at `|` not escaped as `\|`.
        let cells = line.replace("\\|", "").matches('|').count() - 1;
        match header_cells {
            None => {
                header_cells = Some(cells);
                tables += 1;
            }
            Some(n) => assert_eq!(cells, n, "a row unlike its header: {line}"),
        }
    }
    assert!(tables >= 9, "{tables} tables");
    assert!(report.contains("max \\|S\\| on the curve"), "{report}");
    let mut links = 0;
    for (_, rest) in report
        .match_indices("](")
        .map(|(i, _)| ((), &report[i + 2..]))
    {
        let target = &rest[..rest.find(')').unwrap()];
        assert!(dir.join(target).exists(), "a broken link: {target}");
        links += 1;
    }
    assert!(links >= 8, "{links} links");
    // Outside the repository the notes are named, not linked (a link would not go with the
    // folder); inside, linked (`reproduce::tests::the_notes_are_linked_from_inside_the_repository`).
    assert!(
        report.contains("docs/paper-notes.md in the slosh repository"),
        "{report}"
    );
    for formula in [
        "| c_θ + ρ²c_φ + E c_φ(1 − β)² | c_θ + ρ²c_φ − E c_φ β(1 − β) |",
        "| (λ/(1 − ε) + c_z c_φ)S + λc_z(c_θ − E c_φβ) | (λ/(1 − ε) + c_z c_φ)S + λc_z c_θ |",
    ] {
        assert!(report.contains(formula), "{formula}");
    }
    assert!(
        report.contains("ε = 0.3, ρ = 1.1, β = 1.5, k̄ = 10 1/s², λ = 19.6 1/s²"),
        "the baseline: {report}"
    );
    assert!(report.contains("| fig3 | ε, β | β = 0.05 to 4 | k̄ = 5, 10, 15, 20 | ours"));
    assert!(report.contains("| the paper | 0.253 | ours truncated to three digits |"));
    assert!(!report.contains("yes |\n| the paper"), "no `yes` for 0.253");
    // The corrected column equals the computed one; six digits, no round-off tails.
    assert!(
        report.contains("| D (29) | s³ | 50.2196 | 40.0556 | 50.2196 | **misprint** (below) |")
    );
    for word in report.split([' ', '|', ',', '(', ')']) {
        if let Ok(x) = word.parse::<f64>() {
            let digits = word
                .split('e')
                .next()
                .unwrap()
                .trim_start_matches(['-', '0', '.']);
            assert!(digits.replace('.', "").len() <= 6, "{word} ({x})");
        }
    }
}

#[test]
fn every_example_job_runs_and_writes_what_it_wrote_before() {
    let mut ran = 0;
    let mut examples_run = vec!["continue-json".to_string()];
    for entry in std::fs::read_dir(examples()).expect("examples/") {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        let dir = scratch(&format!("example-{name}"));
        succeeds(&[
            "run",
            path.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "--quiet",
        ]);
        let job: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
        let studies = job["study"].as_array().expect("studies");
        let mut outs = Vec::new();
        for study in studies {
            if let Some(out) = study.get("out").and_then(|o| o.as_str()) {
                let written = std::fs::metadata(dir.join(out))
                    .map(|m| m.len())
                    .unwrap_or(0);
                assert!(written > 0, "{name}: {out} not written");
                golden::check(&name, out, &dir.join(out));
                outs.push(out.to_string());
            }
            for plot in study
                .get("plot")
                .and_then(|p| p.as_array())
                .into_iter()
                .flatten()
            {
                check_figure(&dir.join(plot.as_str().unwrap()));
            }
        }
        let unchecked = golden::unchecked(&name, &outs);
        assert!(
            unchecked.is_empty(),
            "tests/golden/{name}/ keeps {unchecked:?}, which examples/{name}.toml no longer writes"
        );
        examples_run.push(name);
        ran += 1;
        let _ = std::fs::remove_dir_all(&dir);
    }
    assert!(ran >= 7, "only {ran} examples");
    for kept in golden::kept_examples() {
        assert!(
            examples_run.contains(&kept),
            "tests/golden/{kept}/ is kept for a job that is not in examples/"
        );
    }
}

/// Runs a job written to a file and returns its error message.
fn job_error(text: &str) -> String {
    let dir = scratch("bad-job");
    let path = dir.join("job.toml");
    std::fs::write(&path, text).unwrap();
    let o = slosh(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "a bad job is an input error: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let message = String::from_utf8_lossy(&o.stderr).into_owned();
    let _ = std::fs::remove_dir_all(&dir);
    message
}

#[test]
fn a_malformed_job_is_reported_at_its_line_and_column() {
    let header = "model = \"slosh_vehicle\"\n\n[[study]]\ncommand = \"continue\"\nvary = \"eps\"\nfrom = 0.05\nto = 0.6\n";
    // An option the command does not have, with the nearest one suggested.
    let e = job_error(&format!("{header}fromm = 0.1\n"));
    assert!(e.contains("job.toml:8:1"), "{e}");
    assert!(
        e.contains("has no option `fromm`") && e.contains("did you mean `from`"),
        "{e}"
    );
    // A value the option cannot take.
    let e = job_error(
        "model = \"slosh_vehicle\"\n[[study]]\ncommand = \"continue\"\nvary = \"eps\"\nfrom = \"low\"\nto = 0.6\n",
    );
    assert!(
        e.contains("job.toml:5:1") && e.contains("invalid value 'low'"),
        "{e}"
    );
    // Not TOML at all.
    let e = job_error("model = \"slosh_vehicle\"\n[[study]\n");
    assert!(
        e.contains("job.toml:2:") && e.contains("not valid TOML"),
        "{e}"
    );
    // A study without a command, and one with an unknown command.
    let e = job_error("model = \"slosh_vehicle\"\n[[study]]\nvary = \"eps\"\n");
    assert!(
        e.contains("job.toml:2:") && e.contains("has no `command`"),
        "{e}"
    );
    let e = job_error("[[study]]\ncommand = \"contineu\"\n");
    assert!(
        e.contains("job.toml:2:11") && e.contains("not a study"),
        "{e}"
    );
    // `set` must be a table of numbers.
    let e = job_error(&format!("{header}set = {{ eps = \"high\" }}\n"));
    assert!(
        e.contains("job.toml:8:15") && e.contains("`set.eps` must be a number"),
        "{e}"
    );
    // An unknown key at the top, and a study without a model.
    let e = job_error("modle = \"slosh_vehicle\"\n");
    assert!(
        e.contains("job.toml:1:1") && e.contains("unknown key `modle`"),
        "{e}"
    );
    let e = job_error("[[study]]\ncommand = \"trim\"\n");
    assert!(e.contains("names no model"), "{e}");
    // A parameter outside its range: reported at the key that sets it.
    let e = job_error(&format!("{header}set = {{ eps = 1.5 }}\n"));
    assert!(
        e.contains("job.toml:8:1") && e.contains("study `continue-1`") && e.contains("eps"),
        "{e}"
    );
}

#[test]
fn plots_need_a_known_file_type_and_a_plottable_grid() {
    let dir = scratch("plot-errors");
    let pdf = dir.join("x.pdf");
    let o = slosh(&[
        "tf",
        "slosh_vehicle",
        "--input",
        "Mbar",
        "--output",
        "theta",
        "--plot",
        pdf.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("must end in .svg or .png"));
    let svg = dir.join("map.svg");
    let o = slosh(&[
        "sweep",
        "slosh_vehicle",
        "--grid",
        "eps=0:0.5:3",
        "--grid",
        "beta=0:2:3",
        "--grid",
        "kbar=5:10:2",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("grids of one or two parameters"));
    // Every analysis command draws.
    let commands: [&[&str]; 4] = [
        &["linearize", "slosh_vehicle"],
        &["sweep", "slosh_vehicle", "--grid", "eps=0:0.6:30"],
        &[
            "boundary",
            "slosh_vehicle",
            "--vary",
            "eps,beta",
            "--range",
            "beta=0.5:3",
        ],
        &[
            "simulate",
            "slosh_vehicle",
            "--init",
            "theta=1e-3",
            "--t-end",
            "5",
            "--plot-state",
            "theta,phi",
        ],
    ];
    for (k, command) in commands.iter().enumerate() {
        let file = dir.join(format!("figure{k}.svg"));
        let mut args = command.to_vec();
        args.extend(["--plot", file.to_str().unwrap()]);
        succeeds(&args);
        check_svg(&file);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The JSON of a branch of equilibria (written by serde derives over the results, no `Value`
/// tree) is what it was: a branch point with its normal form, and a Hopf point with its l₁.
#[test]
fn a_branch_as_json_is_what_it_was_before() {
    let dir = scratch("branch-json");
    for (name, extra) in [
        ("branch-point.json", None),
        ("hopf-point.json", Some("beta=-0.5")),
    ] {
        let out = dir.join(name);
        let (from, to) = if extra.is_some() {
            ("0.5", "0.95")
        } else {
            ("0.05", "0.6")
        };
        let mut args = vec![
            "continue",
            "slosh_vehicle",
            "--vary",
            "eps",
            "--from",
            from,
            "--to",
            to,
            "--format",
            "json",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ];
        if let Some(set) = extra {
            args.extend(["--set", set]);
        }
        succeeds(&args);
        golden::check("continue-json", name, &out);
    }
    let kept = ["branch-point.json", "hopf-point.json"].map(String::from);
    assert_eq!(
        golden::unchecked("continue-json", &kept),
        Vec::<String>::new()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
