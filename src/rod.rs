//! The rod: its reference (rest) shape, mass density, and dynamic state.

use crate::Vec2;
use crate::constraints::Path;
use crate::ddg::{self, CurveGeometry, Polyline, cross};

/// The reference configuration: constrained edge lengths and the Voronoi lengths built
/// from them, and the tangents held at clamped ends. Fixed for the whole run (edges are
/// inextensible).
#[derive(Clone, Debug, PartialEq)]
pub struct RestShape {
    /// Topology of the polyline.
    pub polyline: Polyline,
    /// Rest edge lengths `ℓ⁰_k` (length).
    pub edge_lengths: Vec<f64>,
    /// Rest Voronoi lengths `ℓ̄_i = (ℓ⁰_{i−1} + ℓ⁰_i)/2` (length).
    pub voronoi: Vec<f64>,
    /// The unit tangents at the start and the end of the initial shape
    /// ([`ddg::end_tangents`]), which an end whose polyline holds its tangent keeps
    /// (the clamp's direction); `x̂` on a ring or a periodic filament.
    pub held_tangents: [Vec2; 2],
    /// The angle (radians, counter-clockwise) by which each held tangent has turned
    /// from `held_tangents` at time t: a clamp turned along a path (zero by default).
    pub clamp_turns: [Path<f64>; 2],
}

impl RestShape {
    /// The rest shape whose edge lengths, and held tangents, are those of `points`.
    pub fn from_points(polyline: Polyline, points: &[Vec2]) -> Self {
        let edge_lengths = ddg::edge_lengths(polyline, points);
        let voronoi = ddg::voronoi_lengths(polyline, &edge_lengths);
        let held_tangents = if polyline.is_cyclic() {
            [Vec2::x(); 2]
        } else {
            ddg::end_tangents(points)
        };
        Self {
            polyline,
            edge_lengths,
            voronoi,
            held_tangents,
            clamp_turns: [Path::zero(), Path::zero()],
        }
    }

    /// Storage for the geometry of this rest shape's configurations (its polyline and
    /// the held tangents at time 0; see [`geometry_at`](Self::geometry_at)).
    pub fn geometry(&self) -> CurveGeometry {
        CurveGeometry::new(self.polyline, self.held_tangents)
    }

    /// [`geometry`](Self::geometry) with the held tangents of time `t`, turning at
    /// their rates then.
    pub fn geometry_at(&self, t: f64) -> CurveGeometry {
        let mut geometry = self.geometry();
        let rates = self.clamp_turns.each_ref().map(|p| p.rate_at(t));
        geometry.hold_tangents(self.held_tangents_at(t), rates);
        geometry
    }

    /// Whether a held tangent turns with time.
    pub fn turns(&self) -> bool {
        self.clamp_turns.iter().any(|p| !p.is_zero())
    }

    /// The held tangents at time `t`: `held_tangents` turned by `clamp_turns`.
    pub fn held_tangents_at(&self, t: f64) -> [Vec2; 2] {
        self.turned_by([self.clamp_turns[0].at(t), self.clamp_turns[1].at(t)])
    }

    /// The held tangents of a step from `t0` to `t1` and their angular rates
    /// (radians/time): turned by the mean of the angles at its ends, which is the angle at
    /// the midpoint time unless the step straddles a knot of the turn, and turning at the
    /// turn over the step divided by its length. With them, a turn's work over the step
    /// at fixed shape is exactly the midpoint rule's (the bending energy is quadratic in
    /// the angle).
    pub fn held_over(&self, t0: f64, t1: f64) -> ([Vec2; 2], [f64; 2]) {
        let [a, b] = &self.clamp_turns;
        let mean = |p: &Path<f64>| 0.5 * (p.at(t0) + p.at(t1));
        let rate = |p: &Path<f64>| (p.at(t1) - p.at(t0)) / (t1 - t0);
        (self.turned_by([mean(a), mean(b)]), [rate(a), rate(b)])
    }

    fn turned_by(&self, angles: [f64; 2]) -> [Vec2; 2] {
        let turn = |t: Vec2, a: f64| {
            let (s, c) = a.sin_cos();
            Vec2::new(c * t.x - s * t.y, s * t.x + c * t.y)
        };
        [
            turn(self.held_tangents[0], angles[0]),
            turn(self.held_tangents[1], angles[1]),
        ]
    }

    /// Total rest length `L = Σ ℓ⁰_k`.
    pub fn length(&self) -> f64 {
        self.edge_lengths.iter().sum()
    }
}

/// The default inertia of a periodic filament's period, in masses of one period `ρ L`
/// (see [`Rod::period_mass`]).
pub const DEFAULT_PERIOD_MASSES: f64 = 1.0;

