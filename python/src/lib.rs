//! The Python module `oddrod._oddrod`: scenarios, runs returning numpy arrays, a step
//! loop with the state as arrays, and the linear theory. The package `oddrod`
//! (`python/oddrod/`) re-exports it with its documentation and type stubs.
//!
//! Stepping releases the interpreter; every [`SIGNAL_CHECK_INTERVAL`] it takes it back to
//! look for Ctrl-C, which stops a run between two steps (a run writing files is left
//! resumable) and raises `KeyboardInterrupt`.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use num_complex::Complex64;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use oddrod::linear::{self, Parameters};
use oddrod::output::run_dir::{self, RunLock};
use oddrod::output::run_files::run_outputs;
use oddrod::output::{Frame, Frames, Recorder, RunFiles, Series, Summary, frame_of};
use oddrod::scenario::{self as core, Observer, RunStatus};

pyo3::create_exception!(
    oddrod,
    ScenarioError,
    PyValueError,
    "A scenario, parameter or directory that oddrod refuses; the message names the key."
);
pyo3::create_exception!(
    oddrod,
    RunError,
    PyRuntimeError,
    "A run that failed; the message says why and when (outputs up to the failure are kept)."
);

/// How long stepping goes on without the interpreter before it looks for Ctrl-C.
const SIGNAL_CHECK_INTERVAL: Duration = Duration::from_millis(50);

fn refused(e: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

/// A scenario: a validated `oddrod` scenario file's contents.
#[pyclass(module = "oddrod", name = "Scenario", frozen, from_py_object)]
#[derive(Clone)]
struct Scenario {
    inner: core::Scenario,
}

#[pymethods]
impl Scenario {
    /// The scenario of TOML text, with `overrides` such as `"material.zeta=2.0"`.
    #[staticmethod]
    #[pyo3(signature = (text, overrides = None))]
    fn from_toml(text: &str, overrides: Option<Vec<String>>) -> PyResult<Self> {
        let inner = core::Scenario::parse(text, &overrides.unwrap_or_default()).map_err(refused)?;
        Ok(Self { inner })
    }

    /// The scenario of a TOML file (a `filament.file` is read beside it).
    #[staticmethod]
    #[pyo3(signature = (path, overrides = None))]
    fn load(path: PathBuf, overrides: Option<Vec<String>>) -> PyResult<Self> {
        let inner = core::Scenario::load(&path, &overrides.unwrap_or_default()).map_err(refused)?;
        Ok(Self { inner })
    }

    /// The scenario of a dict of tables, as in a scenario file (what `to_dict` gives);
    /// `None` values count as absent keys.
    #[staticmethod]
    #[pyo3(signature = (d, overrides = None))]
    fn from_dict(d: &Bound<'_, PyAny>, overrides: Option<Vec<String>>) -> PyResult<Self> {
        let text: String = d
            .py()
            .import("json")?
            .call_method1("dumps", (d,))?
            .extract()?;
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| refused(format!("not JSON: {e}")))?;
        let Some(toml::Value::Table(table)) = toml_of(value) else {
            return Err(refused("a scenario is a dict of tables"));
        };
        let text = table.to_string();
        core::Scenario::parse(&text, &overrides.unwrap_or_default())
            .map(|inner| Self { inner })
            .map_err(|e| refused(in_table(&text, &e.0)))
    }

    /// Every key of the scenario, defaults included, as a dict of tables.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_python(
            py,
            &serde_json::to_string(&self.inner).expect("a scenario serialises"),
        )
    }

    fn __repr__(&self) -> String {
        let f = &self.inner.filament;
        format!(
            "Scenario({} of {} vertices, dt = {}, duration = {})",
            serde_json::to_value(f.shape)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
            f.vertices,
            self.inner.time.dt,
            self.inner.time.duration
        )
    }
}

