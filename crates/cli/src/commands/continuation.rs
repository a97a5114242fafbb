//! `slosh continue MODEL --vary P`: a branch of equilibria in one parameter.

use crate::files::{FileId, Files};
use crate::output::{self, Format};
use crate::plot::{self, Figure, Marker, Plot, Shape};
use crate::{Failure, Io};
use bifurcation::{
    Branch, ContinuationOptions, EquilibriumContinuation, Point, SpecialKind, SpecialPoint,
    Stability, StartError, Termination,
};
use serde::Serialize;
use serde::ser::SerializeMap;
use slosh_model::{ModelField, ModelInfo};

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Model name (see `slosh models`).
    name: String,
    /// The parameter to vary.
    #[arg(long)]
    vary: String,
    /// Start value of the varied parameter.
    #[arg(long, allow_hyphen_values = true)]
    from: f64,
    /// End value of the varied parameter.
    #[arg(long, allow_hyphen_values = true)]
    to: f64,
    #[command(flatten)]
    parameters: super::ParameterArgs,
    /// Initial guess of the equilibrium `name=value,...` (unlisted states are 0).
    #[arg(long, alias = "state", value_name = "NAME=VALUE,...")]
    guess: Vec<String>,
    /// At the first branch point, switch to the branch that crosses and follow it too.
    #[arg(long)]
    switch: bool,
    #[command(flatten)]
    steps: super::Steps,
    /// The state on the vertical axis of the plot (default: the one that varies most).
    #[arg(long, value_name = "STATE")]
    plot_state: Option<String>,
    #[command(flatten)]
    plot: super::PlotArgs,
    /// The names of the branches in the figure's legend, in the order they are followed
    /// (default: branch 1, branch 2, ...), e.g. `--branch-names trivial,tumbled`.
    #[arg(long, value_name = "NAME,...", value_delimiter = ',')]
    branch_names: Vec<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Write the output to this file instead of the terminal.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

/// A checked `continue`: everything known before the continuation runs.
pub struct Plan {
    model: &'static dyn slosh_model::Model,
    index: usize,
    parameters: Vec<f64>,
    guess: Vec<f64>,
    options: ContinuationOptions,
    plotted: Option<usize>,
    figures: super::Figures,
    /// The legend's names of the branches (--branch-names).
    names: Vec<String>,
    /// The parameters --set fixes, for the title.
    fixed: Vec<(usize, f64)>,
    out: Option<FileId>,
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
    let span = (args.to - args.from).abs();
    let steps = args.steps.resolve(span / 50.0, info.ny())?;
    let direction = (args.to - args.from).signum();
    let options = ContinuationOptions {
        initial_step: direction * steps.first,
        min_step: steps.min,
        max_step: steps.max,
        min: args.from.min(args.to),
        max: args.from.max(args.to),
        max_points: steps.max_points,
        ..Default::default()
    };
    options
        .check()
        .map_err(|m| Failure::input(format!("the steps: {m}")).at("--step"))?;
    if args.plot_state.is_some() && args.plot.plot.is_empty() {
        return Err(
            Failure::input("--plot-state picks what --plot draws: give --plot too")
                .at("--plot-state"),
        );
    }
    let plotted = match &args.plot_state {
        Some(name) => Some(
            info.state_index(name)
                .map_err(|e| Failure::input(e).at("--plot-state"))?,
        ),
        None => None,
    };
    if !args.branch_names.is_empty() && args.plot.plot.is_empty() {
        return Err(Failure::input(
            "--branch-names names the branches of what --plot draws: give --plot too",
        )
        .at("--branch-names"));
    }
    if let Some(k) = args.branch_names.iter().position(|n| n.trim().is_empty()) {
        return Err(Failure::input(format!(
            "--branch-names: name {} is empty (give one name per branch, `trivial,tumbled`)",
            k + 1
        ))
        .at("--branch-names"));
    }
    Ok(Plan {
        model,
        index,
        parameters,
        guess,
        options,
        plotted,
        figures: args.plot.stage(files)?,
        names: args.branch_names.clone(),
        fixed: args.parameters.overrides(info)?,
        out: output::stage_out(files, &args.out)?,
    })
}

