//! `slosh boundary MODEL --vary P1,P2`: stability boundaries in two parameters.

use crate::files::{FileId, Files};
use crate::output::{self, Format};
use crate::plot::{self, Curve, Figure, Marker, Plot, Shape};
use crate::{Failure, Io};
use bifurcation::{
    ContinuationOptions, CurveContinuation, CurveEnd, CurveKind, CurveOptions, CurvePoint,
    CurveSpecialPoint, EquilibriumContinuation, SpecialKind, StartError,
};
use serde_json::{Map, Value, json};
use slosh_model::{ModelField, ModelInfo};

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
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
    /// must then be finite). Negative bounds work as written: `--range beta=-1:2`.
    #[arg(long, value_name = "NAME=LO:HI")]
    range: Vec<String>,
    /// Which special point of the sweep in P1 the boundary starts from: `lp` (fold), `bp`
    /// (branch point) or `hb` (Hopf); default: the first one found.
    #[arg(long, value_enum)]
    kind: Option<StartKind>,
    /// The guess of the equilibrium `name=value,...` that the sweep in P1 starts from (default:
    /// the zero state); a guess on another branch finds its folds.
    #[arg(long, value_name = "NAME=VALUE,...")]
    guess: Vec<String>,
    /// Start from a special point of a previous `slosh continue ... --format json` (or a job
    /// study's JSON result) instead of a sweep in P1: the first of the kind --kind asks for.
    #[arg(long, value_name = "FILE.json")]
    from_special: Option<std::path::PathBuf>,
    /// Which special point of --from-special, counting from 1 in its `special_points` list.
    #[arg(long, value_name = "N", requires = "from_special", value_parser = super::count)]
    special_index: Option<usize>,
    /// Trace the boundary towards increasing P2 (`up`), decreasing P2 (`down`), or `both`.
    #[arg(long, value_enum, default_value_t = Direction::Both)]
    direction: Direction,
    #[command(flatten)]
    steps: super::Steps,
    #[command(flatten)]
    plot: super::PlotArgs,
    /// Mark a point in the figure, with a legend entry: the values of the two varied
    /// parameters, and of any others the point stands for (named in its entry), e.g. the
    /// paper's example `--mark kbar=10,eps=0.253,beta=1.5`.
    #[arg(long, value_name = "NAME=VALUE,...", allow_hyphen_values = true)]
    mark: Vec<String>,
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

/// Where along P2 the boundary is traced from its start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Direction {
    Up,
    Down,
    Both,
}

/// One traced boundary: its family value, kind, points and codimension-two points.
struct Traced {
    family: Option<(String, f64)>,
    kind: CurveKind,
    points: Vec<CurvePoint>,
    special_points: Vec<CurveSpecialPoint>,
}

/// The special point a curve starts from, read from an earlier run's JSON.
struct GivenStart {
    kind: SpecialKind,
    parameters: Vec<f64>,
    state: Vec<f64>,
}

/// A checked `boundary`.
pub struct Plan {
    model: &'static dyn slosh_model::Model,
    indices: [usize; 2],
    base: Vec<f64>,
    bounds: [(f64, f64); 2],
    families: Vec<Option<(String, f64, usize)>>,
    guess: Vec<f64>,
    /// Whether --guess was given (the sweep then starts at P1's current value).
    guessed: bool,
    given: Option<GivenStart>,
    steps: super::steps::Resolved,
    figures: super::Figures,
    /// The point --mark asks for, in the plane of the two parameters, and its legend entry.
    mark: Option<Mark>,
    /// The parameters --set fixes, for the title.
    fixed: Vec<(usize, f64)>,
    out: Option<FileId>,
}

/// A point of the figure and its legend entry.
type Mark = ((f64, f64), String);

/// The point of `--mark`: both varied parameters given, every name a parameter.
fn parse_mark(
    info: &ModelInfo,
    indices: [usize; 2],
    items: &[String],
) -> Result<Option<Mark>, Failure> {
    if items.is_empty() {
        return Ok(None);
    }
    let fail = |m: String| Failure::input(m).at("--mark");
    let pairs = crate::assignments::parse("--mark", items).map_err(fail)?;
    let mut at = [None, None];
    let mut label = Vec::new();
    for (name, value) in &pairs {
        let i = info
            .parameter_index(name)
            .map_err(|e| fail(format!("--mark: {e}")))?;
        let p = &info.parameters[i];
        if !p.allows(*value) {
            return Err(fail(format!(
                "--mark: {name} = {} is outside its range {}",
                output::number(*value),
                p.range()
            )));
        }
        if let Some(j) = indices.iter().position(|&k| k == i) {
            at[j] = Some(*value);
        }
        label.push(format!(
            "{} = {}",
            plot::symbol(name),
            crate::numbers::shown(*value)
        ));
    }
    match at {
        [Some(x), Some(y)] => Ok(Some(((x, y), label.join(", ")))),
        _ => Err(fail(format!(
            "--mark needs the values of both varied parameters, {} and {}",
            info.parameters[indices[0]].name, info.parameters[indices[1]].name
        ))),
    }
}

