//! `slosh sweep MODEL --grid P=LO:HI:N ...`: a stability map over a parameter grid, and
//! `slosh sweep-merge` to join the slices of a sharded sweep.

use crate::files::{FileId, Files};
use crate::output::{self, Format};
use crate::plot::{self, Figure, HeatMap, Plot};
use crate::{Failure, Io};
use serde_json::json;
use slosh_model::sweep::{Axis, Measure, SweepPoint, grid_size, shard_range};
use std::io::IsTerminal;

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Model name (see `slosh models`).
    name: String,
    /// A grid axis `name=from:to:points`; several give a grid of that dimension.
    #[arg(long, value_name = "NAME=FROM:TO:POINTS", required = true)]
    grid: Vec<String>,
    #[command(flatten)]
    parameters: super::ParameterArgs,
    /// Initial guess of the steady state at every point `name=value,...` (unlisted states are 0).
    #[arg(long, value_name = "NAME=VALUE,...")]
    guess: Vec<String>,
    /// Compute only slice i of N (`--shard 0/3`); `slosh sweep-merge` joins the CSV slices.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// The stability alone, without the eigenvalues where the Routh–Hurwitz criterion decides
    /// it beyond rounding (the same classification but at eigenvalues too ill-conditioned for
    /// theirs; about twice as fast where most points are off the imaginary axis):
    /// `largest_real_part` is not computed.
    #[arg(long)]
    stability_only: bool,
    /// Draw the map: a heat map of the number of unstable eigenvalues for two parameters,
    /// the largest real part for one.
    #[command(flatten)]
    plot: super::PlotArgs,
    /// Output format (CSV with its provenance in `#` lines, which `sweep-merge` checks; JSON;
    /// or a table, CSV aligned).
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    format: Format,
    /// Write the output to this file instead of the terminal.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

#[derive(clap::Args)]
pub struct MergeArgs {
    /// The CSV slices written by `slosh sweep --shard i/N`, in any order.
    #[arg(required = true)]
    files: Vec<std::path::PathBuf>,
    /// Write the merged CSV to this file instead of the terminal.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Draw the merged map, as `slosh sweep --plot` does.
    #[command(flatten)]
    plot: super::PlotArgs,
}

/// Parses `name=from:to:points`; every value of the axis is then finite and in the
/// parameter's range.
pub fn parse_axis(info: &slosh_model::ModelInfo, text: &str) -> Result<Axis, Failure> {
    let bad = || {
        Failure::input(format!(
            "--grid `{text}`: expected NAME=FROM:TO:POINTS, e.g. eps=0:0.9:200"
        ))
        .at("--grid")
    };
    let (name, spec) = text.split_once('=').ok_or_else(bad)?;
    let parts: Vec<&str> = spec.split(':').collect();
    let [from, to, points] = parts.as_slice() else {
        return Err(bad());
    };
    let number = |s: &str| s.trim().parse::<f64>().ok().filter(|x| x.is_finite());
    let (from, to) = (number(from).ok_or_else(bad)?, number(to).ok_or_else(bad)?);
    let points: usize = points.trim().parse().map_err(|_| bad())?;
    if points == 0 || (points > 1 && from >= to) {
        return Err(Failure::input(format!(
            "--grid `{text}`: give FROM < TO and at least one point"
        ))
        .at("--grid"));
    }
    let parameter = info
        .parameter_index(name.trim())
        .map_err(|e| Failure::input(e).at("--grid"))?;
    for x in [from, to] {
        if !info.parameters[parameter].allows(x) {
            return Err(Failure::input(format!(
                "--grid `{text}`: {} is outside the allowed range {} of `{}`",
                output::number(x),
                info.parameters[parameter].range(),
                name.trim()
            ))
            .at("--grid"));
        }
    }
    Ok(Axis {
        parameter,
        from,
        to,
        points,
    })
}

