//! `slosh cycles MODEL --vary P`: the periodic orbits born at Hopf points (or continued from a
//! given orbit), with their periods, amplitudes, Floquet multipliers, stability and
//! bifurcations.

use crate::files::{FileId, Files};
use crate::output::{self, Format};
use crate::plot::{self, Curve, Figure, Line, Marker, Plot, Shape};
use crate::{Failure, Io};
use bifurcation::{
    Branch, ContinuationOptions, CycleContinuation, CycleEnd, CycleOptions, CyclePoint,
    CycleSpecialPoint, Cycles, EquilibriumContinuation, Orbit, SpecialKind, Stability,
};
use serde_json::{Map, Value, json};
use slosh_model::{ModelField, ModelInfo};

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Model name (see `slosh models`) or spec file.
    name: String,
    /// The parameter to vary.
    #[arg(long)]
    vary: String,
    /// Start value of the varied parameter (of the equilibria searched for Hopf points, or of
    /// the orbit given with --from-orbit).
    #[arg(long, allow_hyphen_values = true)]
    from: f64,
    /// End value of the varied parameter: cycles are followed within [from, to].
    #[arg(long, allow_hyphen_values = true)]
    to: f64,
    #[command(flatten)]
    parameters: super::ParameterArgs,
    /// Initial guess of the equilibrium at --from `name=value,...` (unlisted states are 0).
    #[arg(long, value_name = "NAME=VALUE,...")]
    guess: Vec<String>,
    /// Start from an orbit instead of the Hopf points: a CSV file with a column `t` and one per
    /// state (as `slosh simulate --format csv` writes); its last period is taken, at --from.
    #[arg(long, value_name = "FILE.csv")]
    from_orbit: Option<std::path::PathBuf>,
    /// Mesh intervals of the collocation (AUTO's NTST).
    #[arg(long, default_value_t = 40, value_parser = super::count)]
    ntst: usize,
    /// Collocation points per interval (AUTO's NCOL), 2 to 7.
    #[arg(long, default_value_t = 4, value_parser = super::count)]
    ncol: usize,
    /// A branch ends where the period exceeds this (the cycles approach a homoclinic orbit).
    #[arg(long, allow_hyphen_values = true, default_value = "1e4")]
    max_period: f64,
    /// At the first period doubling (PD) of each branch, also follow the doubled cycles
    /// (once: the doubled branch's own period doublings are reported, not followed).
    #[arg(long)]
    period_doubling: bool,
    /// Follow the first fold (`lpc`) or period doubling (`pd`) of each cycle branch in two
    /// parameters, --vary and --second, both ways from where it was found; the output (and
    /// --plot) is then the curve, the first parameter kept within [--from, --to].
    #[arg(long, value_enum, requires = "second")]
    curve: Option<super::cycle_curves::CurveKind>,
    /// The second parameter of --curve and its range, `NAME=LO:HI` (negative bounds work as
    /// written: `beta=-1:0`).
    #[arg(long, value_name = "NAME=LO:HI", allow_hyphen_values = true)]
    second: Option<String>,
    #[command(flatten)]
    steps: super::Steps,
    /// Include every cycle's orbit (mesh times and states) in the JSON output.
    #[arg(long)]
    orbits: bool,
    /// The state drawn by the plots (default: the one that varies most).
    #[arg(long, value_name = "STATE")]
    plot_state: Option<String>,
    /// Draw the bifurcation diagram (equilibria, and each cycle's minimum and maximum of the
    /// state; stable solid, unstable dashed) to FILE.svg or FILE.png.
    #[command(flatten)]
    plot: super::PlotArgs,
    /// Draw orbits along each branch in the plane of two states (the plotted one and its
    /// neighbour) to FILE.svg or FILE.png.
    #[arg(long, value_name = "FILE.svg|png")]
    plot_orbits: Vec<std::path::PathBuf>,
    /// Draw the Floquet multipliers of every cycle with the unit circle to FILE.svg or FILE.png.
    #[arg(long, value_name = "FILE.svg|png")]
    plot_multipliers: Vec<std::path::PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Write the output to this file instead of the terminal.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

