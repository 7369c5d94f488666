//! Command-line interface (clap).

mod bench;
mod interrupt;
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
    #[command(
        after_help = "Example:\n  oddrod run examples/ring_hopf.toml --out runs/hopf --set material.zeta=1.4"
    )]
    Run(run::RunArgs),
    /// Continue an interrupted run from its last checkpoint (bit for bit).
    #[command(after_help = "Example:\n  oddrod resume runs/hopf")]
    Resume(run::ResumeArgs),
    /// Dispersion relations of the flat filament and the ring (linear theory).
    #[command(
        subcommand,
        after_help = "Examples:\n  oddrod dispersion flat --zeta 2 --beta 0.5\n  oddrod dispersion ring --radius 1 --zeta 1.5 --vertices 128 --json"
    )]
    Dispersion(linear::Dispersion),
    /// Map of the most unstable ring mode over (ζ, β).
    #[command(
        after_help = "Example:\n  oddrod phase --zeta 0:6:61 --beta 0:20:41 --out runs/phase"
    )]
    Phase(linear::PhaseArgs),
    /// Run a scenario over a grid of parameter values, in parallel.
    #[command(
        after_help = "Examples:\n  oddrod sweep examples/ring_hopf.toml --param zeta=1.36:1.6:13 --out runs/hopf-sweep\n  oddrod sweep examples/ring_hopf.toml --param zeta=1.36:1.6:13 --plan\n  oddrod sweep examples/ring_hopf.toml --param zeta=1.36:1.6:13 --out runs/hopf-sweep --shard 0/4 --jobs 1"
    )]
    Sweep(sweep::SweepArgs),
    /// Rebuild the table of a (sharded) sweep from its point directories.
    #[command(after_help = "Example:\n  oddrod merge runs/hopf-sweep")]
    Merge(sweep::MergeArgs),
    /// Measure step costs, the reference problem and parallel sweeps.
    #[command(after_help = "Example:\n  oddrod bench --sizes 128,1024 --no-sweep")]
    Bench(bench::BenchArgs),
    /// Print a shell completion script.
    #[command(
        after_help = "Example (bash):\n  oddrod completions bash > ~/.local/share/bash-completion/completions/oddrod"
    )]
    Completions {
        /// The shell: bash, elvish, fish, powershell or zsh.
        shell: clap_complete::Shell,
    },
}

/// Exit code for input the tool refuses (bad scenario, bad flags).
const BAD_INPUT: u8 = 2;
/// Exit code for a run that started but failed.
const RUN_FAILED: u8 = 1;
/// Exit code for a run stopped by Ctrl-C (128 + SIGINT, as a shell reports it).
const INTERRUPTED: u8 = 130;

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
        Command::Completions { shell } => {
            use clap::CommandFactory;
            clap_complete::generate(shell, &mut Cli::command(), "oddrod", &mut std::io::stdout());
            Ok(())
        }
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
    /// A run stopped by an interrupt.
    pub fn interrupted(message: impl std::fmt::Display) -> Self {
        Self {
            message: message.to_string(),
            code: INTERRUPTED,
        }
    }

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