pub fn parse_shard(text: &str) -> Result<(usize, usize), Failure> {
    let bad =
        || Failure::input(format!("--shard `{text}`: expected I/N with 0 ≤ I < N")).at("--shard");
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// Where a sweep's rows come from: everything that sets their values, written in the
/// shard's header so that `sweep-merge` joins only slices of one sweep.
#[derive(Debug, Clone, PartialEq)]
struct Provenance {
    version: String,
    model: String,
    /// Each axis as `name=from:to:points`, the numbers in round-trip form.
    grid: Vec<String>,
    /// Every parameter, `name=value` (the axes' own values are those of the grid).
    parameters: String,
    guess: String,
    shard: (usize, usize),
    /// Whether the largest real part was computed (`--stability-only` leaves it out).
    measure: Measure,
}

/// The header line of a slice made with `--stability-only` (none otherwise, as before it).
const STABILITY_ONLY: &str = "# largest_real_part: not computed (--stability-only)";

impl Provenance {
    fn new(
        info: &slosh_model::ModelInfo,
        axes: &[Axis],
        parameters: &[f64],
        guess: &[f64],
        shard: (usize, usize),
        measure: Measure,
    ) -> Provenance {
        let pairs = |names: &[&str], values: &[f64]| {
            names
                .iter()
                .zip(values)
                .map(|(n, &v)| format!("{n}={}", output::number(v)))
                .collect::<Vec<_>>()
                .join(",")
        };
        Provenance {
            version: env!("CARGO_PKG_VERSION").to_string(),
            model: info.name.to_string(),
            grid: axes
                .iter()
                .map(|a| {
                    format!(
                        "{}={}:{}:{}",
                        info.parameters[a.parameter].name,
                        output::number(a.from),
                        output::number(a.to),
                        a.points
                    )
                })
                .collect(),
            parameters: pairs(&info.parameter_names(), parameters),
            guess: pairs(info.state_names, guess),
            shard,
            measure,
        }
    }

    /// The header lines (each `# key: value`).
    fn header(&self) -> String {
        let mut text = format!(
            "# slosh sweep\n# version: {}\n# model: {}\n",
            self.version, self.model
        );
        for axis in &self.grid {
            text.push_str(&format!("# grid: {axis}\n"));
        }
        text.push_str(&format!(
            "# parameters: {}\n# guess: {}\n# shard: {}/{}\n",
            self.parameters, self.guess, self.shard.0, self.shard.1
        ));
        if self.measure == Measure::Stability {
            text.push_str(STABILITY_ONLY);
            text.push('\n');
        }
        text
    }

    /// Reads the header lines of a shard; `at` names the file for messages.
    fn parse(lines: &[&str], at: &str) -> Result<Provenance, Failure> {
        let fail = |m: String| Failure::input(format!("{at}: {m}"));
        if lines.first() != Some(&"# slosh sweep") {
            return Err(fail(
                "not a sweep slice: it does not start with the `# slosh sweep` header that \
                 `slosh sweep` writes"
                    .into(),
            ));
        }
        let mut fields: Vec<(&str, &str)> = Vec::new();
        for line in &lines[1..] {
            let Some((key, value)) = line.strip_prefix("# ").and_then(|l| l.split_once(": "))
            else {
                return Err(fail(format!("a malformed header line `{line}`")));
            };
            fields.push((key, value));
        }
        let one = |key: &str| -> Result<String, Failure> {
            let found: Vec<&str> = fields
                .iter()
                .filter(|(k, _)| *k == key)
                .map(|(_, v)| *v)
                .collect();
            match found.as_slice() {
                [value] => Ok(value.to_string()),
                _ => Err(fail(format!("the header has no single `{key}` line"))),
            }
        };
        let shard = one("shard")?;
        let (i, n) = shard
            .split_once('/')
            .and_then(|(i, n)| Some((i.parse().ok()?, n.parse().ok()?)))
            .filter(|&(i, n): &(usize, usize)| i < n)
            .ok_or_else(|| fail(format!("the shard `{shard}` is not I/N")))?;
        Ok(Provenance {
            version: one("version")?,
            model: one("model")?,
            grid: fields
                .iter()
                .filter(|(k, _)| *k == "grid")
                .map(|(_, v)| v.to_string())
                .collect(),
            parameters: one("parameters")?,
            guess: one("guess")?,
            shard: (i, n),
            measure: match fields
                .iter()
                .filter(|(k, _)| *k == "largest_real_part")
                .count()
            {
                0 => Measure::Eigenvalues,
                1 if lines.contains(&STABILITY_ONLY) => Measure::Stability,
                _ => {
                    return Err(fail(format!(
                        "the header's `largest_real_part` line is not the one `slosh sweep \
                         --stability-only` writes (`{STABILITY_ONLY}`)"
                    )));
                }
            },
        })
    }
}

/// FNV-1a over the header and the data rows: a hand edit, a lost row or a cut file changes it.
fn checksum(hash: u64, line: &str) -> u64 {
    line.bytes()
        .chain(std::iter::once(b'\n'))
        .fold(hash, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        })
}