/// A checked `cycles`: everything known before the continuation runs.
pub struct Plan {
    model: &'static dyn slosh_model::Model,
    index: usize,
    parameters: Vec<f64>,
    guess: Vec<f64>,
    orbit: Option<Orbit>,
    equilibria: ContinuationOptions,
    cycles: CycleOptions,
    plotted: Option<usize>,
    curve: Option<super::cycle_curves::Request>,
    figures: [super::Figures; 3],
    out: Option<FileId>,
}

impl Plan {
    /// The varied parameter.
    pub fn index(&self) -> usize {
        self.index
    }
}

pub fn plan(args: &Args, files: &mut Files) -> Result<Plan, Failure> {
    let model = super::find_model(&args.name)?;
    let info = model.info();
    let index = super::varied(info, &args.vary, [args.from, args.to])?;
    args.parameters.refuse_varied(info, &[index], "--vary")?;
    let mut parameters = super::parameters(model, &args.parameters)?;
    if args.from == args.to {
        return Err(Failure::input("--from and --to are equal: nothing to continue").at("--from"));
    }
    parameters[index] = args.from;
    let guess = super::state(info, "--guess", &args.guess)?;
    let curve =
        super::cycle_curves::request(info, args.curve, args.second.as_deref(), index, &parameters)?;
    if args.from_orbit.is_some() && !args.guess.is_empty() {
        return Err(Failure::input(
            "--guess is the equilibrium searched for Hopf points; with --from-orbit the orbit \
             is the start: give one of them",
        )
        .at("--guess"));
    }
    let span = (args.to - args.from).abs();
    // The equilibria searched for Hopf points take their own steps: --step and --max-step are
    // the cycles' (in another norm), and longer ones would step over a Hopf point.
    let steps = super::steps::Steps {
        step: None,
        max_step: None,
        max_points: args.steps.max_points,
    }
    .resolve(span / 25.0, info.ny())?;
    let direction = (args.to - args.from).signum();
    let (min, max) = (args.from.min(args.to), args.from.max(args.to));
    let equilibria = ContinuationOptions {
        initial_step: direction * steps.first,
        min_step: steps.min,
        max_step: steps.max,
        min,
        max,
        max_points: steps.max_points,
        ..Default::default()
    };
    // A cycle's step measures the orbit (its L² norm) with the parameter and the period, so
    // it is not a fraction of the parameter's range: at least 0.25 by default, and a first
    // cycle of amplitude 0.01 from a Hopf point.
    let cycle_steps = args.steps.resolve((span / 25.0).max(0.25), info.ny())?;
    let first = args.steps.step.unwrap_or(cycle_steps.first.min(0.01));
    let cycles = CycleOptions {
        ntst: args.ntst,
        ncol: args.ncol,
        initial_step: direction * first,
        min_step: cycle_steps.min.min(first),
        max_step: cycle_steps.max,
        min,
        max,
        max_points: steps.max_points,
        max_period: args.max_period,
        ..Default::default()
    };
    cycles.check().map_err(|m| {
        let option = if m.contains("NCOL") {
            "--ncol"
        } else if m.contains("NTST") {
            "--ntst"
        } else if m.contains("period") {
            "--max-period"
        } else {
            "--step"
        };
        Failure::input(m).at(option)
    })?;
    if args.orbits && args.format != Format::Json {
        return Err(Failure::input(
            "--orbits adds every cycle's orbit to the JSON output: give --format json too",
        )
        .at("--orbits"));
    }
    let plotted = match &args.plot_state {
        Some(name) => Some(
            info.state_index(name)
                .map_err(|e| Failure::input(e).at("--plot-state"))?,
        ),
        None => None,
    };
    let any_plot = !(args.plot.plot.is_empty()
        && args.plot_orbits.is_empty()
        && args.plot_multipliers.is_empty());
    if plotted.is_some() && !any_plot {
        return Err(Failure::input(
            "--plot-state picks what the plots draw: give --plot, --plot-orbits or \
             --plot-multipliers too",
        )
        .at("--plot-state"));
    }
    let stage = |files: &mut Files, paths: &[std::path::PathBuf], option: &str| {
        paths
            .iter()
            .map(|path| {
                let format = plot::image_format(path, option)?;
                Ok((files.stage(path, option)?, format))
            })
            .collect::<Result<super::Figures, Failure>>()
    };
    let figures = [
        args.plot.stage(files)?,
        stage(files, &args.plot_orbits, "--plot-orbits")?,
        stage(files, &args.plot_multipliers, "--plot-multipliers")?,
    ];
    let orbit = match &args.from_orbit {
        Some(path) => Some(super::orbit_file::read(path, info, "--from-orbit")?),
        None => None,
    };
    Ok(Plan {
        model,
        index,
        parameters,
        guess,
        orbit,
        equilibria,
        cycles,
        plotted,
        curve,
        figures,
        out: output::stage_out(files, &args.out)?,
    })
}

