//! `oddrod run SCENARIO.toml --out DIR [--set key=value]…`

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use oddrod::output::{Recorder, Summary, plots};
use oddrod::scenario::{RunStatus, Scenario, Simulation};

use super::Failure;

/// Files a run writes into its output directory.
const OUTPUT_FILES: &[&str] = &[
    "summary.json",
    "series.csv",
    "frames.npz",
    "snapshots.png",
    "kymograph.png",
    "modes.png",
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
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

pub fn run(args: RunArgs) -> Result<(), Failure> {
    let scenario = Scenario::load(&args.scenario, &args.overrides).map_err(Failure::bad_input)?;
    let mut sim = Simulation::new(scenario).map_err(Failure::bad_input)?;
    prepare_directory(&args.out, args.force)?;
    let summary_path = args.out.join("summary.json");
    let io = |what: &str, e: std::io::Error| Failure::run_failed(format!("{what}: {e}"));
    Summary::of(&sim, None)
        .write(&summary_path)
        .map_err(|e| io("writing summary.json", e))?;

    let total = sim.total_steps();
    let bar = progress_bar(total, args.quiet);
    let mut recorder = Recorder::new(sim.scenario.output.frames);
    let status = sim.run(&mut recorder, |step| {
        if step % 256 == 0 || step == total {
            bar.set_position(step);
        }
    });
    bar.finish_and_clear();

    oddrod::output::write_atomic(
        &args.out.join("series.csv"),
        recorder.series.to_csv().as_bytes(),
    )
    .map_err(|e| io("writing series.csv", e))?;
    if sim.scenario.output.frames {
        recorder
            .frames
            .write_npz(&args.out.join("frames.npz"))
            .map_err(|e| io("writing frames.npz", e))?;
    }
    if sim.scenario.output.plots {
        plots::write_run_plots(&args.out, &recorder, sim.model.rod.polyline().is_closed())
            .map_err(|e| io("writing plots", e))?;
    }
    let summary = Summary::of(&sim, Some(&status));
    summary
        .write(&summary_path)
        .map_err(|e| io("writing summary.json", e))?;
    match status {
        RunStatus::Completed => {
            if !args.quiet {
                eprintln!(
                    "completed {} steps in {:.2} s ({:.0} steps/s); max edge error {:.1e}; outputs in {}",
                    summary.steps,
                    summary.wall_seconds,
                    summary.steps_per_second,
                    summary.max_edge_error,
                    args.out.display()
                );
            }
            Ok(())
        }
        RunStatus::Failed(e) => Err(Failure::run_failed(format!(
            "{e} (outputs up to the failure are in {})",
            args.out.display()
        ))),
    }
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

fn progress_bar(total: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} steps  {per_sec}  eta {eta}")
            .expect("valid template"),
    );
    bar
}
