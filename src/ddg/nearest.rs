//! The point of a segment `[a, b]` nearest a fixed point `c`, with the exact first and
//! second derivatives of the distance in the segment's ends.
//!
//! The nearest point is `q = (1 − t) a + t b`, `t = clamp((c − a)·e/ℓ², 0, 1)` with
//! `e = b − a`, `ℓ = |e|`; the distance `d = |q − c|` and the unit normal
//! `n = (q − c)/d` points from `c` to the segment. With the weights `w_a = 1 − t`,
//! `w_b = t`,
//!
//! `∂d/∂x_y = w_y n`, `∂²d/∂x_y∂x_z = n (∂w_y/∂x_z)ᵀ + w_y ∂n/∂x_z`.
//!
//! Inside the segment (`0 < t < 1`), with the unit tangent `τ = e/ℓ`,
//! `∂t/∂a = ((t − 1) τ + (d/ℓ) n)/ℓ`, `∂t/∂b = −(t τ + (d/ℓ) n)/ℓ` and
//! `∂n/∂a = τ nᵀ/ℓ = −∂n/∂b` (the normal turns with the segment). At an end (`t` clamped)
//! `t` is constant and `n` turns about `c` only with that end: `∂n/∂x_end = (I − n nᵀ)/d`.
//! The distance is C¹ across the switch; its Hessian jumps there.

use crate::{Mat2, Vec2};

/// The nearest point of a segment to a fixed point, with the derivatives of its
/// parameter and normal in the segment's ends `[a, b]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nearest {
    /// Its parameter `t ∈ [0, 1]` along the segment.
    pub t: f64,
    /// The distance `d > 0`.
    pub distance: f64,
    /// The unit normal `n` from the fixed point to the segment.
    pub normal: Vec2,
    /// `∂t/∂a`, `∂t/∂b`.
    pub dt: [Vec2; 2],
    /// `∂n/∂a`, `∂n/∂b`.
    pub dn: [Mat2; 2],
}

impl Nearest {
    /// The nearest point of `[a, b]` to `c`, or `None` if `c` lies on the segment.
    pub fn new(c: Vec2, a: Vec2, b: Vec2) -> Option<Self> {
        let e = b - a;
        let length_squared = e.norm_squared();
        let raw = if length_squared > 0.0 {
            (c - a).dot(&e) / length_squared
        } else {
            0.0
        };
        let t = raw.clamp(0.0, 1.0);
        let q = a + e * t;
        let distance = (q - c).norm();
        if distance == 0.0 {
            return None;
        }
        let normal = (q - c) / distance;
        let (dt, dn) = if raw > 0.0 && raw < 1.0 {
            let length = length_squared.sqrt();
            let tangent = e / length;
            let across = normal * (distance / length);
            let turn = tangent * normal.transpose() / length;
            (
                [
                    (tangent * (t - 1.0) + across) / length,
                    -(tangent * t + across) / length,
                ],
                [turn, -turn],
            )
        } else {
            let about = (Mat2::identity() - normal * normal.transpose()) / distance;
            let zero = Mat2::zeros();
            (
                [Vec2::zeros(); 2],
                if t == 0.0 {
                    [about, zero]
                } else {
                    [zero, about]
                },
            )
        };
        Some(Self {
            t,
            distance,
            normal,
            dt,
            dn,
        })
    }

    /// The weights `[w_a, w_b] = [1 − t, t]` of the ends in the nearest point: the
    /// distance's gradient is `w_y n` at end `y`.
    pub fn weights(&self) -> [f64; 2] {
        [1.0 - self.t, self.t]
    }

    /// `∂w_y/∂x_z`, indexed `[y][z]`.
    pub fn weight_gradients(&self) -> [[Vec2; 2]; 2] {
        [[-self.dt[0], -self.dt[1]], self.dt]
    }

    /// The distance's Hessian `∂²d/∂x_y∂x_z`, indexed `[y][z]` (symmetric).
    pub fn distance_hessian(&self) -> [[Mat2; 2]; 2] {
        let (w, dw) = (self.weights(), self.weight_gradients());
        std::array::from_fn(|y| {
            std::array::from_fn(|z| self.normal * dw[y][z].transpose() + self.dn[z] * w[y])
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn distance(c: Vec2, ends: [Vec2; 2]) -> f64 {
        Nearest::new(c, ends[0], ends[1]).unwrap().distance
    }

    fn vec2() -> impl Strategy<Value = Vec2> {
        (-1.0f64..1.0, -1.0f64..1.0).prop_map(|(x, y)| Vec2::new(x, y))
    }

    #[test]
    fn the_nearest_point_is_inside_or_at_an_end() {
        let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0));
        let inside = Nearest::new(Vec2::new(0.5, -1.0), a, b).unwrap();
        assert_eq!((inside.t, inside.distance), (0.25, 1.0));
        assert_eq!(inside.normal, Vec2::new(0.0, 1.0));
        let beyond = Nearest::new(Vec2::new(5.0, 4.0), a, b).unwrap();
        assert_eq!((beyond.t, beyond.distance), (1.0, 5.0));
        assert_eq!(Nearest::new(Vec2::new(1.0, 0.0), a, b), None);
    }

    proptest! {
        /// The gradient `w_y n` and the Hessian agree with central differences of the
        /// distance, inside the segment and beyond either end.
        #[test]
        fn derivatives_agree_with_finite_differences(
            c in vec2(), a in vec2(), b in vec2(),
        ) {
            let nearest = Nearest::new(c, a, b);
            prop_assume!(nearest.is_some_and(|n| n.distance > 0.05) && (b - a).norm() > 0.05);
            let nearest = nearest.expect("assumed");
            // Stay clear of the switch between inside and an end, where the Hessian jumps.
            let raw = (c - a).dot(&(b - a)) / (b - a).norm_squared();
            prop_assume!((raw.abs() > 0.02) && ((raw - 1.0).abs() > 0.02));
            let (w, hessian) = (nearest.weights(), nearest.distance_hessian());
            let ends = [a, b];
            let step = 1e-6;
            for y in 0..2 {
                for i in 0..2 {
                    let shifted = |s: f64| {
                        let mut e = ends;
                        e[y][i] += s;
                        e
                    };
                    let gradient = (distance(c, shifted(step)) - distance(c, shifted(-step)))
                        / (2.0 * step);
                    prop_assert!((gradient - w[y] * nearest.normal[i]).abs() < 1e-7);
                    let plus = Nearest::new(c, shifted(step)[0], shifted(step)[1]).unwrap();
                    let minus = Nearest::new(c, shifted(-step)[0], shifted(-step)[1]).unwrap();
                    for (z, row) in hessian.iter().enumerate() {
                        // Column i of ∂(∇_z d)/∂x_y, from the gradients either side.
                        let column = (plus.normal * plus.weights()[z]
                            - minus.normal * minus.weights()[z])
                            / (2.0 * step);
                        let exact = row[y].column(i);
                        prop_assert!((column - exact).norm() < 1e-5 * (1.0 + exact.norm()),
                            "∂²d/∂x_{z}∂x_{y}[{i}]: {column:?} against {exact:?}");
                    }
                }
            }
        }
    }
}
