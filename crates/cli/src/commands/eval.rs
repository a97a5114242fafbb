//! `slosh eval NAME`: the vector field and its exact Jacobians at one point.

use crate::Failure;
use crate::output::{self, Format};
use nalgebra::DMatrix;
use serde_json::{Map, Value, json};

#[derive(clap::Args)]
pub struct Args {
    /// Model name (see `slosh models`).
    name: String,
    /// State values `name=value,...` (unlisted states are 0), e.g. theta=0.1,phi=-0.2.
    #[arg(long, value_name = "NAME=VALUE,...")]
    state: Vec<String>,
    #[command(flatten)]
    parameters: super::ParameterArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
}

pub fn run(args: &Args) -> Result<String, Failure> {
    let model = super::find_model(&args.name)?;
    let info = model.info();
    let p = super::parameters(model, &args.parameters)?;
    let y = super::state(info, "--state", &args.state)?;
    let (ny, np) = (info.ny(), info.np());
    let mut f = vec![0.0; ny];
    let mut jy = DMatrix::zeros(ny, ny);
    let mut jp = DMatrix::zeros(ny, np);
    model
        .jacobians(&y, &p, &mut f, &mut jy, Some(&mut jp))
        .map_err(|e| Failure::runtime(format!("cannot evaluate `{}`: {e}", info.name)))?;
    let derived = model.derived_parameters(&p).map_err(Failure::runtime)?;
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
            Ok(output::json(&json!({
                "model": info.name,
                "state_names": info.state_names,
                "param_names": info.parameter_names(),
                "params": params,
                "derived": derived,
                "state": y,
                "f": f,
                "jacobian": rows(&jy),
                "param_jacobian": rows(&jp),
            })))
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
                    format!("{}", y[i]),
                    format!("{}", f[i]),
                ];
                row.extend(jy.row(i).iter().map(|x| format!("{x}")));
                row.extend(jp.row(i).iter().map(|x| format!("{x}")));
                table.push(row);
            }
            Ok(output::csv(&table))
        }
        Format::Table => {
            let mut out = format!("model {}\n", info.name);
            let settings: Vec<String> = info
                .parameters
                .iter()
                .zip(&p)
                .map(|(pi, v)| format!("{}={}", pi.name, output::number(*v)))
                .chain(
                    info.derived
                        .iter()
                        .zip(&derived)
                        .map(|(d, v)| format!("{}={} (derived)", d.name, output::number(*v))),
                )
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
            out.push_str(&output::table(&table));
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
