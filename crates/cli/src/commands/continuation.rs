//! `slosh continue MODEL --vary P`: a branch of equilibria in one parameter.

use crate::Failure;
use crate::output::{self, Format};
use crate::plot::{self, Figure, Marker, Plot, Shape};
use bifurcation::{
    Branch, ContinuationOptions, EquilibriumContinuation, Point, SpecialKind, SpecialPoint,
    Termination,
};
use serde_json::{Map, Value, json};
use slosh_model::{ModelField, ModelInfo};

#[derive(clap::Args)]
pub struct Args {
    /// Model name (see `slosh models`).
    name: String,
    /// The parameter to vary.
    #[arg(long)]
    vary: String,
    /// Start value of the varied parameter.
    #[arg(long)]
    from: f64,
    /// End value of the varied parameter.
    #[arg(long)]
    to: f64,
    #[command(flatten)]
    parameters: super::ParameterArgs,
    /// Initial guess of the equilibrium `name=value,...` (unlisted states are 0).
    #[arg(long, value_name = "NAME=VALUE,...")]
    state: Vec<String>,
    /// At the first branch point, switch to the branch that crosses and follow it too.
    #[arg(long)]
    switch: bool,
    /// Initial arclength step.
    #[arg(long, default_value_t = 0.01)]
    step: f64,
    /// Largest arclength step.
    #[arg(long, default_value_t = 0.02)]
    max_step: f64,
    /// Most points per branch.
    #[arg(long, default_value_t = 2000)]
    max_points: usize,
    /// The state on the vertical axis of the plot (default: the one that varies most).
    #[arg(long, value_name = "STATE")]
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
    let index = info.parameter_index(&args.vary).map_err(Failure::input)?;
    let mut p = super::parameters(model, &args.parameters)?;
    for (what, value) in [("--from", args.from), ("--to", args.to)] {
        if !info.parameters[index].allows(value) {
            return Err(Failure::input(format!(
                "{what} {value}: parameter `{}` must lie in {}",
                args.vary,
                info.parameters[index].range()
            )));
        }
    }
    if args.from == args.to {
        return Err(Failure::input(
            "--from and --to are equal: nothing to continue",
        ));
    }
    p[index] = args.from;
    let y0 = super::state(info, "--state", &args.state)?;
    let field = ModelField::new(model);
    let continuation = EquilibriumContinuation {
        field: &field,
        parameters: p.clone(),
        index,
    };
    let direction = (args.to - args.from).signum();
    let options = ContinuationOptions {
        initial_step: direction * args.step,
        max_step: args.max_step,
        min: args.from.min(args.to),
        max: args.from.max(args.to),
        max_points: args.max_points,
        ..Default::default()
    };
    let first = continuation.run(&y0, &options).map_err(|e| {
        Failure::runtime(format!("cannot start at {}={}: {e}", args.vary, args.from))
    })?;
    let mut branches = vec![first];
    if args.switch {
        let bp = branches[0]
            .special_points
            .iter()
            .find(|s| s.kind == SpecialKind::BP)
            .cloned();
        match bp {
            Some(bp) => {
                let switched = continuation
                    .switch_branch(
                        &bp,
                        &ContinuationOptions {
                            initial_step: args.step,
                            ..options
                        },
                        &mut |_| {},
                    )
                    .map_err(|e| {
                        Failure::runtime(format!(
                            "cannot switch branches at {}={}: {e}",
                            args.vary, bp.point.parameter
                        ))
                    })?;
                branches.push(switched);
            }
            None => {
                return Err(Failure::runtime(
                    "--switch: the branch has no branch point (BP) in the range",
                ));
            }
        }
    }
    let plotted = match &args.plot_state {
        Some(name) => Some(info.state_index(name).map_err(Failure::input)?),
        None => None,
    };
    args.plot
        .draw(|| diagram(info, index, plotted, &branches))?;
    let text = render(info, &p, index, &branches, args.format);
    let text = output::deliver(text, args.out.as_deref())?;
    // A run that could not go on is an error, even though its points are shown.
    for (k, b) in branches.iter().enumerate() {
        if let Termination::Failed {
            parameter,
            reason,
            suggestion,
            ..
        } = &b.termination
        {
            return Err(Failure {
                message: format!(
                    "continuation of branch {} stopped at {}={parameter}: {reason}; {suggestion}",
                    k + 1,
                    args.vary
                ),
                code: 1,
                partial: text,
            });
        }
    }
    Ok(text)
}

/// The bifurcation diagram: one state against the parameter, stable solid, unstable dashed,
/// special points labelled.
fn diagram(info: &ModelInfo, index: usize, state: Option<usize>, branches: &[Branch]) -> Plot {
    let state = state.unwrap_or_else(|| {
        let states = branches
            .iter()
            .flat_map(|b| b.points.iter().map(|p| p.state.as_slice()));
        plot::widest_state(info.ny(), states)
    });
    let parameter = &info.parameters[index];
    let mut figure = Figure {
        title: format!("{}: equilibria (solid stable, dashed unstable)", info.name),
        x_label: plot::axis_label(parameter.name, parameter.unit),
        y_label: plot::symbol(info.state_names[state]),
        ..Default::default()
    };
    for (k, b) in branches.iter().enumerate() {
        let points: Vec<((f64, f64), bool)> = b
            .points
            .iter()
            .map(|p| ((p.parameter, p.state[state]), p.stable))
            .collect();
        let label = format!("branch {}", k + 1);
        figure
            .curves
            .extend(plot::stability_runs(&points, k, Some(label)));
        figure.markers.extend(
            b.special_points
                .iter()
                .filter(|s| s.kind != SpecialKind::EP)
                .map(|s| Marker {
                    at: (s.point.parameter, s.point.state[state]),
                    label: s.kind.to_string(),
                    shape: Shape::Dot,
                }),
        );
    }
    Plot::Lines(figure)
}