const CHECKSUM_START: u64 = 0xcbf2_9ce4_8422_2325;

/// The last line of a slice: its row count and checksum.
fn trailer(rows: usize, hash: u64) -> String {
    format!("# end: {rows} rows, checksum {hash:016x}\n")
}

/// The columns after the grid's parameters.
const RESULT_COLUMNS: [&str; 4] = ["found", "stability", "unstable", "largest_real_part"];

/// The stability and the count of unstable eigenvalues of a row.
fn verdict(p: &SweepPoint) -> (&'static str, usize) {
    match &p.classification {
        Some(c) => (c.stability.name(), c.unstable),
        None => ("none", 0),
    }
}

/// The cells of a row of the table, numbers rounded for people (no largest real part
/// without the eigenvalues).
fn table_cells(p: &SweepPoint, measure: Measure) -> Vec<String> {
    let (stability, unstable) = verdict(p);
    let mut cells = vec![p.index.to_string()];
    cells.extend(p.values.iter().map(|&v| crate::numbers::shown(v)));
    cells.extend([
        p.state.is_some().to_string(),
        stability.to_string(),
        unstable.to_string(),
    ]);
    if measure == Measure::Eigenvalues {
        cells.push(crate::numbers::shown(p.largest_real_part));
    }
    cells
}

/// Appends a row of the CSV output (every digit), without a newline.
fn push_csv_row(text: &mut String, p: &SweepPoint) {
    use std::fmt::Write;
    let (stability, unstable) = verdict(p);
    let _ = write!(text, "{}", p.index);
    for &v in &p.values {
        text.push(',');
        output::push_number(text, v);
    }
    let _ = write!(text, ",{},{stability},{unstable},", p.state.is_some());
    output::push_number(text, p.largest_real_part);
}

/// A point of the JSON output.
#[derive(serde::Serialize)]
struct JsonPoint<'a> {
    index: usize,
    params: JsonParameters<'a>,
    found: bool,
    /// As in the CSV: `none` without a steady state.
    stability: &'static str,
    unstable: usize,
    largest_real_part: Option<f64>,
    state: &'a Option<Vec<f64>>,
}

/// The grid's parameters of a point, an object of name and value.
struct JsonParameters<'a>(&'a [&'a str], &'a [f64]);

impl serde::Serialize for JsonParameters<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, value) in self.0.iter().zip(self.1) {
            map.serialize_entry(name, value)?;
        }
        map.end()
    }
}

/// A checked `sweep`.
pub struct Plan {
    model: &'static dyn slosh_model::Model,
    parameters: Vec<f64>,
    axes: Vec<Axis>,
    guess: Vec<f64>,
    size: usize,
    shard: (usize, usize),
    measure: Measure,
    figures: super::Figures,
    out: Option<FileId>,
}

