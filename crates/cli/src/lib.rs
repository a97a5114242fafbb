//! The `slosh` command line as a library: the parser, the commands and their output, so
//! that job files, `reproduce` and the fuzz targets run the same code as the binary.

pub mod assignments;
pub mod budget;
pub mod commands;
pub mod files;
pub mod numbers;
pub mod output;
pub mod plot;

use clap::{Parser, Subcommand};

/// Stability of vehicles carrying sloshing liquid, and of any mechanical system written as a
/// Lagrangian: equilibria and their bifurcations, periodic orbits, stability boundaries, linear
/// models, transfer functions, root loci and simulations.
#[derive(Parser)]
#[command(name = "slosh", version, long_about = None)]
pub struct Cli {
    /// No progress bars or notes on standard error (errors are still reported).
    #[arg(long, global = true)]
    pub quiet: bool,
    /// Significant digits of the numbers in tables, plot labels and the report (1 to 17), or
    /// `full` for every digit; below 1e-12 of its column a number shows as 0. CSV and JSON
    /// always keep every digit.
    #[arg(
        long,
        global = true,
        value_name = "N|full",
        default_value = "6",
        allow_hyphen_values = true
    )]
    pub digits: numbers::Digits,
    #[command(subcommand)]
    pub command: Command,
}

/// Set once from `--quiet` by the binary.
pub static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether `--quiet` was given.
pub fn quiet() -> bool {
    QUIET.load(std::sync::atomic::Ordering::Relaxed)
}

