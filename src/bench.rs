//! The workloads that `oddrod bench` and the criterion benchmarks (`cargo bench`) time,
//! defined once so that both measure the same thing.

use crate::scenario::{Scenario, ScenarioError};
use crate::shapes::Perturbation;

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

/// The periodic step-cost workload as scenario text: a periodic filament of the step-cost
/// ring's length (2π per period, ζ = 2, β = Λ₀ = 0) with `vertices` vertices, released
/// from rest with a large k = 2 wave (amplitude 0.3) and run for `steps` steps of
/// [`STEP_COST_DT`] — the same transient along a line, to compare a periodic step's cost
/// with a ring's.
pub fn periodic_step_cost_text(vertices: usize, steps: usize) -> String {
    periodic_workload(vertices, steps, "")
}

/// The periodic step-cost workload (see [`periodic_step_cost_text`]).
pub fn periodic_step_cost_scenario(
    vertices: usize,
    steps: usize,
) -> Result<Scenario, ScenarioError> {
    Scenario::parse(&periodic_step_cost_text(vertices, steps), &[])
}

/// The periodic step-cost workload with its period held (strain control) at the one it
/// starts with, as scenario text: the same start, without the free period's inertia.
pub fn held_period_step_cost_text(vertices: usize, steps: usize) -> String {
    let wave = Perturbation {
        mode: PERIODIC_WAVE.0,
        amplitude: PERIODIC_WAVE.1,
        phase: 0.0,
    };
    let start = crate::shapes::periodic(std::f64::consts::TAU, vertices, &[wave]);
    let period = start.map_or(f64::NAN, |x| x[vertices].x);
    periodic_workload(vertices, steps, &format!("period = {period}\n"))
}

/// The held-period step-cost workload (see [`held_period_step_cost_text`]).
pub fn held_period_step_cost_scenario(
    vertices: usize,
    steps: usize,
) -> Result<Scenario, ScenarioError> {
    Scenario::parse(&held_period_step_cost_text(vertices, steps), &[])
}

/// The periodic workloads' wave: mode and amplitude.
const PERIODIC_WAVE: (u32, f64) = (2, 0.3);

/// The periodic workload's text, with `held` (a `period = …` line, or nothing) in its
/// filament table.
fn periodic_workload(vertices: usize, steps: usize, held: &str) -> String {
    format!(
        "[filament]\nshape = \"periodic\"\nlength = {length}\nvertices = {vertices}\n{held}\
         perturbation = [{{ mode = {mode}, amplitude = {amplitude} }}]\n[material]\nzeta = 2.0\n\
         [time]\ndt = {STEP_COST_DT}\nduration = {duration}\noutput_interval = {duration}\n\
         [output]\nframes = false\nplots = false\n",
        length = std::f64::consts::TAU,
        duration = steps as f64 * STEP_COST_DT,
        mode = PERIODIC_WAVE.0,
        amplitude = PERIODIC_WAVE.1,
    )
}

/// Time step of the near-linear workload.
pub const NEAR_LINEAR_DT: f64 = 1e-3;

/// Vertices of the near-linear workload.
pub const NEAR_LINEAR_VERTICES: usize = 128;

/// The near-linear workload as scenario text: the set-up example's ring (r = 1, 128
/// vertices, ζ = 1.5 just above the Hopf threshold 3/√5, small m = 2 seed) stepped
/// `steps` times at [`NEAR_LINEAR_DT`]. Perturbations stay small for the first ~10⁴
/// steps, so the Newton iteration reuses one factorisation for hundreds of steps — the
/// cheapest steps oddrod takes.
pub fn near_linear_text(steps: usize) -> String {
    format!(
        "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = {NEAR_LINEAR_VERTICES}\n\
         perturbation = [{{ mode = 2, amplitude = 1e-3 }}]\n[material]\nzeta = 1.5\n\
         [time]\ndt = {NEAR_LINEAR_DT}\nduration = {duration}\noutput_interval = {duration}\n\
         [output]\nframes = false\nplots = false\n",
        duration = steps as f64 * NEAR_LINEAR_DT,
    )
}

/// Vertices of each ring of the many-rings workload.
pub const BOX_RING_VERTICES: usize = 64;

/// Time step of the many-rings workload.
pub const BOX_DT: f64 = 0.002;

/// The many-rings workload as scenario text: `rings` rings (radius 0.25,
/// [`BOX_RING_VERTICES`] vertices, bending viscosity 0.1, no activity) on a square grid
/// 0.06 apart, in a box of three walls 0.06 from the outer rings, falling under gravity
/// (g = 10, light substrate drag β = 0.1) for `steps` steps of [`BOX_DT`]: the bottom row
/// lands on the floor and the rows above on it, with contact between neighbours (of
/// thickness 0.05) from about the 50th step.
pub fn rings_in_a_box_text(rings: usize, steps: usize) -> String {
    let side = (rings as f64).sqrt().ceil() as usize;
    let (radius, pitch, gap) = (0.25, 0.56, 0.06);
    let mut filaments = String::new();
    for k in 0..rings {
        let (column, row) = (k % side, k / side);
        filaments += &format!(
            "[[filament]]\nshape = \"ring\"\nradius = {radius}\nvertices = {BOX_RING_VERTICES}\n\
             position = [{}, {}]\n",
            pitch * column as f64,
            pitch * row as f64
        );
    }
    let (left, right) = (-radius - gap, pitch * (side - 1) as f64 + radius + gap);
    format!(
        "{filaments}[material]\nviscosity = 0.1\n\
         [environment]\nfield = [0.0, -10.0]\nfriction = 0.1\ncontact = {{ thickness = 0.05 }}\n\
         [[obstacle]]\nshape = \"wall\"\npoint = [0.0, {floor}]\nnormal = [0.0, 1.0]\n\
         [[obstacle]]\nshape = \"wall\"\npoint = [{left}, 0.0]\nnormal = [1.0, 0.0]\n\
         [[obstacle]]\nshape = \"wall\"\npoint = [{right}, 0.0]\nnormal = [-1.0, 0.0]\n\
         [time]\ndt = {BOX_DT}\nduration = {duration}\noutput_interval = {duration}\n\
         [output]\nframes = false\nplots = false\n",
        floor = -radius - gap,
        duration = steps as f64 * BOX_DT,
    )
}
