//! `slosh boundary MODEL --vary P1,P2`: stability boundaries in two parameters.

use crate::Failure;
use crate::output::{self, Format};
use crate::plot::{self, Curve, Figure, Marker, Plot, Shape};
use bifurcation::{
    ContinuationOptions, CurveContinuation, CurveEnd, CurveKind, CurveOptions, CurvePoint,
    CurveSpecialPoint, EquilibriumContinuation, SpecialKind,
};
use serde_json::{Map, Value, json};
use slosh_model::{ModelField, ModelInfo};

#[derive(clap::Args)]
pub struct Args {
    /// Model name (see `slosh models`).
    name: String,
    /// The two parameters of the boundary, `P1,P2`: the boundary is found by varying P1 at
    /// the current value of P2, then traced in both.
    #[arg(long, value_name = "P1,P2")]
    vary: String,
    #[command(flatten)]
    parameters: super::ParameterArgs,
    /// One boundary per value of another parameter: `--family kbar=5,10,15,20`.
    #[arg(long, value_name = "NAME=V1,V2,...")]
    family: Option<String>,
    /// The box of a varied parameter, `--range beta=0:4` (default: its allowed range, which
    /// must then be finite).
    #[arg(long, value_name = "NAME=LO:HI")]
    range: Vec<String>,
    /// Which special point of the sweep in P1 the boundary starts from: `lp` (fold), `bp`
    /// (branch point) or `hb` (Hopf); default: the first one found.
    #[arg(long, value_enum)]
    kind: Option<StartKind>,
    /// Largest arclength step along the boundary (default: 1/100 of the box diagonal).
    #[arg(long)]
    max_step: Option<f64>,
    #[command(flatten)]
    plot: super::PlotArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Write the output to this file instead of the terminal.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

/// The special point a boundary starts from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum StartKind {
    Lp,
    Bp,
    Hb,
}

impl StartKind {
    fn special(self) -> SpecialKind {
        match self {
            StartKind::Lp => SpecialKind::LP,
            StartKind::Bp => SpecialKind::BP,
            StartKind::Hb => SpecialKind::HB,
        }
    }
}

/// One traced boundary: its family value, kind, points and codimension-two points.
struct Traced {
    family: Option<(String, f64)>,
    kind: CurveKind,
    points: Vec<CurvePoint>,
    special_points: Vec<CurveSpecialPoint>,
}

pub fn parse_range(text: &str) -> Result<(String, f64, f64), String> {
    let (name, bounds) = text
        .split_once('=')
        .ok_or_else(|| format!("--range `{text}`: expected NAME=LO:HI, e.g. beta=0:4"))?;
    let (lo, hi) = bounds
        .split_once(':')
        .ok_or_else(|| format!("--range `{text}`: expected NAME=LO:HI, e.g. beta=0:4"))?;
    let number = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("--range `{text}`: `{s}` is not a finite number"))
    };
    let (lo, hi) = (number(lo)?, number(hi)?);
    if lo >= hi {
        return Err(format!(
            "--range `{text}`: the lower bound must be below the upper"
        ));
    }
    Ok((name.trim().to_string(), lo, hi))
}

