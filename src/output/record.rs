//! Recording a run (series rows and frames) and writing its files.

use std::io::Write;
use std::path::Path;

use ndarray::{Array1, Array2};
use serde::Serialize;

use super::warnings::{relative_budget_error, warnings};
use super::{
    LIMIT_CYCLE_FRACTION, LimitCycle, MODES, PERIODIC_MODES, limit_cycle, periodic_modes,
    ring_modes, write_atomic, write_atomic_with,
};
use crate::ddg::{self, Polyline};
use crate::scenario::{Observer, RunStatus, Scenario, Simulation};

/// Time series of scalar diagnostics, one row per output time.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows (same length as `columns`).
    pub rows: Vec<Vec<f64>>,
}

impl Series {
    /// The values of one column.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }

    /// CSV text with a header line.
    pub fn to_csv(&self) -> String {
        let mut s = self.columns.join(",");
        s.push('\n');
        for row in &self.rows {
            s.push_str(&csv_line(row));
            s.push('\n');
        }
        s
    }

    /// Parses CSV text written by [`to_csv`](Self::to_csv).
    pub fn from_csv(text: &str) -> Result<Self, String> {
        let mut lines = text.lines();
        let columns: Vec<String> = lines
            .next()
            .ok_or("empty series")?
            .split(',')
            .map(String::from)
            .collect();
        let rows = lines
            .map(|l| {
                let row: Vec<f64> = l
                    .split(',')
                    .map(|c| c.parse::<f64>().map_err(|e| e.to_string()))
                    .collect::<Result<_, _>>()?;
                if row.len() == columns.len() {
                    Ok(row)
                } else {
                    Err(format!(
                        "a row has {} values for {} columns",
                        row.len(),
                        columns.len()
                    ))
                }
            })
            .collect::<Result<_, String>>()?;
        Ok(Self { columns, rows })
    }
}

/// Shapes, velocities, curvatures and edge tensions at output times.
#[derive(Clone, Debug, Default)]
pub struct Frames {
    /// Output times.
    pub t: Vec<f64>,
    /// Vertex x coordinates per frame.
    pub x: Vec<Vec<f64>>,
    /// Vertex y coordinates per frame.
    pub y: Vec<Vec<f64>>,
    /// Vertex curvatures per frame.
    pub kappa: Vec<Vec<f64>>,
    /// Vertex velocities, x, per frame.
    pub vx: Vec<Vec<f64>>,
    /// Vertex velocities, y, per frame.
    pub vy: Vec<Vec<f64>>,
    /// Edge tensions per frame (see [`Frame::tension`]).
    pub tension: Vec<Vec<f64>>,
    /// A periodic filament's period per frame (empty otherwise).
    pub period: Vec<f64>,
    /// How many filaments each frame holds, one after another (0 read as 1).
    pub filaments: usize,
}