/// A planar inextensible rod: rest shape, line density, positions, velocities, time.
///
/// Masses are lumped at vertices, `m_i = ρ ℓ̄_i`; `ρ = 0` is the overdamped limit. A
/// periodic filament's period vector has the mass [`period_mass`](Self::period_mass).
#[derive(Clone, Debug, PartialEq)]
pub struct Rod {
    /// The reference configuration.
    pub rest: RestShape,
    /// Line density `ρ` (mass/length); 0 for the overdamped limit. Default 1.
    pub density: f64,
    /// The inertia `M_P` of a periodic filament's period (mass; 0 otherwise): by default
    /// [`DEFAULT_PERIOD_MASSES`] times the mass of one period, `ρ L`.
    ///
    /// The period is a fictitious degree of freedom (the barostat of a molecular-dynamics
    /// cell under constant stress): without inertia it is an algebraic unknown, and the
    /// implicit midpoint rule, which carries each step's velocities to the next, then
    /// drifts (a seeded mode of amplitude 10⁻⁶ wandered by 10⁻⁹ per step, and without
    /// dissipation the step diverged within 550 steps); with any mass it does not. The
    /// small modes do not feel it (the period changes at second order in their
    /// amplitude), nor do equilibria; only the nonlinear transients do, through the
    /// period's own motion.
    pub period_mass: f64,
    /// Vertex positions `x_i` (length).
    pub positions: Vec<Vec2>,
    /// Vertex velocities `v_i` (length/time); for `ρ = 0` the velocity of the last step.
    pub velocities: Vec<Vec2>,
    /// Current time (time units).
    pub time: f64,
}

impl Rod {
    /// A rod at rest in the configuration `points`, which also defines its rest lengths.
    pub fn at_rest(polyline: Polyline, points: Vec<Vec2>, density: f64) -> Self {
        let rest = RestShape::from_points(polyline, &points);
        let velocities = vec![Vec2::zeros(); points.len()];
        let period_mass = if polyline.is_periodic() {
            DEFAULT_PERIOD_MASSES * density * rest.length()
        } else {
            0.0
        };
        Self {
            rest,
            density,
            period_mass,
            positions: points,
            velocities,
            time: 0.0,
        }
    }

    /// Topology of the rod.
    pub fn polyline(&self) -> Polyline {
        self.rest.polyline
    }

    /// Lumped vertex mass `m_i = ρ ℓ̄_i` (the [`period_mass`](Self::period_mass) for a
    /// periodic filament's period vector).
    #[inline]
    pub fn mass(&self, i: usize) -> f64 {
        if i == self.rest.polyline.vertices {
            self.period_mass
        } else {
            self.density * self.rest.voronoi[i]
        }
    }

    /// Linear momentum of the vertices, `P = Σ m_i v_i`.
    pub fn momentum(&self) -> Vec2 {
        (0..self.polyline().vertices)
            .map(|i| self.velocities[i] * self.mass(i))
            .sum()
    }

    /// Angular momentum of the vertices about the origin, `L = Σ m_i x_i × v_i`.
    pub fn angular_momentum(&self) -> f64 {
        (0..self.polyline().vertices)
            .map(|i| self.mass(i) * cross(self.positions[i], self.velocities[i]))
            .sum()
    }

    /// Kinetic energy `T = ½ Σ m_i |v_i|²` (with the period's, `½ M_P Ṗ²`).
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.positions.len())
            .map(|i| 0.5 * self.mass(i) * self.velocities[i].norm_squared())
            .sum()
    }

    /// Centre of mass (the Voronoi-weighted centroid).
    pub fn centroid(&self) -> Vec2 {
        ddg::centroid(&self.positions, &self.rest.voronoi)
    }

    /// Current total length `Σ ℓ_k`.
    pub fn length(&self) -> f64 {
        ddg::total_length(self.polyline(), &self.positions)
    }

    /// Largest relative edge-length error `max_k |ℓ_k − ℓ⁰_k| / ℓ⁰_k`.
    pub fn max_edge_error(&self) -> f64 {
        ddg::edge_lengths(self.polyline(), &self.positions)
            .iter()
            .zip(&self.rest.edge_lengths)
            .map(|(l, l0)| (l - l0).abs() / l0)
            .fold(0.0, f64::max)
    }

    /// Curvature `κ_i = −φ_i / ℓ̄_i` at every vertex (1/length, the paper's sign),
    /// measured with the rest Voronoi lengths; zero at a free end.
    pub fn curvatures(&self) -> Vec<f64> {
        let mut geometry = self.rest.geometry_at(self.time);
        geometry.update(&self.positions, &self.rest.voronoi);
        geometry.curvature
    }
}
