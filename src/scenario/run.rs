//! Running a scenario: stepping, protocol changes, observers that record output, and
//! checkpoints from which a run continues bit for bit.

use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::{Protocol, Scenario, ScenarioError, build};
use crate::Vec2;
use num_complex::Complex64;

use crate::forces::ForceKind;
use crate::integrator::{Integrator, IntegratorParams, IntegratorState, StepError, Work};
use crate::model::{EnergyBudget, Model};
use crate::output::{LIMIT_CYCLE_FRACTION, MODES, ModeBasis, PhaseTracker};

/// Something that records a run: the state at output times, and checkpoints. An error
/// stops the run (it is reported as a failure).
pub trait Observer {
    /// Called at `t = 0`, every `output_interval`, and after the last step.
    fn observe(&mut self, sim: &Simulation) -> std::io::Result<()>;

    /// Called after the observation of every `checkpoint_every`-th output, and at the
    /// end; a run can be continued from here ([`Simulation::restore`]).
    fn checkpoint(&mut self, _sim: &Simulation) -> std::io::Result<()> {
        Ok(())
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum RunStatus {
    /// Every step was taken.
    Completed,
    /// A step failed; the message says why and when.
    Failed(String),
    /// The caller stopped the run (see [`Simulation::run_until`]) after this many steps;
    /// running it again continues exactly where it stopped.
    Stopped(u64),
}

/// A scenario being run: the model, its integrator, the protocol and statistics.
#[derive(Debug)]
pub struct Simulation {
    /// The scenario (as resolved).
    pub scenario: Scenario,
    /// The physical model.
    pub model: Model,
    integrator: Integrator,
    protocol: Protocol,
    /// Steps taken.
    pub steps_taken: u64,
    /// Run statistics.
    pub stats: RunStats,
    /// Initial total length, momentum and angular momentum (for drift diagnostics).
    pub initial: Invariants,
    /// Rings: the modes' phases at every step of the limit-cycle window.
    pub phases: Option<PhaseTracker>,
    /// The work of the last step and its length, for the powers of the outputs.
    last_step: Option<(Work, f64)>,
    /// Whether this run continues from a checkpoint (whose outputs include the start's).
    resumed: bool,
    /// Rings: the material phases for the modes, and the modes of the last step.
    modes: Option<(ModeBasis, Vec<Complex64>)>,
}

/// Statistics accumulated over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    /// Largest relative edge-length error after any step.
    pub max_edge_error: f64,
    /// Newton iterations, summed over steps.
    pub newton_iterations: u64,
    /// Factorisations of the Newton matrix, summed over steps.
    pub factorizations: u64,
    /// Steps that did not converge at `dt` and were split into smaller sub-steps.
    #[serde(default)]
    pub split_steps: u64,
    /// The energy supplied and taken so far (see [`Work`]).
    #[serde(default)]
    pub work: Work,
    /// Wall-clock seconds spent in steps (output excluded).
    pub wall_seconds: f64,
}

/// Quantities a run should conserve (some only without friction).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Invariants {
    /// Total length `Σ ℓ_k`.
    pub length: f64,
    /// Linear momentum.
    pub momentum: [f64; 2],
    /// Angular momentum about the origin.
    pub angular_momentum: f64,
    /// Stored energy `T + V` (checkpoints written before it was kept read it as 0).
    #[serde(default)]
    pub energy: f64,
}

impl Invariants {
    /// The invariants of a model's current state.
    pub fn of(model: &Model) -> Self {
        let p = model.rod.momentum();
        Self {
            length: model.rod.length(),
            momentum: [p.x, p.y],
            angular_momentum: model.rod.angular_momentum(),
            energy: model.energy_budget().total(),
        }
    }

    /// The linear momentum as a vector.
    pub fn momentum(&self) -> Vec2 {
        Vec2::new(self.momentum[0], self.momentum[1])
    }
}

/// Everything needed to continue a run exactly (serialisable).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimulationState {
    /// The resolved scenario.
    pub scenario: Scenario,
    /// Steps taken.
    pub steps_taken: u64,
    /// Simulation time.
    pub time: f64,
    /// Vertex positions.
    pub positions: Vec<[f64; 2]>,
    /// Vertex velocities.
    pub velocities: Vec<[f64; 2]>,
    /// Current values of the protocol parameters.
    pub parameters: BTreeMap<String, f64>,
    /// Protocol progress.
    pub protocol: Protocol,
    /// Integrator state (predictor history, factorisation point).
    pub integrator: IntegratorState,
    /// Statistics so far.
    pub stats: RunStats,
    /// Initial invariants.
    pub initial: Invariants,
    /// The modes' phases followed so far (absent in older checkpoints).
    #[serde(default)]
    pub phases: Option<PhaseTracker>,
}

