//! Discrete differential geometry of planar polylines.
//!
//! Pure functions over slices of vertices. Every quantity that a force or constraint
//! differentiates has its analytic gradient (and, where the integrator needs it, its
//! Hessian) beside it, and all of them are checked against finite differences in
//! `tests/ddg_gradients.rs`.
//!
//! Conventions (see the crate docs): vertices of a ring are ordered counter-clockwise,
//! edge `k` runs from vertex `k` to vertex `k + 1` (indices modulo `N` on a ring), the
//! turning angle `φ_i` at vertex `i` is the signed angle from edge `i − 1` to edge `i`
//! (positive when the curve turns left), and the curvature has the paper's sign,
//! `κ_i = −φ_i / ℓ̄_i`, so a counter-clockwise circle of radius `r` has `κ = −1/r`.

mod area;
mod ccd;
mod geometry;
mod intersection;
mod polyline;
mod turning;

pub use area::{area, area_gradient, area_hessian_block, centroid};
pub use ccd::{PointSegmentMotion, point_segment_distance};
pub use geometry::CurveGeometry;
pub use intersection::{segments_intersect, self_intersects};
pub use polyline::{Closure, Polyline};
pub use turning::{
    angle_gradient, angle_hessian, turning_angle, turning_angle_gradient, turning_angle_hessian,
};

use crate::Vec2;

/// Edge vectors `e_k = x_{k+1} − x_k`, written into `out` (length = edge count).
pub fn edges(polyline: Polyline, points: &[Vec2], out: &mut [Vec2]) {
    debug_assert_eq!(out.len(), polyline.edge_count());
    for (k, e) in out.iter_mut().enumerate() {
        let (a, b) = polyline.edge_vertices(k);
        *e = points[b] - points[a];
    }
}

/// Edge lengths `ℓ_k = |x_{k+1} − x_k|`.
pub fn edge_lengths(polyline: Polyline, points: &[Vec2]) -> Vec<f64> {
    (0..polyline.edge_count())
        .map(|k| {
            let (a, b) = polyline.edge_vertices(k);
            (points[b] - points[a]).norm()
        })
        .collect()
}

/// Total length `L = Σ_k ℓ_k`.
pub fn total_length(polyline: Polyline, points: &[Vec2]) -> f64 {
    edge_lengths(polyline, points).iter().sum()
}

/// Voronoi (dual) lengths `ℓ̄_i = (ℓ_{i−1} + ℓ_i)/2` from edge lengths; an end vertex
/// of an open polyline gets half of its single edge. The `ℓ̄_i` sum to the total length.
pub fn voronoi_lengths(polyline: Polyline, lengths: &[f64]) -> Vec<f64> {
    debug_assert_eq!(lengths.len(), polyline.edge_count());
    (0..polyline.vertices)
        .map(|i| {
            let before = polyline.edge_before(i).map_or(0.0, |k| lengths[k]);
            let after = polyline.edge_after(i).map_or(0.0, |k| lengths[k]);
            0.5 * (before + after)
        })
        .collect()
}

/// Discrete curvature `κ_i = −φ_i / ℓ̄_i` at every vertex, in the paper's sign (units 1/length).
///
/// End vertices of an open polyline carry no turning angle; their curvature is zero,
/// the natural (moment-free) boundary value.
pub fn curvatures(polyline: Polyline, points: &[Vec2], voronoi: &[f64]) -> Vec<f64> {
    (0..polyline.vertices)
        .map(|i| match polyline.neighbours(i) {
            Some((p, n)) => {
                -turning_angle(points[i] - points[p], points[n] - points[i]) / voronoi[i]
            }
            None => 0.0,
        })
        .collect()
}

/// Central arclength derivative of a vertex field, `(D_s f)_i = (f_{i+1} − f_{i−1}) /
/// (ℓ_{i−1} + ℓ_i)`, at every vertex that has two neighbours (zero at open ends).
pub fn arclength_derivative(polyline: Polyline, values: &[f64], lengths: &[f64]) -> Vec<f64> {
    (0..polyline.vertices)
        .map(|i| match polyline.neighbours(i) {
            Some((p, n)) => {
                let span = lengths[polyline.edge_before(i).unwrap()]
                    + lengths[polyline.edge_after(i).unwrap()];
                (values[n] - values[p]) / span
            }
            None => 0.0,
        })
        .collect()
}

/// The rotation by +90°, `J (x, y) = (−y, x)`; the normal is `n = J t`.
#[inline]
pub fn perp(v: Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

/// The planar cross product `a × b = a_x b_y − a_y b_x`.
#[inline]
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}
