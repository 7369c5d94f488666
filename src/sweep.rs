//! Parameter sweeps: the Cartesian product of parameter grids over a base scenario, one
//! run directory per point, run in parallel (rayon), resumable, splittable into shards
//! for cluster job arrays, and merged into one table.
//!
//! A sweep directory holds `sweep.json` (the definition), `point-00000/ …` (one run
//! directory each) and `sweep.csv` (one row per point: the parameter values, the run's
//! status and its results — no timings, so that the table of a sharded sweep equals that
//! of an unsharded one).
//!
//! A swept key is a scenario key, or `parameter.NAME` for a parameter a force of the
//! model declares ([`crate::forces::Force::parameters`]): it is set on the model built for
//! each point, so a force written in code, run through [`Sweep::run_models`], is swept as
//! the built-in ones are.

use std::fmt::Write as _;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde::{Deserialize, Serialize};

use crate::linear::Grid;
use crate::model::Model;
use crate::output::run_dir::{self, LockError, RunLock};
use crate::output::run_files::{self, read_summary, run_outputs};
use crate::output::{Checkpoint, RunFiles, Summary};
use crate::scenario::{RunStatus, Scenario, ScenarioError, Simulation};

/// Builds the model of a sweep point's scenario (see [`Sweep::run_models`]).
pub type MakeModel<'a> = dyn Fn(&Scenario) -> Result<Model, ScenarioError> + Sync + 'a;

/// Short names for the most swept parameters; any other parameter is given by its
/// dotted scenario key (e.g. `environment.pressure.chi`).
pub const ALIASES: &[(&str, &str)] = &[
    ("zeta", "material.zeta"),
    ("bending", "material.bending"),
    ("viscosity", "material.viscosity"),
    ("density", "material.density"),
    ("kappa0", "material.kappa0"),
    ("friction", "environment.friction"),
    ("tension", "environment.tension"),
    ("beta", "environment.friction"),
    ("radius", "filament.radius"),
    ("length", "filament.length"),
    ("period", "filament.period"),
    ("vertices", "filament.vertices"),
    ("dt", "time.dt"),
];

/// The definition file of a sweep directory.
pub const SWEEP_FILE: &str = "sweep.json";

/// The prefix of a swept key that names a force's declared parameter rather than a
/// scenario key.
pub const PARAMETER_PREFIX: &str = "parameter.";

/// The most points a sweep may have (each is a run directory; every point's scenario is
/// validated before any runs).
pub const MAX_POINTS: usize = 1_000_000;

/// One swept parameter: a scenario key and its values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweptParameter {
    /// Dotted scenario key.
    pub key: String,
    /// The values.
    pub values: Vec<f64>,
}

impl std::str::FromStr for SweptParameter {
    type Err = String;

    /// Parses `key=LO:HI:N` (`key` a dotted scenario key or an alias such as `zeta`).
    fn from_str(s: &str) -> Result<Self, String> {
        let (key, range) = s
            .split_once('=')
            .ok_or_else(|| format!("expected key=LO:HI:N, got `{s}`"))?;
        let key = key.trim();
        let key = match ALIASES.iter().find(|(a, _)| *a == key) {
            Some((_, full)) => full.to_string(),
            None if key.contains('.') => key.to_string(),
            None => {
                let names: Vec<&str> = ALIASES.iter().map(|a| a.0).collect();
                return Err(format!(
                    "unknown parameter `{key}`: use a dotted scenario key, \
                     parameter.NAME (a force's parameter) or one of {}",
                    names.join(", ")
                ));
            }
        };
        let grid: Grid = range.parse()?;
        if grid.n > MAX_POINTS {
            return Err(format!(
                "`{s}`: {} values, more than a sweep's {MAX_POINTS} points",
                grid.n
            ));
        }
        Ok(Self {
            key,
            values: grid.values(),
        })
    }
}

/// A sweep: base scenario text and overrides, and the swept parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// The base scenario file's text.
    pub scenario: String,
    /// `--set` overrides applied to every point.
    pub overrides: Vec<String>,
    /// The swept parameters (the last varies fastest).
    pub parameters: Vec<SweptParameter>,
}

