//! A uniform external force field, e.g. gravity.
//!
//! `F_i = ℓ̄_i f` with `f` a force per unit length (for gravity `ρ g`); conservative,
//! with energy `E = −Σ_i ℓ̄_i f · x_i`.

use super::parameters::{Parameter, Range};
use super::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState};
use crate::Vec2;

/// A uniform body force per unit length.
#[derive(Clone, Debug, PartialEq)]
pub struct ExternalField {
    /// Force per unit length `f` (force/length).
    pub force_density: Vec2,
}

impl ExternalField {
    /// The parameters this force owns (see [`Force::parameters`]).
    pub const PARAMETERS: &'static [Parameter] = &[
        Parameter::new("field_x", "force/length", Range::Finite),
        Parameter::new("field_y", "force/length", Range::Finite),
    ];
}

impl Force for ExternalField {
    fn name(&self) -> &'static str {
        "external field"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Conservative
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        for (f, l) in out.iter_mut().zip(&state.rest.voronoi) {
            *f += self.force_density * *l;
        }
    }

    fn add_jacobian(&self, _: &RodState<'_>, _: JacobianScale, _: &mut JacobianBlocks) {}

    fn energy(&self, state: &RodState<'_>) -> Option<f64> {
        Some(
            -state
                .positions
                .iter()
                .zip(&state.rest.voronoi)
                .map(|(x, l)| l * self.force_density.dot(x))
                .sum::<f64>(),
        )
    }

    fn exerts_net_load(&self) -> bool {
        self.force_density != Vec2::zeros()
    }

    fn parameters(&self) -> &'static [Parameter] {
        Self::PARAMETERS
    }

    fn parameter(&self, name: &str) -> Option<f64> {
        match name {
            "field_x" => Some(self.force_density.x),
            "field_y" => Some(self.force_density.y),
            _ => None,
        }
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> bool {
        match name {
            "field_x" => self.force_density.x = value,
            "field_y" => self.force_density.y = value,
            _ => return false,
        }
        true
    }
}
