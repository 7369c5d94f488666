//! The nonreciprocal bending moment `M = ζ ∂ₛκ`.
//!
//! Discretely `M_i = ζ (κ_{i+1} − κ_{i−1}) / (2 ℓ̄_i)` (a central difference; `κ = 0`
//! beyond the ends of an open filament), acting through `F = −Σ_i M_i ℓ̄_i ∇κ_i`. It has
//! no energy: it is the active, non-variational part of the model, and injects power
//! `P = F · v`. Its Jacobian is banded (vertices `i − 3 … i + 3`) and not symmetric.
//! For `ζ > 0` curvature patterns travel towards increasing arclength.

use super::moment::{
    HingeMoment, MomentGradient, add_curvature_gradient, add_moment_forces, add_moment_jacobians,
    hinge_vertices,
};
use super::parameters::{Parameter, Range};
use super::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState};
use crate::{Mat2, Vec2};

/// The nonreciprocal (odd) bending moment.
#[derive(Clone, Debug, PartialEq)]
pub struct NonreciprocalMoment {
    /// Nonreciprocity `ζ` (energy·length²; its sign is the chirality). Default 0.
    pub zeta: f64,
}

impl HingeMoment for NonreciprocalMoment {
    /// `M_i = ζ (κ_{i+1} − κ_{i−1}) / (2 ℓ̄_i)`.
    fn moment(&self, state: &RodState<'_>, i: usize) -> f64 {
        let [p, _, n] = hinge_vertices(state, i);
        let kappa = &state.geometry.curvature;
        self.zeta * (kappa[n] - kappa[p]) / (2.0 * state.rest.voronoi[i])
    }

    /// `∂M_i/∂x = ζ (∇κ_{i+1} − ∇κ_{i−1}) / (2 ℓ̄_i)`; end vertices of an open filament
    /// carry no κ.
    fn add_moment_gradient(
        &self,
        state: &RodState<'_>,
        i: usize,
        scale: JacobianScale,
        _hessian: &[[Mat2; 3]; 3],
        dm: &mut MomentGradient,
    ) {
        let c = scale.position * self.zeta / (2.0 * state.rest.voronoi[i]);
        add_curvature_gradient(state, i, 1, c, dm);
        add_curvature_gradient(state, i, -1, -c, dm);
    }
}

impl NonreciprocalMoment {
    /// The parameters this force owns (see [`Force::parameters`]).
    pub const PARAMETERS: &'static [Parameter] =
        &[Parameter::new("zeta", "energy·length²", Range::Finite)];
}

impl Force for NonreciprocalMoment {
    fn name(&self) -> &'static str {
        "nonreciprocal moment"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Active
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        add_moment_forces(std::iter::once(self as &dyn HingeMoment), state, out);
    }

    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        add_moment_jacobians(std::iter::once(self as &dyn HingeMoment), state, scale, jac);
    }

    fn as_moment(&self) -> Option<&dyn HingeMoment> {
        Some(self)
    }

    fn parameters(&self) -> &'static [Parameter] {
        Self::PARAMETERS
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