/// A parse error of TOML text written from a dict, with the table it points to in place
/// of the line of that text ("line 3: missing field `vertices`" → "filament: …"), which
/// the dict's author never saw.
fn in_table(text: &str, message: &str) -> String {
    let located = message.strip_prefix("line ").and_then(|rest| {
        let (line, rest) = rest.split_once(": ")?;
        let line: usize = line.parse().ok()?;
        let table = text
            .lines()
            .take(line)
            .filter_map(|l| l.trim().strip_prefix('[')?.strip_suffix(']'))
            .last();
        Some(match table {
            Some(table) => format!("{}: {rest}", table.trim_matches(['[', ']'])),
            None => rest.to_string(),
        })
    });
    located.unwrap_or_else(|| message.to_string())
}

/// JSON to TOML, leaving out nulls (TOML has none: an absent key).
fn toml_of(value: serde_json::Value) -> Option<toml::Value> {
    use serde_json::Value as J;
    Some(match value {
        J::Null => return None,
        J::Bool(b) => toml::Value::Boolean(b),
        J::Number(n) => match n.as_i64() {
            Some(i) => toml::Value::Integer(i),
            None => toml::Value::Float(n.as_f64()?),
        },
        J::String(s) => toml::Value::String(s),
        J::Array(a) => toml::Value::Array(a.into_iter().filter_map(toml_of).collect()),
        J::Object(m) => toml::Value::Table(
            m.into_iter()
                .filter_map(|(k, v)| toml_of(v).map(|v| (k, v)))
                .collect(),
        ),
    })
}

/// Observes nothing (the step loop reads the state itself).
struct Unobserved;

impl Observer for Unobserved {
    fn observe(&mut self, _: &core::Simulation) -> std::io::Result<()> {
        Ok(())
    }
}

/// Writes a run's files and keeps its series and frames in memory.
struct Both<'a> {
    files: &'a mut RunFiles,
    recorder: &'a mut Recorder,
}

impl Observer for Both<'_> {
    fn observe(&mut self, sim: &core::Simulation) -> std::io::Result<()> {
        self.files.observe(sim)?;
        self.recorder.observe(sim)
    }

    fn checkpoint(&mut self, sim: &core::Simulation) -> std::io::Result<()> {
        self.files.checkpoint(sim)
    }
}

/// Steps `sim` until it ends or `done(steps)` says so, without the interpreter, looking
/// for Ctrl-C every [`SIGNAL_CHECK_INTERVAL`]: the status, and the pending
/// `KeyboardInterrupt` if one stopped it.
fn step_interruptibly(
    py: Python<'_>,
    sim: &mut core::Simulation,
    observer: &mut (dyn Observer + Send),
    done: impl Fn(u64) -> bool + Send + Sync,
) -> (RunStatus, Option<PyErr>) {
    loop {
        let mut out_of_time = false;
        let status = py.detach(|| {
            let start = Instant::now();
            sim.run_until(observer, |step| {
                out_of_time = start.elapsed() > SIGNAL_CHECK_INTERVAL;
                if done(step) || out_of_time {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            })
        });
        match status {
            RunStatus::Stopped(steps) if out_of_time && !done(steps) => {
                if let Err(interrupt) = py.check_signals() {
                    return (status, Some(interrupt));
                }
            }
            status => return (status, None),
        }
    }
}

/// The frames as numpy arrays, by their names in `frames.npz` ([`Frames::arrays`]):
/// `t` (F), `x`, `y`, `kappa`, `vx`, `vy` (F × N), `tension` (F × edges), `offsets` and
/// a periodic filament's `period` (F); empty without frames.
fn frames_dict<'py>(py: Python<'py>, frames: &Frames) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    if frames.t.is_empty() {
        return Ok(d);
    }
    d.set_item("t", PyArray1::from_slice(py, &frames.t))?;
    for (name, rows) in frames.arrays() {
        let array = PyArray2::from_vec2(py, rows).map_err(|e| RunError::new_err(e.to_string()))?;
        d.set_item(name, array)?;
    }
    d.set_item("offsets", PyArray1::from_slice(py, &frames.offsets()))?;
    if !frames.period.is_empty() {
        d.set_item("period", PyArray1::from_slice(py, &frames.period))?;
    }
    Ok(d)
}

