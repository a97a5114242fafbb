//! `slosh eval NAME`: the vector field and its exact Jacobians at one point.

use crate::output::{self, Format};
use crate::{Failure, Io};
use nalgebra::DMatrix;
use serde_json::{Map, Value, json};

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Model name (see `slosh models`).
    name: String,
    /// State values `name=value,...` (unlisted states are 0), e.g. theta=0.1,phi=-0.2.
    #[arg(long, value_name = "NAME=VALUE,...")]
    state: Vec<String>,
    #[command(flatten)]
    parameters: super::ParameterArgs,
    /// Also print the second-order equations at the point: the mass matrix M(q) and the
    /// forcing F(q, q̇) of M q̈ = F.
    #[arg(long)]
    mass_forcing: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
}

/// The model, its parameters and the state of a checked `eval`.
pub type Plan = (&'static dyn slosh_model::Model, Vec<f64>, Vec<f64>);

pub fn plan(args: &Args) -> Result<Plan, Failure> {
    let model = super::find_model(&args.name)?;
    let p = super::parameters(model, &args.parameters)?;
    let y = super::state(model.info(), "--state", &args.state)?;
    Ok((model, p, y))
}

pub fn run(args: &Args, io: &mut Io) -> Result<(), Failure> {
    let text = text(args)?;
    io.emit(None, &text)
}

fn text(args: &Args) -> Result<String, Failure> {
    let (model, p, y) = plan(args)?;
    let info = model.info();
    let (ny, np) = (info.ny(), info.np());
    let mut f = vec![0.0; ny];
    let mut jy = DMatrix::zeros(ny, ny);
    let mut jp = DMatrix::zeros(ny, np);
    model
        .jacobians(&y, &p, &mut f, &mut jy, Some(&mut jp))
        .map_err(|e| Failure::runtime(format!("cannot evaluate `{}`: {e}", info.name)))?;
    let derived = model.derived_parameters(&p).map_err(Failure::runtime)?;
    let coordinates: Vec<&str> = info.coordinates.iter().map(|c| c.name).collect();
    let (q, v) = info.split_state(&y);
    let mass_forcing = if args.mass_forcing {
        Some(model.mass_forcing(&q, &v, &p).map_err(Failure::runtime)?)
    } else {
        None
    };
    let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|i| m.row(i).iter().copied().collect())
            .collect()
    };
    match args.format {
        Format::Json => {
            let params: Map<String, Value> = info
                .parameters
                .iter()
                .zip(&p)
                .map(|(pi, v)| (pi.name.to_string(), json!(v)))
                .collect();
            let derived: Map<String, Value> = info
                .derived
                .iter()
                .zip(&derived)
                .map(|(d, v)| (d.name.to_string(), json!(v)))
                .collect();
            let mut value = json!({
                "model": info.name,
                "state_names": info.state_names,
                "param_names": info.parameter_names(),
                "params": params,
                "derived": derived,
                "state": y,
                "f": f,
                "jacobian": rows(&jy),
                "param_jacobian": rows(&jp),
            });
            if let Some((m, forcing)) = &mass_forcing {
                value["coordinates"] = json!(coordinates);
                value["mass_matrix"] = json!(rows(m));
                value["forcing"] = json!(forcing);
            }
            Ok(output::json(&value))
        }
        Format::Csv => {
            let mut table = vec![{
                let mut h = vec!["state".to_string(), "value".into(), "f".into()];
                h.extend(info.state_names.iter().map(|s| format!("d/d{s}")));
                h.extend(info.parameters.iter().map(|p| format!("d/d{}", p.name)));
                h
            }];
            for i in 0..ny {
                let mut row = vec![
                    info.state_names[i].to_string(),
                    output::number(y[i]),
                    output::number(f[i]),
                ];
                row.extend(jy.row(i).iter().map(|x| output::number(*x)));
                row.extend(jp.row(i).iter().map(|x| output::number(*x)));
                table.push(row);
            }
            let mut text = output::csv(&table);
            if let Some((m, forcing)) = &mass_forcing {
                let mut rows = vec![
                    std::iter::once("coordinate".to_string())
                        .chain(coordinates.iter().map(|c| format!("M:{c}")))
                        .chain(["F".to_string()])
                        .collect::<Vec<_>>(),
                ];
                for (i, c) in coordinates.iter().enumerate() {
                    rows.push(
                        std::iter::once(c.to_string())
                            .chain(m.row(i).iter().map(|x| output::number(*x)))
                            .chain([output::number(forcing[i])])
                            .collect(),
                    );
                }
                text.push('\n');
                text.push_str(&output::csv(&rows));
            }
            Ok(text)
        }
        Format::Table => {
            let mut out = format!("model {}\n", info.name);
            let settings: Vec<String> =
                info.parameters
                    .iter()
                    .zip(&p)
                    .map(|(pi, v)| format!("{}={}", pi.name, crate::numbers::shown(*v)))
                    .chain(info.derived.iter().zip(&derived).map(|(d, v)| {
                        format!("{}={} (derived)", d.name, crate::numbers::shown(*v))
                    }))
                    .collect();
            out.push_str(&format!("parameters: {}\n\n", settings.join(", ")));
            let mut table = vec![vec!["state".to_string(), "value".into(), "f".into()]];
            for i in 0..ny {
                table.push(vec![
                    info.state_names[i].into(),
                    output::number(y[i]),
                    output::number(f[i]),
                ]);
            }
            // Each row a state of its own unit: rounded, not judged noise next to the others.
            out.push_str(&output::table_of_kinds(&table, &[]));
            out.push_str("\njacobian ∂f/∂y:\n");
            out.push_str(&matrix_table(
                &jy,
                info.state_names,
                info.state_names.iter().copied(),
            ));
            out.push_str("\nparameter jacobian ∂f/∂p:\n");
            out.push_str(&matrix_table(
                &jp,
                info.state_names,
                info.parameters.iter().map(|p| p.name),
            ));
            if let Some((m, forcing)) = &mass_forcing {
                out.push_str("\nmass matrix M(q) (rows and columns: coordinates):\n");
                out.push_str(&matrix_table(m, &coordinates, coordinates.iter().copied()));
                out.push_str("\nforcing F(q, q̇) of M q̈ = F:\n");
                let mut table = vec![vec!["coordinate".to_string(), "F".into()]];
                for (c, value) in coordinates.iter().zip(forcing) {
                    table.push(vec![c.to_string(), output::number(*value)]);
                }
                out.push_str(&output::table_of_kinds(&table, &[]));
            }
            Ok(out)
        }
    }
}

fn matrix_table<'a>(
    m: &DMatrix<f64>,
    rows: &[&str],
    columns: impl Iterator<Item = &'a str>,
) -> String {
    let mut table = vec![
        std::iter::once(String::new())
            .chain(columns.map(String::from))
            .collect::<Vec<_>>(),
    ];
    for (i, name) in rows.iter().enumerate() {
        let mut row = vec![name.to_string()];
        row.extend(m.row(i).iter().map(|x| output::number(*x)));
        table.push(row);
    }
    output::table(&table)
}
