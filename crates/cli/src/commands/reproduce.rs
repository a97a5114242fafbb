//! `slosh reproduce --out DIR`: every result of the paper, recomputed. The figures and their
//! data come from the job `examples/paper.toml`; the report puts the numbers that the paper
//! states beside ours, each with an independent check (a closed form or the printed formula).

use crate::numbers::{shown, shown_complex, shown_complexes};
use crate::plot;
use crate::{Failure, Io};
use bifurcation::{ContinuationOptions, EquilibriumContinuation, SpecialKind};
use slosh_model::paper::{self, Parameters};
use slosh_model::{
    ModelField, Output, SimulationOptions, linearize, root_locus, simulate, steady_state,
};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The job that makes the figures; the report reads its CSV files back.
const PAPER_JOB: &str = include_str!("../../../../examples/paper.toml");

/// The model of the paper.
const MODEL: &str = "slosh_vehicle";

#[derive(clap::Args)]
pub struct Args {
    /// The folder for the data, figures and report (created if missing).
    #[arg(long, value_name = "DIR", default_value = "paper")]
    out: PathBuf,
}

/// Runs the paper's job and writes the report. Every file is staged and committed only when
/// all of them are done: a failure part way leaves the folder as it was, never a mix of new
/// and stale results.
pub fn run(args: &Args, io: &mut Io) -> Result<(), Failure> {
    let start = std::time::Instant::now();
    let studies = super::run::parse("examples/paper.toml", PAPER_JOB, &args.out)?;
    super::run::check_all(&studies, &args.out)?;
    // The studies print nothing (every one has an `out`); the summary is the output.
    super::run::run_studies(
        &studies,
        &args.out,
        &mut Io {
            files: &mut *io.files,
            stdout: &mut std::io::sink(),
        },
        false,
    )?;
    let mut read = |path: &Path| -> Result<String, Failure> {
        let bytes = io.files.read_staged(path).ok_or_else(|| {
            Failure::runtime(format!("{} was not written by the job", path.display()))
        })?;
        String::from_utf8(bytes)
            .map_err(|_| Failure::runtime(format!("{} is not UTF-8", path.display())))
    };
    let report = Report::compute(&args.out, &mut read)?;
    let markdown = report.markdown();
    let html = report.html(&args.out, &mut read)?;
    for (name, text) in [("report.md", &markdown), ("report.html", &html)] {
        let id = io.files.stage(&args.out.join(name), "--out")?;
        io.files.write(id, text.as_bytes())?;
    }
    let mut summary = String::new();
    for line in &report.summary {
        summary.push_str(line);
        summary.push('\n');
    }
    let _ = writeln!(
        summary,
        "data, figures and report (report.md, report.html) in {} ({:.2} s)",
        args.out.display(),
        start.elapsed().as_secs_f64()
    );
    io.emit(None, &summary)
}

/// Reads an output of the job (staged, not yet in place).
type Reader<'a> = dyn FnMut(&Path) -> Result<String, Failure> + 'a;

/// A report: sections of text, tables and figures, written as Markdown and as HTML.
struct Report {
    sections: Vec<Section>,
    /// One line per headline number, for the terminal.
    summary: Vec<String>,
}

#[derive(Default)]
struct Section {
    title: String,
    text: Vec<String>,
    table: Vec<Vec<String>>,
    figures: Vec<&'static str>,
}

/// A CSV file written by the job: header and rows.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(path: &Path, read: &mut Reader) -> Result<Csv, Failure> {
        let text = read(path)?;
        let mut lines = text
            .lines()
            .map(|l| l.split(',').map(str::to_string).collect());
        Ok(Csv {
            header: lines.next().unwrap_or_default(),
            rows: lines.collect(),
        })
    }

    fn column(&self, name: &str) -> Result<usize, Failure> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| Failure::runtime(format!("the CSV has no column `{name}`")))
    }

    /// The value in `column` of a row as a number (NaN where it is not one).
    fn number(row: &[String], column: usize) -> f64 {
        row.get(column)
            .and_then(|s| s.parse().ok())
            .unwrap_or(f64::NAN)
    }
}