pub fn run(args: &Args) -> Result<String, Failure> {
    let model = super::find_model(&args.name)?;
    let info = model.info();
    let names: Vec<&str> = args.vary.split(',').map(str::trim).collect();
    let [first, second] = names.as_slice() else {
        return Err(Failure::input(format!(
            "--vary `{}`: give two parameters, e.g. --vary eps,beta",
            args.vary
        )));
    };
    let indices = [
        info.parameter_index(first).map_err(Failure::input)?,
        info.parameter_index(second).map_err(Failure::input)?,
    ];
    if indices[0] == indices[1] {
        return Err(Failure::input("--vary: the two parameters must differ"));
    }
    let base = super::parameters(model, &args.parameters)?;
    let mut bounds = [(0.0, 0.0); 2];
    for (j, &i) in indices.iter().enumerate() {
        let p = &info.parameters[i];
        // Open bounds are kept a hair inside, where the model is defined.
        let inset = |x: f64, inclusive: bool, sign: f64| {
            if inclusive {
                x
            } else {
                x + sign * 1e-6 * (1.0 + x.abs())
            }
        };
        bounds[j] = (
            inset(p.min, p.min_inclusive, 1.0),
            inset(p.max, p.max_inclusive, -1.0),
        );
    }
    for text in &args.range {
        let (name, lo, hi) = parse_range(text).map_err(Failure::input)?;
        let i = info.parameter_index(&name).map_err(Failure::input)?;
        let Some(j) = indices.iter().position(|&k| k == i) else {
            return Err(Failure::input(format!(
                "--range {name}: `{name}` is not one of the varied parameters {}",
                args.vary
            )));
        };
        for x in [lo, hi] {
            if !info.parameters[i].allows(x) {
                return Err(Failure::input(format!(
                    "--range {text}: {x} is outside the allowed range {} of `{name}`",
                    info.parameters[i].range()
                )));
            }
        }
        bounds[j] = (lo, hi);
    }
    for (j, &i) in indices.iter().enumerate() {
        if !bounds[j].0.is_finite() || !bounds[j].1.is_finite() {
            return Err(Failure::input(format!(
                "`{}` has an unbounded range {}: give --range {}=LO:HI",
                info.parameters[i].name,
                info.parameters[i].range(),
                info.parameters[i].name
            )));
        }
    }
    let families: Vec<Option<(String, f64, usize)>> = match &args.family {
        None => vec![None],
        Some(text) => {
            let f = super::family(info, text)?;
            f.values
                .iter()
                .map(|&v| Some((f.name.clone(), v, f.index)))
                .collect()
        }
    };
    let diagonal =
        ((bounds[0].1 - bounds[0].0).powi(2) + (bounds[1].1 - bounds[1].0).powi(2)).sqrt();
    let max_step = args.max_step.unwrap_or(diagonal / 100.0);
    let field = ModelField::new(model);
    let mut traced = Vec::new();
    for family in families {
        let mut p = base.clone();
        if let Some((_, value, i)) = &family {
            p[*i] = *value;
        }
        let label = family
            .as_ref()
            .map_or(String::new(), |(n, v, _)| format!(" at {n}={v}"));
        // Find the boundary by varying the first parameter across its box.
        p[indices[0]] = bounds[0].0;
        let branch = EquilibriumContinuation {
            field: &field,
            parameters: p.clone(),
            index: indices[0],
        }
        .run(
            &vec![0.0; info.ny()],
            &ContinuationOptions {
                min: bounds[0].0,
                max: bounds[0].1,
                max_step: (bounds[0].1 - bounds[0].0) / 50.0,
                ..Default::default()
            },
        )
        .map_err(|e| Failure::runtime(format!("cannot start{label}: {e}")))?;
        let wanted = |kind: SpecialKind| match args.kind {
            Some(k) => k.special() == kind,
            None => matches!(kind, SpecialKind::LP | SpecialKind::BP | SpecialKind::HB),
        };
        let Some(special) = branch.special_points.iter().find(|s| wanted(s.kind)) else {
            let what = match args.kind {
                Some(StartKind::Lp) => "fold",
                Some(StartKind::Bp) => "branch point",
                Some(StartKind::Hb) => "Hopf point",
                None => "fold, branch point or Hopf point",
            };
            return Err(Failure::runtime(format!(
                "no {what}{label} for {first} in [{}, {}] at {second}={}: no stability boundary crosses there",
                bounds[0].0, bounds[0].1, p[indices[1]]
            )));
        };
        let kind = match special.kind {
            SpecialKind::BP => CurveKind::BranchPoint,
            SpecialKind::HB => CurveKind::Hopf,
            _ => CurveKind::Fold,
        };
        p[indices[0]] = special.point.parameter;
        let curve = CurveContinuation {
            field: &field,
            parameters: p.clone(),
            indices,
            kind,
        };
        let mut halves = Vec::new();
        let mut special_points = Vec::new();
        for direction in [-1.0, 1.0] {
            let options = CurveOptions {
                initial_step: direction * max_step * 0.2,
                max_step,
                bounds,
                ..Default::default()
            };
            let c = curve
                .run(&special.point.state, &options)
                .map_err(|e| Failure::runtime(format!("cannot trace the boundary{label}: {e}")))?;
            if let CurveEnd::Failed(reason) = &c.end {
                return Err(Failure::runtime(format!(
                    "the boundary{label} could not be traced to the edge of the box: {reason}"
                )));
            }
            special_points.extend(c.special_points);
            halves.push(c.points);
        }
        let mut points: Vec<CurvePoint> = halves[0].iter().rev().cloned().collect();
        points.extend(halves[1].iter().skip(1).cloned());
        traced.push(Traced {
            family: family.map(|(n, v, _)| (n, v)),
            kind,
            points,
            special_points,
        });
    }
    args.plot
        .draw(|| figure(model, &base, indices, bounds, &traced))?;
    let text = render(info, &base, indices, &traced, args.format);
    output::deliver(text, args.out.as_deref())
}

