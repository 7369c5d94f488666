//! Scenario files: the TOML schema, its validation, and `--set key=value` overrides.
//!
//! Every table rejects unknown keys (naming them), every number is checked for range
//! and finiteness when the file is loaded, so a run never starts from a bad input.
//! See the README for the full reference.

mod build;
mod filaments;
mod obstacles;
mod points_file;
mod protocol;
mod run;

pub use build::build;
pub use filaments::Filaments;
pub use obstacles::{ObstacleShape, ObstacleSpec};
pub use protocol::Protocol;
pub use run::{Invariants, Observer, RunStats, RunStatus, Simulation, SimulationState};

use crate::constraints::{EndCondition, Motion};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// A whole scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// The filaments' shapes and discretisations: one `[filament]` table, or several
    /// `[[filament]]` tables (read as the first where one is meant).
    pub filament: Filaments,
    /// Material parameters.
    #[serde(default)]
    pub material: Material,
    /// Supports and loads at the ends of a line.
    #[serde(default)]
    pub boundary: BoundarySpec,
    /// Friction, pressure, external field, self-contact.
    #[serde(default)]
    pub environment: Environment,
    /// Time step, duration, output interval.
    pub time: Time,
    /// Newton solver settings.
    #[serde(default)]
    pub solver: Solver,
    /// What to write.
    #[serde(default)]
    pub output: Output,
    /// Parameter changes during the run.
    #[serde(default)]
    pub protocol: Vec<ProtocolStep>,
    /// Rigid obstacles (`[[obstacle]]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacle: Vec<ObstacleSpec>,
}

/// Shape of the filament.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// A closed ring of radius `radius`.
    Ring,
    /// An open filament of length `length` along +x.
    Line,
    /// A periodic filament of length `length` per period along +x, with `vertices`
    /// vertices per period; its period is an unknown that `environment.tension` pulls
    /// on ([`crate::forces::AppliedTension`]).
    Periodic,
    /// The polyline through `points` (or the points of `file`), open or `closed`,
    /// resampled to `vertices` vertices with equal edges ([`crate::shapes::resample`]).
    Points,
}

/// `[filament]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Filament {
    /// `"ring"`, `"line"`, `"periodic"` or `"points"`.
    pub shape: Shape,
    /// Ring radius (length); rings only.
    pub radius: Option<f64>,
    /// Filament length (length): of a line, or of one period of a periodic filament.
    pub length: Option<f64>,
    /// Number of vertices (≥ 3).
    pub vertices: usize,
    /// Initial perturbation modes (rings, lines and periodic filaments).
    #[serde(default)]
    pub perturbation: Vec<Perturbation>,
    /// The polyline of a `"points"` shape, `[[x, y], …]` (length).
    #[serde(
        default,
        deserialize_with = "pair::optional_list",
        skip_serializing_if = "Option::is_none"
    )]
    pub points: Option<Vec<[f64; 2]>>,
    /// A file of the polyline's points instead — a CSV file, one `x, y` per row (a header
    /// row allowed), or an earlier run's `frames.npz` (see `frame`) — relative to the
    /// scenario file's directory (to the working directory for scenario text). Read when
    /// the scenario is loaded: the loaded scenario holds the points themselves, and no
    /// file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// With a run's `frames.npz` as the `file`, which of its frames gives the points
    /// (from the end if negative; default −1, the last).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<i64>,
    /// Whether a `"points"` polyline closes into a ring (default false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closed: Option<bool>,
    /// The inertia of a periodic filament's period (mass), a fictitious degree of
    /// freedom (see [`crate::rod::Rod::period_mass`]); default the mass of one period.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period_mass: Option<f64>,
    /// A periodic filament's period, held (length): strain control, instead of a period
    /// free under `environment.tension`. The perturbation's amplitudes are scaled so
    /// that the filament's `length` fits that period.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period: Option<f64>,
    /// Where the shape is placed (length): a ring's centre, a line's start, the origin
    /// of given points is moved there (default `[0, 0]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 2]>,
    /// The angle the shape is turned by about `position` (radians, counter-clockwise;
    /// default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<f64>,
    /// The filament's initial rigid velocity (length/time; default at rest).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[f64; 2]>,
}

impl Filament {
    /// Whether the filament is a ring (a ring, or closed points).
    pub fn is_closed(&self) -> bool {
        match self.shape {
            Shape::Ring => true,
            Shape::Line | Shape::Periodic => false,
            Shape::Points => self.closed.unwrap_or(false),
        }
    }

    /// Whether the filament is periodic.
    pub fn is_periodic(&self) -> bool {
        self.shape == Shape::Periodic
    }

    /// The given points of a `"points"` shape (empty for the other shapes).
    pub fn given_points(&self) -> Vec<crate::Vec2> {
        self.points
            .iter()
            .flatten()
            .map(|&[x, y]| crate::Vec2::new(x, y))
            .collect()
    }
}

/// Why a periodic filament's perturbations cannot be built.
const PERIODIC_WAVES_TOO_LARGE: &str = "filament.perturbation: the waves are too large for \
     one period of filament.length (the period would be below half of it)";

/// One initial perturbation mode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Perturbation {
    /// Mode number `m ≥ 1`.
    pub mode: u32,
    /// Amplitude (relative radial displacement for a ring, length for a line or a
    /// periodic filament).
    pub amplitude: f64,
    /// Phase (radians), default 0.
    #[serde(default)]
    pub phase: f64,
}

