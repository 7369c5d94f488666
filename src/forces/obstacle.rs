//! Rigid, fixed obstacles: half-plane walls that the filament cannot enter.
//!
//! A vertex `i` at signed distance `d = (x_i − p) · n` from a wall (a point `p` on it, `n`
//! its unit normal, pointing to the side the filament is on) carries the self-contact
//! barrier
//!
//! `U_i = k ℓ̄_i b(d/h)`, `b(r) = −(r − 1)² ln r` for `r < 1`, 0 beyond,
//!
//! with the filament's thickness `h` and contact stiffness `k`: the force `−U'(d) n` on
//! the vertex, infinite as it reaches the wall. A segment comes nearest a half-plane at
//! one of its ends, so barriers on the vertices keep every segment out. The wall is an
//! external body: it exerts a net force (and torque) on the filament, and no energy
//! flows into it (it does not move).
//!
//! Like self-contact, walls guard every motion the integrator tries: the signed distance
//! of a vertex moving linearly is linear in time, so the first time it could close to
//! [`IMPACT_KEEP`] of its distance is exact and cheap.

use super::barrier::barrier;
use super::contact::{IMPACT_KEEP, STIFFNESS, set_stiffness};
use super::parameters::Parameter;
use super::{
    ContactTarget, Force, ForceKind, Impact, JacobianBlocks, JacobianScale, RodState, SelfContact,
};
use crate::Vec2;
use crate::rod::RestShape;

/// A half-plane wall: the points `x` with `(x − point) · normal < 0` are inside it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall {
    /// A point on the wall (length).
    pub point: Vec2,
    /// Its unit normal, out of the wall.
    pub normal: Vec2,
}

impl Wall {
    /// The wall through `point` with normal `normal` (normalised).
    pub fn new(point: Vec2, normal: Vec2) -> Self {
        Self {
            point,
            normal: normal.normalize(),
        }
    }

    /// Signed distance of `x` from the wall (negative inside it).
    #[inline]
    pub fn distance(&self, x: Vec2) -> f64 {
        (x - self.point).dot(&self.normal)
    }

    /// `(vertex, distance)` of the vertices of `x` closer to the wall than `thickness`.
    fn within<'a>(
        &'a self,
        x: &'a [Vec2],
        thickness: f64,
    ) -> impl Iterator<Item = (usize, f64)> + 'a {
        x.iter()
            .enumerate()
            .map(|(i, &p)| (i, self.distance(p)))
            .filter(move |&(_, d)| d < thickness)
    }
}

/// Contact of a filament's vertices with fixed walls. (A periodic filament's walls run
/// along it, so that every period meets them alike: they touch its vertices, and nothing
/// of them reaches the period.)
#[derive(Clone, Debug, PartialEq)]
pub struct Walls {
    /// The walls.
    pub walls: Vec<Wall>,
    /// Filament thickness `h` (length): vertices closer than this to a wall are pushed.
    pub thickness: f64,
    /// Barrier stiffness `k` (energy/length²), the self-contact one.
    pub stiffness: f64,
}

impl Walls {
    /// Every `(vertex, wall, distance)` within the thickness.
    fn contacts<'a>(
        &'a self,
        state: &'a RodState<'_>,
    ) -> impl Iterator<Item = (usize, &'a Wall, f64)> + 'a {
        let x = state.rest.polyline.vertices_of(state.positions);
        self.walls
            .iter()
            .flat_map(move |w| w.within(x, self.thickness).map(move |(i, d)| (i, w, d)))
    }

    /// The first vertex that the linear motion `from → to` brings within [`IMPACT_KEEP`]
    /// of its distance to a wall, and when. (`from` and `to` hold vertices only.)
    pub fn first_impact(&self, from: &[Vec2], to: &[Vec2]) -> Option<Impact> {
        let mut first: Option<Impact> = None;
        for (k, wall) in self.walls.iter().enumerate() {
            for (i, (&a, &b)) in from.iter().zip(to).enumerate() {
                let (start, end) = (wall.distance(a), wall.distance(b));
                let keep = IMPACT_KEEP * start.max(0.0);
                if end >= keep {
                    continue;
                }
                let time = ((start - keep) / (start - end)).clamp(0.0, 1.0);
                if first.is_none_or(|f| time < f.time) {
                    first = Some(Impact {
                        time,
                        vertex: i,
                        target: ContactTarget::Obstacle(k),
                    });
                }
            }
        }
        first
    }
}