/// The boundaries in the plane of the two parameters, one colour per family, with their
/// codimension-two points, and the regions on either side of the first boundary named by the
/// stability of the steady state computed there.
fn figure(
    model: &dyn slosh_model::Model,
    base: &[f64],
    indices: [usize; 2],
    bounds: [(f64, f64); 2],
    traced: &[Traced],
) -> Plot {
    let info = model.info();
    let [px, py] = indices.map(|i| &info.parameters[i]);
    let mut figure = Figure {
        title: format!("{}: stability boundaries", info.name),
        x_label: plot::axis_label(px.name, px.unit),
        y_label: plot::axis_label(py.name, py.unit),
        ..Default::default()
    };
    let family_label = |t: &Traced| {
        t.family
            .as_ref()
            .map(|(n, v)| format!("{} = {v}", plot::symbol(n)))
    };
    for (k, t) in traced.iter().enumerate() {
        figure.curves.push(Curve {
            points: t
                .points
                .iter()
                .map(|p| (p.parameters[0], p.parameters[1]))
                .collect(),
            dashed: false,
            colour: k,
            label: family_label(t).or_else(|| Some(t.kind.label().to_string())),
        });
        figure
            .markers
            .extend(t.special_points.iter().map(|s| Marker {
                at: (s.point.parameters[0], s.point.parameters[1]),
                label: s.kind.to_string(),
                shape: Shape::Dot,
            }));
    }
    // Name a region where every family agrees, at most one stable and one unstable, near the
    // corners of the box (the legend keeps the upper right).
    let mut named = Vec::new();
    for (fx, fy) in [(0.04, 0.1), (0.04, 0.96), (0.72, 0.1), (0.4, 0.96)] {
        let at = [
            bounds[0].0 + fx * (bounds[0].1 - bounds[0].0),
            bounds[1].0 + fy * (bounds[1].1 - bounds[1].0),
        ];
        let verdicts: Vec<Option<usize>> = traced
            .iter()
            .map(|t| {
                let mut p = base.to_vec();
                if let Some((name, value)) = &t.family
                    && let Ok(i) = info.parameter_index(name)
                {
                    p[i] = *value;
                }
                p[indices[0]] = at[0];
                p[indices[1]] = at[1];
                let guess = t
                    .points
                    .first()
                    .map_or(vec![0.0; info.ny()], |q| q.state.clone());
                let (state, unstable, _) = slosh_model::sweep::stability(model, &p, &guess);
                state.map(|_| unstable)
            })
            .collect();
        let Some(Some(unstable)) = verdicts.first().copied() else {
            continue;
        };
        if verdicts.iter().any(|v| *v != Some(unstable)) || named.contains(&(unstable == 0)) {
            continue;
        }
        named.push(unstable == 0);
        let text = match unstable {
            0 => "stable".to_string(),
            n => format!("unstable ({n} eigenvalue{})", if n == 1 { "" } else { "s" }),
        };
        figure.notes.push((at[0], at[1], text));
    }
    Plot::Lines(figure)
}

