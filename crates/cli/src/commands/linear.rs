//! `slosh trim`, `slosh linearize`, `slosh tf` and `slosh rootlocus`: steady states and the
//! linear models around them.

use crate::files::{FileId, Files};
use crate::numbers;
use crate::output::{self, Format};
use crate::plot::{self, Curve, Figure, Marker, Plot, Shape};
use crate::{Failure, Io};
use bifurcation::Classification;
use nalgebra::Complex;
use serde_json::{Value, json};
use slosh_model::{Model, Trim, linearize, root_locus, trim};

/// The options every command here shares: the model, its parameters, the steady-state guess.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Point {
    /// Model name (see `slosh models`).
    name: String,
    #[command(flatten)]
    parameters: super::ParameterArgs,
    /// Initial guess of the steady state `name=value,...` (unlisted states are 0).
    #[arg(long, value_name = "NAME=VALUE,...")]
    guess: Vec<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Write the output to this file instead of the terminal.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

#[derive(clap::Args)]
pub struct TrimArgs {
    #[command(flatten)]
    point: Point,
}

#[derive(clap::Args)]
pub struct LinearizeArgs {
    #[command(flatten)]
    point: Point,
    /// Keep the states that are exactly decoupled from the others (by default they are
    /// dropped, as the paper drops the axial dynamics, eq. 23).
    #[arg(long)]
    full: bool,
    /// Input parameters, the columns of B (default: the spec's inputs, its force-like
    /// parameters marked `input = true`; all parameters if it marks none). Any parameter may be
    /// named: its column is the sensitivity ∂f/∂p.
    #[arg(long, value_delimiter = ',')]
    inputs: Vec<String>,
    /// Print the second-order form M δq̈ + C δq̇ + K δq = B δu over the coordinates instead.
    #[arg(long)]
    second_order: bool,
    /// Draw the eigenvalues of A in the complex plane.
    #[command(flatten)]
    plot: super::PlotArgs,
}