impl From<Perturbation> for crate::shapes::Perturbation {
    fn from(p: Perturbation) -> Self {
        Self {
            mode: p.mode,
            amplitude: p.amplitude,
            phase: p.phase,
        }
    }
}

/// `[material]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// Bending rigidity `A` (default 1).
    pub bending: f64,
    /// Bending viscosity `η` (default 1).
    pub viscosity: f64,
    /// Line density `ρ` (default 1; 0 = overdamped).
    pub density: f64,
    /// Nonreciprocity `ζ` (default 0).
    pub zeta: f64,
    /// Spontaneous curvature `κ₀` (default 0).
    pub kappa0: f64,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            bending: 1.0,
            viscosity: 1.0,
            density: 1.0,
            zeta: 0.0,
            kappa0: 0.0,
        }
    }
}

/// Pairs `[x, y]` read as exactly two numbers (serde reads an array of a fixed length
/// from the front of a longer one and ignores the rest).
pub(crate) mod pair {
    use serde::de::{Deserialize, Deserializer, Error};

    /// Exactly two numbers.
    pub fn exact<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
        two(Vec::<f64>::deserialize(d)?)
    }

    /// Exactly two numbers, or none (an absent key, or JSON's `null`).
    pub fn optional<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
        Option::<Vec<f64>>::deserialize(d)?.map(two).transpose()
    }

    /// A list of pairs, each exactly two numbers, or none.
    pub fn optional_list<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<Vec<[f64; 2]>>, D::Error> {
        Option::<Vec<Vec<f64>>>::deserialize(d)?
            .map(|list| list.into_iter().map(two).collect())
            .transpose()
    }

    fn two<E: Error>(values: Vec<f64>) -> Result<[f64; 2], E> {
        <[f64; 2]>::try_from(values.as_slice())
            .map_err(|_| E::invalid_length(values.len(), &"two numbers [x, y]"))
    }
}

/// `[environment]`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Environment {
    /// Substrate friction: `β` (isotropic), or `{ tangential, normal }` (default 0).
    pub friction: FrictionSpec,
    /// Pressure on a ring, `{ chi = …, target_area = … }`.
    pub pressure: Option<PressureSpec>,
    /// Uniform external force per unit length `[fx, fy]` (e.g. gravity `ρ g`).
    #[serde(deserialize_with = "pair::optional")]
    pub field: Option<[f64; 2]>,
    /// Self-contact, `{ thickness = …, stiffness = … }`.
    pub contact: Option<ContactSpec>,
    /// The axial tension `Λ₀` (force) applied to a periodic filament, negative in
    /// compression (default 0).
    pub tension: Option<f64>,
}

/// `friction = β` or `friction = { tangential = …, normal = … }`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "a number β, or a table { tangential = …, normal = … }"
)]
pub enum FrictionSpec {
    /// The same coefficient along and across the filament.
    Isotropic(f64),
    /// Resistive-force friction.
    Anisotropic(AnisotropicFriction),
}

impl Default for FrictionSpec {
    fn default() -> Self {
        Self::Isotropic(0.0)
    }
}

impl FrictionSpec {
    /// `(β_t, β_n)`.
    pub fn coefficients(&self) -> (f64, f64) {
        match *self {
            Self::Isotropic(b) => (b, b),
            Self::Anisotropic(AnisotropicFriction { tangential, normal }) => (tangential, normal),
        }
    }
}

/// `{ tangential, normal }` friction coefficients.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnisotropicFriction {
    /// Along the filament, `β_t`.
    pub tangential: f64,
    /// Across the filament, `β_n`.
    pub normal: f64,
}

/// `contact = { thickness, stiffness }`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Filament thickness `h`: segments closer than this repel.
    pub thickness: f64,
    /// Barrier stiffness `k` (energy/length²); default `A / h³`.
    pub stiffness: Option<f64>,
    /// Slip velocity `ε` (length/time) of friction with obstacles: below it the Coulomb
    /// force is smoothed to zero (see [`crate::forces::ObstacleFriction`]); default
    /// [`DEFAULT_SLIP_VELOCITY`].
    pub slip_velocity: Option<f64>,
}

/// The default slip velocity of obstacle friction (length/time): a load below the
/// friction limit holds a filament at a creep below this speed.
pub const DEFAULT_SLIP_VELOCITY: f64 = 1e-3;

/// `[boundary]`: the two ends of a line.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BoundarySpec {
    /// The end at `s = 0` (vertex 0).
    pub start: EndSpec,
    /// The end at `s = L` (vertex N − 1).
    pub end: EndSpec,
}

/// One end: `{ condition, force, torque, velocity, until, path, turn }`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EndSpec {
    /// `"free"` (default), `"pinned"`, `"clamped"`, `"roller"` or `"sliding"`.
    pub condition: EndCondition,
    /// Applied force `[fx, fy]`.
    #[serde(deserialize_with = "pair::exact")]
    pub force: [f64; 2],
    /// Applied torque (counter-clockwise positive).
    pub torque: f64,
    /// Prescribed velocity `[vx, vy]` of a pinned or clamped end.
    #[serde(deserialize_with = "pair::exact")]
    pub velocity: [f64; 2],
    /// Time at which the prescribed motion stops (default: never).
    pub until: Option<f64>,
    /// A pinned or clamped end's path instead: `[[t, dx, dy], …]`, its displacements
    /// from where it started reached at increasing times after 0, followed piecewise
    /// linearly from no displacement at t = 0 and held after the last.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path: Option<Vec<[f64; 3]>>,
    /// A clamped end's turn: `[[t, angle], …]`, the angles (radians, counter-clockwise)
    /// by which the clamp has turned from its initial direction at increasing times after
    /// 0, followed piecewise linearly from 0 at t = 0 and held after the last.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turn: Option<Vec<[f64; 2]>>,
}