/// The series as a dict of numpy arrays, one per column.
fn series_dict<'py>(py: Python<'py>, series: &Series) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, name) in series.columns.iter().enumerate() {
        let column: Vec<f64> = series.rows.iter().map(|r| r[k]).collect();
        d.set_item(name, PyArray1::from_vec(py, column))?;
    }
    Ok(d)
}

fn json_to_python<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// A finished run: its frames and series as numpy arrays and its summary.
#[pyclass(module = "oddrod", name = "Run", frozen)]
struct Run {
    /// `t`, `x`, `y`, `kappa`, `vx`, `vy`, `tension`, `offsets` (and `period`), as in
    /// `frames.npz`; empty if the scenario writes no frames.
    #[pyo3(get)]
    frames: Py<PyDict>,
    /// One array per column of `series.csv`.
    #[pyo3(get)]
    series: Py<PyDict>,
    /// The contents of `summary.json`.
    #[pyo3(get)]
    summary: Py<PyAny>,
}

#[pymethods]
impl Run {
    fn __repr__(&self, py: Python<'_>) -> String {
        let summary = self.summary.bind(py);
        let item = |k: &str| {
            summary
                .get_item(k)
                .map_or_else(|_| "?".to_string(), |v| v.to_string())
        };
        format!(
            "Run({}, {} steps to t = {})",
            item("status"),
            item("steps"),
            item("time")
        )
    }
}

/// Runs a scenario to its end and returns its frames, series and summary. With `out`,
/// also writes the run directory `oddrod run` writes (refused if it holds anything,
/// unless `force`: then only an earlier run's files are replaced). Ctrl-C stops it
/// between two steps and raises `KeyboardInterrupt` (a run directory is left
/// resumable); a failed step raises `RunError`.
#[pyfunction]
#[pyo3(signature = (scenario, out = None, force = false))]
fn run(py: Python<'_>, scenario: &Scenario, out: Option<PathBuf>, force: bool) -> PyResult<Run> {
    let mut sim = core::Simulation::new(scenario.inner.clone()).map_err(refused)?;
    let mut recorder = Recorder::new(sim.scenario.output.frames);
    let (status, interrupt, summary) = match &out {
        None => {
            let (status, interrupt) = step_interruptibly(py, &mut sim, &mut recorder, |_| false);
            let summary = Summary::of(&sim, Some(&status)).with_analyses(&sim, &recorder.series);
            (status, interrupt, summary)
        }
        Some(dir) => {
            let _lock = claim(dir, &run_outputs(&sim.scenario.output), force)?;
            let mut files = RunFiles::create(dir, &sim)
                .map_err(|e| RunError::new_err(format!("writing {}: {e}", dir.display())))?;
            let mut both = Both {
                files: &mut files,
                recorder: &mut recorder,
            };
            let (status, interrupt) = step_interruptibly(py, &mut sim, &mut both, |_| false);
            let summary = files
                .finish(&sim, &status)
                .map_err(|e| RunError::new_err(format!("writing {}: {e}", dir.display())))?;
            (status, interrupt, summary)
        }
    };
    if let Some(interrupt) = interrupt {
        return Err(interrupt);
    }
    if let RunStatus::Failed(e) = status {
        return Err(RunError::new_err(e));
    }
    let summary = serde_json::to_string(&summary).expect("a summary serialises");
    Ok(Run {
        frames: frames_dict(py, &recorder.frames)?.unbind(),
        series: series_dict(py, &recorder.series)?.unbind(),
        summary: json_to_python(py, &summary)?.unbind(),
    })
}