fn render(
    info: &ModelInfo,
    base: &[f64],
    indices: [usize; 2],
    traced: &[Traced],
    format: Format,
) -> String {
    let names = [
        info.parameters[indices[0]].name,
        info.parameters[indices[1]].name,
    ];
    let family_text = |t: &Traced| {
        t.family
            .as_ref()
            .map_or(String::new(), |(n, v)| format!("{n}={v}"))
    };
    match format {
        Format::Json => {
            let point_json = |t: &Traced, pt: &CurvePoint| {
                let mut params: Map<String, Value> = info
                    .parameters
                    .iter()
                    .zip(base)
                    .map(|(pi, v)| (pi.name.to_string(), json!(v)))
                    .collect();
                if let Some((n, v)) = &t.family {
                    params.insert(n.clone(), json!(v));
                }
                params.insert(names[0].into(), json!(pt.parameters[0]));
                params.insert(names[1].into(), json!(pt.parameters[1]));
                let state: Map<String, Value> = info
                    .state_names
                    .iter()
                    .zip(&pt.state)
                    .map(|(n, v)| (n.to_string(), json!(v)))
                    .collect();
                let eigenvalues: Vec<Value> = pt
                    .eigenvalues
                    .iter()
                    .map(|(re, im)| json!([re, im]))
                    .collect();
                let mut value = json!({
                    "params": params,
                    "state": state,
                    "stable": pt.stable,
                    "unstable": pt.unstable,
                    "eigenvalues": eigenvalues,
                });
                if let Some(omega) = pt.frequency {
                    value["frequency"] = json!(omega);
                }
                value
            };
            let curves: Vec<Value> = traced
                .iter()
                .map(|t| {
                    let points: Vec<Value> = t.points.iter().map(|pt| point_json(t, pt)).collect();
                    json!({
                        "family": t.family.as_ref().map(|(n, v)| json!({ n.clone(): v })),
                        "kind": t.kind.label(),
                        "points": points,
                    })
                })
                .collect();
            let special_points: Vec<Value> = traced
                .iter()
                .flat_map(|t| {
                    t.special_points.iter().map(move |s| {
                        let mut value = point_json(t, &s.point);
                        value["kind"] = json!(s.kind.to_string());
                        value["curve"] = json!(t.kind.label());
                        value["family"] =
                            json!(t.family.as_ref().map(|(n, v)| json!({ n.clone(): v })));
                        let coefficients: Map<String, Value> = s
                            .coefficients
                            .iter()
                            .map(|(n, v)| (n.clone(), json!(v)))
                            .collect();
                        // The single normal-form coefficient where there is one (as `continue`
                        // reports it), and all of them by name.
                        value["coefficient"] = match s.coefficients.as_slice() {
                            [(_, c)] => json!(c),
                            _ => Value::Null,
                        };
                        value["coefficients"] = Value::Object(coefficients);
                        value
                    })
                })
                .collect();
            output::json(&json!({
                "model": info.name,
                "vary": names,
                "curves": curves,
                "special_points": special_points,
            }))
        }
        Format::Csv | Format::Table => {
            let mut rows = vec![vec![
                "family".to_string(),
                "kind".into(),
                names[0].into(),
                names[1].into(),
                "stable".into(),
                "note".into(),
            ]];
            for t in traced {
                let mut entries: Vec<Vec<String>> = Vec::new();
                let mut add = |pt: &CurvePoint, kind: String, note: String| {
                    entries.push(vec![
                        family_text(t),
                        kind,
                        output::number(pt.parameters[0]),
                        output::number(pt.parameters[1]),
                        if pt.stable { "yes" } else { "no" }.into(),
                        note,
                    ]);
                };
                for pt in &t.points {
                    let note = pt
                        .frequency
                        .map_or(String::new(), |w| format!("omega={}", output::number(w)));
                    add(pt, t.kind.label().into(), note);
                }
                for s in &t.special_points {
                    let note = s
                        .coefficients
                        .iter()
                        .map(|(n, v)| format!("{n}={}", output::number(*v)))
                        .collect::<Vec<_>>()
                        .join(" ");
                    add(&s.point, s.kind.to_string(), note);
                }
                // Points in the order of the curve; a special point after the point before it.
                let mut ranked: Vec<(f64, Vec<String>)> =
                    curve_order(t).into_iter().zip(entries).collect();
                ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
                rows.extend(ranked.into_iter().map(|(_, row)| row));
            }
            output::rows(&rows, format)
        }
    }
}

/// A rank along the curve for each point and then each special point of `t`: special points
/// go right after the nearest point.
fn curve_order(t: &Traced) -> Vec<f64> {
    let mut ranks: Vec<f64> = (0..t.points.len()).map(|i| i as f64).collect();
    for s in &t.special_points {
        let distance = |p: &CurvePoint| {
            p.state
                .iter()
                .zip(&s.point.state)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                + (p.parameters[0] - s.point.parameters[0]).powi(2)
                + (p.parameters[1] - s.point.parameters[1]).powi(2)
        };
        let nearest = (0..t.points.len())
            .min_by(|&i, &j| distance(&t.points[i]).total_cmp(&distance(&t.points[j])))
            .unwrap_or(0);
        ranks.push(nearest as f64 + 0.5);
    }
    ranks
}
