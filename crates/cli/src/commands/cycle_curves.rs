//! `slosh cycles … --curve lpc|pd --second P2=LO:HI`: the first fold (LPC) or period doubling
//! (PD) of each cycle branch followed in two parameters, both ways from where it was found.

use super::cycles::{Started, amplitude_cells, amplitude_columns, cycle_json};
use crate::Failure;
use crate::output::{self, Format};
use crate::plot::{self, Curve, Figure, Line, Marker, Plot, Shape};
use bifurcation::{
    CycleContinuation, CycleCurve, CycleCurveEnd, CycleCurvePoint, CycleCurveSpecialPoint,
    CycleOptions, SpecialKind, VectorField,
};
use serde_json::{Value, json};
use slosh_model::ModelInfo;

/// Which bifurcation of cycles `--curve` follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CurveKind {
    Lpc,
    Pd,
}

impl CurveKind {
    fn special(self) -> SpecialKind {
        match self {
            CurveKind::Lpc => SpecialKind::LPC,
            CurveKind::Pd => SpecialKind::PD,
        }
    }
}

/// A checked `--curve` request.
#[derive(Clone, Copy, Debug)]
pub struct Request {
    pub kind: CurveKind,
    /// The second parameter and its box.
    pub second: usize,
    pub bounds: (f64, f64),
}

/// Checks `--curve` and `--second NAME=LO:HI` (both or neither) against the model; the second
/// parameter is not the varied one and its value lies in its box.
pub fn request(
    info: &ModelInfo,
    kind: Option<CurveKind>,
    second: Option<&str>,
    varied: usize,
    parameters: &[f64],
) -> Result<Option<Request>, Failure> {
    let (kind, text) = match (kind, second) {
        (None, None) => return Ok(None),
        (Some(kind), Some(text)) => (kind, text),
        (Some(_), None) => {
            return Err(Failure::input(
                "--curve follows a fold or period doubling in two parameters: name the second \
                 and its range with --second NAME=LO:HI",
            )
            .at("--second"));
        }
        (None, Some(_)) => {
            return Err(Failure::input(
                "--second is the second parameter of a --curve: give --curve lpc or --curve pd",
            )
            .at("--curve"));
        }
    };
    let fail = |m: String| Failure::input(m).at("--second");
    let (name, lo, hi) = super::boundary::parse_range(text, "--second").map_err(fail)?;
    let second = info
        .parameter_index(&name)
        .map_err(|e| fail(format!("--second {text}: {e}")))?;
    if second == varied {
        return Err(fail(format!(
            "--second {name}: the second parameter must differ from --vary"
        )));
    }
    for x in [lo, hi] {
        if !info.parameters[second].allows(x) {
            return Err(fail(format!(
                "--second {text}: {} is outside the allowed range {} of `{name}`",
                output::number(x),
                info.parameters[second].range()
            )));
        }
    }
    let here = parameters[second];
    if !(lo <= here && here <= hi) {
        return Err(fail(format!(
            "--second {text}: the range must hold the value {name}={} the cycles are computed \
             at (set it with --set)",
            output::number(here)
        )));
    }
    Ok(Some(Request {
        kind,
        second,
        bounds: (lo, hi),
    }))
}

/// A curve traced both ways from its start, joined into one line.
pub struct Traced {
    pub origin: String,
    pub kind: SpecialKind,
    pub points: Vec<CycleCurvePoint>,
    pub special_points: Vec<CycleCurveSpecialPoint>,
    /// The end of the way towards smaller, then towards larger second parameter, each with
    /// the last point's two parameters.
    pub ends: [(CycleCurveEnd, [f64; 2]); 2],
}

