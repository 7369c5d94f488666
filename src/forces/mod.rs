//! Force models, one per file, behind one trait.
//!
//! A [`Force`] adds its generalized force `F(x, v)` (a physical force: `−∇E` for a
//! conservative model) into an output, and can add its Jacobians `∂F/∂x`, `∂F/∂v` as
//! 2×2 vertex blocks. Conservative models also report their energy; the others report
//! the power they inject or dissipate, so the energy budget `dE/dt = P_active − 2R`
//! can be checked.
//!
//! Every internal force comes from a bending moment `M_i` through the same map
//! `F = −Σ_i M_i ℓ̄_i ∇κ_i` (see [`moment`]): elastic bending `M = A (κ − κ₀)`, the
//! nonreciprocal moment `M = ζ D_s κ` and bending viscosity `M = η κ̇`. Because `κ_i` is
//! invariant under rigid motions, each of them has zero net force and zero net torque.

mod elastic;
mod friction;
pub mod moment;
mod nonreciprocal;
mod pressure;
mod viscous;

pub use elastic::ElasticBending;
pub use friction::SubstrateFriction;
pub use nonreciprocal::NonreciprocalMoment;
pub use pressure::Pressure;
pub use viscous::BendingViscosity;

use crate::ddg::CurveGeometry;
use crate::rod::RestShape;
use crate::{Mat2, Vec2};

/// What a force does to the energy budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForceKind {
    /// Derives from an energy: `F = −∇E`.
    Conservative,
    /// Non-variational and active: injects power `P = F · v`.
    Active,
    /// Rayleigh dissipation `R(v)`, quadratic in `v`: `F = −∂R/∂v`, `−F · v = 2R ≥ 0`.
    Dissipative,
}

/// The state a force is evaluated at: configuration, velocities, and the shared geometry.
#[derive(Clone, Copy, Debug)]
pub struct RodState<'a> {
    /// The rod's rest shape (rest lengths, Voronoi lengths).
    pub rest: &'a RestShape,
    /// Vertex positions.
    pub positions: &'a [Vec2],
    /// Vertex velocities.
    pub velocities: &'a [Vec2],
    /// Geometry of `positions` (edges, turning angles, curvatures, their gradients).
    pub geometry: &'a CurveGeometry,
}

/// Weights of the two Jacobians a force adds: `position · ∂F/∂x + velocity · ∂F/∂v`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JacobianScale {
    /// Weight of `∂F/∂x`.
    pub position: f64,
    /// Weight of `∂F/∂v`.
    pub velocity: f64,
}

/// A list of 2×2 blocks `(row vertex, column vertex, block)`; repeated entries add up.
///
/// Forces emit their blocks in an order that depends only on the topology, never on
/// values, so the integrator can reuse the sparsity pattern of its Newton matrix.
#[derive(Clone, Debug, Default)]
pub struct JacobianBlocks {
    /// The blocks, in emission order.
    pub entries: Vec<(usize, usize, Mat2)>,
}

impl JacobianBlocks {
    /// Adds `block` at vertex row `i`, vertex column `j`.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, block: Mat2) {
        self.entries.push((i, j, block));
    }

    /// Removes every block, keeping the storage.
    pub fn clear(&mut self) {
        self.entries.clear();
    }
}

/// A force model.
pub trait Force: std::fmt::Debug + Send + Sync {
    /// Short name, used in diagnostics.
    fn name(&self) -> &'static str;

    /// Its role in the energy budget.
    fn kind(&self) -> ForceKind;

    /// Adds `F(x, v)` into `out` (one vector per vertex).
    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]);

    /// Adds `scale.position · ∂F/∂x + scale.velocity · ∂F/∂v` as vertex blocks.
    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks);

    /// The energy `E(x)` of a conservative force.
    fn energy(&self, _state: &RodState<'_>) -> Option<f64> {
        None
    }

    /// Whether this force resists rigid translations and rotations (friction with a
    /// substrate does; internal forces never do). Decides whether the overdamped stepper
    /// must fix the rigid-motion gauge.
    fn damps_rigid_motion(&self) -> bool {
        false
    }

    /// Sets a named material parameter (e.g. `"zeta"`), returning whether this force owns
    /// it. Used by protocols that change parameters during a run.
    fn set_parameter(&mut self, _name: &str, _value: f64) -> bool {
        false
    }
}

/// `F · v` summed over vertices.
pub fn power(force: &[Vec2], velocities: &[Vec2]) -> f64 {
    force.iter().zip(velocities).map(|(f, v)| f.dot(v)).sum()
}
