//! One module per subcommand.

pub mod boundary;
pub mod continuation;
pub mod cycle_curves;
pub mod cycles;
pub mod eval;
pub mod linear;
pub mod model;
pub mod models;
pub mod orbit_file;
pub mod reproduce;
pub mod run;
pub mod simulate;
pub mod steps;
pub mod sweep;

use crate::Failure;
use slosh_model::Model;

pub use steps::Steps;

/// Figures of a command's result.
#[derive(clap::Args)]
pub struct PlotArgs {
    /// Also draw the result to FILE.svg or FILE.png (repeat the option for both).
    #[arg(long, value_name = "FILE.svg|png")]
    pub plot: Vec<std::path::PathBuf>,
}

/// Figure files staged for writing, with their formats.
pub type Figures = Vec<(crate::files::FileId, crate::plot::ImageFormat)>;

impl PlotArgs {
    /// Stages the figure files: their extensions and folders are checked before any work.
    pub fn stage(&self, files: &mut crate::files::Files) -> Result<Figures, Failure> {
        self.plot
            .iter()
            .map(|path| {
                let format = crate::plot::image_format(path, "--plot")?;
                Ok((files.stage(path, "--plot")?, format))
            })
            .collect()
    }
}

/// Draws the figure `make` builds into the staged files, only if there are any.
pub fn draw(
    files: &mut crate::files::Files,
    figures: &Figures,
    make: impl FnOnce() -> crate::plot::Plot,
) -> Result<(), Failure> {
    if figures.is_empty() {
        return Ok(());
    }
    crate::plot::save_all(&make(), files, figures)
}

/// The model of this name, or an input error naming the closest ones.
/// A count given on the command line (a number of points, intervals, steps): clap's own
/// parser says only "invalid digit found in string" of `-3` or `2.5`.
pub fn count(text: &str) -> Result<usize, String> {
    text.trim().parse().map_err(|_| {
        format!("`{text}` is not a count: give a whole number 0, 1, 2, … (no sign, no decimals)")
    })
}

pub fn find_model(name: &str) -> Result<&'static dyn Model, Failure> {
    if is_spec_path(name) {
        return runtime_model(name);
    }
    slosh_model::find(name).map_err(|e| Failure::input(e).at("MODEL"))
}

/// Whether a MODEL argument names a spec file rather than a registered model: it ends in
/// `.toml` (in any case) or has a folder in it; registered names have neither.
pub fn is_spec_path(name: &str) -> bool {
    name.to_ascii_lowercase().ends_with(".toml") || name.contains('/') || name.contains('\\')
}

/// The spec files read by this run (canonical paths), which no output may write over.
pub fn specs_read() -> Vec<std::path::PathBuf> {
    SPECS_READ.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

static SPECS_READ: std::sync::Mutex<Vec<std::path::PathBuf>> = std::sync::Mutex::new(Vec::new());

/// The model of a spec file read, derived and compiled to tapes now (a few milliseconds);
/// every spec error comes with its file, line and column. The model lives until the process
/// ends (a command works with one).
fn runtime_model(path: &str) -> Result<&'static dyn Model, Failure> {
    static LOADED: std::sync::Mutex<Vec<(String, &'static slosh_model::RuntimeModel)>> =
        std::sync::Mutex::new(Vec::new());
    let mut loaded = LOADED.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, model)) = loaded.iter().find(|(p, _)| p == path) {
        return Ok(*model);
    }
    if !path.to_ascii_lowercase().ends_with(".toml") {
        return Err(Failure::input(format!(
            "{path}: a spec file's name ends in `.toml` (or give a registered model's name, see `slosh models`)"
        ))
        .at("MODEL"));
    }
    let model = slosh_model::RuntimeModel::from_file(std::path::Path::new(path))
        .map_err(|e| Failure::input(e).at("MODEL"))?;
    if let Ok(canonical) = std::path::Path::new(path).canonicalize() {
        SPECS_READ
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(canonical);
    }
    let model: &'static slosh_model::RuntimeModel = Box::leak(Box::new(model));
    loaded.push((path.to_string(), model));
    Ok(model)
}