/// The curves of the first LPC or PD of every branch, at most `options.max_points` points
/// each (both ways together); notes for branches without one or whose curve does not start.
pub fn follow<F: VectorField>(
    continuation: &CycleContinuation<F>,
    started: &[Started],
    request: &Request,
    options: &CycleOptions,
    vary: &str,
) -> (Vec<Traced>, Vec<String>) {
    let kind = request.kind.special();
    let mut traced = Vec::new();
    let mut notes = Vec::new();
    for (k, s) in started.iter().enumerate() {
        let Some(start) = s.cycles.special_points.iter().find(|p| p.kind == kind) else {
            notes.push(format!("--curve: cycle branch {} has no {kind}", k + 1));
            continue;
        };
        let way = |sign: f64, max_points: usize| -> Result<CycleCurve, String> {
            let options = CycleOptions {
                initial_step: sign * options.initial_step.abs(),
                max_points,
                ..*options
            };
            let mut observer = |_: &CycleCurvePoint| {};
            continuation
                .curve(
                    start,
                    request.second,
                    request.bounds,
                    &options,
                    &mut observer,
                )
                .map_err(|e| e.to_string())
        };
        let at = format!("{vary}={}", output::number(start.point.parameter));
        let down = way(-1.0, options.max_points);
        // The other way gets the points left (the start is shared); none when none are left.
        let left = |down: &CycleCurve| (options.max_points + 1).saturating_sub(down.points.len());
        let up = match &down {
            Ok(down) if left(down) < 2 => Ok(CycleCurve {
                points: down.points[..1].to_vec(),
                special_points: Vec::new(),
                end: CycleCurveEnd::PointLimit,
                ..down.clone()
            }),
            Ok(down) => way(1.0, left(down)),
            Err(e) => Err(e.clone()),
        };
        match (down, up) {
            (Ok(down), Ok(up)) => {
                let last = |c: &CycleCurve| {
                    c.points
                        .last()
                        .map_or([f64::NAN; 2], |p| [p.cycle.parameter, p.second])
                };
                let ends = [(down.end.clone(), last(&down)), (up.end.clone(), last(&up))];
                let mut points: Vec<CycleCurvePoint> = down.points.into_iter().rev().collect();
                points.extend(up.points.into_iter().skip(1));
                let mut special_points = down.special_points;
                special_points.extend(up.special_points);
                traced.push(Traced {
                    origin: format!("the {kind} of branch {} at {at}", k + 1),
                    kind,
                    points,
                    special_points,
                    ends,
                });
            }
            (Err(e), _) | (_, Err(e)) => notes.push(format!(
                "cannot follow the {kind} at {at} in two parameters: {e}"
            )),
        }
    }
    (traced, notes)
}

/// How one way of a curve ended: Err where it stopped short (partial), Ok with a note where
/// the curve itself ends.
fn ending(
    names: [&str; 2],
    k: usize,
    (end, last): &(CycleCurveEnd, [f64; 2]),
) -> Result<Option<String>, String> {
    let pair = |p: &[f64; 2]| {
        format!(
            "{}={}, {}={}",
            names[0],
            output::number(p[0]),
            names[1],
            output::number(p[1])
        )
    };
    match end {
        CycleCurveEnd::Bound { .. } => Ok(None),
        CycleCurveEnd::PointLimit => Err(format!(
            "curve {k} stopped at the point limit (--max-points counts both ways of a curve) \
             at {}: raise --max-points or --max-step",
            pair(last)
        )),
        CycleCurveEnd::HopfPoint { parameters } => Ok(Some(format!(
            "curve {k} ends near {} where its cycles shrink to the equilibrium: on a Hopf curve \
             (for an LPC curve, a Bautin point GH)",
            pair(parameters)
        ))),
        CycleCurveEnd::PeriodUnbounded { parameters, period } => Ok(Some(format!(
            "curve {k} ends at {} where the period {} exceeds --max-period: the cycles approach \
             a homoclinic orbit (or a very slow cycle) there",
            pair(parameters),
            output::number(*period)
        ))),
        CycleCurveEnd::Unresolved {
            parameters, reason, ..
        } => Err(format!(
            "curve {k} stopped at {}: {reason}",
            pair(parameters)
        )),
        CycleCurveEnd::Failed {
            parameters, reason, ..
        } => Err(format!(
            "curve {k} stopped at {}: {reason}; try a smaller --max-step or a finer mesh \
             (--ntst)",
            pair(parameters)
        )),
    }
}

/// The notes on the curves' ends (to standard error) and the reasons the run is partial.
pub fn endings(names: [&str; 2], traced: &[Traced]) -> (Vec<String>, Vec<String>) {
    let (mut notes, mut short) = (Vec::new(), Vec::new());
    for (k, t) in traced.iter().enumerate() {
        for end in &t.ends {
            match ending(names, k + 1, end) {
                Ok(note) => notes.extend(note),
                Err(reason) => short.push(reason),
            }
        }
    }
    (notes, short)
}

fn point_json(
    info: &ModelInfo,
    plan: &super::cycles::Plan,
    second: usize,
    p: &CycleCurvePoint,
    orbits: bool,
) -> Value {
    let mut v = cycle_json(info, plan, &p.cycle, orbits);
    v["params"][info.parameters[second].name] = json!(p.second);
    v["critical_multiplier_error"] = json!(p.critical_multiplier_error);
    if let Some(map) = v.as_object_mut() {
        map.remove("stable");
        map.remove("period_error");
    }
    v
}

fn end_json((end, last): &(CycleCurveEnd, [f64; 2])) -> Value {
    match end {
        CycleCurveEnd::Bound { parameter, value } => {
            json!({ "kind": "bound", "parameter": parameter, "at": value })
        }
        CycleCurveEnd::PointLimit => json!({ "kind": "point_limit", "parameters": last }),
        CycleCurveEnd::HopfPoint { parameters } => {
            json!({ "kind": "hopf_point", "parameters": parameters })
        }
        CycleCurveEnd::PeriodUnbounded { parameters, period } => {
            json!({ "kind": "period_unbounded", "parameters": parameters, "period": period })
        }
        CycleCurveEnd::Unresolved {
            parameters,
            period,
            reason,
        } => {
            json!({ "kind": "unresolved", "parameters": parameters, "period": period, "reason": reason })
        }
        CycleCurveEnd::Failed {
            parameters, reason, ..
        } => json!({ "kind": "failed", "parameters": parameters, "reason": reason }),
    }
}