/// A point of a sweep: its index and parameter values.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Index in the sweep (row order of the table).
    pub index: usize,
    /// One value per swept parameter.
    pub values: Vec<f64>,
}

/// A shard `i/n` of a sweep: the points with `index mod n == i`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0 ≤ i < n`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;

    /// Parses `i/n` with `0 ≤ i < n`.
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("expected i/n with 0 ≤ i < n, got `{s}`");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

/// The state of a sweep directory's points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tally {
    /// Points whose run completed.
    pub completed: usize,
    /// Points whose run failed.
    pub failed: usize,
    /// Points not started, interrupted, or running.
    pub pending: usize,
}

/// What happened to one point in a call to [`Sweep::run`].
#[derive(Clone, Debug, PartialEq)]
pub enum PointOutcome {
    /// Already complete; skipped.
    Skipped,
    /// Ran (or resumed) to completion.
    Completed,
    /// The run failed; the message says why.
    Failed(String),
    /// Another process is running it (the message names the process).
    Busy(String),
    /// Stopped after this many steps (see [`Sweep::run_until`]), resumable.
    Stopped(u64),
}

impl Sweep {
    /// All points, the last parameter varying fastest.
    pub fn points(&self) -> Vec<Point> {
        let mut points = vec![Vec::new()];
        for p in &self.parameters {
            points = points
                .into_iter()
                .flat_map(|prefix| {
                    p.values
                        .iter()
                        .map(move |&v| [prefix.clone(), vec![v]].concat())
                })
                .collect();
        }
        points
            .into_iter()
            .enumerate()
            .map(|(index, values)| Point { index, values })
            .collect()
    }

    /// The scenario of a point (base, overrides, then the point's values of scenario
    /// keys).
    pub fn scenario(&self, point: &Point) -> Result<Scenario, ScenarioError> {
        let mut overrides = self.overrides.clone();
        for (p, v) in self.parameters.iter().zip(&point.values) {
            if p.key.starts_with(PARAMETER_PREFIX) {
                continue;
            }
            // Whole numbers (vertex counts) must stay integers in TOML.
            let value = if v.fract() == 0.0 && v.abs() < 1e15 {
                format!("{}", *v as i64)
            } else {
                format!("{v:?}")
            };
            overrides.push(format!("{}={value}", p.key));
        }
        let described =
            |e: ScenarioError| ScenarioError(format!("sweep point {}: {}", point.index, e.0));
        Scenario::parse(&self.scenario, &overrides).map_err(described)
    }

    /// The model of a point: `make`'s model of its scenario, with the point's values of
    /// the forces' parameters set (each refused unless a force owns it and the value is
    /// in its declared range).
    pub fn model(&self, point: &Point, make: &MakeModel<'_>) -> Result<Model, ScenarioError> {
        let described = |e: String| ScenarioError(format!("sweep point {}: {e}", point.index));
        let mut model = make(&self.scenario(point)?).map_err(|e| described(e.0))?;
        for (p, &value) in self.parameters.iter().zip(&point.values) {
            let Some(name) = p.key.strip_prefix(PARAMETER_PREFIX) else {
                continue;
            };
            crate::forces::parameters::declared(&model.forces, name)
                .and_then(|d| d.check(&p.key, value))
                .map_err(described)?;
            model.set_parameter(name, value);
        }
        Ok(model)
    }

    /// The directory of a point.
    pub fn point_dir(dir: &Path, point: &Point) -> PathBuf {
        dir.join(format!("point-{:05}", point.index))
    }

    /// Prepares a sweep directory: writes `sweep.json`, or checks that the one there
    /// describes the same sweep. Every point's scenario is validated first. Any number
    /// of processes (the shards of a job array) may prepare a fresh directory at once:
    /// `sweep.json` is created exclusively, whole, and the others compare with it. A
    /// directory that holds anything else but no `sweep.json` is refused.
    pub fn prepare(&self, dir: &Path) -> Result<(), String> {
        self.prepare_models(dir, &crate::scenario::build)
    }

