//! Isotropic substrate friction as Rayleigh dissipation.
//!
//! `R = Σ_i (β/2) |v_i|² ℓ̄_i`, so `F_i = −β ℓ̄_i v_i`.

use super::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState};
use crate::{Mat2, Vec2};

/// Friction with the substrate (or ambient medium).
#[derive(Clone, Debug, PartialEq)]
pub struct SubstrateFriction {
    /// Friction coefficient `β` (force·time/length²). Default 0.
    pub beta: f64,
}

impl Force for SubstrateFriction {
    fn name(&self) -> &'static str {
        "substrate friction"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Dissipative
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        for ((f, v), l) in out
            .iter_mut()
            .zip(state.velocities)
            .zip(&state.rest.voronoi)
        {
            *f -= v * (self.beta * l);
        }
    }

    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        for (i, l) in state.rest.voronoi.iter().enumerate() {
            jac.add(i, i, Mat2::identity() * (-scale.velocity * self.beta * l));
        }
    }

    fn damps_rigid_motion(&self) -> bool {
        self.beta > 0.0
    }

    fn parameter(&self, name: &str) -> Option<f64> {
        (name == "friction").then_some(self.beta)
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> bool {
        if name == "friction" {
            self.beta = value;
            return true;
        }
        false
    }
}