impl Simulation {
    /// Builds the model and integrator of a validated scenario.
    pub fn new(scenario: Scenario) -> Result<Self, ScenarioError> {
        let model = build(&scenario)?;
        Self::with_model(scenario, model)
    }

    /// A simulation of `model` — built or extended in code, say with a force of one's
    /// own — run with the settings of `scenario`: its time stepping, outputs, protocol
    /// and solver. The scenario's filament, material and environment are not consulted
    /// (they stay in the summary as the scenario reads); its protocol may change only
    /// the parameters of the model's own forces.
    pub fn with_model(scenario: Scenario, model: Model) -> Result<Self, ScenarioError> {
        check_protocol(&scenario, &model)?;
        let integrator = Integrator::new(&model, integrator_params(&scenario))
            .map_err(|e| ScenarioError(e.to_string()))?;
        let protocol = Protocol::new(&scenario.protocol);
        let initial = Invariants::of(&model);
        let mut sim = Self {
            scenario,
            model,
            integrator,
            protocol,
            steps_taken: 0,
            stats: RunStats::default(),
            initial,
            phases: None,
            modes: None,
            last_step: None,
            resumed: false,
        };
        sim.follow_phases(None);
        Ok(sim)
    }

    /// The state from which [`restore`](Self::restore) continues this run exactly.
    pub fn state(&self) -> SimulationState {
        let rod = &self.model.rod;
        let vec = |v: &[Vec2]| v.iter().map(|p| [p.x, p.y]).collect();
        SimulationState {
            scenario: self.scenario.clone(),
            steps_taken: self.steps_taken,
            time: rod.time,
            positions: vec(&rod.positions),
            velocities: vec(&rod.velocities),
            parameters: self
                .model
                .forces
                .iter()
                .flat_map(|f| f.parameters())
                .filter_map(|p| {
                    self.model
                        .parameter(p.name)
                        .map(|v| (p.name.to_string(), v))
                })
                .collect(),
            protocol: self.protocol.clone(),
            integrator: self.integrator.state(),
            stats: self.stats,
            initial: self.initial,
            phases: self.phases.clone(),
        }
    }

    /// Continues a run from a saved state.
    pub fn restore(state: SimulationState) -> Result<Self, ScenarioError> {
        // (Validated before it is built: a checkpoint's scenario may have been edited.)
        state.scenario.validate()?;
        let model = build(&state.scenario)?;
        Self::restore_with_model(state, model)
    }

    /// Continues a run of a model built in code (see [`with_model`](Self::with_model))
    /// from a saved state: `model` as it was built (the same forces and supports), whose
    /// positions, velocities, time and parameters the state then sets.
    pub fn restore_with_model(
        state: SimulationState,
        mut model: Model,
    ) -> Result<Self, ScenarioError> {
        state.scenario.validate()?;
        let n = model.rod.positions.len();
        if state.positions.len() != n || state.velocities.len() != n {
            return Err(ScenarioError(
                "checkpoint: the saved rod does not match its model".into(),
            ));
        }
        let vec = |v: &[[f64; 2]]| v.iter().map(|p| Vec2::new(p[0], p[1])).collect();
        model.rod.positions = vec(&state.positions);
        model.rod.velocities = vec(&state.velocities);
        model.rod.time = state.time;
        for (name, value) in &state.parameters {
            model.set_parameter(name, *value);
        }
        let integrator = Integrator::restore(
            &model,
            integrator_params(&state.scenario),
            &state.integrator,
        )
        .map_err(|e| ScenarioError(format!("checkpoint: {e}")))?;
        let mut sim = Self {
            scenario: state.scenario,
            model,
            integrator,
            protocol: state.protocol,
            steps_taken: state.steps_taken,
            stats: state.stats,
            initial: state.initial,
            phases: None,
            modes: None,
            last_step: None,
            resumed: true,
        };
        sim.follow_phases(state.phases);
        Ok(sim)
    }