impl Frames {
    /// The per-vertex and per-edge arrays, by their names in `frames.npz`: `x`, `y`,
    /// `kappa`, `vx`, `vy` (F × N) and `tension` (F × edges).
    pub fn arrays(&self) -> [(&'static str, &[Vec<f64>]); 6] {
        [
            ("x", &self.x),
            ("y", &self.y),
            ("kappa", &self.kappa),
            ("vx", &self.vx),
            ("vy", &self.vy),
            ("tension", &self.tension),
        ]
    }

    /// `offsets`: where each filament's vertices start, and the end (`[0, N]` for one).
    pub fn offsets(&self) -> Vec<i64> {
        let filaments = self.filaments.max(1);
        let n = self.x.first().map_or(0, Vec::len) / filaments;
        (0..=filaments).map(|f| (f * n) as i64).collect()
    }

    /// Writes `t` (F), `x`, `y`, `kappa`, `vx`, `vy` (F × N), `tension` (F × edges),
    /// `offsets` (where each filament's vertices start, and the end: `[0, N]` for one)
    /// and for a periodic filament `period` (F) as a numpy `.npz` archive.
    pub fn write_npz(&self, path: &Path) -> std::io::Result<()> {
        let to2 = |rows: &[Vec<f64>]| {
            let width = rows.first().map_or(0, Vec::len);
            Array2::from_shape_vec((rows.len(), width), rows.concat()).expect("rectangular frames")
        };
        write_atomic_with(path, |tmp| {
            let mut npz = ndarray_npy::NpzWriter::new(std::fs::File::create(tmp)?);
            let io = |e: ndarray_npy::WriteNpzError| std::io::Error::other(e.to_string());
            npz.add_array("t", &Array1::from_vec(self.t.clone()))
                .map_err(io)?;
            for (name, rows) in self.arrays() {
                npz.add_array(name, &to2(rows)).map_err(io)?;
            }
            npz.add_array("offsets", &Array1::from_vec(self.offsets()))
                .map_err(io)?;
            if !self.period.is_empty() {
                npz.add_array("period", &Array1::from_vec(self.period.clone()))
                    .map_err(io)?;
            }
            npz.finish().map_err(io)?.flush()
        })
    }
}

/// An [`Observer`] that keeps the series and (optionally) the frames in memory.
#[derive(Clone, Debug, Default)]
pub struct Recorder {
    /// The series.
    pub series: Series,
    /// The frames (empty unless recorded).
    pub frames: Frames,
    /// Whether to record frames.
    pub keep_frames: bool,
}

impl Recorder {
    /// A recorder; `keep_frames` decides whether shapes are stored.
    pub fn new(keep_frames: bool) -> Self {
        Self {
            keep_frames,
            ..Default::default()
        }
    }
}

impl Observer for Recorder {
    fn observe(&mut self, sim: &Simulation) -> std::io::Result<()> {
        if self.series.columns.is_empty() {
            self.series.columns = series_columns(sim.model.rod.polyline());
            self.frames.filaments = sim.model.rod.polyline().filaments();
        }
        self.series.rows.push(series_row(sim));
        if self.keep_frames {
            self.frames.push(&frame_of(sim));
        }
        Ok(())
    }
}

/// One output frame: time, vertex coordinates, velocities and curvatures, edge
/// tensions, and a periodic filament's period.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Time.
    pub t: f64,
    /// Vertex x coordinates.
    pub x: Vec<f64>,
    /// Vertex y coordinates.
    pub y: Vec<f64>,
    /// Vertex curvatures.
    pub kappa: Vec<f64>,
    /// Vertex velocities, x.
    pub vx: Vec<f64>,
    /// Vertex velocities, y.
    pub vy: Vec<f64>,
    /// The tension of each edge over the last step (force, > 0 pulling): its length
    /// constraint's multiplier as a force ([`crate::integrator::Integrator::edge_tensions`];
    /// NaN before a step and on an edge between two held vertices).
    pub tension: Vec<f64>,
    /// A periodic filament's period (length).
    pub period: Option<f64>,
}

/// The sizes of a frame: what a frame's values (see [`Frame::values`]) hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameLayout {
    /// Vertices.
    pub vertices: usize,
    /// Edges.
    pub edges: usize,
    /// Whether a period follows.
    pub periodic: bool,
    /// Filaments, one after another.
    pub filaments: usize,
}

impl FrameLayout {
    /// The layout of a filament's frames.
    pub fn of(polyline: crate::ddg::Polyline) -> Self {
        Self {
            vertices: polyline.vertices,
            edges: polyline.edge_count(),
            periodic: polyline.is_periodic(),
            filaments: polyline.filaments(),
        }
    }

    /// The number of values of a frame.
    pub fn values(&self) -> usize {
        1 + 5 * self.vertices + self.edges + usize::from(self.periodic)
    }
}