/// The parameters of a model on the command line.
#[derive(clap::Args)]
pub struct ParameterArgs {
    /// Parameter values `name=value,...` (unlisted ones take their defaults).
    #[arg(long, value_name = "NAME=VALUE,...")]
    set: Vec<String>,
    /// Dimensional input `name=value,...` for the parameters of the spec's base model (such
    /// as m0, m, R, l, b, k, g for `slosh_vehicle`), converted by the spec's [from_base];
    /// unlisted ones take the base model's defaults, and --set applies after.
    #[arg(long, value_name = "NAME=VALUE,...")]
    dimensional: Vec<String>,
}

impl ParameterArgs {
    /// Refuses a `--set` of a parameter that the run itself varies (`option` names how):
    /// its value would be silently overridden.
    pub fn refuse_varied(
        &self,
        info: &slosh_model::ModelInfo,
        varied: &[usize],
        option: &str,
    ) -> Result<(), Failure> {
        for (index, _) in self.overrides(info)? {
            if varied.contains(&index) {
                let name = info.parameters[index].name;
                return Err(Failure::input(format!(
                    "--set {name}: `{name}` is varied by {option}, which would override it; \
                     leave it out of --set"
                ))
                .at("--set"));
            }
        }
        Ok(())
    }

    /// The `--set` assignments alone, as (parameter index, value), each name checked.
    pub fn overrides(&self, info: &slosh_model::ModelInfo) -> Result<Vec<(usize, f64)>, Failure> {
        let set = |e: String| Failure::input(e).at("--set");
        crate::assignments::parse("--set", &self.set)
            .map_err(set)?
            .into_iter()
            .map(|(name, value)| {
                let index = info
                    .parameter_index(&name)
                    .map_err(|e| set(e.to_string()))?;
                Ok((index, value))
            })
            .collect()
    }
}

/// The parameter vector: the model's defaults (or the converted `--dimensional` input) with
/// `--set` overrides, every value checked against its range.
pub fn parameters(model: &dyn Model, args: &ParameterArgs) -> Result<Vec<f64>, Failure> {
    let info = model.info();
    let mut p = info.defaults();
    if !args.dimensional.is_empty() {
        let base = find_model(info.base).map_err(|_| {
            Failure::input(format!(
                "--dimensional converts from the base model `{}`, which is not a registered \
                 model: a spec read from a file gives its default model only (docs/spec.md, \
                 \"Specs without a rebuild\"); give the parameters of `{}` with --set",
                info.base, info.name
            ))
            .at("--dimensional")
        })?;
        let mut d = base.info().defaults();
        let dimensional = |e: String| Failure::input(e).at("--dimensional");
        let given =
            crate::assignments::parse("--dimensional", &args.dimensional).map_err(dimensional)?;
        for (name, value) in &given {
            let index = base
                .info()
                .parameter_index(name)
                .map_err(|e| dimensional(e.to_string()))?;
            d[index] = *value;
        }
        // A base parameter the conversion does not read would be dropped silently.
        if let Some(reference) = model.parameters_from_base(&d).and_then(Result::ok) {
            for (name, _) in &given {
                let index = base
                    .info()
                    .parameter_index(name)
                    .map_err(|e| dimensional(e.to_string()))?;
                let mut moved = d.clone();
                moved[index] = d[index] * 1.5 + 1.0;
                if model.parameters_from_base(&moved).and_then(Result::ok)
                    == Some(reference.clone())
                {
                    return Err(dimensional(format!(
                        "--dimensional {name}: `{}` does not depend on `{name}` (it is fixed or \
                         derived there); use the model `{}` to vary it",
                        info.name, info.base
                    )));
                }
            }
        }
        base.info()
            .check_parameters(&d)
            .map_err(|e| dimensional(format!("--dimensional: {e}")))?;
        p = match model.parameters_from_base(&d) {
            None if model.info().name == info.base => d,
            None => {
                return Err(dimensional(format!(
                    "--dimensional: the spec of `{}` gives no [from_base] conversion from `{}`",
                    info.name, info.base
                )));
            }
            Some(converted) => converted.map_err(|e| {
                dimensional(format!("--dimensional: the converted parameters: {e}"))
            })?,
        };
        info.check_parameters(&p).map_err(|e| {
            dimensional(format!(
                "--dimensional gives parameters outside their ranges: {e}"
            ))
        })?;
    }
    for (index, value) in args.overrides(info)? {
        p[index] = value;
    }
    info.check_parameters(&p)
        .map_err(|e| Failure::input(e).at("--set"))?;
    Ok(p)
}

