//! Prescribed motions as functions of time: a driven end's (or obstacle's) displacement
//! from where it started, and a clamp's turn from its initial direction.

use std::ops::{Add, Mul, Sub};
use std::sync::Arc;

use crate::Vec2;

/// A piecewise-linear function of time: from the zero value at t = 0 through the knots
/// `(t_k, y_k)` (times increasing, after 0), constant after the last. Without knots it
/// stays zero.
#[derive(Clone, Debug, PartialEq)]
pub struct Path<T>(pub Arc<[(f64, T)]>);

impl<T> Path<T>
where
    T: Copy + Default + Add<Output = T> + Sub<Output = T> + Mul<f64, Output = T>,
{
    /// A path through `knots`.
    pub fn new(knots: impl IntoIterator<Item = (f64, T)>) -> Self {
        Self(knots.into_iter().collect())
    }

    /// The path that stays zero.
    pub fn zero() -> Self {
        Self(Arc::from([]))
    }

    /// Whether it stays zero.
    pub fn is_zero(&self) -> bool {
        self.0.is_empty()
    }

    /// The knots with the start `(0, 0)` first.
    fn knots(&self) -> impl Iterator<Item = (f64, T)> + '_ {
        std::iter::once((0.0, T::default())).chain(self.0.iter().copied())
    }

    /// The knots' times, at which the rate changes.
    pub fn knot_times(&self) -> impl Iterator<Item = f64> + '_ {
        self.0.iter().map(|&(t, _)| t)
    }

    /// The value at time `t ≥ 0`.
    pub fn at(&self, t: f64) -> T {
        let mut previous = (0.0, T::default());
        for (tk, yk) in self.knots() {
            if t < tk {
                let (t0, y0) = previous;
                return y0 + (yk - y0) * ((t - t0) / (tk - t0));
            }
            previous = (tk, yk);
        }
        previous.1
    }

    /// The rate of change at time `t` (the one after `t` at a knot).
    pub fn rate_at(&self, t: f64) -> T {
        let mut previous = (0.0, T::default());
        for (tk, yk) in self.knots() {
            if t < tk {
                return (yk - previous.1) * (1.0 / (tk - previous.0));
            }
            previous = (tk, yk);
        }
        T::default()
    }
}

/// A held vertex's prescribed motion.
#[derive(Clone, Debug, PartialEq)]
pub enum Motion {
    /// Moving at `velocity` (length/time) until the time `until`, then still.
    Steady {
        /// Velocity while moving.
        velocity: Vec2,
        /// When the motion stops.
        until: f64,
    },
    /// Along a piecewise-linear path of displacements `d_k` (length) reached at times
    /// `t_k`, from no displacement at t = 0; still after the last.
    Path(Path<Vec2>),
}

impl Motion {
    /// No motion: held where it started.
    pub const STILL: Self = Self::Steady {
        velocity: Vec2::new(0.0, 0.0),
        until: 0.0,
    };

    /// Whether it stays where it started.
    pub fn is_still(&self) -> bool {
        matches!(self, Self::Steady { velocity, until } if *velocity == Vec2::zeros() || *until <= 0.0)
    }

    /// The times strictly between `t0` and `t1` at which its velocity changes, in order.
    pub fn kinks_between(&self, t0: f64, t1: f64) -> impl Iterator<Item = f64> + '_ {
        let (until, path) = match self {
            Self::Steady { until, .. } => (Some(*until), None),
            Self::Path(path) => (None, Some(path)),
        };
        until
            .into_iter()
            .chain(path.into_iter().flat_map(Path::knot_times))
            .filter(move |&t| t0 < t && t < t1)
    }

    /// The displacement at time `t ≥ 0` from where it started.
    pub fn displacement(&self, t: f64) -> Vec2 {
        match self {
            Self::Steady { velocity, until } => velocity * t.min(*until),
            Self::Path(path) => path.at(t),
        }
    }

    /// The prescribed velocity at time `t` (the one after `t` at a knot).
    pub fn velocity_at(&self, t: f64) -> Vec2 {
        match self {
            Self::Steady { velocity, until } if t < *until => *velocity,
            Self::Steady { .. } => Vec2::zeros(),
            Self::Path(path) => path.rate_at(t),
        }
    }

    /// The displacement over `[t0, t1]` divided by `t1 − t0`: exact for the piecewise-
    /// linear motion, even across its knots and its stop.
    pub fn mean_velocity(&self, t0: f64, t1: f64) -> Vec2 {
        match self {
            Self::Steady { velocity, until } => {
                velocity * ((t1.min(*until) - t0.min(*until)) / (t1 - t0))
            }
            Self::Path(_) => (self.displacement(t1) - self.displacement(t0)) / (t1 - t0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_is_followed_piecewise_linearly_then_held() {
        let path = Motion::Path(Path::new([
            (1.0, Vec2::new(-0.1, 0.0)),
            (3.0, Vec2::new(0.1, 0.2)),
        ]));
        assert_eq!(path.displacement(0.0), Vec2::zeros());
        assert!((path.displacement(0.5) - Vec2::new(-0.05, 0.0)).norm() < 1e-15);
        assert!((path.displacement(2.0) - Vec2::new(0.0, 0.1)).norm() < 1e-15);
        assert_eq!(path.displacement(7.0), Vec2::new(0.1, 0.2));
        assert_eq!(path.velocity_at(0.2), Vec2::new(-0.1, 0.0));
        assert_eq!(path.velocity_at(1.0), Vec2::new(0.1, 0.1));
        assert_eq!(path.velocity_at(3.0), Vec2::zeros());
        // Across a knot the mean velocity is the chord's.
        let mean = path.mean_velocity(0.5, 1.5);
        assert!((mean - Vec2::new(0.0, 0.05)).norm() < 1e-15, "{mean:?}");
        let steady = Motion::Steady {
            velocity: Vec2::new(0.2, 0.0),
            until: 1.0,
        };
        assert_eq!(steady.displacement(3.0), Vec2::new(0.2, 0.0));
        assert_eq!(steady.mean_velocity(0.5, 1.5), Vec2::new(0.1, 0.0));
    }
}
