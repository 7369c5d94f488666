//! The nonreciprocal bending moment `M = ζ ∂ₛκ`.
//!
//! Discretely `M_i = ζ (κ_{i+1} − κ_{i−1}) / (ℓ_{i−1} + ℓ_i)`, a central difference
//! between neighbouring hinges, acting through `F = −Σ_i M_i ℓ̄_i ∇κ_i`. It has no
//! energy: it is the active, non-variational part of the model, and injects power
//! `P = F · v`. Its Jacobian is banded (vertices `i − 3 … i + 3`) and not symmetric.
//! For `ζ > 0` curvature patterns travel towards increasing arclength.
//!
//! At the first and last hinges of an open filament the difference needs a curvature
//! beyond them, and which one depends on the way waves travel (`sign ζ`):
//!
//! * where waves come in (the start for `ζ > 0`), no curvature enters: `κ = 0` one edge
//!   beyond the last hinge (at the free end vertex, or one edge behind a clamp), the
//!   free end's elastic condition;
//! * where waves leave, the curvature beyond is extrapolated linearly: the difference is
//!   one-sided, `(κ_i − κ_{i−1}) / ℓ_{i−1}` at the end (`(κ_{i+1} − κ_i) / ℓ_i` at the
//!   start for `ζ < 0`).
//!
//! A free end is not where curvature vanishes once ζ ≠ 0 — the moment `A κ + ζ ∂ₛκ + η κ̇`
//! does — and with `κ = 0` beyond the outflow end a wave reflects off it, an error that
//! does not shrink with Δs. The one-sided closure lets it out; it is first order at one
//! hinge, which keeps the interior's second order (a closure one order below the
//! interior scheme suffices for advection), makes the end dissipative rather than
//! reflecting, and keeps the moment's stencil within one hinge of `i` either side.
//! (Extrapolating at the inflow end too would be unstable: the curvature entering would
//! be unset.)

use super::moment::{
    HingeMoment, MomentGradient, add_curvature_gradient, add_moment_forces, add_moment_jacobians,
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

/// The difference `∂ₛκ ≈ (κ_next − κ_prev) / distance` at hinge `i`: the hinges either
/// side (`None` for the zero curvature beyond an inflow end; `i` itself at an outflow
/// end) and the rest arclength between them.
#[inline]
fn stencil(state: &RodState<'_>, zeta: f64, i: usize) -> (Option<usize>, Option<usize>, f64) {
    let polyline = state.rest.polyline;
    if let Some((p, n)) = polyline.neighbours(i)
        && polyline.is_hinge(p)
        && polyline.is_hinge(n)
    {
        // Away from the ends (every hinge of a ring): `ℓ_{i−1} + ℓ_i = 2 ℓ̄_i`.
        return (Some(p), Some(n), 2.0 * state.rest.voronoi[i]);
    }
    let lengths = &state.rest.edge_lengths;
    let (before, after) = (polyline.edge_before(i), polyline.edge_after(i));
    let (prev, next) = polyline.hinge_neighbours(i);
    // An edge's length, or for a clamp's ghost edge the length of the edge on the other side.
    let length = |edge: Option<usize>, other: Option<usize>| {
        lengths[edge.or(other).expect("a hinge has an edge")]
    };
    let (mut prev, mut next) = (Some(prev), Some(next));
    let mut distance = 0.0;
    if prev != Some(i) {
        distance += length(before, after);
    } else if zeta > 0.0 {
        // Waves come in at the start.
        prev = None;
        distance += length(before, after);
    }
    if next != Some(i) {
        distance += length(after, before);
    } else if zeta < 0.0 {
        next = None;
        distance += length(after, before);
    }
    (prev, next, distance)
}

impl HingeMoment for NonreciprocalMoment {
    /// `M_i = ζ (κ_next − κ_prev) / distance` over the hinge's difference stencil.
    fn moment(&self, state: &RodState<'_>, i: usize) -> f64 {
        let (prev, next, distance) = stencil(state, self.zeta, i);
        if distance == 0.0 {
            return 0.0;
        }
        let kappa = |j: Option<usize>| j.map_or(0.0, |j| state.geometry.curvature[j]);
        self.zeta * (kappa(next) - kappa(prev)) / distance
    }

    /// `∂M_i/∂x = ζ (∇κ_next − ∇κ_prev) / distance`.
    fn add_moment_gradient(
        &self,
        state: &RodState<'_>,
        i: usize,
        scale: JacobianScale,
        _hessian: &[[Mat2; 3]; 3],
        dm: &mut MomentGradient,
    ) {
        let (prev, next, distance) = stencil(state, self.zeta, i);
        if distance == 0.0 {
            return;
        }
        let c = scale.position * self.zeta / distance;
        if let Some(next) = next {
            add_curvature_gradient(state, i, if next == i { 0 } else { 1 }, c, dm);
        }
        if let Some(prev) = prev {
            add_curvature_gradient(state, i, if prev == i { 0 } else { -1 }, -c, dm);
        }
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