/// Why a start failed, in the model's terms where the equilibria are not isolated.
pub fn start_failure(info: &ModelInfo, e: &StartError) -> String {
    let null_space = match e {
        StartError::NotIsolated { null_space, .. } => Some(null_space.as_slice()),
        StartError::NoEquilibrium(failure) => failure.continuum(1e-6),
        _ => None,
    };
    match null_space {
        Some(null_space) => format!("{e}: {}", slosh_model::continuum::advice(info, null_space)),
        None => e.to_string(),
    }
}

/// Why a branch stopped before its bound, if it did.
fn shortfall(
    name: &str,
    k: usize,
    branch: &Branch,
    options: &ContinuationOptions,
) -> Option<String> {
    match &branch.termination {
        Termination::Bound(_) => None,
        Termination::PointLimit => {
            let last = output::number(branch.points.last().map_or(f64::NAN, |p| p.parameter));
            Some(format!(
                "branch {k} stopped at the point limit ({} points) at {name}={last}, before the \
                 bound: raise --max-points or --max-step",
                options.max_points
            ))
        }
        Termination::Failed {
            parameter,
            reason,
            suggestion,
            ..
        } => Some(format!(
            "continuation of branch {k} stopped at {name}={}: {reason}; {suggestion}",
            output::number(*parameter)
        )),
    }
}

pub fn run(args: &Args, io: &mut Io) -> Result<(), Failure> {
    let plan = plan(args, io.files)?;
    let info = plan.model.info();
    let field = ModelField::new(plan.model);
    let continuation = EquilibriumContinuation {
        field: &field,
        parameters: plan.parameters.clone(),
        index: plan.index,
    };
    let first = continuation.run(&plan.guess, &plan.options).map_err(|e| {
        Failure::runtime(format!(
            "cannot start at {}={}: {}",
            args.vary,
            crate::output::number(args.from),
            start_failure(info, &e)
        ))
    })?;
    let mut branches = vec![first];
    let mut no_switch = None;
    if args.switch {
        let bp = branches[0]
            .special_points
            .iter()
            .find(|s| s.kind == SpecialKind::BP)
            .cloned();
        match bp {
            None => {
                no_switch = Some(format!(
                    "--switch: branch 1 has no branch point (BP) to switch at{}",
                    match branches[0].termination {
                        Termination::Bound(_) => " in the range",
                        _ => " before it stopped",
                    }
                ));
            }
            Some(bp) => {
                let switched = continuation
                    .switch_branch(
                        &bp,
                        &ContinuationOptions {
                            initial_step: plan.options.initial_step.abs(),
                            ..plan.options
                        },
                        &mut |_| {},
                    )
                    .map_err(|e| {
                        Failure::runtime(format!(
                            "cannot switch branches at {}={}: {}",
                            args.vary,
                            output::number(bp.point.parameter),
                            start_failure(info, &e)
                        ))
                    })?;
                branches.push(switched);
            }
        }
    }
    let shortfalls: Vec<String> = branches
        .iter()
        .enumerate()
        .filter_map(|(k, b)| shortfall(&args.vary, k + 1, b, &plan.options))
        .chain(no_switch)
        .collect();
    if plan.names.len() > branches.len() && !crate::quiet() {
        eprintln!(
            "note: --branch-names gives {} names for {} branches; {} unused",
            plan.names.len(),
            branches.len(),
            plan.names[branches.len()..].join(", ")
        );
    }
    super::draw(io.files, &plan.figures, || {
        diagram(info, plan.index, plan.plotted, &branches, &plan.names)
            .titled(&plot::fixed_text(info, &plan.fixed))
    })?;
    let partial = (!shortfalls.is_empty()).then(|| shortfalls.join("; "));
    let text = render(
        info,
        &plan.parameters,
        plan.index,
        &branches,
        args.format,
        partial.as_deref(),
    );
    io.emit(plan.out, &text)?;
    Failure::unless_short(&shortfalls)
}

