//! The workloads that `oddrod bench` and the criterion benchmarks (`cargo bench`) time,
//! defined once so that both measure the same thing.

use crate::scenario::{Scenario, ScenarioError};

/// Time step of the step-cost workload.
pub const STEP_COST_DT: f64 = 0.01;

/// The step-cost workload as scenario text: a ring (r = 1, ζ = 2, β = 0, no friction)
/// with `vertices` vertices, released from rest with a large m = 2 wave (amplitude 0.3)
/// and run for `steps` steps of [`STEP_COST_DT`] — a nonlinear transient, so steps need
/// several Newton iterations and some refactorisations.
pub fn step_cost_text(vertices: usize, steps: usize) -> String {
    format!(
        "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = {vertices}\n\
         perturbation = [{{ mode = 2, amplitude = 0.3 }}]\n[material]\nzeta = 2.0\n\
         [time]\ndt = {STEP_COST_DT}\nduration = {duration}\noutput_interval = {duration}\n\
         [output]\nframes = false\nplots = false\n",
        duration = steps as f64 * STEP_COST_DT,
    )
}

/// The step-cost workload (see [`step_cost_text`]).
pub fn step_cost_scenario(vertices: usize, steps: usize) -> Result<Scenario, ScenarioError> {
    Scenario::parse(&step_cost_text(vertices, steps), &[])
}
