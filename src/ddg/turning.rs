//! Signed turning angles and their derivatives.
//!
//! With `a = x_i − x_{i−1}` and `b = x_{i+1} − x_i`, the turning angle at vertex `i` is
//! `φ_i = atan2(a × b, a · b) ∈ (−π, π]`, robust for any angle. Writing `θ(a)` for the
//! polar angle of `a`, `φ = θ(b) − θ(a)` locally, and
//!
//! * `∇θ(a) = J a / |a|²`,
//! * `∇²θ(a) = J / |a|² − 2 (J a) aᵀ / |a|⁴` (symmetric).

use super::{cross, perp};
use crate::{Mat2, Vec2};

/// The signed turning angle from edge vector `a` to edge vector `b` (radians).
///
/// Evaluated with the `libm` crate's `atan2` (FreeBSD's msun, accurate to < 1 ulp), not
/// the platform's: it runs at every hinge in every Newton iteration, where it is about
/// twice as fast as glibc's correctly rounded one (measured: 14 vs 25 ns per call), and
/// it gives the same angles on every platform, whatever its math library.
#[inline]
pub fn turning_angle(a: Vec2, b: Vec2) -> f64 {
    libm::atan2(cross(a, b), a.dot(&b))
}

/// Gradient of the polar angle of `a`: `∇θ(a) = J a / |a|²` (1/length).
#[inline]
pub fn angle_gradient(a: Vec2) -> Vec2 {
    perp(a) / a.norm_squared()
}

/// Hessian of the polar angle of `a`: `J/|a|² − 2 (J a) aᵀ/|a|⁴` (1/length²).
#[inline]
pub fn angle_hessian(a: Vec2) -> Mat2 {
    let a2 = a.norm_squared();
    let j = Mat2::new(0.0, -1.0, 1.0, 0.0);
    j / a2 - perp(a) * a.transpose() * (2.0 / (a2 * a2))
}

/// Gradient of `φ_i` with respect to `(x_{i−1}, x_i, x_{i+1})`:
/// `(∇θ(a), −∇θ(a) − ∇θ(b), ∇θ(b))`.
#[inline]
pub fn turning_angle_gradient(a: Vec2, b: Vec2) -> [Vec2; 3] {
    let ga = angle_gradient(a);
    let gb = angle_gradient(b);
    [ga, -ga - gb, gb]
}

/// Hessian of `φ_i` as 3×3 blocks over `(x_{i−1}, x_i, x_{i+1})`:
/// `[[−Hₐ, Hₐ, 0], [Hₐ, −Hₐ + H_b, −H_b], [0, −H_b, H_b]]` with `H = ∇²θ`.
#[inline]
pub fn turning_angle_hessian(a: Vec2, b: Vec2) -> [[Mat2; 3]; 3] {
    let ha = angle_hessian(a);
    let hb = angle_hessian(b);
    let zero = Mat2::zeros();
    [[-ha, ha, zero], [ha, hb - ha, -hb], [zero, -hb, hb]]
}