/// `pressure = { chi, target_area }`
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureSpec {
    /// Inverse compressibility `χ`.
    pub chi: f64,
    /// Target area `A₀`.
    pub target_area: f64,
}

/// `[time]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Time {
    /// Time step.
    pub dt: f64,
    /// Total simulated time.
    pub duration: f64,
    /// Time between recorded frames and series rows (rounded to a whole number of steps).
    pub output_interval: f64,
}

/// The tightest `solver.tolerance` accepted: a relative edge-length error below a few ulps
/// cannot be reached (or measured) in double precision.
const MIN_TOLERANCE: f64 = 1e-15;

/// The loosest `solver.tolerance` accepted.
const MAX_TOLERANCE: f64 = 1e-6;

/// The most halvings of a step a scenario may allow (`solver.max_splits`).
const MAX_SPLITS: u32 = 20;

/// `[solver]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Solver {
    /// Relative tolerance on edge lengths and Newton corrections (default 1e−12).
    pub tolerance: f64,
    /// Newton iterations per step before it is halved (default 30).
    pub max_iterations: usize,
    /// Halvings of a step that does not converge before the run fails (default 10).
    pub max_splits: u32,
    /// How the Newton matrix's factorisation is reused: `"off"`, `"lagged"` or
    /// `"shifted"` (default); see [`crate::integrator::Reuse`]. The answer does not depend
    /// on it, only the work.
    pub reuse: crate::integrator::Reuse,
    /// How each step's Newton iteration starts: `"polynomial"` or `"travelling"`
    /// (default); see [`crate::integrator::Predictor`].
    pub predictor: crate::integrator::Predictor,
    /// Whether Newton corrections are cut where a force's linearisation is no longer
    /// trusted (default `true`; see [`crate::integrator::IntegratorParams`]). The answer
    /// does not depend on it; without it an overdamped filament sliding on an obstacle
    /// with friction fails.
    pub limit_corrections: bool,
    /// The most vertices a filament may have (default [`DEFAULT_MAX_VERTICES`]).
    pub max_vertices: usize,
}

/// The default of `solver.max_vertices`: 2¹⁶ = 65 536. A step costs about a microsecond
/// and six kilobytes per vertex, and on fine rods the round-off that the bending operator
/// (∝ Δs⁻⁴) amplifies stalls the Newton iteration: a unit line released with a wave
/// stepped at dt = 10⁻³ in 4–6 iterations up to 32 768 vertices, but needed 176 and
/// split steps at 65 536; the unit Hopf ring diverged at 10⁶ vertices even halved ten
/// times (after 280 s and 6.4 GB).
pub const DEFAULT_MAX_VERTICES: usize = 1 << 16;

impl Default for Solver {
    fn default() -> Self {
        let p = crate::integrator::IntegratorParams::default();
        Self {
            tolerance: p.tolerance,
            max_iterations: p.max_iterations,
            max_splits: p.max_splits,
            reuse: p.reuse,
            predictor: p.predictor,
            limit_corrections: p.limit_corrections,
            max_vertices: DEFAULT_MAX_VERTICES,
        }
    }
}

/// `[output]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Output {
    /// Write `frames.npz` (default true).
    pub frames: bool,
    /// Write PNG plots (default true).
    pub plots: bool,
    /// Also write an animated GIF of the shape (default false).
    pub animation: bool,
    /// Write a checkpoint every this many outputs (default 10); `oddrod resume` continues
    /// from the last one.
    pub checkpoint_every: u64,
    /// Times `[from, to]` the kymograph covers (default: the whole run).
    #[serde(deserialize_with = "pair::optional")]
    pub kymograph_window: Option<[f64; 2]>,
}

impl Default for Output {
    fn default() -> Self {
        Self {
            frames: true,
            plots: true,
            animation: false,
            checkpoint_every: 10,
            kymograph_window: None,
        }
    }
}

/// `[[protocol]]`: at time `at`, set the listed parameters (`set`), or ramp them
/// linearly from their value at `at` to the given values at `until` (`ramp`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProtocolStep {
    /// When (simulation time).
    pub at: f64,
    /// End of the ramps (required with `ramp`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until: Option<f64>,
    /// Step changes, e.g. `{ zeta = 1.0 }`.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub set: BTreeMap<String, f64>,
    /// Ramp targets, e.g. `{ friction = 0.0 }`.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub ramp: BTreeMap<String, f64>,
}

/// A scenario problem: one line naming the key and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ScenarioError(pub String);

pub(crate) fn bad(msg: impl Into<String>) -> ScenarioError {
    ScenarioError(msg.into())
}

