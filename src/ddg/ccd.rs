//! Continuous collision detection between a moving point and a moving segment: the
//! conservative time of impact of *additive CCD* (Li, Kaufman & Jiang, "Codimensional
//! incremental potential contact", 2021), which cannot miss a crossing in floating
//! point the way the roots of a collinearity polynomial can.
//!
//! A point `p(τ)` and a segment `[a(τ), b(τ)]` move linearly over `τ ∈ [0, 1]`. Every
//! point of the segment is a convex combination of its ends, so the distance
//! `d(τ) = dist(p(τ), [a(τ), b(τ)])` changes at most at the rate
//! `L = |Δp| + max(|Δa|, |Δb|)`: from a time where `d > g` it stays above `g` for another
//! `(d − g)/L`. Stepping by that bound, with `g` a fraction of the starting distance,
//! reaches either `τ = 1` (no impact) or a time at which the gap no longer closes
//! measurably: a lower bound of the time at which `d` first falls to `g`.

use crate::Vec2;

/// The distance from `p` to the segment `[a, b]`.
pub fn point_segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let e = b - a;
    let length_squared = e.norm_squared();
    let t = if length_squared > 0.0 {
        ((p - a).dot(&e) / length_squared).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + e * t)).norm()
}

/// A point and a segment moving linearly from `start` to `end` positions (`[p, a, b]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointSegmentMotion {
    /// Point and segment ends at `τ = 0`.
    pub start: [Vec2; 3],
    /// Point and segment ends at `τ = 1`.
    pub end: [Vec2; 3],
}

/// Steps of the additive iteration before its time is returned as the bound (each
/// closes the remaining gap by a fixed fraction near a grazing approach).
const MAX_STEPS: usize = 64;

/// Once a step would advance the time by less than this, the gap is taken as closed.
const TIME_RESOLUTION: f64 = 1e-9;

impl PointSegmentMotion {
    /// Positions at `τ`.
    pub fn at(&self, tau: f64) -> [Vec2; 3] {
        std::array::from_fn(|k| self.start[k] + (self.end[k] - self.start[k]) * tau)
    }

    /// The distance at `τ`.
    pub fn distance(&self, tau: f64) -> f64 {
        let [p, a, b] = self.at(tau);
        point_segment_distance(p, a, b)
    }

    /// The earliest `τ ∈ [0, 1)` by which the distance may have fallen to `keep` times
    /// its value at `τ = 0` — a lower bound: on `[0, τ]` the distance stays above that —
    /// or `None` if it stays above over the whole motion. `keep` is in `(0, 1)`.
    pub fn time_of_impact(&self, keep: f64) -> Option<f64> {
        self.time_of_approach(keep, 0.0)
    }

    /// [`Self::time_of_impact`] for a point of radius `radius` (a disc about it): the
    /// earliest `τ` by which the gap `d − radius` may have fallen to `keep` times its
    /// value at `τ = 0` (which must be positive), the gap changing no faster than `d`.
    pub fn time_of_approach(&self, keep: f64, radius: f64) -> Option<f64> {
        let g0 = self.distance(0.0) - radius;
        let gap = keep * g0;
        let rate = (self.end[0] - self.start[0]).norm()
            + (self.end[1] - self.start[1])
                .norm()
                .max((self.end[2] - self.start[2]).norm());
        if rate == 0.0 {
            return None;
        }
        let (mut tau, mut g) = (0.0, g0);
        for _ in 0..MAX_STEPS {
            let advance = (g - gap) / rate;
            if advance < TIME_RESOLUTION {
                return Some(tau);
            }
            tau += advance;
            if tau >= 1.0 {
                return None;
            }
            g = self.distance(tau) - radius;
        }
        Some(tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn vec2() -> impl Strategy<Value = Vec2> {
        (-1.0f64..1.0, -1.0f64..1.0).prop_map(|(x, y)| Vec2::new(x, y))
    }

    #[test]
    fn the_distance_to_a_segment_is_to_its_nearest_point() {
        let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0));
        assert_eq!(point_segment_distance(Vec2::new(1.0, 0.5), a, b), 0.5);
        assert_eq!(point_segment_distance(Vec2::new(-3.0, 4.0), a, b), 5.0);
        assert_eq!(point_segment_distance(Vec2::new(5.0, -4.0), a, b), 5.0);
        assert_eq!(
            point_segment_distance(Vec2::new(1.0, 1.0), a, a),
            2f64.sqrt()
        );
    }