/// Beyond the paper: the Hopf point of the trivial state for β = −0.5 and the cycles born
/// there (the job's `cycles` study), each checked against a long simulation from the
/// perturbed trivial state: its last period must have the cycle's period and amplitude.
fn beyond(
    model: &dyn slosh_model::Model,
    base: &[f64],
    eps: usize,
    beta: usize,
    dir: &Path,
    read: &mut Reader,
    summary: &mut Vec<String>,
) -> Result<Section, Failure> {
    let info = model.info();
    let csv = Csv::read(&dir.join("cycles.csv"), read)?;
    let theta = info.state_index("theta").map_err(Failure::runtime)?;
    let (c_eps, c_period, c_amplitude, c_label) = (
        csv.column("eps")?,
        csv.column("period")?,
        csv.column("amplitude theta")?,
        csv.column("label")?,
    );
    let rows: Vec<&Vec<String>> = csv.rows.iter().filter(|r| r[c_label].is_empty()).collect();
    let first = rows
        .first()
        .ok_or_else(|| Failure::runtime("the cycles study computed no cycle"))?;
    let hopf = Csv::number(first, c_eps);
    let mut table = vec![vec![
        "ε".into(),
        "period (collocation)".into(),
        "period (simulation)".into(),
        "amplitude of θ (collocation)".into(),
        "amplitude of θ (simulation)".into(),
        "agree (1e-6)".into(),
    ]];
    let mut all = true;
    // The two cycles' simulations are independent: one on each core.
    let cycles: Vec<(f64, f64, f64)> = [0.92, 0.95]
        .iter()
        .map(|&target| {
            let row = rows
                .iter()
                .min_by(|a, b| {
                    (Csv::number(a, c_eps) - target)
                        .abs()
                        .total_cmp(&(Csv::number(b, c_eps) - target).abs())
                })
                .expect("rows exist");
            (
                Csv::number(row, c_eps),
                Csv::number(row, c_period),
                Csv::number(row, c_amplitude),
            )
        })
        .collect();
    let simulated: Vec<Result<(f64, f64), Failure>> = std::thread::scope(|scope| {
        let runs: Vec<_> = cycles
            .iter()
            .map(|&(e, period, _)| {
                let mut p = base.to_vec();
                p[eps] = e;
                p[beta] = -0.5;
                scope.spawn(move || simulated_cycle(model, &p, theta, period))
            })
            .collect();
        runs.into_iter()
            .map(|run| run.join().expect("a simulation thread does not panic"))
            .collect()
    });
    for (&(e, period, amplitude), simulated) in cycles.iter().zip(simulated) {
        let (simulated_period, simulated_amplitude) = simulated?;
        let ok =
            agree(period, simulated_period, 1e-6) && agree(amplitude, simulated_amplitude, 1e-6);
        all &= ok;
        table.push(vec![
            shown(e),
            shown(period),
            shown(simulated_period),
            shown(amplitude),
            shown(simulated_amplitude),
            yes(ok),
        ]);
    }
    summary.push(format!(
        "beyond the paper: for beta = -0.5 a Hopf point at eps = {}, stable cycles beyond it; a \
         long simulation {} them",
        shown(hopf),
        if all {
            "agrees with"
        } else {
            "**disagrees** with"
        }
    ));
    Ok(Section {
        title: "Beyond the paper: a Hopf point for β < 0 and its cycles".into(),
        text: vec![
            "With the hinge below the centre of mass (β = −0.5, the other parameters at the \
             baseline), the trivial state loses stability as ε grows at a Hopf point \
             (supercritical) instead of a branch point: the vehicle and the liquid start to \
             oscillate together. `slosh cycles` follows the cycles born there by collocation \
             (NTST = 40, NCOL = 4), with their Floquet multipliers: all stable. The table \
             checks two of them against a simulation (Verner 9(8), 3000 time units from θ = 0.1, \
             which the orbit attracts, then two periods sampled 4000 times each): the period \
             between the last two upward crossings of θ = 0, and half the range of θ over it."
                .into(),
        ],
        table,
        figures: vec!["cycles.svg", "orbits.svg"],
    })
}

/// The period and the amplitude of θ (`theta`, its state index) of the orbit a long simulation
/// from the perturbed trivial state settles on, at the parameters `p`; `period` is the
/// collocation's, to sample the last periods finely.
fn simulated_cycle(
    model: &dyn slosh_model::Model,
    p: &[f64],
    theta: usize,
    period: f64,
) -> Result<(f64, f64), Failure> {
    let mut y0 = vec![0.0; model.info().ny()];
    y0[theta] = 0.1;
    // Long enough for the slowest multiplier (≈ 0.997 per period) to settle the orbit, then
    // two more periods sampled finely. The settling run only has to reach the attracting orbit
    // (its errors decay with the orbit's multipliers), so it runs at the default tolerances;
    // the periods compared run at 1e-11.
    let settle = |y0: &[f64], t_end: f64, output: Output, rtol: f64| {
        simulate(
            model,
            p,
            y0,
            &SimulationOptions {
                t_end,
                output,
                rtol,
                atol: rtol * 1e-2,
                ..Default::default()
            },
        )
        .map_err(|m| {
            Failure::runtime(format!(
                "the simulation of the cycle of period {}: {m}",
                crate::output::number(period)
            ))
        })
    };
    let settled = settle(&y0, 3000.0, Output::Times(vec![3000.0]), 1e-9)?;
    let end = settled.states.last().cloned().unwrap_or_default();
    let run = settle(&end, 2.2 * period, Output::Every(period / 4000.0), 1e-11)?;
    // The last period: between the last two upward crossings of θ = 0.
    let crossings: Vec<f64> = run
        .times
        .windows(2)
        .zip(run.states.windows(2))
        .filter(|(_, y)| y[0][theta] < 0.0 && y[1][theta] >= 0.0)
        .map(|(t, y)| t[0] + (t[1] - t[0]) * -y[0][theta] / (y[1][theta] - y[0][theta]))
        .collect();
    Ok(match crossings.as_slice() {
        [.., a, b] => {
            let last = run
                .times
                .iter()
                .zip(&run.states)
                .filter(|(t, _)| **t >= *a && **t <= *b)
                .map(|(_, y)| y[theta]);
            let (lo, hi) = last.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
            (b - a, 0.5 * (hi - lo))
        }
        _ => (f64::NAN, f64::NAN),
    })
}

