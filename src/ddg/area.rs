//! Enclosed area (shoelace formula) and centroid of a closed polyline.
//!
//! `Area = ½ Σ_i x_i × x_{i+1}`, positive for counter-clockwise vertex order.
//! `∂Area/∂x_i = −½ J (x_{i+1} − x_{i−1})`; its Hessian is constant, with blocks
//! `∂²Area/∂x_i∂x_{i+1} = −½ J` and `∂²Area/∂x_{i+1}∂x_i = +½ J`.

use super::{cross, perp};
use crate::{Mat2, Vec2};

/// Signed enclosed area of a closed polyline (length²).
pub fn area(points: &[Vec2]) -> f64 {
    let n = points.len();
    0.5 * (0..n)
        .map(|i| cross(points[i], points[(i + 1) % n]))
        .sum::<f64>()
}

/// Gradient of the enclosed area with respect to every vertex (length).
pub fn area_gradient(points: &[Vec2], out: &mut [Vec2]) {
    let n = points.len();
    for (i, g) in out.iter_mut().enumerate() {
        let next = points[(i + 1) % n];
        let prev = points[(i + n - 1) % n];
        *g = -0.5 * perp(next - prev);
    }
}

/// The Hessian block `∂²Area/∂x_i ∂x_{i+1} = −½ J` (its transpose is the block
/// `∂²Area/∂x_{i+1} ∂x_i`; all other blocks vanish).
pub fn area_hessian_block() -> Mat2 {
    Mat2::new(0.0, 0.5, -0.5, 0.0)
}

/// Weighted centroid `Σ w_i x_i / Σ w_i` (weights are usually Voronoi lengths, giving
/// the centre of mass of a uniform rod).
pub fn centroid(points: &[Vec2], weights: &[f64]) -> Vec2 {
    let total: f64 = weights.iter().sum();
    points
        .iter()
        .zip(weights)
        .map(|(x, w)| x * *w)
        .sum::<Vec2>()
        / total
}