/// A branch of cycles and where it was started.
pub struct Started {
    pub origin: String,
    pub cycles: Cycles,
}

/// How a branch of cycles ended before its bound: Err where it stopped short (a point
/// limit, a failure, cycles the mesh no longer resolves: the run is partial), Ok with a note
/// where the branch itself ends (at a Hopf point, or at a homoclinic orbit).
fn ending(
    name: &str,
    k: usize,
    cycles: &Cycles,
    options: &CycleOptions,
) -> Result<Option<String>, String> {
    let last = || output::number(cycles.points.last().map_or(f64::NAN, |p| p.parameter));
    match &cycles.end {
        CycleEnd::Bound(_) => Ok(None),
        CycleEnd::PointLimit => Err(format!(
            "cycle branch {k} stopped at the point limit ({} cycles) at {name}={}, before the \
             bound: raise --max-points or --max-step",
            options.max_points,
            last()
        )),
        CycleEnd::PeriodUnbounded { parameter, period } => Ok(Some(format!(
            "cycle branch {k} ends at {name}={} where the period {} exceeds --max-period {}: \
             the cycles approach a homoclinic orbit (or a very slow cycle) there",
            output::number(*parameter),
            output::number(*period),
            output::number(options.max_period)
        ))),
        CycleEnd::HopfPoint { parameter } => Ok(Some(format!(
            "cycle branch {k} ends at {name}={}, where its cycles shrink to the equilibrium: a \
             Hopf point",
            output::number(*parameter)
        ))),
        CycleEnd::Unresolved {
            parameter, reason, ..
        } => Err(format!(
            "cycle branch {k} stopped at {name}={}: {reason}",
            output::number(*parameter)
        )),
        CycleEnd::Failed {
            parameter, reason, ..
        } => Err(format!(
            "cycle branch {k} stopped at {name}={}: {reason}; try a smaller --max-step or a \
             finer mesh (--ntst)",
            output::number(*parameter)
        )),
    }
}

