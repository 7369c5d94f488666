//! Bending viscosity as Rayleigh dissipation.
//!
//! `R = Σ_i (η/2) κ̇_i² ℓ̄_i` with `κ̇_i = ∇κ_i · v`, moment `M_i = η κ̇_i`, so
//! `F = −C v` with the banded, positive-semidefinite `C = η Σ_i ℓ̄_i ∇κ_i ∇κ_iᵀ`, which
//! vanishes on rigid motions.

use super::moment::{
    HingeMoment, MOMENT_REACH, MomentGradient, add_curvature_gradient, add_moment_forces,
    add_moment_jacobians,
};
use super::parameters::{Parameter, Range};
use super::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState};
use crate::{Mat2, Vec2};

/// Internal bending viscosity.
#[derive(Clone, Debug, PartialEq)]
pub struct BendingViscosity {
    /// Bending viscosity `η` (energy·length·time). Default 1.
    pub eta: f64,
}

impl HingeMoment for BendingViscosity {
    /// `M_i = η κ̇_i = η ∇κ_i · v`.
    fn moment(&self, state: &RodState<'_>, i: usize) -> f64 {
        self.eta * state.geometry.curvature_rate(i, state.velocities)
    }

    fn add_moments(
        &self,
        state: &RodState<'_>,
        hinges: std::ops::Range<usize>,
        moments: &mut [f64],
    ) {
        state
            .geometry
            .add_curvature_rates(hinges, state.velocities, self.eta, moments);
    }

    /// `∂M_i/∂v = η ∇κ_i`, `∂M_i/∂x = η ∇²κ_i v`.
    fn add_moment_gradient(
        &self,
        state: &RodState<'_>,
        i: usize,
        scale: JacobianScale,
        hessian: &[[Mat2; 3]; 3],
        dm: &mut MomentGradient,
    ) {
        add_curvature_gradient(state, i, 0, scale.velocity * self.eta, dm);
        let v = state.geometry.hinge_values(i, state.velocities);
        let w = scale.position * self.eta;
        for (d, row) in dm[MOMENT_REACH - 1..].iter_mut().zip(hessian) {
            *d += (0..3).map(|b| row[b] * v[b]).sum::<Vec2>() * w;
        }
    }
}

impl BendingViscosity {
    /// The parameters this force owns (see [`Force::parameters`]).
    pub const PARAMETERS: &'static [Parameter] = &[Parameter::new(
        "viscosity",
        "energy·length·time",
        Range::NonNegative,
    )];
}

impl Force for BendingViscosity {
    fn name(&self) -> &'static str {
        "bending viscosity"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Dissipative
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

    fn dissipates(&self) -> bool {
        self.eta > 0.0
    }

    fn parameters(&self) -> &'static [Parameter] {
        Self::PARAMETERS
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
