//! `slosh boundary MODEL --vary P1,P2`: stability boundaries in two parameters.

use crate::Failure;
use crate::output::{self, Format};
use bifurcation::{
    ContinuationOptions, CurveContinuation, CurveKind, CurveOptions, CurvePoint,
    EquilibriumContinuation, SpecialKind,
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
    /// Other parameter values `name=value,...`.
    #[arg(long, value_name = "NAME=VALUE,...")]
    set: Vec<String>,
    /// One boundary per value of another parameter: `--family kbar=5,10,15,20`.
    #[arg(long, value_name = "NAME=V1,V2,...")]
    family: Option<String>,
    /// The box of a varied parameter, `--range beta=0:4` (default: its allowed range, which
    /// must then be finite).
    #[arg(long, value_name = "NAME=LO:HI")]
    range: Vec<String>,
    /// Largest arclength step along the boundary (default: 1/100 of the box diagonal).
    #[arg(long)]
    max_step: Option<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Write the output to this file instead of the terminal.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

/// One traced boundary: its family value, kind and points.
struct Traced {
    family: Option<(String, f64)>,
    kind: CurveKind,
    points: Vec<CurvePoint>,
}

fn parse_range(text: &str) -> Result<(String, f64, f64), String> {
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
    let base = super::parameters(model, &args.set)?;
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
            let pairs = text.split_once('=').ok_or_else(|| {
                Failure::input(format!("--family `{text}`: expected NAME=V1,V2,..."))
            })?;
            let i = info
                .parameter_index(pairs.0.trim())
                .map_err(Failure::input)?;
            let mut list = Vec::new();
            for v in pairs.1.split(',') {
                let x: f64 = v
                    .trim()
                    .parse()
                    .map_err(|_| Failure::input(format!("--family: `{v}` is not a number")))?;
                if !info.parameters[i].allows(x) {
                    return Err(Failure::input(format!(
                        "--family: {}={x} is outside its allowed range {}",
                        pairs.0.trim(),
                        info.parameters[i].range()
                    )));
                }
                list.push(Some((pairs.0.trim().to_string(), x, i)));
            }
            list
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
        let Some(special) = branch
            .special_points
            .iter()
            .find(|s| matches!(s.kind, SpecialKind::BP | SpecialKind::LP))
        else {
            return Err(Failure::runtime(format!(
                "no fold or branch point{label} for {first} in [{}, {}] at {second}={}: no static stability boundary crosses there",
                bounds[0].0, bounds[0].1, p[indices[1]]
            )));
        };
        let kind = if special.kind == SpecialKind::BP {
            CurveKind::BranchPoint
        } else {
            CurveKind::Fold
        };
        p[indices[0]] = special.point.parameter;
        let curve = CurveContinuation {
            field: &field,
            parameters: p.clone(),
            indices,
            kind,
        };
        let mut halves = Vec::new();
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
            if let Some(reason) = c.failure {
                return Err(Failure::runtime(format!(
                    "the boundary{label} could not be traced to the edge of the box: {reason}"
                )));
            }
            halves.push(c.points);
        }
        let mut points: Vec<CurvePoint> = halves[0].iter().rev().cloned().collect();
        points.extend(halves[1].iter().skip(1).cloned());
        traced.push(Traced {
            family: family.map(|(n, v, _)| (n, v)),
            kind,
            points,
        });
    }
    let text = render(info, &base, indices, &traced, args.format);
    match &args.out {
        Some(path) => {
            std::fs::write(path, &text)
                .map_err(|e| Failure::input(format!("cannot write {}: {e}", path.display())))?;
            Ok(String::new())
        }
        None => Ok(text),
    }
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
    match format {
        Format::Json => {
            let curves: Vec<Value> = traced
                .iter()
                .map(|t| {
                    let points: Vec<Value> = t
                        .points
                        .iter()
                        .map(|pt| {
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
                            json!({ "params": params, "state": state })
                        })
                        .collect();
                    json!({
                        "family": t.family.as_ref().map(|(n, v)| json!({ n.clone(): v })),
                        "kind": if t.kind == CurveKind::BranchPoint { "BP" } else { "LP" },
                        "points": points,
                    })
                })
                .collect();
            output::json(
                &json!({ "model": info.name, "vary": names, "curves": curves, "special_points": [] }),
            )
        }
        Format::Csv | Format::Table => {
            let mut rows = vec![vec![
                "family".to_string(),
                "kind".into(),
                names[0].into(),
                names[1].into(),
            ]];
            for t in traced {
                for pt in &t.points {
                    rows.push(vec![
                        t.family
                            .as_ref()
                            .map_or(String::new(), |(n, v)| format!("{n}={v}")),
                        if t.kind == CurveKind::BranchPoint {
                            "BP"
                        } else {
                            "LP"
                        }
                        .into(),
                        output::number(pt.parameters[0]),
                        output::number(pt.parameters[1]),
                    ]);
                }
            }
            if format == Format::Csv {
                output::csv(&rows)
            } else {
                output::table(&rows)
            }
        }
    }
}
