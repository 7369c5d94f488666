//! Command-line interface (clap).

mod bench;
mod linear;
mod run;
mod sweep;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Simulate and analyse planar nonreciprocal active filaments.
#[derive(Parser, Debug)]
#[command(name = "oddrod", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a scenario file and write its outputs into a directory.
    Run(run::RunArgs),
    /// Continue an interrupted run from its last checkpoint (bit for bit).
    Resume(run::ResumeArgs),
    /// Dispersion relations of the flat filament and the ring (linear theory).
    #[command(subcommand)]
    Dispersion(linear::Dispersion),
    /// Map of the most unstable ring mode over (ζ, β).
    Phase(linear::PhaseArgs),
    /// Run a scenario over a grid of parameter values, in parallel.
    Sweep(sweep::SweepArgs),
    /// Rebuild the table of a (sharded) sweep from its point directories.
    Merge(sweep::MergeArgs),
    /// Measure step costs, the reference problem and parallel sweeps.
    Bench(bench::BenchArgs),
}

/// Exit code for input the tool refuses (bad scenario, bad flags).
const BAD_INPUT: u8 = 2;
/// Exit code for a run that started but failed.
const RUN_FAILED: u8 = 1;

/// Parses the command line and runs the command.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => e.exit(), // --help, --version
        Err(e) => {
            // One line: clap's first paragraph, which names the problem and the
            // arguments (a missing one on the lines after the first).
            let text = e.render().to_string();
            let paragraph: Vec<&str> = text
                .lines()
                .skip_while(|l| l.trim().is_empty())
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let line = paragraph.join(" ");
            let line = line.strip_prefix("error: ").unwrap_or(&line);
            let line = if line.is_empty() {
                "invalid arguments"
            } else {
                line
            };
            eprintln!("error: {line} (see --help)");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let result = match cli.command {
        Command::Run(args) => run::run(args),
        Command::Resume(args) => run::resume(args),
        Command::Dispersion(command) => linear::dispersion(command),
        Command::Phase(args) => linear::phase(args),
        Command::Sweep(args) => sweep::sweep(args),
        Command::Merge(args) => sweep::merge(args),
        Command::Bench(args) => bench::bench(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("error: {}", failure.message);
            ExitCode::from(failure.code)
        }
    }
}

/// A command's failure: a one-line message and the exit code.
#[derive(Debug)]
pub struct Failure {
    message: String,
    code: u8,
}

impl Failure {
    /// Input the tool refuses.
    pub fn bad_input(message: impl std::fmt::Display) -> Self {
        Self {
            message: message.to_string(),
            code: BAD_INPUT,
        }
    }

    /// A run that started and failed.
    pub fn run_failed(message: impl std::fmt::Display) -> Self {
        Self {
            message: message.to_string(),
            code: RUN_FAILED,
        }
    }
}
