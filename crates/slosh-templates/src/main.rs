//! `slosh-templates modes N`: prints the spec of a vehicle carrying N pendulum slosh modes.
//!
//! `cargo run -q -p slosh-templates -- modes 4 > crates/slosh-model/models/slosh_vehicle_4modes.toml`
//!
//! This crate does not depend on the models, so a broken spec in `models/` never stops it.

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [kind, n] if kind == "modes" => match n.parse::<usize>() {
            Ok(n) if (1..=64).contains(&n) => print!("{}", slosh_templates::slosh_modes(n)),
            _ => fail(&format!("the number of modes must be 1 to 64, not `{n}`")),
        },
        _ => fail("expected `modes N`"),
    }
}

fn fail(message: &str) -> ! {
    eprintln!(
        "error: {message}\nusage: slosh-templates modes N   (a vehicle with N pendulum slosh modes)"
    );
    std::process::exit(2);
}
