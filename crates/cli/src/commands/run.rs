//! `slosh run JOB.toml`: a list of studies, each one a command with its options written as
//! TOML keys, run in order with their outputs named relative to one folder.
//!
//! A study is turned into the command line it stands for and parsed by the same parser as
//! the command line, so a job accepts exactly what the commands accept and nothing drifts.

use crate::{Failure, Io};
use clap::CommandFactory;
use lagrange_derive::error::SourceMap;
use std::io::Write;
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
const STUDIES: [&str; 10] = [
    "eval",
    "continue",
    "cycles",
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
    /// Where each option was written (`--set`, `--out`, `MODEL`, ...), for messages.
    locations: Vec<(String, String)>,
    /// The files it writes: the path, its key and where that was written.
    outputs: Vec<(PathBuf, String, String)>,
    /// The files it reads (`from_special`), inside the job's folder.
    reads: Vec<PathBuf>,
}

impl Study {
    /// A failure of this study, located at the key that caused it (the study's header when no
    /// key is to blame).
    fn locate(&self, mut failure: Failure) -> Failure {
        let at = failure
            .option
            .as_ref()
            .and_then(|option| self.locations.iter().find(|(o, _)| o == option))
            .map_or(self.at.as_str(), |(_, at)| at.as_str());
        failure.message = format!("{at}: study `{}`: {}", self.name, failure.message);
        failure
    }
}

/// Reads, parses and checks a job file: every study, before any runs.
pub fn plan(args: &Args) -> Result<Vec<Study>, Failure> {
    let text = std::fs::read_to_string(&args.job)
        .map_err(|e| Failure::input(format!("cannot read {}: {e}", args.job.display())))?;
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("."));
    let studies = parse(&args.job.display().to_string(), &text, &dir)?;
    check_all(&studies, &dir)?;
    refuse_overwriting(&studies, &args.job)?;
    Ok(studies)
}

pub fn run(args: &Args, io: &mut Io) -> Result<(), Failure> {
    let studies = plan(args)?;
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("."));
    run_studies(&studies, &dir, io, true)
}

/// A job must not write over its own file.
fn refuse_overwriting(studies: &[Study], job: &Path) -> Result<(), Failure> {
    let Ok(job) = job.canonicalize() else {
        return Ok(());
    };
    for study in studies {
        for (target, key, at) in &study.outputs {
            let same = target
                .parent()
                .map(|p| {
                    if p.as_os_str().is_empty() {
                        Path::new(".")
                    } else {
                        p
                    }
                })
                .and_then(|p| p.canonicalize().ok())
                .zip(target.file_name())
                .is_some_and(|(folder, name)| folder.join(name) == job);
            if same {
                return Err(Failure::input(format!(
                    "{at}: study `{}`: `{key}` would write over the job file itself",
                    study.name
                )));
            }
        }
    }
    Ok(())
}

/// Creates the output folder `dir` (and its parents), or says why it cannot be one.
fn create_folder(dir: &Path) -> Result<(), Failure> {
    std::fs::create_dir_all(dir).map_err(|e| {
        Failure::input(if dir.exists() && !dir.is_dir() {
            format!("--out {}: is a file, not a folder", dir.display())
        } else {
            format!("cannot create the folder {}: {e}", dir.display())
        })
        .at("--out")
    })
}

/// Checks every study as its command would before computing (names, values, ranges, output
/// folders), so that a mistake in the last study stops the job before the first runs.
pub fn check_all(studies: &[Study], dir: &Path) -> Result<(), Failure> {
    create_folder(dir)?;
    refuse_escapes(studies, dir)?;
    // Staged only to check that they can be written; dropped, they are removed. (No two
    // studies write one file: the job was refused when read.)
    let mut scratch = crate::files::Files::checking();
    for (k, study) in studies.iter().enumerate() {
        // A file read that a later study writes would be read stale, or not be there (the
        // same file however its path is written: through a link, `..` or absolutely).
        for later in &studies[k + 1..] {
            if let Some(path) = study.reads.iter().find(|read| {
                later
                    .outputs
                    .iter()
                    .any(|(path, _, _)| resolved(path) == resolved(read))
            }) {
                return Err(Failure::input(format!(
                    "{}: study `{}` reads {}, which the later study `{}` ({}) writes: put `{}` \
                     first",
                    study.at,
                    study.name,
                    path.display(),
                    later.name,
                    later.at,
                    later.name
                )));
            }
        }
        // A study that reads what an earlier one writes is checked too, all but the file it
        // reads (which does not exist yet; it is read, and checked, when the study runs):
        // the commands read such files after checking every other option.
        let written_before = studies[..k]
            .iter()
            .flat_map(|s| s.outputs.iter().map(|(path, _, _)| path))
            .any(|path| study.reads.contains(path));
        match crate::check(&study.cli.command, &mut scratch) {
            Err(f)
                if written_before
                    && matches!(f.option.as_deref(), Some("--from-orbit" | "--from-special")) => {}
            Err(f) => return Err(study.locate(f)),
            Ok(()) => {}
        }
    }
    Ok(())
}

