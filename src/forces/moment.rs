//! The map from a vertex bending-moment field to forces, shared by every moment model.
//!
//! Virtual work `δW = −Σ_i M_i ℓ̄_i δκ_i` gives the generalized force
//!
//! `F = −Σ_i M_i ℓ̄_i ∇κ_i`,
//!
//! the discrete form of `f = ∂ₛ²M n + κ ∂ₛM t` (tangential parts are absorbed by the
//! tension). It equals `−∇E` when `M_i = ∂E/∂κ_i / ℓ̄_i`. Its Jacobian is
//!
//! `∂F/∂x = −Σ_i ℓ̄_i [∇κ_i (∂M_i/∂x)ᵀ + M_i ∇²κ_i]`, `∂F/∂v = −Σ_i ℓ̄_i ∇κ_i (∂M_i/∂v)ᵀ`.
//!
//! The map is linear in `M`, so the moments of several laws (elastic, nonreciprocal,
//! viscous, …) are summed first and mapped once: [`add_moment_forces`] and
//! [`add_moment_jacobians`] take any number of [`HingeMoment`] laws, and cost one pass
//! over the hinges, one curvature Hessian and one outer product `∇κ_i (∂M_i)ᵀ` per hinge
//! whatever their number.

use std::ops::Range;

use super::{ForceKind, JacobianBlocks, JacobianScale, Powers, RodState};
use crate::{Mat2, Vec2};

/// Reach of a moment's stencil: `M_i` depends on vertices `i − MOMENT_REACH … i +
/// MOMENT_REACH` (the nonreciprocal moment's central difference of curvatures).
pub const MOMENT_REACH: usize = 2;

/// `∂M_i` over the vertices `i − MOMENT_REACH … i + MOMENT_REACH` (entry `d` for vertex
/// `i + d − MOMENT_REACH`).
pub type MomentGradient = [Vec2; 2 * MOMENT_REACH + 1];

/// A bending-moment law `M_i(x, v)` at the hinges, acting through `F = −Σ_i M_i ℓ̄_i ∇κ_i`.
pub trait HingeMoment {
    /// The moment `M_i` at hinge `i` (energy).
    fn moment(&self, state: &RodState<'_>, i: usize) -> f64;

    /// Adds the moments at hinges `hinges` into `moments` (entry `k` for hinge
    /// `hinges.start + k`): one call per block of hinges rather than one per hinge, so
    /// that [`moment`](Self::moment) is inlined into the loop.
    fn add_moments(&self, state: &RodState<'_>, hinges: Range<usize>, moments: &mut [f64]) {
        for (i, m) in hinges.zip(moments) {
            *m += self.moment(state, i);
        }
    }

    /// Adds `scale.position · ∂M_i/∂x + scale.velocity · ∂M_i/∂v` into `dm`, given the
    /// curvature Hessian `∇²κ_i` over `(x_{i−1}, x_i, x_{i+1})`.
    fn add_moment_gradient(
        &self,
        state: &RodState<'_>,
        i: usize,
        scale: JacobianScale,
        hessian: &[[Mat2; 3]; 3],
        dm: &mut MomentGradient,
    );
}

/// The three vertices `(i − 1, i, i + 1)` of hinge `i` (the end vertex in place of the
/// missing neighbour at a held end: see [`crate::ddg::Polyline::hinge_stencil`]).
#[inline]
pub fn hinge_vertices(state: &RodState<'_>, i: usize) -> [usize; 3] {
    state.rest.polyline.hinge_stencil(i).expect("hinge")
}

/// Adds `w ∇κ_j` into `dm` for a hinge `j = i + offset` (`|offset| ≤ MOMENT_REACH − 1`);
/// nothing if `j` is not a hinge (a free end of an open filament, where `κ = 0`).
#[inline]
pub fn add_curvature_gradient(
    state: &RodState<'_>,
    i: usize,
    offset: isize,
    w: f64,
    dm: &mut MomentGradient,
) {
    let polyline = state.rest.polyline;
    let Some(j) = polyline.offset(i, offset) else {
        return;
    };
    if !polyline.is_hinge(j) {
        return;
    }
    // Entries for `j − 1, j, j + 1`; at a held end the ghost neighbour's entry is zero.
    let centre = (MOMENT_REACH as isize + offset) as usize;
    for (k, g) in state.geometry.curvature_gradient[j].iter().enumerate() {
        dm[centre + k - 1] += g * w;
    }
}

/// Adds `F = −Σ_i M_i ℓ̄_i ∇κ_i` into `out`, with `M_i` the sum of the `laws`' moments
/// (summed in the laws' order, hinge by hinge, in blocks of `MOMENT_BLOCK` = 64 hinges).
pub fn add_moment_forces<'a>(
    laws: impl Iterator<Item = &'a dyn HingeMoment> + Clone,
    state: &RodState<'_>,
    out: &mut [Vec2],
) {
    add_moment_forces_with_powers(
        laws.map(|law| (law, ForceKind::Conservative)),
        state,
        out,
        None,
    );
}

/// [`add_moment_forces`] for laws of the given kinds, also adding into `powers` the power
/// of the active and of the dissipative laws' forces at the state's velocities,
/// `F · v = −Σ_i M_i ℓ̄_i κ̇_i` with `κ̇_i = ∇κ_i · v` (from the curvature gradients the
/// force needs anyway).
pub fn add_moment_forces_with_powers<'a>(
    laws: impl Iterator<Item = (&'a dyn HingeMoment, ForceKind)> + Clone,
    state: &RodState<'_>,
    out: &mut [Vec2],
    powers: Option<&mut Powers>,
) {
    // One filament's indexing, known as such, is as short as it was without several.
    match state.rest.polyline.one_filament() {
        Some(one) => moment_forces_on(one, laws, state, out, powers),
        None => moment_forces_on(state.rest.polyline, laws, state, out, powers),
    }
}

