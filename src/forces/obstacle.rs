//! Rigid, fixed obstacles the filament cannot enter: half-plane walls, discs and polygons.
//!
//! An element of the filament at distance `d` from an obstacle (a vertex `i` from a wall
//! or a polygon's side, a segment `j` from a disc or a polygon's corner: its nearest
//! point's distance) carries the self-contact barrier
//!
//! `U = k ℓ̄ b(d/h)`, `b(r) = −(r − 1)² ln r` for `r < 1`, 0 beyond,
//!
//! with the filament's thickness `h`, contact stiffness `k` and the element's rest length
//! `ℓ̄` (a vertex's Voronoi length, a segment's length). With `d`'s gradient `w_y n` at the
//! element's ends `y` (the normal `n` from the obstacle, the weights `w = [1]` of a vertex
//! or `[1 − t, t]` of the nearest point `(1 − t) x_a + t x_b` of a segment), the force is
//! `−U'(d) w_y n`, infinite as the filament reaches the obstacle.
//!
//! * A segment comes nearest a half-plane at one of its ends, so barriers on the vertices
//!   keep every segment out of a wall. A plane has no curvature: `∂n/∂x = 0`.
//! * A segment can cut into a disc between its vertices, so a disc's barrier is on the
//!   segments, through the exact derivatives of their distance ([`crate::ddg::Nearest`]).
//! * Two segments in the plane first touch at an end of one of them, so a polygon keeps
//!   the filament out by two sets of pairs: each filament vertex against each side (a
//!   fixed segment: the distance is flat along it, `∂n/∂x = 0`, and turns about the side's
//!   end beyond it) and each corner against each filament segment (a disc of radius 0).
//!
//! An obstacle is an external body: it exerts a net force (and torque) on the filament,
//! and no energy flows into it (it does not move). Like self-contact, obstacles guard
//! every motion the integrator tries: a vertex's signed distance from a wall is linear
//! along a linear motion, so its first time within [`IMPACT_KEEP`] of its distance is
//! exact; a segment's gap to a disc or a corner, and a vertex's to a side, change no faster
//! than they move, which bounds that time from below
//! ([`crate::ddg::PointSegmentMotion::time_of_approach`]).

use super::barrier::barrier;
use super::contact::{IMPACT_KEEP, STIFFNESS, set_stiffness};
use super::parameters::Parameter;
use super::{
    ContactTarget, Force, ForceKind, Impact, JacobianBlocks, JacobianScale, RodState, SelfContact,
};
use crate::constraints::Motion;
use crate::ddg::{Nearest, PointSegmentMotion, Polyline};
use crate::rod::RestShape;
use crate::{Mat2, Vec2};

/// A half-plane wall: the points `x` with `(x − point) · normal < 0` are inside it.
#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    /// A point on the wall at time 0 (length).
    pub point: Vec2,
    /// Its unit normal, out of the wall.
    pub normal: Vec2,
    /// How it moves (along itself, a conveyor's belt).
    pub motion: Motion,
}

impl Wall {
    /// The fixed wall through `point` with normal `normal` (normalised).
    pub fn new(point: Vec2, normal: Vec2) -> Self {
        Self {
            point,
            normal: normal.normalize(),
            motion: Motion::STILL,
        }
    }

    /// Signed distance of `x` from the wall (negative inside it).
    #[inline]
    pub fn distance(&self, x: Vec2) -> f64 {
        (x - self.point).dot(&self.normal)
    }
}

/// A disc: the points within `radius` of `center` are inside it.
#[derive(Clone, Debug, PartialEq)]
pub struct Disc {
    /// Its center at time 0 (length).
    pub center: Vec2,
    /// Its radius (length), positive.
    pub radius: f64,
    /// How it moves.
    pub motion: Motion,
}

/// A simple polygon: the points inside its closed boundary are inside it.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    /// Its corners at time 0 in order (either way round), at least three; side `k` runs
    /// from corner `k` to corner `k + 1` (modulo their number).
    pub corners: Vec<Vec2>,
    /// How it moves.
    pub motion: Motion,
}

impl Polygon {
    /// Side `k`'s ends.
    fn side(&self, k: usize) -> (Vec2, Vec2) {
        let m = self.corners.len();
        (self.corners[k], self.corners[(k + 1) % m])
    }

