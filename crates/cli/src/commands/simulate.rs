//! `slosh simulate MODEL`: a time response from an initial state.

use crate::Failure;
use crate::output::{self, Format};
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
    let run = simulate(model, &p, &y0, &options).map_err(|e| match e {
        slosh_model::SimulationError::Invalid(m) => Failure::input(m),
        other => Failure::runtime(other),
    })?;
    let stopped = match run.end {
        SimulationEnd::Finished => None,
        SimulationEnd::Stopped { state, bound, time } => Some(format!(
            "|{}| reached {bound} at t = {time}",
            info.state_names[state]
        )),
    };
    let text = match args.format {
        Format::Json => {
            let params: Map<String, Value> = info
                .parameters
                .iter()
                .zip(&p)
                .map(|(pi, v)| (pi.name.to_string(), json!(v)))
                .collect();
            output::json(&json!({
                "model": info.name,
                "params": params,
                "state_names": info.state_names,
                "times": run.times,
                "states": run.states,
                "stopped": stopped,
                "steps": run.steps,
                "rejected_steps": run.rejected,
                "evaluations": run.evaluations,
            }))
        }
        Format::Csv | Format::Table => {
            let mut rows = vec![
                std::iter::once("t".to_string())
                    .chain(info.state_names.iter().map(|s| s.to_string()))
                    .collect::<Vec<_>>(),
            ];
            for (t, y) in run.times.iter().zip(&run.states) {
                rows.push(
                    std::iter::once(output::number(*t))
                        .chain(y.iter().map(|v| output::number(*v)))
                        .collect(),
                );
            }
            let mut text = output::rows(&rows, args.format);
            if args.format == Format::Table
                && let Some(reason) = &stopped
            {
                text.push_str(&format!("stopped: {reason}\n"));
            }
            text
        }
    };
    output::deliver(text, args.out.as_deref())
}
