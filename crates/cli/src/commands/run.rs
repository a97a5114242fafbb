//! `slosh run JOB.toml`: a list of studies, each one a command with its options written as
//! TOML keys, run in order with their outputs named relative to one folder.
//!
//! A study is turned into the command line it stands for and parsed by the same parser as
//! the command line, so a job accepts exactly what the commands accept and nothing drifts.

use crate::Failure;
use lagrange_derive::error::SourceMap;
use std::path::{Path, PathBuf};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

#[derive(clap::Args)]
pub struct Args {
    /// The job file.
    job: PathBuf,
    /// The folder that the studies' `out` and `plot` files are written to (created if
    /// missing; default: the current folder).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// The commands a study may name.
const STUDIES: [&str; 9] = [
    "eval",
    "continue",
    "boundary",
    "simulate",
    "trim",
    "linearize",
    "tf",
    "rootlocus",
    "sweep",
];

/// The keys of a study that are not options of its command.
const OWN_KEYS: [&str; 3] = ["command", "name", "model"];

/// One study, ready to run: its name, where it was written, and its parsed command.
pub struct Study {
    pub name: String,
    pub command: String,
    pub at: String,
    pub cli: crate::Cli,
}

pub fn run(args: &Args) -> Result<String, Failure> {
    let text = std::fs::read_to_string(&args.job)
        .map_err(|e| Failure::input(format!("cannot read {}: {e}", args.job.display())))?;
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("."));
    let studies = parse(&args.job.display().to_string(), &text, &dir)?;
    run_studies(studies, &dir)
}

/// Runs parsed studies in order; the text of those without an `out` file is returned, each
/// under a `# name` line.
pub fn run_studies(studies: Vec<Study>, dir: &Path) -> Result<String, Failure> {
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::input(format!("cannot create {}: {e}", dir.display())))?;
    let mut printed = String::new();
    for study in studies {
        let start = std::time::Instant::now();
        let text = crate::execute(study.cli.command).map_err(|mut f| {
            f.message = format!("{}: study `{}`: {}", study.at, study.name, f.message);
            f
        })?;
        if !text.is_empty() {
            printed.push_str(&format!("# {}\n{text}", study.name));
        }
        if !crate::quiet() {
            eprintln!(
                "{}: {} done in {:.3} s",
                study.name,
                study.command,
                start.elapsed().as_secs_f64()
            );
        }
    }
    Ok(printed)
}

/// The studies of a job file: `file` names it in messages; `out` and `plot` paths are taken
/// relative to `dir`. Every mistake is reported at its line and column.
pub fn parse(file: &str, text: &str, dir: &Path) -> Result<Vec<Study>, Failure> {
    let map = SourceMap::new(file, text);
    let at = |span: std::ops::Range<usize>| map.location(span.start).to_string();
    let fail = |span: std::ops::Range<usize>, message: String| {
        Failure::input(format!("{}: {message}", at(span)))
    };
    let root = DeTable::parse(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        fail(span, format!("not valid TOML: {}", e.message()))
    })?;
    let mut model: Option<String> = None;
    let mut shared_set: Vec<(String, String)> = Vec::new();
    let mut study_tables = Vec::new();
    for (key, value) in root.get_ref() {
        match key.get_ref().as_ref() {
            "model" => model = Some(string(value, "model", &fail)?),
            "description" => {
                string(value, "description", &fail)?;
            }
            "set" => shared_set = assignments(value, "set", &fail)?,
            "study" => match value.get_ref() {
                DeValue::Array(items) => {
                    for item in items {
                        match item.get_ref() {
                            DeValue::Table(t) => study_tables.push((item.span(), t)),
                            _ => {
                                return Err(fail(item.span(), "expected a [[study]] table".into()));
                            }
                        }
                    }
                }
                _ => {
                    return Err(fail(
                        value.span(),
                        "`study` must be a list of tables: write each as [[study]]".into(),
                    ));
                }
            },
            other => {
                return Err(fail(
                    key.span(),
                    format!(
                        "unknown key `{other}`; a job has `model`, `set`, `description` and \
                         [[study]] tables"
                    ),
                ));
            }
        }
    }
    if study_tables.is_empty() {
        return Err(fail(
            0..0,
            "the job has no studies: add a [[study]] table with a `command`".into(),
        ));
    }
    let mut studies = Vec::new();
    for (k, (span, table)) in study_tables.into_iter().enumerate() {
        let find = |name: &str| table.iter().find(|(key, _)| key.get_ref().as_ref() == name);
        let Some((_, command)) = find("command") else {
            return Err(fail(
                span,
                format!(
                    "study {} has no `command`; one of {}",
                    k + 1,
                    STUDIES.join(", ")
                ),
            ));
        };
        let command_name = string(command, "command", &fail)?;
        if !STUDIES.contains(&command_name.as_str()) {
            return Err(fail(
                command.span(),
                format!(
                    "`{command_name}` is not a study; one of {}",
                    STUDIES.join(", ")
                ),
            ));
        }
        let name = match find("name") {
            Some((_, v)) => string(v, "name", &fail)?,
            None => format!("{command_name}-{}", k + 1),
        };
        let model = match find("model") {
            Some((_, v)) => string(v, "model", &fail)?,
            None => model.clone().ok_or_else(|| {
                fail(
                    span.clone(),
                    format!("study `{name}` names no model: give `model` here or at the top"),
                )
            })?,
        };
        let mut argv = vec!["slosh".to_string(), command_name.clone(), model];
        let mut set = shared_set.clone();
        let mut options: Vec<(String, std::ops::Range<usize>)> = Vec::new();
        for (key, value) in table {
            let key_name = key.get_ref().as_ref();
            if OWN_KEYS.contains(&key_name) {
                continue;
            }
            let flag = format!("--{}", key_name.replace('_', "-"));
            options.push((flag.clone(), key.span()));
            if key_name == "set" {
                for (n, v) in assignments(value, "set", &fail)? {
                    set.retain(|(m, _)| *m != n);
                    set.push((n, v));
                }
                continue;
            }
            let is_path = matches!(key_name, "out" | "plot");
            for item in option_values(value, key_name, &fail)? {
                match item {
                    OptionValue::Flag(true) => argv.push(flag.clone()),
                    OptionValue::Flag(false) => {}
                    OptionValue::Text(t) => {
                        argv.push(flag.clone());
                        argv.push(if is_path {
                            dir.join(t).display().to_string()
                        } else {
                            t
                        });
                    }
                }
            }
        }
        if !set.is_empty() {
            argv.push("--set".into());
            argv.push(
                set.iter()
                    .map(|(n, v)| format!("{n}={v}"))
                    .collect::<Vec<_>>()
                    .join(","),
            );
        }
        // Parsed now, so that a mistake is reported before anything runs.
        let cli = crate::parse_from(&argv).map_err(|e| {
            let culprit = e
                .get(clap::error::ContextKind::InvalidArg)
                .map(|v| v.to_string())
                .and_then(|arg| arg.split_whitespace().next().map(str::to_string));
            let span = culprit
                .as_deref()
                .and_then(|flag| options.iter().find(|(f, _)| f == flag))
                .map_or(span.clone(), |(_, s)| s.clone());
            fail(
                span,
                format!("study `{name}` ({command_name}): {}", clap_message(&e)),
            )
        })?;
        studies.push(Study {
            name,
            command: command_name,
            at: at(span),
            cli,
        });
    }
    Ok(studies)
}