    /// Whether `x` is inside (the even–odd rule).
    pub fn contains(&self, x: Vec2) -> bool {
        let mut inside = false;
        for k in 0..self.corners.len() {
            let (a, b) = self.side(k);
            if (a.y > x.y) != (b.y > x.y) && x.x < a.x + (x.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                inside = !inside;
            }
        }
        inside
    }

    /// The nearest point of side `k` to a vertex at `x`: its distance, the unit normal
    /// `n` from the side to `x`, and `∂n/∂x` (zero along the side, `(I − n nᵀ)/d` about
    /// its ends).
    fn nearest_side(&self, k: usize, x: Vec2) -> Nearest {
        let (a, b) = self.side(k);
        // The side's nearest point seen from x: its normal points from x to the side.
        match Nearest::new(x, a, b) {
            Some(toward) => {
                let n = -toward.normal;
                let at_end = toward.t == 0.0 || toward.t == 1.0;
                let about = if at_end {
                    (Mat2::identity() - n * n.transpose()) / toward.distance
                } else {
                    Mat2::zeros()
                };
                Nearest {
                    t: 0.0,
                    distance: toward.distance,
                    normal: n,
                    dt: [Vec2::zeros(); 2],
                    dn: [about, Mat2::zeros()],
                }
            }
            None => undefined_nearest(),
        }
    }
}

/// The nearest point of a segment through a point, where the normal is undefined: NaN,
/// a state the barrier refuses.
fn undefined_nearest() -> Nearest {
    Nearest {
        t: f64::NAN,
        distance: 0.0,
        normal: Vec2::repeat(f64::NAN),
        dt: [Vec2::repeat(f64::NAN); 2],
        dn: [Mat2::repeat(f64::NAN); 2],
    }
}

/// A rigid obstacle.
#[derive(Clone, Debug, PartialEq)]
pub enum Obstacle {
    /// A half-plane.
    Wall(Wall),
    /// A disc.
    Disc(Disc),
    /// A polygon.
    Polygon(Polygon),
}

/// One element of the filament near an obstacle: a vertex (`ends = [i, i]`, one weight)
/// or a segment (its two ends), with the derivatives of its distance.
#[derive(Clone, Copy, Debug)]
struct Touch {
    /// The obstacle's index.
    obstacle: usize,
    /// The vertices the distance depends on (`count` of them).
    ends: [usize; 2],
    count: usize,
    /// The distance and its derivatives in `ends`.
    nearest: Nearest,
    /// The element's rest length `ℓ̄` (Voronoi length of a vertex, length of a segment).
    rest_length: f64,
}

impl Obstacle {
    /// How it moves: every obstacle translates rigidly, its coordinates those of time 0
    /// displaced by its motion's displacement.
    pub fn motion(&self) -> &Motion {
        match self {
            Self::Wall(w) => &w.motion,
            Self::Disc(d) => &d.motion,
            Self::Polygon(p) => &p.motion,
        }
    }

    /// Whether it moves.
    pub fn moves(&self) -> bool {
        !self.motion().is_still()
    }

    /// The obstacle where it is at time `t`, fixed there.
    pub fn at(&self, t: f64) -> Self {
        let by = self.motion().displacement(t);
        match self {
            Self::Wall(w) => Self::Wall(Wall::new(w.point + by, w.normal)),
            Self::Disc(d) => Self::Disc(Disc {
                center: d.center + by,
                radius: d.radius,
                motion: Motion::STILL,
            }),
            Self::Polygon(p) => Self::Polygon(Polygon {
                corners: p.corners.iter().map(|&c| c + by).collect(),
                motion: Motion::STILL,
            }),
        }
    }

    /// The elements of the filament an obstacle acts on: vertices for a wall, segments for
    /// a disc, and for a polygon every (vertex, side) and then every (segment, corner).
    fn element_count(&self, polyline: Polyline) -> usize {
        let one_period = |what: &str| {
            assert!(
                !polyline.is_periodic(),
                "a {what} obstacle needs a ring or a line, not a periodic filament"
            )
        };
        match self {
            Self::Wall(_) => polyline.vertices,
            Self::Disc(_) => {
                one_period("disc");
                polyline.edge_count()
            }
            Self::Polygon(p) => {
                one_period("polygon");
                (polyline.vertices + polyline.edge_count()) * p.corners.len()
            }
        }
    }