/// Where `path` leads: its folder resolved (links, `..`), with its name.
fn resolved(path: &Path) -> PathBuf {
    match (path.parent().map(Path::canonicalize), path.file_name()) {
        (Some(Ok(folder)), Some(name)) => folder.join(name),
        _ => path.to_path_buf(),
    }
}

/// A job's files must stay inside its folder also through symbolic links: the nearest
/// existing folder of every output, resolved, must be in the folder resolved.
fn refuse_escapes(studies: &[Study], dir: &Path) -> Result<(), Failure> {
    let Ok(root) = dir.canonicalize() else {
        return Ok(());
    };
    for study in studies {
        for (target, key, at) in &study.outputs {
            let resolved = target
                .ancestors()
                .find_map(|a| a.canonicalize().ok())
                .unwrap_or_else(|| root.clone());
            if !resolved.starts_with(&root) {
                return Err(Failure::input(format!(
                    "{at}: study `{}`: `{key}` leads out of the --out folder through a link \
                     (to {}); a job writes only inside it",
                    study.name,
                    resolved.display()
                )));
            }
        }
    }
    Ok(())
}

/// Standard output of a study: its `# name` line first, written only if the study prints.
struct Titled<'a> {
    inner: &'a mut dyn Write,
    title: Option<String>,
}

impl Write for Titled<'_> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        if let Some(title) = self.title.take() {
            self.inner.write_all(title.as_bytes())?;
        }
        self.inner.write(bytes)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// Runs checked studies in order, each one's printed text under a `# name` line as soon as it
