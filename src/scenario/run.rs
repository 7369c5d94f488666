//! Running a scenario: stepping, protocol changes, and observers that record output.

use std::time::Instant;

use super::{Protocol, Scenario, ScenarioError, build};
use crate::Vec2;
use crate::integrator::{Integrator, IntegratorParams, Model, StepError};

/// Something that records the state at output times (series rows, frames, …).
pub trait Observer {
    /// Called at `t = 0`, every `output_interval`, and after the last step.
    fn observe(&mut self, sim: &Simulation);
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum RunStatus {
    /// Every step was taken.
    Completed,
    /// A step failed; the message says why and when.
    Failed(String),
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
    /// Largest relative edge-length error seen after any step.
    pub max_edge_error: f64,
    /// Newton iterations, summed over steps.
    pub newton_iterations: u64,
    /// Factorisations of the Newton matrix, summed over steps.
    pub factorizations: u64,
    /// Wall-clock seconds spent in steps (output excluded).
    pub wall_seconds: f64,
    /// Initial total length, momentum and angular momentum (for drift diagnostics).
    pub initial: Invariants,
}

/// Quantities a run should conserve (some only without friction).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Invariants {
    /// Total length `Σ ℓ_k`.
    pub length: f64,
    /// Linear momentum.
    pub momentum: Vec2,
    /// Angular momentum about the origin.
    pub angular_momentum: f64,
}

impl Invariants {
    /// The invariants of a model's current state.
    pub fn of(model: &Model) -> Self {
        Self {
            length: model.rod.length(),
            momentum: model.rod.momentum(),
            angular_momentum: model.rod.angular_momentum(),
        }
    }
}

impl Simulation {
    /// Builds the model and integrator of a validated scenario.
    pub fn new(scenario: Scenario) -> Result<Self, ScenarioError> {
        let model = build(&scenario)?;
        let integrator = Integrator::new(&model, integrator_params(&scenario))
            .map_err(|e| ScenarioError(e.to_string()))?;
        let protocol = Protocol::new(&scenario.protocol);
        let initial = Invariants::of(&model);
        Ok(Self {
            scenario,
            model,
            integrator,
            protocol,
            steps_taken: 0,
            max_edge_error: 0.0,
            newton_iterations: 0,
            factorizations: 0,
            wall_seconds: 0.0,
            initial,
        })
    }

    /// Total number of steps of the scenario.
    pub fn total_steps(&self) -> u64 {
        self.scenario.steps()
    }

    /// Runs to the end (or the first failure), calling `observer` at output times and
    /// `progress(step)` after every step.
    pub fn run(&mut self, observer: &mut dyn Observer, mut progress: impl FnMut(u64)) -> RunStatus {
        let total = self.total_steps();
        let every = self.scenario.output_every();
        let dt = self.scenario.time.dt;
        if self.steps_taken == 0 {
            observer.observe(self);
        }
        let mut status = RunStatus::Completed;
        while self.steps_taken < total {
            if let Err(e) = self.apply_protocol(dt) {
                status = self.failure(e);
                break;
            }
            let clock = Instant::now();
            let result = self.integrator.step(&mut self.model, dt);
            self.wall_seconds += clock.elapsed().as_secs_f64();
            match result {
                Ok(info) => {
                    self.steps_taken += 1;
                    self.max_edge_error = self.max_edge_error.max(info.edge_error);
                    self.newton_iterations += info.iterations as u64;
                    self.factorizations += info.factorizations as u64;
                }
                Err(e) => {
                    status = self.failure(e);
                    break;
                }
            }
            if self.steps_taken.is_multiple_of(every) || self.steps_taken == total {
                observer.observe(self);
            }
            progress(self.steps_taken);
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

    /// Applies protocol steps that are due before the next step. A change rebuilds the
    /// integrator: parameters such as friction decide its structure (the overdamped gauge).
    fn apply_protocol(&mut self, dt: f64) -> Result<(), StepError> {
        let due = self.protocol.due(self.model.rod.time, dt);
        if due.is_empty() {
            return Ok(());
        }
        for step in &due {
            for (name, value) in &step.set {
                self.model.set_parameter(name, *value);
            }
        }
        self.integrator = Integrator::new(&self.model, integrator_params(&self.scenario))?;
        Ok(())
    }
}

fn integrator_params(s: &Scenario) -> IntegratorParams {
    IntegratorParams {
        tolerance: s.solver.tolerance,
        max_iterations: s.solver.max_iterations,
        ..Default::default()
    }
}