pub fn run(args: &Args, io: &mut Io) -> Result<(), Failure> {
    let plan = plan(args, io.files)?;
    let info = plan.model.info();
    let field = ModelField::new(plan.model);
    let continuation = CycleContinuation {
        field: &field,
        parameters: plan.parameters.clone(),
        index: plan.index,
    };
    let mut notes = Vec::new();
    let mut equilibria = None;
    let mut started = Vec::new();
    let quiet = |_: &CyclePoint| {};
    match &plan.orbit {
        Some(orbit) => {
            let mut observer = quiet;
            let cycles = continuation
                .from_orbit(orbit, &plan.cycles, &mut observer)
                .map_err(|e| {
                    Failure::runtime(format!(
                        "cannot start from the orbit at {}={}: {e}",
                        args.vary,
                        output::number(args.from)
                    ))
                })?;
            started.push(Started {
                origin: format!(
                    "orbit of {}",
                    args.from_orbit
                        .as_ref()
                        .map_or(String::new(), |p| p.display().to_string())
                ),
                cycles,
            });
        }
        None => {
            let branch = EquilibriumContinuation {
                field: &field,
                parameters: plan.parameters.clone(),
                index: plan.index,
            }
            .run(&plan.guess, &plan.equilibria)
            .map_err(|e| {
                Failure::runtime(format!(
                    "cannot start the equilibria at {}={}: {}",
                    args.vary,
                    output::number(args.from),
                    super::continuation::start_failure(info, &e)
                ))
            })?;
            // Where the equilibria stopped short of --to, and why: Hopf points beyond are
            // not searched.
            let short = match &branch.termination {
                bifurcation::Termination::Bound(_) => None,
                bifurcation::Termination::PointLimit => Some(format!(
                    "the equilibria stopped at the point limit ({} points) at {}={}, before {}={}: \
                     Hopf points beyond are not searched (raise --max-points or --max-step)",
                    plan.equilibria.max_points,
                    args.vary,
                    output::number(branch.points.last().map_or(f64::NAN, |p| p.parameter)),
                    args.vary,
                    output::number(args.to)
                )),
                bifurcation::Termination::Failed {
                    parameter, reason, ..
                } => Some(format!(
                    "the equilibria stopped at {}={}: {reason}; Hopf points beyond are not \
                     searched",
                    args.vary,
                    output::number(*parameter)
                )),
            };
            let hopfs: Vec<_> = branch
                .special_points
                .iter()
                .filter(|s| s.kind == SpecialKind::HB)
                .cloned()
                .collect();
            if hopfs.is_empty() {
                return Err(Failure::runtime(match short {
                    Some(short) => format!("no Hopf point found: {short}"),
                    None => format!(
                        "no Hopf point on the equilibria from {name}={} to {name}={}: no \
                         cycles are born there (start from an orbit with --from-orbit)",
                        output::number(args.from),
                        output::number(args.to),
                        name = args.vary
                    ),
                }));
            }
            notes.extend(short);
            for hopf in &hopfs {
                let mut observer = quiet;
                let at = crate::numbers::shown(hopf.point.parameter);
                match continuation.from_hopf(hopf, &plan.cycles, &mut observer) {
                    Ok(cycles) => started.push(Started {
                        origin: format!("HB at {}={at}", args.vary),
                        cycles,
                    }),
                    Err(e) => notes.push(format!(
                        "no cycles from the Hopf point at {}={at}: {e}",
                        args.vary
                    )),
                }
            }
            equilibria = Some(branch);
        }
    }
    if args.period_doubling {
        let mut doubled = Vec::new();
        for (k, s) in started.iter().enumerate() {
            let Some(pd) = s
                .cycles
                .special_points
                .iter()
                .find(|p| p.kind == SpecialKind::PD)
            else {
                notes.push(format!(
                    "--period-doubling: cycle branch {} has no period doubling (PD)",
                    k + 1
                ));
                continue;
            };
            let mut observer = quiet;
            let options = CycleOptions {
                initial_step: plan.cycles.initial_step.abs(),
                ntst: 2 * plan.cycles.ntst,
                ..plan.cycles
            };
            match continuation.period_doubled(pd, &options, &mut observer) {
                Ok(cycles) => doubled.push(Started {
                    origin: format!(
                        "PD of branch {} at {}={}",
                        k + 1,
                        args.vary,
                        crate::numbers::shown(pd.point.parameter)
                    ),
                    cycles,
                }),
                Err(e) => notes.push(format!(
                    "cannot switch onto the doubled cycles at {}={}: {e}",
                    args.vary,
                    output::number(pd.point.parameter)
                )),
            }
        }
        started.extend(doubled);
    }
    let mut shortfalls = Vec::new();
    let mut ends = Vec::new();
    for (k, s) in started.iter().enumerate() {
        match ending(&args.vary, k + 1, &s.cycles, &plan.cycles) {
            Ok(note) => ends.extend(note),
            Err(short) => shortfalls.push(short),
        }
    }
    // From an orbit the run heads from --from to --to: a branch back at --from at its first
    // step turned at once.
    if plan.orbit.is_some()
        && let Some(first) = started.first()
        && let CycleEnd::Bound(at) = first.cycles.end
        && at == args.from
        && first.cycles.points.len() <= 2
    {
        shortfalls.push(format!(
            "the branch from the orbit turned back at its start and left the range at {}={}: \
             no cycles towards {} from it (the orbit's cycle is a fold, or the branch turns \
             there); start from another orbit, or set --to on the other side",
            args.vary,
            output::number(args.from),
            output::number(args.to)
        ));
    }
    let curves = plan.curve.map(|request| {
        let (traced, curve_notes) = super::cycle_curves::follow(
            &continuation,
            &started,
            &request,
            &plan.cycles,
            &args.vary,
        );
        let names = [plan.index, request.second].map(|i| info.parameters[i].name);
        let (curve_ends, short) = super::cycle_curves::endings(names, &traced);
        ends.extend(curve_ends);
        shortfalls.extend(short);
        shortfalls.extend(curve_notes);
        (request, traced)
    });
    // With no curve the branches are the output, marked partial by the notes.
    let curves = curves.filter(|(_, traced)| !traced.is_empty());
    shortfalls.extend(notes);
    if !crate::quiet() {
        for note in &ends {
            eprintln!("note: {note}");
        }
    }
    let state = plan.plotted.unwrap_or_else(|| {
        let states = started
            .iter()
            .flat_map(|s| s.cycles.points.iter().map(|p| p.amplitude.as_slice()));
        plot::widest_state(info.ny(), states)
    });
    let fixed = plot::fixed_text(info, &args.parameters.overrides(info)?);
    super::draw(io.files, &plan.figures[0], || {
        match &curves {
            Some((request, traced)) => {
                super::cycle_curves::diagram(info, [plan.index, request.second], traced)
            }
            None => diagram(info, plan.index, state, equilibria.as_ref(), &started),
        }
        .titled(&fixed)
    })?;
    super::draw(io.files, &plan.figures[1], || {
        orbits(info, state, &started).titled(&fixed)
    })?;
    super::draw(io.files, &plan.figures[2], || {
        multipliers(info, &started).titled(&fixed)
    })?;
    let partial = (!shortfalls.is_empty()).then(|| shortfalls.join("; "));
    let text = render(
        info,
        &plan,
        &started,
        curves.as_ref(),
        args,
        partial.as_deref(),
    );
    io.emit(plan.out, &text)?;
    Failure::unless_short(&shortfalls)
}