    /// [`prepare`](Self::prepare) for a sweep whose points' models `make` builds (see
    /// [`run_models`](Self::run_models)): the forces' parameters are checked on them.
    pub fn prepare_models(&self, dir: &Path, make: &MakeModel<'_>) -> Result<(), String> {
        if self.parameters.is_empty() {
            return Err("a sweep needs at least one --param".into());
        }
        for (k, p) in self.parameters.iter().enumerate() {
            if self.parameters[..k].iter().any(|q| q.key == p.key) {
                return Err(format!("{} is swept twice (--param)", p.key));
            }
        }
        self.check_size()?;
        let points = self.points();
        for p in &points {
            self.scenario(p).map_err(|e| e.0)?;
        }
        // Whether the protocol's and the swept parameters are the model's is known once
        // it is built.
        let owned = |p: &SweptParameter| p.key.starts_with(PARAMETER_PREFIX);
        if self.parameters.iter().any(owned) {
            for p in &points {
                self.model(p, make).map_err(|e| e.0)?;
            }
        }
        if let Some(first) = points.first() {
            let scenario = self.scenario(first).map_err(|e| e.0)?;
            if !scenario.protocol.is_empty() {
                Simulation::with_model(scenario, self.model(first, make).map_err(|e| e.0)?)
                    .map_err(|e| format!("sweep point {}: {}", first.index, e.0))?;
            }
        }
        let path = dir.join(SWEEP_FILE);
        if !path.exists() {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
            // Another shard's sweep.json may appear meanwhile: then it is compared. The
            // directory is looked at before sweep.json: a shard writes sweep.json before
            // anything else, so whatever is seen here was preceded by it. (The other way
            // round, a shard's sweep.json and first points could both appear between the
            // two looks, and the directory would be refused as someone else's.)
            if crate::output::run_dir::is_occupied(dir)? && !path.exists() {
                return Err(format!(
                    "{} is not empty and holds no {SWEEP_FILE}: choose a new or empty \
                     directory for the sweep",
                    dir.display()
                ));
            }
            let text = serde_json::to_string_pretty(self).expect("serialisable");
            let created = crate::output::create_atomic(&path, text.as_bytes())
                .map_err(|e| format!("{}: {e}", path.display()))?;
            if created {
                return Ok(());
            }
        }
        if &Self::read(dir)? != self {
            return Err(format!(
                "{} holds a different sweep; use another --out",
                dir.display()
            ));
        }
        Ok(())
    }

    /// Refuses a sweep of more than [`MAX_POINTS`] points (before listing any).
    pub fn check_size(&self) -> Result<(), String> {
        let count = self.point_count();
        if count > MAX_POINTS {
            return Err(format!(
                "the sweep has {count} points, more than {MAX_POINTS}: split it into \
                 several sweeps"
            ));
        }
        Ok(())
    }

    /// The number of points, without listing them.
    pub fn point_count(&self) -> usize {
        self.parameters
            .iter()
            .fold(1usize, |n, p| n.saturating_mul(p.values.len()))
    }

    /// Reads the definition of a sweep directory.
    pub fn read(dir: &Path) -> Result<Self, String> {
        let path = dir.join(SWEEP_FILE);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("{}: not a sweep directory ({e})", dir.display()))?;
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Runs the points of `shard` (all if `None`) in parallel on `jobs` threads: points
    /// already completed are skipped, interrupted ones resumed from their checkpoint.
    /// `done(point, outcome)` is called as each point finishes; the outcomes are returned
    /// in point order.
    ///
    /// Points start in order of decreasing [`estimated_work`](Self::estimated_work),
    /// each thread taking the next when it is free (the longest-processing-time rule):
    /// a sweep over rod lengths or time steps then ends on its cheapest points, not with
    /// one thread left running the longest while the others idle. Points of equal
    /// estimates start in index order.
    pub fn run(
        &self,
        dir: &Path,
        shard: Option<Shard>,
        jobs: usize,
        done: impl Fn(&Point, &PointOutcome) + Sync,
    ) -> Result<Vec<(Point, PointOutcome)>, String> {
        self.run_until(dir, shard, jobs, done, || false)
    }

