//! Elastic bending with spontaneous curvature.
//!
//! `E = Σ_i (A/2) (κ_i − κ₀)² ℓ̄_i`, moment `M_i = A (κ_i − κ₀)`, force `F = −∇E`.

use super::moment::{
    add_moment_curvature, add_moment_force, add_moment_gradient, curvature_gradient_pairs,
};
use super::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState};
use crate::Vec2;

/// Kirchhoff bending elasticity.
#[derive(Clone, Debug, PartialEq)]
pub struct ElasticBending {
    /// Bending rigidity `A` (energy·length). Default 1.
    pub rigidity: f64,
    /// Spontaneous curvature `κ₀` (1/length), paper's sign. Default 0. On a ring it only
    /// shifts the energy by a constant (`Σ κ_i ℓ̄_i = −2π`) and the tension by `−A κ₀²/2`.
    pub spontaneous_curvature: f64,
}

impl ElasticBending {
    fn moment(&self, state: &RodState<'_>, i: usize) -> f64 {
        self.rigidity * (state.geometry.curvature[i] - self.spontaneous_curvature)
    }
}

impl Force for ElasticBending {
    fn name(&self) -> &'static str {
        "elastic bending"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Conservative
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        add_moment_force(state, |i| self.moment(state, i), out);
    }

    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        for i in state.rest.polyline.hinges() {
            let dm = curvature_gradient_pairs(state, i).map(|(v, g)| (v, g * self.rigidity));
            add_moment_gradient(state, i, scale.position, &dm, jac);
            add_moment_curvature(state, i, scale.position * self.moment(state, i), jac);
        }
    }

    fn energy(&self, state: &RodState<'_>) -> Option<f64> {
        let e = state
            .rest
            .polyline
            .hinges()
            .map(|i| {
                let d = state.geometry.curvature[i] - self.spontaneous_curvature;
                0.5 * self.rigidity * d * d * state.rest.voronoi[i]
            })
            .sum();
        Some(e)
    }

    fn parameter(&self, name: &str) -> Option<f64> {
        match name {
            "bending" => Some(self.rigidity),
            "kappa0" => Some(self.spontaneous_curvature),
            _ => None,
        }
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> bool {
        match name {
            "bending" => self.rigidity = value,
            "kappa0" => self.spontaneous_curvature = value,
            _ => return false,
        }
        true
    }
}
