//! Supports of an open filament's ends: free, pinned, clamped, roller and sliding clamp,
//! optionally driven (a pinned or clamped end moving at a prescribed velocity, then held).

use serde::{Deserialize, Serialize};

use crate::ddg::{Polyline, perp};
use crate::{Mat2, Vec2};

/// The condition at one end of an open filament (scenario files spell it in lowercase).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EndCondition {
    /// No force and no moment at the end (default).
    #[default]
    Free,
    /// The end vertex is held in place; the filament turns freely about it.
    Pinned,
    /// The end vertex and the direction of the end edge are held (the two end vertices
    /// are fixed).
    Clamped,
    /// The end vertex may slide along the initial end tangent but not across it
    /// (a pin on rails: with a pinned other end, the classical Euler column).
    Roller,
    /// The end edge keeps its initial direction and may slide along it (a clamp on rails).
    Sliding,
}

impl EndCondition {
    /// How many vertices from the end this condition holds in some direction.
    pub fn held_vertex_count(self) -> usize {
        match self {
            Self::Free => 0,
            Self::Pinned | Self::Roller => 1,
            Self::Clamped | Self::Sliding => 2,
        }
    }
}

/// One end's support: its condition and, for a pinned or clamped end, a prescribed
/// motion (velocity until a time, then held where it got to).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndSupport {
    /// The condition.
    pub condition: EndCondition,
    /// Velocity of a pinned or clamped end (length/time). Default zero.
    pub velocity: Vec2,
    /// Time at which the prescribed motion stops. Default: never.
    pub until: f64,
}

impl Default for EndSupport {
    fn default() -> Self {
        Self {
            condition: EndCondition::Free,
            velocity: Vec2::zeros(),
            until: f64::INFINITY,
        }
    }
}

impl EndSupport {
    /// A support without prescribed motion.
    pub fn held(condition: EndCondition) -> Self {
        Self {
            condition,
            ..Default::default()
        }
    }
}

/// Supports at the two ends (`start` at vertex 0, `end` at vertex `N − 1`) of an open
/// filament; a ring has none.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Boundary {
    /// Support at `s = 0`.
    pub start: EndSupport,
    /// Support at `s = L`.
    pub end: EndSupport,
}

/// How one vertex is held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Support {
    /// Not held.
    Free,
    /// Position prescribed: moving at `velocity` until `until`, then still.
    Fixed {
        /// Velocity while moving.
        velocity: Vec2,
        /// When the motion stops.
        until: f64,
    },
    /// Held across the unit direction `normal` (fixed in the lab), free along it.
    Across {
        /// The held direction.
        normal: Vec2,
    },
}

impl Support {
    /// The projector onto the free directions: `I`, `0`, or `I − n nᵀ`.
    pub fn free_projector(&self) -> Mat2 {
        match self {
            Self::Free => Mat2::identity(),
            Self::Fixed { .. } => Mat2::zeros(),
            Self::Across { normal } => Mat2::identity() - normal * normal.transpose(),
        }
    }

    /// The prescribed velocity at time `t` (zero except for a moving fixed vertex).
    pub fn velocity_at(&self, t: f64) -> Vec2 {
        match self {
            Self::Fixed { velocity, until } if t < *until => *velocity,
            _ => Vec2::zeros(),
        }
    }

    /// The prescribed displacement over `[t0, t1]` divided by `t1 − t0`: exact for the
    /// piecewise-constant motion, even across its stop.
    pub fn mean_velocity(&self, t0: f64, t1: f64) -> Vec2 {
        match self {
            Self::Fixed { velocity, until } => {
                velocity * ((t1.min(*until) - t0.min(*until)) / (t1 - t0))
            }
            _ => Vec2::zeros(),
        }
    }
}

impl Boundary {
    /// How every vertex is held, given the initial positions (which fix the directions of
    /// rollers and sliding clamps).
    pub fn supports(&self, polyline: Polyline, positions: &[Vec2]) -> Vec<Support> {
        let n = polyline.vertices;
        let mut supports = vec![Support::Free; n];
        if polyline.is_closed() || n < 2 {
            return supports;
        }
        for (end, vertices, tangent) in [
            (self.start, [0, 1], positions[1] - positions[0]),
            (
                self.end,
                [n - 1, n - 2],
                positions[n - 1] - positions[n - 2],
            ),
        ] {
            let normal = perp(tangent).normalize();
            let held = &vertices[..end.condition.held_vertex_count()];
            let support = match end.condition {
                EndCondition::Free => continue,
                EndCondition::Pinned | EndCondition::Clamped => Support::Fixed {
                    velocity: end.velocity,
                    until: end.until,
                },
                EndCondition::Roller | EndCondition::Sliding => Support::Across { normal },
            };
            for &v in held {
                supports[v] = support;
            }
        }
        supports
    }

    /// The vertices whose position is prescribed.
    pub fn fixed_vertices(&self, polyline: Polyline, positions: &[Vec2]) -> Vec<usize> {
        let supports = self.supports(polyline, positions);
        (0..supports.len())
            .filter(|&i| matches!(supports[i], Support::Fixed { .. }))
            .collect()
    }
}
