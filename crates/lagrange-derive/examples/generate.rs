//! Generates one spec and prints its readable equations and Rust source:
//! `cargo run -p lagrange-derive --example generate -- path/to/spec.toml`.

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: generate SPEC.toml");
        std::process::exit(2);
    };
    match lagrange_derive::generate_file(std::path::Path::new(&path)) {
        Ok(g) => {
            for v in &g.variants {
                println!(
                    "== {} ==\n{}\n{}",
                    v.equations.model_name, v.equations_text, v.functions
                );
            }
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
