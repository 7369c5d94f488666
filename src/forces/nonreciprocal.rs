//! The nonreciprocal bending moment `M = ζ ∂ₛκ`.
//!
//! Discretely `M_i = ζ (κ_{i+1} − κ_{i−1}) / (2 ℓ̄_i)` (a central difference; `κ = 0`
//! beyond the ends of an open filament), acting through `F = −Σ_i M_i ℓ̄_i ∇κ_i`. It has
//! no energy: it is the active, non-variational part of the model, and injects power
//! `P = F · v`. Its Jacobian is banded (vertices `i − 3 … i + 3`) and not symmetric.
//! For `ζ > 0` curvature patterns travel towards increasing arclength.

use super::moment::{add_moment_curvature, add_moment_force, add_moment_gradient, hinge_vertices};
use super::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState};
use crate::Vec2;

/// The nonreciprocal (odd) bending moment.
#[derive(Clone, Debug, PartialEq)]
pub struct NonreciprocalMoment {
    /// Nonreciprocity `ζ` (energy·length²; its sign is the chirality). Default 0.
    pub zeta: f64,
}

impl NonreciprocalMoment {
    fn moment(&self, state: &RodState<'_>, i: usize) -> f64 {
        let [p, _, n] = hinge_vertices(state, i);
        let kappa = &state.geometry.curvature;
        self.zeta * (kappa[n] - kappa[p]) / (2.0 * state.rest.voronoi[i])
    }
}

impl Force for NonreciprocalMoment {
    fn name(&self) -> &'static str {
        "nonreciprocal moment"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Active
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        add_moment_force(state, |i| self.moment(state, i), out);
    }

    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        let polyline = state.rest.polyline;
        // ∂M_i/∂x has at most six vertex entries (two hinges of three vertices).
        let mut dm = [(0, Vec2::zeros()); 6];
        for i in polyline.hinges() {
            let [p, _, n] = hinge_vertices(state, i);
            let c = self.zeta / (2.0 * state.rest.voronoi[i]);
            let mut len = 0;
            // ∂M_i/∂x = c (∇κ_{i+1} − ∇κ_{i−1}); end vertices of an open filament carry no κ.
            for (j, sign) in [(n, 1.0), (p, -1.0)] {
                if polyline.neighbours(j).is_some() {
                    let g = &state.geometry.curvature_gradient[j];
                    for (v, gv) in hinge_vertices(state, j).into_iter().zip(g) {
                        dm[len] = (v, gv * (sign * c));
                        len += 1;
                    }
                }
            }
            add_moment_gradient(state, i, scale.position, &dm[..len], jac);
            add_moment_curvature(state, i, scale.position * self.moment(state, i), jac);
        }
    }

    fn parameter(&self, name: &str) -> Option<f64> {
        (name == "zeta").then_some(self.zeta)
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> bool {
        if name == "zeta" {
            self.zeta = value;
            return true;
        }
        false
    }
}