fn params_map(info: &ModelInfo, p: &[f64], index: usize, value: f64) -> Map<String, Value> {
    info.parameters
        .iter()
        .enumerate()
        .map(|(i, pi)| {
            (
                pi.name.to_string(),
                json!(if i == index { value } else { p[i] }),
            )
        })
        .collect()
}

fn state_map(info: &ModelInfo, state: &[f64]) -> Map<String, Value> {
    info.state_names
        .iter()
        .zip(state)
        .map(|(n, v)| (n.to_string(), json!(v)))
        .collect()
}

fn point_json(info: &ModelInfo, p: &[f64], index: usize, point: &Point) -> Value {
    json!({
        "params": params_map(info, p, index, point.parameter),
        "state": state_map(info, &point.state),
        "stable": point.stable,
        "unstable": point.unstable,
        "eigenvalues": point.eigenvalues.iter().map(|(re, im)| json!([re, im])).collect::<Vec<_>>(),
    })
}

fn special_json(
    info: &ModelInfo,
    p: &[f64],
    index: usize,
    branch: usize,
    s: &SpecialPoint,
) -> Value {
    json!({
        "kind": s.kind.to_string(),
        "branch": branch,
        "params": params_map(info, p, index, s.point.parameter),
        "state": state_map(info, &s.point.state),
        "stable": s.point.stable,
        "coefficient": s.coefficient,
        "criticality": s.criticality,
        "eigenvalues": s.point.eigenvalues.iter().map(|(re, im)| json!([re, im])).collect::<Vec<_>>(),
    })
}

fn render(
    info: &ModelInfo,
    p: &[f64],
    index: usize,
    branches: &[Branch],
    format: Format,
) -> String {
    let name = info.parameters[index].name;
    match format {
        Format::Json => {
            let mut points = Vec::new();
            let mut special = Vec::new();
            for (k, b) in branches.iter().enumerate() {
                for pt in &b.points {
                    let mut v = point_json(info, p, index, pt);
                    v["branch"] = json!(k + 1);
                    points.push(v);
                }
                special.extend(
                    b.special_points
                        .iter()
                        .map(|s| special_json(info, p, index, k + 1, s)),
                );
            }
            output::json(&json!({
                "model": info.name,
                "vary": name,
                "points": points,
                "special_points": special,
                "termination": branches.iter().map(|b| format!("{:?}", b.termination)).collect::<Vec<_>>(),
            }))
        }
        Format::Csv | Format::Table => {
            let mut rows = vec![{
                let mut h = vec!["branch".to_string(), "label".into(), name.to_string()];
                h.extend(info.state_names.iter().map(|s| s.to_string()));
                h.extend([
                    "stable".into(),
                    "unstable".into(),
                    "max Re(eig)".into(),
                    "coefficient".into(),
                ]);
                h
            }];
            for (k, b) in branches.iter().enumerate() {
                let mut labelled: Vec<(f64, Option<&SpecialPoint>, &Point)> =
                    b.points.iter().map(|pt| (pt.arclength, None, pt)).collect();
                labelled.extend(
                    b.special_points
                        .iter()
                        .filter(|s| s.kind != SpecialKind::EP)
                        .map(|s| (s.point.arclength, Some(s), &s.point)),
                );
                labelled.sort_by(|a, b| a.0.total_cmp(&b.0));
                for (_, special, pt) in labelled {
                    let mut row = vec![
                        (k + 1).to_string(),
                        special.map_or(String::new(), |s| s.kind.to_string()),
                        output::number(pt.parameter),
                    ];
                    row.extend(pt.state.iter().map(|x| output::number(*x)));
                    row.push(if pt.stable { "yes" } else { "no" }.into());
                    row.push(pt.unstable.to_string());
                    row.push(
                        pt.eigenvalues
                            .first()
                            .map_or(String::new(), |e| output::number(e.0)),
                    );
                    row.push(
                        special
                            .and_then(|s| s.coefficient)
                            .map_or(String::new(), output::number),
                    );
                    rows.push(row);
                }
            }
            if format == Format::Csv {
                output::csv(&rows)
            } else {
                let mut out = output::table(&rows);
                for (k, b) in branches.iter().enumerate() {
                    for s in b
                        .special_points
                        .iter()
                        .filter(|s| s.kind != SpecialKind::EP)
                    {
                        out.push_str(&format!(
                            "branch {}: {} at {name} = {}{}{}\n",
                            k + 1,
                            s.kind,
                            output::number(s.point.parameter),
                            s.coefficient.map_or(String::new(), |c| format!(
                                ", coefficient {}",
                                output::number(c)
                            )),
                            s.criticality
                                .as_ref()
                                .map_or(String::new(), |c| format!(" ({c})")),
                        ));
                    }
                }
                out
            }
        }
    }
}