/// The line a cycle is drawn with: solid stable, dashed unstable, dotted neutral.
fn stability(p: &CyclePoint) -> Stability {
    if p.unstable > 0 {
        Stability::Unstable
    } else if p.neutral > 0 {
        Stability::Neutral
    } else {
        Stability::Stable
    }
}

fn diagram(
    info: &ModelInfo,
    index: usize,
    state: usize,
    equilibria: Option<&Branch>,
    started: &[Started],
) -> Plot {
    let parameter = &info.parameters[index];
    let symbol = plot::symbol(info.state_names[state]);
    let mut figure = Figure {
        title: format!(
            "{}: {}cycles (min and max of {symbol}; solid stable, dashed unstable)",
            info.name,
            if equilibria.is_some() {
                "equilibria and "
            } else {
                ""
            }
        ),
        x_label: plot::axis_label(parameter.name, parameter.unit),
        y_label: plot::states_label(info, &[state]),
        ..Default::default()
    };
    if let Some(branch) = equilibria {
        let points: Vec<((f64, f64), Stability)> = branch
            .points
            .iter()
            .map(|p| ((p.parameter, p.state[state]), p.stability))
            .collect();
        figure
            .curves
            .extend(plot::stability_runs(&points, 0, Some("equilibria".into())));
        figure.markers.extend(
            branch
                .special_points
                .iter()
                .filter(|s| s.kind != SpecialKind::EP)
                .map(|s| Marker {
                    at: (s.point.parameter, s.point.state[state]),
                    label: s.kind.to_string(),
                    shape: Shape::Dot,
                }),
        );
    }
    for (k, s) in started.iter().enumerate() {
        for (side, label) in [(0, Some(format!("cycles {}", k + 1))), (1, None)] {
            let points: Vec<((f64, f64), Stability)> = s
                .cycles
                .points
                .iter()
                .map(|p| {
                    let y = if side == 0 {
                        p.max[state]
                    } else {
                        p.min[state]
                    };
                    ((p.parameter, y), stability(p))
                })
                .collect();
            figure
                .curves
                .extend(plot::stability_runs(&points, k + 1, label));
        }
        figure
            .markers
            .extend(s.cycles.special_points.iter().map(|sp| Marker {
                at: (sp.point.parameter, sp.point.max[state]),
                label: sp.kind.to_string(),
                shape: Shape::Dot,
            }));
    }
    Plot::Lines(figure)
}

