//! The prescribed motion of a held vertex: a driven end's displacement from where it
//! started, as a function of time.

use std::sync::Arc;

use crate::Vec2;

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
    /// Along a piecewise-linear path of displacements `d_k` reached at times `t_k`
    /// (increasing, after 0), from no displacement at t = 0; still after the last.
    Path(Arc<[(f64, Vec2)]>),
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
        let times: &[(f64, Vec2)] = match self {
            Self::Path(path) => path,
            Self::Steady { .. } => &[],
        };
        let until = match self {
            Self::Steady { until, .. } => Some(*until),
            Self::Path(_) => None,
        };
        until
            .into_iter()
            .chain(times.iter().map(|&(t, _)| t))
            .filter(move |&t| t0 < t && t < t1)
    }

    /// The path's knots with its start `(0, 0)` first.
    fn knots(path: &[(f64, Vec2)]) -> impl Iterator<Item = (f64, Vec2)> + Clone + '_ {
        std::iter::once((0.0, Vec2::zeros())).chain(path.iter().copied())
    }

    /// The displacement at time `t ≥ 0` from where it started.
    pub fn displacement(&self, t: f64) -> Vec2 {
        match self {
            Self::Steady { velocity, until } => velocity * t.min(*until),
            Self::Path(path) => {
                let knots = Self::knots(path);
                let mut previous = (0.0, Vec2::zeros());
                for (tk, dk) in knots {
                    if t < tk {
                        let (t0, d0) = previous;
                        return d0 + (dk - d0) * ((t - t0) / (tk - t0));
                    }
                    previous = (tk, dk);
                }
                previous.1
            }
        }
    }

    /// The prescribed velocity at time `t` (the one after `t` at a knot).
    pub fn velocity_at(&self, t: f64) -> Vec2 {
        match self {
            Self::Steady { velocity, until } if t < *until => *velocity,
            Self::Steady { .. } => Vec2::zeros(),
            Self::Path(path) => {
                let mut previous = (0.0, Vec2::zeros());
                for (tk, dk) in Self::knots(path) {
                    if t < tk {
                        return (dk - previous.1) / (tk - previous.0);
                    }
                    previous = (tk, dk);
                }
                Vec2::zeros()
            }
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
        let path =
            Motion::Path(vec![(1.0, Vec2::new(-0.1, 0.0)), (3.0, Vec2::new(0.1, 0.2))].into());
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
