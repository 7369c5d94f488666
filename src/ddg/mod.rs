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
mod nearest;
mod polyline;
mod turning;

pub use area::{area, area_gradient, area_hessian_block, centroid};
pub use ccd::{PointSegmentMotion, point_segment_distance};
pub use geometry::CurveGeometry;
pub use intersection::{crossing_filaments, segments_intersect, self_intersects};
pub use nearest::Nearest;
pub use polyline::{Closure, Polyline};
pub use turning::{
    angle_gradient, angle_hessian, turning_angle, turning_angle_gradient, turning_angle_hessian,
};

use crate::Vec2;

/// Edge vector `e_k = x_{k+1} − x_k` (on a periodic filament `x_0 + W − x_{N−1}` for
/// the last edge, with the period vector `W` from `points`' last entry).
#[inline]
pub fn edge(polyline: Polyline, points: &[Vec2], k: usize) -> Vec2 {
    let (a, b) = polyline.edge_vertices(k);
    let e = points[b] - points[a];
    match polyline.period_index() {
        // The seam: the edge that wraps back to vertex 0.
        Some(w) if b == 0 => e + points[w],
        _ => e,
    }
}

/// Edge vectors `e_k = x_{k+1} − x_k` (see [`edge`]), written into `out` (length = edge
/// count).
pub fn edges(polyline: Polyline, points: &[Vec2], out: &mut [Vec2]) {
    debug_assert_eq!(out.len(), polyline.edge_count());
    for (k, e) in out.iter_mut().enumerate() {
        *e = edge(polyline, points, k);
    }
}

/// Edge lengths `ℓ_k = |e_k|`.
pub fn edge_lengths(polyline: Polyline, points: &[Vec2]) -> Vec<f64> {
    (0..polyline.edge_count())
        .map(|k| edge(polyline, points, k).norm())
        .collect()
}

/// Total length `L = Σ_k ℓ_k`.
pub fn total_length(polyline: Polyline, points: &[Vec2]) -> f64 {
    edge_lengths(polyline, points).iter().sum()
}

/// Voronoi (dual) lengths `ℓ̄_i = (ℓ_{i−1} + ℓ_i)/2` from edge lengths; an end vertex
/// of an open polyline gets half of its single edge. The `ℓ̄_i` sum to the total length.
/// One per entry of the vertex arrays: the period vector of a periodic filament gets 0,
/// so that it has no mass and takes no force per unit length.
pub fn voronoi_lengths(polyline: Polyline, lengths: &[f64]) -> Vec<f64> {
    debug_assert_eq!(lengths.len(), polyline.edge_count());
    (0..polyline.entries())
        .map(|i| {
            if i == polyline.vertices {
                return 0.0;
            }
            let before = polyline.edge_before(i).map_or(0.0, |k| lengths[k]);
            let after = polyline.edge_after(i).map_or(0.0, |k| lengths[k]);
            0.5 * (before + after)
        })
        .collect()
}

/// Unit tangents `[t(0), t(L)]` at the two ends of an open polyline, to second order
/// in the edge length: an end edge's direction is the tangent at its midpoint, and over
/// the half edge to the end the tangent turns by about half the turning angle at the
/// neighbouring vertex, `θ(0) ≈ θ(e_0) − φ_1/2`, `θ(L) ≈ θ(e_{N−2}) + φ_{N−2}/2`. A single
/// edge gives its own direction at both ends; fewer than two vertices give `x̂`.
pub fn end_tangents(points: &[Vec2]) -> [Vec2; 2] {
    let n = points.len();
    if n < 2 {
        return [Vec2::x(); 2];
    }
    let (first, last) = (points[1] - points[0], points[n - 1] - points[n - 2]);
    let (start_turn, end_turn) = if n >= 3 {
        (
            turning_angle(first, points[2] - points[1]),
            turning_angle(points[n - 2] - points[n - 3], last),
        )
    } else {
        (0.0, 0.0)
    };
    let rotate = |e: Vec2, angle: f64| {
        let (sin, cos) = angle.sin_cos();
        let u = e.normalize();
        Vec2::new(cos * u.x - sin * u.y, sin * u.x + cos * u.y)
    };
    [
        rotate(first, -0.5 * start_turn),
        rotate(last, 0.5 * end_turn),
    ]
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
