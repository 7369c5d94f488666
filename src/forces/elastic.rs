//! Elastic bending with spontaneous curvature.
//!
//! `E = Σ_i (A/2) (κ_i − κ₀)² ℓ̄_i`, moment `M_i = A (κ_i − κ₀)`, force `F = −∇E`.

use super::moment::{
    HingeMoment, MomentGradient, add_curvature_gradient, add_moment_forces, add_moment_jacobians,
};
use super::parameters::{Parameter, Range};
use super::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState};
use crate::{Mat2, Vec2};

/// Kirchhoff bending elasticity.
#[derive(Clone, Debug, PartialEq)]
pub struct ElasticBending {
    /// Bending rigidity `A` (energy·length). Default 1.
    pub rigidity: f64,
    /// Spontaneous curvature `κ₀` (1/length), paper's sign. Default 0. On a ring it only
    /// shifts the energy by a constant (`Σ κ_i ℓ̄_i = −2π`) and the tension by `−A κ₀²/2`.
    pub spontaneous_curvature: f64,
}

impl HingeMoment for ElasticBending {
    /// `M_i = A (κ_i − κ₀)`.
    fn moment(&self, state: &RodState<'_>, i: usize) -> f64 {
        self.rigidity * (state.geometry.curvature[i] - self.spontaneous_curvature)
    }

    /// `∂M_i/∂x = A ∇κ_i`.
    fn add_moment_gradient(
        &self,
        state: &RodState<'_>,
        i: usize,
        scale: JacobianScale,
        _hessian: &[[Mat2; 3]; 3],
        dm: &mut MomentGradient,
    ) {
        add_curvature_gradient(state, i, 0, scale.position * self.rigidity, dm);
    }
}

impl ElasticBending {
    /// The parameters this force owns (see [`Force::parameters`]).
    pub const PARAMETERS: &'static [Parameter] = &[
        Parameter::new("bending", "energy·length", Range::NonNegative),
        Parameter::new("kappa0", "1/length", Range::Finite),
    ];
}

impl Force for ElasticBending {
    fn name(&self) -> &'static str {
        "elastic bending"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Conservative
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

    fn parameters(&self) -> &'static [Parameter] {
        Self::PARAMETERS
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