pub fn plan(args: &Args, files: &mut Files) -> Result<Plan, Failure> {
    let model = super::find_model(&args.name)?;
    let info = model.info();
    let parameters = super::parameters(model, &args.parameters)?;
    let axes: Vec<Axis> = args
        .grid
        .iter()
        .map(|g| parse_axis(info, g))
        .collect::<Result<_, _>>()?;
    let varied: Vec<usize> = axes.iter().map(|a| a.parameter).collect();
    args.parameters.refuse_varied(info, &varied, "--grid")?;
    for (k, a) in axes.iter().enumerate() {
        if axes[..k].iter().any(|b| b.parameter == a.parameter) {
            return Err(Failure::input(format!(
                "--grid: `{}` is given twice; each parameter is one axis",
                info.parameters[a.parameter].name
            ))
            .at("--grid"));
        }
    }
    let guess = super::state(info, "--guess", &args.guess)?;
    let size = grid_size(&axes);
    // A bound that no cluster reaches (10¹² points at 5 µs are 58 core-days), so that an
    // overflowing or mistyped grid is an error rather than a run that never ends.
    const MOST: usize = 1_000_000_000_000;
    if size > MOST {
        return Err(Failure::input(format!(
            "--grid: the grid has {} points, more than 10^12; coarsen it",
            if size == usize::MAX {
                "over 2^64".to_string()
            } else {
                size.to_string()
            }
        ))
        .at("--grid"));
    }
    let shard = match &args.shard {
        Some(text) => parse_shard(text)?,
        None => (0, 1),
    };
    if shard.1 > 1 && !args.plot.plot.is_empty() {
        return Err(Failure::input(
            "--plot draws a whole grid, not a shard: run the sweep without --shard to plot it",
        )
        .at("--plot"));
    }
    let measure = if args.stability_only {
        Measure::Stability
    } else {
        Measure::Eigenvalues
    };
    if axes.len() == 1 && measure == Measure::Stability && !args.plot.plot.is_empty() {
        return Err(Failure::input(
            "--plot of a one-parameter grid draws the largest real part, which \
             --stability-only does not compute: drop one of the two, or add a second --grid",
        )
        .at("--plot"));
    }
    if axes.len() > 2 && !args.plot.plot.is_empty() {
        return Err(Failure::input(format!(
            "--plot draws grids of one or two parameters; this one has {}",
            axes.len()
        ))
        .at("--plot"));
    }
    if !args.plot.plot.is_empty() {
        // The figure keeps one small cell per point.
        crate::budget::check(size as f64 * 48.0, size as f64, "grid points", "--grid")?;
    }
    Ok(Plan {
        model,
        parameters,
        axes,
        guess,
        size,
        shard,
        measure,
        figures: args.plot.stage(files)?,
        out: output::stage_out(files, &args.out)?,
    })
}

/// Width of every column of the table format (streamed as the points come, so not measured):
/// the widest number of six digits, `-1.23457e-100`, and a space.
const TABLE_WIDTH: usize = 14;

