//! `lagrange-derive`: a Lagrangian spec becomes Rust source for its equations of motion.
//!
//! A spec (TOML, see `docs/spec.md`) gives coordinates, parameters, the energies T and V (or
//! L), generalized forces and parameterizations. The generator parses its expressions with
//! `syn` into a hash-consed expression DAG ([`expr`]), derives the Euler–Lagrange equations
//! M(q) q̈ = F(q, q̇, p) and exact derivatives of their residual ([`mechanics`]), and emits
//! Rust functions for them with `quote` and `prettyplease` ([`codegen`]). It knows nothing
//! about any particular model; it is meant to run from a build script.

pub mod codegen;
pub mod error;
pub mod expr;
pub mod factor;
pub mod mechanics;
pub mod model_tapes;
pub mod op_count;
pub mod parse;
pub mod rational;
pub mod readable;
pub mod render;
pub mod simplify;
pub mod spec;
pub mod tape;

pub use error::{Location, SpecError};
pub use mechanics::Equations;
pub use spec::Spec;

use std::path::{Path, PathBuf};

/// The generated text of one spec: per variant, its equations, its functions source and its
/// readable equations.
pub struct Generated {
    pub spec: Spec,
    pub variants: Vec<GeneratedVariant>,
}

/// One variant of a spec, generated.
pub struct GeneratedVariant {
    pub equations: Equations,
    /// Rust source of its functions.
    pub functions: String,
    /// The equations, readable: text, LaTeX (an `align` environment) and JSON.
    pub equations_text: String,
    pub equations_latex: String,
    pub equations_json: String,
    /// The tapes of M, F and the residual's Jacobians ([`model_tapes`]) as bytes, or why
    /// there are none.
    pub tapes: Result<Vec<u8>, String>,
}

/// Parses, derives and emits one spec given as text. `file` names it in messages; the model
/// takes the name `name`.
pub fn generate_str(file: &str, name: &str, text: &str) -> Result<Generated, SpecError> {
    let spec = spec::parse_spec(file, name, text)?;
    let derived = mechanics::derive_all(&spec)?;
    let emitted = parallel_map(&derived, |equations| {
        (
            codegen::functions_source(equations),
            [
                readable::equations_text(equations),
                readable::equations_latex(equations),
                readable::equations_json(equations),
            ],
            model_tapes::ModelTapes::new(&factor::for_code(equations)).map(|t| t.to_bytes()),
        )
    });
    let variants = derived
        .into_iter()
        .zip(emitted)
        .map(
            |(equations, (functions, [equations_text, equations_latex, equations_json], tapes))| {
                GeneratedVariant {
                    functions,
                    equations_text,
                    equations_latex,
                    equations_json,
                    tapes,
                    equations,
                }
            },
        )
        .collect();
    Ok(Generated { spec, variants })
}

/// The stack of the threads that derive and emit, whatever thread calls the generator.
/// Parsing, differentiation, printing and emission recurse as deep as an expression nests,
/// which the limits bound ([`parse::MAX_DEPTH`] for what a spec writes, [`expr::Budget::depth`]
/// for its derivatives, brackets and runs of operators for the syntax). Specs at the limits
/// (`tests/trial_defects.rs`, `tests/limits.rs`) were measured to need about 2 MB in the test
/// profile, an eighth of this; derivatives may nest four times deeper than a spec, and in
/// practice nest a level or two deeper. A larger stack is not free: past the C library's
/// cache of thread stacks, each call maps and faults in fresh ones (64 MiB made the paper's
/// model 4% slower to generate).
pub const STACK_SIZE: usize = 16 << 20;

/// `f` applied to every item, one scoped thread per item (the variants of a spec are few and
/// independent), in order. Where no thread can be had, the work is done on the caller's.
pub(crate) fn parallel_map<'a, T: Sync, R: Send>(
    items: &'a [T],
    f: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    let f = &f;
    std::thread::scope(|scope| {
        let spawned: Vec<_> = items
            .iter()
            .map(|item: &'a T| {
                std::thread::Builder::new()
                    .stack_size(STACK_SIZE)
                    .spawn_scoped(scope, move || f(item))
                    .map_err(|_| item)
            })
            .collect();
        spawned
            .into_iter()
            .map(|h| match h {
                Ok(handle) => handle
                    .join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
                Err(item) => f(item),
            })
            .collect()
    })
}

