//! Pressure on a ring from an area potential.
//!
//! `U(Area) = χ (Area/A₀ − ln Area)`, so the pressure difference is
//! `Δγ = U'(Area) = χ (1/A₀ − 1/Area)` and `F = −U'(Area) ∇Area` (shoelace area). The
//! ring is pushed towards the target area `A₀`.
//!
//! The exact Jacobian `−U'' ∇Area ∇Areaᵀ − U' ∇²Area` has a dense rank-one part; only the
//! banded part `−U' ∇²Area` is added (the Newton iteration converges to the exact
//! residual regardless; the rank-one term is small against the mass and viscous terms).

use super::parameters::{Parameter, Range};
use super::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState};
use crate::Vec2;
use crate::ddg::{area, area_hessian_block, perp};

/// An area-controlling pressure on a ring.
#[derive(Clone, Debug, PartialEq)]
pub struct Pressure {
    /// Inverse compressibility `χ` (energy).
    pub chi: f64,
    /// Target area `A₀` (length²).
    pub target_area: f64,
}

impl Pressure {
    /// `U'(Area) = χ (1/A₀ − 1/Area)` (energy/length²).
    pub fn pressure_difference(&self, area: f64) -> f64 {
        self.chi * (1.0 / self.target_area - 1.0 / area)
    }
}

impl Pressure {
    /// The parameters this force owns (see [`Force::parameters`]).
    pub const PARAMETERS: &'static [Parameter] = &[
        Parameter::new("chi", "energy", Range::NonNegative),
        Parameter::new("target_area", "length²", Range::Positive),
    ];
}

impl Force for Pressure {
    fn name(&self) -> &'static str {
        "pressure"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Conservative
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        let x = state.positions;
        let n = x.len();
        let dgamma = self.pressure_difference(area(x));
        for (i, f) in out.iter_mut().enumerate() {
            // ∇_i Area = −½ J (x_{i+1} − x_{i−1}).
            *f += perp(x[(i + 1) % n] - x[(i + n - 1) % n]) * (0.5 * dgamma);
        }
    }

    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        let x = state.positions;
        let n = x.len();
        let c = -scale.position * self.pressure_difference(area(x));
        let block = area_hessian_block();
        for i in 0..n {
            let next = (i + 1) % n;
            jac.add(i, next, block * c);
            jac.add(next, i, block.transpose() * c);
        }
    }

    fn energy(&self, state: &RodState<'_>) -> Option<f64> {
        let a = area(state.positions);
        Some(self.chi * (a / self.target_area - a.ln()))
    }

    fn parameters(&self) -> &'static [Parameter] {
        Self::PARAMETERS
    }

    fn parameter(&self, name: &str) -> Option<f64> {
        match name {
            "chi" => Some(self.chi),
            "target_area" => Some(self.target_area),
            _ => None,
        }
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> bool {
        match name {
            "chi" => self.chi = value,
            "target_area" => self.target_area = value,
            _ => return false,
        }
        true
    }
}
