//! A spec, parsed, derived and emitted: any text gives generated Rust or a located error,
//! never a panic, a hang or unbounded memory.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = lagrange_derive::generate_str("fuzz.toml", "fuzz", text);
    }
});
