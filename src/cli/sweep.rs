//! `oddrod sweep SCENARIO.toml --param key=LO:HI:N… --out DIR [--shard i/n]` and
//! `oddrod merge DIR`.

use std::io::IsTerminal;
use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};
use oddrod::scenario::Scenario;
use oddrod::sweep::{PointOutcome, Shard, Sweep, SweptParameter};

use super::Failure;

#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// Base scenario file (TOML).
    scenario: PathBuf,
    /// A swept parameter, `key=LO:HI:N` (repeatable; the grid is their product). `key` is
    /// a dotted scenario key, `parameter.NAME` for a parameter a force declares, or one
    /// of zeta, bending, viscosity, density, kappa0, friction (beta), radius, length,
    /// vertices, dt.
    #[arg(long = "param", value_name = "KEY=LO:HI:N", required = true)]
    parameters: Vec<SweptParameter>,
    /// Override a base scenario value for every point (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    overrides: Vec<String>,
    /// Sweep directory (one run directory per point, plus sweep.csv).
    #[arg(long, required_unless_present = "plan")]
    out: Option<PathBuf>,
    /// Run only the points with index mod n = i (0 ≤ i < n), e.g. for a SLURM array:
    /// `--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`.
    #[arg(long, value_name = "I/N")]
    shard: Option<Shard>,
    /// Points run at once (default: the machine's cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Print the number of points and each point's index and parameter values (e.g. to
    /// size a job array), and run nothing.
    #[arg(long)]
    plan: bool,
}

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Sweep directory.
    dir: PathBuf,
    /// Exit 0 even when some points are pending or failed.
    #[arg(long)]
    allow_incomplete: bool,
}

pub fn sweep(args: SweepArgs) -> Result<(), Failure> {
    let text = std::fs::read_to_string(&args.scenario).map_err(|e| {
        Failure::bad_input(format!("{}: cannot read: {e}", args.scenario.display()))
    })?;
    let directory = args.scenario.parent().unwrap_or(std::path::Path::new(""));
    let sweep = Sweep {
        scenario: Scenario::with_files_beside(&text, directory),
        overrides: args.overrides,
        parameters: args.parameters,
    };
    if args.plan {
        return plan(&sweep);
    }
    let out = args.out.expect("--out is required without --plan");
    sweep.prepare(&out).map_err(Failure::bad_input)?;
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let count = sweep
        .points()
        .iter()
        .filter(|p| args.shard.is_none_or(|s| p.index % s.count == s.index))
        .count();
    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(count as u64);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} points  eta {eta}  {msg}")
                .expect("template"),
        );
        bar
    };
    super::interrupt::install();
    let outcomes = sweep
        .run_until(
            &out,
            args.shard,
            jobs,
            |point, outcome| {
                if let PointOutcome::Failed(e) = outcome {
                    bar.println(format!("point {} failed: {e}", point.index));
                }
                bar.inc(1);
            },
            super::interrupt::interrupted,
        )
        .map_err(Failure::run_failed)?;
    bar.finish_and_clear();
    sweep
        .write_table(&out)
        .map_err(|e| Failure::run_failed(format!("writing sweep.csv: {e}")))?;
    let count = |kind: fn(&PointOutcome) -> bool| outcomes.iter().filter(|(_, o)| kind(o)).count();
    let ran = count(|o| *o == PointOutcome::Completed);
    let skipped = count(|o| *o == PointOutcome::Skipped);
    let failed = count(|o| matches!(o, PointOutcome::Failed(_)));
    let busy = count(|o| matches!(o, PointOutcome::Busy(_)));
    let stopped = count(|o| matches!(o, PointOutcome::Stopped(_)));
    if super::interrupt::interrupted() {
        return Err(Failure::interrupted(format!(
            "interrupted: {stopped} running point(s) stopped, resumable; running the same \
             sweep again continues it"
        )));
    }
    if !args.quiet {
        let elsewhere = if busy > 0 {
            format!(", {busy} being run by another process (oddrod merge once it ends)")
        } else {
            String::new()
        };
        eprintln!(
            "{} points: {ran} ran, {skipped} already complete{elsewhere}, {failed} failed; table in {}",
            outcomes.len(),
            out.join("sweep.csv").display()
        );
    }
    if failed > 0 {
        return Err(Failure::run_failed(format!(
            "{failed} of {} points failed (see their summary.json)",
            outcomes.len()
        )));
    }
    Ok(())
}

/// `--plan`: the point count, then a line per point, `index key=value …`.
fn plan(sweep: &Sweep) -> Result<(), Failure> {
    sweep.check_size().map_err(Failure::bad_input)?;
    println!("{} points", sweep.point_count());
    for point in sweep.points() {
        let values: Vec<String> = sweep
            .parameters
            .iter()
            .zip(&point.values)
            .map(|(p, v)| format!("{}={v}", p.key))
            .collect();
        println!("{} {}", point.index, values.join(" "));
    }
    Ok(())
}

pub fn merge(args: MergeArgs) -> Result<(), Failure> {
    let sweep = Sweep::read(&args.dir).map_err(Failure::bad_input)?;
    sweep
        .write_table(&args.dir)
        .map_err(|e| Failure::run_failed(format!("writing sweep.csv: {e}")))?;
    let tally = sweep.tally(&args.dir);
    eprintln!(
        "{} completed, {} failed, {} pending; wrote {}",
        tally.completed,
        tally.failed,
        tally.pending,
        args.dir.join("sweep.csv").display()
    );
    if tally.completed < sweep.point_count() && !args.allow_incomplete {
        return Err(Failure::run_failed(format!(
            "{} of {} points are not complete (--allow-incomplete to accept)",
            tally.failed + tally.pending,
            sweep.point_count()
        )));
    }
    Ok(())
}
