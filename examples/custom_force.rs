//! A force written outside the crate: a travelling, patterned substrate that pulls a
//! filament sideways, `f = F₀ sin(k x − ω t) ŷ` per unit length.
//!
//! It shows the three things a new force needs: `add_force` (enough to run, with the
//! finite-difference Jacobian as the default), its analytic Jacobian checked against
//! finite differences, and the time of the state, which the integrator sets to each
//! step's midpoint. The model extended with it runs as a simulation with the scenario's
//! outputs (series, frames, plots, checkpoints), and the scenario's protocol ramps the
//! force's own parameter (`traction`) down over the second half. A pattern one
//! wavelength long exerts a torque that turns with it, so the filament (free, on
//! isotropic friction) rocks about its middle at the pattern's frequency, bending
//! slightly, its length exact.
//!
//!     cargo run --release --example custom_force [-- OUT_DIR]     (default runs/custom_force)

use oddrod::forces::{
    Force, ForceKind, JacobianBlocks, JacobianScale, Parameter, Range, RodState, check_jacobian,
};
use oddrod::output::RunFiles;
use oddrod::output::run_dir::{self, RunLock};
use oddrod::output::run_files::run_outputs;
use oddrod::scenario::{Scenario, Simulation, build};
use oddrod::{Mat2, Vec2};

/// `f = F₀ sin(k x − ω t) ŷ` (force per length) on each vertex's Voronoi length.
#[derive(Debug)]
pub struct TravellingTraction {
    /// `F₀` (force/length).
    pub strength: f64,
    /// `k` (1/length).
    pub wavenumber: f64,
    /// `ω` (1/time).
    pub frequency: f64,
}

/// The traction's one parameter, `F₀`.
const TRACTION_PARAMETERS: &[Parameter] =
    &[Parameter::new("traction", "force/length", Range::Finite)];

impl TravellingTraction {
    /// The pattern's phase `k x − ω t` at a point and time.
    pub fn phase(&self, x: Vec2, t: f64) -> f64 {
        self.wavenumber * x.x - self.frequency * t
    }
}

impl Force for TravellingTraction {
    fn name(&self) -> &'static str {
        "travelling traction"
    }

    /// It does work on the filament: active.
    fn kind(&self) -> ForceKind {
        ForceKind::Active
    }

    /// It has a net force (an overdamped filament needs friction to carry it).
    fn exerts_net_load(&self) -> bool {
        true
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        for (i, (o, x)) in out.iter_mut().zip(state.positions).enumerate() {
            o.y += self.strength * self.phase(*x, state.time).sin() * state.rest.voronoi[i];
        }
    }

    /// `traction` (F₀) may be set and ramped by a scenario's protocol, and checkpoints
    /// save it.
    fn parameters(&self) -> &'static [Parameter] {
        TRACTION_PARAMETERS
    }

    fn parameter(&self, name: &str) -> Option<f64> {
        (name == "traction").then_some(self.strength)
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> bool {
        if name == "traction" {
            self.strength = value;
        }
        name == "traction"
    }

    /// `∂f_y/∂x = F₀ k cos(k x − ω t) ℓ̄` on the diagonal; no velocity dependence.
    /// (Leaving this out runs too, on finite differences, at O(N) force evaluations per
    /// Jacobian.)
    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        for (i, x) in state.positions.iter().enumerate() {
            let d = self.strength * self.wavenumber * self.phase(*x, state.time).cos();
            jac.add(
                i,
                i,
                Mat2::new(0.0, 0.0, d * state.rest.voronoi[i], 0.0) * scale.position,
            );
        }
    }
}

pub fn main() {
    let out = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "runs/custom_force".into()),
    );
    let scenario = Scenario::parse(
        "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 64\n\
         [material]\nzeta = 0.5\n[environment]\nfriction = 2.0\n\
         [time]\ndt = 0.005\nduration = 10\noutput_interval = 0.05\n\
         [[protocol]]\nat = 5.0\nuntil = 10.0\nramp = { traction = 0.0 }\n",
        &[],
    )
    .expect("scenario");
    let mut model = build(&scenario).expect("model");
    let traction = TravellingTraction {
        strength: 2.0,
        wavenumber: 2.0 * std::f64::consts::PI,
        frequency: 4.0,
    };

    // Check the analytic Jacobian at a moving state (the start, at t = 0.3).
    let geometry = model.geometry();
    let velocities = vec![Vec2::new(0.1, -0.2); model.rod.positions.len()];
    let state = RodState {
        rest: &model.rod.rest,
        positions: &model.rod.positions,
        velocities: &velocities,
        geometry: &geometry,
        time: 0.3,
    };
    let check = check_jacobian(&traction, &state);
    println!(
        "Jacobian against finite differences: ∂F/∂x {:.1e}, ∂F/∂v {:.1e}",
        check.position, check.velocity
    );
    assert!(check.position < 1e-6, "the analytic Jacobian is wrong");

    // Run the extended model with the scenario's outputs, checkpoints included, into a
    // run directory of its own (an earlier run's files there are replaced, nothing else).
    model.forces.push(Box::new(traction));
    let mut sim = Simulation::with_model(scenario, model).expect("simulation");
    std::fs::create_dir_all(&out).expect("output directory");
    let _lock = RunLock::acquire(&out).expect("the directory is free");
    run_dir::replace_run(&out, &run_outputs(&sim.scenario.output)).expect("replaceable");
    let mut files = RunFiles::create(&out, &sim).expect("run files");
    let status = sim.run(&mut files, |_| {});
    let summary = files.finish(&sim, &status).expect("outputs");
    println!(
        "{}: t = {:.1}, length changed by {:.1e}, active power injected {:.3}; outputs in {}",
        summary.status,
        summary.time,
        summary.relative_length_change,
        sim.stats.work.active,
        out.display()
    );
}