/// About ten orbits of each branch, evenly along it, in the plane of `state` and the next.
fn orbits(info: &ModelInfo, state: usize, started: &[Started]) -> Plot {
    let other = if state + 1 < info.ny() {
        state + 1
    } else {
        state.saturating_sub(1)
    };
    let mut figure = Figure {
        title: format!("{}: orbits along the cycle branches", info.name),
        x_label: plot::states_label(info, &[state]),
        y_label: plot::states_label(info, &[other]),
        ..Default::default()
    };
    for (k, s) in started.iter().enumerate() {
        let count = s.cycles.points.len();
        let every = count.div_ceil(10).max(1);
        for (i, p) in s
            .cycles
            .points
            .iter()
            .enumerate()
            .filter(|(i, _)| i % every == 0 || *i + 1 == count)
        {
            figure.curves.push(Curve {
                points: p.orbit.iter().map(|x| (x[state], x[other])).collect(),
                line: Line::of(stability(p)),
                colour: k,
                label: (i == 0).then(|| format!("cycles {}", k + 1)),
            });
        }
    }
    Plot::Lines(figure)
}

/// Every cycle's multipliers in the complex plane, with the unit circle.
fn multipliers(info: &ModelInfo, started: &[Started]) -> Plot {
    let circle: Vec<(f64, f64)> = (0..=200)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 200.0;
            (a.cos(), a.sin())
        })
        .collect();
    let mut figure = Figure {
        title: format!(
            "{}: Floquet multipliers of the cycles (drawn within |Re|, |Im| ≤ 3)",
            info.name
        ),
        x_label: "Re μ".into(),
        y_label: "Im μ".into(),
        curves: vec![Curve {
            points: circle,
            line: Line::Dotted,
            colour: 7,
            label: Some("unit circle".into()),
        }],
        ..Default::default()
    };
    for s in started {
        for p in &s.cycles.points {
            figure
                .markers
                .extend(p.multipliers.iter().map(|&(re, im)| Marker {
                    at: (re.clamp(-3.0, 3.0), im.clamp(-3.0, 3.0)),
                    label: String::new(),
                    shape: Shape::Dot,
                }));
        }
    }
    Plot::Lines(figure)
}

fn named(info: &ModelInfo, values: &[f64]) -> Map<String, Value> {
    info.state_names
        .iter()
        .zip(values)
        .map(|(n, v)| (n.to_string(), json!(v)))
        .collect()
}

pub fn cycle_json(info: &ModelInfo, plan: &Plan, p: &CyclePoint, orbits: bool) -> Value {
    let mut params: Map<String, Value> = Map::new();
    for (i, q) in info.parameters.iter().enumerate() {
        let value = if i == plan.index {
            p.parameter
        } else {
            plan.parameters[i]
        };
        params.insert(q.name.to_string(), json!(value));
    }
    let mut v = json!({
        "params": params,
        "period": p.period,
        "period_error": p.period_error,
        "min": named(info, &p.min),
        "max": named(info, &p.max),
        "amplitude": named(info, &p.amplitude),
        "l2_norm": p.l2_norm,
        "multipliers": p.multipliers.iter().map(|(re, im)| json!([re, im])).collect::<Vec<_>>(),
        "trivial_multiplier_error": p.trivial_multiplier_error,
        "stable": p.stable,
        "unstable": p.unstable,
        "neutral": p.neutral,
    });
    if orbits {
        v["orbit"] = json!({
            "times": p.times(),
            "states": p.orbit,
        });
    }
    v
}

fn special_json(info: &ModelInfo, plan: &Plan, branch: usize, s: &CycleSpecialPoint) -> Value {
    let mut v = cycle_json(info, plan, &s.point, false);
    v["kind"] = json!(s.kind.to_string());
    v["branch"] = json!(branch);
    v["coefficient"] = match &s.coefficient {
        Some((name, value)) => {
            json!({ "name": name, "value": value, "error": s.coefficient_error })
        }
        None => Value::Null,
    };
    v["unfolding"] = json!(s.unfolding);
    v["note"] = json!(s.note);
    v
}

/// At a fold with its normal form: β, and the side of the fold where its two cycles are (the
/// branch is μ − μ₀ ≈ −(b/β) ξ²).
fn fold_side(sp: &CycleSpecialPoint, name: &str) -> String {
    match (sp.unfolding, &sp.coefficient) {
        (Some(beta), Some((_, b))) if beta != 0.0 => format!(
            ", β = {} (two cycles for {name} {} {})",
            crate::numbers::shown(beta),
            if -b / beta > 0.0 { ">" } else { "<" },
            crate::numbers::shown(sp.point.parameter)
        ),
        _ => String::new(),
    }
}

