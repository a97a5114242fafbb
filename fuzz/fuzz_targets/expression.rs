//! An expression in a valid spec (a term added to the paper's potential energy): parsed,
//! derived and emitted, or a located error; this reaches the derivation that random spec
//! text rarely does.
#![no_main]

use libfuzzer_sys::fuzz_target;

const SPEC: &str = include_str!("../../crates/slosh-model/models/slosh_vehicle.toml");
const V: &str = "V = \"m0*g*x + m*g*x_p + 0.5*k*theta.powi(2)\"";

fuzz_target!(|data: &[u8]| {
    let Ok(term) = std::str::from_utf8(data) else {
        return;
    };
    if term.contains(['"', '\\', '\n']) {
        return; // it must stay inside one TOML string
    }
    let spec = SPEC.replace(
        V,
        &format!("V = \"m0*g*x + m*g*x_p + 0.5*k*theta.powi(2) + ({term})\""),
    );
    let _ = lagrange_derive::generate_str("fuzz.toml", "fuzz", &spec);
});
