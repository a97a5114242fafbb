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
pub mod mechanics;
pub mod parse;
pub mod rational;
pub mod spec;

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
    /// The equations, readable.
    pub equations_text: String,
}

/// Parses, derives and emits one spec given as text. `file` names it in messages; the model
/// takes the name `name`.
pub fn generate_str(file: &str, name: &str, text: &str) -> Result<Generated, SpecError> {
    let spec = spec::parse_spec(file, name, text)?;
    let derived = mechanics::derive_all(&spec)?;
    let emitted = parallel_map(&derived, |equations| {
        (
            codegen::functions_source(equations),
            codegen::equations_text(equations),
        )
    });
    let variants = derived
        .into_iter()
        .zip(emitted)
        .map(
            |(equations, (functions, equations_text))| GeneratedVariant {
                functions,
                equations_text,
                equations,
            },
        )
        .collect();
    Ok(Generated { spec, variants })
}

/// `f` applied to every item, one scoped thread per item after the first (the variants of a
/// spec are few and independent), in order.
pub(crate) fn parallel_map<'a, T: Sync, R: Send>(
    items: &'a [T],
    f: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    let Some((first, rest)) = items.split_first() else {
        return Vec::new();
    };
    let f = &f;
    std::thread::scope(|scope| {
        // Derivation recurses over expression trees: the main thread's stack size, not the
        // 2 MiB default of spawned threads. Where no thread can be had, the work is done here.
        let spawned: Vec<_> = rest
            .iter()
            .map(|item: &'a T| {
                std::thread::Builder::new()
                    .stack_size(8 << 20)
                    .spawn_scoped(scope, move || f(item))
                    .map_err(|_| item)
            })
            .collect();
        let mut out = vec![f(first)];
        out.extend(spawned.into_iter().map(|h| {
            match h {
                Ok(handle) => handle
                    .join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
                Err(item) => f(item),
            }
        }));
        out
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
/// functions file and an equations file per variant, and `models.rs`, the registry, whose
/// code refers to the runtime types at the path `runtime`. `display_root` is stripped from
/// spec paths shown in messages and metadata. Files are only rewritten when their content
/// changes, so that an unchanged spec does not trigger recompilation.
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
    }
    let mut files = Vec::new();
    let mut write = |name: &str, content: &str| -> Result<(), SpecError> {
        let path = out_dir.join(name);
        if std::fs::read_to_string(&path).ok().as_deref() != Some(content) {
            std::fs::write(&path, content)
                .map_err(|e| io_error(format!("cannot write {}", path.display()), e))?;
        }
        files.push(path);
        Ok(())
    };
    let mut entries = Vec::new();
    for (file, g) in &generated {
        for v in &g.variants {
            let functions_file = codegen::functions_file_name(&v.equations);
            let equations_file = functions_file.replace(".rs", ".equations.txt");
            write(&functions_file, &v.functions)?;
            write(&equations_file, &v.equations_text)?;
            entries.push(codegen::RegistryEntry {
                spec_name: &g.spec.name,
                spec_file: file,
                equations: &v.equations,
                functions_file,
                equations_file,
            });
        }
    }
    write("models.rs", &codegen::registry_source(&entries, runtime))?;
    Ok(BuildOutput { specs, files })
}
