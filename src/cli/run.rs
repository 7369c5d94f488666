//! `oddrod run SCENARIO.toml --out DIR [--set key=value]…` and `oddrod resume DIR`.

use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use oddrod::output::run_dir::{self, RunLock};
use oddrod::output::run_files::{self, names, run_outputs};
use oddrod::output::{Checkpoint, RunFiles, Summary};
use oddrod::scenario::{RunStatus, Scenario, Simulation};
use oddrod::sweep::SWEEP_FILE;

use super::Failure;

/// Filaments from this many vertices take long enough to set up (about 0.9 µs per
/// vertex) that the run says it is setting up.
const SLOW_SETUP_VERTICES: usize = 500_000;

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Output directory (created; must be empty unless --force).
    #[arg(long)]
    out: PathBuf,
    /// Override a scenario value, e.g. `--set material.zeta=2.0` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    overrides: Vec<String>,
    /// Replace the outputs of an earlier run in DIR.
    #[arg(long)]
    force: bool,
    /// No progress bar and no closing line.
    #[arg(long)]
    quiet: bool,
}

#[derive(clap::Args, Debug)]
pub struct ResumeArgs {
    /// The directory of an interrupted run.
    dir: PathBuf,
    /// No progress bar and no closing line.
    #[arg(long)]
    quiet: bool,
}

pub fn run(args: RunArgs) -> Result<(), Failure> {
    let scenario = Scenario::load(&args.scenario, &args.overrides).map_err(Failure::bad_input)?;
    if !args.quiet && scenario.filament.vertices >= SLOW_SETUP_VERTICES {
        eprintln!(
            "setting up {} vertices (about a second per million)…",
            scenario.filament.vertices
        );
    }
    let sim = Simulation::new(scenario).map_err(Failure::bad_input)?;
    let _lock = claim_directory(&args.out, &run_outputs(&sim.scenario.output), args.force)?;
    let files = RunFiles::create(&args.out, &sim).map_err(|e| io_failure(&args.out, e))?;
    execute(sim, files, &args.out, args.quiet)
}

pub fn resume(args: ResumeArgs) -> Result<(), Failure> {
    let dir = &args.dir;
    if !dir.is_dir() {
        return Err(Failure::bad_input(format!(
            "{}: no such directory",
            dir.display()
        )));
    }
    if !dir.join(names::SUMMARY).exists() && !dir.join(names::CHECKPOINT).exists() {
        return Err(Failure::bad_input(format!(
            "{}: not a run directory (no {} or {})",
            dir.display(),
            names::SUMMARY,
            names::CHECKPOINT
        )));
    }
    let _lock = RunLock::acquire(dir).map_err(Failure::bad_input)?;
    let summary = run_files::read_summary(dir);
    let status = summary.as_ref().and_then(|s| s["status"].as_str());
    match status {
        Some("completed") => {
            if !args.quiet {
                eprintln!("{} has already completed; nothing to resume", dir.display());
            }
            return Ok(());
        }
        Some("failed") if !run_files::resumable(dir) => {
            let error = summary.as_ref().and_then(|s| s["error"].as_str());
            return Err(Failure::bad_input(format!(
                "{}: the run failed ({}); it cannot be resumed, only run again (oddrod run \
                 … --out {} --force)",
                dir.display(),
                error.unwrap_or("no reason recorded"),
                dir.display()
            )));
        }
        _ => {}
    }
    let checkpoint = Checkpoint::read(dir).map_err(Failure::bad_input)?;
    let sim = Simulation::restore(checkpoint.simulation).map_err(Failure::bad_input)?;
    let files = RunFiles::reopen(dir, &sim, checkpoint.outputs)
        .map_err(|e| Failure::bad_input(format!("{}: cannot resume: {e}", dir.display())))?;
    if !args.quiet {
        eprintln!(
            "resuming {} at step {} (t = {:.6})",
            dir.display(),
            sim.steps_taken,
            sim.model.rod.time
        );
    }
    execute(sim, files, dir, args.quiet)
}

/// Runs to the end and writes the final outputs.
fn execute(
    mut sim: Simulation,
    mut files: RunFiles,
    dir: &Path,
    quiet: bool,
) -> Result<(), Failure> {
    let total = sim.total_steps();
    let bar = progress_bar(total, sim.steps_taken, quiet);
    super::interrupt::install();
    let status = sim.run_until(&mut files, |step| {
        if step % 256 == 0 || step == total {
            bar.set_position(step);
        }
        if super::interrupt::interrupted() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    bar.finish_and_clear();
    let summary: Summary = files
        .finish(&sim, &status)
        .map_err(|e| io_failure(dir, e))?;
    for warning in &summary.warnings {
        eprintln!("warning: {warning}");
    }
    match status {
        RunStatus::Completed => {
            if !quiet {
                eprintln!(
                    "completed {} steps in {:.2} s ({:.0} steps/s); max edge error {:.1e}; outputs in {}",
                    summary.steps,
                    summary.wall_seconds,
                    summary.steps_per_second,
                    summary.max_edge_error,
                    dir.display()
                );
            }
            Ok(())
        }
        RunStatus::Failed(e) => Err(Failure::run_failed(format!(
            "{e} (outputs up to the failure are in {})",
            dir.display()
        ))),
        RunStatus::Stopped(steps) => Err(Failure::interrupted(format!(
            "interrupted after step {steps} (t = {:.6}); oddrod resume {} continues from \
             its last checkpoint",
            sim.model.rod.time,
            dir.display()
        ))),
    }
}

fn io_failure(dir: &Path, e: std::io::Error) -> Failure {
    Failure::run_failed(format!("writing outputs in {}: {e}", dir.display()))
}

/// Creates the output directory and locks it for this run, which writes `files`: a
/// directory that holds anything is refused unless `force`, and then only the files of
/// the earlier run there are removed (see [`run_dir::replace_run`]).
fn claim_directory(dir: &Path, files: &[String], force: bool) -> Result<RunLock, Failure> {
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::bad_input(format!("cannot create {}: {e}", dir.display())))?;
    if dir.join(SWEEP_FILE).exists() {
        return Err(Failure::bad_input(format!(
            "{} is a sweep directory; a run needs its own",
            dir.display()
        )));
    }
    let lock = RunLock::acquire(dir).map_err(Failure::bad_input)?;
    if !force && run_dir::is_occupied(dir).map_err(Failure::bad_input)? {
        return Err(Failure::bad_input(format!(
            "output directory {} is not empty (use --force to replace an earlier run)",
            dir.display()
        )));
    }
    run_dir::replace_run(dir, files).map_err(Failure::bad_input)?;
    Ok(lock)
}

fn progress_bar(total: u64, done: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} steps  {per_sec}  eta {eta}")
            .expect("valid template"),
    );
    bar.set_position(done);
    bar
}
