//! Operations of the generated code of a vehicle with N pendulum slosh modes (N = 1, 4, 8),
//! per function of the non-dimensional variant: `cargo run --release -p slosh-templates
//! --example op_counts`. The table of `docs/performance.md` ("Operations of the generated
//! code") is its output.

const MODES: [usize; 3] = [1, 4, 8];
const FUNCTIONS: [&str; 4] = [
    "mass_forcing",
    "factor_mass",
    "solve_mass",
    "residual_jacobians",
];

fn main() {
    println!("| N | {} | Rust emitted |", FUNCTIONS.join(" | "));
    println!("| --- |{} --- |", " --- |".repeat(FUNCTIONS.len()));
    for n in MODES {
        let spec = slosh_templates::slosh_modes(n);
        let generated = lagrange_derive::generate_str("slosh_modes.toml", "slosh_modes", &spec)
            .unwrap_or_else(|e| panic!("{n} modes: {e}"));
        let variant = &generated.variants[0];
        let counts = lagrange_derive::op_count::operation_counts(&variant.functions);
        let cells: Vec<String> = FUNCTIONS
            .iter()
            .map(|f| {
                counts
                    .iter()
                    .find(|(name, _)| name == f)
                    .map_or("–".to_string(), |(_, c)| c.to_string())
            })
            .collect();
        println!(
            "| {n} | {} | {} kB |",
            cells.join(" | "),
            variant.functions.len() / 1000
        );
    }
}