impl Frame {
    /// The frame's values in order: `t`, `x`, `y`, `kappa`, `vx`, `vy`, `tension`, and the
    /// period if any (the layout of `frames.partial.bin`).
    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        std::iter::once(self.t)
            .chain(
                [
                    &self.x,
                    &self.y,
                    &self.kappa,
                    &self.vx,
                    &self.vy,
                    &self.tension,
                ]
                .into_iter()
                .flatten()
                .copied(),
            )
            .chain(self.period)
    }

    /// The frame whose [`values`](Self::values) are `values` (of length `layout.values()`).
    pub fn from_values(layout: FrameLayout, values: &[f64]) -> Self {
        let (n, e) = (layout.vertices, layout.edges);
        let run = |start: usize, length: usize| values[start..start + length].to_vec();
        Self {
            t: values[0],
            x: run(1, n),
            y: run(1 + n, n),
            kappa: run(1 + 2 * n, n),
            vx: run(1 + 3 * n, n),
            vy: run(1 + 4 * n, n),
            tension: run(1 + 5 * n, e),
            period: layout.periodic.then(|| values[1 + 5 * n + e]),
        }
    }
}

impl Frames {
    /// Appends a frame.
    pub fn push(&mut self, f: &Frame) {
        self.t.push(f.t);
        self.x.push(f.x.clone());
        self.y.push(f.y.clone());
        self.kappa.push(f.kappa.clone());
        self.vx.push(f.vx.clone());
        self.vy.push(f.vy.clone());
        self.tension.push(f.tension.clone());
        self.period.extend(f.period);
    }
}

/// The frame of a simulation's current state.
pub fn frame_of(sim: &Simulation) -> Frame {
    let rod = &sim.model.rod;
    let polyline = rod.polyline();
    let vertices = polyline.vertices_of(&rod.positions);
    let velocities = polyline.vertices_of(&rod.velocities);
    Frame {
        t: rod.time,
        x: vertices.iter().map(|p| p.x).collect(),
        y: vertices.iter().map(|p| p.y).collect(),
        kappa: rod.curvatures(),
        vx: velocities.iter().map(|v| v.x).collect(),
        vy: velocities.iter().map(|v| v.y).collect(),
        tension: sim.edge_tensions(),
        period: polyline.period_index().map(|w| rod.positions[w].x),
    }
}

/// The series row of a simulation's current state (columns of [`series_columns`]).
pub fn series_row(sim: &Simulation) -> Vec<f64> {
    let model = &sim.model;
    let rod = &model.rod;
    let budget = sim.energy_budget();
    let centroid = rod.centroid();
    let p = rod.momentum();
    let mut row = vec![
        rod.time,
        budget.kinetic,
        budget.potential,
        budget.total(),
        budget.active_power,
        budget.dissipation,
        budget.total() - sim.initial.energy - sim.stats.work.net(),
        rod.max_edge_error(),
        rod.length() / sim.initial.length - 1.0,
        centroid.x,
        centroid.y,
        p.x,
        p.y,
        rod.angular_momentum(),
        f64::from(u8::from(ddg::self_intersects(
            rod.polyline(),
            &rod.positions,
        ))),
    ];
    let polyline = rod.polyline();
    if polyline.filaments() > 1 {
        for f in 0..polyline.filaments() {
            let r = polyline.filament_range(f);
            let c = ddg::centroid(&rod.positions[r.clone()], &rod.rest.voronoi[r]);
            row.push(c.x);
            row.push(c.y);
        }
    } else if polyline.is_closed() {
        row.push(ddg::area(&rod.positions));
        let modes = ring_modes(&rod.positions, &rod.rest.voronoi, rod.rest.length());
        row.push(modes.amp_rms);
        for c in &modes.coefficients {
            row.push(c.re);
            row.push(c.im);
        }
    }
    if let Some(w) = polyline.period_index() {
        row.push(rod.positions[w].x);
        row.push(sim.axial_tension().unwrap_or(f64::NAN));
        for c in periodic_modes(&rod.positions, polyline.vertices) {
            row.push(c.re);
            row.push(c.im);
        }
    }
    row
}

/// A series row as a CSV line (no newline): every value with 17 significant digits, so
/// the text round-trips exactly.
pub fn csv_line(row: &[f64]) -> String {
    let cells: Vec<String> = row.iter().map(|v| format!("{v:.17e}")).collect();
    cells.join(",")
}