pub fn run(args: &Args, io: &mut Io) -> Result<(), Failure> {
    let plan = plan(args, io.files)?;
    let info = plan.model.info();
    let range = shard_range(plan.size, plan.shard.0, plan.shard.1);
    let progress = if crate::quiet() || !std::io::stderr().is_terminal() {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(range.len() as u64)
    };
    let names: Vec<&str> = plan
        .axes
        .iter()
        .map(|a| info.parameters[a.parameter].name)
        .collect();
    let provenance = Provenance::new(
        info,
        &plan.axes,
        &plan.parameters,
        &plan.guess,
        plan.shard,
        plan.measure,
    );
    let keep_cells = !plan.figures.is_empty();
    let mut cells: Vec<Cell> = Vec::new();
    let mut destination = io.destination(plan.out);
    let columns: Vec<String> = std::iter::once("index".to_string())
        .chain(names.iter().map(|n| n.to_string()))
        .chain(RESULT_COLUMNS.map(String::from))
        .collect();
    let write = |text: &str, destination: &mut output::Destination| destination.text(text);
    match args.format {
        Format::Json => {
            let head = serde_json::to_string(&json!({
                "model": info.name,
                "version": provenance.version,
                "grid": provenance.grid,
                "parameters": provenance.parameters,
                "guess": provenance.guess,
                "size": plan.size,
                "shard": [plan.shard.0, plan.shard.1],
                "stability_only": plan.measure == Measure::Stability,
            }))
            .expect("JSON values serialize");
            write(
                &format!("{},\n\"points\": [\n", &head[..head.len() - 1]),
                &mut destination,
            )?;
        }
        Format::Csv => write(
            &format!("{}{}\n", provenance.header(), columns.join(",")),
            &mut destination,
        )?,
        Format::Table => {
            // Without the eigenvalues the table has no largest real part (CSV and JSON keep
            // the column, as NaN and null, with their word on why).
            let shown = columns.len() - usize::from(plan.measure == Measure::Stability);
            let line: Vec<String> = columns[..shown]
                .iter()
                .map(|c| format!("{c:<TABLE_WIDTH$}"))
                .collect();
            write(
                &format!("{}\n", line.join(" ").trim_end()),
                &mut destination,
            )?;
        }
    }
    // The provenance counts: a header edited in every slice alike is found too.
    let mut hash = provenance
        .header()
        .lines()
        .chain(std::iter::once(columns.join(",").as_str()))
        .fold(CHECKSUM_START, checksum);
    let mut rows = 0usize;
    let format = args.format;
    // A hidden bar still reads the clock at every tick.
    let (tick, nothing) = (|| progress.inc(1), || {});
    let done: &(dyn Fn() + Sync) = if progress.is_hidden() {
        &nothing
    } else {
        &tick
    };
    let map = slosh_model::sweep::Sweep {
        model: plan.model,
        parameters: &plan.parameters,
        axes: &plan.axes,
        guess: &plan.guess,
        measure: plan.measure,
    };
    map.in_chunks(range, done, &mut |chunk| {
        let mut text = String::new();
        for p in &chunk {
            match format {
                Format::Json => {
                    let (stability, unstable) = verdict(p);
                    let point = JsonPoint {
                        index: p.index,
                        params: JsonParameters(&names, &p.values),
                        found: p.state.is_some(),
                        stability,
                        unstable,
                        largest_real_part: p
                            .largest_real_part
                            .is_finite()
                            .then_some(p.largest_real_part),
                        state: &p.state,
                    };
                    if rows > 0 {
                        text.push_str(",\n");
                    }
                    text.push_str(
                        &serde_json::to_string(&point).expect("points serialize to JSON"),
                    );
                }
                Format::Csv => {
                    let start = text.len();
                    push_csv_row(&mut text, p);
                    hash = checksum(hash, &text[start..]);
                    text.push('\n');
                }
                Format::Table => {
                    let cells: Vec<String> = table_cells(p, plan.measure)
                        .iter()
                        .map(|c| format!("{c:<TABLE_WIDTH$}"))
                        .collect();
                    text.push_str(cells.join(" ").trim_end());
                    text.push('\n');
                }
            }
            rows += 1;
        }
        if keep_cells {
            cells.extend(chunk.iter().map(Cell::of));
        }
        destination.text(&text)
    })?;
    progress.finish_and_clear();
    match format {
        Format::Json => destination.text("\n]}\n")?,
        Format::Csv => destination.text(&trailer(rows, hash))?,
        Format::Table => {}
    }
    let fixed = args.parameters.overrides(info)?;
    super::draw(io.files, &plan.figures, || {
        let grid: Vec<(String, Vec<f64>)> = plan
            .axes
            .iter()
            .map(|a| {
                let p = &info.parameters[a.parameter];
                let values = (0..a.points).map(|k| a.value(k)).collect();
                (plot::axis_label(p.name, p.unit), values)
            })
            .collect();
        let title = format!("{}{}", info.name, plot::fixed_text(info, &fixed));
        map_figure(&title, &grid, &cells)
    })
}

/// One grid point as a figure needs it: its stability (None without a steady state) and the
/// largest real part.
struct Cell {
    index: usize,
    value: f64,
    classification: Option<bifurcation::Classification>,
    largest_real_part: f64,
}

impl Cell {
    fn of(p: &SweepPoint) -> Cell {
        Cell {
            index: p.index,
            value: p.values[0],
            classification: p.classification,
            largest_real_part: p.largest_real_part,
        }
    }
}

/// The legend of a stability map: stable, neutral, then the counts of unstable eigenvalues.
fn category(c: &bifurcation::Classification) -> usize {
    match c.stability {
        bifurcation::Stability::Stable => 0,
        bifurcation::Stability::Neutral => 1,
        bifurcation::Stability::Unstable => 1 + c.unstable,
    }
}

