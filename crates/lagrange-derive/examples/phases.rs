//! Times the phases of generating one spec: `cargo run --release -p lagrange-derive --example phases -- SPEC.toml`.

use std::time::Instant;

fn main() {
    let path = std::env::args().nth(1).expect("usage: phases SPEC.toml");
    let text = std::fs::read_to_string(&path).expect("readable spec");
    for _ in 0..std::env::var("PHASES_REPEAT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3)
    {
        let t0 = Instant::now();
        let spec = lagrange_derive::spec::parse_spec(&path, "model", &text).expect("valid spec");
        let t1 = Instant::now();
        let eqs = lagrange_derive::mechanics::derive_all(&spec).expect("derivable");
        let t2 = Instant::now();
        let mut bytes = 0;
        for eq in &eqs {
            bytes += lagrange_derive::codegen::functions_source(eq).len();
        }
        let t3 = Instant::now();
        for eq in &eqs {
            bytes += lagrange_derive::readable::equations_text(eq).len();
        }
        let t4 = Instant::now();
        let nodes: usize = eqs.iter().map(|e| e.graph.len()).sum();
        println!(
            "parse {:?}  derive {:?}  functions {:?}  text {:?}  ({nodes} nodes, {bytes} bytes)",
            t1 - t0,
            t2 - t1,
            t3 - t2,
            t4 - t3
        );
    }
}