fn end_json(end: &CycleEnd) -> Value {
    match end {
        CycleEnd::Bound(at) => json!({ "kind": "bound", "at": at }),
        CycleEnd::PointLimit => json!({ "kind": "point_limit" }),
        CycleEnd::PeriodUnbounded { parameter, period } => {
            json!({ "kind": "period_unbounded", "parameter": parameter, "period": period })
        }
        CycleEnd::HopfPoint { parameter } => {
            json!({ "kind": "hopf_point", "parameter": parameter })
        }
        CycleEnd::Unresolved {
            parameter,
            period,
            reason,
        } => {
            json!({ "kind": "unresolved", "parameter": parameter, "period": period, "reason": reason })
        }
        CycleEnd::Failed {
            parameter, reason, ..
        } => json!({ "kind": "failed", "parameter": parameter, "reason": reason }),
    }
}

/// The largest modulus among the nontrivial multipliers (the trivial one is the nearest 1).
fn largest_multiplier(p: &CyclePoint) -> f64 {
    let trivial = p
        .multipliers
        .iter()
        .enumerate()
        .min_by(|a, b| ((a.1.0 - 1.0).hypot(a.1.1)).total_cmp(&(b.1.0 - 1.0).hypot(b.1.1)))
        .map(|(i, _)| i);
    p.multipliers
        .iter()
        .enumerate()
        .filter(|(i, _)| Some(*i) != trivial)
        .map(|(_, z)| z.0.hypot(z.1))
        .fold(0.0, f64::max)
}

/// The header of every state's amplitude (and in CSV its minimum and maximum).
pub fn amplitude_columns(info: &ModelInfo, csv: bool) -> Vec<String> {
    let mut columns = Vec::new();
    for state in info.state_names {
        columns.push(format!("amplitude {state}"));
        if csv {
            columns.push(format!("min {state}"));
            columns.push(format!("max {state}"));
        }
    }
    columns
}

/// A cycle's cells under [`amplitude_columns`].
pub fn amplitude_cells(p: &CyclePoint, csv: bool) -> Vec<String> {
    let mut cells = Vec::new();
    for c in 0..p.amplitude.len() {
        cells.push(output::number(p.amplitude[c]));
        if csv {
            cells.push(output::number(p.min[c]));
            cells.push(output::number(p.max[c]));
        }
    }
    cells
}

