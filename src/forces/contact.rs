//! Self-contact: a smooth repulsive barrier between segments closer than the filament
//! thickness. This is the one module that speaks parry2d (`parry2d-f64`), whose math
//! types (glam) are converted at its edge.
//!
//! A vertex `i` and a segment `j` that are not near each other along the filament, at
//! distance `d = |x_i − q|` from the segment's closest point `q = (1 − t) x_j + t x_{j+1}`,
//! carry the energy
//!
//! `U_ij = k ℓ̄_i ℓ_j b(d/h)`, `b(r) = −(r − 1)² ln r` for `r < 1`, 0 beyond,
//!
//! (the barrier of incremental-potential contact: C² at `d = h`, infinite as `d → 0`). In
//! the plane two segments first touch at a vertex of one of them, so vertex–segment pairs
//! keep the filament from passing through itself while the time step resolves the
//! approach; unlike segment–segment distances (a minimum over four vertex–segment ones)
//! they make a smooth energy. The force `−U'(d) ∇d` acts along `n = (x_i − q)/d`, so every
//! pair is force- and torque-free. Candidate pairs come from parry's bounding-volume
//! hierarchy over segment boxes grown by `h/2`, refitted at each evaluation: O(N log N).

use std::sync::Mutex;

use parry2d_f64::bounding_volume::Aabb;
use parry2d_f64::math::Vector2 as GVec2;
use parry2d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhWorkspace};
use parry2d_f64::query::details::closest_points_segment_segment_2d;
use parry2d_f64::shape::SegmentPointLocation;

use super::barrier::barrier;
use super::parameters::{Parameter, Range};
use super::{ContactTarget, Force, ForceKind, Impact, JacobianBlocks, JacobianScale, RodState};
use crate::ddg::{PointSegmentMotion, Polyline};
use crate::rod::RestShape;
use crate::{Mat2, Vec2};

/// Self-contact between the segments of a filament.
#[derive(Debug)]
pub struct SelfContact {
    /// Filament thickness `h` (length): segments closer than this repel.
    pub thickness: f64,
    /// Barrier stiffness `k` (energy/length²).
    pub stiffness: f64,
    broad_phase: Mutex<BroadPhase>,
}

/// The fraction of its distance to a segment a vertex may close in one Newton update
/// before the update is cut short ([`SelfContact::first_impact`]): small enough that the
/// barrier, which grows without bound, takes over, large enough that contact does not
/// slow the iteration (the approach closes 90% of the gap per correction at most).
pub const IMPACT_KEEP: f64 = 0.1;

/// Glam's vector of a vertex position.
fn g(v: Vec2) -> GVec2 {
    GVec2::new(v.x, v.y)
}

/// A contact between a vertex and a segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VertexContact {
    /// The vertex.
    pub vertex: usize,
    /// The segment (edge index).
    pub segment: usize,
    /// Closest-point parameter on the segment, in `[0, 1]`.
    pub t: f64,
    /// Distance from the vertex to the segment.
    pub distance: f64,
    /// Unit vector from the segment's closest point to the vertex.
    pub normal: Vec2,
}

#[derive(Default)]
struct BroadPhase {
    bvh: Option<Bvh>,
    workspace: BvhWorkspace,
}

impl std::fmt::Debug for BroadPhase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BroadPhase")
            .field("built", &self.bvh.is_some())
            .finish()
    }
}

impl SelfContact {
    /// Contact with thickness `h` and stiffness `k`.
    pub fn new(thickness: f64, stiffness: f64) -> Self {
        Self {
            thickness,
            stiffness,
            broad_phase: Mutex::new(BroadPhase::default()),
        }
    }

    /// A vertex and a segment closer than this along the filament (rest arclength) never
    /// interact: a bend of the tightest radius a filament of thickness `h` allows, `h/2`,
    /// brings them within `h` of each other. A segment never touches its own vertices.
    pub fn exclusion_length(&self) -> f64 {
        0.5 * std::f64::consts::PI * self.thickness
    }

