//! The applied axial tension of a periodic filament.
//!
//! A periodic filament of period `P` under an axial tension `Λ₀` (force) has the energy
//! `E = −Λ₀ P`: the tension does work `Λ₀ dP` as the period grows. Its force acts on the
//! period vector `W = (P, 0)` alone, `F_W = (Λ₀, 0)`, and the period settles where the
//! filament's own tension across its seam balances it — a flat filament at any `Λ₀`,
//! carrying the tension `Λ₀` in every edge (`Λ₀ < 0`: a compressed, prestressed one).
//! It is stress control: the period is an unknown, not a setting.

use super::parameters::{Parameter, Range};
use super::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState};
use crate::Vec2;

/// The axial tension `Λ₀` pulling a periodic filament's period open.
#[derive(Clone, Debug, PartialEq)]
pub struct AppliedTension {
    /// `Λ₀` (force), negative in compression. Default 0.
    pub tension: f64,
}

impl AppliedTension {
    /// The parameters this force owns (see [`Force::parameters`]).
    pub const PARAMETERS: &'static [Parameter] =
        &[Parameter::new("tension", "force", Range::Finite)];
}

impl Force for AppliedTension {
    fn name(&self) -> &'static str {
        "applied tension"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Conservative
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        if let Some(w) = state.rest.polyline.period_index() {
            out[w].x += self.tension;
        }
    }

    fn add_jacobian(&self, _: &RodState<'_>, _: JacobianScale, _: &mut JacobianBlocks) {}

    fn energy(&self, state: &RodState<'_>) -> Option<f64> {
        let period = state.rest.polyline.period_index();
        Some(period.map_or(0.0, |w| -self.tension * state.positions[w].x))
    }

    fn parameters(&self) -> &'static [Parameter] {
        Self::PARAMETERS
    }

    fn parameter(&self, name: &str) -> Option<f64> {
        (name == "tension").then_some(self.tension)
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> bool {
        if name == "tension" {
            self.tension = value;
        }
        name == "tension"
    }
}