/// The stability map of a whole grid: a heat map of stable, neutral and unstable points (by
/// the number of unstable eigenvalues) over two parameters, or the largest real part along
/// one (solid where stable, dashed where unstable, dotted where neutral). `grid` holds each
/// axis's label and values; `model` opens the title (with the parameters set, if any).
fn map_figure(model: &str, grid: &[(String, Vec<f64>)], cells: &[Cell]) -> Plot {
    if let [(x_label, x), (y_label, y)] = grid {
        let mut map = vec![None; x.len() * y.len()];
        for c in cells {
            // The first axis varies slowest: index = i·ny + j.
            let (i, j) = (c.index / y.len(), c.index % y.len());
            map[j * x.len() + i] = c.classification.as_ref().map(category);
        }
        let most = map.iter().flatten().copied().max().unwrap_or(0);
        return Plot::Heat(HeatMap {
            title: format!("{model}: stability map"),
            x_label: x_label.clone(),
            y_label: y_label.clone(),
            x: x.clone(),
            y: y.clone(),
            cells: map,
            categories: (0..=most.max(1))
                .map(|n| match n {
                    0 => "stable".to_string(),
                    1 => "neutral".to_string(),
                    2 => "1 unstable eigenvalue".to_string(),
                    n => format!("{} unstable eigenvalues", n - 1),
                })
                .collect(),
            missing: "no steady state found".into(),
        });
    }
    let runs: Vec<((f64, f64), bifurcation::Stability)> = cells
        .iter()
        .filter(|c| c.largest_real_part.is_finite())
        .filter_map(|c| Some(((c.value, c.largest_real_part), c.classification?.stability)))
        .collect();
    Plot::Lines(Figure {
        title: format!("{model}: largest real part of the eigenvalues"),
        x_label: grid.first().map_or(String::new(), |g| g.0.clone()),
        y_label: "max Re λ [1/s]".into(),
        curves: plot::stability_runs(&runs, 0, None),
        ..Default::default()
    })
}

/// One slice of a sweep, read and checked row by row.
struct Slice {
    provenance: Provenance,
    columns: String,
    /// Where its data rows start and end among its lines.
    rows: std::ops::Range<usize>,
    lines: Vec<String>,
}

/// Reads a slice and checks all of it: its header, every row (index in the slice's range,
/// the grid's values at that index exactly, results that agree with one another) and its
/// trailer (row count and checksum, which a hand edit or a cut breaks).
fn read_slice(
    path: &std::path::Path,
) -> Result<(Slice, Vec<Axis>, &'static slosh_model::ModelInfo), Failure> {
    let at = path.display().to_string();
    let fail = |line: usize, m: String| Failure::input(format!("{at}:{line}: {m}"));
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::input(format!("cannot read {at}: {e}")))?;
    let lines: Vec<String> = text
        .lines()
        .map(|l| l.trim_end_matches('\r').to_string())
        .collect();
    let header_end = lines
        .iter()
        .position(|l| !l.starts_with("# "))
        .ok_or_else(|| fail(1, "no rows: not a sweep slice".into()))?;
    let header: Vec<&str> = lines[..header_end].iter().map(String::as_str).collect();
    let provenance = Provenance::parse(&header, &at)?;
    let model =
        slosh_model::find(&provenance.model).map_err(|e| Failure::input(format!("{at}: {e}")))?;
    let info = model.info();
    let axes: Vec<Axis> = provenance
        .grid
        .iter()
        .map(|g| {
            parse_axis(info, g)
                .map_err(|e| Failure::input(format!("{at}: the header's grid: {}", e.message)))
        })
        .collect::<Result<_, _>>()?;
    let columns = lines[header_end].clone();
    let expected: Vec<String> = std::iter::once("index".to_string())
        .chain(
            axes.iter()
                .map(|a| info.parameters[a.parameter].name.to_string()),
        )
        .chain(RESULT_COLUMNS.map(String::from))
        .collect();
    if columns != expected.join(",") {
        return Err(fail(
            header_end + 1,
            format!("the columns `{columns}` are not `{}`", expected.join(",")),
        ));
    }
    let first = header_end + 1;
    let end = (first..lines.len())
        .find(|&k| lines[k].starts_with("# end: "))
        .ok_or_else(|| {
            fail(
                lines.len(),
                "no `# end:` line: the slice is cut short".into(),
            )
        })?;
    if let Some(k) = (end + 1..lines.len()).find(|&k| !lines[k].trim().is_empty()) {
        return Err(fail(k + 1, "text after the `# end:` line".into()));
    }
    let size = grid_size(&axes);
    let range = shard_range(size, provenance.shard.0, provenance.shard.1);
    let mut hash = lines[..=header_end]
        .iter()
        .fold(CHECKSUM_START, |h, l| checksum(h, l));
    for (expected_index, (k, row)) in
        (range.start..).zip(lines.iter().enumerate().take(end).skip(first))
    {
        let bad = |m: String| fail(k + 1, m);
        let cells: Vec<&str> = row.split(',').collect();
        if cells.len() != expected.len() {
            return Err(bad(format!(
                "{} cells, not {}",
                cells.len(),
                expected.len()
            )));
        }
        let index: usize = cells[0]
            .parse()
            .map_err(|_| bad(format!("the index `{}` is not a number", cells[0])))?;
        if index != expected_index || !range.contains(&index) {
            return Err(bad(format!(
                "index {index} where this slice ({}/{}) has {expected_index} (rows {}..{})",
                provenance.shard.0, provenance.shard.1, range.start, range.end
            )));
        }
        let values = slosh_model::sweep::values_at(&axes, index);
        for (j, value) in values.iter().enumerate() {
            if cells[1 + j].parse::<f64>().ok() != Some(*value) {
                return Err(bad(format!(
                    "`{}` = {} is not the grid's value {} at index {index}",
                    expected[1 + j],
                    cells[1 + j],
                    output::number(*value)
                )));
            }
        }
        let r = 1 + axes.len();
        let found = match cells[r] {
            "true" => true,
            "false" => false,
            other => return Err(bad(format!("`found` is `{other}`, not true or false"))),
        };
        let unstable: usize = cells[r + 2]
            .parse()
            .map_err(|_| bad(format!("`unstable` is `{}`, not a count", cells[r + 2])))?;
        let largest: f64 = cells[r + 3].parse().map_err(|_| {
            bad(format!(
                "`largest_real_part` is `{}`, not a number",
                cells[r + 3]
            ))
        })?;
        // Without the eigenvalues (--stability-only) no largest real part is written.
        let computed = provenance.measure == Measure::Eigenvalues;
        let largest_fits = |fits: bool| if computed { fits } else { largest.is_nan() };
        let consistent = match cells[r + 1] {
            "none" => unstable == 0 && largest.is_nan(),
            "stable" | "neutral" => found && unstable == 0 && largest_fits(largest.is_finite()),
            "unstable" => {
                found && unstable > 0 && unstable <= info.ny() && largest_fits(largest > 0.0)
            }
            other => return Err(bad(format!("`stability` is `{other}`"))),
        };
        if !consistent {
            return Err(bad("its results contradict one another (edited?)".into()));
        }
        hash = checksum(hash, row);
    }
    let trailer_line = &lines[end];
    if format!("{trailer_line}\n") != trailer(end - first, hash) {
        return Err(fail(
            end + 1,
            format!(
                "`{trailer_line}` does not match the rows ({} rows, checksum {hash:016x}): the \
                 slice was edited or cut",
                end - first
            ),
        ));
    }
    if end - first != range.len() {
        return Err(fail(
            end + 1,
            format!(
                "{} rows, but slice {}/{} of the grid has {}",
                end - first,
                provenance.shard.0,
                provenance.shard.1,
                range.len()
            ),
        ));
    }
    Ok((
        Slice {
            provenance,
            columns,
            rows: first..end,
            lines,
        },
        axes,
        info,
    ))
}

