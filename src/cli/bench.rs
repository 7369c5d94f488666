//! `oddrod bench`: step cost against vertex count, time to solution of the reference
//! problem, and the speed-up of parallel sweeps, printed as tables.

use std::path::PathBuf;
use std::time::Instant;

use oddrod::bench::{
    BOX_DT, BOX_RING_VERTICES, NEAR_LINEAR_DT, NEAR_LINEAR_VERTICES, STEP_COST_DT,
    held_period_step_cost_scenario, near_linear_text, periodic_step_cost_scenario,
    rings_in_a_box_text, step_cost_scenario, step_cost_text,
};
use oddrod::output::run_files::read_summary;
use oddrod::output::{LIMIT_CYCLE_FRACTION, Recorder, limit_cycle};
use oddrod::scenario::{DEFAULT_MAX_VERTICES, RunStatus, Scenario, Simulation};
use oddrod::sweep::{Sweep, SweptParameter};

use super::Failure;

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Vertex counts for the step-cost table.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "64,128,256,512,1024,2048,4096,8192,16384"
    )]
    sizes: Vec<usize>,
    /// Skip the reference problem.
    #[arg(long)]
    no_reference: bool,
    /// Skip the parallel-sweep measurement.
    #[arg(long)]
    no_sweep: bool,
    /// Vertex counts for the set-up table (0 to skip it).
    #[arg(long, value_delimiter = ',', default_value = "10000,100000,1000000")]
    setup_sizes: Vec<usize>,
    /// The reference scenario.
    #[arg(long, default_value = "examples/bench_reference.toml")]
    reference: PathBuf,
    /// Times each workload this many times and reports the fastest run (on a shared
    /// machine other load only ever slows a run down).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Ring counts for the many-rings table (rings of 64 vertices piling up in a walled
    /// box), e.g. 4,16,64 (none by default).
    #[arg(long, value_delimiter = ',')]
    rings: Vec<usize>,
}

/// The fastest and slowest wall times (s) of repeated runs of one workload.
#[derive(Clone, Copy, Debug)]
struct Spread {
    fastest: f64,
    slowest: f64,
}

impl Spread {
    /// No run yet.
    const NONE: Self = Self {
        fastest: f64::INFINITY,
        slowest: 0.0,
    };

    /// Adds a run's wall time; whether it is the fastest so far.
    fn add(&mut self, wall: f64) -> bool {
        self.slowest = self.slowest.max(wall);
        let faster = wall < self.fastest;
        self.fastest = self.fastest.min(wall);
        faster
    }

    /// How much slower the slowest run was than the fastest, as text (`+12%`): the
    /// stepping is deterministic, so the spread is the machine's.
    fn text(&self) -> String {
        format!("+{:.0}%", 100.0 * (self.slowest / self.fastest - 1.0))
    }
}

/// The fastest of `repeat` runs of `measure`, which returns its result and its wall time
/// in seconds (the results of repeated runs are identical: the stepping is
/// deterministic), and the spread of their times.
fn fastest<T>(
    repeat: usize,
    mut measure: impl FnMut() -> Result<(T, f64), Failure>,
) -> Result<(T, Spread), Failure> {
    let (mut best, mut spread) = (None, Spread::NONE);
    for _ in 0..repeat {
        let (run, wall) = measure()?;
        if spread.add(wall) {
            best = Some(run);
        }
    }
    Ok((best.expect("at least one run"), spread))
}

/// The seconds a run directory's run spent stepping (its summary's `wall_seconds`).
fn stepping_seconds(dir: &std::path::Path) -> Result<f64, Failure> {
    read_summary(dir)
        .and_then(|v| v["wall_seconds"].as_f64())
        .ok_or_else(|| {
            Failure::run_failed(format!("{}: no summary with wall_seconds", dir.display()))
        })
}

/// The fastest step-cost run of a size: its stepping wall times (s) and its counts.
#[derive(Clone, Copy, Debug)]
struct StepCost {
    wall: Spread,
    steps: f64,
    iterations: f64,
    factorizations: f64,
}

impl StepCost {
    /// Wall time per step (s).
    fn per_step(&self) -> f64 {
        self.wall.fastest / self.steps
    }

