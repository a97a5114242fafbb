//! `slosh simulate MODEL`: a time response from an initial state.

use crate::files::{FileId, Files};
use crate::output::{self, Format};
use crate::plot::{self, Curve, Figure, Plot};
use crate::{Failure, Io};
use serde_json::{Map, Value, json};
use slosh_model::{Output, SimulationEnd, SimulationOptions, simulate};

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Model name (see `slosh models`).
    name: String,
    #[command(flatten)]
    parameters: super::ParameterArgs,
    /// Initial state `name=value,...` (unlisted states are 0).
    #[arg(long, value_name = "NAME=VALUE,...")]
    init: Vec<String>,
    /// End time.
    #[arg(long, allow_hyphen_values = true, default_value_t = 10.0)]
    t_end: f64,
    /// Output spacing (default: the solver's steps).
    #[arg(long, allow_hyphen_values = true)]
    every: Option<f64>,
    /// Stop when a state reaches a bound in absolute value: `theta=1.5,...` (at t = 0 if it
    /// starts beyond it).
    #[arg(long, value_name = "NAME=BOUND,...")]
    stop_when: Vec<String>,
    /// Relative error tolerance per step.
    #[arg(long, allow_hyphen_values = true, default_value = "1e-9")]
    rtol: f64,
    /// Absolute error tolerance per step.
    #[arg(long, allow_hyphen_values = true, default_value = "1e-12")]
    atol: f64,
    /// The solver gives up after this many steps (the run then ends, its outputs kept and
    /// marked partial, with the reason).
    #[arg(long, default_value_t = 1_000_000, value_parser = super::count)]
    max_steps: usize,
    /// One run per value of a parameter: `--family eps=0.1,0.3` (a first column names it).
    #[arg(long, value_name = "NAME=V1,V2,...")]
    family: Option<String>,
    /// The states drawn by --plot, `theta,phi` (default: the one that varies most).
    #[arg(long, value_name = "STATE,...")]
    plot_state: Option<String>,
    #[command(flatten)]
    plot: super::PlotArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Write the output to this file instead of the terminal.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

/// A checked `simulate`.
pub struct Plan {
    model: &'static dyn slosh_model::Model,
    parameters: Vec<f64>,
    y0: Vec<f64>,
    options: SimulationOptions,
    family: Option<super::Family>,
    plotted: Option<Vec<usize>>,
    figures: super::Figures,
    out: Option<FileId>,
}

/// Memory per output of a run with `ny` states: the time and state kept for the output, with
/// the vector's own overhead.
fn bytes_per_output(ny: usize) -> f64 {
    96.0 + 12.0 * ny as f64
}

pub fn plan(args: &Args, files: &mut Files) -> Result<Plan, Failure> {
    let model = super::find_model(&args.name)?;
    let info = model.info();
    let parameters = super::parameters(model, &args.parameters)?;
    let y0 = super::state(info, "--init", &args.init)?;
    let stop = |m: String| Failure::input(m).at("--stop-when");
    let mut stop_when = Vec::new();
    for (name, bound) in crate::assignments::parse("--stop-when", &args.stop_when).map_err(stop)? {
        stop_when.push((
            info.state_index(&name).map_err(|e| stop(e.to_string()))?,
            bound,
        ));
    }
    if args.max_steps == 0 {
        return Err(Failure::input("--max-steps 0: give at least one step").at("--max-steps"));
    }
    let options = SimulationOptions {
        t_end: args.t_end,
        output: args.every.map_or(Output::Steps, Output::Every),
        rtol: args.rtol,
        atol: args.atol,
        stop_when,
        max_steps: args.max_steps,
    };
    let family = args
        .family
        .as_ref()
        .map(|text| super::family(info, text, &[]))
        .transpose()?;
    if let Some(f) = &family {
        args.parameters
            .refuse_varied(info, &[f.index], "--family")?;
        for &v in &f.values {
            let mut p = parameters.clone();
            p[f.index] = v;
            info.check_parameters(&p)
                .map_err(|e| Failure::input(e).at("--family"))?;
        }
    }
    // Every output of every run is kept (for the figure and the JSON); refuse what memory
    // cannot hold, before integrating.
    let runs = family.as_ref().map_or(1, |f| f.values.len()) as f64;
    let (outputs, option) = match &options.output {
        Output::Every(dt) if dt.is_finite() && *dt > 0.0 && args.t_end.is_finite() => {
            (args.t_end / dt + 1.0, "--every")
        }
        _ => (args.max_steps as f64 + 1.0, "--max-steps"),
    };
    crate::budget::check(
        runs * outputs * bytes_per_output(info.ny()),
        runs * outputs,
        "outputs",
        option,
    )?;
    if args.plot_state.is_some() && args.plot.plot.is_empty() {
        return Err(
            Failure::input("--plot-state picks what --plot draws: give --plot too")
                .at("--plot-state"),
        );
    }
    let plotted = match &args.plot_state {
        Some(list) => Some(
            list.split(',')
                .map(|n| {
                    info.state_index(n.trim())
                        .map_err(|e| Failure::input(e).at("--plot-state"))
                })
                .collect::<Result<_, _>>()?,
        ),
        None => None,
    };
    // The options themselves (end time, tolerances, spacing) are checked by the library.
    slosh_model::simulate::check_options(&options, info.ny()).map_err(|e| {
        let text = e.to_string();
        let option = [
            ("end time", "--t-end"),
            ("rtol", "--rtol"),
            ("atol", "--atol"),
            ("output", "--every"),
            ("stopping bound", "--stop-when"),
            ("step limit", "--max-steps"),
        ]
        .iter()
        .find(|(word, _)| text.contains(word))
        .map_or("--t-end", |(_, option)| option);
        Failure::input(text).at(option)
    })?;
    Ok(Plan {
        model,
        parameters,
        y0,
        options,
        family,
        plotted,
        figures: args.plot.stage(files)?,
        out: output::stage_out(files, &args.out)?,
    })
}