/// The first lines of a clap error, without its usage block, as one line.
fn clap_message(e: &clap::Error) -> String {
    let text = e.render().to_string();
    text.lines()
        .take_while(|l| !l.starts_with("Usage:"))
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(|l| l.strip_prefix("error: ").unwrap_or(l))
        .collect::<Vec<_>>()
        .join("; ")
        .replace("'--", "'")
}

enum OptionValue {
    Flag(bool),
    Text(String),
}

type Fail<'a> = dyn Fn(std::ops::Range<usize>, String) -> Failure + 'a;

fn string(value: &Spanned<DeValue>, key: &str, fail: &Fail) -> Result<String, Failure> {
    match value.get_ref() {
        DeValue::String(s) => Ok(s.to_string()),
        other => Err(fail(
            value.span(),
            format!("`{key}` must be a string, not {}", other.type_str()),
        )),
    }
}

/// A number as written (so `0.3` reaches the command as `0.3`).
fn number(value: &DeValue) -> Option<String> {
    match value {
        DeValue::Integer(i) => Some(i.to_string()),
        DeValue::Float(f) => Some(f.to_string()),
        _ => None,
    }
}

/// A table of numbers `{ eps = 0.3 }` as `name=value` pairs.
fn assignments(
    value: &Spanned<DeValue>,
    key: &str,
    fail: &Fail,
) -> Result<Vec<(String, String)>, Failure> {
    let DeValue::Table(table) = value.get_ref() else {
        return Err(fail(
            value.span(),
            format!("`{key}` must be a table of numbers, e.g. {key} = {{ eps = 0.3 }}"),
        ));
    };
    table
        .iter()
        .map(|(n, v)| {
            number(v.get_ref())
                .map(|x| (n.get_ref().to_string(), x))
                .ok_or_else(|| {
                    fail(
                        v.span(),
                        format!("`{key}.{}` must be a number", n.get_ref().as_ref()),
                    )
                })
        })
        .collect()
}

/// The values of an option: a flag for a boolean, one value for a string or number, one per
/// item for an array (the option is repeated), `a=1,b=2` for a table.
fn option_values(
    value: &Spanned<DeValue>,
    key: &str,
    fail: &Fail,
) -> Result<Vec<OptionValue>, Failure> {
    let scalar = |v: &Spanned<DeValue>| -> Result<OptionValue, Failure> {
        match v.get_ref() {
            DeValue::String(s) => Ok(OptionValue::Text(s.to_string())),
            DeValue::Boolean(b) => Ok(OptionValue::Flag(*b)),
            DeValue::Table(_) => Ok(OptionValue::Text(
                assignments(v, key, fail)?
                    .iter()
                    .map(|(n, x)| format!("{n}={x}"))
                    .collect::<Vec<_>>()
                    .join(","),
            )),
            other => number(other).map(OptionValue::Text).ok_or_else(|| {
                fail(
                    v.span(),
                    format!("`{key}`: a {} is not an option value", other.type_str()),
                )
            }),
        }
    };
    match value.get_ref() {
        DeValue::Array(items) => items.iter().map(scalar).collect(),
        _ => Ok(vec![scalar(value)?]),
    }
}
