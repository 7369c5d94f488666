//! Substrate friction as Rayleigh dissipation, isotropic or anisotropic
//! (resistive-force style).
//!
//! `R = Σ_i (ℓ̄_i/2) [β_t (t_i·v_i)² + β_n (n_i·v_i)²]`, so
//! `F_i = −ℓ̄_i [β_n v_i + (β_t − β_n)(t_i·v_i) t_i]`, with the vertex tangent
//! `t_i = d_i/|d_i|`, `d_i = x_{i+1} − x_{i−1}` (one-sided at open ends). With
//! `β_t = β_n = β` it is the isotropic `F_i = −β ℓ̄_i v_i`.

use super::parameters::{Parameter, Range};
use super::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState};
use crate::{Mat2, Vec2};

/// Friction with the substrate (or ambient medium).
#[derive(Clone, Debug, PartialEq)]
pub struct SubstrateFriction {
    /// Coefficient for motion along the filament `β_t` (force·time/length²). Default 0.
    pub tangential: f64,
    /// Coefficient for motion across the filament `β_n` (force·time/length²). Default 0.
    pub normal: f64,
}

impl SubstrateFriction {
    /// Isotropic friction `β`.
    pub fn isotropic(beta: f64) -> Self {
        Self {
            tangential: beta,
            normal: beta,
        }
    }

    /// The chord `d_i` through vertex `i` and the vertices it spans with their images
    /// (see [`crate::ddg::Polyline::imaged`]), `(before, after)`.
    fn chord(state: &RodState<'_>, i: usize) -> (Vec2, (usize, f64), (usize, f64)) {
        let p = state.rest.polyline;
        // One-sided at an open end: the vertex itself.
        let end = |offset| {
            let (j, image) = p.imaged(i, offset).unwrap_or((i, 0.0));
            (p.at_image(state.positions, j, image), (j, image))
        };
        let ((before_x, before), (after_x, after)) = (end(-1), end(1));
        (after_x - before_x, before, after)
    }
}

impl SubstrateFriction {
    /// The parameters this force owns (see [`Force::parameters`]).
    pub const PARAMETERS: &'static [Parameter] = &[
        Parameter::new("friction", "force·time/length²", Range::NonNegative),
        Parameter::new(
            "friction_tangential",
            "force·time/length²",
            Range::NonNegative,
        ),
        Parameter::new("friction_normal", "force·time/length²", Range::NonNegative),
    ];
}

impl Force for SubstrateFriction {
    fn name(&self) -> &'static str {
        "substrate friction"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Dissipative
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        if self.tangential == 0.0 && self.normal == 0.0 {
            return;
        }
        let anisotropy = self.tangential - self.normal;
        let vertices = state.rest.polyline.vertices;
        for (i, f) in out[..vertices].iter_mut().enumerate() {
            let (v, l) = (state.velocities[i], state.rest.voronoi[i]);
            *f -= v * (self.normal * l);
            if anisotropy != 0.0 {
                let t = Self::chord(state, i).0.normalize();
                *f -= t * (anisotropy * l * t.dot(&v));
            }
        }
    }

    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        let anisotropy = self.tangential - self.normal;
        let vertices = state.rest.polyline.vertices;
        for (i, &l) in state.rest.voronoi[..vertices].iter().enumerate() {
            let mut dv = Mat2::identity() * self.normal;
            if anisotropy != 0.0 {
                let (d, before, after) = Self::chord(state, i);
                let t = d.normalize();
                let v = state.velocities[i];
                dv += t * t.transpose() * anisotropy;
                // ∂F/∂d = −ℓ̄ Δβ [t vᵀ + (t·v) I] (I − t tᵀ)/|d|, and d = x_after − x_before.
                let dd = (t * v.transpose() + Mat2::identity() * t.dot(&v))
                    * (Mat2::identity() - t * t.transpose())
                    * (-l * anisotropy / d.norm());
                jac.add_imaged((i, 0.0), after, dd * scale.position);
                jac.add_imaged((i, 0.0), before, dd * -scale.position);
            }
            jac.add(i, i, dv * (-scale.velocity * l));
        }
    }

    fn dissipates(&self) -> bool {
        self.tangential > 0.0 || self.normal > 0.0
    }

    fn damps_rigid_motion(&self) -> bool {
        self.tangential > 0.0 && self.normal > 0.0
    }

    fn parameters(&self) -> &'static [Parameter] {
        Self::PARAMETERS
    }

    fn parameter(&self, name: &str) -> Option<f64> {
        match name {
            "friction" if self.tangential == self.normal => Some(self.normal),
            "friction_tangential" => Some(self.tangential),
            "friction_normal" => Some(self.normal),
            _ => None,
        }
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> bool {
        match name {
            "friction" => (self.tangential, self.normal) = (value, value),
            "friction_tangential" => self.tangential = value,
            "friction_normal" => self.normal = value,
            _ => return false,
        }
        true
    }
}