    /// On a ring, follows the modes' phases over the limit-cycle window (the last
    /// [`LIMIT_CYCLE_FRACTION`] of the run) at every step, continuing `saved` if given,
    /// or from scratch if the window has not started yet.
    fn follow_phases(&mut self, saved: Option<PhaseTracker>) {
        let rod = &self.model.rod;
        if !rod.polyline().is_closed() {
            return;
        }
        let end = self.total_steps() as f64 * self.scenario.time.dt;
        let from = end * (1.0 - LIMIT_CYCLE_FRACTION);
        self.phases = saved.or_else(|| (rod.time <= from).then(|| PhaseTracker::new(from)));
        let basis = ModeBasis::new(rod.positions.len());
        self.modes = Some((basis, vec![Complex64::new(0.0, 0.0); MODES.count()]));
    }

    /// Takes the modes' phases after a step, in the limit-cycle window.
    fn observe_phases(&mut self) {
        let rod = &self.model.rod;
        if let (Some(tracker), Some((basis, modes))) = (&mut self.phases, &mut self.modes)
            && rod.time >= tracker.from()
        {
            basis.modes_into(&rod.positions, &rod.rest.voronoi, rod.rest.length(), modes);
            tracker.observe(rod.time, modes);
        }
    }

    /// The tension of every edge over the last step (see [`Integrator::edge_tensions`]).
    pub fn edge_tensions(&self) -> Vec<f64> {
        self.integrator.edge_tensions(self.model.rod.polyline())
    }

    /// A periodic filament's axial tension `Λ` (force; < 0 compressing): the applied one
    /// of a free period, or the force holding a held period over the last step (NaN
    /// before the first; see [`Integrator::held_period_tension`]). `None` for rings and
    /// lines.
    pub fn axial_tension(&self) -> Option<f64> {
        self.model.rod.polyline().period_index()?;
        self.integrator
            .held_period_tension()
            .or_else(|| self.model.parameter("tension"))
    }

    /// The stored energies and the powers at the current state: the powers averaged
    /// over the last step (its work over its length, the midpoint quadrature the energy
    /// budget integrates), or before the first step those of the current state.
    pub fn energy_budget(&self) -> EnergyBudget {
        match self.last_step {
            Some((work, dt)) => EnergyBudget {
                kinetic: self.model.rod.kinetic_energy(),
                potential: self.model.potential_energy(),
                active_power: work.active / dt,
                dissipation: work.dissipated / dt,
            },
            None => self.model.energy_budget(),
        }
    }

    /// The energy budget's residual `E − E₀ − W` at the current state: the stored
    /// energy's change less the energy supplied ([`Work::net`], each step's midpoint
    /// quadrature). It closes at the scheme's order, O(dt²).
    pub fn budget_error(&self) -> f64 {
        self.energy_budget().total() - self.initial.energy - self.stats.work.net()
    }

    /// Total number of steps of the scenario.
    pub fn total_steps(&self) -> u64 {
        self.scenario.steps()
    }

    /// Runs to the end (or the first failure), calling the observer at output times and
    /// checkpoints, and `progress(step)` after every step.
    pub fn run(&mut self, observer: &mut dyn Observer, mut progress: impl FnMut(u64)) -> RunStatus {
        self.run_until(observer, |step| {
            progress(step);
            ControlFlow::Continue(())
        })
    }

    /// [`run`](Self::run), with `control(step)` after every step deciding whether to go
    /// on: on `Break` the run returns [`RunStatus::Stopped`] with the state as it is
    /// (no extra output or checkpoint), and a later `run` or `run_until` continues it
    /// bit for bit as if it had not stopped. A caller stops on a cancellation flag (an
    /// interrupt), a wall-clock budget or a condition on the state.
    pub fn run_until(
        &mut self,
        observer: &mut dyn Observer,
        mut control: impl FnMut(u64) -> ControlFlow<()>,
    ) -> RunStatus {
        let total = self.total_steps();
        let every = self.scenario.output_every();
        let checkpoint_every = every * self.scenario.output.checkpoint_every;
        let dt = self.scenario.time.dt;
        let write_failed =
            |e: std::io::Error| RunStatus::Failed(format!("writing outputs failed: {e}"));
        if self.steps_taken == 0 && !self.resumed {
            if let Err(e) = observer
                .observe(self)
                .and_then(|()| observer.checkpoint(self))
            {
                return write_failed(e);
            }
            self.integrator.invalidate();
        }
        let mut status = RunStatus::Completed;
        while self.steps_taken < total {
            if let Err(e) = self.apply_protocol(dt) {
                status = self.failure(e);
                break;
            }
            let clock = Instant::now();
            let result = self.integrator.step(&mut self.model, dt);
            self.stats.wall_seconds += clock.elapsed().as_secs_f64();
            match result {
                Ok(info) => {
                    self.steps_taken += 1;
                    self.stats.max_edge_error = self.stats.max_edge_error.max(info.edge_error);
                    self.stats.newton_iterations += info.iterations as u64;
                    self.stats.factorizations += info.factorizations as u64;
                    self.stats.split_steps += u64::from(info.substeps > 1);
                    self.stats.work = self.stats.work + info.work;
                    self.last_step = Some((info.work, dt));
                    self.observe_phases();
                }
                Err(e) => {
                    status = self.failure(e);
                    break;
                }
            }
            let last = self.steps_taken == total;
            let mut written = Ok(());
            if self.steps_taken.is_multiple_of(every) || last {
                written = observer.observe(self);
            }
            if written.is_ok() && (self.steps_taken.is_multiple_of(checkpoint_every) || last) {
                written = observer.checkpoint(self);
                // A resumed run starts without a factorisation; so does this one, so that
                // both follow the same arithmetic from here.
                self.integrator.invalidate();
            }
            if let Err(e) = written {
                status = write_failed(e);
                break;
            }
            if control(self.steps_taken).is_break() && self.steps_taken < total {
                status = RunStatus::Stopped(self.steps_taken);
                break;
            }
        }
        status
    }