/// `NAME=LO:HI` as given to `option`.
pub fn parse_range(text: &str, option: &str) -> Result<(String, f64, f64), String> {
    let (name, bounds) = text
        .split_once('=')
        .ok_or_else(|| format!("{option} `{text}`: expected NAME=LO:HI, e.g. beta=0:4"))?;
    let (lo, hi) = bounds
        .split_once(':')
        .ok_or_else(|| format!("{option} `{text}`: expected NAME=LO:HI, e.g. beta=0:4"))?;
    let number = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("{option} `{text}`: `{s}` is not a finite number"))
    };
    let (lo, hi) = (number(lo)?, number(hi)?);
    if lo >= hi {
        return Err(format!(
            "{option} `{text}`: the lower bound must be below the upper"
        ));
    }
    Ok((name.trim().to_string(), lo, hi))
}

/// The special point of a `continue` JSON result that `args` asks for.
fn given_start(
    info: &ModelInfo,
    path: &std::path::Path,
    index: Option<usize>,
    kind: Option<StartKind>,
) -> Result<GivenStart, Failure> {
    let fail = |m: String| {
        Failure::input(format!("--from-special {}: {m}", path.display())).at("--from-special")
    };
    let text = std::fs::read_to_string(path).map_err(|e| fail(format!("cannot read it: {e}")))?;
    let value: Value = serde_json::from_str(&text).map_err(|e| fail(format!("not JSON: {e}")))?;
    if let Some(model) = value.get("model").and_then(Value::as_str)
        && model != info.name
    {
        return Err(fail(format!(
            "its special points are of the model `{model}`, not `{}`",
            info.name
        )));
    }
    let specials = value
        .get("special_points")
        .and_then(Value::as_array)
        .ok_or_else(|| {
            fail("no `special_points` list (a `slosh continue --format json` result)".into())
        })?;
    let is_start = |s: &&Value| {
        let k = s.get("kind").and_then(Value::as_str).unwrap_or("");
        match kind {
            Some(kind) => k == kind.special().to_string(),
            None => matches!(k, "LP" | "BP" | "HB"),
        }
    };
    let chosen = match index {
        Some(0) => return Err(fail("--special-index counts from 1".into())),
        Some(n) => specials
            .get(n - 1)
            .ok_or_else(|| fail(format!("it has {} special points, not {n}", specials.len())))?,
        None => specials.iter().find(is_start).ok_or_else(|| {
            fail("it has no fold, branch or Hopf point of the kind asked for".into())
        })?,
    };
    let kind = match chosen.get("kind").and_then(Value::as_str) {
        Some("LP") => SpecialKind::LP,
        Some("BP") => SpecialKind::BP,
        Some("HB") => SpecialKind::HB,
        other => {
            return Err(fail(format!(
                "special point {} is {}, not a fold, branch or Hopf point",
                index.unwrap_or(1),
                other.unwrap_or("of no kind")
            )));
        }
    };
    let numbers = |key: &str, names: &[&str]| -> Result<Vec<f64>, Failure> {
        let map = chosen
            .get(key)
            .and_then(Value::as_object)
            .ok_or_else(|| fail(format!("the special point has no `{key}`")))?;
        if let Some(unknown) = map.keys().find(|k| !names.contains(&k.as_str())) {
            return Err(fail(format!(
                "the special point's `{key}` has `{unknown}`, which `{}` does not",
                info.name
            )));
        }
        names
            .iter()
            .map(|n| {
                map.get(*n)
                    .and_then(Value::as_f64)
                    .ok_or_else(|| fail(format!("the special point's `{key}` has no number `{n}`")))
            })
            .collect()
    };
    Ok(GivenStart {
        kind,
        parameters: numbers("params", &info.parameter_names())?,
        state: numbers("state", info.state_names)?,
    })
}

