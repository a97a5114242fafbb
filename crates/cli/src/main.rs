//! `slosh`: the command line of the slosh workbench.

use clap::Parser;
use slosh_cli::Cli;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    slosh_cli::QUIET.store(cli.quiet, std::sync::atomic::Ordering::Relaxed);
    let result = slosh_cli::execute(cli.command);
    match result {
        Ok(text) => {
            // A closed pipe (`slosh ... | head`) is not an error of ours.
            let _ = std::io::Write::write_all(&mut std::io::stdout(), text.as_bytes());
            ExitCode::SUCCESS
        }
        Err(failure) => {
            let _ = std::io::Write::write_all(&mut std::io::stdout(), failure.partial.as_bytes());
            eprintln!("error: {}", failure.message);
            ExitCode::from(failure.code)
        }
    }
}