    #[test]
    fn a_point_moving_through_a_segment_is_stopped_before_it() {
        // Straight through the middle at τ = 0.5; with keep = 0.1 the bound is where
        // the distance is 0.1 of the start's 1, at τ = 0.45.
        let motion = PointSegmentMotion {
            start: [
                Vec2::new(0.0, 1.0),
                Vec2::new(-1.0, 0.0),
                Vec2::new(1.0, 0.0),
            ],
            end: [
                Vec2::new(0.0, -1.0),
                Vec2::new(-1.0, 0.0),
                Vec2::new(1.0, 0.0),
            ],
        };
        let tau = motion.time_of_impact(0.1).expect("an impact");
        assert!((0.44..=0.45).contains(&tau), "{tau}");
        assert!(motion.distance(tau) >= 0.1 - 1e-12);
        // Passing beside the segment's end is no impact.
        let beside = PointSegmentMotion {
            start: [
                Vec2::new(1.5, 1.0),
                Vec2::new(-1.0, 0.0),
                Vec2::new(1.0, 0.0),
            ],
            end: [
                Vec2::new(1.5, -1.0),
                Vec2::new(-1.0, 0.0),
                Vec2::new(1.0, 0.0),
            ],
        };
        assert_eq!(beside.time_of_impact(0.1), None);
    }

    proptest! {
        /// Up to the bound the distance never falls below `keep` of its start (sampled
        /// densely), and where there is no bound it stays above it over the whole motion
        /// — so a crossing, which takes the distance through zero, is never missed.
        #[test]
        fn the_time_of_impact_is_conservative(
            start in proptest::array::uniform3(vec2()),
            end in proptest::array::uniform3(vec2()),
            keep in 0.05f64..0.5,
        ) {
            let motion = PointSegmentMotion { start, end };
            let d0 = motion.distance(0.0);
            prop_assume!(d0 > 1e-6);
            let tau = motion.time_of_impact(keep);
            let until = tau.unwrap_or(1.0);
            for k in 0..=2000 {
                let s = until * k as f64 / 2000.0;
                prop_assert!(motion.distance(s) >= keep * d0 * (1.0 - 1e-9),
                    "distance {} at {s} below {} (bound {tau:?})", motion.distance(s), keep * d0);
            }
        }

        /// The same for a disc of `radius` about the point: its gap to the segment stays
        /// above `keep` of the starting gap up to the bound.
        #[test]
        fn the_time_of_approach_of_a_disc_is_conservative(
            start in proptest::array::uniform3(vec2()),
            end in proptest::array::uniform3(vec2()),
            keep in 0.05f64..0.5,
            fraction in 0.0f64..0.9,
        ) {
            let motion = PointSegmentMotion { start, end };
            let radius = fraction * motion.distance(0.0);
            let g0 = motion.distance(0.0) - radius;
            prop_assume!(g0 > 1e-6);
            let tau = motion.time_of_approach(keep, radius);
            let until = tau.unwrap_or(1.0);
            for k in 0..=2000 {
                let s = until * k as f64 / 2000.0;
                prop_assert!(motion.distance(s) - radius >= keep * g0 * (1.0 - 1e-9),
                    "gap {} at {s} below {} (bound {tau:?})", motion.distance(s) - radius, keep * g0);
            }
        }
    }
}