pub fn plan(args: &Args, files: &mut Files) -> Result<Plan, Failure> {
    let model = super::find_model(&args.name)?;
    let info = model.info();
    let vary = |m: String| Failure::input(m).at("--vary");
    let names: Vec<&str> = args.vary.split(',').map(str::trim).collect();
    let [first, second] = names.as_slice() else {
        return Err(vary(format!(
            "--vary `{}`: give two parameters, e.g. --vary eps,beta",
            args.vary
        )));
    };
    let indices = [
        info.parameter_index(first)
            .map_err(|e| vary(e.to_string()))?,
        info.parameter_index(second)
            .map_err(|e| vary(e.to_string()))?,
    ];
    if indices[0] == indices[1] {
        return Err(vary("--vary: the two parameters must differ".into()));
    }
    let given = args
        .from_special
        .as_ref()
        .map(|path| given_start(info, path, args.special_index, args.kind))
        .transpose()?;
    let mut base = super::parameters(model, &args.parameters)?;
    if let Some(g) = &given {
        // The earlier run's parameters, with this run's --set on top.
        base = g.parameters.clone();
        for (k, value) in args.parameters.overrides(info)? {
            base[k] = value;
        }
        info.check_parameters(&base)
            .map_err(|e| Failure::input(format!("--from-special: {e}")).at("--from-special"))?;
        if args.family.is_some() {
            return Err(Failure::input(
                "--family starts one boundary per value from a sweep; --from-special gives one start",
            )
            .at("--family"));
        }
    }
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
    let range = |m: String| Failure::input(m).at("--range");
    let mut ranged: Vec<(usize, &str)> = Vec::new();
    for text in &args.range {
        let (name, lo, hi) = parse_range(text, "--range").map_err(range)?;
        let i = info
            .parameter_index(&name)
            .map_err(|e| range(e.to_string()))?;
        let Some(j) = indices.iter().position(|&k| k == i) else {
            return Err(range(format!(
                "--range {name}: `{name}` is not one of the varied parameters {}",
                args.vary
            )));
        };
        if let Some((_, first)) = ranged.iter().find(|(k, _)| *k == j) {
            return Err(range(format!(
                "--range {text}: `{name}` has a range already (--range {first}): give one \
                 range per parameter"
            )));
        }
        ranged.push((j, text));
        for x in [lo, hi] {
            if !info.parameters[i].allows(x) {
                return Err(range(format!(
                    "--range {text}: {} is outside the allowed range {} of `{name}`",
                    output::number(x),
                    info.parameters[i].range()
                )));
            }
        }
        bounds[j] = (lo, hi);
    }
    for (j, &i) in indices.iter().enumerate() {
        if !bounds[j].0.is_finite() || !bounds[j].1.is_finite() {
            return Err(range(format!(
                "`{}` has an unbounded range {}: give --range {}=LO:HI",
                info.parameters[i].name,
                info.parameters[i].range(),
                info.parameters[i].name
            )));
        }
    }
    if let Some(g) = &given {
        for (j, &i) in indices.iter().enumerate() {
            let x = g.parameters[i];
            if x < bounds[j].0 || x > bounds[j].1 {
                return Err(Failure::input(format!(
                    "--from-special: its {} = {} is outside the box [{}, {}]",
                    info.parameters[i].name,
                    output::number(x),
                    bounds[j].0,
                    bounds[j].1
                ))
                .at("--from-special"));
            }
        }
    }
    let families: Vec<Option<(String, f64, usize)>> = match &args.family {
        None => vec![None],
        Some(text) => {
            let f = super::family(info, text, &indices)?;
            args.parameters
                .refuse_varied(info, &[f.index], "--family")?;
            f.values
                .iter()
                .map(|&v| Some((f.name.clone(), v, f.index)))
                .collect()
        }
    };
    let diagonal = (bounds[0].1 - bounds[0].0).hypot(bounds[1].1 - bounds[1].0);
    let steps = args.steps.resolve(diagonal / 100.0, info.ny())?;
    let guess = super::state(info, "--guess", &args.guess)?;
    Ok(Plan {
        model,
        indices,
        base,
        bounds,
        families,
        guess,
        guessed: !args.guess.is_empty(),
        given,
        steps,
        figures: args.plot.stage(files)?,
        mark: if !args.mark.is_empty() && args.plot.plot.is_empty() {
            return Err(Failure::input(
                "--mark marks a point in what --plot draws: give --plot too",
            )
            .at("--mark"));
        } else {
            parse_mark(info, indices, &args.mark)?
        },
        fixed: args.parameters.overrides(info)?,
        out: output::stage_out(files, &args.out)?,
    })
}