/// The bifurcation diagram: one state against the parameter, stable solid, unstable dashed,
/// neutral dotted, special points labelled.
fn diagram(
    info: &ModelInfo,
    index: usize,
    state: Option<usize>,
    branches: &[Branch],
    names: &[String],
) -> Plot {
    let state = state.unwrap_or_else(|| {
        let states = branches
            .iter()
            .flat_map(|b| b.points.iter().map(|p| p.state.as_slice()));
        plot::widest_state(info.ny(), states)
    });
    let parameter = &info.parameters[index];
    let mut figure = Figure {
        title: format!(
            "{}: equilibria (solid stable, dashed unstable, dotted neutral)",
            info.name
        ),
        x_label: plot::axis_label(parameter.name, parameter.unit),
        y_label: plot::states_label(info, &[state]),
        ..Default::default()
    };
    for (k, b) in branches.iter().enumerate() {
        let points: Vec<((f64, f64), bifurcation::Stability)> = b
            .points
            .iter()
            .map(|p| ((p.parameter, p.state[state]), p.stability))
            .collect();
        let label = names
            .get(k)
            .cloned()
            .unwrap_or_else(|| format!("branch {}", k + 1));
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

/// The parameters as a JSON object in the model's order, the varied one at `value`, written
/// as they are serialized (no map built).
struct Params<'a> {
    info: &'a ModelInfo,
    p: &'a [f64],
    index: usize,
    value: f64,
}

impl Serialize for Params<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.p.len()))?;
        for (i, parameter) in self.info.parameters.iter().enumerate() {
            let v = if i == self.index {
                self.value
            } else {
                self.p[i]
            };
            map.serialize_entry(parameter.name, &v)?;
        }
        map.end()
    }
}

/// The state as a JSON object keyed by the model's state names.
struct State<'a>(&'a ModelInfo, &'a [f64]);

impl Serialize for State<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.1.len()))?;
        for (name, v) in self.0.state_names.iter().zip(self.1) {
            map.serialize_entry(name, v)?;
        }
        map.end()
    }
}

/// A point of a branch in the JSON output.
#[derive(Serialize)]
struct PointJson<'a> {
    params: Params<'a>,
    state: State<'a>,
    stable: bool,
    stability: Stability,
    unstable: usize,
    neutral: usize,
    resolution: f64,
    eigenvalues: &'a [(f64, f64)],
    branch: usize,
}

/// A special point in the JSON output.
#[derive(Serialize)]
struct SpecialJson<'a> {
    kind: SpecialKind,
    branch: usize,
    params: Params<'a>,
    state: State<'a>,
    stable: bool,
    stability: Stability,
    resolution: f64,
    coefficient: Option<f64>,
    coefficient_error: Option<f64>,
    criticality: &'a Option<String>,
    note: &'a Option<String>,
    eigenvalues: &'a [(f64, f64)],
}

/// How a branch ended, for JSON: `{"kind": "bound", "at": 0.6}`, `{"kind": "point_limit"}`,
/// `{"kind": "failed", "parameter": ..., "reason": ..., "suggestion": ...}`.
#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum TerminationJson<'a> {
    Bound {
        at: f64,
    },
    PointLimit,
    Failed {
        parameter: f64,
        reason: &'a str,
        suggestion: &'a str,
    },
}

impl<'a> TerminationJson<'a> {
    fn of(t: &'a Termination) -> TerminationJson<'a> {
        match t {
            Termination::Bound(at) => TerminationJson::Bound { at: *at },
            Termination::PointLimit => TerminationJson::PointLimit,
            Termination::Failed {
                parameter,
                reason,
                suggestion,
                ..
            } => TerminationJson::Failed {
                parameter: *parameter,
                reason,
                suggestion,
            },
        }
    }
}

/// The whole run in the JSON output.
#[derive(Serialize)]
struct RunJson<'a> {
    model: &'a str,
    vary: &'a str,
    points: Vec<PointJson<'a>>,
    special_points: Vec<SpecialJson<'a>>,
    termination: Vec<TerminationJson<'a>>,
    complete: bool,
    stopped: Option<&'a str>,
}