impl Scenario {
    /// Reads, overrides (`key=value`, dotted keys such as `material.zeta=2`) and
    /// validates a scenario file.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| bad(format!("{}: cannot read: {e}", path.display())))?;
        let directory = path.parent().unwrap_or(Path::new(""));
        Self::parse_in(&text, overrides, directory)
            .map_err(|e| bad(format!("{}: {}", path.display(), e.0)))
    }

    /// Parses, overrides and validates scenario text (a `filament.file` is read relative
    /// to the working directory).
    pub fn parse(text: &str, overrides: &[String]) -> Result<Self, ScenarioError> {
        Self::parse_in(text, overrides, Path::new(""))
    }

    /// The scenario's obstacles (`[[obstacle]]`).
    pub fn obstacles(&self) -> Vec<crate::forces::Obstacle> {
        self.obstacle.iter().map(ObstacleSpec::obstacle).collect()
    }

    /// Scenario text whose relative `filament.file` is made an absolute path beside
    /// `directory` (the scenario file's), so that the text reads the same file from any
    /// working directory — for text kept to be parsed later, such as a sweep's. Text that is not
    /// TOML, or has no file, comes back unchanged (parsing it reports the error).
    pub fn with_files_beside(text: &str, directory: &Path) -> String {
        let Ok(mut doc) = text.parse::<toml::Table>() else {
            return text.to_string();
        };
        let tables: Vec<&mut toml::Table> = match doc.get_mut("filament") {
            Some(toml::Value::Table(t)) => vec![t],
            Some(toml::Value::Array(a)) => a.iter_mut().filter_map(|v| v.as_table_mut()).collect(),
            _ => Vec::new(),
        };
        let mut changed = false;
        for table in tables {
            if let Some(toml::Value::String(file)) = table.get_mut("file")
                && Path::new(file.as_str()).is_relative()
            {
                let beside = directory.join(file.as_str());
                let beside = std::path::absolute(&beside).unwrap_or(beside);
                *file = beside.to_string_lossy().into_owned();
                changed = true;
            }
        }
        if !changed {
            return text.to_string();
        }
        doc.to_string()
    }

    /// [`parse`](Self::parse), reading a `filament.file` relative to `directory`.
    fn parse_in(text: &str, overrides: &[String], directory: &Path) -> Result<Self, ScenarioError> {
        let mut doc: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            bad(match e.span() {
                Some(span) => format!("line {}: {}", line_of(text, span.start), e.message().trim()),
                None => e.message().trim().to_string(),
            })
        })?;
        for o in overrides {
            apply_override(&mut doc, o)?;
        }
        // Deserialise from text so that errors (unknown keys, wrong types) carry a line.
        let resolved = if overrides.is_empty() {
            text.to_string()
        } else {
            doc.to_string()
        };
        let scenario: Scenario = toml::from_str(&resolved).map_err(|e| {
            let message = e.message().trim().replace('\n', " ");
            let Some(span) = e.span() else {
                return bad(message);
            };
            if overrides.is_empty() {
                return bad(format!(
                    "line {}: {message}",
                    line_of(&resolved, span.start)
                ));
            }
            // The same error from the file alone is the file's: its line. Otherwise it
            // is an override's: named by its key.
            let in_file = toml::from_str::<Scenario>(text)
                .err()
                .filter(|f| f.message() == e.message())
                .and_then(|f| f.span());
            if let Some(span) = in_file {
                return bad(format!("line {}: {message}", line_of(text, span.start)));
            }
            match key_at(&resolved, span.start) {
                Some(key) => {
                    let set = overrides.iter().rev().find(|o| {
                        o.split_once('=').is_some_and(|(k, _)| {
                            key.starts_with(k.trim()) || k.trim().starts_with(&key)
                        })
                    });
                    match set {
                        Some(o) => bad(format!("--set {o}: {message}")),
                        None => bad(format!("{key}: {message}")),
                    }
                }
                None => bad(message),
            }
        })?;
        let mut scenario = scenario;
        for k in 0..scenario.filament.count() {
            let key = scenario.filament.key(k);
            let filament = &mut scenario.filament.all_mut()[k];
            if let Some(file) = filament.file.take() {
                if filament.points.is_some() {
                    return Err(bad(format!(
                        "{key}.points and {key}.file: give the points or a file, not both"
                    )));
                }
                let path = directory.join(&file);
                let points = points_file::read(&path, filament.frame.take())
                    .map_err(|e| bad(format!("{key}.file = \"{file}\": {e}")))?;
                filament.points = Some(points);
            } else if filament.frame.is_some() {
                return Err(bad(format!(
                    "{key}.frame is for a run's frames.npz as {key}.file"
                )));
            }
        }
        scenario.validate()?;
        Ok(scenario)
    }

    /// Checks every value; the error names the key.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        for (k, f) in self.filament.all().iter().enumerate() {
            self.validate_filament(f)
                .map_err(|e| match self.filament.count() {
                    1 => e,
                    _ => ScenarioError(e.0.replace("filament.", &format!("filament[{k}]."))),
                })?;
        }
        if self.filament.count() > 1 {
            self.validate_several()?;
        }
        let f = &*self.filament;
        self.validate_rest(f)
    }

    /// The checks of several filaments: of one topology (rings or lines, with the same
    /// number of vertices), free, and none periodic.
    fn validate_several(&self) -> Result<(), ScenarioError> {
        let first = &*self.filament;
        for (k, f) in self.filament.all().iter().enumerate() {
            if f.is_periodic() {
                return Err(bad(format!(
                    "filament[{k}]: a periodic filament is the only filament of its scenario"
                )));
            }
            if f.is_closed() != first.is_closed() || f.vertices != first.vertices {
                return Err(bad(format!(
                    "filament[{k}]: several filaments must all be rings or all lines, with the \
                     same number of vertices (filament[0]: {} of {} vertices)",
                    if first.is_closed() {
                        "a ring"
                    } else {
                        "a line"
                    },
                    first.vertices
                )));
            }
        }
        if self.boundary != BoundarySpec::default() {
            return Err(bad(
                "boundary: ends are held or loaded on a single filament; several are free",
            ));
        }
        if self.environment.pressure.is_some() {
            return Err(bad(
                "environment.pressure is for a single ring (it sets the area it encloses)",
            ));
        }
        Ok(())
    }

    /// The checks of one filament's own keys.
    fn validate_filament(&self, f: &Filament) -> Result<(), ScenarioError> {
        let min_vertices = 3;
        if f.vertices < min_vertices {
            return Err(bad(format!(
                "filament.vertices must be ≥ {min_vertices}, got {}",
                f.vertices
            )));
        }
        if f.vertices > self.solver.max_vertices {
            return Err(bad(format!(
                "filament.vertices = {} is more than solver.max_vertices = {} (on rods that \
                 fine round-off stalls the implicit steps, and each vertex costs about 1 µs \
                 and 6 kB per step); raise solver.max_vertices to try",
                f.vertices, self.solver.max_vertices
            )));
        }
        match f.shape {
            Shape::Ring => {
                let r = f
                    .radius
                    .ok_or_else(|| bad("filament.radius is required for a ring"))?;
                positive("filament.radius", r)?;
                if f.length.is_some() {
                    return Err(bad(
                        "filament.length is for lines; a ring takes filament.radius",
                    ));
                }
            }
            Shape::Line | Shape::Periodic => {
                let kind = if f.is_periodic() {
                    "a periodic filament"
                } else {
                    "a line"
                };
                let l = f
                    .length
                    .ok_or_else(|| bad(format!("filament.length is required for {kind}")))?;
                positive("filament.length", l)?;
                if f.radius.is_some() {
                    return Err(bad(format!(
                        "filament.radius is for rings; {kind} takes filament.length"
                    )));
                }
            }
            Shape::Points => {
                if f.points.is_none() {
                    return Err(bad(
                        "filament.points (or filament.file) is required for shape = \"points\"",
                    ));
                }
                for (key, given) in [
                    ("radius", f.radius.is_some()),
                    ("length", f.length.is_some()),
                ] {
                    if given {
                        return Err(bad(format!(
                            "filament.{key} is for rings and lines; the points give the shape"
                        )));
                    }
                }
                if !f.perturbation.is_empty() {
                    return Err(bad(
                        "filament.perturbation is for rings and lines; the points give the shape",
                    ));
                }
                crate::shapes::resample(&f.given_points(), f.is_closed(), f.vertices)
                    .map_err(|e| bad(format!("filament.points: {e}")))?;
            }
        }
        if f.shape != Shape::Points {
            for (key, given) in [
                ("points", f.points.is_some()),
                ("closed", f.closed.is_some()),
            ] {
                if given {
                    return Err(bad(format!("filament.{key} is for shape = \"points\"")));
                }
            }
        }
        let mut total_amplitude = 0.0;
        // The highest mode the vertices resolve: N/2 around a ring (cos mθ at N angles)
        // or a period (sin(2πmx/P) at N points), N − 1 along a line (sin(mπx/L) at N
        // points); above it a mode aliases.
        let highest_mode = if f.is_closed() || f.is_periodic() {
            f.vertices / 2
        } else {
            f.vertices - 1
        };
        for (k, p) in f.perturbation.iter().enumerate() {
            if p.mode == 0 {
                return Err(bad(format!("filament.perturbation[{k}].mode must be ≥ 1")));
            }
            if p.mode as usize > highest_mode {
                return Err(bad(format!(
                    "filament.perturbation[{k}].mode = {} is above {highest_mode}, the highest \
                     mode {} vertices resolve",
                    p.mode, f.vertices
                )));
            }
            finite(
                &format!("filament.perturbation[{k}].amplitude"),
                p.amplitude,
            )?;
            finite(&format!("filament.perturbation[{k}].phase"), p.phase)?;
            total_amplitude += p.amplitude.abs();
        }
        if f.is_periodic() {
            let perturbations: Vec<_> = f.perturbation.iter().map(|&p| p.into()).collect();
            let length = f.length.expect("checked above");
            if crate::shapes::periodic(length, f.vertices, &perturbations).is_none() {
                return Err(bad(PERIODIC_WAVES_TOO_LARGE));
            }
        }
        if f.shape == Shape::Ring && total_amplitude >= 1.0 {
            return Err(bad(
                "filament.perturbation amplitudes of a ring must sum to < 1 (relative radial displacement)",
            ));
        }
        for (key, values) in [
            ("position", f.position.unwrap_or_default().to_vec()),
            ("rotation", vec![f.rotation.unwrap_or_default()]),
            ("velocity", f.velocity.unwrap_or_default().to_vec()),
        ] {
            for v in values {
                finite(&format!("filament.{key}"), v)?;
            }
        }
        if f.velocity.is_some() && self.material.density == 0.0 {
            return Err(bad(
                "filament.velocity is an initial velocity; an overdamped filament \
                 (material.density = 0) has none",
            ));
        }
        if f.is_periodic() && (f.position.is_some() || f.rotation.is_some() || f.velocity.is_some())
        {
            return Err(bad(
                "filament.position, rotation and velocity place rings and lines; a periodic \
                 filament runs along x through the whole plane",
            ));
        }
        Ok(())
    }

    /// The checks of everything but the filaments' own keys (`f`: the first filament).
    fn validate_rest(&self, f: &Filament) -> Result<(), ScenarioError> {
        let m = &self.material;
        non_negative("material.bending", m.bending)?;
        non_negative("material.viscosity", m.viscosity)?;
        non_negative("material.density", m.density)?;
        finite("material.zeta", m.zeta)?;
        finite("material.kappa0", m.kappa0)?;
        let e = &self.environment;
        match e.friction {
            FrictionSpec::Isotropic(b) => non_negative("environment.friction", b)?,
            FrictionSpec::Anisotropic(a) => {
                non_negative("environment.friction.tangential", a.tangential)?;
                non_negative("environment.friction.normal", a.normal)?;
            }
        }
        if let Some([fx, fy]) = e.field {
            finite("environment.field[0]", fx)?;
            finite("environment.field[1]", fy)?;
        }
        if let Some(mass) = f.period_mass {
            if !f.is_periodic() {
                return Err(bad(
                    "filament.period_mass is for a periodic filament (shape = \"periodic\")",
                ));
            }
            if m.density == 0.0 {
                return Err(bad(
                    "filament.period_mass is for an inertial filament; with material.density \
                     = 0 the period has no inertia",
                ));
            }
            positive("filament.period_mass", mass)?;
        }
        if let Some(period) = f.period {
            if !f.is_periodic() {
                return Err(bad(
                    "filament.period is for a periodic filament (shape = \"periodic\")",
                ));
            }
            positive("filament.period", period)?;
            let length = f.length.unwrap_or(f64::INFINITY);
            let waves = f.perturbation.iter().any(|p| p.amplitude != 0.0);
            if period > length || (period < length && !waves) || (period == length && waves) {
                return Err(bad(format!(
                    "filament.period = {period}: a filament of length {length} fits a shorter \
                     period with a perturbation to scale, the full length without one"
                )));
            }
            if e.tension.is_some() {
                return Err(bad(
                    "environment.tension: a held period (filament.period) takes whatever \
                     tension holds it; give one or the other",
                ));
            }
            if f.period_mass.is_some() {
                return Err(bad(
                    "filament.period_mass: a held period (filament.period) does not move",
                ));
            }
        }
        match e.tension {
            Some(t) if f.is_periodic() => finite("environment.tension", t)?,
            Some(_) => {
                return Err(bad(
                    "environment.tension is for a periodic filament (shape = \"periodic\"); \
                     load a line's ends with boundary.start/end.force",
                ));
            }
            None => {}
        }
        if let Some(c) = &e.contact {
            positive("environment.contact.thickness", c.thickness)?;
            if let Some(v) = c.slip_velocity {
                positive("environment.contact.slip_velocity", v)?;
            }
            // Points closer along the filament than π h / 2 never interact (see
            // `SelfContact::exclusion_length`); no two are farther than L/2 on a ring, L
            // on a line.
            let length = match f.shape {
                Shape::Ring => std::f64::consts::TAU * f.radius.unwrap_or(0.0),
                Shape::Line | Shape::Periodic => f.length.unwrap_or(0.0),
                Shape::Points => {
                    let points = f.given_points();
                    let n = points.len();
                    let polyline = if f.is_closed() {
                        crate::ddg::Polyline::ring(n)
                    } else {
                        crate::ddg::Polyline::open(n)
                    };
                    crate::ddg::total_length(polyline, &points)
                }
            };
            let farthest = if f.is_closed() { 0.5 * length } else { length };
            // (A periodic filament's images are as far along it as they come; several
            // filaments touch each other.)
            if !f.is_periodic()
                && self.filament.count() == 1
                && 0.5 * std::f64::consts::PI * c.thickness >= farthest
            {
                return Err(bad(format!(
                    "environment.contact.thickness = {} leaves nothing to touch: points closer \
                     than π·thickness/2 along the filament are excluded, and none of this \
                     filament (length {length}) are farther apart than {farthest}",
                    c.thickness
                )));
            }
            match c.stiffness {
                Some(k) => positive("environment.contact.stiffness", k)?,
                None if self.material.bending == 0.0 => {
                    return Err(bad(
                        "environment.contact.stiffness is required when material.bending = 0 \
                         (its default is bending / thickness³)",
                    ));
                }
                None => {}
            }
        }
        for (name, end) in [("start", &self.boundary.start), ("end", &self.boundary.end)] {
            let key = |field: &str| format!("boundary.{name}.{field}");
            if (f.is_closed() || f.is_periodic()) && *end != EndSpec::default() {
                let kind = if f.is_periodic() {
                    "a periodic filament"
                } else {
                    "a ring"
                };
                return Err(bad(format!("boundary.{name}: {kind} has no ends")));
            }
            finite(&key("force[0]"), end.force[0])?;
            finite(&key("force[1]"), end.force[1])?;
            finite(&key("torque"), end.torque)?;
            finite(&key("velocity[0]"), end.velocity[0])?;
            finite(&key("velocity[1]"), end.velocity[1])?;
            let moving = end.velocity != [0.0, 0.0];
            let held = matches!(end.condition, EndCondition::Pinned | EndCondition::Clamped);
            if moving && !held {
                return Err(bad(format!(
                    "{}: only a pinned or clamped end can be moved",
                    key("velocity")
                )));
            }
            if let Some(path) = &end.path {
                if !held {
                    return Err(bad(format!(
                        "{}: only a pinned or clamped end can be moved",
                        key("path")
                    )));
                }
                if moving || end.until.is_some() {
                    return Err(bad(format!(
                        "{}: a path replaces velocity and until",
                        key("path")
                    )));
                }
                check_path(&key("path"), "[t, dx, dy]", path)?;
            }
            if let Some(turn) = &end.turn {
                if end.condition != EndCondition::Clamped {
                    return Err(bad(format!(
                        "{}: only a clamped end can be turned{}",
                        key("turn"),
                        if end.condition == EndCondition::Sliding {
                            " (a sliding clamp's rails do not turn)"
                        } else {
                            ""
                        }
                    )));
                }
                check_path(&key("turn"), "[t, angle]", turn)?;
            }
            if let Some(u) = end.until {
                non_negative(&key("until"), u)?;
            }
            if end.force != [0.0, 0.0]
                && matches!(end.condition, EndCondition::Pinned | EndCondition::Clamped)
            {
                return Err(bad(format!(
                    "{}: a {} end takes a force itself; apply it at a free, roller or sliding end",
                    key("force"),
                    if end.condition == EndCondition::Pinned {
                        "pinned"
                    } else {
                        "clamped"
                    }
                )));
            }
            if end.torque != 0.0 && end.condition.holds_tangent() {
                return Err(bad(format!(
                    "{}: a clamp takes a torque itself; apply it at a free, pinned or roller end",
                    key("torque")
                )));
            }
        }
        for (k, o) in self.obstacle.iter().enumerate() {
            o.validate(k, f.is_periodic())?;
            if e.contact.is_none() {
                return Err(bad(format!(
                    "obstacle[{k}] needs environment.contact = {{ thickness = … }}: the \
                     contact barrier keeps the filament out of it"
                )));
            }
        }
        if let Some(p) = &e.pressure {
            if !f.is_closed() {
                return Err(bad("environment.pressure needs a ring"));
            }
            non_negative("environment.pressure.chi", p.chi)?;
            positive("environment.pressure.target_area", p.target_area)?;
        }
        let (bt, bn) = e.friction.coefficients();
        if m.density == 0.0 && m.viscosity == 0.0 && bt == 0.0 && bn == 0.0 {
            return Err(bad(
                "material.density = 0 (overdamped) needs material.viscosity > 0 or environment.friction > 0",
            ));
        }
        let t = &self.time;
        positive("time.dt", t.dt)?;
        positive("time.duration", t.duration)?;
        positive("time.output_interval", t.output_interval)?;
        if t.dt > t.duration {
            return Err(bad(format!(
                "time.dt ({}) must be ≤ time.duration ({})",
                t.dt, t.duration
            )));
        }
        if t.output_interval < t.dt {
            return Err(bad(format!(
                "time.output_interval ({}) must be ≥ time.dt ({})",
                t.output_interval, t.dt
            )));
        }
        if t.duration / t.dt > 1e12 {
            return Err(bad("time.duration / time.dt is more than 10¹² steps"));
        }
        if let Some([a, b]) = self.output.kymograph_window
            && !(a.is_finite() && b.is_finite() && a < b)
        {
            return Err(bad(format!(
                "output.kymograph_window must be [from, to] with from < to, got [{a}, {b}]"
            )));
        }
        if self.output.checkpoint_every == 0 {
            return Err(bad("output.checkpoint_every must be ≥ 1"));
        }
        let tolerance = self.solver.tolerance;
        if !(MIN_TOLERANCE..=MAX_TOLERANCE).contains(&tolerance) {
            return Err(bad(format!(
                "solver.tolerance must be between {MIN_TOLERANCE:e} (an edge length is known to \
                 a few ulps at best) and {MAX_TOLERANCE:e} (edges that far off are not an \
                 inextensible rod), got {tolerance:e}"
            )));
        }
        if self.solver.max_iterations == 0 {
            return Err(bad("solver.max_iterations must be ≥ 1"));
        }
        if self.solver.max_splits > MAX_SPLITS {
            return Err(bad(format!(
                "solver.max_splits must be ≤ {MAX_SPLITS} (a step halved that often is \
                 2^{MAX_SPLITS} substeps), got {}",
                self.solver.max_splits
            )));
        }
        for (k, step) in self.protocol.iter().enumerate() {
            finite(&format!("protocol[{k}].at"), step.at)?;
            if step.at < 0.0 {
                return Err(bad(format!(
                    "protocol[{k}].at must be ≥ 0, got {}",
                    step.at
                )));
            }
            if step.at > t.duration {
                return Err(bad(format!(
                    "protocol[{k}].at = {} is after time.duration = {}: it would never apply",
                    step.at, t.duration
                )));
            }
            if step.set.is_empty() && step.ramp.is_empty() {
                return Err(bad(format!(
                    "protocol[{k}] sets nothing: give `set` or `ramp`"
                )));
            }
            match (step.ramp.is_empty(), step.until) {
                (false, None) => return Err(bad(format!("protocol[{k}].ramp needs `until`"))),
                (true, Some(_)) => return Err(bad(format!("protocol[{k}].until is for `ramp`"))),
                (false, Some(until)) if !(until.is_finite() && until > step.at) => {
                    return Err(bad(format!(
                        "protocol[{k}].until must be after at = {}, got {until}",
                        step.at
                    )));
                }
                _ => {}
            }
            for (name, value) in step.set.iter().chain(&step.ramp) {
                // The built-in forces' parameters are checked here; any other name must
                // be owned by a force of the model the scenario runs (see
                // `Simulation::with_model`).
                if let Some(p) = crate::forces::parameters::built_in().find(|p| p.name == name) {
                    p.check(&format!("protocol[{k}].{name}"), *value)
                        .map_err(bad)?;
                }
                let needs = match name.as_str() {
                    "chi" | "target_area" if e.pressure.is_none() => Some("environment.pressure"),
                    "field_x" | "field_y" if e.field.is_none() => Some("environment.field"),
                    "contact_stiffness" if e.contact.is_none() => Some("environment.contact"),
                    "tension" if !f.is_periodic() || f.period.is_some() => {
                        Some("a periodic filament whose period is free (no filament.period)")
                    }
                    _ => None,
                };
                if let Some(table) = needs {
                    return Err(bad(format!("protocol[{k}].{name} needs {table}")));
                }
            }
        }
        Ok(())
    }

    /// The number of time steps, `round(duration / dt)`.
    pub fn steps(&self) -> u64 {
        (self.time.duration / self.time.dt).round().max(1.0) as u64
    }

    /// Steps between outputs, `round(output_interval / dt)` (at least 1).
    pub fn output_every(&self) -> u64 {
        (self.time.output_interval / self.time.dt).round().max(1.0) as u64
    }
}