    /// Every vertex–segment pair closer than the thickness and not excluded, sorted.
    pub fn contacts(
        &self,
        polyline: Polyline,
        x: &[Vec2],
        rest_edges: &[f64],
    ) -> Vec<VertexContact> {
        let m = polyline.edge_count();
        let h = self.thickness;
        // Rest arclength at the start of every segment (and of every vertex), and the total.
        let mut start = Vec::with_capacity(m + 1);
        start.push(0.0);
        for l in rest_edges {
            start.push(start.last().copied().unwrap_or(0.0) + l);
        }
        let total = start[m];
        let exclusion = self.exclusion_length();
        let grow = Vec2::repeat(0.5 * h);
        let boxes = (0..m).map(|k| {
            let (a, b) = polyline.edge_vertices(k);
            (x[a].inf(&x[b]) - grow, x[a].sup(&x[b]) + grow)
        });
        // Rest arclength from vertex v to the nearest point of segment j.
        let gap = |v: usize, j: usize| {
            let (sv, a, b) = (start[v], start[j], start[j + 1]);
            let inside = if sv < a {
                a - sv
            } else if sv > b {
                sv - b
            } else {
                0.0
            };
            if polyline.is_closed() {
                inside.min(total - (b - a) - inside)
            } else {
                inside
            }
        };
        let mut out = Vec::new();
        for (v, j) in self.candidates(polyline, boxes) {
            if gap(v, j) < exclusion {
                continue;
            }
            let (c, d) = polyline.edge_vertices(j);
            let (seg_c, seg_d) = (g(x[c]), g(x[d]));
            let (_, loc) =
                closest_points_segment_segment_2d((&g(x[v]), &g(x[v])), (&seg_c, &seg_d));
            let t = match loc {
                SegmentPointLocation::OnVertex(0) => 0.0,
                SegmentPointLocation::OnVertex(_) => 1.0,
                SegmentPointLocation::OnEdge(w) => w[1],
            };
            let q = x[c] * (1.0 - t) + x[d] * t;
            let distance = (x[v] - q).norm();
            if distance < h && distance > 0.0 {
                out.push(VertexContact {
                    vertex: v,
                    segment: j,
                    t,
                    distance,
                    normal: (x[v] - q) / distance,
                });
            }
        }
        out
    }

    /// The first vertex to come near crossing a segment as the filament moves linearly
    /// from `from` to `to`: the earliest time of impact (see
    /// [`crate::ddg::PointSegmentMotion::time_of_impact`]) at which a vertex may have
    /// closed to [`IMPACT_KEEP`] of its distance to a segment it is not an end of. Every
    /// such pair is checked, however near along the filament (none can cross without
    /// folding it through itself); candidates are the pairs whose swept boxes overlap.
    pub fn first_impact(&self, polyline: Polyline, from: &[Vec2], to: &[Vec2]) -> Option<Impact> {
        let m = polyline.edge_count();
        let boxes = (0..m).map(|k| {
            let (a, b) = polyline.edge_vertices(k);
            let lo = from[a].inf(&from[b]).inf(&to[a].inf(&to[b]));
            let hi = from[a].sup(&from[b]).sup(&to[a].sup(&to[b]));
            (lo, hi)
        });
        let mut first: Option<Impact> = None;
        for (v, j) in self.candidates(polyline, boxes) {
            let (a, b) = polyline.edge_vertices(j);
            let motion = PointSegmentMotion {
                start: [from[v], from[a], from[b]],
                end: [to[v], to[a], to[b]],
            };
            if let Some(time) = motion.time_of_impact(IMPACT_KEEP)
                && first.is_none_or(|f| time < f.time)
            {
                first = Some(Impact {
                    time,
                    vertex: v,
                    target: ContactTarget::Segment(j),
                });
            }
        }
        first
    }

    /// The vertex–segment pairs `(v, j)`, sorted, `v` not an end of `j`, from the
    /// segments whose `boxes` (lower, upper corners) overlap: parry's bounding-volume
    /// hierarchy over them, refitted from the last call's.
    fn candidates(
        &self,
        polyline: Polyline,
        boxes: impl Iterator<Item = (Vec2, Vec2)>,
    ) -> Vec<(usize, usize)> {
        let m = polyline.edge_count();
        let boxes = boxes.map(|(lo, hi)| Aabb::new(g(lo), g(hi)));
        let mut guard = self.broad_phase.lock().expect("contact broad phase");
        let bp = &mut *guard;
        if bp.bvh.as_ref().is_none_or(|b| b.leaf_count() as usize != m) {
            bp.bvh = Some(Bvh::from_iter(BvhBuildStrategy::Binned, boxes.enumerate()));
        } else {
            let bvh = bp.bvh.as_mut().expect("built");
            for (k, aabb) in boxes.enumerate() {
                bvh.insert_or_update_partially(aabb, k as u32, 0.0);
            }
            bvh.refit(&mut bp.workspace);
        }
        let mut candidates = Vec::new();
        bp.bvh
            .as_ref()
            .expect("built")
            .traverse_bvtt_single_tree::<false>(&mut bp.workspace, &mut |i, j| {
                let (i, j) = (i as usize, j as usize);
                let ((a, b), (c, d)) = (polyline.edge_vertices(i), polyline.edge_vertices(j));
                candidates.extend([(a, j), (b, j), (c, i), (d, i)]);
            });
        candidates.sort_unstable();
        candidates.dedup();
        candidates.retain(|&(v, j)| {
            let (c, d) = polyline.edge_vertices(j);
            v != c && v != d
        });
        candidates
    }