pub fn run(args: &Args, io: &mut Io) -> Result<(), Failure> {
    let plan = plan(args, io.files)?;
    let info = plan.model.info();
    let values: Vec<Option<f64>> = match &plan.family {
        Some(f) => f.values.iter().copied().map(Some).collect(),
        None => vec![None],
    };
    let mut runs = Vec::new();
    for value in &values {
        let mut p = plan.parameters.clone();
        if let (Some(f), Some(v)) = (&plan.family, value) {
            p[f.index] = *v;
        }
        let run = simulate(plan.model, &p, &plan.y0, &plan.options).map_err(|e| match e {
            slosh_model::SimulationError::Invalid(m) => Failure::input(m),
            other => Failure::runtime(other),
        })?;
        runs.push((*value, p, run));
    }
    let plotted = plan.plotted.clone().unwrap_or_else(|| {
        let states = runs
            .iter()
            .flat_map(|(_, _, r)| r.states.iter().map(Vec::as_slice));
        vec![plot::widest_state(info.ny(), states)]
    });
    let family_name = plan.family.as_ref().map(|f| f.name.as_str());
    let fixed = plot::fixed_text(info, &args.parameters.overrides(info)?);
    super::draw(io.files, &plan.figures, || {
        time_histories(info, family_name, &plotted, &runs).titled(&fixed)
    })?;
    let failures: Vec<String> = runs
        .iter()
        .filter_map(|(value, _, run)| match &run.end {
            SimulationEnd::Failed { reason, .. } => Some(match (family_name, value) {
                (Some(n), Some(v)) => format!("the run at {n}={v}: {reason}"),
                _ => reason.clone(),
            }),
            _ => None,
        })
        .collect();
    let partial = (!failures.is_empty()).then(|| failures.join("; "));
    let mut destination = io.destination(plan.out);
    render(
        &mut destination,
        info,
        family_name,
        &runs,
        args.format,
        partial.as_deref(),
    )
    .map_err(|e| destination.failure(e))?;
    match partial {
        None => Ok(()),
        Some(reason) => Err(Failure::runtime(format!(
            "{reason}; the trajectory up to there is written, marked partial"
        ))
        .with_partial_outputs()),
    }
}

type Run = (Option<f64>, Vec<f64>, slosh_model::Trajectory);

fn time_histories(
    info: &slosh_model::ModelInfo,
    family: Option<&str>,
    states: &[usize],
    runs: &[Run],
) -> Plot {
    let mut figure = Figure {
        title: format!("{}: time response", info.name),
        x_label: "t [s]".into(),
        y_label: plot::states_label(info, states),
        ..Default::default()
    };
    for (k, (value, _, run)) in runs.iter().enumerate() {
        for (j, &i) in states.iter().enumerate() {
            let mut label = Vec::new();
            if states.len() > 1 {
                label.push(plot::symbol(info.state_names[i]));
            }
            if let (Some(name), Some(v)) = (family, value) {
                label.push(format!(
                    "{} = {}",
                    plot::symbol(name),
                    crate::numbers::shown(*v)
                ));
            }
            figure.curves.push(Curve {
                points: run
                    .times
                    .iter()
                    .zip(&run.states)
                    .map(|(t, y)| (*t, y[i]))
                    .collect(),
                line: plot::Line::Solid,
                colour: k * states.len() + j,
                label: (!label.is_empty()).then(|| label.join(", ")),
            });
        }
    }
    Plot::Lines(figure)
}