/// A checked `sweep-merge`: the slices in the order of their shards.
pub struct MergePlan {
    slices: Vec<Slice>,
    axes: Vec<Axis>,
    model: String,
    figures: super::Figures,
    out: Option<FileId>,
}

pub fn plan_merge(args: &MergeArgs, files: &mut Files) -> Result<MergePlan, Failure> {
    let mut slices: Vec<Slice> = Vec::new();
    let mut axes = Vec::new();
    let mut model = String::new();
    for path in &args.files {
        let (slice, slice_axes, info) = read_slice(path)?;
        if let Some(first) = slices.first() {
            let (a, b) = (&first.provenance, &slice.provenance);
            let same = Provenance {
                shard: a.shard,
                ..b.clone()
            } == *a;
            if !same {
                let what = [
                    (a.model != b.model, "model"),
                    (a.grid != b.grid, "grid"),
                    (a.parameters != b.parameters, "parameters"),
                    (a.guess != b.guess, "guess"),
                    (a.version != b.version, "version"),
                    (a.measure != b.measure, "--stability-only"),
                ]
                .iter()
                .filter(|(differ, _)| *differ)
                .map(|(_, name)| *name)
                .collect::<Vec<_>>()
                .join(", ");
                return Err(Failure::input(format!(
                    "{}: a slice of another sweep (its {what}: not the same as in {})",
                    path.display(),
                    args.files[0].display()
                )));
            }
            if a.shard.1 != b.shard.1 {
                return Err(Failure::input(format!(
                    "{}: a slice of {} shards, the others of {}",
                    path.display(),
                    b.shard.1,
                    a.shard.1
                )));
            }
            if let Some(other) = slices.iter().find(|s| s.provenance.shard == b.shard) {
                let _ = other;
                return Err(Failure::input(format!(
                    "{}: slice {}/{} is given twice",
                    path.display(),
                    b.shard.0,
                    b.shard.1
                )));
            }
        } else {
            axes = slice_axes;
            model = info.name.to_string();
        }
        slices.push(slice);
    }
    let shards = slices.first().map_or(0, |s| s.provenance.shard.1);
    if let Some(missing) = (0..shards).find(|i| !slices.iter().any(|s| s.provenance.shard.0 == *i))
    {
        return Err(Failure::input(format!(
            "the slices do not cover the grid: slice {missing}/{shards} is missing"
        )));
    }
    slices.sort_by_key(|s| s.provenance.shard.0);
    let stability_only = slices
        .first()
        .is_some_and(|s| s.provenance.measure == Measure::Stability);
    if axes.len() == 1 && stability_only && !args.plot.plot.is_empty() {
        return Err(Failure::input(
            "--plot of a one-parameter grid draws the largest real part, which these slices \
             do not have (made with --stability-only)",
        )
        .at("--plot"));
    }
    if axes.len() > 2 && !args.plot.plot.is_empty() {
        return Err(Failure::input(format!(
            "--plot draws grids of one or two parameters; this one has {}",
            axes.len()
        ))
        .at("--plot"));
    }
    Ok(MergePlan {
        slices,
        axes,
        model,
        figures: args.plot.stage(files)?,
        out: output::stage_out(files, &args.out)?,
    })
}

