//! `slosh model NAME`: one model's description, equations or generated code.

use crate::Failure;
use crate::output::{self, Format};
use serde_json::{Value, json};
use slosh_model::ModelInfo;

#[derive(clap::Args)]
pub struct Args {
    /// Model name (see `slosh models`).
    name: String,
    /// Print the derived equations M(q) q̈ = F(q, q̇) (with `--format json`: every entry of M
    /// and F as text and LaTeX).
    #[arg(long, conflicts_with = "code")]
    equations: bool,
    /// Print the derived equations as a LaTeX `align` environment (amsmath).
    #[arg(long, conflicts_with_all = ["code", "equations", "format"])]
    latex: bool,
    /// Print the generated Rust source of the equations.
    #[arg(long)]
    code: bool,
    /// Output format of the description.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
}

pub fn run(args: &Args, io: &mut crate::Io) -> Result<(), Failure> {
    let text = text(args)?;
    io.emit(None, &text)
}

fn text(args: &Args) -> Result<String, Failure> {
    let info = super::find_model(&args.name)?.info();
    if args.latex {
        return Ok(info.equations_latex.to_string());
    }
    if args.equations && args.format == Format::Json {
        return Ok(info.equations_json.to_string());
    }
    if args.equations && args.format != Format::Table {
        return Err(Failure::input(
            "--equations prints text, or JSON with --format json; for LaTeX use --latex",
        )
        .at("--format"));
    }
    if args.equations {
        return Ok(format!(
            "# {} ({})\n{}",
            info.name, info.spec_file, info.equations
        ));
    }
    if args.code {
        return Ok(info.source.to_string());
    }
    Ok(match args.format {
        Format::Json => output::json(&describe_json(info)),
        Format::Table | Format::Csv => describe_table(info),
    })
}

/// A model's description as JSON.
pub fn describe_json(info: &ModelInfo) -> Value {
    json!({
        "name": info.name,
        "spec": info.spec,
        "spec_file": info.spec_file,
        "variant": info.variant,
        "doc": info.doc,
        "coordinates": info.coordinates.iter().map(|c| json!({
            "name": c.name, "doc": c.doc, "unit": c.unit, "ignorable": c.ignorable,
        })).collect::<Vec<_>>(),
        "state_names": info.state_names,
        "parameters": info.parameters.iter().map(|p| json!({
            "name": p.name, "doc": p.doc, "unit": p.unit, "default": p.default, "range": p.range(),
            "input": p.input,
        })).collect::<Vec<_>>(),
        "derived": info.derived.iter().map(|d| json!({
            "name": d.name, "doc": d.doc, "unit": d.unit, "expression": d.expression,
        })).collect::<Vec<_>>(),
    })
}

/// A model's description for a terminal.
pub fn describe_table(info: &ModelInfo) -> String {
    let mut out = format!(
        "{}  ({}, parameter set `{}`)\n",
        info.name, info.spec_file, info.variant
    );
    for line in info.doc.lines() {
        out.push_str(&format!("  {line}\n"));
    }
    out.push_str(&format!("  state: {}\n", info.state_names.join(", ")));
    let mut rows = vec![vec![
        "  coordinate".to_string(),
        "unit".into(),
        "".into(),
        "doc".into(),
    ]];
    for c in info.coordinates {
        rows.push(vec![
            format!("  {}", c.name),
            crate::plot::unit_text(c.unit),
            if c.ignorable { "ignorable" } else { "" }.into(),
            c.doc.into(),
        ]);
    }
    // A quantity per row (its own unit): rounded, never judged noise next to another.
    out.push_str(&output::table_of_kinds(&rows, &[]));
    let mut rows = vec![vec![
        "  parameter".to_string(),
        "default".into(),
        "range".into(),
        "unit".into(),
        "".into(),
        "doc".into(),
    ]];
    for p in info.parameters {
        rows.push(vec![
            format!("  {}", p.name),
            output::number(p.default),
            p.range(),
            crate::plot::unit_text(p.unit),
            if p.input { "input" } else { "" }.into(),
            p.doc.into(),
        ]);
    }
    // A quantity per row (its own unit): rounded, never judged noise next to another.
    out.push_str(&output::table_of_kinds(&rows, &[]));
    for d in info.derived {
        out.push_str(&format!(
            "  derived {} = {}  ({})\n",
            d.name, d.expression, d.doc
        ));
    }
    out
}