/// The names of the series columns (a ring adds its area and mode coefficients, a
/// periodic filament its period and mode coefficients, several filaments each one's
/// centroid).
pub fn series_columns(polyline: Polyline) -> Vec<String> {
    let mut c: Vec<String> = [
        "t",
        "kinetic",
        "potential",
        "energy",
        "active_power",
        "dissipation",
        "budget_error",
        "edge_error",
        "length_change",
        "centroid_x",
        "centroid_y",
        "momentum_x",
        "momentum_y",
        "angular_momentum",
        "self_intersecting",
    ]
    .map(String::from)
    .to_vec();
    if polyline.filaments() > 1 {
        for f in 0..polyline.filaments() {
            c.push(format!("centroid_x_{f}"));
            c.push(format!("centroid_y_{f}"));
        }
    } else if polyline.is_closed() {
        c.push("area".into());
        c.push("amp_rms".into());
        for m in MODES {
            c.push(format!("re_m{m}"));
            c.push(format!("im_m{m}"));
        }
    }
    if polyline.is_periodic() {
        c.push("period".into());
        c.push("tension".into());
        for k in PERIODIC_MODES {
            c.push(format!("re_q{k}"));
            c.push(format!("im_q{k}"));
        }
    }
    c
}

/// `summary.json`: what was run, how it ended, and its conservation diagnostics.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// `"running"`, `"completed"` or `"failed"`.
    pub status: String,
    /// Why the run failed.
    pub error: Option<String>,
    /// The oddrod version that ran.
    pub oddrod_version: String,
    /// The resolved scenario (overrides applied, defaults filled in).
    pub scenario: Scenario,
    /// Steps taken.
    pub steps: u64,
    /// Steps the scenario asks for.
    pub total_steps: u64,
    /// Final simulation time.
    pub time: f64,
    /// Wall-clock seconds spent stepping.
    pub wall_seconds: f64,
    /// Steps per wall-clock second.
    pub steps_per_second: f64,
    /// Largest relative edge-length error after any step.
    pub max_edge_error: f64,
    /// `L(t_end)/L(0) − 1`.
    pub relative_length_change: f64,
    /// Stored energy (kinetic + bending + pressure) at the end.
    pub final_energy: f64,
    /// `|P(t_end) − P(0)|` of the vertices; `null` where momentum is not conserved
    /// (friction, a held vertex, an external field or load), see `conservation`.
    pub momentum_drift: Option<f64>,
    /// `|L(t_end) − L(0)|` about the origin; `null` where it is not conserved.
    pub angular_momentum_drift: Option<f64>,
    /// Why momentum and angular momentum are not conserved, if they are not.
    pub conservation: Option<String>,
    /// The largest `|budget_error|` of the series (energy): `E − E₀ − W`, the stored
    /// energy's change less the energy supplied and taken, at the scheme's order.
    pub max_budget_error: f64,
    /// `max_budget_error` relative to the energy that flowed (the largest `|E|` plus the
    /// work done, of every kind); above 10⁻³ the run is warned about.
    pub relative_budget_error: f64,
    /// What in this run cannot be trusted as it stands (also printed on stderr).
    pub warnings: Vec<String>,
    /// Mean Newton iterations per step.
    pub newton_iterations_per_step: f64,
    /// Factorisations of the Newton matrix.
    pub factorizations: u64,
    /// Steps that had to be split into smaller sub-steps to converge.
    pub split_steps: u64,
    /// Steady amplitude and frequency over the last quarter of a ring run.
    pub limit_cycle: Option<LimitCycle>,
    /// Centre-of-mass displacement and velocity.
    pub locomotion: Option<Locomotion>,
    /// With several filaments, each one's (of its own centroid), in order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub filament_locomotion: Vec<Locomotion>,
    /// The files this run writes into its directory: what replacing it removes.
    pub files: Vec<String>,
}

/// How far and how fast the centre of mass moved.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Locomotion {
    /// Displacement of the centre of mass from the first to the last output.
    pub displacement: [f64; 2],
    /// Mean velocity of the centre of mass over the last quarter of the run.
    pub mean_velocity: [f64; 2],
}

impl Locomotion {
    /// From the `t`, `centroid_x`, `centroid_y` columns of a series.
    pub fn of(series: &Series) -> Option<Self> {
        Self::of_columns(series, "centroid_x", "centroid_y")
    }