pub fn merge(args: &MergeArgs, io: &mut Io) -> Result<(), Failure> {
    let plan = plan_merge(args, io.files)?;
    let Some(first) = plan.slices.first() else {
        return Err(Failure::input("no slices to merge"));
    };
    let whole = Provenance {
        shard: (0, 1),
        ..first.provenance.clone()
    };
    let mut destination = io.destination(plan.out);
    destination.text(&format!("{}{}\n", whole.header(), first.columns))?;
    let mut hash = whole
        .header()
        .lines()
        .chain(std::iter::once(first.columns.as_str()))
        .fold(CHECKSUM_START, checksum);
    let mut rows = 0;
    let mut cells = Vec::new();
    let keep_cells = !plan.figures.is_empty();
    for slice in &plan.slices {
        let mut text = String::new();
        for row in &slice.lines[slice.rows.clone()] {
            hash = checksum(hash, row);
            text.push_str(row);
            text.push('\n');
            rows += 1;
            if keep_cells {
                cells.push(cell_of_row(row, plan.axes.len()));
            }
        }
        destination.text(&text)?;
    }
    destination.text(&trailer(rows, hash))?;
    let model = plan.model.clone();
    super::draw(io.files, &plan.figures, || {
        let info = slosh_model::find(&model).expect("checked").info();
        let grid: Vec<(String, Vec<f64>)> = plan
            .axes
            .iter()
            .map(|a| {
                let p = &info.parameters[a.parameter];
                (
                    (plot::axis_label(p.name, p.unit)),
                    (0..a.points).map(|k| a.value(k)).collect(),
                )
            })
            .collect();
        map_figure(&model, &grid, &cells)
    })
}

/// The figure's cell of a checked row.
fn cell_of_row(row: &str, axes: usize) -> Cell {
    let cells: Vec<&str> = row.split(',').collect();
    let number = |k: usize| cells[k].parse::<f64>().unwrap_or(f64::NAN);
    let unstable = cells[axes + 3].parse().unwrap_or(0);
    let stability = match cells[axes + 2] {
        "stable" => Some(bifurcation::Stability::Stable),
        "neutral" => Some(bifurcation::Stability::Neutral),
        "unstable" => Some(bifurcation::Stability::Unstable),
        _ => None,
    };
    Cell {
        index: cells[0].parse().unwrap_or(0),
        value: number(1),
        classification: stability.map(|stability| bifurcation::Classification {
            unstable,
            neutral: 0,
            stability,
            resolution: 0.0,
        }),
        largest_real_part: number(axes + 4),
    }
}
