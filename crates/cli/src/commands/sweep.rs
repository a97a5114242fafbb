//! `slosh sweep MODEL --grid P=LO:HI:N ...`: a stability map over a parameter grid, and
//! `slosh sweep-merge` to join the slices of a sharded sweep.

use crate::Failure;
use crate::output::{self, Format};
use crate::plot::{self, Figure, HeatMap, Plot};
use serde_json::json;
use slosh_model::sweep::{Axis, SweepPoint, grid_size, shard_range, sweep_with};
use std::io::IsTerminal;

#[derive(clap::Args)]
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
    /// Draw the map: a heat map of the number of unstable eigenvalues for two parameters,
    /// the largest real part for one.
    #[command(flatten)]
    plot: super::PlotArgs,
    /// Output format (CSV or JSON; a table is CSV aligned).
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

pub fn parse_axis(info: &slosh_model::ModelInfo, text: &str) -> Result<Axis, Failure> {
    let bad = || {
        Failure::input(format!(
            "--grid `{text}`: expected NAME=FROM:TO:POINTS, e.g. eps=0:0.9:200"
        ))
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
        )));
    }
    let parameter = info.parameter_index(name.trim()).map_err(Failure::input)?;
    for x in [from, to] {
        if !info.parameters[parameter].allows(x) {
            return Err(Failure::input(format!(
                "--grid `{text}`: {x} is outside the allowed range {} of `{}`",
                info.parameters[parameter].range(),
                name.trim()
            )));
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
    let bad = || Failure::input(format!("--shard `{text}`: expected I/N with 0 ≤ I < N"));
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

pub fn run(args: &Args) -> Result<String, Failure> {
    let model = super::find_model(&args.name)?;
    let info = model.info();
    let parameters = super::parameters(model, &args.parameters)?;
    let axes: Vec<Axis> = args
        .grid
        .iter()
        .map(|g| parse_axis(info, g))
        .collect::<Result<_, _>>()?;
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
        )));
    }
    let (shard, shards) = match &args.shard {
        Some(text) => parse_shard(text)?,
        None => (0, 1),
    };
    if shards > 1 && !args.plot.plot.is_empty() {
        return Err(Failure::input(
            "--plot draws a whole grid, not a shard: run the sweep without --shard to plot it",
        ));
    }
    if axes.len() > 2 && !args.plot.plot.is_empty() {
        return Err(Failure::input(format!(
            "--plot draws grids of one or two parameters; this one has {}",
            axes.len()
        )));
    }
    let range = shard_range(size, shard, shards);
    let progress = if crate::quiet() || !std::io::stderr().is_terminal() {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(range.len() as u64)
    };
    let points = sweep_with(model, &parameters, &axes, &guess, range, &|| {
        progress.inc(1)
    });
    progress.finish_and_clear();
    let names: Vec<&str> = axes
        .iter()
        .map(|a| info.parameters[a.parameter].name)
        .collect();
    args.plot.draw(|| {
        let grid: Vec<(String, Vec<f64>)> = axes
            .iter()
            .map(|a| {
                let p = &info.parameters[a.parameter];
                let values = (0..a.points).map(|k| a.value(k)).collect();
                (plot::axis_label(p.name, p.unit), values)
            })
            .collect();
        map_figure(info.name, &grid, &cells(&points))
    })?;
    let text = match args.format {
        Format::Json => output::json(&json!({
            "model": info.name,
            "grid": names,
            "size": size,
            "shard": [shard, shards],
            "points": points.iter().map(|p| json!({
                "index": p.index,
                "params": names.iter().zip(&p.values).map(|(n, v)| (n.to_string(), json!(v))).collect::<serde_json::Map<_, _>>(),
                "found": p.state.is_some(),
                "unstable": p.unstable,
                "largest_real_part": if p.largest_real_part.is_finite() { json!(p.largest_real_part) } else { json!(null) },
                "state": p.state,
            })).collect::<Vec<_>>(),
        })),
        format => {
            let mut rows = vec![
                std::iter::once("index".to_string())
                    .chain(names.iter().map(|n| n.to_string()))
                    .chain(["found", "unstable", "largest_real_part"].map(String::from))
                    .collect::<Vec<_>>(),
            ];
            for p in &points {
                rows.push(
                    std::iter::once(p.index.to_string())
                        .chain(p.values.iter().map(|v| format!("{v:e}")))
                        .chain([
                            p.state.is_some().to_string(),
                            p.unstable.to_string(),
                            format!("{:e}", p.largest_real_part),
                        ])
                        .collect(),
                );
            }
            output::rows(&rows, format)
        }
    };
    output::deliver(text, args.out.as_deref())
}

/// One grid point as a figure needs it: the unstable-eigenvalue count (None without a steady
/// state) and the largest real part.
struct Cell {
    index: usize,
    value: f64,
    unstable: Option<usize>,
    largest_real_part: f64,
}