    /// Element `e` of `x`, with the obstacle moved by `by`: the vertices its gap depends
    /// on (a vertex twice), how many, and the gap with the derivatives of its nearest
    /// point (negative inside a wall; NaN where the normal is undefined, a state the
    /// barrier refuses).
    fn gap(
        &self,
        polyline: Polyline,
        x: &[Vec2],
        e: usize,
        by: Vec2,
    ) -> ([usize; 2], usize, Nearest) {
        let segment_from = |c: Vec2, radius: f64, j: usize| {
            let (a, b) = polyline.edge_vertices(j);
            let mut nearest = Nearest::new(c + by, x[a], x[b]).unwrap_or_else(undefined_nearest);
            nearest.distance -= radius;
            ([a, b], 2, nearest)
        };
        match self {
            Self::Wall(w) => (
                [e, e],
                1,
                Nearest {
                    t: 0.0,
                    distance: w.distance(x[e] - by),
                    normal: w.normal,
                    dt: [Vec2::zeros(); 2],
                    dn: [Mat2::zeros(); 2],
                },
            ),
            Self::Disc(d) => segment_from(d.center, d.radius, e),
            Self::Polygon(p) => {
                let m = p.corners.len();
                let vertex_pairs = polyline.vertices * m;
                if e < vertex_pairs {
                    let (i, k) = (e / m, e % m);
                    ([i, i], 1, p.nearest_side(k, x[i] - by))
                } else {
                    let (j, k) = ((e - vertex_pairs) / m, (e - vertex_pairs) % m);
                    segment_from(p.corners[k], 0.0, j)
                }
            }
        }
    }

    /// The rest length `ℓ̄` weighting element `e`'s barrier: a vertex's Voronoi length, a
    /// segment's length.
    fn rest_length(&self, rest: &RestShape, e: usize) -> f64 {
        match self {
            Self::Wall(_) => rest.voronoi[e],
            Self::Disc(_) => rest.edge_lengths[e],
            Self::Polygon(p) => {
                let m = p.corners.len();
                let vertex_pairs = rest.polyline.vertices * m;
                if e < vertex_pairs {
                    rest.voronoi[e / m]
                } else {
                    rest.edge_lengths[(e - vertex_pairs) / m]
                }
            }
        }
    }

    /// Where `x` (vertices only) starts inside or on the obstacle (at time 0), as
    /// `(what, depth)` with `what` "vertex i" or "segment j": a start the barrier cannot
    /// take.
    pub fn penetration(&self, polyline: Polyline, x: &[Vec2]) -> Option<(String, f64)> {
        if let Self::Polygon(p) = self {
            // A vertex inside, or a segment through a side (cutting a corner).
            if let Some(i) = (0..polyline.vertices).find(|&i| p.contains(x[i])) {
                return Some((format!("vertex {i}"), 0.0));
            }
            for j in 0..polyline.edge_count() {
                let (a, b) = polyline.edge_vertices(j);
                let crosses = (0..p.corners.len()).any(|k| {
                    let (c, d) = p.side(k);
                    crate::ddg::segments_intersect(x[a], x[b], c, d)
                });
                if crosses {
                    return Some((format!("segment {j}"), 0.0));
                }
            }
            return None;
        }
        let element = match self {
            Self::Wall(_) => "vertex",
            _ => "segment",
        };
        (0..self.element_count(polyline))
            .map(|e| (e, -self.gap(polyline, x, e, Vec2::zeros()).2.distance))
            .filter(|&(_, depth)| depth >= 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(e, depth)| (format!("{element} {e}"), depth))
    }