/// is done. With `commit_each`, each study's files are in place when it ends (a later failure
/// leaves them); otherwise they stay staged in `io.files` for the caller to commit together.
pub fn run_studies(
    studies: &[Study],
    dir: &Path,
    io: &mut Io,
    commit_each: bool,
) -> Result<(), Failure> {
    create_folder(dir)?;
    for study in studies {
        let start = std::time::Instant::now();
        let mut stdout = Titled {
            inner: &mut *io.stdout,
            title: Some(format!("# {}\n", study.name)),
        };
        let result = crate::execute(
            &study.cli.command,
            &mut Io {
                files: &mut *io.files,
                stdout: &mut stdout,
            },
        );
        if commit_each && (result.is_ok() || result.as_ref().is_err_and(|f| f.partial)) {
            io.files.commit()?;
        }
        result.map_err(|f| study.locate(f))?;
        if !crate::quiet() {
            eprintln!(
                "{}: {} done in {:.3} s",
                study.name,
                study.command,
                start.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}

/// The keys of a study that slosh itself, not the command, takes.
const NOT_STUDY_KEYS: [(&str, &str); 3] = [
    (
        "help",
        "`help` is not an option of a study (see `slosh COMMAND --help`)",
    ),
    (
        "version",
        "`version` is not an option of a study (see `slosh --version`)",
    ),
    (
        "quiet",
        "`quiet` is an option of slosh itself, not of a study: run `slosh --quiet run JOB`",
    ),
];

/// Why `key = value` is not an option of the study's command, if it is not: an unknown name
/// (with the nearest ones), a switch given a value, or an option given true/false.
fn key_problem(cli: &clap::Command, command: &str, key: &str, value: &DeValue) -> Option<String> {
    if let Some((_, why)) = NOT_STUDY_KEYS.iter().find(|(k, _)| *k == key) {
        return Some(why.to_string());
    }
    let well_formed = key.chars().next().is_some_and(|c| c.is_ascii_lowercase())
        && key
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if !well_formed {
        return Some(format!(
            "`{key}` is not an option name: options are written as in `--t-end`, without the \
             dashes and with `_` for `-` (`t_end`)"
        ));
    }
    let sub = cli.find_subcommand(command)?;
    let flag = key.replace('_', "-");
    let options: Vec<&clap::Arg> = sub
        .get_arguments()
        .filter(|a| a.get_long().is_some())
        .collect();
    let Some(arg) = options.iter().find(|a| a.get_long() == Some(flag.as_str())) else {
        let known: Vec<String> = options
            .iter()
            .filter_map(|a| a.get_long())
            .filter(|l| !["help", "quiet"].contains(l))
            .map(|l| l.replace('-', "_"))
            .collect();
        let known_refs: Vec<&str> = known.iter().map(String::as_str).collect();
        let near = slosh_model::closest_names(key, &known_refs);
        return Some(match near.as_slice() {
            [] => format!(
                "`{command}` has no option `{key}`; it has {}",
                known.join(", ")
            ),
            near => format!(
                "`{command}` has no option `{key}`; did you mean {}?",
                near.iter()
                    .map(|n| format!("`{n}`"))
                    .collect::<Vec<_>>()
                    .join(" or ")
            ),
        });
    };
    let is_bool = matches!(value, DeValue::Boolean(_));
    let takes_value = arg.get_action().takes_values();
    if !takes_value && !is_bool {
        return Some(format!("`{key}` is a switch: write `{key} = true`"));
    }
    if takes_value && is_bool {
        return Some(format!("`{key}` takes a value, not true or false"));
    }
    None
}

/// Where an `out` or `plot` path of a study may point: inside the job's folder.
fn confined(key: &str, path: &str) -> Result<(), String> {
    let p = Path::new(path);
    if p.is_absolute() || p.has_root() {
        return Err(format!(
            "`{key} = \"{path}\"` is an absolute path: a job writes only inside its --out folder; \
             give a path relative to it"
        ));
    }
    if p.components()
        .any(|c| matches!(c, std::path::Component::ParentDir))
    {
        return Err(format!(
            "`{key} = \"{path}\"` leaves the --out folder (`..`): a job writes only inside it"
        ));
    }
    Ok(())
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
    let mut model: Option<(String, std::ops::Range<usize>)> = None;
    let mut shared_set: Vec<(String, String)> = Vec::new();
    let mut shared_set_at: Option<std::ops::Range<usize>> = None;
    let mut study_tables = Vec::new();
    for (key, value) in root.get_ref() {
        match key.get_ref().as_ref() {
            "model" => model = Some((string(value, "model", &fail)?, key.span())),
            "description" => {
                string(value, "description", &fail)?;
            }
            "set" => {
                shared_set = assignments(value, "set", &fail)?;
                shared_set_at = Some(key.span());
            }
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
    let mut studies: Vec<Study> = Vec::new();
    let mut written: Vec<(PathBuf, String, String)> = Vec::new();
    // The options of every command, for checking the keys (built once: it is not cheap).
    let cli = crate::Cli::command();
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
            let near = slosh_model::closest_names(&command_name, &STUDIES);
            let hint = match near.first() {
                Some(n) => format!("; did you mean `{n}`?"),
                None => String::new(),
            };
            return Err(fail(
                command.span(),
                format!(
                    "`{command_name}` is not a study{hint} (one of {})",
                    STUDIES.join(", ")
                ),
            ));
        }
        let name = match find("name") {
            Some((key, v)) => {
                let name = string(v, "name", &fail)?;
                if name.chars().any(char::is_control) {
                    return Err(fail(
                        key.span(),
                        "`name` must not hold control characters (it is printed)".into(),
                    ));
                }
                name
            }
            None => format!("{command_name}-{}", k + 1),
        };
        let mut locations: Vec<(String, String)> = Vec::new();
        let model_name = match find("model") {
            Some((key, v)) => {
                locations.push(("MODEL".into(), at(key.span())));
                string(v, "model", &fail)?
            }
            None => {
                let (m, key_span) = model.clone().ok_or_else(|| {
                    fail(
                        span.clone(),
                        format!("study `{name}` names no model: give `model` here or at the top"),
                    )
                })?;
                locations.push(("MODEL".into(), at(key_span)));
                m
            }
        };
        let mut argv = vec!["slosh".to_string(), command_name.clone(), model_name];
        let mut set = shared_set.clone();
        if let Some(s) = &shared_set_at {
            locations.push(("--set".into(), at(s.clone())));
        }
        let mut options: Vec<(String, std::ops::Range<usize>)> = Vec::new();
        let mut outputs = Vec::new();
        let mut reads = Vec::new();
        for (key, value) in table {
            let key_name = key.get_ref().as_ref();
            if OWN_KEYS.contains(&key_name) {
                continue;
            }
            if let Some(problem) = key_problem(&cli, &command_name, key_name, value.get_ref()) {
                return Err(fail(
                    key.span(),
                    format!("study `{name}` ({command_name}): {problem}"),
                ));
            }
            let flag = format!("--{}", key_name.replace('_', "-"));
            options.push((flag.clone(), key.span()));
            locations.retain(|(o, _)| *o != flag);
            locations.push((flag.clone(), at(key.span())));
            if key_name == "set" {
                for (n, v) in assignments(value, "set", &fail)? {
                    set.retain(|(m, _)| *m != n);
                    set.push((n, v));
                }
                continue;
            }
            let is_path = matches!(
                key_name,
                "out" | "plot" | "plot_orbits" | "plot_multipliers"
            );
            let is_input = matches!(key_name, "from_special" | "from_orbit");
            for item in option_values(value, key_name, &fail)? {
                match item {
                    OptionValue::Flag(true) => argv.push(flag.clone()),
                    OptionValue::Flag(false) => {}
                    OptionValue::Text(t) => {
                        argv.push(flag.clone());
                        if is_path {
                            confined(key_name, &t).map_err(|m| fail(key.span(), m))?;
                            let target = dir.join(&t);
                            if let Some((_, other, other_at)) =
                                written.iter().find(|(p, _, _)| *p == target)
                            {
                                return Err(fail(
                                    key.span(),
                                    format!(
                                        "study `{name}` writes `{t}`, which study `{other}` \
                                         ({other_at}) writes too"
                                    ),
                                ));
                            }
                            written.push((target.clone(), name.clone(), at(key.span())));
                            outputs.push((target.clone(), key_name.to_string(), at(key.span())));
                            argv.push(target.display().to_string());
                        } else if is_input {
                            // Read from the job's folder, where an earlier study writes it.
                            let source = dir.join(&t);
                            reads.push(source.clone());
                            argv.push(source.display().to_string());
                        } else {
                            argv.push(t);
                        }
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
            locations,
            outputs,
            reads,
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
