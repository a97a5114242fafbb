//! The values of command-line options (`--set`, `--state`, `--grid`, `--range`, `--shard`,
//! `--family`), and whole argument lists through the parser and the checks every command
//! makes before computing: a value or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use slosh_cli::commands;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let model = slosh_model::find("slosh_vehicle").expect("the paper's model");
    let info = model.info();
    let items = [text.to_string()];
    let _ = slosh_cli::assignments::parse("--set", &items);
    let _ = commands::state(info, "--state", &items);
    let _ = commands::family(info, text, &[]);
    let _ = commands::boundary::parse_range(text);
    let _ = commands::sweep::parse_axis(info, text);
    let _ = commands::sweep::parse_shard(text);
    if let Ok(axis) = commands::sweep::parse_axis(info, text) {
        let _ = slosh_model::sweep::grid_size(&[axis]);
    }
    // The whole command line, split at spaces (parsed, not run).
    let mut argv = vec!["slosh".to_string()];
    argv.extend(text.split(' ').map(str::to_string));
    // Parsed and checked as a command would before computing (never run); jobs and
    // `reproduce` are left out: their checks read job files and create folders.
    if let Ok(cli) = slosh_cli::parse_from(&argv)
        && !matches!(
            cli.command,
            slosh_cli::Command::Run(_) | slosh_cli::Command::Reproduce(_)
        )
    {
        let _ = slosh_cli::check(&cli.command, &mut slosh_cli::files::Files::new());
    }
});