fn render(
    info: &ModelInfo,
    plan: &Plan,
    started: &[Started],
    curves: Option<&(
        super::cycle_curves::Request,
        Vec<super::cycle_curves::Traced>,
    )>,
    args: &Args,
    partial: Option<&str>,
) -> String {
    let name = info.parameters[plan.index].name;
    if let Some((request, traced)) = curves
        && args.format != Format::Json
    {
        let names = [name, info.parameters[request.second].name];
        let mut out = super::cycle_curves::rows(info, names, traced, args.format);
        if let Some(reason) = partial {
            out.push_str(&output::partial_line(reason));
        }
        return out;
    }
    if args.format == Format::Json {
        let branches: Vec<Value> = started
            .iter()
            .enumerate()
            .map(|(k, s)| {
                json!({
                    "branch": k + 1,
                    "origin": s.origin,
                    "points": s.cycles.points.iter().map(|p| cycle_json(info, plan, p, args.orbits)).collect::<Vec<_>>(),
                    "special_points": s.cycles.special_points.iter().map(|sp| special_json(info, plan, k + 1, sp)).collect::<Vec<_>>(),
                    "end": end_json(&s.cycles.end),
                })
            })
            .collect();
        let mut value = json!({
            "model": info.name,
            "vary": name,
            "ntst": plan.cycles.ntst,
            "ncol": plan.cycles.ncol,
            "branches": branches,
            "complete": partial.is_none(),
            "stopped": partial,
        });
        if let Some((request, traced)) = curves {
            value["curves"] = super::cycle_curves::json(info, plan, request, traced, args.orbits);
        }
        return output::json(&value);
    }
    let csv = args.format == Format::Csv;
    let mut header = vec![
        "branch".to_string(),
        "label".into(),
        name.to_string(),
        "period".into(),
        "period error".into(),
    ];
    header.extend(amplitude_columns(info, csv));
    header.extend([
        "stability".into(),
        "unstable".into(),
        "max |multiplier|".into(),
        "trivial error".into(),
        "coefficient".into(),
    ]);
    if csv {
        // What the text gives below the table: the coefficient's error, β, the note.
        header.extend([
            "coefficient error".into(),
            "unfolding".into(),
            "note".into(),
        ]);
    }
    let mut rows = vec![header];
    for (k, s) in started.iter().enumerate() {
        let mut labelled: Vec<(f64, Option<&CycleSpecialPoint>, &CyclePoint)> = s
            .cycles
            .points
            .iter()
            .map(|p| (p.arclength, None, p))
            .collect();
        labelled.extend(
            s.cycles
                .special_points
                .iter()
                .map(|sp| (sp.point.arclength, Some(sp), &sp.point)),
        );
        labelled.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (_, special, p) in labelled {
            let mut row = vec![
                (k + 1).to_string(),
                special.map_or(String::new(), |sp| sp.kind.to_string()),
                output::number(p.parameter),
                output::number(p.period),
                p.period_error.map_or(String::new(), output::number),
            ];
            row.extend(amplitude_cells(p, csv));
            row.push(stability(p).to_string());
            row.push(p.unstable.to_string());
            row.push(output::number(largest_multiplier(p)));
            row.push(output::number(p.trivial_multiplier_error));
            row.push(special.and_then(|sp| sp.coefficient.as_ref()).map_or(
                String::new(),
                |(n, v)| {
                    // A cell `name=value` is not rounded by the table: rounded here.
                    let v = if csv {
                        output::number(*v)
                    } else {
                        crate::numbers::shown(*v)
                    };
                    format!("{n}={v}")
                },
            ));
            if csv {
                let number = |v: Option<f64>| v.map_or(String::new(), output::number);
                row.push(number(special.and_then(|sp| sp.coefficient_error)));
                row.push(number(special.and_then(|sp| sp.unfolding)));
                row.push(special.and_then(|sp| sp.note.clone()).unwrap_or_default());
            }
            rows.push(row);
        }
    }
    let mut out = output::rows(&rows, args.format);
    if csv {
        if let Some(reason) = partial {
            out.push_str(&output::partial_line(reason));
        }
        return out;
    }
    for (k, s) in started.iter().enumerate() {
        out.push_str(&format!(
            "cycle branch {} from {}: {} cycles, {}\n",
            k + 1,
            s.origin,
            s.cycles.points.len(),
            match &s.cycles.end {
                CycleEnd::Bound(at) =>
                    format!("to the bound {name} = {}", crate::numbers::shown(*at)),
                CycleEnd::PointLimit => "stopped at the point limit".into(),
                CycleEnd::PeriodUnbounded { .. } =>
                    "ending where the period grows without bound".into(),
                CycleEnd::HopfPoint { .. } => "ending at a Hopf point".into(),
                CycleEnd::Unresolved { .. } =>
                    "stopped: the mesh no longer resolves the cycles".into(),
                CycleEnd::Failed { .. } => "stopped: the continuation failed".into(),
            }
        ));
        for sp in &s.cycles.special_points {
            out.push_str(&format!(
                "branch {}: {} at {name} = {}, period {}{}{}{}\n",
                k + 1,
                sp.kind,
                crate::numbers::shown(sp.point.parameter),
                crate::numbers::shown(sp.point.period),
                sp.coefficient
                    .as_ref()
                    .map_or(String::new(), |(n, v)| format!(
                        ", {n} = {}{}",
                        crate::numbers::shown(*v),
                        sp.coefficient_error.map_or(String::new(), |e| format!(
                            " ± {}",
                            crate::numbers::shown_error(e)
                        ))
                    )),
                fold_side(sp, name),
                sp.note.as_ref().map_or(String::new(), |n| format!(": {n}")),
            ));
        }
    }
    if let Some(reason) = partial {
        out.push_str(&output::partial_line(reason));
    }
    out
}