/// Checks a prescribed path of knots `[t, …]` (under `key`; `knot` spells one, e.g.
/// `[t, dx, dy]`): at least one knot, all finite, the times increasing from 0.
pub(crate) fn check_path<const N: usize>(
    key: &str,
    knot: &str,
    path: &[[f64; N]],
) -> Result<(), ScenarioError> {
    if path.is_empty() {
        return Err(bad(format!("{key}: give at least one {knot}")));
    }
    let mut previous = 0.0;
    for (k, knot) in path.iter().enumerate() {
        for (c, value) in knot.iter().enumerate() {
            finite(&format!("{key}[{k}][{c}]"), *value)?;
        }
        if knot[0] <= previous {
            return Err(bad(format!(
                "{key}[{k}][0]: the times increase from 0, and {} does not follow {previous}",
                knot[0]
            )));
        }
        previous = knot[0];
    }
    Ok(())
}

/// The motion of a velocity until a time, or of a path (of a validated scenario).
pub(crate) fn motion(velocity: [f64; 2], until: Option<f64>, path: Option<&[[f64; 3]]>) -> Motion {
    match path {
        Some(path) => Motion::Path(crate::constraints::Path::new(
            path.iter()
                .map(|&[t, dx, dy]| (t, crate::Vec2::new(dx, dy))),
        )),
        None => Motion::Steady {
            velocity: crate::Vec2::new(velocity[0], velocity[1]),
            until: until.unwrap_or(f64::INFINITY),
        },
    }
}