/// The stability map of a whole grid: unstable-eigenvalue counts over two parameters, or the
/// largest real part along one (solid where stable, dashed where not). `grid` holds each
/// axis's label and values.
fn map_figure(model: &str, grid: &[(String, Vec<f64>)], cells: &[Cell]) -> Plot {
    if let [(x_label, x), (y_label, y)] = grid {
        let mut map = vec![None; x.len() * y.len()];
        for c in cells {
            // The first axis varies slowest: index = i·ny + j.
            let (i, j) = (c.index / y.len(), c.index % y.len());
            map[j * x.len() + i] = c.unstable;
        }
        let most = map.iter().flatten().copied().max().unwrap_or(0);
        return Plot::Heat(HeatMap {
            title: format!("{model}: stability map"),
            x_label: x_label.clone(),
            y_label: y_label.clone(),
            x: x.clone(),
            y: y.clone(),
            cells: map,
            categories: (0..=most)
                .map(|n| match n {
                    0 => "stable".to_string(),
                    1 => "1 unstable eigenvalue".to_string(),
                    n => format!("{n} unstable eigenvalues"),
                })
                .collect(),
            missing: "no steady state found".into(),
        });
    }
    let runs: Vec<((f64, f64), bool)> = cells
        .iter()
        .filter(|c| c.largest_real_part.is_finite())
        .map(|c| ((c.value, c.largest_real_part), c.unstable == Some(0)))
        .collect();
    Plot::Lines(Figure {
        title: format!("{model}: largest real part of the eigenvalues"),
        x_label: grid.first().map_or(String::new(), |g| g.0.clone()),
        y_label: "max Re λ [1/s]".into(),
        curves: plot::stability_runs(&runs, 0, None),
        ..Default::default()
    })
}

fn cells(points: &[SweepPoint]) -> Vec<Cell> {
    points
        .iter()
        .map(|p| Cell {
            index: p.index,
            value: p.values[0],
            unstable: p.state.as_ref().map(|_| p.unstable),
            largest_real_part: p.largest_real_part,
        })
        .collect()
}

pub fn merge(args: &MergeArgs) -> Result<String, Failure> {
    let mut header: Option<String> = None;
    let mut rows: Vec<(usize, String)> = Vec::new();
    for path in &args.files {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Failure::input(format!("cannot read {}: {e}", path.display())))?;
        let mut lines = text.lines();
        let first = lines.next().unwrap_or_default().to_string();
        match &header {
            None => header = Some(first),
            Some(h) if *h != first => {
                return Err(Failure::input(format!(
                    "{}: its columns `{first}` differ from `{h}`: slices of different sweeps",
                    path.display()
                )));
            }
            Some(_) => {}
        }
        for (k, line) in lines.enumerate() {
            let index = line
                .split(',')
                .next()
                .and_then(|i| i.parse().ok())
                .ok_or_else(|| {
                    Failure::input(format!("{}:{}: not a sweep row", path.display(), k + 2))
                })?;
            rows.push((index, line.to_string()));
        }
    }
    rows.sort_by_key(|(i, _)| *i);
    for (k, (i, _)) in rows.iter().enumerate() {
        if *i != k {
            return Err(Failure::input(format!(
                "the slices do not cover the grid: index {k} is {} (a slice missing or given twice)",
                if *i > k { "missing" } else { "repeated" }
            )));
        }
    }
    let header = header.unwrap_or_default();
    if !args.plot.plot.is_empty() {
        let figure = merged_figure(&header, &rows)?;
        crate::plot::save_all(&figure, &args.plot.plot)?;
    }
    let mut text = header;
    text.push('\n');
    for (_, line) in rows {
        text.push_str(&line);
        text.push('\n');
    }
    output::deliver(text, args.out.as_deref())
}

/// The figure of merged sweep rows (`index,P1[,P2],found,unstable,largest_real_part`): the
/// grid is the sorted distinct values of each parameter column.
fn merged_figure(header: &str, rows: &[(usize, String)]) -> Result<Plot, Failure> {
    let columns: Vec<&str> = header.split(',').collect();
    let names = &columns[1..columns.len().saturating_sub(3).max(1)];
    if names.is_empty() || names.len() > 2 || columns.len() != names.len() + 4 {
        return Err(Failure::input(format!(
            "--plot draws sweeps of one or two parameters; the columns are `{header}`"
        )));
    }
    let mut cells = Vec::new();
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (index, line) in rows {
        let fields: Vec<&str> = line.split(',').collect();
        let number = |k: usize| -> Result<f64, Failure> {
            fields.get(k).and_then(|s| s.parse().ok()).ok_or_else(|| {
                Failure::input(format!("row {index}: column {} is not a number", k + 1))
            })
        };
        for (k, axis) in values.iter_mut().enumerate() {
            axis.push(number(1 + k)?);
        }
        let found = fields.get(names.len() + 1) == Some(&"true");
        cells.push(Cell {
            index: *index,
            value: number(1)?,
            unstable: found
                .then(|| number(names.len() + 2).map(|u| u as usize))
                .transpose()?,
            largest_real_part: number(names.len() + 3)?,
        });
    }
    let grid: Vec<(String, Vec<f64>)> = names
        .iter()
        .zip(values)
        .map(|(name, mut v)| {
            v.sort_by(f64::total_cmp);
            v.dedup();
            (plot::symbol(name), v)
        })
        .collect();
    if grid.iter().map(|g| g.1.len()).product::<usize>() != rows.len() {
        return Err(Failure::input(
            "--plot: the merged rows do not form a full grid",
        ));
    }
    Ok(map_figure("sweep", &grid, &cells))
}
