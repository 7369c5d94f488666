//! `oddrod run SCENARIO.toml --out DIR [--set key=value]…` and `oddrod resume DIR`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use oddrod::output::run_files::names;
use oddrod::output::{Checkpoint, RunFiles, Summary};
use oddrod::scenario::{RunStatus, Scenario, Simulation};

use super::Failure;

/// Files a run writes into its output directory (removed by `--force`).
const OUTPUT_FILES: &[&str] = &[
    names::SUMMARY,
    names::CHECKPOINT,
    names::SERIES,
    names::FRAMES,
    names::SERIES_PARTIAL,
    names::FRAMES_PARTIAL,
    "snapshots.png",
    "kymograph.png",
    "modes.png",
    "energy.png",
    "shape.gif",
];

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
    let sim = Simulation::new(scenario).map_err(Failure::bad_input)?;
    prepare_directory(&args.out, args.force)?;
    let files = RunFiles::create(&args.out, &sim).map_err(|e| io_failure(&args.out, e))?;
    execute(sim, files, &args.out, args.quiet)
}

pub fn resume(args: ResumeArgs) -> Result<(), Failure> {
    let dir = &args.dir;
    let summary = std::fs::read_to_string(dir.join(names::SUMMARY))
        .map_err(|e| Failure::bad_input(format!("{}: not a run directory ({e})", dir.display())))?;
    let status = serde_json::from_str::<serde_json::Value>(&summary)
        .ok()
        .and_then(|v| v["status"].as_str().map(String::from))
        .unwrap_or_default();
    if status == "completed" {
        if !args.quiet {
            eprintln!("{} has already completed; nothing to resume", dir.display());
        }
        return Ok(());
    }
    let checkpoint = Checkpoint::read(dir).map_err(Failure::bad_input)?;
    let sim = Simulation::restore(checkpoint.simulation).map_err(Failure::bad_input)?;
    let files = RunFiles::reopen(dir, &sim, checkpoint.outputs).map_err(|e| io_failure(dir, e))?;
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
    let status = sim.run(&mut files, |step| {
        if step % 256 == 0 || step == total {
            bar.set_position(step);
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
    }
}

fn io_failure(dir: &Path, e: std::io::Error) -> Failure {
    Failure::run_failed(format!("writing outputs in {}: {e}", dir.display()))
}

/// Creates the output directory; refuses one that holds anything unless `force`, in
/// which case earlier run outputs are removed first.
fn prepare_directory(dir: &Path, force: bool) -> Result<(), Failure> {
    if dir.exists() {
        let occupied = std::fs::read_dir(dir)
            .map_err(|e| Failure::bad_input(format!("{}: {e}", dir.display())))?
            .next()
            .is_some();
        if occupied && !force {
            return Err(Failure::bad_input(format!(
                "output directory {} is not empty (use --force to replace an earlier run)",
                dir.display()
            )));
        }
        for name in OUTPUT_FILES {
            let _ = std::fs::remove_file(dir.join(name));
        }
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::bad_input(format!("cannot create {}: {e}", dir.display())))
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
