//! The model: the rod, the forces acting on it and how its vertices are held — what
//! the integrator steps — with its energies, powers and conservation laws.

mod builder;

pub use builder::{Contact, ModelBuilder};

use crate::constraints::{EdgeLengths, ProjectionScratch, Support};
use crate::ddg::CurveGeometry;
use crate::forces::{Force, RodState, powers};
use crate::rod::Rod;
use crate::{Mat2, Vec2};

/// Everything that is integrated: the rod, the forces acting on it, its boundary.
#[derive(Debug)]
pub struct Model {
    /// The rod's state.
    pub rod: Rod,
    /// The force models (elastic, nonreciprocal, viscous, friction, pressure, …).
    pub forces: Vec<Box<dyn Force>>,
    /// How each vertex is held (all free for a ring); see [`crate::constraints::Boundary::supports`].
    pub supports: Vec<Support>,
}

/// The energy budget of a state: stored energies and the power flowing in and out.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyBudget {
    /// Kinetic energy `½ Σ m_i |v_i|²`.
    pub kinetic: f64,
    /// Sum of the conservative energies (bending, pressure, …).
    pub potential: f64,
    /// Power injected by active forces, `P = F_active · v`.
    pub active_power: f64,
    /// Power dissipated, `2R = −F_dissipative · v ≥ 0`.
    pub dissipation: f64,
}

impl EnergyBudget {
    /// Total stored energy `T + V`.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential
    }
}

impl Model {
    /// The geometry of the current configuration.
    pub fn geometry(&self) -> CurveGeometry {
        let mut g = self.rod.rest.geometry_at(self.rod.time);
        g.update(&self.rod.positions, &self.rod.rest.voronoi);
        g
    }

    /// Energies and powers at the current state.
    ///
    /// The kinetic energy is that of the velocities the scheme carries from step to step,
    /// the energy it conserves; their alternating component across the constraints (see
    /// [`tangential_velocities`](Self::tangential_velocities)) is part of it. The powers
    /// are those of the tangential velocities, the motion.
    pub fn energy_budget(&self) -> EnergyBudget {
        let velocities = self.tangential_velocities();
        let geometry = self.geometry();
        let state = RodState {
            rest: &self.rod.rest,
            positions: &self.rod.positions,
            velocities: &velocities,
            geometry: &geometry,
            time: self.rod.time,
        };
        let powers = powers(&self.forces, &state, &mut Vec::new());
        EnergyBudget {
            kinetic: self.rod.kinetic_energy(),
            potential: self.potential_energy(),
            active_power: powers.active,
            dissipation: powers.dissipation,
        }
    }

    /// The rod's current state for evaluating forces, with `geometry` (that of its
    /// positions, [`geometry`](Self::geometry)).
    pub fn state<'a>(&'a self, geometry: &'a CurveGeometry) -> RodState<'a> {
        RodState {
            rest: &self.rod.rest,
            positions: &self.rod.positions,
            velocities: &self.rod.velocities,
            geometry,
            time: self.rod.time,
        }
    }

    /// The sum of the conservative forces' energies (bending, pressure, contact, fields,
    /// loads) at the current configuration.
    pub fn potential_energy(&self) -> f64 {
        let geometry = self.geometry();
        crate::forces::potential_energy(&self.forces, &self.state(&geometry))
    }

    /// The velocities without their component across the edge constraints: `v`
    /// projected onto `G(x) v = 0` in the metric of the inverse masses (held directions
    /// keep their prescribed values), in O(N).
    ///
    /// The implicit midpoint rule carries, from step to step, a component of the
    /// velocities across the constraints that alternates in sign (see
    /// [`crate::integrator::Integrator`]): of order `h²` in smooth motion, of the size of
    /// the jump when a held vertex is set moving abruptly. It is not motion — the positions move with the midpoint velocity,
    /// which meets the constraints exactly — and has no momentum or angular momentum,
    /// but it holds energy, which the scheme conserves with the rest.
    pub fn tangential_velocities(&self) -> Vec<Vec2> {
        let rod = &self.rod;
        let mut v = rod.velocities.clone();
        if rod.density == 0.0 {
            return v;
        }
        let fixed: Vec<usize> = (0..v.len())
            .filter(|&i| matches!(self.supports[i], Support::Fixed { .. }))
            .collect();
        let constraints = EdgeLengths::new(&rod.rest, &fixed);
        let inverse_mass: Vec<Mat2> = (0..v.len())
            .map(|i| self.supports[i].inverse_mass(rod.mass(i)))
            .collect();
        constraints.project_velocities(
            &rod.positions,
            &inverse_mass[..],
            &mut v,
            &mut ProjectionScratch::default(),
        );
        v
    }

    /// Why the rod's momentum and angular momentum are not conserved, if they are not:
    /// a held vertex, friction with a substrate, or an external field or load (every
    /// internal force and constraint force is force- and torque-free); a periodic
    /// filament's angular momentum is not (its period fixes a direction), but its
    /// momentum may be. `None` if both are conserved.
    pub fn momentum_loss(&self) -> Option<String> {
        let mut causes = self.momentum_causes();
        if self.rod.polyline().is_periodic() {
            causes.push(if causes.is_empty() {
                "angular momentum, by periodicity (momentum is)"
            } else {
                "periodicity"
            });
        }
        (!causes.is_empty()).then(|| format!("not conserved: {}", causes.join(", ")))
    }

    /// Whether the rod's momentum is conserved (see [`momentum_loss`](Self::momentum_loss)).
    pub fn conserves_momentum(&self) -> bool {
        self.momentum_causes().is_empty()
    }

    /// What takes momentum out of the rod (or puts it in).
    fn momentum_causes(&self) -> Vec<&'static str> {
        let mut causes = Vec::new();
        let polyline = self.rod.polyline();
        if self.supports[..polyline.vertices]
            .iter()
            .any(|s| *s != Support::Free)
        {
            causes.push("held vertices");
        }
        let friction = ["friction_tangential", "friction_normal"]
            .iter()
            .any(|name| self.parameter(name).is_some_and(|beta| beta > 0.0));
        if friction {
            causes.push("friction");
        }
        if self.forces.iter().any(|f| f.exerts_net_load()) {
            causes.push("external loads");
        }
        if self.rod.density == 0.0 {
            causes.push("no inertia");
        }
        causes
    }

    /// The value of a named parameter (from the first force that owns it).
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.forces.iter().find_map(|f| f.parameter(name))
    }

    /// Sets a named parameter on every force that owns it; returns whether any did.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> bool {
        let mut found = false;
        for force in &mut self.forces {
            found |= force.set_parameter(name, value);
        }
        found
    }
}