fn run_json<'a>(
    info: &'a ModelInfo,
    p: &'a [f64],
    index: usize,
    branches: &'a [Branch],
    partial: Option<&'a str>,
) -> RunJson<'a> {
    let params = |value| Params {
        info,
        p,
        index,
        value,
    };
    let mut points = Vec::new();
    let mut special_points = Vec::new();
    for (k, b) in branches.iter().enumerate() {
        points.extend(b.points.iter().map(|pt| PointJson {
            params: params(pt.parameter),
            state: State(info, &pt.state),
            stable: pt.stable,
            stability: pt.stability,
            unstable: pt.unstable,
            neutral: pt.neutral,
            resolution: pt.resolution,
            eigenvalues: &pt.eigenvalues,
            branch: k + 1,
        }));
        special_points.extend(b.special_points.iter().map(|s| SpecialJson {
            kind: s.kind,
            branch: k + 1,
            params: params(s.point.parameter),
            state: State(info, &s.point.state),
            stable: s.point.stable,
            stability: s.point.stability,
            resolution: s.point.resolution,
            coefficient: s.coefficient,
            coefficient_error: s.coefficient_error,
            criticality: &s.criticality,
            note: &s.note,
            eigenvalues: &s.point.eigenvalues,
        }));
    }
    RunJson {
        model: info.name,
        vary: info.parameters[index].name,
        points,
        special_points,
        termination: branches
            .iter()
            .map(|b| TerminationJson::of(&b.termination))
            .collect(),
        complete: partial.is_none(),
        stopped: partial,
    }
}

fn render(
    info: &ModelInfo,
    p: &[f64],
    index: usize,
    branches: &[Branch],
    format: Format,
    partial: Option<&str>,
) -> String {
    let name = info.parameters[index].name;
    match format {
        Format::Json => output::json_of(&run_json(info, p, index, branches, partial)),
        Format::Csv | Format::Table => {
            let mut rows = vec![{
                let mut h = vec!["branch".to_string(), "label".into(), name.to_string()];
                h.extend(info.state_names.iter().map(|s| s.to_string()));
                h.extend([
                    "stability".into(),
                    "unstable".into(),
                    "max Re(eig)".into(),
                    "coefficient".into(),
                    "error".into(),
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
                    row.push(pt.stability.to_string());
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
                    row.push(
                        special
                            .and_then(|s| s.coefficient_error)
                            .map_or(String::new(), output::number),
                    );
                    rows.push(row);
                }
            }
            if format == Format::Csv {
                let mut out = output::csv(&rows);
                if let Some(reason) = partial {
                    out.push_str(&output::partial_line(reason));
                }
                out
            } else {
                let mut out = output::table(&rows);
                for (k, b) in branches.iter().enumerate() {
                    for s in b
                        .special_points
                        .iter()
                        .filter(|s| s.kind != SpecialKind::EP)
                    {
                        out.push_str(&format!(
                            "branch {}: {} at {name} = {}{}{}{}\n",
                            k + 1,
                            s.kind,
                            crate::numbers::shown(s.point.parameter),
                            s.coefficient.map_or(String::new(), |c| format!(
                                ", coefficient {} ± {}",
                                crate::numbers::shown(c),
                                crate::numbers::shown_error(
                                    s.coefficient_error.unwrap_or(f64::NAN)
                                )
                            )),
                            s.criticality
                                .as_ref()
                                .map_or(String::new(), |c| format!(" ({c})")),
                            s.note.as_ref().map_or(String::new(), |n| format!(": {n}")),
                        ));
                    }
                }
                if let Some(reason) = partial {
                    out.push_str(&output::partial_line(reason));
                }
                out
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A failed branch's end, which no example reaches, in the shape the JSON promises.
    #[test]
    fn a_failed_termination_serializes_with_its_kind_first() {
        let failed = Termination::Failed {
            parameter: 0.25,
            state: vec![1.0],
            reason: "Newton did not converge".into(),
            suggestion: "lower --max-step".into(),
        };
        assert_eq!(
            serde_json::to_string(&TerminationJson::of(&failed)).unwrap(),
            r#"{"kind":"failed","parameter":0.25,"reason":"Newton did not converge","suggestion":"lower --max-step"}"#
        );
        assert_eq!(
            serde_json::to_string(&TerminationJson::of(&Termination::PointLimit)).unwrap(),
            r#"{"kind":"point_limit"}"#
        );
        assert_eq!(
            serde_json::to_string(&TerminationJson::of(&Termination::Bound(0.6))).unwrap(),
            r#"{"kind":"bound","at":0.6}"#
        );
    }
}