fn stop_reason(info: &slosh_model::ModelInfo, run: &slosh_model::Trajectory) -> Option<String> {
    match &run.end {
        SimulationEnd::Finished => None,
        SimulationEnd::Stopped { state, bound, time } => Some(format!(
            "|{}| reached {} at t = {}",
            info.state_names[*state],
            crate::output::number(*bound),
            crate::output::number(*time)
        )),
        SimulationEnd::Failed { time, reason } => Some(format!(
            "failed after t = {}: {reason}",
            crate::output::number(*time)
        )),
    }
}

/// One run as JSON.
#[derive(serde::Serialize)]
struct RunJson<'a> {
    params: Map<String, Value>,
    stopped: Option<String>,
    /// Per run in a family (a single run's is the document's).
    #[serde(skip_serializing_if = "Option::is_none")]
    complete: Option<bool>,
    steps: usize,
    rejected_steps: usize,
    evaluations: usize,
    times: &'a [f64],
    states: &'a [Vec<f64>],
}

/// A simulation as JSON: one run's fields at the top, or a family's runs in a list.
#[derive(serde::Serialize)]
struct SimulationJson<'a> {
    model: &'a str,
    state_names: &'a [&'a str],
    #[serde(skip_serializing_if = "Option::is_none")]
    family: Option<&'a str>,
    complete: bool,
    /// Why the result is incomplete (the run that failed, and how).
    partial: Option<&'a str>,
    #[serde(flatten)]
    single: Option<RunJson<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    runs: Option<Vec<RunJson<'a>>>,
}

/// The text of the runs, written as it is made (a run can have millions of outputs).
fn render<'a>(
    out: &mut dyn std::io::Write,
    info: &'a slosh_model::ModelInfo,
    family: Option<&'a str>,
    runs: &'a [Run],
    format: Format,
    partial: Option<&'a str>,
) -> std::io::Result<()> {
    match format {
        Format::Json => {
            // Serialized straight from the trajectories, not built as a JSON tree first.
            let run_json = |(_, p, run): &'a Run| RunJson {
                params: info
                    .parameters
                    .iter()
                    .zip(p)
                    .map(|(pi, v)| (pi.name.to_string(), json!(v)))
                    .collect(),
                stopped: stop_reason(info, run),
                complete: Some(run.end.is_complete()),
                steps: run.steps,
                rejected_steps: run.rejected,
                evaluations: run.evaluations,
                times: &run.times,
                states: &run.states,
            };
            let (single, runs) = match (family, runs) {
                (None, [run]) => (
                    Some(RunJson {
                        complete: None,
                        ..run_json(run)
                    }),
                    None,
                ),
                _ => (None, Some(runs.iter().map(run_json).collect())),
            };
            let value = SimulationJson {
                model: info.name,
                state_names: info.state_names,
                family,
                complete: partial.is_none(),
                partial,
                single,
                runs,
            };
            serde_json::to_writer_pretty(&mut *out, &value)?;
            writeln!(out)
        }
        Format::Csv | Format::Table => {
            let mut header: Vec<String> = family.map(str::to_string).into_iter().collect();
            header.push("t".into());
            header.extend(info.state_names.iter().map(|s| s.to_string()));
            output::stream_rows(out, format, &header, || {
                runs.iter().flat_map(|(value, _, run)| {
                    run.times.iter().zip(&run.states).map(move |(t, y)| {
                        let mut row: Vec<f64> = value.iter().copied().collect();
                        row.push(*t);
                        row.extend(y);
                        row
                    })
                })
            })?;
            if format == Format::Table {
                // A failure is said once, in the partial line below.
                for (value, _, run) in runs.iter().filter(|r| r.2.end.is_complete()) {
                    if let Some(reason) = stop_reason(info, run) {
                        let which = match (family, value) {
                            (Some(n), Some(v)) => format!(" ({n}={v})"),
                            _ => String::new(),
                        };
                        writeln!(out, "stopped{which}: {reason}")?;
                    }
                }
            }
            if let Some(reason) = partial {
                out.write_all(output::partial_line(reason).as_bytes())?;
            }
            Ok(())
        }
    }
}