#[derive(Subcommand)]
pub enum Command {
    /// List the generated models with their coordinates and parameters.
    #[command(after_help = "Example:\n  slosh models\n  slosh models --format json")]
    Models(commands::models::Args),
    /// Show one model: its description, derived equations (--equations) or generated Rust (--code).
    #[command(after_help = "Example:\n  slosh model slosh_vehicle --equations")]
    Model(commands::model::Args),
    /// Evaluate the vector field f(y, p) and its exact Jacobians at a point.
    #[command(
        after_help = "Example:\n  slosh eval slosh_vehicle --state theta=0.1,phi=-0.2 --set eps=0.3 --format json"
    )]
    Eval(commands::eval::Args),
    /// Follow a branch of equilibria in one parameter, with stability and special points.
    #[command(
        after_help = "Example:\n  slosh continue slosh_vehicle --vary eps --from 0.05 --to 0.6 --switch\n  slosh continue slosh_vehicle --vary beta --from 0 --to 4 --format json --out branch.json"
    )]
    Continue(commands::continuation::Args),
    /// Follow the periodic orbits born at Hopf points (or from a given orbit): period,
    /// amplitudes, Floquet multipliers, stability, folds, period doublings and tori.
    #[command(
        after_help = "Example:\n  slosh cycles slosh_vehicle --vary eps --from 0.5 --to 0.95 --set beta=-0.5 --plot cycles.svg\n  slosh simulate slosh_vehicle --set eps=0.9,beta=-0.5 --init theta=0.1 --t-end 400 --every 0.05 --format csv --out orbit.csv\n  slosh cycles slosh_vehicle --vary eps --from 0.9 --to 0.95 --set beta=-0.5 --from-orbit orbit.csv"
    )]
    Cycles(commands::cycles::Args),
    /// Trace stability boundaries (fold, branch-point or Hopf curves) in two parameters.
    #[command(
        after_help = "Output: one row per point of a curve: its family, kind (LP fold, BP branch point, HB\nHopf), the two parameters, the stability of the equilibrium there (`neutral`: the\ncritical eigenvalue, or pair, is on the imaginary axis and all others are stable;\n`unstable`: others are unstable too, so the curve bounds no stable region there) and\na note (omega = the Hopf frequency; a special point's coefficients).\n\nExample:\n  slosh boundary slosh_vehicle --vary eps,beta --range beta=0.05:4 --family kbar=5,10,15,20\n  slosh boundary slosh_vehicle --vary kbar,lambda --range kbar=0:40 --range lambda=1:40 --family eps=0.1,0.2,0.3,0.4"
    )]
    Boundary(commands::boundary::Args),
    /// Simulate a time response from an initial state (adaptive, high order, with events).
    #[command(
        after_help = "Example:\n  slosh simulate slosh_vehicle --set eps=0.3 --init theta=1e-3 --t-end 100 --every 0.1\n  slosh simulate slosh_vehicle --set eps=0.3 --init theta=1e-3 --t-end 100 --stop-when theta=0.5 --format csv"
    )]
    Simulate(commands::simulate::Args),
    /// Find a steady state by Newton on the full equations, with its static stiffness.
    #[command(after_help = "Example:\n  slosh trim slosh_vehicle --set eps=0.1,Mbar=0.5")]
    Trim(commands::linear::TrimArgs),
    /// The state-space model (A, B) at a steady state.
    #[command(after_help = "Example:\n  slosh linearize slosh_vehicle --inputs Fz,Mbar")]
    Linearize(commands::linear::LinearizeArgs),
    /// A transfer function of the linearized model: coefficients, poles and zeros.
    #[command(
        after_help = "Example:\n  slosh tf slosh_vehicle --input Mbar --output theta --leading 1.21   (D with leading coefficient rho^2, as the paper)"
    )]
    Tf(commands::linear::TfArgs),
    /// Poles and zeros of a transfer function as one parameter varies, with the crossings of
    /// the imaginary axis.
    #[command(
        after_help = "Example:\n  slosh rootlocus slosh_vehicle --vary eps --from 0 --to 0.6 --input Mbar --output theta"
    )]
    Rootlocus(commands::linear::RootLocusArgs),
    /// A stability map over a grid of parameters (in parallel; --shard for cluster arrays).
    #[command(
        after_help = "Example:\n  slosh sweep slosh_vehicle --grid eps=0:0.9:200 --grid beta=0:4:200 --out map.csv\n  slosh sweep slosh_vehicle --grid eps=0:0.9:200 --grid beta=0:4:200 --shard 0/3 --out part0.csv"
    )]
    Sweep(commands::sweep::Args),
    /// Join the CSV slices of a sharded sweep into one.
    #[command(
        after_help = "Example:\n  slosh sweep-merge part0.csv part1.csv part2.csv --out map.csv"
    )]
    SweepMerge(commands::sweep::MergeArgs),
    /// Run the studies of a job file (continue, boundary, simulate, tf, rootlocus, sweep, ...).
    #[command(
        after_help = "Example:\n  slosh run examples/boundary.toml --out results\n\nA study is a [[study]] table: `command`, an optional `name` and `model`, and the command's\noptions as keys (`t_end = 100`, `family = \"eps=0.1,0.3\"`, `set = { kbar = 15 }`,\n`plot = [\"fig.svg\", \"fig.png\"]`). See docs/jobs.md."
    )]
    Run(commands::run::Args),
    /// Recompute every result of the paper: data (CSV), figures (SVG, PNG) and a report
    /// beside the paper's numbers.
    #[command(after_help = "Example:\n  slosh reproduce --out paper")]
    Reproduce(commands::reproduce::Args),
}

/// A failure to report: the message, the exit code (2 for bad input, 1 otherwise), the option
/// at fault (for the locations of job files), and whether the outputs hold what was computed
/// before it (marked partial), to be kept.
#[derive(Debug)]
pub struct Failure {
    pub message: String,
    pub code: u8,
    /// The option or argument at fault, as written on the command line (`--set`, `--vary`,
    /// `MODEL`).
    pub option: Option<String>,
    /// The outputs are written and marked partial: commit them.
    pub partial: bool,
}

impl Failure {
    /// Bad input from the user (names, values, files).
    pub fn input(message: impl std::fmt::Display) -> Failure {
        Failure {
            message: message.to_string(),
            code: 2,
            option: None,
            partial: false,
        }
    }

    /// A computation that could not be carried out.
    pub fn runtime(message: impl std::fmt::Display) -> Failure {
        Failure {
            message: message.to_string(),
            code: 1,
            option: None,
            partial: false,
        }
    }

    /// The same failure, blamed on `option`.
    pub fn at(mut self, option: &str) -> Failure {
        self.option = Some(option.to_string());
        self
    }

    /// The same failure, with the outputs written (marked partial) to be kept.
    pub fn with_partial_outputs(mut self) -> Failure {
        self.partial = true;
        self
    }

