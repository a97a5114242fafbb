//! `slosh simulate MODEL`: a time response from an initial state.

use crate::Failure;
use crate::output::{self, Format};
use crate::plot::{self, Curve, Figure, Plot};
use serde_json::{Map, Value, json};
use slosh_model::{Output, SimulationEnd, SimulationOptions, simulate};

#[derive(clap::Args)]
pub struct Args {
    /// Model name (see `slosh models`).
    name: String,
    #[command(flatten)]
    parameters: super::ParameterArgs,
    /// Initial state `name=value,...` (unlisted states are 0).
    #[arg(long, value_name = "NAME=VALUE,...")]
    init: Vec<String>,
    /// End time.
    #[arg(long, default_value_t = 10.0)]
    t_end: f64,
    /// Output spacing (default: the solver's steps).
    #[arg(long)]
    every: Option<f64>,
    /// Stop when a state reaches a bound in absolute value: `theta=1.5,...`.
    #[arg(long, value_name = "NAME=BOUND,...")]
    stop_when: Vec<String>,
    /// Relative error tolerance per step.
    #[arg(long, default_value_t = 1e-9)]
    rtol: f64,
    /// Absolute error tolerance per step.
    #[arg(long, default_value_t = 1e-12)]
    atol: f64,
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

pub fn run(args: &Args) -> Result<String, Failure> {
    let model = super::find_model(&args.name)?;
    let info = model.info();
    let p = super::parameters(model, &args.parameters)?;
    let y0 = super::state(info, "--init", &args.init)?;
    let mut stop_when = Vec::new();
    for (name, bound) in
        crate::assignments::parse("--stop-when", &args.stop_when).map_err(Failure::input)?
    {
        stop_when.push((info.state_index(&name).map_err(Failure::input)?, bound));
    }
    let options = SimulationOptions {
        t_end: args.t_end,
        output: args.every.map_or(Output::Steps, Output::Every),
        rtol: args.rtol,
        atol: args.atol,
        stop_when,
        ..Default::default()
    };
    let family = match &args.family {
        Some(text) => Some(super::family(info, text)?),
        None => None,
    };
    let values: Vec<Option<f64>> = match &family {
        Some(f) => f.values.iter().copied().map(Some).collect(),
        None => vec![None],
    };
    let mut runs = Vec::new();
    for value in &values {
        let mut p = p.clone();
        if let (Some(f), Some(v)) = (&family, value) {
            p[f.index] = *v;
            info.check_parameters(&p).map_err(Failure::input)?;
        }
        let run = simulate(model, &p, &y0, &options).map_err(|e| match e {
            slosh_model::SimulationError::Invalid(m) => Failure::input(m),
            other => Failure::runtime(other),
        })?;
        runs.push((*value, p, run));
    }
    let plotted: Vec<usize> = match &args.plot_state {
        Some(list) => list
            .split(',')
            .map(|n| info.state_index(n.trim()).map_err(Failure::input))
            .collect::<Result<_, _>>()?,
        None => {
            let states = runs
                .iter()
                .flat_map(|(_, _, r)| r.states.iter().map(Vec::as_slice));
            vec![plot::widest_state(info.ny(), states)]
        }
    };
    let family_name = family.as_ref().map(|f| f.name.as_str());
    args.plot
        .draw(|| time_histories(info, family_name, &plotted, &runs))?;
    let text = render(info, family_name, &runs, args.format);
    output::deliver(text, args.out.as_deref())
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
        y_label: states
            .iter()
            .map(|&i| plot::symbol(info.state_names[i]))
            .collect::<Vec<_>>()
            .join(", "),
        ..Default::default()
    };
    for (k, (value, _, run)) in runs.iter().enumerate() {
        for (j, &i) in states.iter().enumerate() {
            let mut label = Vec::new();
            if states.len() > 1 {
                label.push(plot::symbol(info.state_names[i]));
            }
            if let (Some(name), Some(v)) = (family, value) {
                label.push(format!("{} = {v}", plot::symbol(name)));
            }
            figure.curves.push(Curve {
                points: run
                    .times
                    .iter()
                    .zip(&run.states)
                    .map(|(t, y)| (*t, y[i]))
                    .collect(),
                dashed: false,
                colour: k * states.len() + j,
                label: (!label.is_empty()).then(|| label.join(", ")),
            });
        }
    }
    Plot::Lines(figure)
}

fn stop_reason(info: &slosh_model::ModelInfo, run: &slosh_model::Trajectory) -> Option<String> {
    match run.end {
        SimulationEnd::Finished => None,
        SimulationEnd::Stopped { state, bound, time } => Some(format!(
            "|{}| reached {bound} at t = {time}",
            info.state_names[state]
        )),
    }
}

fn render(
    info: &slosh_model::ModelInfo,
    family: Option<&str>,
    runs: &[Run],
    format: Format,
) -> String {
    match format {
        Format::Json => {
            let runs: Vec<Value> = runs
                .iter()
                .map(|(_, p, run)| {
                    let params: Map<String, Value> = info
                        .parameters
                        .iter()
                        .zip(p)
                        .map(|(pi, v)| (pi.name.to_string(), json!(v)))
                        .collect();
                    json!({
                        "params": params,
                        "times": run.times,
                        "states": run.states,
                        "stopped": stop_reason(info, run),
                        "steps": run.steps,
                        "rejected_steps": run.rejected,
                        "evaluations": run.evaluations,
                    })
                })
                .collect();
            // One run keeps the flat form; a family lists its runs.
            let mut value = json!({ "model": info.name, "state_names": info.state_names });
            match (family, <[Value; 1]>::try_from(runs)) {
                (None, Ok([run])) => {
                    if let (Value::Object(target), Value::Object(fields)) = (&mut value, run) {
                        target.extend(fields);
                    }
                }
                (_, Ok(runs)) => value["runs"] = json!(runs),
                (_, Err(runs)) => value["runs"] = json!(runs),
            }
            if let Some(name) = family {
                value["family"] = json!(name);
            }
            output::json(&value)
        }
        Format::Csv | Format::Table => {
            let mut header: Vec<String> = family.map(str::to_string).into_iter().collect();
            header.push("t".into());
            header.extend(info.state_names.iter().map(|s| s.to_string()));
            let mut rows = vec![header];
            for (value, _, run) in runs {
                for (t, y) in run.times.iter().zip(&run.states) {
                    let mut row: Vec<String> = value.map(output::number).into_iter().collect();
                    row.push(output::number(*t));
                    row.extend(y.iter().map(|v| output::number(*v)));
                    rows.push(row);
                }
            }
            let mut text = output::rows(&rows, format);
            if format == Format::Table {
                for (value, _, run) in runs {
                    if let Some(reason) = stop_reason(info, run) {
                        let which = match (family, value) {
                            (Some(n), Some(v)) => format!(" ({n}={v})"),
                            _ => String::new(),
                        };
                        text.push_str(&format!("stopped{which}: {reason}\n"));
                    }
                }
            }
            text
        }
    }
}