    /// The first vertex the linear motion `from → to` (vertices only, at `times`) brings
    /// within [`IMPACT_KEEP`] of its gap to the obstacle, and when (obstacle index `k`).
    /// A moving obstacle is fixed in its own frame, where the motion is linear too.
    fn first_impact(
        &self,
        k: usize,
        polyline: Polyline,
        from: &[Vec2],
        to: &[Vec2],
        [t0, t1]: [f64; 2],
    ) -> Option<Impact> {
        let motion = self.motion();
        // In the obstacle's frame the motion is linear between the obstacle's own kinks:
        // guard each such stretch in turn.
        let kinks = motion.kinks_between(t0, t1).map(|t| (t - t0) / (t1 - t0));
        let stops: Vec<f64> = std::iter::once(0.0)
            .chain(kinks)
            .chain(std::iter::once(1.0))
            .collect();
        for stretch in stops.windows(2) {
            let (ta, tb) = (stretch[0], stretch[1]);
            let moved = [
                motion.displacement(t0 + ta * (t1 - t0)),
                motion.displacement(t0 + tb * (t1 - t0)),
            ];
            let ends = |i: usize| {
                let d = to[i] - from[i];
                [from[i] + d * ta - moved[0], from[i] + d * tb - moved[1]]
            };
            let mut first: Option<Impact> = None;
            let mut keep_first = |time: f64, vertex: usize| {
                let time = ta + time * (tb - ta);
                if first.is_none_or(|f| time < f.time) {
                    first = Some(Impact {
                        time,
                        vertex,
                        target: ContactTarget::Obstacle(k),
                    });
                }
            };
            self.first_impact_fixed(polyline, ends, &mut keep_first);
            if first.is_some() {
                return first;
            }
        }
        None
    }

    /// Reports to `keep` every vertex `i` whose linear motion `ends(i)` (its positions
    /// at the two ends, in the obstacle's frame) may close to [`IMPACT_KEEP`] of its gap,
    /// with the fraction of the motion by which it may.
    fn first_impact_fixed(
        &self,
        polyline: Polyline,
        ends: impl Fn(usize) -> [Vec2; 2],
        keep: &mut impl FnMut(f64, usize),
    ) {
        match self {
            Self::Wall(wall) => {
                for i in 0..polyline.vertices {
                    let [a, b] = ends(i);
                    let (start, end) = (wall.distance(a), wall.distance(b));
                    let gap = IMPACT_KEEP * start.max(0.0);
                    if end < gap {
                        keep(((start - gap) / (start - end)).clamp(0.0, 1.0), i);
                    }
                }
            }
            Self::Disc(disc) => {
                segments_toward(polyline, &ends, disc.center, disc.radius, keep);
            }
            Self::Polygon(p) => {
                for k in 0..p.corners.len() {
                    let (a, b) = p.side(k);
                    for i in 0..polyline.vertices {
                        let [x0, x1] = ends(i);
                        let motion = PointSegmentMotion {
                            start: [x0, a, b],
                            end: [x1, a, b],
                        };
                        if let Some(time) = motion.time_of_impact(IMPACT_KEEP) {
                            keep(time, i);
                        }
                    }
                    segments_toward(polyline, &ends, p.corners[k], 0.0, keep);
                }
            }
        }
    }
}

/// Reports to `keep` the first time each segment's linear motion (its vertices' `ends`)
/// may close to [`IMPACT_KEEP`] of its gap to a fixed disc (`center`, `radius`), with the
/// segment's end nearer the center.
fn segments_toward(
    polyline: Polyline,
    ends: &impl Fn(usize) -> [Vec2; 2],
    center: Vec2,
    radius: f64,
    keep: &mut impl FnMut(f64, usize),
) {
    for j in 0..polyline.edge_count() {
        let (a, b) = polyline.edge_vertices(j);
        let ([a0, a1], [b0, b1]) = (ends(a), ends(b));
        let motion = PointSegmentMotion {
            start: [center, a0, b0],
            end: [center, a1, b1],
        };
        if let Some(time) = motion.time_of_approach(IMPACT_KEEP, radius) {
            let nearer_a = (a0 - center).norm() <= (b0 - center).norm();
            keep(time, if nearer_a { a } else { b });
        }
    }
}

/// Every element of the state's filament within `thickness` of one of `obstacles`
/// (`(index, obstacle)` pairs).
fn touches<'a>(
    obstacles: impl Iterator<Item = (usize, &'a Obstacle)> + 'a,
    state: &'a RodState<'_>,
    thickness: f64,
) -> impl Iterator<Item = Touch> + 'a {
    let polyline = state.rest.polyline;
    let x = polyline.vertices_of(state.positions);
    obstacles.flat_map(move |(k, o)| {
        let by = o.motion().displacement(state.time);
        (0..o.element_count(polyline)).filter_map(move |e| {
            let (ends, count, nearest) = o.gap(polyline, x, e, by);
            // NaN distances pass, so that the barrier refuses them.
            let far = nearest.distance >= thickness;
            (!far).then(|| Touch {
                obstacle: k,
                ends,
                count,
                nearest,
                rest_length: o.rest_length(state.rest, e),
            })
        })
    })
}