impl Force for Walls {
    fn name(&self) -> &'static str {
        "walls"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Conservative
    }

    /// `F_i = −U'(d) n = −k ℓ̄_i b′(d/h)/h · n`.
    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        let h = self.thickness;
        for (i, wall, d) in self.contacts(state) {
            let (_, db, _) = barrier(d / h);
            out[i] -= wall.normal * (self.stiffness * state.rest.voronoi[i] * db / h);
        }
    }

    /// `∂F_i/∂x_i = −U''(d) n nᵀ` (a plane's distance has no curvature).
    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        let h = self.thickness;
        for (i, wall, d) in self.contacts(state) {
            let (_, _, ddb) = barrier(d / h);
            let u2 = self.stiffness * state.rest.voronoi[i] * ddb / (h * h);
            jac.add(
                i,
                i,
                wall.normal * wall.normal.transpose() * (-scale.position * u2),
            );
        }
    }

    fn energy(&self, state: &RodState<'_>) -> Option<f64> {
        let h = self.thickness;
        Some(
            self.contacts(state)
                .map(|(i, _, d)| self.stiffness * state.rest.voronoi[i] * barrier(d / h).0)
                .sum(),
        )
    }

    fn time_of_impact(&self, rest: &RestShape, from: &[Vec2], to: &[Vec2]) -> Option<Impact> {
        self.first_impact(
            rest.polyline.vertices_of(from),
            rest.polyline.vertices_of(to),
        )
    }

    fn guards_crossings(&self) -> bool {
        true
    }

    fn exerts_net_load(&self) -> bool {
        !self.walls.is_empty()
    }

    fn parameters(&self) -> &'static [Parameter] {
        SelfContact::PARAMETERS
    }

    fn parameter(&self, name: &str) -> Option<f64> {
        (name == STIFFNESS).then_some(self.stiffness)
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> bool {
        set_stiffness(&mut self.stiffness, name, value)
    }
}

/// Coulomb friction between the filament and walls, smoothed for an implicit step
/// (incremental-potential contact's friction).
///
/// A vertex `i` pressed on a wall with the barrier's normal force
/// `N_i = −U_i′(d) = −k ℓ̄_i b′(d/h)/h ≥ 0` and sliding along it at `u = |v_t|`,
/// `v_t = (I − n nᵀ) v_i`, feels
///
/// `F_i = −μ N_i f(u) v_t / u`, `f(u) = 2 (u/ε) − (u/ε)²` for `u < ε`, 1 beyond,
///
/// the Coulomb force `μ N` opposing the slip once it is faster than the slip velocity
/// `ε`, and below it a force growing smoothly from zero (C¹ at `u = ε`). Static friction
/// is the limit `ε → 0`: a load `F_t < μ N` holds a vertex at the creep speed
/// `u = ε (1 − √(1 − F_t/(μ N)))`, which vanishes with `ε`. The normal force is the
/// barrier's at the state's own positions (not lagged from the step's start): the step
/// stays one implicit midpoint step, its Jacobian the exact one.
#[derive(Clone, Debug, PartialEq)]
pub struct WallFriction {
    /// The walls, each with its friction coefficient `μ` (dimensionless).
    pub walls: Vec<(Wall, f64)>,
    /// Filament thickness `h` (length), as in [`Walls`].
    pub thickness: f64,
    /// Barrier stiffness `k` (energy/length²), as in [`Walls`].
    pub stiffness: f64,
    /// Slip velocity `ε` (length/time) below which the force is smoothed.
    pub slip_velocity: f64,
}

impl WallFriction {
    /// `(vertex, wall, μ, N_i, ∂N_i/∂d)` of every vertex pressed on a wall with friction.
    fn pressed<'a>(
        &'a self,
        state: &'a RodState<'_>,
    ) -> impl Iterator<Item = (usize, &'a Wall, f64, f64, f64)> + 'a {
        let h = self.thickness;
        self.walls
            .iter()
            .filter(|(_, mu)| *mu > 0.0)
            .flat_map(move |(w, mu)| {
                w.within(state.rest.polyline.vertices_of(state.positions), h)
                    .map(move |(i, d)| {
                        let (_, db, ddb) = barrier(d / h);
                        let k = self.stiffness * state.rest.voronoi[i];
                        (i, w, *mu, -k * db / h, -k * ddb / (h * h))
                    })
            })
    }

    /// The smoothed direction `g(v_t) = f(u) v_t / u` and its derivative `∂g/∂v_t`.
    fn direction(&self, vt: Vec2) -> (Vec2, crate::Mat2) {
        let eps = self.slip_velocity;
        let u = vt.norm();
        if u >= eps {
            let t = vt / u;
            (t, (crate::Mat2::identity() - t * t.transpose()) / u)
        } else {
            // f(u)/u = (2 − u/ε)/ε.
            let scale = (2.0 - u / eps) / eps;
            let outer = if u > 0.0 {
                vt * vt.transpose() / (u * eps * eps)
            } else {
                crate::Mat2::zeros()
            };
            (vt * scale, crate::Mat2::identity() * scale - outer)
        }
    }
}

impl Force for WallFriction {
    fn name(&self) -> &'static str {
        "wall friction"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Dissipative
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        for (i, wall, mu, normal_force, _) in self.pressed(state) {
            let n = wall.normal;
            let v = state.velocities[i];
            let (g, _) = self.direction(v - n * n.dot(&v));
            out[i] -= g * (mu * normal_force);
        }
    }

    /// `∂F_i/∂v_i = −μ N_i (∂g/∂v_t) P`, `∂F_i/∂x_i = −μ g (∂N_i/∂d) nᵀ`, `P = I − n nᵀ`.
    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        for (i, wall, mu, normal_force, dn) in self.pressed(state) {
            let n = wall.normal;
            let projector = crate::Mat2::identity() - n * n.transpose();
            let v = state.velocities[i];
            let (g, dg) = self.direction(projector * v);
            let by_velocity = dg * projector * (-mu * normal_force);
            let by_position = g * n.transpose() * (-mu * dn);
            jac.add(
                i,
                i,
                by_velocity * scale.velocity + by_position * scale.position,
            );
        }
    }

    fn dissipates(&self) -> bool {
        self.walls.iter().any(|(_, mu)| *mu > 0.0)
    }
}
