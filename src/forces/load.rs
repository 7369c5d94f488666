//! Loads applied at one end of an open filament: a dead force on the end vertex and a
//! torque on the end edge.
//!
//! With `e = x_end − x_neighbour` at angle `θ(e)`, the energy is `E = −f · x_end − τ θ(e)`:
//! the force `f` acts on the end vertex, and the torque `τ` (counter-clockwise positive)
//! is the couple `±τ J e / |e|²` on the two vertices of the end edge.

use super::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState};
use crate::Vec2;
use crate::ddg::{angle_gradient, angle_hessian};

/// Force and torque applied at an end.
#[derive(Clone, Debug, PartialEq)]
pub struct EndLoad {
    /// The end vertex.
    pub vertex: usize,
    /// Its neighbour along the filament.
    pub neighbour: usize,
    /// Applied force (force units).
    pub force: Vec2,
    /// Applied torque (force·length), counter-clockwise positive.
    pub torque: f64,
}

impl Force for EndLoad {
    fn name(&self) -> &'static str {
        "end load"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Conservative
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        out[self.vertex] += self.force;
        if self.torque != 0.0 {
            let e = state.positions[self.vertex] - state.positions[self.neighbour];
            let couple = angle_gradient(e) * self.torque;
            out[self.vertex] += couple;
            out[self.neighbour] -= couple;
        }
    }

    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        if self.torque == 0.0 {
            return;
        }
        let e = state.positions[self.vertex] - state.positions[self.neighbour];
        let h = angle_hessian(e) * (self.torque * scale.position);
        let (a, b) = (self.vertex, self.neighbour);
        jac.add(a, a, h);
        jac.add(a, b, -h);
        jac.add(b, a, -h);
        jac.add(b, b, h);
    }

    fn energy(&self, state: &RodState<'_>) -> Option<f64> {
        let e = state.positions[self.vertex] - state.positions[self.neighbour];
        Some(-self.force.dot(&state.positions[self.vertex]) - self.torque * e.y.atan2(e.x))
    }

    fn exerts_net_load(&self) -> bool {
        self.force != Vec2::zeros() || self.torque != 0.0
    }
}