    /// `(vertex, weight)` of the three vertices of a contact: `∇d = weight · n` at each.
    fn stencil(polyline: Polyline, c: &VertexContact) -> [(usize, f64); 3] {
        let (a, b) = polyline.edge_vertices(c.segment);
        [(c.vertex, 1.0), (a, c.t - 1.0), (b, -c.t)]
    }

    fn pair_scale(&self, state: &RodState<'_>, c: &VertexContact) -> f64 {
        self.stiffness * state.rest.voronoi[c.vertex] * state.rest.edge_lengths[c.segment]
    }
}

/// The name of the contact stiffness, a parameter of every contact force (self-contact
/// and obstacles alike: a protocol sets them together).
pub(crate) const STIFFNESS: &str = "contact_stiffness";

/// Sets a contact force's stiffness if `name` is [`STIFFNESS`]; whether it was.
pub(crate) fn set_stiffness(stiffness: &mut f64, name: &str, value: f64) -> bool {
    let owned = name == STIFFNESS;
    if owned {
        *stiffness = value;
    }
    owned
}

impl SelfContact {
    /// The parameters this force owns (see [`Force::parameters`]).
    pub const PARAMETERS: &'static [Parameter] =
        &[Parameter::new(STIFFNESS, "energy/length²", Range::Positive)];
}

impl Force for SelfContact {
    fn name(&self) -> &'static str {
        "self-contact"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Conservative
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        let polyline = state.rest.polyline;
        for c in self.contacts(polyline, state.positions, &state.rest.edge_lengths) {
            let (_, db, _) = barrier(c.distance / self.thickness);
            let push = -self.pair_scale(state, &c) * db / self.thickness;
            for (v, w) in Self::stencil(polyline, &c) {
                out[v] += c.normal * (push * w);
            }
        }
    }

    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        let polyline = state.rest.polyline;
        let h = self.thickness;
        for c in self.contacts(polyline, state.positions, &state.rest.edge_lengths) {
            let (_, db, ddb) = barrier(c.distance / h);
            let k = self.pair_scale(state, &c);
            // Hessian of U at frozen (s, t): U'' ∇d∇dᵀ + U' w wᵀ (I − n nᵀ)/d.
            let (u1, u2) = (k * db / h, k * ddb / (h * h));
            let nn = c.normal * c.normal.transpose();
            let normal_part = nn * u2;
            let tangent_part = (Mat2::identity() - nn) * (u1 / c.distance);
            let stencil = Self::stencil(polyline, &c);
            for &(va, wa) in &stencil {
                for &(vb, wb) in &stencil {
                    jac.add(
                        va,
                        vb,
                        (normal_part + tangent_part) * (-scale.position * wa * wb),
                    );
                }
            }
        }
    }

    fn energy(&self, state: &RodState<'_>) -> Option<f64> {
        let contacts = self.contacts(
            state.rest.polyline,
            state.positions,
            &state.rest.edge_lengths,
        );
        Some(
            contacts
                .iter()
                .map(|c| self.pair_scale(state, c) * barrier(c.distance / self.thickness).0)
                .sum(),
        )
    }

    fn time_of_impact(&self, rest: &RestShape, from: &[Vec2], to: &[Vec2]) -> Option<Impact> {
        self.first_impact(rest.polyline, from, to)
    }

    fn guards_crossings(&self) -> bool {
        true
    }

    fn parameters(&self) -> &'static [Parameter] {
        Self::PARAMETERS
    }

    fn parameter(&self, name: &str) -> Option<f64> {
        (name == STIFFNESS).then_some(self.stiffness)
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> bool {
        set_stiffness(&mut self.stiffness, name, value)
    }
}