/// Where every input of the report comes from: the baseline (the spec's defaults, checked
/// against the paper's Section 3.1) and each study's values and ranges, read from the job.
fn inputs(info: &slosh_model::ModelInfo) -> Result<Section, Failure> {
    let b = paper::BASELINE;
    let paper_values = [
        ("eps", b.eps),
        ("rho", b.rho),
        ("beta", b.beta),
        ("kbar", b.kbar),
        ("lambda", b.lambda),
        ("cz", b.cz),
        ("cx", paper::BASELINE_CX),
        ("ctheta", b.ctheta),
        ("cphi", b.cphi),
    ];
    let baseline: Vec<String> = info
        .parameters
        .iter()
        .map(|p| {
            let unit = plot::unit_text(p.unit);
            let mark = match paper_values.iter().find(|(n, _)| *n == p.name) {
                Some((_, v)) if *v != p.default => format!(" (**the paper: {}**)", shown(*v)),
                _ => String::new(),
            };
            let unit = if unit.is_empty() {
                String::new()
            } else {
                format!(" {unit}")
            };
            format!(
                "{} = {}{unit}{mark}",
                plot::symbol(p.name),
                shown(p.default)
            )
        })
        .collect();
    let job: toml::Table = toml::from_str(PAPER_JOB)
        .map_err(|e| Failure::runtime(format!("examples/paper.toml: {e}")))?;
    // `kbar=0.5:40` as `k̄ = 0.5 to 40`, `eps=0.1,0.3` as `ε = 0.1, 0.3`.
    let setting = |s: &str| match s.split_once('=') {
        Some((name, values)) => format!(
            "{} = {}",
            plot::symbol(name.trim()),
            values.replace(':', " to ").replace(',', ", ")
        ),
        None => s.to_string(),
    };
    let text = |v: &toml::Value| match v {
        toml::Value::String(s) => setting(s),
        toml::Value::Array(a) => a
            .iter()
            .filter_map(toml::Value::as_str)
            .map(setting)
            .collect::<Vec<_>>()
            .join("; "),
        toml::Value::Table(t) => t
            .iter()
            .map(|(name, v)| format!("{} = {v}", plot::symbol(name)))
            .collect::<Vec<_>>()
            .join(", "),
        other => other.to_string(),
    };
    let mut table = vec![vec![
        "study".into(),
        "varied".into(),
        "values".into(),
        "one curve per".into(),
        "source".into(),
    ]];
    for study in job
        .get("study")
        .and_then(toml::Value::as_array)
        .into_iter()
        .flatten()
    {
        let get = |k: &str| study.get(k).map(text).unwrap_or_default();
        let name = get("name");
        let mut values = match (study.get("from"), study.get("range")) {
            (Some(from), _) => format!("{} to {}", text(from), get("to")),
            (None, Some(range)) => text(range),
            _ => String::new(),
        };
        if let Some(set) = study.get("set") {
            values = format!("{values} (with {})", text(set)).trim().to_string();
        }
        let source = match name.as_str() {
            "critical" => "ours: a range that brackets ε* (the paper gives none)",
            "fig3" | "fig4" => {
                "ours, around the baseline: the paper's text states no family values or \
                 ranges (only its figure shows them)"
            }
            "fig5" => "the paper, Section 3.1: ε = 0.1 (stable) and 0.3 (unstable)",
            "fig6" | "fig7" => "the paper, Section 4.2: from zero to twice the baseline value",
            "tf_z" | "tf_theta" => "the paper, eq. (26), at the baseline",
            "cycles" => "ours, beyond the paper: β = −0.5, past the Hopf point",
            _ => "ours",
        };
        table.push(vec![
            name,
            get("vary")
                .split(',')
                .map(|v| plot::symbol(v.trim()))
                .collect::<Vec<_>>()
                .join(", "),
            values,
            get("family"),
            source.into(),
        ]);
    }
    Ok(Section {
        title: "Parameters and their sources".into(),
        text: vec![
            format!(
                "Every parameter not varied keeps the baseline of the paper's Section 3.1, the \
                 spec's defaults: {}.",
                baseline.join(", ")
            ),
            "The studies (`examples/paper.toml`, which `slosh reproduce` runs):".into(),
        ],
        table,
        ..Default::default()
    })
}