/// Parses and derives one spec given as text (no code is emitted): the equations of the
/// model named `model` (`name` for the default variant, `name.variant` for another).
pub fn derive_model(
    file: &str,
    name: &str,
    text: &str,
    model: &str,
) -> Result<Equations, SpecError> {
    let spec = spec::parse_spec(file, name, text)?;
    mechanics::derive_all(&spec)?
        .into_iter()
        .find(|e| e.model_name == model)
        .ok_or_else(|| {
            SpecError::new(
                spec.location.clone(),
                format!("the spec has no model `{model}`"),
            )
        })
}

/// Parses, derives and emits one spec file; the model is named after the file stem.
pub fn generate_file(path: &Path) -> Result<Generated, SpecError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        SpecError::new(
            Location {
                file: file.clone(),
                line: 0,
                column: 0,
            },
            format!("cannot read the spec: {e}"),
        )
    })?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    generate_str(&file, &name, &text)
}

/// What a build script needs to know after generating a folder of specs.
pub struct BuildOutput {
    /// The spec files read (to rerun the build when one changes).
    pub specs: Vec<PathBuf>,
    /// Every file written or left unchanged in the output folder.
    pub files: Vec<PathBuf>,
}

/// Generates every `*.toml` spec in `spec_dir` (in file-name order) into `out_dir`: a
/// functions file and an equations file per variant in its `models` folder, and beside it
/// `models.rs`, the registry, whose code refers to the runtime types at the path `runtime`.
/// `display_root` is stripped from spec paths shown in messages and metadata. Two models or
/// two generated files with the same name, ignoring case (which some file systems do), are
/// an error that names both specs. Files are only rewritten when their content changes, so
/// that an unchanged spec does not trigger recompilation.
pub fn generate_dir(
    spec_dir: &Path,
    out_dir: &Path,
    runtime: &str,
    display_root: &Path,
) -> Result<BuildOutput, SpecError> {
    let io_error = |what: String, e: std::io::Error| {
        SpecError::new(
            Location {
                file: spec_dir.display().to_string(),
                line: 0,
                column: 0,
            },
            format!("{what}: {e}"),
        )
    };
    let mut specs: Vec<PathBuf> = std::fs::read_dir(spec_dir)
        .map_err(|e| io_error(format!("cannot list {}", spec_dir.display()), e))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    specs.sort();
    let mut generated = Vec::new();
    let mut texts = Vec::new();
    for path in &specs {
        let shown = path.strip_prefix(display_root).unwrap_or(path);
        let file = shown.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| io_error(format!("cannot read {file}"), e))?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        generated.push((file.clone(), generate_str(&file, &name, &text)?));
        texts.push(text);
    }
    let mut outputs = Vec::new();
    let mut entries = Vec::new();
    for ((file, g), text) in generated.iter().zip(&texts) {
        // The spec itself, for what reads it again at run time (`slosh model`, the tests).
        let spec_file = codegen::spec_copy_name(&g.spec.name);
        outputs.push(Output::new(&spec_file, text.clone(), &g.spec));
        for v in &g.variants {
            let functions_file = codegen::functions_file_name(&v.equations);
            outputs.push(Output::new(&functions_file, v.functions.clone(), &g.spec));
            let tapes_file = codegen::tapes_file_name(&v.equations);
            outputs.push(Output::new(
                &tapes_file,
                tapes_file_content(&v.tapes),
                &g.spec,
            ));
            let texts = [&v.equations_text, &v.equations_latex, &v.equations_json];
            let equations_files = ["txt", "tex", "json"]
                .map(|extension| codegen::equations_file_name(&v.equations, extension));
            for (file, text) in equations_files.iter().zip(texts) {
                outputs.push(Output::new(file, text.clone(), &g.spec));
            }
            entries.push(codegen::RegistryEntry {
                spec_name: &g.spec.name,
                spec_file: file,
                spec_copy: spec_file.clone(),
                equations: &v.equations,
                functions_file,
                equations_files,
                tapes_file,
            });
        }
    }
    check_model_names(&generated)?;
    let registry = codegen::registry_source(&entries, runtime);
    outputs.push(Output {
        name: codegen::REGISTRY_FILE.to_string(),
        content: registry.into_bytes(),
        spec: None,
    });
    check_file_names(&outputs)?;
    let models = out_dir.join(codegen::MODELS_FOLDER);
    std::fs::create_dir_all(&models)
        .map_err(|e| io_error(format!("cannot create {}", models.display()), e))?;
    let mut files = Vec::new();
    for output in &outputs {
        let path = out_dir.join(&output.name);
        if std::fs::read(&path).ok().as_deref() != Some(output.content.as_slice()) {
            std::fs::write(&path, &output.content)
                .map_err(|e| io_error(format!("cannot write {}", path.display()), e))?;
        }
        files.push(path);
    }
    Ok(BuildOutput { specs, files })
}

