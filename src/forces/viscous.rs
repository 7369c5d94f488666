//! Bending viscosity as Rayleigh dissipation.
//!
//! `R = Σ_i (η/2) κ̇_i² ℓ̄_i` with `κ̇_i = ∇κ_i · v`, moment `M_i = η κ̇_i`, so
//! `F = −C v` with the banded, positive-semidefinite `C = η Σ_i ℓ̄_i ∇κ_i ∇κ_iᵀ`, which
//! vanishes on rigid motions.

use super::moment::{
    add_moment_curvature, add_moment_force, add_moment_gradient, curvature_gradient_pairs,
    hinge_vertices,
};
use super::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState};
use crate::Vec2;

/// Internal bending viscosity.
#[derive(Clone, Debug, PartialEq)]
pub struct BendingViscosity {
    /// Bending viscosity `η` (energy·length·time). Default 1.
    pub eta: f64,
}

impl Force for BendingViscosity {
    fn name(&self) -> &'static str {
        "bending viscosity"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Dissipative
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        let g = state.geometry;
        add_moment_force(
            state,
            |i| self.eta * g.curvature_rate(i, state.velocities),
            out,
        );
    }

    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        let v = state.velocities;
        for i in state.rest.polyline.hinges() {
            // ∂M_i/∂v = η ∇κ_i.
            let dm_dv = curvature_gradient_pairs(state, i).map(|(j, g)| (j, g * self.eta));
            add_moment_gradient(state, i, scale.velocity, &dm_dv, jac);
            // ∂M_i/∂x = η ∇²κ_i v.
            let vertices = hinge_vertices(state, i);
            let h = state.geometry.curvature_hessian(i, state.rest.voronoi[i]);
            let dm_dx: [(usize, Vec2); 3] = std::array::from_fn(|a| {
                let hv = (0..3).map(|b| h[a][b] * v[vertices[b]]).sum::<Vec2>();
                (vertices[a], hv * self.eta)
            });
            add_moment_gradient(state, i, scale.position, &dm_dx, jac);
            let rate = state.geometry.curvature_rate(i, v);
            add_moment_curvature(state, i, scale.position * self.eta * rate, jac);
        }
    }

    fn parameter(&self, name: &str) -> Option<f64> {
        (name == "viscosity").then_some(self.eta)
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> bool {
        if name == "viscosity" {
            self.eta = value;
            return true;
        }
        false
    }
}