    /// [`run`](Self::run), stopping once `stop()` says so (an interrupt): the points
    /// running then stop after their current step, left resumable
    /// ([`PointOutcome::Stopped`]), and no further point starts (those are not in the
    /// outcomes).
    pub fn run_until(
        &self,
        dir: &Path,
        shard: Option<Shard>,
        jobs: usize,
        done: impl Fn(&Point, &PointOutcome) + Sync,
        stop: impl Fn() -> bool + Sync,
    ) -> Result<Vec<(Point, PointOutcome)>, String> {
        self.run_models(dir, shard, jobs, &crate::scenario::build, done, stop)
    }

    /// [`run_until`](Self::run_until) with each point's model built by `make` from its
    /// scenario (a model extended in code, say with a force of one's own), the swept
    /// forces' parameters then set on it (see [`model`](Self::model)). A point resumed
    /// from its checkpoint has its model made again the same way.
    pub fn run_models(
        &self,
        dir: &Path,
        shard: Option<Shard>,
        jobs: usize,
        make: &MakeModel<'_>,
        done: impl Fn(&Point, &PointOutcome) + Sync,
        stop: impl Fn() -> bool + Sync,
    ) -> Result<Vec<(Point, PointOutcome)>, String> {
        let mut points: Vec<(f64, Point)> = self
            .points()
            .into_iter()
            .filter(|p| shard.is_none_or(|s| p.index % s.count == s.index))
            .map(|p| (self.estimated_work(&p), p))
            .collect();
        points.sort_by(|(a, _), (b, _)| b.total_cmp(a));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs.max(1))
            .build()
            .map_err(|e| e.to_string())?;
        let next = AtomicUsize::new(0);
        let outcomes = Mutex::new(Vec::with_capacity(points.len()));
        pool.broadcast(|_| {
            while let Some((_, p)) = points.get(next.fetch_add(1, Ordering::Relaxed)) {
                if stop() {
                    break;
                }
                let outcome = self.run_point(dir, p, make, &stop);
                done(p, &outcome);
                let mut outcomes = outcomes.lock().unwrap_or_else(|e| e.into_inner());
                outcomes.push((p.clone(), outcome));
            }
        });
        let mut outcomes = outcomes.into_inner().unwrap_or_else(|e| e.into_inner());
        outcomes.sort_by_key(|(p, _)| p.index);
        Ok(outcomes)
    }

    /// The work of a point estimated before it runs: vertices × steps (a step costs
    /// O(N); see the README's performance section), 0 for a point whose scenario does
    /// not parse (it fails at once).
    pub fn estimated_work(&self, point: &Point) -> f64 {
        self.scenario(point)
            .map_or(0.0, |s| s.filament.vertices as f64 * s.steps() as f64)
    }

    /// Runs one point in its directory, locked while it runs: skipped if complete,
    /// resumed from its checkpoint if interrupted, else (never run, or failed) started
    /// afresh, replacing only the files of an earlier attempt there (see [`run_dir::replace_run`]).
    fn run_point(
        &self,
        dir: &Path,
        point: &Point,
        make: &MakeModel<'_>,
        stop: &dyn Fn() -> bool,
    ) -> PointOutcome {
        let pdir = Self::point_dir(dir, point);
        let outcome = || -> Result<PointOutcome, String> {
            std::fs::create_dir_all(&pdir)
                .map_err(|e| format!("cannot create {}: {e}", pdir.display()))?;
            let _lock = match RunLock::acquire(&pdir) {
                Ok(lock) => lock,
                Err(LockError::Held(holder)) => return Ok(PointOutcome::Busy(holder)),
                Err(e) => return Err(e.to_string()),
            };
            let (sim, files) = match point_status(&pdir).as_deref() {
                Some("completed") => return Ok(PointOutcome::Skipped),
                _ if run_files::resumable(&pdir) => {
                    let c = Checkpoint::read(&pdir)?;
                    let model = self.model(point, make).map_err(|e| e.0)?;
                    let sim =
                        Simulation::restore_with_model(c.simulation, model).map_err(|e| e.0)?;
                    let files =
                        RunFiles::reopen(&pdir, &sim, c.outputs).map_err(|e| e.to_string())?;
                    (sim, files)
                }
                _ => {
                    let model = self.model(point, make).map_err(|e| e.0)?;
                    let scenario = self.scenario(point).map_err(|e| e.0)?;
                    let sim = Simulation::with_model(scenario, model).map_err(|e| e.0)?;
                    run_dir::replace_run(&pdir, &run_outputs(&sim.scenario.output))?;
                    let files = RunFiles::create(&pdir, &sim).map_err(|e| e.to_string())?;
                    (sim, files)
                }
            };
            Ok(finish(sim, files, stop))
        };
        outcome().unwrap_or_else(PointOutcome::Failed)
    }

    /// How many points of a sweep directory have completed, failed, or are pending (not
    /// started, interrupted or running).
    pub fn tally(&self, dir: &Path) -> Tally {
        let mut tally = Tally::default();
        for p in self.points() {
            match point_status(&Self::point_dir(dir, &p)).as_deref() {
                Some("completed") => tally.completed += 1,
                Some("failed") => tally.failed += 1,
                _ => tally.pending += 1,
            }
        }
        tally
    }

    /// `sweep.csv` text from the point directories present: the parameter values, the
    /// status, and each run's results (points not run yet are `pending`).
    pub fn table(&self, dir: &Path) -> String {
        let names: Vec<&str> = self.parameters.iter().map(|p| p.key.as_str()).collect();
        let mut csv = format!(
            "point,{},status,steps,time,max_edge_error,relative_length_change,final_energy,amplitude,amplitude_spread,mode,angular_frequency\n",
            names.join(",")
        );
        for p in self.points() {
            let values: Vec<String> = p.values.iter().map(|v| format!("{v}")).collect();
            let summary = read_summary(&Self::point_dir(dir, &p));
            let _ = write!(csv, "{},{},", p.index, values.join(","));
            match summary {
                None => csv.push_str("pending,,,,,,,,,\n"),
                Some(s) => {
                    let num = |k: &str| s[k].as_f64().map_or(String::new(), |v| format!("{v:e}"));
                    let lc = &s["limit_cycle"];
                    let cycle =
                        |k: &str| lc[k].as_f64().map_or(String::new(), |v| format!("{v:e}"));
                    let mode = lc["mode"].as_u64().map_or(String::new(), |m| m.to_string());
                    let _ = writeln!(
                        csv,
                        "{},{},{},{},{},{},{},{},{},{}",
                        s["status"].as_str().unwrap_or("unknown"),
                        s["steps"].as_u64().unwrap_or(0),
                        num("time"),
                        num("max_edge_error"),
                        num("relative_length_change"),
                        num("final_energy"),
                        cycle("amplitude"),
                        cycle("amplitude_spread"),
                        mode,
                        cycle("angular_frequency"),
                    );
                }
            }
        }
        csv
    }

    /// Writes `sweep.csv` atomically.
    pub fn write_table(&self, dir: &Path) -> std::io::Result<()> {
        crate::output::write_atomic(&dir.join("sweep.csv"), self.table(dir).as_bytes())
    }
}

/// The `status` of a run directory's summary, if it has one.
fn point_status(dir: &Path) -> Option<String> {
    read_summary(dir)?["status"].as_str().map(String::from)
}

fn finish(mut sim: Simulation, mut files: RunFiles, stop: &dyn Fn() -> bool) -> PointOutcome {
    let status = sim.run_until(&mut files, |_| {
        if stop() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    let summary: Result<Summary, _> = files.finish(&sim, &status);
    match (status, summary) {
        (_, Err(e)) => PointOutcome::Failed(format!("writing outputs: {e}")),
        (RunStatus::Completed, Ok(_)) => PointOutcome::Completed,
        (RunStatus::Failed(e), Ok(_)) => PointOutcome::Failed(e),
        (RunStatus::Stopped(steps), Ok(_)) => PointOutcome::Stopped(steps),
    }
}