/// A file to write into the output folder: its path relative to it, its content, and the
/// spec it comes from (none for the registry).
struct Output<'a> {
    name: String,
    content: Vec<u8>,
    spec: Option<&'a Spec>,
}

impl<'a> Output<'a> {
    fn new(name: &str, content: impl Into<Vec<u8>>, spec: &'a Spec) -> Output<'a> {
        Output {
            name: name.to_string(),
            content: content.into(),
            spec: Some(spec),
        }
    }
}

/// A variant's tapes file: its tapes' bytes, or, where there are none, why
/// ([`model_tapes::ModelTapes::from_bytes`] gives it back as its error).
fn tapes_file_content(tapes: &Result<Vec<u8>, String>) -> Vec<u8> {
    match tapes {
        Ok(bytes) => bytes.clone(),
        Err(why) => model_tapes::ModelTapes::none(why),
    }
}

/// No two specs may give models of the same name: one would be unreachable, or, through
/// its files, run the other's equations. Distinct specs in one folder have distinct names, so
/// this finds names that differ only in case.
fn check_model_names(generated: &[(String, Generated)]) -> Result<(), SpecError> {
    let models = generated.iter().flat_map(|(_, g)| {
        g.variants
            .iter()
            .map(|v| (v.equations.model_name.clone(), &g.spec))
    });
    match first_clash(models) {
        None => Ok(()),
        Some(((earlier, first), (name, second))) => {
            Err(same_name_error("the model", &name, &earlier, second, first))
        }
    }
}

/// No two generated files may have the same path, ignoring case as some file systems do:
/// the second would overwrite the first.
fn check_file_names(outputs: &[Output]) -> Result<(), SpecError> {
    // Checked before anything is written, so that no file of a spec is left half made.
    for output in outputs {
        let file = output.name.rsplit('/').next().unwrap_or(&output.name);
        if let (true, Some(spec)) = (file.len() > MAX_FILE_NAME, output.spec) {
            return Err(SpecError::new(
                spec.location.clone(),
                format!(
                    "the generated file `{file}` has a name of {} bytes; file systems allow {MAX_FILE_NAME}",
                    file.len()
                ),
            )
            .help("shorten the spec's file name (the model's name) or its variant's name"));
        }
    }
    let files = outputs.iter().map(|o| (o.name.clone(), o.spec));
    let Some(((earlier, first), (name, second))) = first_clash(files) else {
        return Ok(());
    };
    Err(match (second, first) {
        (Some(second), Some(first)) => {
            same_name_error("the generated file", &name, &earlier, second, first)
        }
        // The registry has its own place (`codegen::MODELS_FOLDER`): a guard, should that change.
        (Some(spec), None) | (None, Some(spec)) => SpecError::new(
            spec.location.clone(),
            format!("the generated file `{name}` of this spec would overwrite the registry"),
        )
        .help("rename the spec file"),
        (None, None) => unreachable!("there is one registry"),
    })
}

/// The longest file name (in bytes) that common file systems take (ext4, APFS, NTFS).
const MAX_FILE_NAME: usize = 255;

/// The first item whose name equals an earlier one's, ignoring case, with that earlier one.
fn first_clash<T>(items: impl Iterator<Item = (String, T)>) -> Option<((String, T), (String, T))> {
    let mut seen: std::collections::HashMap<String, (String, T)> = Default::default();
    for (name, item) in items {
        let key = name.to_ascii_lowercase();
        if let Some(earlier) = seen.remove(&key) {
            return Some((earlier, (name, item)));
        }
        seen.insert(key, (name, item));
    }
    None
}

/// The error for the `kind` (model, generated file) `name` of `spec`, whose name the `earlier`
/// one of `first` already has.
fn same_name_error(kind: &str, name: &str, earlier: &str, spec: &Spec, first: &Spec) -> SpecError {
    let case = if name == earlier {
        String::new()
    } else {
        format!(" (`{earlier}`: the names differ only in case, which some file systems ignore)")
    };
    SpecError::new(
        spec.location.clone(),
        format!(
            "{kind} `{name}` of this spec has the name of one from {}{case}",
            first.location.file
        ),
    )
    .help("rename one of the two spec files")
}