/// Creates and locks a run directory as `oddrod run` does: refused if it holds anything
/// unless `force`, and then only the files of an earlier run there are removed.
fn claim(dir: &std::path::Path, files: &[String], force: bool) -> PyResult<RunLock> {
    std::fs::create_dir_all(dir)
        .map_err(|e| refused(format!("cannot create {}: {e}", dir.display())))?;
    let lock = RunLock::acquire(dir).map_err(refused)?;
    if !force && run_dir::is_occupied(dir).map_err(refused)? {
        return Err(refused(format!(
            "output directory {} is not empty (force=True replaces an earlier run)",
            dir.display()
        )));
    }
    run_dir::replace_run(dir, files).map_err(refused)?;
    Ok(lock)
}

/// A simulation stepped from Python: the scenario's model, time step and protocol, with
/// the state as numpy arrays between steps.
#[pyclass(module = "oddrod", name = "Simulation")]
struct Simulation {
    inner: core::Simulation,
}

impl Simulation {
    fn frame(&self) -> Frame {
        frame_of(&self.inner)
    }
}

/// Two columns `[x, y]` from two slices.
fn columns<'py>(py: Python<'py>, x: &[f64], y: &[f64]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = x.iter().zip(y).map(|(a, b)| vec![*a, *b]).collect();
    PyArray2::from_vec2(py, &rows).map_err(|e| RunError::new_err(e.to_string()))
}

#[pymethods]
impl Simulation {
    #[new]
    fn new(scenario: &Scenario) -> PyResult<Self> {
        let inner = core::Simulation::new(scenario.inner.clone()).map_err(refused)?;
        Ok(Self { inner })
    }

    /// Takes up to `n` steps of the scenario's `dt` (fewer at the end of its duration;
    /// protocols apply as in a run) and returns how many it took. Ctrl-C stops it between
    /// two steps and raises `KeyboardInterrupt`; a failed step raises `RunError`.
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<u64> {
        let start = self.inner.steps_taken;
        let target = start.saturating_add(n);
        let (status, interrupt) =
            step_interruptibly(py, &mut self.inner, &mut Unobserved, |s| s >= target);
        if let Some(interrupt) = interrupt {
            return Err(interrupt);
        }
        if let RunStatus::Failed(e) = status {
            return Err(RunError::new_err(e));
        }
        Ok(self.inner.steps_taken - start)
    }

    /// The time.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.model.rod.time
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps_taken
    }

    /// Steps the scenario's duration holds.
    #[getter]
    fn total_steps(&self) -> u64 {
        self.inner.total_steps()
    }

    /// Vertex positions (N × 2).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let f = self.frame();
        columns(py, &f.x, &f.y)
    }

    /// Vertex velocities (N × 2).
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let f = self.frame();
        columns(py, &f.vx, &f.vy)
    }

    /// Curvature at each vertex (1/length, the paper's sign; zero at a free end).
    #[getter]
    fn curvature<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.frame().kappa)
    }

    /// Each edge's tension over the last step (force, > 0 pulling; NaN before a step).
    #[getter]
    fn tension<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.frame().tension)
    }

    /// A force's parameter (`"zeta"`, `"bending"`, `"friction"`, …), or None if no
    /// force owns it.
    fn parameter(&self, name: &str) -> Option<f64> {
        self.inner.model.parameter(name)
    }

    /// Sets a force's parameter before the next step, as a protocol's `set` does
    /// (refused with `ScenarioError` unless a force owns it and the value is in its
    /// range; a conservative force's energy change is booked as work).
    fn set_parameter(&mut self, name: &str, value: f64) -> PyResult<()> {
        self.inner.set_parameter(name, value).map_err(refused)
    }

    /// Energies and powers now: `kinetic`, `potential`, `total`, `active_power`,
    /// `dissipation`.
    fn energy_budget<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let b = self.inner.energy_budget();
        let d = PyDict::new(py);
        d.set_item("kinetic", b.kinetic)?;
        d.set_item("potential", b.potential)?;
        d.set_item("total", b.total())?;
        d.set_item("active_power", b.active_power)?;
        d.set_item("dissipation", b.dissipation)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation(t = {}, step {} of {})",
            self.inner.model.rod.time,
            self.inner.steps_taken,
            self.inner.total_steps()
        )
    }
}