    /// A table row after N: steps, µs/step, ns/step/N, Newton iterations and
    /// factorisations per step, spread.
    fn row(&self, n: usize) -> String {
        let per_step = self.per_step();
        format!(
            "{:>7} {:>11.1} {:>13.1} {:>10.2} {:>14.3} {:>8}",
            self.steps,
            per_step * 1e6,
            per_step * 1e9 / n as f64,
            self.iterations / self.steps,
            self.factorizations / self.steps,
            self.wall.text()
        )
    }
}

/// Prints the step-cost table of `workload` under `title`, with each size's cost over the
/// ring's (`ring`, per size).
fn against_ring(
    title: &str,
    sizes: &[usize],
    repeat: usize,
    ring: &[f64],
    workload: impl Fn(usize, usize) -> Result<Scenario, oddrod::scenario::ScenarioError>,
) -> Result<(), Failure> {
    println!();
    println!("{title}");
    println!(
        "{:>7} {:>7} {:>11} {:>13} {:>10} {:>14} {:>8} {:>8}",
        "N", "steps", "µs/step", "ns/step/N", "Newton/it", "factor./step", "spread", "/ring"
    );
    let runs = step_costs(sizes, repeat, workload)?;
    for ((run, &n), ring) in runs.iter().zip(sizes).zip(ring) {
        println!("{n:>7} {} {:>8.2}", run.row(n), run.per_step() / ring);
    }
    Ok(())
}

/// The fastest run of each size of a step-cost workload (`workload(N, steps)`), in
/// rounds over all sizes: the sizes are compared with one another, so a busy spell of a
/// shared machine should slow them alike, not only the sizes measured while it lasts.
/// Steps of the many-rings workload: the bottom rows land from about the 50th.
const BOX_STEPS: usize = 150;

fn step_costs(
    sizes: &[usize],
    repeat: usize,
    workload: impl Fn(usize, usize) -> Result<Scenario, oddrod::scenario::ScenarioError>,
) -> Result<Vec<StepCost>, Failure> {
    let none = StepCost {
        wall: Spread::NONE,
        steps: 0.0,
        iterations: 0.0,
        factorizations: 0.0,
    };
    let mut fastest_runs = vec![none; sizes.len()];
    for _ in 0..repeat {
        for (best, &n) in fastest_runs.iter_mut().zip(sizes) {
            let steps = (200_000 / n).clamp(200, 2000);
            let (sim, wall) = run(workload(n, steps).map_err(Failure::bad_input)?)?;
            if best.wall.add(wall) {
                best.steps = sim.steps_taken as f64;
                best.iterations = sim.stats.newton_iterations as f64;
                best.factorizations = sim.stats.factorizations as f64;
            }
        }
    }
    Ok(fastest_runs)
}

/// Runs `scenario` to its end: the simulation and the wall time of its stepping.
fn run(scenario: Scenario) -> Result<(Simulation, f64), Failure> {
    let mut sim = Simulation::new(scenario).map_err(Failure::bad_input)?;
    let mut recorder = Recorder::new(false);
    match sim.run(&mut recorder, |_| {}) {
        RunStatus::Completed => {
            let wall = sim.stats.wall_seconds;
            Ok((sim, wall))
        }
        RunStatus::Failed(e) => Err(Failure::run_failed(e)),
        RunStatus::Stopped(steps) => {
            Err(Failure::run_failed(format!("stopped after {steps} steps")))
        }
    }
}