    fn failure(&self, e: StepError) -> RunStatus {
        RunStatus::Failed(format!(
            "step {} (t = {:.6}) failed: {e}",
            self.steps_taken + 1,
            self.model.rod.time
        ))
    }

    /// Applies the protocol's parameter values for the next step. The integrator keeps
    /// its factorisation (the Newton iteration refreshes it if the change matters) unless
    /// the change alters its structure, in which case it is rebuilt.
    fn apply_protocol(&mut self, dt: f64) -> Result<(), StepError> {
        let model = &self.model;
        let changes = self.protocol.changes(model.rod.time, dt, |name| {
            model.parameter(name).unwrap_or(0.0)
        });
        let mut changed = false;
        for (name, value) in changes {
            changed |= self.change_parameter(&name, value);
        }
        if changed && !self.integrator.fits(&self.model) {
            self.integrator = Integrator::new(&self.model, integrator_params(&self.scenario))?;
        }
        Ok(())
    }

    /// Sets a force's parameter between steps, as a protocol's `set` does: refused unless
    /// a force of the model owns it and the value is in its declared range; the change
    /// of a conservative force's energy at fixed shape is booked as work done on the rod.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), ScenarioError> {
        crate::forces::parameters::declared(&self.model.forces, name)
            .and_then(|p| p.check(name, value))
            .map_err(ScenarioError)?;
        if self.change_parameter(name, value) && !self.integrator.fits(&self.model) {
            self.integrator = Integrator::new(&self.model, integrator_params(&self.scenario))
                .map_err(|e| ScenarioError(format!("{name} = {value}: {e}")))?;
        }
        Ok(())
    }

    /// Sets a parameter, booking a conservative force's energy change at fixed shape as
    /// work; whether it changed.
    fn change_parameter(&mut self, name: &str, value: f64) -> bool {
        if self.model.parameter(name) == Some(value) {
            return false;
        }
        // A conservative force's new parameter changes the stored energy at fixed
        // shape: work done on the rod from outside.
        let conservative = self
            .model
            .forces
            .iter()
            .any(|f| f.kind() == ForceKind::Conservative && f.parameter(name).is_some());
        let before = conservative.then(|| self.model.potential_energy());
        self.model.set_parameter(name, value);
        if let Some(before) = before {
            self.stats.work.parameters += self.model.potential_energy() - before;
        }
        true
    }
}

fn integrator_params(s: &Scenario) -> IntegratorParams {
    IntegratorParams {
        tolerance: s.solver.tolerance,
        max_iterations: s.solver.max_iterations,
        max_splits: s.solver.max_splits,
        reuse: s.solver.reuse,
        predictor: s.solver.predictor,
        limit_corrections: s.solver.limit_corrections,
    }
}

/// Every parameter a scenario's protocol changes is owned by a force of `model`, and the
/// values are in the range that force declares.
fn check_protocol(scenario: &Scenario, model: &Model) -> Result<(), ScenarioError> {
    for (k, step) in scenario.protocol.iter().enumerate() {
        for (name, value) in step.set.iter().chain(&step.ramp) {
            crate::forces::parameters::declared(&model.forces, name)
                .and_then(|p| p.check(name, *value))
                .map_err(|e| ScenarioError(format!("protocol[{k}]: {e}")))?;
        }
    }
    Ok(())
}