/// Contact of a filament with fixed obstacles. (A periodic filament's walls run along it,
/// so that every period meets them alike: they touch its vertices, and nothing of them
/// reaches the period; a disc would meet one period only, and is refused.)
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacles {
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Filament thickness `h` (length): elements closer than this to an obstacle are
    /// pushed.
    pub thickness: f64,
    /// Barrier stiffness `k` (energy/length²), the self-contact one.
    pub stiffness: f64,
}

impl Obstacles {
    fn touches<'a>(&'a self, state: &'a RodState<'_>) -> impl Iterator<Item = Touch> + 'a {
        touches(self.obstacles.iter().enumerate(), state, self.thickness)
    }

    /// `(U, U′, U″)` of a touch: the barrier and its derivatives in the distance.
    fn barrier(&self, touch: &Touch) -> (f64, f64, f64) {
        let h = self.thickness;
        let (b, db, ddb) = barrier(touch.nearest.distance / h);
        let k = self.stiffness * touch.rest_length;
        (k * b, k * db / h, k * ddb / (h * h))
    }

    /// The first vertex that the linear motion `from → to` (at `times`) brings within
    /// [`IMPACT_KEEP`] of its gap to an obstacle, and when. (`from` and `to` hold
    /// vertices only.)
    pub fn first_impact(
        &self,
        polyline: Polyline,
        from: &[Vec2],
        to: &[Vec2],
        times: [f64; 2],
    ) -> Option<Impact> {
        self.obstacles
            .iter()
            .enumerate()
            .filter_map(|(k, o)| o.first_impact(k, polyline, from, to, times))
            .min_by(|a, b| a.time.total_cmp(&b.time))
    }

    /// Whether an obstacle moves: then it does work on the filament, an active force
    /// whose power `F · v` the energy budget counts (it stores no energy of its own).
    fn moving(&self) -> bool {
        self.obstacles.iter().any(Obstacle::moves)
    }
}

