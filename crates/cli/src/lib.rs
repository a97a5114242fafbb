//! The `slosh` command line as a library: the parser, the commands and their output, so
//! that job files, `reproduce` and the fuzz targets run the same code as the binary.

pub mod assignments;
pub mod commands;
pub mod output;
pub mod plot;

use clap::{Parser, Subcommand};

/// Stability workbench for vehicles carrying sloshing liquid: models generated from Lagrangians.
#[derive(Parser)]
#[command(name = "slosh", version, about, long_about = None)]
pub struct Cli {
    /// No progress bars or notes on standard error (errors are still reported).
    #[arg(long, global = true)]
    pub quiet: bool,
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
    /// Trace stability boundaries (fold or branch-point curves) in two parameters.
    #[command(
        after_help = "Example:\n  slosh boundary slosh_vehicle --vary eps,beta --range beta=0.05:4 --family kbar=5,10,15,20\n  slosh boundary slosh_vehicle --vary kbar,lambda --range kbar=0:40 --range lambda=1:40 --family eps=0.1,0.2,0.3,0.4"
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
        after_help = "Example:\n  slosh run examples/fig3.toml --out results\n\nA study is a [[study]] table: `command`, an optional `name` and `model`, and the command's\noptions as keys (`t_end = 100`, `family = \"eps=0.1,0.3\"`, `set = { kbar = 15 }`,\n`plot = [\"fig.svg\", \"fig.png\"]`). See docs/jobs.md."
    )]
    Run(commands::run::Args),
    /// Recompute every result of the paper: data (CSV), figures (SVG, PNG) and a report
    /// beside the paper's numbers.
    #[command(after_help = "Example:\n  slosh reproduce --out paper")]
    Reproduce(commands::reproduce::Args),
}

/// A failure to report: the message, the exit code (2 for bad input, 1 otherwise), and what
/// was computed before it (printed to standard output, so that partial results are not lost).
pub struct Failure {
    pub message: String,
    pub code: u8,
    pub partial: String,
}

impl Failure {
    /// Bad input from the user (names, values, files).
    pub fn input(message: impl std::fmt::Display) -> Failure {
        Failure {
            message: message.to_string(),
            code: 2,
            partial: String::new(),
        }
    }

    /// A computation that could not be carried out.
    pub fn runtime(message: impl std::fmt::Display) -> Failure {
        Failure {
            message: message.to_string(),
            code: 1,
            partial: String::new(),
        }
    }
}

/// Parses a command line (the first item is the program name) without exiting on errors.
pub fn parse_from(argv: &[String]) -> Result<Cli, clap::Error> {
    Cli::try_parse_from(argv)
}

/// Runs one command: the text for standard output, or what went wrong.
pub fn execute(command: Command) -> Result<String, Failure> {
    match command {
        Command::Models(args) => commands::models::run(&args),
        Command::Model(args) => commands::model::run(&args),
        Command::Eval(args) => commands::eval::run(&args),
        Command::Continue(args) => commands::continuation::run(&args),
        Command::Boundary(args) => commands::boundary::run(&args),
        Command::Simulate(args) => commands::simulate::run(&args),
        Command::Trim(args) => commands::linear::run_trim(&args),
        Command::Linearize(args) => commands::linear::run_linearize(&args),
        Command::Tf(args) => commands::linear::run_tf(&args),
        Command::Rootlocus(args) => commands::linear::run_rootlocus(&args),
        Command::Sweep(args) => commands::sweep::run(&args),
        Command::SweepMerge(args) => commands::sweep::merge(&args),
        Command::Run(args) => commands::run::run(&args),
        Command::Reproduce(args) => commands::reproduce::run(&args),
    }
}
