//! `slosh`: the command line of the slosh workbench.

use clap::Parser;
use slosh_cli::files::{Files, remove_temporaries};
use slosh_cli::{Cli, Io, stdout_failure};
use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    slosh_cli::QUIET.store(cli.quiet, std::sync::atomic::Ordering::Relaxed);
    // An interrupt removes the temporary files of outputs not yet complete; the targets keep
    // their old content. It is said, even with --quiet: the results are not all there.
    let _ = ctrlc::set_handler(|| {
        remove_temporaries();
        // Not eprintln!: on a closed standard error it would panic this thread before the exit.
        let _ = writeln!(
            std::io::stderr(),
            "interrupted: outputs not finished were not written (their files keep their old \
             content); what went to standard output is cut short"
        );
        std::process::exit(130);
    });
    let mut files = Files::new();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let result = slosh_cli::numbers::with_digits(cli.digits, || {
        slosh_cli::execute(
            &cli.command,
            &mut Io {
                files: &mut files,
                stdout: &mut out,
            },
        )
    });
    let flushed = out.flush().map_err(stdout_failure);
    let committed = match &result {
        Ok(()) => files.commit(),
        Err(f) if f.partial => files.commit(),
        Err(_) => Ok(()),
    };
    // The first thing that went wrong is reported; a closed pipe (`slosh ... | head`) is not
    // an error of ours.
    match result.and(committed).and(flushed) {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) if failure.code == 0 => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("error: {}", failure.message);
            ExitCode::from(failure.code)
        }
    }
}