/// [`add_moment_forces_with_powers`] with the state's `polyline`.
#[inline(always)]
fn moment_forces_on<'a>(
    polyline: crate::ddg::Polyline,
    laws: impl Iterator<Item = (&'a dyn HingeMoment, ForceKind)> + Clone,
    state: &RodState<'_>,
    out: &mut [Vec2],
    mut powers: Option<&mut Powers>,
) {
    let period = polyline.period_index();
    let v = state.velocities;
    let mut moments = [0.0; MOMENT_BLOCK];
    let mut active = [0.0; MOMENT_BLOCK];
    let mut dissipative = [0.0; MOMENT_BLOCK];
    let mut own = [0.0; MOMENT_BLOCK];
    for hinges in polyline.hinge_ranges() {
        for start in hinges.clone().step_by(MOMENT_BLOCK) {
            let block = start..(start + MOMENT_BLOCK).min(hinges.end);
            let len = block.len();
            let moments = &mut moments[..len];
            moments.fill(0.0);
            let (active, dissipative) = (&mut active[..len], &mut dissipative[..len]);
            active.fill(0.0);
            dissipative.fill(0.0);
            for (law, kind) in laws.clone() {
                let kept = match (&powers, kind) {
                    (None, _) | (_, ForceKind::Conservative) => None,
                    (Some(_), ForceKind::Active) => Some(&mut *active),
                    (Some(_), ForceKind::Dissipative) => Some(&mut *dissipative),
                };
                match kept {
                    None => law.add_moments(state, block.clone(), moments),
                    Some(kept) => {
                        let own = &mut own[..len];
                        own.fill(0.0);
                        law.add_moments(state, block.clone(), own);
                        for ((m, k), o) in moments.iter_mut().zip(kept.iter_mut()).zip(&*own) {
                            *m += o;
                            *k += o;
                        }
                    }
                }
            }
            for (k, i) in block.enumerate() {
                let g = &state.geometry.curvature_gradient[i];
                let vertices = polyline.hinge_stencil(i).expect("hinge");
                let c = -moments[k] * state.rest.voronoi[i];
                for (&j, gv) in vertices.iter().zip(g) {
                    out[j] += gv * c;
                }
                let period_gradient =
                    period.map(|w| (w, state.geometry.curvature_period_gradient(i)));
                if let Some((w, gw)) = period_gradient {
                    out[w] += gw * c;
                }
                if let Some(p) = powers.as_deref_mut() {
                    // κ̇_i = ∇κ_i · v + ∂κ_i/∂t (see `CurveGeometry::curvature_rate`): the
                    // vertices' share is the forces' power, the turning clamp's its own.
                    let own: f64 = vertices.iter().zip(g).map(|(&j, gv)| gv.dot(&v[j])).sum();
                    let rate = period_gradient.map_or(own, |(w, gw)| own + gw.dot(&v[w]));
                    let w = state.rest.voronoi[i] * rate;
                    let clamp = state.rest.voronoi[i] * state.geometry.turning_rate(i);
                    p.active -= active[k] * w;
                    p.dissipation += dissipative[k] * (w + clamp);
                    p.clamp += dissipative[k] * clamp;
                }
            }
        }
    }
}

/// Hinges whose moments [`add_moment_forces`] gathers at once (on the stack).
const MOMENT_BLOCK: usize = 64;

/// Adds `scale.position · ∂F/∂x + scale.velocity · ∂F/∂v` of the `laws`' summed moment.
pub fn add_moment_jacobians<'a>(
    laws: impl Iterator<Item = &'a dyn HingeMoment> + Clone,
    state: &RodState<'_>,
    scale: JacobianScale,
    jac: &mut JacobianBlocks,
) {
    let polyline = state.rest.polyline;
    let reach = MOMENT_REACH as isize;
    for hinges in polyline.hinge_ranges() {
        for i in hinges {
            let voronoi = state.rest.voronoi[i];
            let hessian = state.geometry.curvature_hessian(i, voronoi);
            let mut dm = [Vec2::zeros(); 2 * MOMENT_REACH + 1];
            let mut moment = 0.0;
            for law in laws.clone() {
                moment += law.moment(state, i);
                law.add_moment_gradient(state, i, scale, &hessian, &mut dm);
            }
            let c = -voronoi;
            let curvature = -voronoi * scale.position * moment;
            let g = &state.geometry.curvature_gradient[i];
            let (stencil_vertices, images) =
                (hinge_vertices(state, i), state.geometry.hinge_images(i));
            let vertices: [(usize, f64); 3] =
                std::array::from_fn(|k| (stencil_vertices[k], images[k]));
            let stencil: [Option<(usize, f64)>; 2 * MOMENT_REACH + 1] =
                std::array::from_fn(|d| polyline.imaged(i, d as isize - reach));
            for (a, (ga, row)) in vertices.into_iter().zip(g.iter().zip(&hessian)) {
                for (b, gm) in stencil.iter().zip(&dm) {
                    if let Some(b) = *b {
                        jac.add_imaged(a, b, ga * gm.transpose() * c);
                    }
                }
                for (b, block) in vertices.into_iter().zip(row) {
                    jac.add_imaged(a, b, block * curvature);
                }
            }
        }
    }
}