pub fn bench(args: BenchArgs) -> Result<(), Failure> {
    // Refuse bad arguments before measuring anything.
    if let Some(n) = args.sizes.iter().find(|&&n| n < 8) {
        return Err(Failure::bad_input(format!(
            "--sizes: {n} vertices is too few to measure"
        )));
    }
    if args.repeat == 0 {
        return Err(Failure::bad_input("--repeat: must be at least 1"));
    }
    let repeat = args.repeat;
    let reference = if args.no_reference {
        None
    } else {
        let text = std::fs::read_to_string(&args.reference)
            .map_err(|e| Failure::bad_input(format!("{}: {e}", args.reference.display())))?;
        let base = Scenario::parse(&text, &[]).map_err(Failure::bad_input)?;
        Some((text, base))
    };
    println!(
        "oddrod {} bench — one core per run, release build, fastest of {repeat} runs \
         (spread: how much slower the slowest was)",
        env!("CARGO_PKG_VERSION")
    );
    println!();
    println!(
        "Step cost: ring r = 1, ζ = 2, β = 0, dt = {STEP_COST_DT}, large m = 2 wave (amplitude 0.3)"
    );
    println!(
        "{:>7} {:>7} {:>11} {:>13} {:>10} {:>14} {:>8}",
        "N", "steps", "µs/step", "ns/step/N", "Newton/it", "factor./step", "spread"
    );
    let costs = step_costs(&args.sizes, repeat, step_cost_scenario)?;
    for (run, &n) in costs.iter().zip(&args.sizes) {
        println!("{n:>7} {}", run.row(n));
    }
    let costs: Vec<(usize, f64)> = args
        .sizes
        .iter()
        .zip(&costs)
        .map(|(&n, run)| (n, run.per_step()))
        .collect();
    let cost = |n: usize| costs.iter().find(|c| c.0 == n).map(|c| c.1);
    if let (Some(a), Some(b)) = (cost(1024), cost(16384)) {
        println!("cost(16384)/cost(1024) = {:.1} (linear scaling: 16)", b / a);
    }
    let ring: Vec<f64> = costs.iter().map(|c| c.1).collect();
    let title = format!(
        "Step cost: periodic filament of the same length (2π), ζ = 2, β = Λ₀ = 0, dt = {STEP_COST_DT}, \
         large k = 2 wave (amplitude 0.3)"
    );
    against_ring(
        &title,
        &args.sizes,
        repeat,
        &ring,
        periodic_step_cost_scenario,
    )?;
    let title = "Step cost: the same periodic filament with its period held at its start's";
    against_ring(
        title,
        &args.sizes,
        repeat,
        &ring,
        held_period_step_cost_scenario,
    )?;
    let steps = 20_000;
    let (sim, wall) = fastest(repeat, || {
        run(Scenario::parse(&near_linear_text(steps), &[]).map_err(Failure::bad_input)?)
    })?;
    println!(
        "Near the linear regime ({NEAR_LINEAR_VERTICES} vertices, ζ = 1.5, dt = {NEAR_LINEAR_DT}, small m = 2 seed): \
         {:.0} steps/s over {steps} steps ({:.2} Newton iterations per step, {} factorisation(s) in all; spread {})",
        sim.steps_taken as f64 / wall.fastest,
        sim.stats.newton_iterations as f64 / sim.steps_taken as f64,
        sim.stats.factorizations,
        wall.text()
    );

    if let Some((text, base)) = reference {
        println!();
        let dt = base.time.dt;
        println!(
            "Reference problem ({}): ring r = 1, ζ = 2, β = 0, m = 2 seed, to t = {}",
            args.reference.display(),
            base.time.duration
        );
        // The saturated amplitude and steps taken, and the wall time.
        let measure = |overrides: &[String]| -> Result<((f64, u64), f64), Failure> {
            let scenario = Scenario::parse(&text, overrides).map_err(Failure::bad_input)?;
            let clock = Instant::now();
            let mut sim = Simulation::new(scenario).map_err(Failure::bad_input)?;
            let mut recorder = Recorder::new(false);
            if let RunStatus::Failed(e) = sim.run(&mut recorder, |_| {}) {
                return Err(Failure::run_failed(e));
            }
            let amplitude = limit_cycle(&recorder.series, LIMIT_CYCLE_FRACTION, None)
                .map_or(f64::NAN, |c| c.amplitude);
            Ok(((amplitude, sim.steps_taken), clock.elapsed().as_secs_f64()))
        };
        let fine = dt / 8.0;
        let ((converged, _), _) = measure(&[format!("time.dt={fine}")])?;
        println!("converged saturated amplitude (dt = {fine}): {converged:.6}");
        println!(
            "{:>7} {:>8} {:>7} {:>12} {:>12} {:>8}",
            "N", "dt", "steps", "wall s", "amp. error", "spread"
        );
        for n in [base.filament.vertices, 1024] {
            let ((amp, steps), wall) =
                fastest(repeat, || measure(&[format!("filament.vertices={n}")]))?;
            let error = if n == base.filament.vertices {
                format!("{:.2}%", 100.0 * (amp / converged - 1.0).abs())
            } else {
                "—".into()
            };
            println!(
                "{n:>7} {dt:>8} {steps:>7} {:>12.2} {error:>12} {:>8}",
                wall.fastest,
                wall.text()
            );
        }
    }

    let setup_sizes: Vec<usize> = args
        .setup_sizes
        .iter()
        .copied()
        .filter(|&n| n > 0)
        .collect();
    if !setup_sizes.is_empty() {
        println!();
        println!(
            "Set-up (scenario to a simulation ready to step): the step-cost ring with its wave"
        );
        println!("{:>8} {:>10} {:>12} {:>8}", "N", "s", "ns/vertex", "spread");
        for n in setup_sizes {
            let (_, wall) = fastest(repeat, || {
                let raised = [format!(
                    "solver.max_vertices={}",
                    n.max(DEFAULT_MAX_VERTICES)
                )];
                let scenario =
                    Scenario::parse(&step_cost_text(n, 1), &raised).map_err(Failure::bad_input)?;
                let clock = Instant::now();
                let sim = Simulation::new(scenario).map_err(Failure::bad_input)?;
                Ok((sim.steps_taken, clock.elapsed().as_secs_f64()))
            })?;
            println!(
                "{n:>8} {:>10.3} {:>12.0} {:>8}",
                wall.fastest,
                wall.fastest * 1e9 / n as f64,
                wall.text()
            );
        }
    }

    if !args.rings.is_empty() {
        println!();
        println!(
            "Many rings: rings of {BOX_RING_VERTICES} vertices piling up in a walled box under gravity, \
             contact on, dt = {BOX_DT}, {BOX_STEPS} steps"
        );
        println!(
            "{:>7} {:>7} {:>7} {:>11} {:>13} {:>10} {:>14} {:>8}",
            "rings", "N", "steps", "µs/step", "ns/step/N", "Newton/it", "factor./step", "spread"
        );
        let sizes: Vec<usize> = args.rings.iter().map(|r| r * BOX_RING_VERTICES).collect();
        let costs = step_costs(&sizes, repeat, |n, _| {
            Scenario::parse(&rings_in_a_box_text(n / BOX_RING_VERTICES, BOX_STEPS), &[])
        })?;
        for ((run, &n), rings) in costs.iter().zip(&sizes).zip(&args.rings) {
            println!("{rings:>7} {n:>7} {}", run.row(n));
        }
    }

    if !args.no_sweep {
        println!();
        let sweep = Sweep {
            scenario: step_cost_text(64, 1000),
            overrides: Vec::new(),
            parameters: vec![
                "zeta=1.5:3:16"
                    .parse::<SweptParameter>()
                    .map_err(Failure::bad_input)?,
            ],
        };
        // A sweep's wall time, and the time its points spent stepping (their summaries'
        // wall_seconds).
        let time_sweep = |jobs: usize| -> Result<(f64, f64), Failure> {
            let dir = std::env::temp_dir()
                .join(format!("oddrod-bench-sweep-{}-{jobs}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            sweep.prepare(&dir).map_err(Failure::run_failed)?;
            let clock = Instant::now();
            sweep
                .run(&dir, None, jobs, |_, _| {})
                .map_err(Failure::run_failed)?;
            let wall = clock.elapsed().as_secs_f64();
            let stepping = sweep
                .points()
                .iter()
                .map(|p| stepping_seconds(&Sweep::point_dir(&dir, p)))
                .sum::<Result<f64, Failure>>()?;
            let _ = std::fs::remove_dir_all(&dir);
            Ok((wall, stepping))
        };
        // One- and two-thread sweeps alternate, so that a busy spell of a shared machine
        // slows both alike; the fastest of each is kept.
        let (mut times, mut stepping) = ([Spread::NONE; 2], [0.0; 2]);
        for _ in 0..repeat {
            for ((time, busy), jobs) in times.iter_mut().zip(&mut stepping).zip([1, 2]) {
                let (wall, seconds) = time_sweep(jobs)?;
                if time.add(wall) {
                    *busy = seconds;
                }
            }
        }
        let [one, two] = times;
        println!(
            "Sweep of 16 points (N = 64, 1000 steps each): 1 thread {:.2} s, 2 threads {:.2} s, \
             speed-up {:.2}× (spreads {} and {})",
            one.fastest,
            two.fastest,
            one.fastest / two.fastest,
            one.text(),
            two.text()
        );
        // What the speed-up lost: the machine (points slower side by side than alone) or
        // the sweep (threads not stepping: set-up, output, the tail).
        println!(
            "  side by side its points stepped {:+.0}% longer than one at a time; stepping filled \
             {:.0}% of one thread's time and {:.0}% of two threads'",
            100.0 * (stepping[1] / stepping[0] - 1.0),
            100.0 * stepping[0] / one.fastest,
            100.0 * stepping[1] / (2.0 * two.fastest)
        );
    }
    Ok(())
}
