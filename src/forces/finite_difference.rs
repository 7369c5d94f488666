//! Jacobians of any force by central finite differences, and a check of a force's own
//! Jacobian against them.
//!
//! [`Force::add_jacobian`] defaults to
//! [`finite_difference_jacobian`], so that a force written outside the crate runs before
//! its analytic Jacobian exists; [`check_jacobian`] then tells how far an analytic one is
//! from the finite differences. Both cost `8N` evaluations of the force (each vertex
//! coordinate moved both ways, in position and in velocity): `O(N²)` for a force of
//! `O(N)` cost, fine for prototypes and checks on small rods, not for production runs.

use super::{Force, JacobianBlocks, JacobianScale, RodState};
use crate::{Mat2, Vec2};

/// Relative step of the central differences, `ε^{1/3}` (which balances the truncation
/// error, `O(h²)`, against round-off, `O(ε/h)`), times the positions' extent (or the
/// velocities' largest component, at least 1 velocity unit).
const RELATIVE_STEP: f64 = 6.055e-6;

/// Adds `scale.position · ∂F/∂x + scale.velocity · ∂F/∂v` of `force` at `state` by
/// central differences. A block is added only where the force at a vertex changes at all
/// when another vertex moves (bit for bit: a force's value at vertex `i` that does not
/// depend on vertex `j` is recomputed identically), so a local force keeps its band.
pub fn finite_difference_jacobian<F: Force + ?Sized>(
    force: &F,
    state: &RodState<'_>,
    scale: JacobianScale,
    jac: &mut JacobianBlocks,
) {
    let n = state.positions.len();
    let extent = state
        .positions
        .iter()
        .fold(0.0f64, |m, p| m.max(p.amax()))
        .max(f64::MIN_POSITIVE);
    let speed = state.velocities.iter().fold(1.0f64, |m, v| m.max(v.amax()));
    let mut x = state.positions.to_vec();
    let mut v = state.velocities.to_vec();
    // The state's geometry holds the clamps' tangents and rates at its time.
    let mut geometry = state.geometry.clone();
    let (mut plus, mut minus) = (vec![Vec2::zeros(); n], vec![Vec2::zeros(); n]);
    let mut columns = [vec![Vec2::zeros(); n], vec![Vec2::zeros(); n]];
    for (in_velocity, weight, step) in [
        (false, scale.position, RELATIVE_STEP * extent),
        (true, scale.velocity, RELATIVE_STEP * speed),
    ] {
        if weight == 0.0 {
            continue;
        }
        geometry.update(&x, &state.rest.voronoi);
        for j in 0..n {
            for (c, column) in columns.iter_mut().enumerate() {
                for (sign, out) in [(1.0, &mut plus), (-1.0, &mut minus)] {
                    let moved = if in_velocity { &mut v } else { &mut x };
                    let original = moved[j][c];
                    moved[j][c] = original + sign * step;
                    if !in_velocity {
                        geometry.update(&x, &state.rest.voronoi);
                    }
                    out.fill(Vec2::zeros());
                    let at = RodState {
                        rest: state.rest,
                        positions: &x,
                        velocities: &v,
                        geometry: &geometry,
                        time: state.time,
                    };
                    force.add_force(&at, out);
                    let moved = if in_velocity { &mut v } else { &mut x };
                    moved[j][c] = original;
                }
                for ((d, p), m) in column.iter_mut().zip(&plus).zip(&minus) {
                    *d = if p == m {
                        Vec2::zeros()
                    } else {
                        (p - m) / (2.0 * step)
                    };
                }
            }
            for (i, (&a, &b)) in columns[0].iter().zip(&columns[1]).enumerate() {
                if a != Vec2::zeros() || b != Vec2::zeros() {
                    jac.add(i, j, Mat2::from_columns(&[a, b]) * weight);
                }
            }
        }
    }
}

/// How far a force's Jacobians are from its finite differences: the largest entry of
/// the difference over the largest entry of either, for `∂F/∂x` and `∂F/∂v` (0 where
/// both vanish). A correct analytic Jacobian is within about 10⁻⁷ of them on a smooth,
/// well-resolved state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JacobianCheck {
    /// Relative difference of `∂F/∂x`.
    pub position: f64,
    /// Relative difference of `∂F/∂v`.
    pub velocity: f64,
}

/// Compares `force`'s [`add_jacobian`](Force::add_jacobian) at `state` with
/// [`finite_difference_jacobian`] (dense, so for rods of up to a few hundred vertices).
pub fn check_jacobian<F: Force + ?Sized>(force: &F, state: &RodState<'_>) -> JacobianCheck {
    let polyline = state.rest.polyline;
    let n = state.positions.len();
    let dense = |blocks: &JacobianBlocks| {
        let mut m = vec![0.0; 4 * n * n];
        for (i, j, b) in blocks.iter() {
            for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                m[(2 * i + r) * 2 * n + 2 * j + c] += b[(r, c)];
            }
        }
        m
    };
    let difference = |scale: JacobianScale| {
        let mut analytic = JacobianBlocks::new(polyline);
        force.add_jacobian(state, scale, &mut analytic);
        let mut numeric = JacobianBlocks::new(polyline);
        finite_difference_jacobian(force, state, scale, &mut numeric);
        let (a, b) = (dense(&analytic), dense(&numeric));
        let size = a.iter().chain(&b).fold(0.0f64, |m, x| m.max(x.abs()));
        let gap = a
            .iter()
            .zip(&b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        if size == 0.0 { 0.0 } else { gap / size }
    };
    JacobianCheck {
        position: difference(JacobianScale {
            position: 1.0,
            velocity: 0.0,
        }),
        velocity: difference(JacobianScale {
            position: 0.0,
            velocity: 1.0,
        }),
    }
}