/// The index of the parameter `--vary` names, with its `--from` and `--to` values checked
/// against its range.
pub fn varied(
    info: &slosh_model::ModelInfo,
    name: &str,
    [from, to]: [f64; 2],
) -> Result<usize, Failure> {
    let index = info
        .parameter_index(name)
        .map_err(|e| Failure::input(e).at("--vary"))?;
    for (what, value) in [("--from", from), ("--to", to)] {
        if !info.parameters[index].allows(value) {
            return Err(Failure::input(format!(
                "{what} {}: parameter `{name}` must lie in {}",
                crate::output::number(value),
                info.parameters[index].range()
            ))
            .at(what));
        }
    }
    Ok(index)
}

/// One run per value of a parameter: `NAME=V1,V2,...` as given to `--family`.
pub struct Family {
    pub name: String,
    pub index: usize,
    pub values: Vec<f64>,
}

/// Parses `--family NAME=V1,V2,...`, each value checked against the parameter's range; the
/// parameter must not be one of `varied` (a family over a varied parameter would label
/// identical runs with different values).
pub fn family(
    info: &slosh_model::ModelInfo,
    text: &str,
    varied: &[usize],
) -> Result<Family, Failure> {
    let fail = |m: String| Failure::input(m).at("--family");
    let (name, list) = text
        .split_once('=')
        .ok_or_else(|| fail(format!("--family `{text}`: expected NAME=V1,V2,...")))?;
    let name = name.trim();
    let index = info
        .parameter_index(name)
        .map_err(|e| fail(e.to_string()))?;
    if varied.contains(&index) {
        return Err(fail(format!(
            "--family {name}: `{name}` is varied by the run itself; a family holds another \
             parameter at each of its values"
        )));
    }
    let mut values = Vec::new();
    for v in list.split(',') {
        let x: f64 = v
            .trim()
            .parse()
            .map_err(|_| fail(format!("--family {name}: `{v}` is not a number")))?;
        if !info.parameters[index].allows(x) {
            return Err(fail(format!(
                "--family: {name}={} is outside its allowed range {}",
                crate::output::number(x),
                info.parameters[index].range()
            )));
        }
        if values.contains(&x) {
            return Err(fail(format!(
                "--family {name}: {} is given twice",
                crate::output::number(x)
            )));
        }
        values.push(x);
    }
    Ok(Family {
        name: name.to_string(),
        index,
        values,
    })
}

/// A state vector from `name=value,...` assignments of `option` (unlisted states are 0).
pub fn state(
    info: &slosh_model::ModelInfo,
    option: &str,
    items: &[String],
) -> Result<Vec<f64>, Failure> {
    let fail = |m: String| Failure::input(m).at(option);
    let mut y = vec![0.0; info.ny()];
    for (name, value) in crate::assignments::parse(option, items).map_err(fail)? {
        y[info.state_index(&name).map_err(|e| fail(e.to_string()))?] = value;
    }
    Ok(y)
}
