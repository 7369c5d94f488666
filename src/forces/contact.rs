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
    /// The period of a periodic filament the segment is seen in, relative to the
    /// vertex's: −1 or 1 for its neighbouring periods (shifted by `∓W`), 0 otherwise.
    pub image: f64,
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

    /// Every vertex–segment pair closer than the thickness and not excluded, sorted; on
    /// a periodic filament the segments of its neighbouring periods too.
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
        let exclusion = self.exclusion_length();
        let grow = Vec2::repeat(0.5 * h);
        let boxes = segment_copies(polyline).map(|(j, image)| {
            let [(_, _, a), (_, _, b)] = segment_ends(polyline, x, j, image);
            (a.inf(&b) - grow, a.sup(&b) + grow)
        });
        // Rest arclength from vertex v to the nearest point of segment j (in the period
        // `image` along, on a periodic filament); infinite on another filament. Vertex v
        // starts the edge `f m + (v − f n)` of its filament f (n vertices, m edges each):
        // arclengths along one filament differ as along the concatenation.
        let (per, edges_per) = (polyline.filament_vertices(), m / polyline.filaments());
        let gap = |v: usize, j: usize, image: f64| {
            let (f, local) = (v / per, v % per);
            if j / edges_per != f {
                return f64::INFINITY;
            }
            let total = start[(f + 1) * edges_per] - start[f * edges_per];
            let shift = image * total;
            let (sv, a, b) = (
                start[f * edges_per + local],
                start[j] + shift,
                start[j + 1] + shift,
            );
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
        for (v, j, image) in self.candidates(polyline, boxes, false) {
            if gap(v, j, image) < exclusion {
                continue;
            }
            let [(_, _, c), (_, _, d)] = segment_ends(polyline, x, j, image);
            let (_, loc) = closest_points_segment_segment_2d((&g(x[v]), &g(x[v])), (&g(c), &g(d)));
            let t = match loc {
                SegmentPointLocation::OnVertex(0) => 0.0,
                SegmentPointLocation::OnVertex(_) => 1.0,
                SegmentPointLocation::OnEdge(w) => w[1],
            };
            let q = c * (1.0 - t) + d * t;
            let distance = (x[v] - q).norm();
            if distance < h && distance > 0.0 {
                out.push(VertexContact {
                    vertex: v,
                    segment: j,
                    t,
                    distance,
                    normal: (x[v] - q) / distance,
                    image,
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
        let boxes = segment_copies(polyline).map(|(j, image)| {
            let [(_, _, a0), (_, _, b0)] = segment_ends(polyline, from, j, image);
            let [(_, _, a1), (_, _, b1)] = segment_ends(polyline, to, j, image);
            (a0.inf(&b0).inf(&a1.inf(&b1)), a0.sup(&b0).sup(&a1.sup(&b1)))
        });
        let mut first: Option<Impact> = None;
        for (v, j, image) in self.candidates(polyline, boxes, true) {
            let [(_, _, a0), (_, _, b0)] = segment_ends(polyline, from, j, image);
            let [(_, _, a1), (_, _, b1)] = segment_ends(polyline, to, j, image);
            let motion = PointSegmentMotion {
                start: [from[v], a0, b0],
                end: [to[v], a1, b1],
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

    /// The vertex–segment pairs `(v, j, image)`, sorted, `v` not an end of `j`, from the
    /// segments whose `boxes` (lower, upper corners; one per [`segment_copies`]) overlap
    /// (through the segment each vertex starts, or with `both_ends` either of its own):
    /// parry's bounding-volume hierarchy over them, refitted from the last call's. `image`
    /// is the segment's period relative to the vertex's (see [`VertexContact::image`]).
    fn candidates(
        &self,
        polyline: Polyline,
        boxes: impl Iterator<Item = (Vec2, Vec2)>,
        both_ends: bool,
    ) -> Vec<(usize, usize, f64)> {
        let copies: Vec<(usize, f64)> = segment_copies(polyline).collect();
        let m = copies.len();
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
        // Each vertex starts one segment (an open filament's last one ends its last
        // segment), whose box holds it: every pair closer than the boxes' growth is found
        // through that segment alone, once per pair of copies (`both_ends` false, for
        // the contacts). The guard pairs a vertex with what either of its segments'
        // swept boxes overlaps (`both_ends`). Pairs are packed into one integer each,
        // `(v, j, image + 1)`, which sorts as the triples do.
        let mut candidates: Vec<u64> = Vec::new();
        let pack = |v: usize, j: usize, relative: f64| {
            debug_assert!(v < 1 << 30 && j < 1 << 30);
            ((v as u64) << 34) | ((j as u64) << 2) | (relative + 1.0) as u64
        };
        bp.bvh
            .as_ref()
            .expect("built")
            .traverse_bvtt_single_tree::<false>(&mut bp.workspace, &mut |p, q| {
                let (p, q) = (copies[p as usize], copies[q as usize]);
                for ((j, image), (k, other)) in [(p, q), (q, p)] {
                    // The vertices segment j (in period `image`) stands for, against k.
                    let (a, b) = polyline.edge_vertices(j);
                    let last = both_ends || polyline.edge_after(b).is_none();
                    let ends = [(a, image), (b, image + polyline.image(j, 1))];
                    for &(v, at) in &ends[..1 + usize::from(last)] {
                        // Relative images of ±2 would be two periods apart: too far.
                        let relative = other - at;
                        if relative.abs() <= 1.0 {
                            candidates.push(pack(v, k, relative));
                        }
                    }
                }
            });
        // A periodic filament's copies meet the same relative pair more than once.
        candidates.sort_unstable();
        candidates.dedup();
        candidates
            .into_iter()
            .map(|key| {
                let (v, j) = (
                    (key >> 34) as usize,
                    ((key >> 2) & ((1 << 32) - 1)) as usize,
                );
                (v, j, (key & 3) as f64 - 1.0)
            })
            .filter(|&(v, j, image)| {
                let (c, d) = polyline.edge_vertices(j);
                let d_image = image + polyline.image(j, 1);
                !((v == c && image == 0.0) || (v == d && d_image == 0.0))
            })
            .collect()
    }

    /// `(vertex, weight, image)` of the three vertices of a contact: `∇d = weight · n` at
    /// each, the segment's ends in the period they are seen in (see
    /// [`crate::ddg::Polyline::image`]).
    fn stencil(polyline: Polyline, c: &VertexContact) -> [(usize, f64, f64); 3] {
        let (a, b) = polyline.edge_vertices(c.segment);
        let b_image = c.image + polyline.image(c.segment, 1);
        [
            (c.vertex, 1.0, 0.0),
            (a, c.t - 1.0, c.image),
            (b, -c.t, b_image),
        ]
    }

    fn pair_scale(&self, state: &RodState<'_>, c: &VertexContact) -> f64 {
        self.stiffness * state.rest.voronoi[c.vertex] * state.rest.edge_lengths[c.segment]
    }
}

/// The segments the broad phase sees, `(segment, image)`: a filament's own, and on a
/// periodic filament also those of its neighbouring periods (images −1 and 1).
fn segment_copies(polyline: Polyline) -> impl Iterator<Item = (usize, f64)> + Clone {
    let images: &[f64] = if polyline.is_periodic() {
        &[-1.0, 0.0, 1.0]
    } else {
        &[0.0]
    };
    images
        .iter()
        .flat_map(move |&image| (0..polyline.edge_count()).map(move |j| (j, image)))
}

/// The ends `(vertex, image, position)` of segment `j` seen `image` periods along (its
/// second end one more across a periodic filament's seam).
fn segment_ends(polyline: Polyline, x: &[Vec2], j: usize, image: f64) -> [(usize, f64, Vec2); 2] {
    let (a, b) = polyline.edge_vertices(j);
    let b_image = image + polyline.image(j, 1);
    [
        (a, image, polyline.at_image(x, a, image)),
        (b, b_image, polyline.at_image(x, b, b_image)),
    ]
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
            for (v, w, image) in Self::stencil(polyline, &c) {
                out[v] += c.normal * (push * w);
                if let Some(period) = polyline.period_index().filter(|_| image != 0.0) {
                    out[period] += c.normal * (push * w * image);
                }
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
            for &(va, wa, ia) in &stencil {
                for &(vb, wb, ib) in &stencil {
                    jac.add_imaged(
                        (va, ia),
                        (vb, ib),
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

    fn time_of_impact(
        &self,
        rest: &RestShape,
        from: &[Vec2],
        to: &[Vec2],
        _times: [f64; 2],
    ) -> Option<Impact> {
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