fn parameters(zeta: f64, beta: f64, density: f64, bending: f64, viscosity: f64) -> Parameters {
    Parameters {
        density,
        bending,
        viscosity,
        zeta,
        friction: beta,
    }
}

/// The roots λ of a ring's dispersion relation at mode `m`, larger real part first.
#[pyfunction]
#[pyo3(signature = (m, radius = 1.0, zeta = 0.0, beta = 0.0, density = 1.0, bending = 1.0, viscosity = 1.0))]
fn ring_roots(
    m: u32,
    radius: f64,
    zeta: f64,
    beta: f64,
    density: f64,
    bending: f64,
    viscosity: f64,
) -> Vec<Complex64> {
    linear::ring_roots(
        &parameters(zeta, beta, density, bending, viscosity),
        radius,
        m,
    )
}

/// The roots λ of a flat filament's dispersion relation at wavenumber `q` under the
/// tension Λ₀, larger real part first.
#[pyfunction]
#[pyo3(signature = (q, zeta = 0.0, beta = 0.0, tension = 0.0, density = 1.0, bending = 1.0, viscosity = 1.0))]
fn flat_roots(
    q: f64,
    zeta: f64,
    beta: f64,
    tension: f64,
    density: f64,
    bending: f64,
    viscosity: f64,
) -> Vec<Complex64> {
    linear::flat_roots(
        &parameters(zeta, beta, density, bending, viscosity),
        tension,
        q,
    )
}

/// The roots λ of the discrete ring of `vertices` (linearised about its resting
/// regular polygon) at each mode of `modes`, larger real part first.
#[pyfunction]
#[pyo3(signature = (modes, vertices, radius = 1.0, zeta = 0.0, beta = 0.0, density = 1.0, bending = 1.0, viscosity = 1.0))]
#[allow(clippy::too_many_arguments)]
fn ring_spectrum(
    modes: Vec<u32>,
    vertices: usize,
    radius: f64,
    zeta: f64,
    beta: f64,
    density: f64,
    bending: f64,
    viscosity: f64,
) -> PyResult<Vec<Vec<Complex64>>> {
    let p = parameters(zeta, beta, density, bending, viscosity);
    let model = linear::resting_ring(&p, radius, vertices).map_err(refused)?;
    let spectrum = linear::ring_spectrum(&model, modes).map_err(refused)?;
    Ok(spectrum.into_iter().map(|(_, roots)| roots).collect())
}

/// The roots λ of the discrete straight periodic filament of `vertices` per period of
/// arclength `length` (linearised about rest under the tension Λ₀) at each wavenumber of
/// `wavenumbers`, larger real part first.
#[pyfunction]
#[pyo3(signature = (wavenumbers, vertices, length = std::f64::consts::TAU, zeta = 0.0, beta = 0.0, tension = 0.0, density = 1.0, bending = 1.0, viscosity = 1.0))]
#[allow(clippy::too_many_arguments)]
fn flat_spectrum(
    wavenumbers: Vec<f64>,
    vertices: usize,
    length: f64,
    zeta: f64,
    beta: f64,
    tension: f64,
    density: f64,
    bending: f64,
    viscosity: f64,
) -> PyResult<Vec<Vec<Complex64>>> {
    let p = parameters(zeta, beta, density, bending, viscosity);
    let model = linear::resting_periodic(&p, tension, length, vertices).map_err(refused)?;
    let spectrum = linear::flat_spectrum(&model, wavenumbers).map_err(refused)?;
    Ok(spectrum.into_iter().map(|(_, roots)| roots).collect())
}

#[pymodule]
fn _oddrod(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    m.add_class::<Scenario>()?;
    m.add_class::<Simulation>()?;
    m.add_class::<Run>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(ring_roots, m)?)?;
    m.add_function(wrap_pyfunction!(flat_roots, m)?)?;
    m.add_function(wrap_pyfunction!(ring_spectrum, m)?)?;
    m.add_function(wrap_pyfunction!(flat_spectrum, m)?)?;
    Ok(())
}