/// A Markdown link from the report in `dir` to `doc` in the repository's `docs/`, when the
/// report is written inside the repository this binary was built from (so that the link
/// goes with the folder); the document's name in the repository otherwise.
fn docs_link(dir: &Path, doc: &str) -> String {
    let repository = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let plain = format!("docs/{doc} in the slosh repository");
    let (Ok(repository), Ok(dir)) = (std::fs::canonicalize(repository), std::path::absolute(dir))
    else {
        return plain;
    };
    // `..` resolved by name: the folder may not exist yet.
    let mut resolved = PathBuf::new();
    for c in dir.components() {
        match c {
            std::path::Component::ParentDir => {
                resolved.pop();
            }
            std::path::Component::CurDir => {}
            c => resolved.push(c),
        }
    }
    let dir = std::fs::canonicalize(&resolved).unwrap_or(resolved);
    match dir.strip_prefix(&repository) {
        Ok(inside) if repository.join("docs").join(doc).is_file() => {
            let up = "../".repeat(inside.components().count());
            format!("[docs/{doc}]({up}docs/{doc})")
        }
        _ => plain,
    }
}

/// Markdown links `[text](url)` in `text` as HTML links.
fn html_links(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(open) = rest.find('[') {
        let link = rest[open..].split_once("](").and_then(|(label, tail)| {
            let (url, after) = tail.split_once(')')?;
            (!label[1..].contains(['[', ']'])).then(|| (&label[1..], url, after))
        });
        match link {
            Some((label, url, after)) => {
                let _ = write!(out, "{}<a href=\"{url}\">{label}</a>", &rest[..open]);
                rest = after;
            }
            None => {
                out.push_str(&rest[..=open]);
                rest = &rest[open + 1..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// A cell of a Markdown table: `|` escaped, so that it does not split the cell.
fn markdown_cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// Whether two numbers agree to a relative `tolerance` of the larger.
fn agree(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance * a.abs().max(b.abs()).max(1e-300)
}

fn yes(ok: bool) -> String {
    if ok { "yes" } else { "**no**" }.into()
}

impl Report {
    fn compute(dir: &Path, read: &mut Reader) -> Result<Report, Failure> {
        let model = super::find_model(MODEL)?;
        let info = model.info();
        let index = |name: &str| info.parameter_index(name).map_err(Failure::runtime);
        let base = info.defaults();
        let at = |changes: &[(usize, f64)]| {
            let mut p = base.clone();
            for &(i, v) in changes {
                p[i] = v;
            }
            p
        };
        let (eps, beta) = (index("eps")?, index("beta")?);
        let b = paper::BASELINE;
        let mut sections = vec![inputs(info)?];
        let mut summary = Vec::new();

        // The critical slosh mass fraction: the first branch point of the trivial state in ε.
        let field = ModelField::new(model);
        let branch = EquilibriumContinuation {
            field: &field,
            parameters: at(&[(eps, 0.05)]),
            index: eps,
        }
        .run(
            &vec![0.0; info.ny()],
            &ContinuationOptions {
                min: 0.05,
                max: 0.6,
                ..Default::default()
            },
        )
        .map_err(|e| Failure::runtime(format!("the continuation in eps failed: {e}")))?;
        let bp = branch
            .special_points
            .iter()
            .find(|s| s.kind == SpecialKind::BP)
            .ok_or_else(|| Failure::runtime("no branch point in eps in [0.05, 0.6]"))?;
        let critical = bp.point.parameter;
        let closed = b.kbar / (b.kbar + b.lambda * b.beta);
        summary.push(format!(
            "critical slosh mass fraction {} (S = 0: {}; the paper: {})",
            shown(critical),
            shown(closed),
            paper::CRITICAL_SLOSH_MASS_FRACTION
        ));
        sections.push(Section {
            title: "The critical slosh mass fraction".into(),
            text: vec![
                "The trivial steady state, followed in ε from 0.05 with the other parameters at \
                 the baseline of Section 3.1, loses stability at a branch point (a pitchfork: \
                 the tumbled steady states φ = −θ branch off). S = 0 in eq. (20) gives the \
                 closed form ε* = k̄/(k̄ + λβ)."
                    .into(),
                format!(
                    "The paper's {} is ours truncated to three digits (rounded, it would be {:.3}).",
                    paper::CRITICAL_SLOSH_MASS_FRACTION,
                    critical
                ),
            ],
            table: vec![
                vec!["".into(), "ε*".into(), "against the computed value".into()],
                vec!["computed (branch point)".into(), shown(critical), "".into()],
                vec![
                    "closed form k̄/(k̄ + λβ)".into(),
                    shown(closed),
                    if agree(critical, closed, 1e-9) {
                        format!(
                            "equal to 1e-9 (they differ by {:.1e})",
                            (critical - closed).abs()
                        )
                    } else {
                        format!("**differs** by {:.1e}", (critical - closed).abs())
                    },
                ],
                vec![
                    "the paper".into(),
                    paper::CRITICAL_SLOSH_MASS_FRACTION.to_string(),
                    if (critical * 1e3).floor() / 1e3 == paper::CRITICAL_SLOSH_MASS_FRACTION {
                        "ours truncated to three digits".into()
                    } else {
                        "**not** ours to three digits".into()
                    },
                ],
            ],
            figures: vec!["critical.svg"],
        });

        // The eigenvalues at the baseline and below the critical fraction.
        let mut table = vec![vec![
            "ε".into(),
            "eigenvalues of the linearized model (eqs. 22–25, five states)".into(),
            "S (eq. 20)".into(),
            "stable".into(),
        ]];
        for value in [0.1, b.eps] {
            let p = at(&[(eps, value)]);
            let poles = linearize(model, &p, &vec![0.0; info.ny()])
                .map_err(Failure::runtime)?
                .reduced()
                .poles()
                .map_err(Failure::runtime)?;
            let s = paper::stability_factor(&Parameters { eps: value, ..b });
            let stable = poles.iter().all(|z| z.re < 0.0);
            table.push(vec![
                shown(value),
                shown_complexes(&poles).join(", "),
                shown(s),
                if stable { "yes" } else { "no" }.into(),
            ]);
            if value == b.eps {
                let unstable: Vec<String> = poles
                    .iter()
                    .filter(|z| z.re > 0.0)
                    .map(shown_complex)
                    .collect();
                summary.push(format!(
                    "baseline (eps = 0.3): unstable eigenvalue {} (S = {})",
                    unstable.join(", "),
                    shown(s)
                ));
            }
        }
        sections.push(Section {
            title: "Eigenvalues of the trivial steady state".into(),
            text: vec![
                "At the baseline (ε = 0.3 > ε*) one real eigenvalue is positive: the static \
                 (divergent) instability of Fig. 5; at ε = 0.1 all are in the left half-plane. \
                 The paper states the stability, not the eigenvalues."
                    .into(),
            ],
            table,
            ..Default::default()
        });

        // Figs. 3 and 4: every boundary point lies on S = 0.
        for (name, title, x, y, family) in [
            (
                "fig3",
                "Fig. 3: stability boundaries in (ε, β)",
                "eps",
                "beta",
                "kbar",
            ),
            (
                "fig4",
                "Fig. 4: stability boundaries in (k̄, λ)",
                "kbar",
                "lambda",
                "eps",
            ),
        ] {
            let csv = Csv::read(&dir.join(format!("{name}.csv")), read)?;
            let (cf, cx, cy) = (csv.column("family")?, csv.column(x)?, csv.column(y)?);
            let mut table = vec![vec![
                "curve".into(),
                "points".into(),
                "max |S| on the curve".into(),
                "on S = 0 (1e-9)".into(),
            ]];
            let mut families: Vec<String> = csv.rows.iter().map(|r| r[cf].clone()).collect();
            families.dedup();
            for f in &families {
                let value: f64 = f
                    .split_once('=')
                    .and_then(|(_, v)| v.parse().ok())
                    .unwrap_or(f64::NAN);
                let mut worst: f64 = 0.0;
                let mut count = 0;
                for row in csv.rows.iter().filter(|r| &r[cf] == f) {
                    let mut q = Parameters { ..b };
                    for (which, v) in [
                        (x, Csv::number(row, cx)),
                        (y, Csv::number(row, cy)),
                        (family, value),
                    ] {
                        match which {
                            "eps" => q.eps = v,
                            "beta" => q.beta = v,
                            "kbar" => q.kbar = v,
                            _ => q.lambda = v,
                        }
                    }
                    worst = worst.max(paper::stability_factor(&q).abs());
                    count += 1;
                }
                table.push(vec![
                    f.split_once('=')
                        .map_or(f.clone(), |(n, v)| format!("{}={v}", plot::symbol(n))),
                    count.to_string(),
                    format!("{worst:.1e}"),
                    yes(worst < 1e-9),
                ]);
            }
            let mut text = vec![format!(
                "One branch-point curve per {}, traced by two-parameter continuation from the \
                 branch point of a sweep in {}. Every point is checked against the closed \
                 form S = 0 of eq. (20).",
                if family == "kbar" { "k̄" } else { "ε" },
                if x == "eps" { "ε" } else { "k̄" }
            )];
            if name == "fig3" {
                // The point the paper marks: k̄ = 10, β = 1.5, where ε = 0.253.
                let rows: Vec<(f64, f64)> = csv
                    .rows
                    .iter()
                    .filter(|r| r[cf] == "kbar=10")
                    .map(|r| (Csv::number(r, cx), Csv::number(r, cy)))
                    .collect();
                let marked = rows.windows(2).find_map(|w| {
                    let ((e0, b0), (e1, b1)) = (w[0], w[1]);
                    ((b0 - 1.5) * (b1 - 1.5) <= 0.0 && b0 != b1)
                        .then(|| e0 + (e1 - e0) * (1.5 - b0) / (b1 - b0))
                });
                if let Some(e) = marked {
                    text.push(format!(
                        "The point the paper marks (k̄ = 10, β = 1.5, ε = 0.253): the curve \
                         for k̄ = 10 passes β = 1.5 at ε = {} (linear interpolation between \
                         curve points; the closed form gives {}, {:.1e} away).",
                        shown(e),
                        shown(closed),
                        (e - closed).abs()
                    ));
                }
            }
            sections.push(Section {
                title: title.into(),
                text,
                table,
                figures: vec![if name == "fig3" {
                    "fig3.svg"
                } else {
                    "fig4.svg"
                }],
            });
        }

        // Fig. 5: the divergent pitch response at ε = 0.3 settles near the tumbled state.
        let mut table = vec![vec![
            "ε".into(),
            "θ(100)".into(),
            "tumbled steady state θ*".into(),
            "closed form sin θ/θ = k̄(1 − ε)/(ελβ)".into(),
        ]];
        for value in [0.1, 0.3] {
            let p = at(&[(eps, value)]);
            let mut y0 = vec![0.0; info.ny()];
            y0[info.state_index("theta").map_err(Failure::runtime)?] = 1e-3;
            let run = simulate(
                model,
                &p,
                &y0,
                &SimulationOptions {
                    t_end: 100.0,
                    output: Output::Every(0.1),
                    ..Default::default()
                },
            )
            .map_err(Failure::runtime)?;
            if let slosh_model::SimulationEnd::Failed { reason, .. } = &run.end {
                return Err(Failure::runtime(format!(
                    "the Fig. 5 run at ε = {value}: {reason}"
                )));
            }
            let theta = info.state_index("theta").map_err(Failure::runtime)?;
            let last = run.states.last().map_or(f64::NAN, |y| y[theta]);
            let tumbled = paper::tumbled_pitch(value, b.kbar, b.lambda, b.beta);
            let found = match tumbled {
                Some(_) => steady_state(model, &p, run.states.last().map_or(&y0, |y| y))
                    .ok()
                    .map(|(y, _)| y[theta]),
                None => None,
            };
            table.push(vec![
                shown(value),
                shown(last),
                found.map_or("none (S > 0)".into(), shown),
                tumbled.map_or("none".into(), shown),
            ]);
        }
        sections.push(Section {
            title: "Fig. 5: time responses".into(),
            text: vec![
                "θ(0) = 10⁻³, all else zero, 100 s. Below ε* the disturbance dies out; above it \
                 the pitch diverges and oscillates about the tumbled steady state, found here by \
                 Newton's method from the last simulated state and checked against its closed \
                 form. The paper notes the settled value itself is beyond the pendulum model."
                    .into(),
            ],
            table,
            figures: vec!["fig5.svg"],
        });

        // Eqs. (27)–(29): the computed polynomials beside the printed ones.
        let printed = paper::transfer_functions_as_printed(&b);
        let corrected = paper::transfer_functions_corrected(&b);
        let p = base.clone();
        let ss = linearize(model, &p, &vec![0.0; info.ny()])
            .map_err(Failure::runtime)?
            .reduced();
        let tf = |input: &str, output: &str| {
            let i = info.parameter_index(input).map_err(Failure::runtime)?;
            let o = info.state_index(output).map_err(Failure::runtime)?;
            ss.transfer_function(i, o)
                .map_err(Failure::runtime)?
                .map(|g| g.scaled(b.rho * b.rho))
                .ok_or_else(|| Failure::runtime(format!("{output} is decoupled from {input}")))
        };
        let (gz, gtheta) = (tf("Fz", "z_dot")?, tf("Mbar", "theta")?);
        let mut table = vec![vec![
            "polynomial".into(),
            "power".into(),
            "computed".into(),
            "printed".into(),
            "corrected".into(),
            "printed agrees (1e-9)".into(),
        ]];
        let mut misprints = 0;
        for (name, ours, theirs, right) in [
            ("N_z (27)", &gz.numerator, &printed.n_z, &corrected.n_z),
            (
                "N_θ (28)",
                &gtheta.numerator,
                &printed.n_theta,
                &corrected.n_theta,
            ),
            ("D (29)", &gz.denominator, &printed.d, &corrected.d),
        ] {
            // The polynomials are highest power first; a shorter one is padded at the top.
            let degree = ours.len().max(theirs.len()) - 1;
            let pad = |v: &Vec<f64>, k: usize| {
                let offset = degree + 1 - v.len();
                k.checked_sub(offset).map_or(0.0, |j| v[j])
            };
            for k in 0..=degree {
                let (a, c, r) = (pad(ours, k), pad(theirs, k), pad(right, k));
                let ok = agree(a, c, 1e-9);
                misprints += usize::from(!ok);
                table.push(vec![
                    name.into(),
                    plot::unit_text(&format!("s^{}", degree - k)),
                    shown(a),
                    shown(c),
                    if agree(a, r, 1e-9) {
                        shown(r)
                    } else {
                        format!("**{}** (not ours)", shown(r))
                    },
                    if ok {
                        "yes".into()
                    } else {
                        "**misprint** (below)".into()
                    },
                ]);
            }
        }
        summary.push(format!(
            "transfer functions (27)-(29) at the baseline: {misprints} printed coefficients differ from the derived ones"
        ));
        sections.push(Section {
            title: "Transfer functions (26)–(29)".into(),
            text: vec![
                "G_z = N_z/D (input F̄_z, output ż) and G_θ = N_θ/D (input M̄, output θ) of the \
                 model linearized at the trim (21), D led by ρ² as printed, at the baseline. \
                 The printed column evaluates eqs. (27)–(29) as printed, the corrected column \
                 the same with the four misprints below corrected. Where print and computation \
                 differ, the print is wrong: the corrected forms equal a symbolic solution of \
                 eqs. (22), (24), (25), which the tests check at random parameters."
                    .into(),
            ],
            table,
            ..Default::default()
        });
        let mut table = vec![vec![
            "polynomial".into(),
            "power".into(),
            "as printed".into(),
            "corrected".into(),
        ]];
        for m in &paper::MISPRINTS {
            table.push(vec![
                m.polynomial.into(),
                plot::unit_text(&format!("s^{}", m.power)),
                m.printed.into(),
                m.correct.into(),
            ]);
        }
        sections.push(Section {
            title: "The misprints of (27) and (29)".into(),
            text: vec![format!(
                "With E = ε/(1 − ε) and S = k̄ − Eλβ (eq. 20). In (27) the s³ and s² errors are one \
                 term misplaced: E c_φ(1 − β)² − E c_φ(1 − β) = −E c_φβ(1 − β); in (29) the λ-part \
                 of the s³ coefficient is λ(ρ² + εβ²)/(1 − ε) = λ(ρ² + Eβ²) + Eλρ², and the s¹ \
                 coefficient has no c_φ in its last term. The derivation and its tests: {}.",
                docs_link(dir, "paper-notes.md")
            )],
            table,
            ..Default::default()
        });

        // Figs. 6 and 7: the one pole that crosses does so at s = 0, where S = 0.
        let mut table = vec![vec![
            "figure".into(),
            "varied".into(),
            "crossing (computed)".into(),
            "pole there".into(),
            "S = 0 (closed form)".into(),
            "agree (1e-8)".into(),
        ]];
        for (figure, i, to, closed) in [
            ("Fig. 6", eps, 2.0 * b.eps, closed),
            (
                "Fig. 7",
                beta,
                2.0 * b.beta,
                b.kbar * (1.0 - b.eps) / (b.eps * b.lambda),
            ),
        ] {
            let values: Vec<f64> = (0..241).map(|k| to * k as f64 / 240.0).collect();
            let input = info.parameter_index("Mbar").map_err(Failure::runtime)?;
            let output = info.state_index("theta").map_err(Failure::runtime)?;
            let locus = root_locus(
                model,
                &base,
                i,
                &values,
                (input, output),
                &vec![0.0; info.ny()],
            )
            .map_err(Failure::runtime)?;
            // A crossing pole is noise where it is 1e-12 of the poles' scale.
            let scale = locus.pole_scale();
            for (value, z) in &locus.crossings {
                table.push(vec![
                    figure.into(),
                    plot::symbol(info.parameters[i].name),
                    shown(*value),
                    crate::numbers::shown_complex_beside(z, scale),
                    shown(closed),
                    yes(agree(*value, closed, 1e-8)),
                ]);
            }
        }
        sections.push(Section {
            title: "Figs. 6 and 7: root loci of G_θ".into(),
            text: vec![
                "Poles (roots of D, solid) and zeros (roots of N_θ, dashed) as ε, then β, goes \
                 from zero (open circles) to twice its baseline value. One real pole crosses \
                 into the right half-plane, at the origin, where S = 0: ε* = k̄/(k̄ + λβ) and \
                 β* = k̄(1 − ε)/(ελ)."
                    .into(),
            ],
            table,
            figures: vec!["fig6.svg", "fig7.svg"],
        });
        sections.push(beyond(model, &base, eps, beta, dir, read, &mut summary)?);
        Ok(Report { sections, summary })
    }

    fn markdown(&self) -> String {
        let mut out = String::from(
            "# The paper, reproduced\n\nNickkawde, Harish, Ananthkrishnan, *Stability analysis of \
             a multibody system model for coupled slosh–vehicle dynamics*, recomputed by \
             `slosh reproduce` from the Lagrangian (4) of the model `slosh_vehicle`. The data of \
             every figure is in the CSV file of the same name.\n",
        );
        for s in &self.sections {
            let _ = write!(out, "\n## {}\n\n", s.title);
            for p in &s.text {
                let _ = write!(out, "{p}\n\n");
            }
            if let Some((header, rows)) = s.table.split_first() {
                let line = |row: &[String]| {
                    let cells: Vec<String> = row.iter().map(|c| markdown_cell(c)).collect();
                    format!("| {} |\n", cells.join(" | "))
                };
                out.push_str(&line(header));
                let _ = writeln!(out, "|{}", " --- |".repeat(header.len()));
                for row in rows {
                    out.push_str(&line(row));
                }
                out.push('\n');
            }
            for figure in &s.figures {
                let _ = write!(out, "![{figure}]({figure})\n\n");
            }
        }
        out
    }

    /// The same report as one HTML file, the SVG figures inline.
    fn html(&self, dir: &Path, read: &mut Reader) -> Result<String, Failure> {
        let escape = |s: &str| {
            s.replace('&', "&amp;")
                .replace('<', "&lt;")
                .replace('>', "&gt;")
        };
        // `**x**` marks a failed check or a misprint.
        let cell = |s: &str| match s.strip_prefix("**").and_then(|r| r.split_once("**")) {
            Some((strong, rest)) => format!("<strong>{}</strong>{}", escape(strong), escape(rest)),
            None => escape(s),
        };
        let mut out = String::from(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
             <title>The paper, reproduced</title><style>body{font-family:sans-serif;\
             max-width:60em;margin:2em auto;line-height:1.45}table{border-collapse:collapse}\
             td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left}\
             strong{color:#b00}svg{max-width:100%;height:auto}</style></head><body>\n\
             <h1>The paper, reproduced</h1>\n<p>Nickkawde, Harish, Ananthkrishnan, <em>Stability \
             analysis of a multibody system model for coupled slosh–vehicle dynamics</em>, \
             recomputed by <code>slosh reproduce</code> from the Lagrangian (4) of the model \
             <code>slosh_vehicle</code>.</p>\n",
        );
        for s in &self.sections {
            let _ = writeln!(out, "<h2>{}</h2>", escape(&s.title));
            for p in &s.text {
                let _ = writeln!(out, "<p>{}</p>", html_links(&escape(p)));
            }
            if let Some((header, rows)) = s.table.split_first() {
                out.push_str("<table><tr>");
                for h in header {
                    let _ = write!(out, "<th>{}</th>", escape(h));
                }
                out.push_str("</tr>\n");
                for row in rows {
                    out.push_str("<tr>");
                    for c in row {
                        let _ = write!(out, "<td>{}</td>", cell(c));
                    }
                    out.push_str("</tr>\n");
                }
                out.push_str("</table>\n");
            }
            for figure in &s.figures {
                let svg = read(&dir.join(figure))?;
                let _ = writeln!(out, "<figure>{svg}</figure>");
            }
        }
        out.push_str("</body></html>\n");
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_notes_are_linked_from_inside_the_repository() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let link = "[docs/paper-notes.md](../docs/paper-notes.md)";
        assert_eq!(docs_link(&root.join("paper"), "paper-notes.md"), link);
        assert_eq!(docs_link(&root.join("a/../paper"), "paper-notes.md"), link);
        assert_eq!(
            docs_link(&root.join("results/paper"), "paper-notes.md"),
            "[docs/paper-notes.md](../../docs/paper-notes.md)"
        );
        let outside = std::env::temp_dir().join("elsewhere");
        assert_eq!(
            docs_link(&outside, "paper-notes.md"),
            "docs/paper-notes.md in the slosh repository"
        );
    }

    #[test]
    fn markdown_links_become_html_links() {
        assert_eq!(
            html_links("see [notes](../docs/n.md), [x] and a](b)"),
            "see <a href=\"../docs/n.md\">notes</a>, [x] and a](b)"
        );
    }
}