/// The special point the sweep in the first parameter finds, at the current value of the
/// second (moved into the box, where it lies outside).
fn search(
    plan: &Plan,
    field: &ModelField,
    p: &mut [f64],
    kind: Option<StartKind>,
    label: &str,
) -> Result<bifurcation::SpecialPoint, Failure> {
    let info = plan.model.info();
    let [i1, i2] = plan.indices;
    let [b1, b2] = plan.bounds;
    if p[i2] < b2.0 || p[i2] > b2.1 {
        let middle = 0.5 * (b2.0 + b2.1);
        if !crate::quiet() {
            eprintln!(
                "note: {} = {} is outside its box [{}, {}]; the boundary is searched at {} = {middle}",
                info.parameters[i2].name, p[i2], b2.0, b2.1, info.parameters[i2].name
            );
        }
        p[i2] = middle;
    }
    // From the low end of the box; from the current value of P1, both ways, with a guess
    // (the branch through it need not reach the low end).
    let start = if plan.guessed {
        p[i1].clamp(b1.0, b1.1)
    } else {
        b1.0
    };
    let span = b1.1 - b1.0;
    let mut specials = Vec::new();
    let mut stopped = String::new();
    for direction in [1.0, -1.0] {
        if (direction > 0.0 && start >= b1.1)
            || (direction < 0.0 && (start <= b1.0 || !plan.guessed))
        {
            continue;
        }
        p[i1] = start;
        let branch = EquilibriumContinuation {
            field,
            parameters: p.to_vec(),
            index: i1,
        }
        .run(
            &plan.guess,
            &ContinuationOptions {
                min: b1.0,
                max: b1.1,
                initial_step: direction * span / 250.0,
                min_step: span * 1e-12,
                max_step: span / 50.0,
                max_points: 20_000,
                ..Default::default()
            },
        )
        .map_err(|e| {
            Failure::runtime(format!(
                "cannot start{label}: {}",
                super::continuation::start_failure(info, &e)
            ))
        })?;
        if !matches!(branch.termination, bifurcation::Termination::Bound(_)) {
            stopped = format!(" (the sweep stopped early: {:?})", branch.termination);
        }
        specials.extend(
            branch
                .special_points
                .into_iter()
                .map(|s| ((s.point.parameter - start).abs(), s)),
        );
    }
    specials.sort_by(|a, b| a.0.total_cmp(&b.0));
    let wanted = |k: SpecialKind| match kind {
        Some(kind) => kind.special() == k,
        None => matches!(k, SpecialKind::LP | SpecialKind::BP | SpecialKind::HB),
    };
    if let Some((_, special)) = specials.into_iter().find(|(_, s)| wanted(s.kind)) {
        return Ok(special);
    }
    let what = match kind {
        Some(StartKind::Lp) => "fold",
        Some(StartKind::Bp) => "branch point",
        Some(StartKind::Hb) => "Hopf point",
        None => "fold, branch point or Hopf point",
    };
    Err(Failure::runtime(format!(
        "no {what}{label} for {} in [{}, {}] at {}={} on the branch through the guess{stopped}: \
         no stability boundary of that kind crosses there (a --guess on another branch, or \
         --from-special, starts elsewhere)",
        info.parameters[i1].name,
        output::number(b1.0),
        output::number(b1.1),
        info.parameters[i2].name,
        output::number(p[i2])
    )))
}