impl Force for Obstacles {
    fn name(&self) -> &'static str {
        "obstacles"
    }

    fn kind(&self) -> ForceKind {
        if self.moving() {
            ForceKind::Active
        } else {
            ForceKind::Conservative
        }
    }

    /// `F_y = −U'(d) w_y n`.
    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        for t in self.touches(state) {
            let (_, u1, _) = self.barrier(&t);
            let w = t.nearest.weights();
            for y in 0..t.count {
                out[t.ends[y]] -= t.nearest.normal * (u1 * w[y]);
            }
        }
    }

    /// `∂F_y/∂x_z = −U″ (w_y n)(w_z n)ᵀ − U′ ∂²d/∂x_y∂x_z`.
    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        for t in self.touches(state) {
            let (_, u1, u2) = self.barrier(&t);
            let (n, w) = (t.nearest.normal, t.nearest.weights());
            let hessian = t.nearest.distance_hessian();
            for y in 0..t.count {
                for z in 0..t.count {
                    let block = n * n.transpose() * (u2 * w[y] * w[z]) + hessian[y][z] * u1;
                    jac.add(t.ends[y], t.ends[z], block * -scale.position);
                }
            }
        }
    }

    fn energy(&self, state: &RodState<'_>) -> Option<f64> {
        (!self.moving()).then(|| self.touches(state).map(|t| self.barrier(&t).0).sum())
    }

    fn time_of_impact(
        &self,
        rest: &RestShape,
        from: &[Vec2],
        to: &[Vec2],
        times: [f64; 2],
    ) -> Option<Impact> {
        let polyline = rest.polyline;
        self.first_impact(
            polyline,
            polyline.vertices_of(from),
            polyline.vertices_of(to),
            times,
        )
    }

    fn guards_crossings(&self) -> bool {
        true
    }

    fn exerts_net_load(&self) -> bool {
        !self.obstacles.is_empty()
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

/// Coulomb friction between the filament and obstacles, smoothed for an implicit step
/// (incremental-potential contact's friction).
///
/// An element pressed on an obstacle with the barrier's normal force `N = −U′(d) ≥ 0`,
/// whose nearest point `q` slides along it at `u = |v_t|`, `v_t = (I − n nᵀ) v_q`, with
/// `v_q = Σ_y w_y v_y − v_o` its velocity relative to the obstacle's `v_o`, feels at `q`
/// the force
///
/// `F = −μ N f(u) v_t / u`, `f(u) = 2 (u/ε) − (u/ε)²` for `u < ε`, 1 beyond,
///
/// shared by its ends as `F_y = w_y F`: the Coulomb force `μ N` opposing the slip once it
/// is faster than the slip velocity `ε`, and below it a force growing smoothly from zero
/// (C¹ at `u = ε`). Static friction is the limit `ε → 0`: a load `F_t < μ N` holds a
/// vertex at the creep speed `u = ε (1 − √(1 − F_t/(μ N)))`, which vanishes with `ε`.
/// The normal force, the normal and the weights are the state's own (not lagged from the
/// step's start): the step stays one implicit midpoint step, its Jacobian the exact one.
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleFriction {
    /// The obstacles, each with its friction coefficient `μ` (dimensionless).
    pub obstacles: Vec<(Obstacle, f64)>,
    /// Filament thickness `h` (length), as in [`Obstacles`].
    pub thickness: f64,
    /// Barrier stiffness `k` (energy/length²), as in [`Obstacles`].
    pub stiffness: f64,
    /// Slip velocity `ε` (length/time) below which the force is smoothed.
    pub slip_velocity: f64,
}

impl ObstacleFriction {
    /// `(touch, μ, N, ∂N/∂d)` of every element pressed on an obstacle with friction.
    fn pressed<'a>(
        &'a self,
        state: &'a RodState<'_>,
    ) -> impl Iterator<Item = (Touch, f64, f64, f64)> + 'a {
        let h = self.thickness;
        let with_friction = self
            .obstacles
            .iter()
            .enumerate()
            .filter(|(_, (_, mu))| *mu > 0.0)
            .map(|(k, (o, _))| (k, o));
        touches(with_friction, state, h).map(move |t| {
            let (_, db, ddb) = barrier(t.nearest.distance / h);
            let k = self.stiffness * t.rest_length;
            let mu = self.obstacles[t.obstacle].1;
            (t, mu, -k * db / h, -k * ddb / (h * h))
        })
    }

    /// The velocity `v_q = Σ_y w_y v_y − v_o` of a touch's nearest point relative to its
    /// obstacle.
    fn contact_velocity(&self, t: &Touch, v: &[Vec2], time: f64) -> Vec2 {
        let w = t.nearest.weights();
        let own: Vec2 = (0..t.count).map(|y| v[t.ends[y]] * w[y]).sum();
        own - self.obstacles[t.obstacle].0.motion().velocity_at(time)
    }

    /// The smoothed direction `g(v_t) = f(u) v_t / u` and its derivative `∂g/∂v_t`.
    fn direction(&self, vt: Vec2) -> (Vec2, Mat2) {
        let eps = self.slip_velocity;
        let u = vt.norm();
        if u >= eps {
            let t = vt / u;
            (t, (Mat2::identity() - t * t.transpose()) / u)
        } else {
            // f(u)/u = (2 − u/ε)/ε.
            let scale = (2.0 - u / eps) / eps;
            let outer = if u > 0.0 {
                vt * vt.transpose() / (u * eps * eps)
            } else {
                Mat2::zeros()
            };
            (vt * scale, Mat2::identity() * scale - outer)
        }
    }
}

