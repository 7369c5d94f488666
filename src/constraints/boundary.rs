//! Supports of an open filament's ends: free, pinned, clamped, roller and sliding clamp,
//! optionally driven (a pinned or clamped end moving at a prescribed velocity, then held).

use serde::{Deserialize, Serialize};

use super::Motion;
use crate::ddg::{Polyline, end_tangents, perp};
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
    /// The end vertex and the tangent there are held: the end vertex is fixed, and it is
    /// a hinge turning from the clamp's tangent (the initial shape's end tangent) to the
    /// end edge, so that the wall carries the bending moment.
    Clamped,
    /// The end vertex may slide along the initial end tangent but not across it
    /// (a pin on rails: with a pinned other end, the classical Euler column).
    Roller,
    /// The tangent is held as by a clamp, and the end vertex may slide along it but not
    /// across it (a clamp on rails).
    Sliding,
}

impl EndCondition {
    /// Whether the end vertex is held in some direction.
    pub fn holds_position(self) -> bool {
        self != Self::Free
    }

    /// Whether the tangent at the end is held (a clamp, sliding or not).
    pub fn holds_tangent(self) -> bool {
        matches!(self, Self::Clamped | Self::Sliding)
    }
}

/// One end's support: its condition and, for a pinned or clamped end, a prescribed
/// motion (see [`Motion`]).
#[derive(Clone, Debug, PartialEq)]
pub struct EndSupport {
    /// The condition.
    pub condition: EndCondition,
    /// The motion of a pinned or clamped end. Default: held where it started.
    pub motion: Motion,
}

impl Default for EndSupport {
    fn default() -> Self {
        Self {
            condition: EndCondition::Free,
            motion: Motion::STILL,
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
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Boundary {
    /// Support at `s = 0`.
    pub start: EndSupport,
    /// Support at `s = L`.
    pub end: EndSupport,
    /// Whether a periodic filament's period is held (strain control) rather than free
    /// under an applied tension (stress control).
    pub held_period: bool,
}

/// How one vertex is held.
#[derive(Clone, Debug, PartialEq)]
pub enum Support {
    /// Not held.
    Free,
    /// Position prescribed, moving as `motion` says.
    Fixed {
        /// Its motion.
        motion: Motion,
    },
    /// Held across the unit direction `normal` (fixed in the lab), free along it.
    Across {
        /// The held direction.
        normal: Vec2,
    },
}

impl Support {
    /// The inverse mass `P/m` of a vertex of mass `m` held this way (`P` the
    /// [`free_projector`](Self::free_projector)); 0 for a massless entry (a periodic
    /// filament's period vector), an algebraic unknown that no velocity projection moves.
    pub fn inverse_mass(&self, mass: f64) -> Mat2 {
        if mass == 0.0 {
            Mat2::zeros()
        } else {
            self.free_projector() / mass
        }
    }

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
            Self::Fixed { motion } => motion.velocity_at(t),
            _ => Vec2::zeros(),
        }
    }

    /// The prescribed displacement over `[t0, t1]` divided by `t1 − t0` (see
    /// [`Motion::mean_velocity`]).
    pub fn mean_velocity(&self, t0: f64, t1: f64) -> Vec2 {
        match self {
            Self::Fixed { motion } => motion.mean_velocity(t0, t1),
            _ => Vec2::zeros(),
        }
    }
}

impl Boundary {
    /// The polyline of `n` open vertices with the tangents this boundary holds.
    pub fn polyline(&self, n: usize) -> Polyline {
        Polyline::open(n).holding_tangents([
            self.start.condition.holds_tangent(),
            self.end.condition.holds_tangent(),
        ])
    }

    /// How every vertex is held, given the initial positions (whose end tangents,
    /// [`end_tangents`], fix the directions of rollers and sliding clamps). Only the end
    /// vertices are held; a clamp holds the tangent through its end hinge
    /// ([`Polyline::held_tangents`]). A ring's vertices are free, and so are a periodic
    /// filament's, whose period vector is held across x (its `y` stays 0), or held
    /// altogether under strain control.
    pub fn supports(&self, polyline: Polyline, positions: &[Vec2]) -> Vec<Support> {
        let n = polyline.vertices;
        if let Some(w) = polyline.period_index() {
            // The period vector `(P, 0)` moves along x only, if at all.
            let mut supports = vec![Support::Free; n + 1];
            supports[w] = if self.held_period {
                Support::Fixed {
                    motion: Motion::STILL,
                }
            } else {
                Support::Across { normal: Vec2::y() }
            };
            return supports;
        }
        let mut supports = vec![Support::Free; n];
        if polyline.is_closed() || n < 2 {
            return supports;
        }
        let tangents = end_tangents(positions);
        for (end, vertex, tangent) in [
            (&self.start, 0, tangents[0]),
            (&self.end, n - 1, tangents[1]),
        ] {
            supports[vertex] = match end.condition {
                EndCondition::Free => continue,
                EndCondition::Pinned | EndCondition::Clamped => Support::Fixed {
                    motion: end.motion.clone(),
                },
                EndCondition::Roller | EndCondition::Sliding => Support::Across {
                    normal: perp(tangent),
                },
            };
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
