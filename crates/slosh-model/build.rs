//! Generates every model in `models/` with `lagrange-derive`. A spec error stops the build
//! with the spec's file, line and column, and what to do.

use std::path::PathBuf;

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("set by cargo"));
    let specs = manifest.join("models");
    println!("cargo::rerun-if-changed={}", specs.display());
    let root = manifest
        .parent()
        .and_then(|p| p.parent())
        .unwrap_or(&manifest);
    match lagrange_derive::generate_dir(&specs, &out, "crate::model", root) {
        Ok(output) => {
            for spec in output.specs {
                println!("cargo::rerun-if-changed={}", spec.display());
            }
        }
        Err(e) => {
            // `cargo::error` adds its own "error:" prefix.
            println!("cargo::error={}: {}", e.location, e.message);
            if let Some(help) = &e.help {
                println!("cargo::error=  help: {help}");
            }
            std::process::exit(1);
        }
    }
}