impl Force for ObstacleFriction {
    fn name(&self) -> &'static str {
        "obstacle friction"
    }

    /// Dissipative against fixed obstacles; a moving one's friction also does work on the
    /// filament, so its power `F · v` is counted as active.
    fn kind(&self) -> ForceKind {
        if self.obstacles.iter().any(|(o, _)| o.moves()) {
            ForceKind::Active
        } else {
            ForceKind::Dissipative
        }
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        for (t, mu, normal_force, _) in self.pressed(state) {
            let n = t.nearest.normal;
            let vq = self.contact_velocity(&t, state.velocities, state.time);
            let (g, _) = self.direction(vq - n * n.dot(&vq));
            let w = t.nearest.weights();
            for y in 0..t.count {
                out[t.ends[y]] -= g * (mu * normal_force * w[y]);
            }
        }
    }

    /// With `P = I − n nᵀ`, `∂F_y/∂v_z = −μ N w_y w_z (∂g/∂v_t) P` and
    /// `∂F_y/∂x_z = −μ [N g (∂w_y/∂x_z)ᵀ + w_y g (∂N/∂x_z)ᵀ
    /// + w_y N (∂g/∂v_t) (P (v_b − v_a)(∂t/∂x_z)ᵀ − ((n·v_q) I + n v_qᵀ) ∂n/∂x_z)]`,
    /// `∂N/∂x_z = (∂N/∂d) w_z n`.
    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        for (t, mu, normal_force, dn_dd) in self.pressed(state) {
            let nearest = &t.nearest;
            let n = nearest.normal;
            let projector = Mat2::identity() - n * n.transpose();
            let v = state.velocities;
            let vq = self.contact_velocity(&t, v, state.time);
            let (g, dg) = self.direction(projector * vq);
            let (w, dw) = (nearest.weights(), nearest.weight_gradients());
            let along = v[t.ends[1]] - v[t.ends[0]];
            let turning = Mat2::identity() * n.dot(&vq) + n * vq.transpose();
            for z in 0..t.count {
                let slip =
                    dg * (projector * along * nearest.dt[z].transpose() - turning * nearest.dn[z]);
                for y in 0..t.count {
                    let by_velocity = dg * projector * (-mu * normal_force * w[y] * w[z]);
                    let by_position = (g * dw[y][z].transpose() * normal_force
                        + g * n.transpose() * (w[y] * dn_dd * w[z])
                        + slip * (w[y] * normal_force))
                        * -mu;
                    jac.add(
                        t.ends[y],
                        t.ends[z],
                        by_velocity * scale.velocity + by_position * scale.position,
                    );
                }
            }
        }
    }

    fn dissipates(&self) -> bool {
        self.obstacles.iter().any(|(_, mu)| *mu > 0.0)
    }

    /// A correction that carries a sliding contact's slip `a = t̂ · v_q` (`|a| ≥ ε`, `t̂`
    /// along the obstacle) across to the other side, past `SLIP_LANDING · ε` (ε/2), is cut
    /// where the slip reaches that fraction of `ε` on its own side. Beyond `ε` the force
    /// is flat in the slip, so its tangent sees only the drag: where the contact would
    /// creep or reverse, the uncut correction overshoots it by `μN/β`, and the next, from
    /// the saturated other side, back (overdamped, Newton cycles between the two). From
    /// inside the zone the tangent is steep and the iteration converges. The slip's
    /// change is the correction's at the current touch (its normal and weights held).
    fn trusted_fraction(&self, state: &RodState<'_>, dv: &[Vec2]) -> f64 {
        let eps = self.slip_velocity;
        let landing = SLIP_LANDING * eps;
        let mut fraction: f64 = 1.0;
        for (t, _, _, _) in self.pressed(state) {
            let along = Vec2::new(-t.nearest.normal.y, t.nearest.normal.x);
            let w = t.nearest.weights();
            let a = along.dot(&self.contact_velocity(&t, state.velocities, state.time));
            let b: f64 = (0..t.count).map(|y| along.dot(&dv[t.ends[y]]) * w[y]).sum();
            let target = a + b;
            if a.abs() >= eps && a * target < 0.0 && target.abs() > landing {
                fraction = fraction.min((a.abs() - landing) / b.abs());
            }
        }
        fraction
    }

    fn limits_corrections(&self) -> bool {
        self.dissipates()
    }
}

/// Where a correction that would carry a sliding contact's slip across to the other
/// side is cut (see [`ObstacleFriction::trusted_fraction`]): at this fraction of the
/// slip velocity `ε`, inside the zone where the force's tangent is steep and Newton's
/// iteration converges from. At 1, on the zone's edge, the tangent is flat again.
const SLIP_LANDING: f64 = 0.5;