#[derive(clap::Args)]
pub struct TfArgs {
    #[command(flatten)]
    point: Point,
    /// The input parameter: a force or moment such as `Mbar`, one the spec marks
    /// `input = true` (any parameter if it marks none).
    #[arg(long)]
    input: String,
    /// The output state (such as `theta`).
    #[arg(long)]
    output: String,
    /// Scale numerator and denominator so that D has this leading coefficient (the paper
    /// writes D with ρ²; default: monic).
    #[arg(long, allow_hyphen_values = true, default_value_t = 1.0)]
    leading: f64,
    /// Draw the poles and zeros in the complex plane.
    #[command(flatten)]
    plot: super::PlotArgs,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct RootLocusArgs {
    #[command(flatten)]
    point: Point,
    /// The parameter that varies.
    #[arg(long)]
    vary: String,
    #[arg(long, allow_hyphen_values = true)]
    from: f64,
    #[arg(long, allow_hyphen_values = true)]
    to: f64,
    /// Number of values from --from to --to.
    #[arg(long, default_value_t = 61, value_parser = super::count)]
    points: usize,
    /// The input parameter of the transfer function, one the spec marks `input = true`
    /// (default: the spec's input when it marks one only; the paper's model has two, Fz and
    /// Mbar).
    #[arg(long)]
    input: Option<String>,
    /// The output state of the transfer function (default: the first coordinate that is not
    /// ignorable, `theta` for the paper's model).
    #[arg(long)]
    output: Option<String>,
    /// Draw the locus: poles solid, zeros dashed, at the first value the poles marked × and
    /// the zeros ○.
    #[command(flatten)]
    plot: super::PlotArgs,
}

/// A checked point: the model, its parameters, the guess, and the staged output.
pub struct PointPlan {
    model: &'static dyn Model,
    parameters: Vec<f64>,
    guess: Vec<f64>,
    out: Option<FileId>,
}

fn plan_point(point: &Point, files: &mut Files) -> Result<PointPlan, Failure> {
    let model = super::find_model(&point.name)?;
    let parameters = super::parameters(model, &point.parameters)?;
    let guess = super::state(model.info(), "--guess", &point.guess)?;
    Ok(PointPlan {
        model,
        parameters,
        guess,
        out: output::stage_out(files, &point.out)?,
    })
}

/// The steady state of a checked point, with its eigenvalues and stability (of the full
/// linearization: states a reduced model drops count too).
struct Steady {
    trim: Trim,
    eigenvalues: Vec<Complex<f64>>,
    classification: Classification,
}

fn steady(plan: &PointPlan) -> Result<Steady, Failure> {
    let trim = trim(plan.model, &plan.parameters, &plan.guess).map_err(Failure::runtime)?;
    let full = linearize(plan.model, &plan.parameters, &trim.state).map_err(Failure::runtime)?;
    let mut eigenvalues = full.poles().map_err(Failure::runtime)?;
    eigenvalues.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    let classification = full.stability().map_err(Failure::runtime)?;
    Ok(Steady {
        trim,
        eigenvalues,
        classification,
    })
}

/// The stability of a steady state in words: `unstable (1 eigenvalue with Re λ > 0)`.
fn stability_text(c: &Classification) -> String {
    let plural = |n: usize| if n == 1 { "eigenvalue" } else { "eigenvalues" };
    match c.stability {
        bifurcation::Stability::Stable => "stable (every eigenvalue with Re λ < 0)".into(),
        bifurcation::Stability::Neutral => format!(
            "neutral ({} {} on the imaginary axis to within {:.1e}, the rounding error of {}; \
             none right of it)",
            c.neutral,
            plural(c.neutral),
            c.resolution,
            if c.neutral == 1 {
                "its real part"
            } else {
                "their real parts"
            }
        ),
        bifurcation::Stability::Unstable => format!(
            "unstable ({} {} with Re λ > 0)",
            c.unstable,
            plural(c.unstable)
        ),
    }
}

/// The eigenvalues and the stability as JSON fields.
fn stability_json(s: &Steady, value: &mut Value) {
    value["eigenvalues"] = json!(complex_json(&s.eigenvalues));
    value["stability"] = json!(s.classification.stability);
    value["unstable"] = json!(s.classification.unstable);
    value["neutral"] = json!(s.classification.neutral);
    value["resolution"] = json!(s.classification.resolution);
}

/// The eigenvalues and the stability as lines under a table.
fn stability_lines(s: &Steady) -> String {
    format!(
        "eigenvalues: {}\nstability: {}\n",
        crate::numbers::shown_complexes(&s.eigenvalues).join(", "),
        stability_text(&s.classification)
    )
}

/// The parameters named by `--inputs`; when none is named, the spec's inputs, or every
/// parameter if it marks none.
fn input_indices(info: &slosh_model::ModelInfo, names: &[String]) -> Result<Vec<usize>, Failure> {
    if names.is_empty() {
        let inputs = spec_inputs(info);
        return Ok(if inputs.is_empty() {
            (0..info.parameters.len()).collect()
        } else {
            inputs
        });
    }
    let mut indices: Vec<usize> = Vec::new();
    for n in names {
        let index = info
            .parameter_index(n.trim())
            .map_err(|e| Failure::input(e).at("--inputs"))?;
        if indices.contains(&index) {
            return Err(
                Failure::input(format!("--inputs: `{}` is given twice", n.trim())).at("--inputs"),
            );
        }
        indices.push(index);
    }
    Ok(indices)
}

/// The parameters the spec marks `input = true`.
fn spec_inputs(info: &slosh_model::ModelInfo) -> Vec<usize> {
    (0..info.parameters.len())
        .filter(|&i| info.parameters[i].input)
        .collect()
}

/// The names of the parameters `indices`, `Fz, Mbar`.
fn parameter_names(info: &slosh_model::ModelInfo, indices: &[usize]) -> String {
    let names: Vec<&str> = indices.iter().map(|&i| info.parameters[i].name).collect();
    names.join(", ")
}

/// The parameter index of a transfer function's input (one of the spec's inputs, if it
/// marks any) and the state index of its output.
fn input_and_output(
    info: &slosh_model::ModelInfo,
    input: &str,
    output: &str,
) -> Result<(usize, usize), Failure> {
    let index = info
        .parameter_index(input)
        .map_err(|e| Failure::input(e).at("--input"))?;
    let inputs = spec_inputs(info);
    if !inputs.is_empty() && !inputs.contains(&index) {
        return Err(Failure::input(format!(
            "--input: `{input}` is not an input of {}: a transfer function's input is a force \
             or moment, here {} (the spec marks them `input = true`); for the effect of \
             `{input}` on the poles, see `slosh rootlocus --vary {input}`",
            info.name,
            parameter_names(info, &inputs)
        ))
        .at("--input"));
    }
    Ok((
        index,
        info.state_index(output)
            .map_err(|e| Failure::input(e).at("--output"))?,
    ))
}

fn complex_json(z: &[Complex<f64>]) -> Vec<Value> {
    z.iter().map(|z| json!([z.re, z.im])).collect()
}

pub fn plan_trim(args: &TrimArgs, files: &mut Files) -> Result<PointPlan, Failure> {
    plan_point(&args.point, files)
}

pub fn run_trim(args: &TrimArgs, io: &mut Io) -> Result<(), Failure> {
    let plan = plan_trim(args, io.files)?;
    let s = steady(&plan)?;
    let info = plan.model.info();
    let derived = plan
        .model
        .derived_parameters(&plan.parameters)
        .map_err(Failure::runtime)?;
    let text = match args.point.format {
        Format::Json => {
            let mut value = json!({
                "model": info.name,
                "state": info.state_names.iter().zip(&s.trim.state).map(|(n, v)| (n.to_string(), json!(v))).collect::<serde_json::Map<_, _>>(),
                "derived": info.derived.iter().zip(&derived).map(|(d, v)| (d.name.to_string(), json!(v))).collect::<serde_json::Map<_, _>>(),
                "stiffness_coordinates": s.trim.coordinates.iter().map(|&i| info.coordinates[i].name).collect::<Vec<_>>(),
                "stiffness": s.trim.stiffness.row_iter().map(|r| r.iter().copied().collect::<Vec<_>>()).collect::<Vec<_>>(),
                "stiffness_determinant": s.trim.stiffness_determinant,
            });
            stability_json(&s, &mut value);
            output::json(&value)
        }
        format => {
            let mut rows = vec![vec!["quantity".to_string(), "value".into()]];
            for (n, v) in info.state_names.iter().zip(&s.trim.state) {
                rows.push(vec![n.to_string(), output::number(*v)]);
            }
            for (d, v) in info.derived.iter().zip(&derived) {
                rows.push(vec![format!("{} (derived)", d.name), output::number(*v)]);
            }
            rows.push(vec![
                "det K (static stiffness)".into(),
                output::number(s.trim.stiffness_determinant),
            ]);
            rows.push(vec![
                "stability".into(),
                s.classification.stability.to_string(),
            ]);
            // Each row a quantity of its own (a state of its own unit, a derived quantity):
            // rounded, but not judged noise next to the others.
            let mut text = output::rows_of_kinds(&rows, &[], format);
            if format == Format::Table {
                text.push_str(&stability_lines(&s));
            }
            text
        }
    };
    io.emit(plan.out, &text)
}

pub fn plan_linearize(
    args: &LinearizeArgs,
    files: &mut Files,
) -> Result<(PointPlan, super::Figures), Failure> {
    let plan = plan_point(&args.point, files)?;
    input_indices(plan.model.info(), &args.inputs)?;
    Ok((plan, args.plot.stage(files)?))
}

pub fn run_linearize(args: &LinearizeArgs, io: &mut Io) -> Result<(), Failure> {
    let (plan, figures) = plan_linearize(args, io.files)?;
    let s = steady(&plan)?;
    let info = plan.model.info();
    if args.second_order {
        let text = second_order_text(args, &plan, &s)?;
        return io.emit(plan.out, &text);
    }
    let full = linearize(plan.model, &plan.parameters, &s.trim.state).map_err(Failure::runtime)?;
    let ss = if args.full { full } else { full.reduced() };
    let inputs = input_indices(info, &args.inputs)?;
    let states: Vec<&str> = ss.states.iter().map(|&i| info.state_names[i]).collect();
    let fixed = plot::fixed_text(info, &args.point.parameters.overrides(info)?);
    super::draw(io.files, &figures, || {
        complex_plane(
            format!("{}: eigenvalues of A", info.name),
            (&s.eigenvalues, "eigenvalues"),
            (&[], ""),
        )
        .titled(&fixed)
    })?;
    let input_names: Vec<&str> = inputs.iter().map(|&i| info.parameters[i].name).collect();
    let text = match args.point.format {
        Format::Json => {
            let mut value = json!({
                "model": info.name,
                "steady_state": s.trim.state,
                "states": states,
                "inputs": input_names,
                "A": ss.a.row_iter().map(|r| r.iter().copied().collect::<Vec<_>>()).collect::<Vec<_>>(),
                "B": (0..ss.b.nrows()).map(|i| inputs.iter().map(|&j| ss.b[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
            });
            stability_json(&s, &mut value);
            output::json(&value)
        }
        format => {
            let mut rows = vec![
                std::iter::once("d/dt".to_string())
                    .chain(states.iter().map(|s| s.to_string()))
                    .chain(input_names.iter().map(|s| format!("B:{s}")))
                    .collect::<Vec<_>>(),
            ];
            for (i, name) in states.iter().enumerate() {
                rows.push(
                    std::iter::once(name.to_string())
                        .chain((0..states.len()).map(|j| output::number(ss.a[(i, j)])))
                        .chain(inputs.iter().map(|&j| output::number(ss.b[(i, j)])))
                        .collect(),
                );
            }
            let mut text = output::rows(&rows, format);
            if format == Format::Table {
                let heading = if inputs.is_empty() {
                    "δẋ = A δx about the steady state (the model has no inputs, so no B)\n"
                } else {
                    "δẋ = A δx + B δu about the steady state: A in the state columns, B in the B: \
                     columns\n"
                };
                text.insert_str(0, heading);
                text.push_str(&stability_lines(&s));
            }
            text
        }
    };
    io.emit(plan.out, &text)
}

/// The range of leading coefficients that keeps every coefficient of `g`, scaled, a normal
/// finite number (outside it the polynomials overflow or lose digits to subnormals).
fn leading_range(g: &slosh_model::TransferFunction) -> (f64, f64) {
    let magnitudes = g
        .numerator
        .iter()
        .chain(&g.denominator)
        .map(|c| c.abs())
        .filter(|&c| c > 0.0);
    let (small, large) = magnitudes.fold((f64::INFINITY, 0.0f64), |(s, l), c| (s.min(c), l.max(c)));
    (f64::MIN_POSITIVE / small, f64::MAX / large)
}

pub fn plan_tf(
    args: &TfArgs,
    files: &mut Files,
) -> Result<(PointPlan, usize, usize, super::Figures), Failure> {
    if !(args.leading.is_finite() && args.leading != 0.0) {
        return Err(Failure::input(format!(
            "--leading {}: give a finite, non-zero coefficient",
            output::number(args.leading)
        ))
        .at("--leading"));
    }
    let plan = plan_point(&args.point, files)?;
    let info = plan.model.info();
    let (input, output_state) = input_and_output(info, &args.input, &args.output)?;
    Ok((plan, input, output_state, args.plot.stage(files)?))
}

pub fn run_tf(args: &TfArgs, io: &mut Io) -> Result<(), Failure> {
    let (plan, input, output_state, figures) = plan_tf(args, io.files)?;
    let s = steady(&plan)?;
    let info = plan.model.info();
    let ss = linearize(plan.model, &plan.parameters, &s.trim.state)
        .map_err(Failure::runtime)?
        .reduced();
    let monic = ss
        .transfer_function(input, output_state)
        .map_err(Failure::runtime)?
        .ok_or_else(|| {
            Failure::runtime(format!(
                "`{}` is decoupled from the rest of the linearized model",
                args.output
            ))
        })?;
    // Poles and zeros do not depend on the scale: from the monic form, whatever --leading is.
    let (poles, zeros) = (
        monic.poles().map_err(Failure::runtime)?,
        monic.zeros().map_err(Failure::runtime)?,
    );
    let (low, high) = leading_range(&monic);
    if !(args.leading.abs() >= low && args.leading.abs() <= high) {
        return Err(Failure::input(format!(
            "--leading {}: the scaled coefficients would overflow or lose their digits to \
             subnormal numbers; give a magnitude between {low:.3e} and {high:.3e}",
            output::number(args.leading)
        ))
        .at("--leading"));
    }
    let g = monic.scaled(args.leading);
    let fixed = args.point.parameters.overrides(info)?;
    super::draw(io.files, &figures, || {
        let title = format!(
            "{}: poles and zeros of {}/{}",
            info.name,
            plot::symbol(&args.output),
            plot::symbol(&args.input)
        );
        complex_plane(
            title,
            (&poles, "poles (roots of D)"),
            (&zeros, "zeros (roots of N)"),
        )
        .titled(&plot::fixed_text(info, &fixed))
    })?;
    if !g.cancelled.is_empty() && !crate::quiet() {
        let powers: Vec<String> = g.cancelled.iter().map(|p| format!("s^{p}")).collect();
        eprintln!(
            "note: N's coefficient of {} cancels to the rounding of its terms and is shown as 0: \
             a zero at the origin there is within this computation's resolution (1e-13 of the \
             terms), not proved",
            powers.join(", ")
        );
    }
    let text = match args.point.format {
        Format::Json => output::json(&json!({
            "model": info.name,
            "input": args.input,
            "output": args.output,
            "numerator": g.numerator,
            "denominator": g.denominator,
            "poles": complex_json(&poles),
            "zeros": complex_json(&zeros),
            "cancelled_powers": g.cancelled,
        })),
        format => {
            let degree = g.denominator.len() - 1;
            let mut rows = vec![vec![
                "power".to_string(),
                "numerator".into(),
                "denominator".into(),
            ]];
            for k in 0..=degree {
                let power = degree - k;
                let n = g.numerator.len();
                let num = (power < n).then(|| output::number(g.numerator[n - 1 - power]));
                rows.push(vec![
                    format!("s^{power}"),
                    num.unwrap_or_default(),
                    output::number(g.denominator[k]),
                ]);
            }
            // The coefficients of one polynomial may span more than 12 decades: each row its
            // own kind, rounded but never judged noise next to another.
            let mut text = output::rows_of_kinds(&rows, &[], format);
            if format == Format::Table {
                let list = |z: &[Complex<f64>]| match z {
                    [] => "none".to_string(),
                    z => crate::numbers::shown_complexes(z).join(", "),
                };
                text.push_str(&format!(
                    "poles: {}\nzeros: {}\n",
                    list(&poles),
                    list(&zeros)
                ));
            }
            text
        }
    };
    io.emit(plan.out, &text)
}

/// A checked `rootlocus`.
pub struct LocusPlan {
    model: &'static dyn Model,
    parameters: Vec<f64>,
    index: usize,
    values: Vec<f64>,
    input: usize,
    output: usize,
    guess: Vec<f64>,
    figures: super::Figures,
    out: Option<FileId>,
}

pub fn plan_rootlocus(args: &RootLocusArgs, files: &mut Files) -> Result<LocusPlan, Failure> {
    let model = super::find_model(&args.point.name)?;
    let info = model.info();
    let parameters = super::parameters(model, &args.point.parameters)?;
    let index = super::varied(info, &args.vary, [args.from, args.to])?;
    args.point
        .parameters
        .refuse_varied(info, &[index], "--vary")?;
    if args.points < 2 || args.from >= args.to {
        return Err(Failure::input("give --from < --to and at least 2 --points").at("--points"));
    }
    if args.points > 1_000_000 {
        return Err(Failure::input(format!(
            "--points {}: at most 1000000 values (the locus keeps every root of each)",
            args.points
        ))
        .at("--points"));
    }
    crate::budget::check(
        args.points as f64 * (200.0 + 64.0 * info.ny() as f64),
        args.points as f64,
        "values",
        "--points",
    )?;
    let input_name = match &args.input {
        Some(name) => name.clone(),
        None => match spec_inputs(info).as_slice() {
            [only] => info.parameters[*only].name.to_string(),
            [] => {
                return Err(Failure::input(format!(
                    "--input: {} marks no parameter `input = true`; name the input parameter",
                    info.name
                ))
                .at("--input"));
            }
            several => {
                return Err(Failure::input(format!(
                    "--input: {} has {} inputs, {}: name the one of the transfer function",
                    info.name,
                    several.len(),
                    parameter_names(info, several)
                ))
                .at("--input"));
            }
        },
    };
    let output_name = match &args.output {
        Some(name) => name.clone(),
        None => info
            .coordinates
            .iter()
            .find(|c| !c.ignorable)
            .map(|c| c.name.to_string())
            .ok_or_else(|| {
                Failure::input("--output: every coordinate is ignorable; name the output state")
                    .at("--output")
            })?,
    };
    let (input, output_state) = input_and_output(info, &input_name, &output_name)?;
    let guess = super::state(info, "--guess", &args.point.guess)?;
    let values: Vec<f64> = (0..args.points)
        .map(|k| {
            let t = k as f64 / (args.points - 1) as f64;
            args.from * (1.0 - t) + args.to * t
        })
        .collect();
    Ok(LocusPlan {
        model,
        parameters,
        index,
        values,
        input,
        output: output_state,
        guess,
        figures: args.plot.stage(files)?,
        out: output::stage_out(files, &args.point.out)?,
    })
}

pub fn run_rootlocus(args: &RootLocusArgs, io: &mut Io) -> Result<(), Failure> {
    let plan = plan_rootlocus(args, io.files)?;
    let info = plan.model.info();
    let locus = root_locus(
        plan.model,
        &plan.parameters,
        plan.index,
        &plan.values,
        (plan.input, plan.output),
        &plan.guess,
    )
    .map_err(Failure::runtime)?;
    let fixed = plot::fixed_text(info, &args.point.parameters.overrides(info)?);
    super::draw(io.files, &plan.figures, || {
        locus_figure(
            info,
            plan.index,
            info.parameters[plan.input].name,
            info.state_names[plan.output],
            &locus,
        )
        .titled(&fixed)
    })?;
    let text = match args.point.format {
        Format::Json => output::json(&json!({
            "model": info.name,
            "vary": args.vary,
            "input": info.parameters[plan.input].name,
            "output": info.state_names[plan.output],
            "values": locus.values,
            "poles": locus.poles.iter().map(|p| complex_json(p)).collect::<Vec<_>>(),
            "zeros": locus.zeros.iter().map(|z| complex_json(z)).collect::<Vec<_>>(),
            "crossings": locus.crossings.iter().map(|(v, z)| json!({ args.vary.clone(): v, "pole": [z.re, z.im] })).collect::<Vec<_>>(),
        })),
        format => {
            let mut rows = vec![vec![args.vary.clone(), "poles".into(), "zeros".into()]];
            for ((v, poles), zeros) in locus.values.iter().zip(&locus.poles).zip(&locus.zeros) {
                // Every digit in CSV; rounded for people (a cell of several numbers is not
                // rounded by the table).
                let list = |z: &[Complex<f64>]| match format {
                    Format::Csv => z.iter().map(output::complex).collect::<Vec<_>>().join(" "),
                    _ => crate::numbers::shown_complexes(z).join(" "),
                };
                rows.push(vec![output::number(*v), list(poles), list(zeros)]);
            }
            let mut text = output::rows(&rows, format);
            if format == Format::Table {
                // A crossing pole is noise where it is 1e-12 of the poles' scale.
                let scale = locus.pole_scale();
                for (v, z) in &locus.crossings {
                    text.push_str(&format!(
                        "a pole crosses the imaginary axis at {}={} (s = {})\n",
                        args.vary,
                        crate::numbers::shown_beside(*v, args.to - args.from),
                        crate::numbers::shown_complex_beside(z, scale)
                    ));
                }
            }
            text
        }
    };
    io.emit(plan.out, &text)
}

/// Points of the complex plane: crosses (poles, eigenvalues) and rings (zeros), each kind
/// named in the legend where there are any.
fn complex_plane(
    title: String,
    (crosses, cross_name): (&[Complex<f64>], &str),
    (rings, ring_name): (&[Complex<f64>], &str),
) -> Plot {
    let mut figure = Figure {
        title,
        x_label: "Re s [1/s]".into(),
        y_label: "Im s [1/s]".into(),
        ..Default::default()
    };
    for (points, shape, name) in [
        (crosses, Shape::Cross, cross_name),
        (rings, Shape::Ring, ring_name),
    ] {
        figure.markers.extend(points.iter().map(|z| Marker {
            at: (z.re, z.im),
            label: String::new(),
            shape,
        }));
        if !points.is_empty() {
            figure.keys.push((shape, name.to_string()));
        }
    }
    Plot::Lines(figure)
}

/// The root locus as the paper draws Figs. 6–7: the roots of D solid, those of N dashed,
/// at the first parameter value the poles marked × and the zeros ○, and the crossings by dots
/// labelled with their value.
fn locus_figure(
    info: &slosh_model::ModelInfo,
    index: usize,
    input: &str,
    output: &str,
    locus: &slosh_model::RootLocus,
) -> Plot {
    let parameter = &info.parameters[index];
    let (first, last) = (
        locus.values.first().copied().unwrap_or(0.0),
        locus.values.last().copied().unwrap_or(0.0),
    );
    let mut figure = Figure {
        title: format!(
            "{}: root locus of {}/{}, {} from {} to {}",
            info.name,
            plot::symbol(output),
            plot::symbol(input),
            plot::symbol(parameter.name),
            numbers::shown(first),
            numbers::shown(last)
        ),
        x_label: "Re s [1/s]".into(),
        y_label: "Im s [1/s]".into(),
        ..Default::default()
    };
    for (roots, dashed, colour, label, shape, start_name) in [
        (
            &locus.poles,
            false,
            0,
            "poles (roots of D)",
            Shape::Cross,
            "poles",
        ),
        (
            &locus.zeros,
            true,
            1,
            "zeros (roots of N)",
            Shape::Ring,
            "zeros",
        ),
    ] {
        let branches = root_branches(roots);
        if branches.iter().any(|b| !b.is_empty()) {
            figure.keys.push((
                shape,
                format!(
                    "{start_name} at {} = {}",
                    plot::symbol(parameter.name),
                    numbers::shown(first)
                ),
            ));
        }
        for branch in branches {
            if let Some(&start) = branch.first() {
                figure.markers.push(Marker {
                    at: start,
                    label: String::new(),
                    shape,
                });
            }
            figure.curves.push(Curve {
                points: branch,
                line: if dashed {
                    plot::Line::Dashed
                } else {
                    plot::Line::Solid
                },
                colour,
                label: Some(label.into()),
            });
        }
    }
    for (value, z) in &locus.crossings {
        figure.markers.push(Marker {
            at: (z.re, z.im),
            label: format!(
                "{} = {}",
                plot::symbol(parameter.name),
                numbers::shown(*value)
            ),
            shape: Shape::Dot,
        });
    }
    Plot::Lines(figure)
}

/// Joins the roots at successive parameter values into continuous branches: each branch takes
/// the nearest root not yet taken, the closest pairs first. A change in the number of roots
/// starts new branches.
fn root_branches(roots: &[Vec<Complex<f64>>]) -> Vec<Vec<(f64, f64)>> {
    let mut done: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open: Vec<Vec<(f64, f64)>> = Vec::new();
    for step in roots {
        if open.len() != step.len() {
            done.append(&mut open);
            open = step.iter().map(|z| vec![(z.re, z.im)]).collect();
            continue;
        }
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (b, branch) in open.iter().enumerate() {
            let (x, y) = *branch.last().expect("branches are never empty");
            for (r, z) in step.iter().enumerate() {
                pairs.push(((z.re - x).hypot(z.im - y), b, r));
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (mut branch_taken, mut root_taken) = (vec![false; open.len()], vec![false; step.len()]);
        for (_, b, r) in pairs {
            if !branch_taken[b] && !root_taken[r] {
                branch_taken[b] = true;
                root_taken[r] = true;
                open[b].push((step[r].re, step[r].im));
            }
        }
    }
    done.append(&mut open);
    done
}

fn second_order_text(
    args: &LinearizeArgs,
    plan: &PointPlan,
    s: &Steady,
) -> Result<String, Failure> {
    let info = plan.model.info();
    let so = slosh_model::second_order(plan.model, &plan.parameters, &s.trim.state)
        .map_err(Failure::runtime)?;
    let inputs = input_indices(info, &args.inputs)?;
    let coordinates: Vec<&str> = info.coordinates.iter().map(|c| c.name).collect();
    let input_names: Vec<&str> = inputs.iter().map(|&i| info.parameters[i].name).collect();
    let rows_of = |m: &nalgebra::DMatrix<f64>| {
        m.row_iter()
            .map(|r| r.iter().copied().collect::<Vec<_>>())
            .collect::<Vec<_>>()
    };
    let b = so.input.select_columns(&inputs);
    let text = match args.point.format {
        Format::Json => output::json(&json!({
            "model": info.name,
            "steady_state": s.trim.state,
            "coordinates": coordinates,
            "inputs": input_names,
            "mass": rows_of(&so.mass),
            "damping": rows_of(&so.damping),
            "stiffness": rows_of(&so.stiffness),
            "input": rows_of(&b),
            "eigenvalues": complex_json(&s.eigenvalues),
            "stability": s.classification.stability,
        })),
        format => {
            let mut rows = vec![
                std::iter::once("row".to_string())
                    .chain(
                        ["M", "C", "K"]
                            .iter()
                            .flat_map(|m| coordinates.iter().map(move |c| format!("{m}:{c}"))),
                    )
                    .chain(input_names.iter().map(|n| format!("B:{n}")))
                    .collect::<Vec<_>>(),
            ];
            for (i, name) in coordinates.iter().enumerate() {
                rows.push(
                    std::iter::once(name.to_string())
                        .chain([&so.mass, &so.damping, &so.stiffness].iter().flat_map(|m| {
                            (0..coordinates.len()).map(move |j| output::number(m[(i, j)]))
                        }))
                        .chain((0..inputs.len()).map(|j| output::number(b[(i, j)])))
                        .collect(),
                );
            }
            let mut text = output::rows(&rows, format);
            if format == Format::Table {
                text.insert_str(
                    0,
                    "M δq̈ + C δq̇ + K δq = B δu about the steady state, one row per coordinate's \
                     equation\n",
                );
                text.push_str(&stability_lines(s));
            }
            text
        }
    };
    Ok(text)
}
