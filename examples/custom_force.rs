//! A force written outside the crate: a travelling, patterned substrate that pulls a
//! filament sideways, `f = F₀ sin(k x − ω t) ŷ` per unit length.
//!
//! It shows the three things a new force needs: `add_force` (enough to run, with the
//! finite-difference Jacobian as the default), its analytic Jacobian checked against
//! finite differences, and the time of the state, which the integrator sets to each
//! step's midpoint. The filament (free, on isotropic friction) is then stepped in a loop:
//! the pattern bends it into a wave that travels with it, at ω/k, and the table follows
//! the wave's amplitude and the filament's length (exact).
//!
//!     cargo run --release --example custom_force [-- OUT.csv]

use oddrod::forces::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState, check_jacobian};
use oddrod::integrator::{Integrator, IntegratorParams};
use oddrod::scenario::{Scenario, build};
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
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "custom_force.csv".into());
    let scenario = Scenario::parse(
        "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 64\n\
         [material]\nzeta = 0.5\n[environment]\nfriction = 2.0\n\
         [time]\ndt = 0.005\nduration = 10\noutput_interval = 0.1\n",
        &[],
    )
    .expect("scenario");
    let mut model = build(&scenario).expect("model");
    let traction = TravellingTraction {
        strength: 2.0,
        wavenumber: 2.0 * std::f64::consts::PI,
        frequency: 4.0,
    };

    // Check the analytic Jacobian at a bent, moving state (here: the start, at t = 0.3).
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

    model.forces.push(Box::new(traction));
    let mut integrator = Integrator::new(&model, IntegratorParams::default()).expect("integrator");
    let mut csv = String::from("t,amplitude,centroid_y,length_change\n");
    // Half the transverse extent of the shape about its centre of mass.
    let amplitude = |positions: &[Vec2]| {
        let (lo, hi) = positions
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.y), hi.max(p.y))
            });
        0.5 * (hi - lo)
    };
    let length = model.rod.length();
    let dt = scenario.time.dt;
    for step in 0..=scenario.steps() {
        if step % 20 == 0 {
            let c = model.rod.centroid();
            csv.push_str(&format!(
                "{},{},{},{:e}\n",
                model.rod.time,
                amplitude(&model.rod.positions),
                c.y,
                model.rod.length() / length - 1.0
            ));
        }
        if step < scenario.steps() {
            integrator.step(&mut model, dt).expect("step");
        }
    }
    std::fs::write(&out, csv).expect("write the table");
    println!(
        "after t = {:.1}: wave amplitude {:.4}, length changed by {:.1e}; wrote {out}",
        model.rod.time,
        amplitude(&model.rod.positions),
        model.rod.length() / length - 1.0
    );
}