pub fn run(args: &Args, io: &mut Io) -> Result<(), Failure> {
    let plan = plan(args, io.files)?;
    let model = plan.model;
    let info = model.info();
    let indices = plan.indices;
    let names = indices.map(|i| info.parameters[i].name);
    let field = ModelField::new(model);
    let mut traced = Vec::new();
    let mut shortfalls = Vec::new();
    for family in &plan.families {
        let mut p = plan.base.clone();
        if let Some((_, value, i)) = family {
            p[*i] = *value;
        }
        let label = family
            .as_ref()
            .map_or(String::new(), |(n, v, _)| format!(" at {n}={v}"));
        let (kind, state) = match &plan.given {
            Some(g) => (g.kind, g.state.clone()),
            None => {
                let special = search(&plan, &field, &mut p, args.kind, &label)?;
                p[indices[0]] = special.point.parameter;
                (special.kind, special.point.state)
            }
        };
        let kind = match kind {
            SpecialKind::BP => CurveKind::BranchPoint,
            SpecialKind::HB => CurveKind::Hopf,
            _ => CurveKind::Fold,
        };
        let curve = CurveContinuation {
            field: &field,
            parameters: p.clone(),
            indices,
            kind,
        };
        let directions: &[f64] = match args.direction {
            Direction::Both => &[-1.0, 1.0],
            Direction::Up => &[1.0],
            Direction::Down => &[-1.0],
        };
        let mut halves = Vec::new();
        let mut special_points = Vec::new();
        for &direction in directions {
            let options = CurveOptions {
                initial_step: direction * plan.steps.first,
                min_step: plan.steps.min,
                max_step: plan.steps.max,
                max_points: plan.steps.max_points,
                bounds: plan.bounds,
                ..Default::default()
            };
            // The start must be the singular point it was said to be: Newton (with the
            // first parameter free) must not have gone far to find one, nor out of the box.
            let verify = |start: [f64; 2]| -> Result<(), Failure> {
                let moved = (0..2).any(|j| {
                    let given = p[indices[j]];
                    (start[j] - given).abs() > 1e-6 * (1.0 + given.abs())
                });
                let outside =
                    (0..2).any(|j| start[j] < plan.bounds[j].0 || start[j] > plan.bounds[j].1);
                if !(moved || outside) {
                    return Ok(());
                }
                Err(Failure::input(format!(
                    "the start{label} is not a {} at {} = {}, {} = {}: the nearest Newton \
                     finds is at ({}, {}){}",
                    kind.label(),
                    names[0],
                    output::number(p[indices[0]]),
                    names[1],
                    output::number(p[indices[1]]),
                    output::number(start[0]),
                    output::number(start[1]),
                    if outside { ", outside the box" } else { "" }
                ))
                .at(if plan.given.is_some() {
                    "--from-special"
                } else {
                    "--vary"
                }))
            };
            let c =
                curve.run(&state, &options).map_err(|e| {
                    if let StartError::SymmetryBroken { start, .. }
                    | StartError::NotSpecial { start, .. } = e
                        && let Err(not_there) = verify(start)
                    {
                        return not_there;
                    }
                    let hint = match e {
                        StartError::SymmetryBroken { .. } => format!(
                            " (--kind lp, with a --guess on a folding branch at {} ≠ its symmetric \
                         value, or --from-special with a fold point LP of `slosh continue ... \
                         --format json`)",
                            names[1]
                        ),
                        StartError::NotSpecial { .. } if plan.given.is_some() => {
                            " (--kind, or the special point's `kind` in --from-special)".to_string()
                        }
                        _ => String::new(),
                    };
                    let message = format!(
                        "cannot trace the boundary{label}: {}{hint}",
                        super::continuation::start_failure(info, &e)
                    );
                    // Asking for a curve the start or the parameters cannot have is a request to
                    // change, not a computation that failed; so is a given special point that
                    // Newton finds no curve point near.
                    let option = if plan.given.is_some() {
                        "--from-special"
                    } else {
                        "--vary"
                    };
                    match e {
                    StartError::SymmetryBroken { .. } | StartError::NotSpecial { .. } => {
                        Failure::input(message).at(option)
                    }
                    StartError::NoEquilibrium(_) if plan.given.is_some() => Failure::input(format!(
                        "{message}: the point of --from-special is not a {} of this model at \
                         these parameters",
                        kind.label()
                    ))
                    .at(option),
                    _ => Failure::runtime(message),
                }
                })?;
            if let Some(start) = c.points.first() {
                verify([start.parameters[0], start.parameters[1]])?;
            }
            let at = |c: &bifurcation::Curve| {
                c.points.last().map_or(String::new(), |q| {
                    format!(
                        " at ({}, {}) = ({}, {})",
                        names[0],
                        names[1],
                        output::number(q.parameters[0]),
                        output::number(q.parameters[1])
                    )
                })
            };
            let towards = if direction > 0.0 { "up" } else { "down" };
            match &c.end {
                CurveEnd::PointLimit => shortfalls.push(format!(
                    "the boundary{label} ({towards}) stopped at the point limit ({} points){}, \
                     before the edge of the box: raise --max-points or --max-step",
                    plan.steps.max_points,
                    at(&c)
                )),
                CurveEnd::Failed(reason) => shortfalls.push(format!(
                    "the boundary{label} ({towards}) could not be traced to the edge of the box: \
                     {reason}"
                )),
                CurveEnd::Boundary | CurveEnd::BogdanovTakens => {}
            }
            special_points.extend(c.special_points);
            halves.push((direction, c.points));
        }
        let mut points: Vec<CurvePoint> = Vec::new();
        for (direction, half) in halves {
            if direction < 0.0 {
                points.extend(half.into_iter().rev());
            } else {
                // The start is already there when the other half came first.
                let skip = usize::from(!points.is_empty());
                points.extend(half.into_iter().skip(skip));
            }
        }
        traced.push(Traced {
            family: family.as_ref().map(|(n, v, _)| (n.clone(), *v)),
            kind,
            points,
            special_points,
        });
    }
    super::draw(io.files, &plan.figures, || {
        let mut plot = figure(model, &plan.base, indices, plan.bounds, &traced);
        if let Plot::Lines(f) = &mut plot {
            f.title.push_str(&plot::fixed_text(info, &plan.fixed));
            if let Some((at, label)) = &plan.mark {
                f.markers.push(Marker {
                    at: *at,
                    label: String::new(),
                    shape: Shape::Diamond,
                });
                f.keys.push((Shape::Diamond, label.clone()));
            }
        }
        plot
    })?;
    let partial = (!shortfalls.is_empty()).then(|| shortfalls.join("; "));
    let text = render(
        info,
        &plan.base,
        indices,
        &traced,
        args.format,
        partial.as_deref(),
    );
    io.emit(plan.out, &text)?;
    Failure::unless_short(&shortfalls)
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
            .map(|(n, v)| format!("{} = {}", plot::symbol(n), crate::numbers::shown(*v)))
    };
    for (k, t) in traced.iter().enumerate() {
        figure.curves.push(Curve {
            points: t
                .points
                .iter()
                .map(|p| (p.parameters[0], p.parameters[1]))
                .collect(),
            line: plot::Line::Solid,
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
                let (_, classification, _) = slosh_model::sweep::stability(
                    model,
                    &p,
                    &guess,
                    slosh_model::sweep::Measure::Stability,
                );
                classification.map(|c| c.unstable)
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
    partial: Option<&str>,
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
                    "stability": pt.stability,
                    "unstable": pt.unstable,
                    "neutral": pt.neutral,
                    "resolution": pt.resolution,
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
                            .map(|(n, v)| (n.clone(), json!(v.value)))
                            .collect();
                        let errors: Map<String, Value> = s
                            .coefficients
                            .iter()
                            .map(|(n, v)| (n.clone(), json!(v.error)))
                            .collect();
                        // The single normal-form coefficient where there is one (as `continue`
                        // reports it), and all of them by name.
                        value["coefficient"] = match s.coefficients.as_slice() {
                            [(_, c)] => json!(c.value),
                            _ => Value::Null,
                        };
                        value["coefficient_error"] = match s.coefficients.as_slice() {
                            [(_, c)] => json!(c.error),
                            _ => Value::Null,
                        };
                        value["coefficients"] = Value::Object(coefficients);
                        value["coefficient_errors"] = Value::Object(errors);
                        value["note"] = json!(s.note);
                        value
                    })
                })
                .collect();
            output::json(&json!({
                "model": info.name,
                "vary": names,
                "curves": curves,
                "special_points": special_points,
                "complete": partial.is_none(),
                "stopped": partial,
            }))
        }
        Format::Csv | Format::Table => {
            let mut rows = vec![vec![
                "family".to_string(),
                "kind".into(),
                names[0].into(),
                names[1].into(),
                "stability".into(),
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
                        pt.stability.to_string(),
                        note,
                    ]);
                };
                // A cell `name=value` is not rounded by the table: rounded here.
                let number = |x: f64| match format {
                    Format::Csv => output::number(x),
                    _ => crate::numbers::shown(x),
                };
                for pt in &t.points {
                    let note = pt
                        .frequency
                        .map_or(String::new(), |w| format!("omega={}", number(w)));
                    add(pt, t.kind.label().into(), note);
                }
                for s in &t.special_points {
                    let note = s
                        .coefficients
                        .iter()
                        .map(|(n, v)| format!("{n}={}±{}", number(v.value), number(v.error)))
                        .chain(s.note.clone())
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
            let mut text = output::rows(&rows, format);
            if let Some(reason) = partial {
                text.push_str(&output::partial_line(reason));
            }
            text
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