pub(crate) fn finite(key: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(bad(format!("{key} must be a finite number, got {v}")))
    }
}

pub(crate) fn positive(key: &str, v: f64) -> Result<(), ScenarioError> {
    finite(key, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(bad(format!("{key} must be > 0, got {v}")))
    }
}

pub(crate) fn non_negative(key: &str, v: f64) -> Result<(), ScenarioError> {
    finite(key, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(bad(format!("{key} must be ≥ 0, got {v}")))
    }
}

/// The dotted key of the TOML line at byte `offset` of `text` (its table's header, then
/// the key before `=`), as in the serialised scenario: `material.zeta`.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let before = &text[..offset.min(text.len())];
    let line_start = before.rfind('\n').map_or(0, |k| k + 1);
    let line = text[line_start..].lines().next()?;
    let (key, _) = line.split_once('=')?;
    let table = before[..line_start]
        .lines()
        .rev()
        .find_map(|l| l.trim().strip_prefix('['))
        .map(|h| h.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let key = key.trim().trim_matches('"');
    Some(match table {
        Some(t) => format!("{t}.{key}"),
        None => key.to_string(),
    })
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Applies `a.b.c=value` to the TOML table; `value` is TOML (a bare word is a string).
fn apply_override(doc: &mut toml::Table, assignment: &str) -> Result<(), ScenarioError> {
    let (key, value) = assignment
        .split_once('=')
        .ok_or_else(|| bad(format!("--set {assignment}: expected key=value")))?;
    let key = key.trim();
    let value = value.trim();
    let parsed: toml::Value = format!("v = {value}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(bad(format!("--set {assignment}: empty key segment")));
    }
    set_in(doc, &parts, parsed)
        .map_err(|part| bad(format!("--set {assignment}: `{part}` is not a table")))
}

/// Sets `value` at the key path `parts` of `table`, creating tables on the way; through
/// an array of tables (`[[filament]]`) in every one of them. The part that is no table
/// on failure.
fn set_in<'k>(
    table: &mut toml::Table,
    parts: &[&'k str],
    value: toml::Value,
) -> Result<(), &'k str> {
    let [part, rest @ ..] = parts else {
        return Ok(());
    };
    if rest.is_empty() {
        table.insert(part.to_string(), value);
        return Ok(());
    }
    match table
        .entry(part.to_string())
        .or_insert_with(|| toml::Value::Table(Default::default()))
    {
        toml::Value::Table(inner) => set_in(inner, rest, value),
        toml::Value::Array(tables) if tables.iter().all(toml::Value::is_table) => {
            for inner in tables {
                set_in(inner.as_table_mut().expect("a table"), rest, value.clone())?;
            }
            Ok(())
        }
        _ => Err(part),
    }
}
