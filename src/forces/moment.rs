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

use super::{JacobianBlocks, RodState};
use crate::Vec2;

/// The three vertices `(i − 1, i, i + 1)` of hinge `i`.
#[inline]
pub fn hinge_vertices(state: &RodState<'_>, i: usize) -> [usize; 3] {
    let (p, n) = state.rest.polyline.neighbours(i).expect("hinge");
    [p, i, n]
}

/// Adds `F = −Σ_i M_i ℓ̄_i ∇κ_i` into `out`, with `moment(i) = M_i` at every hinge.
pub fn add_moment_force(state: &RodState<'_>, moment: impl Fn(usize) -> f64, out: &mut [Vec2]) {
    for i in state.rest.polyline.hinges() {
        let c = -moment(i) * state.rest.voronoi[i];
        let g = &state.geometry.curvature_gradient[i];
        for (v, gv) in hinge_vertices(state, i).into_iter().zip(g) {
            out[v] += gv * c;
        }
    }
}

/// Adds `weight · (−ℓ̄_i ∇κ_i dMᵀ)`, where `dm` lists `(vertex, ∂M_i/∂x_vertex)` (or the
/// velocity gradient) pairs.
pub fn add_moment_gradient(
    state: &RodState<'_>,
    i: usize,
    weight: f64,
    dm: &[(usize, Vec2)],
    jac: &mut JacobianBlocks,
) {
    let c = -weight * state.rest.voronoi[i];
    let g = &state.geometry.curvature_gradient[i];
    for (a, ga) in hinge_vertices(state, i).into_iter().zip(g) {
        for &(b, gb) in dm {
            jac.add(a, b, ga * gb.transpose() * c);
        }
    }
}

/// Adds `weight · (−ℓ̄_i M_i ∇²κ_i)` (pass `weight · M_i` as `weighted_moment`).
pub fn add_moment_curvature(
    state: &RodState<'_>,
    i: usize,
    weighted_moment: f64,
    jac: &mut JacobianBlocks,
) {
    let voronoi = state.rest.voronoi[i];
    let h = state.geometry.curvature_hessian(i, voronoi);
    let c = -weighted_moment * voronoi;
    let vertices = hinge_vertices(state, i);
    for (a, row) in vertices.iter().zip(&h) {
        for (b, block) in vertices.iter().zip(row) {
            jac.add(*a, *b, block * c);
        }
    }
}

/// `∇κ_i` as `(vertex, gradient)` pairs over the hinge's three vertices.
#[inline]
pub fn curvature_gradient_pairs(state: &RodState<'_>, i: usize) -> [(usize, Vec2); 3] {
    let g = &state.geometry.curvature_gradient[i];
    let v = hinge_vertices(state, i);
    [(v[0], g[0]), (v[1], g[1]), (v[2], g[2])]
}