/// The curves as JSON values.
pub fn json(
    info: &ModelInfo,
    plan: &super::cycles::Plan,
    request: &Request,
    traced: &[Traced],
    orbits: bool,
) -> Value {
    traced
        .iter()
        .enumerate()
        .map(|(k, t)| {
            json!({
                "curve": k + 1,
                "kind": t.kind.to_string(),
                "origin": t.origin,
                "parameters": [info.parameters[plan.index()].name, info.parameters[request.second].name],
                "points": t.points.iter().map(|p| point_json(info, plan, request.second, p, orbits)).collect::<Vec<_>>(),
                "special_points": t.special_points.iter().map(|s| {
                    let mut v = point_json(info, plan, request.second, &s.point, false);
                    v["kind"] = json!(s.kind.to_string());
                    v["note"] = json!(s.note);
                    v
                }).collect::<Vec<_>>(),
                "ends": t.ends.iter().map(end_json).collect::<Vec<_>>(),
            })
        })
        .collect()
}

/// The curves as a table or CSV: one row per point, then (in a table) a line per curve.
pub fn rows(info: &ModelInfo, names: [&str; 2], traced: &[Traced], format: Format) -> String {
    let csv = format == Format::Csv;
    let mut header = vec![
        "curve".to_string(),
        "kind".into(),
        names[0].to_string(),
        names[1].to_string(),
        "period".into(),
    ];
    header.extend(amplitude_columns(info, csv));
    header.extend([
        "critical error".into(),
        "trivial error".into(),
        "unstable".into(),
    ]);
    let mut rows = vec![header];
    for (k, t) in traced.iter().enumerate() {
        for p in &t.points {
            let c = &p.cycle;
            let mut row = vec![
                (k + 1).to_string(),
                t.kind.to_string(),
                output::number(c.parameter),
                output::number(p.second),
                output::number(c.period),
            ];
            row.extend(amplitude_cells(c, csv));
            row.push(output::number(p.critical_multiplier_error));
            row.push(output::number(c.trivial_multiplier_error));
            row.push(c.unstable.to_string());
            rows.push(row);
        }
    }
    let mut out = output::rows(&rows, format);
    if csv {
        return out;
    }
    for (k, t) in traced.iter().enumerate() {
        out.push_str(&format!(
            "{} curve {} from {}: {} points\n",
            t.kind,
            k + 1,
            t.origin,
            t.points.len()
        ));
        for s in &t.special_points {
            out.push_str(&format!(
                "curve {}: {} at {}={}, {}={}: {}\n",
                k + 1,
                s.kind,
                names[0],
                output::number(s.point.cycle.parameter),
                names[1],
                output::number(s.point.second),
                s.note
            ));
        }
    }
    out
}

/// The curves in the plane of the two parameters.
pub fn diagram(info: &ModelInfo, indices: [usize; 2], traced: &[Traced]) -> Plot {
    let [a, b] = indices.map(|i| &info.parameters[i]);
    let mut figure = Figure {
        title: format!(
            "{}: {} of cycles in ({}, {})",
            info.name,
            traced
                .iter()
                .map(|t| t.kind.to_string())
                .collect::<std::collections::BTreeSet<_>>()
                .into_iter()
                .collect::<Vec<_>>()
                .join(" and "),
            plot::symbol(a.name),
            plot::symbol(b.name)
        ),
        x_label: plot::axis_label(a.name, a.unit),
        y_label: plot::axis_label(b.name, b.unit),
        ..Default::default()
    };
    for (k, t) in traced.iter().enumerate() {
        figure.curves.push(Curve {
            points: t
                .points
                .iter()
                .map(|p| (p.cycle.parameter, p.second))
                .collect(),
            line: Line::Solid,
            colour: k,
            label: Some(format!("{} curve {}", t.kind, k + 1)),
        });
        figure
            .markers
            .extend(t.special_points.iter().map(|s| Marker {
                at: (s.point.cycle.parameter, s.point.second),
                label: s.kind.to_string(),
                shape: Shape::Dot,
            }));
        for (end, _) in &t.ends {
            if let CycleCurveEnd::HopfPoint { parameters } = end {
                figure.markers.push(Marker {
                    at: (parameters[0], parameters[1]),
                    label: "HB".into(),
                    shape: Shape::Dot,
                });
            }
        }
    }
    Plot::Lines(figure)
}
