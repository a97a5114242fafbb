//! `slosh models`: what models there are.

use crate::Failure;
use crate::output::{self, Format};
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
}

pub fn run(args: &Args, io: &mut crate::Io) -> Result<(), Failure> {
    let text = text(args)?;
    io.emit(None, &text)
}

fn text(args: &Args) -> Result<String, Failure> {
    let models = slosh_model::models();
    match args.format {
        Format::Json => {
            let list: Vec<_> = models
                .iter()
                .map(|m| super::model::describe_json(m.info()))
                .collect();
            Ok(output::json(&json!({ "models": list })))
        }
        Format::Csv => {
            let mut rows = vec![vec![
                "model".into(),
                "kind".into(),
                "name".into(),
                "default".into(),
                "range".into(),
                "unit".into(),
                "doc".into(),
            ]];
            for m in models {
                let info = m.info();
                for c in info.coordinates {
                    rows.push(vec![
                        info.name.into(),
                        if c.ignorable {
                            "ignorable coordinate"
                        } else {
                            "coordinate"
                        }
                        .into(),
                        c.name.into(),
                        String::new(),
                        String::new(),
                        c.unit.into(),
                        c.doc.into(),
                    ]);
                }
                for p in info.parameters {
                    rows.push(vec![
                        info.name.into(),
                        "parameter".into(),
                        p.name.into(),
                        output::number(p.default),
                        p.range(),
                        p.unit.into(),
                        p.doc.into(),
                    ]);
                }
            }
            Ok(output::csv(&rows))
        }
        Format::Table => {
            let mut out = String::new();
            for m in models {
                out.push_str(&super::model::describe_table(m.info()));
                out.push('\n');
            }
            Ok(out)
        }
    }
}
