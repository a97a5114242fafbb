//! A job file, parsed and checked against the command-line parser (nothing is run): any text
//! gives studies or a located error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = slosh_cli::commands::run::parse("job.toml", text, std::path::Path::new("out"));
    }
});