    /// Each filament's, from the `centroid_x_k`, `centroid_y_k` columns of a series of
    /// several (none for one).
    pub fn of_filaments(series: &Series) -> Vec<Self> {
        (0..)
            .map_while(|k| {
                Self::of_columns(
                    series,
                    &format!("centroid_x_{k}"),
                    &format!("centroid_y_{k}"),
                )
            })
            .collect()
    }

    /// From the `t` column and the centroid's columns `x` and `y` of a series.
    fn of_columns(series: &Series, x: &str, y: &str) -> Option<Self> {
        let (t, x, y) = (series.column("t")?, series.column(x)?, series.column(y)?);
        let last = t.len().checked_sub(1).filter(|&l| l > 0)?;
        let from = t
            .iter()
            .position(|&s| s >= t[last] - 0.25 * (t[last] - t[0]))
            .filter(|&k| k < last)?;
        let span = t[last] - t[from];
        Some(Self {
            displacement: [x[last] - x[0], y[last] - y[0]],
            mean_velocity: [(x[last] - x[from]) / span, (y[last] - y[from]) / span],
        })
    }
}

impl Summary {
    /// The summary of a simulation in its current state.
    pub fn of(sim: &Simulation, status: Option<&RunStatus>) -> Self {
        let rod = &sim.model.rod;
        let (status, error) = match status {
            None | Some(RunStatus::Stopped(_)) => ("running".to_string(), None),
            Some(RunStatus::Completed) => ("completed".to_string(), None),
            Some(RunStatus::Failed(e)) => ("failed".to_string(), Some(e.clone())),
        };
        let steps = sim.steps_taken;
        let conserved = sim.model.momentum_loss();
        Self {
            status,
            error,
            oddrod_version: env!("CARGO_PKG_VERSION").to_string(),
            scenario: sim.scenario.clone(),
            steps,
            total_steps: sim.total_steps(),
            time: rod.time,
            wall_seconds: sim.stats.wall_seconds,
            steps_per_second: if sim.stats.wall_seconds > 0.0 {
                steps as f64 / sim.stats.wall_seconds
            } else {
                0.0
            },
            max_edge_error: sim.stats.max_edge_error,
            relative_length_change: rod.length() / sim.initial.length - 1.0,
            final_energy: sim.model.energy_budget().total(),
            momentum_drift: sim
                .model
                .conserves_momentum()
                .then(|| (rod.momentum() - sim.initial.momentum()).norm()),
            angular_momentum_drift: conserved
                .is_none()
                .then(|| (rod.angular_momentum() - sim.initial.angular_momentum).abs()),
            conservation: conserved,
            max_budget_error: 0.0,
            relative_budget_error: 0.0,
            warnings: Vec::new(),
            newton_iterations_per_step: if steps > 0 {
                sim.stats.newton_iterations as f64 / steps as f64
            } else {
                0.0
            },
            factorizations: sim.stats.factorizations,
            split_steps: sim.stats.split_steps,
            limit_cycle: None,
            locomotion: None,
            filament_locomotion: Vec::new(),
            files: super::run_files::run_outputs(&sim.scenario.output),
        }
    }

    /// Adds the analyses of a run's series: the limit cycle of a ring (last quarter of
    /// the run, with the phases followed at every step), the locomotion of the centre of
    /// mass (and of each filament's), the energy budget's residual, and the warnings.
    pub fn with_analyses(mut self, sim: &Simulation, series: &Series) -> Self {
        self.limit_cycle = limit_cycle(series, LIMIT_CYCLE_FRACTION, sim.phases.as_ref());
        self.locomotion = Locomotion::of(series);
        self.filament_locomotion = Locomotion::of_filaments(series);
        (self.max_budget_error, self.relative_budget_error) = relative_budget_error(sim, series);
        self.warnings = warnings(sim, series, self.limit_cycle.as_ref());
        self
    }

    /// Writes `summary.json` atomically.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let mut text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        text.push('\n');
        write_atomic(path, text.as_bytes())
    }
}
