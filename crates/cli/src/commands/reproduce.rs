//! `slosh reproduce --out DIR`: every result of the paper, recomputed. The figures and their
//! data come from the job `examples/paper.toml`; the report puts the numbers that the paper
//! states beside ours, each with an independent check (a closed form or the printed formula).

use crate::output::{self, number};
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
    for target in [0.92, 0.95] {
        let row = rows
            .iter()
            .min_by(|a, b| {
                (Csv::number(a, c_eps) - target)
                    .abs()
                    .total_cmp(&(Csv::number(b, c_eps) - target).abs())
            })
            .expect("rows exist");
        let (e, period, amplitude) = (
            Csv::number(row, c_eps),
            Csv::number(row, c_period),
            Csv::number(row, c_amplitude),
        );
        let mut p = base.to_vec();
        p[eps] = e;
        p[beta] = -0.5;
        let mut y0 = vec![0.0; info.ny()];
        y0[theta] = 0.1;
        // Long enough for the slowest multiplier (≈ 0.997 per period) to settle the orbit,
        // then two more periods sampled finely.
        let settle = |y0: &[f64], t_end: f64, output: Output| {
            simulate(
                model,
                &p,
                y0,
                &SimulationOptions {
                    t_end,
                    output,
                    rtol: 1e-11,
                    atol: 1e-13,
                    ..Default::default()
                },
            )
            .map_err(|m| Failure::runtime(format!("the simulation at eps={e}: {m}")))
        };
        let settled = settle(&y0, 3000.0, Output::Steps)?;
        let end = settled.states.last().cloned().unwrap_or_default();
        let run = settle(&end, 2.2 * period, Output::Every(period / 4000.0))?;
        // The last period: between the last two upward crossings of θ = 0.
        let crossings: Vec<f64> = run
            .times
            .windows(2)
            .zip(run.states.windows(2))
            .filter(|(_, y)| y[0][theta] < 0.0 && y[1][theta] >= 0.0)
            .map(|(t, y)| t[0] + (t[1] - t[0]) * -y[0][theta] / (y[1][theta] - y[0][theta]))
            .collect();
        let (simulated_period, simulated_amplitude) = match crossings.as_slice() {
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
        };
        let ok =
            agree(period, simulated_period, 1e-6) && agree(amplitude, simulated_amplitude, 1e-6);
        all &= ok;
        table.push(vec![
            number(e),
            number(period),
            number(simulated_period),
            number(amplitude),
            number(simulated_amplitude),
            yes(ok),
        ]);
    }
    summary.push(format!(
        "beyond the paper: for beta = -0.5 a Hopf point at eps = {}, stable cycles beyond it; a \
         long simulation {} them",
        number(hopf),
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
        let mut sections = Vec::new();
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
            number(critical),
            number(closed),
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
                vec!["".into(), "ε*".into(), "agrees (1e-9)".into()],
                vec!["computed (branch point)".into(), number(critical), "".into()],
                vec![
                    "closed form k̄/(k̄ + λβ)".into(),
                    number(closed),
                    yes(agree(critical, closed, 1e-9)),
                ],
                vec![
                    "the paper".into(),
                    paper::CRITICAL_SLOSH_MASS_FRACTION.to_string(),
                    yes((critical - paper::CRITICAL_SLOSH_MASS_FRACTION).abs() < 1e-3),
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
                number(value),
                poles
                    .iter()
                    .map(output::complex)
                    .collect::<Vec<_>>()
                    .join(", "),
                number(s),
                if stable { "yes" } else { "no" }.into(),
            ]);
            if value == b.eps {
                let unstable: Vec<String> = poles
                    .iter()
                    .filter(|z| z.re > 0.0)
                    .map(output::complex)
                    .collect();
                summary.push(format!(
                    "baseline (eps = 0.3): unstable eigenvalue {} (S = {})",
                    unstable.join(", "),
                    number(s)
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
                         curve points; the exact value is {}).",
                        number(e),
                        number(closed)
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
                number(value),
                number(last),
                found.map_or("none (S > 0)".into(), number),
                tumbled.map_or("none".into(), number),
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
            "agree (1e-9)".into(),
        ]];
        let mut misprints = 0;
        for (name, ours, theirs) in [
            ("N_z (27)", &gz.numerator, &printed.n_z),
            ("N_θ (28)", &gtheta.numerator, &printed.n_theta),
            ("D (29)", &gz.denominator, &printed.d),
        ] {
            // The polynomials are highest power first; a shorter one is padded at the top.
            let degree = ours.len().max(theirs.len()) - 1;
            let pad = |v: &Vec<f64>, k: usize| {
                let offset = degree + 1 - v.len();
                k.checked_sub(offset).map_or(0.0, |j| v[j])
            };
            for k in 0..=degree {
                let (a, c) = (pad(ours, k), pad(theirs, k));
                let ok = agree(a, c, 1e-9);
                misprints += usize::from(!ok);
                table.push(vec![
                    name.into(),
                    format!("s^{}", degree - k),
                    number(a),
                    number(c),
                    if ok {
                        "yes".into()
                    } else {
                        "**misprint** (paper-notes.md)".into()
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
                 The printed column evaluates eqs. (27)–(29) as printed. Where they differ, \
                 the print is wrong: docs/paper-notes.md gives the corrected forms, which the \
                 tests check against a symbolic solution of eqs. (22)–(25) at random parameters."
                    .into(),
            ],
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
            for (value, z) in &locus.crossings {
                table.push(vec![
                    figure.into(),
                    plot::symbol(info.parameters[i].name),
                    number(*value),
                    output::complex(z),
                    number(closed),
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
                let _ = writeln!(out, "| {} |", header.join(" | "));
                let _ = writeln!(out, "|{}", " --- |".repeat(header.len()));
                for row in rows {
                    let _ = writeln!(out, "| {} |", row.join(" | "));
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
                let _ = writeln!(out, "<p>{}</p>", escape(p));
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