    /// The outcome of a run whose outputs are written: success, or, if it stopped short for
    /// `reasons`, a failure that keeps them (they are marked partial).
    pub fn unless_short(reasons: &[String]) -> Result<(), Failure> {
        if reasons.is_empty() {
            Ok(())
        } else {
            Err(Failure::runtime(reasons.join("; ")).with_partial_outputs())
        }
    }

    /// Standard output was closed by its reader (`slosh ... | head`): not an error of ours,
    /// but nothing more can be shown.
    pub fn closed_pipe() -> Failure {
        Failure {
            message: String::new(),
            code: 0,
            option: None,
            partial: false,
        }
    }
}

/// Where a command writes: its staged files, and standard output.
pub struct Io<'a> {
    pub files: &'a mut files::Files,
    pub stdout: &'a mut dyn std::io::Write,
}

/// The failure for an error writing standard output.
pub fn stdout_failure(e: std::io::Error) -> Failure {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        Failure::closed_pipe()
    } else {
        Failure::runtime(format!("cannot write to standard output: {e}"))
    }
}

/// Parses a command line (the first item is the program name) without exiting on errors.
pub fn parse_from(argv: &[String]) -> Result<Cli, clap::Error> {
    Cli::try_parse_from(argv)
}

/// Checks everything about a command that can be known before it runs — names, values,
/// ranges, output paths (staged into `files`, which the caller then drops) — without
/// computing.
pub fn check(command: &Command, files: &mut files::Files) -> Result<(), Failure> {
    match command {
        Command::Models(_) | Command::Model(_) => Ok(()),
        Command::Eval(args) => commands::eval::plan(args).map(drop),
        Command::Continue(args) => commands::continuation::plan(args, files).map(drop),
        Command::Cycles(args) => commands::cycles::plan(args, files).map(drop),
        Command::Boundary(args) => commands::boundary::plan(args, files).map(drop),
        Command::Simulate(args) => commands::simulate::plan(args, files).map(drop),
        Command::Trim(args) => commands::linear::plan_trim(args, files).map(drop),
        Command::Linearize(args) => commands::linear::plan_linearize(args, files).map(drop),
        Command::Tf(args) => commands::linear::plan_tf(args, files).map(drop),
        Command::Rootlocus(args) => commands::linear::plan_rootlocus(args, files).map(drop),
        Command::Sweep(args) => commands::sweep::plan(args, files).map(drop),
        Command::SweepMerge(args) => commands::sweep::plan_merge(args, files).map(drop),
        Command::Run(args) => commands::run::plan(args).map(drop),
        Command::Reproduce(_) => Ok(()),
    }
}

/// Runs one command, writing to `io`. Its staged files are committed by the caller.
pub fn execute(command: &Command, io: &mut Io) -> Result<(), Failure> {
    match command {
        Command::Models(args) => commands::models::run(args, io),
        Command::Model(args) => commands::model::run(args, io),
        Command::Eval(args) => commands::eval::run(args, io),
        Command::Continue(args) => commands::continuation::run(args, io),
        Command::Cycles(args) => commands::cycles::run(args, io),
        Command::Boundary(args) => commands::boundary::run(args, io),
        Command::Simulate(args) => commands::simulate::run(args, io),
        Command::Trim(args) => commands::linear::run_trim(args, io),
        Command::Linearize(args) => commands::linear::run_linearize(args, io),
        Command::Tf(args) => commands::linear::run_tf(args, io),
        Command::Rootlocus(args) => commands::linear::run_rootlocus(args, io),
        Command::Sweep(args) => commands::sweep::run(args, io),
        Command::SweepMerge(args) => commands::sweep::merge(args, io),
        Command::Run(args) => commands::run::run(args, io),
        Command::Reproduce(args) => commands::reproduce::run(args, io),
    }
}

/// Runs one command with its files committed (also when it failed but kept partial
/// outputs), returning what it printed: for tests and fuzzing, as the binary would.
pub fn execute_to_string(command: &Command) -> Result<String, Failure> {
    let mut files = files::Files::new();
    let mut printed = Vec::new();
    let result = execute(
        command,
        &mut Io {
            files: &mut files,
            stdout: &mut printed,
        },
    );
    match &result {
        Ok(()) => files.commit()?,
        Err(f) if f.partial => files.commit()?,
        Err(_) => {}
    }
    result.map(|()| String::from_utf8_lossy(&printed).into_owned())
}
