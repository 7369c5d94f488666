//! The geometry of one configuration, evaluated once and shared by every force.

use std::ops::Range;

use super::{Polyline, angle_gradient, angle_hessian, turning_angle, turning_angle_hessian};
use crate::{Mat2, Vec2};

/// Edges, turning angles, curvatures and curvature gradients of a configuration.
///
/// Curvature is measured against fixed Voronoi lengths `ℓ̄_i` (the rod's rest values:
/// edge lengths are constrained, so they equal the current ones to the constraint
/// tolerance): `κ_i = −φ_i / ℓ̄_i`, `∇κ_i = −∇φ_i / ℓ̄_i`. A free end of an open
/// polyline carries `κ = 0` and a zero gradient. A held end (a clamp) is a hinge whose
/// turning angle runs from the held tangent `t` (a fixed ghost edge) to the end edge:
/// `φ_0 = θ(e_0) − θ(t)` at the start, `φ_{N−1} = θ(t) − θ(e_{N−2})` at the end, over
/// the end vertex's half-edge Voronoi length — the midpoint rule of `∫ κ² ds` over the
/// half edge at the wall, where the moment is largest. Its gradient has no component on
/// the ghost side.
#[derive(Clone, Debug)]
pub struct CurveGeometry {
    polyline: Polyline,
    /// The held unit tangents at the start and the end (used where the polyline holds them).
    held_tangents: [Vec2; 2],
    /// Their angular rates (radians/time): a clamp that turns.
    held_rates: [f64; 2],
    /// The curvature rate the held tangents' turning adds at the end hinges,
    /// `∂κ/∂t = +θ̇₀/ℓ̄₀` at the start and `−θ̇₁/ℓ̄_{N−1}` at the end (1/(length·time)).
    turning_rates: [f64; 2],
    /// Edge vectors `e_k = x_{k+1} − x_k`.
    pub edges: Vec<Vec2>,
    /// Signed turning angles `φ_i` (radians), zero at open ends.
    pub turning: Vec<f64>,
    /// Curvatures `κ_i` (1/length), paper's sign.
    pub curvature: Vec<f64>,
    /// `∇κ_i` with respect to `(x_{i−1}, x_i, x_{i+1})` (1/length²).
    pub curvature_gradient: Vec<[Vec2; 3]>,
    /// `∇θ(e_k) = J e_k / |e_k|²`, the gradient of each edge's polar angle (1/length):
    /// shared by the turning angles at its two ends.
    edge_angle_gradients: Vec<Vec2>,
}

impl CurveGeometry {
    /// Storage for the geometry of a polyline's configurations, with the unit tangents
    /// its held ends keep (see [`Polyline::held_tangents`]; ignored where none is held),
    /// all zeros until [`update`](Self::update).
    pub fn new(polyline: Polyline, held_tangents: [Vec2; 2]) -> Self {
        let n = polyline.vertices;
        Self {
            polyline,
            held_tangents,
            held_rates: [0.0; 2],
            turning_rates: [0.0; 2],
            edges: vec![Vec2::zeros(); polyline.edge_count()],
            turning: vec![0.0; n],
            curvature: vec![0.0; n],
            curvature_gradient: vec![[Vec2::zeros(); 3]; n],
            edge_angle_gradients: vec![Vec2::zeros(); polyline.edge_count()],
        }
    }

    /// Holds `tangents`, turning at `rates` (radians/time), at the ends from the next
    /// [`update`](Self::update) on (a clamp that turns).
    pub fn hold_tangents(&mut self, tangents: [Vec2; 2], rates: [f64; 2]) {
        self.held_tangents = tangents;
        self.held_rates = rates;
    }

    /// The curvature rate at hinge `i` that the turning of a held tangent adds to
    /// `∇κ_i · v` (zero but at a held end whose clamp turns; a ring holds none).
    #[inline(always)]
    pub fn turning_rate(&self, i: usize) -> f64 {
        if i == 0 {
            self.turning_rates[0]
        } else if i + 1 == self.polyline.vertices {
            self.turning_rates[1]
        } else {
            0.0
        }
    }

    /// The polyline this geometry belongs to.
    pub fn polyline(&self) -> Polyline {
        self.polyline
    }

    /// Re-evaluates everything at `points`, with curvature normalised by `voronoi`.
    ///
    /// `∇φ_i = (∇θ(a), −∇θ(a) − ∇θ(b), ∇θ(b))` (see [`super::turning_angle_gradient`])
    /// from the edges' polar-angle gradients, each evaluated once.
    pub fn update(&mut self, points: &[Vec2], voronoi: &[f64]) {
        super::edges(self.polyline, points, &mut self.edges);
        let (held, n) = (self.polyline.held_tangents, self.polyline.vertices);
        self.turning_rates = [
            if held[0] {
                self.held_rates[0] / voronoi[0]
            } else {
                0.0
            },
            if held[1] {
                -self.held_rates[1] / voronoi[n - 1]
            } else {
                0.0
            },
        ];
        for (g, e) in self.edge_angle_gradients.iter_mut().zip(&self.edges) {
            *g = angle_gradient(*e);
        }
        // One filament's indexing, known as such, is as short as it was without several.
        match self.polyline.one_filament() {
            Some(one) => self.update_hinges(one, voronoi),
            None => self.update_hinges(self.polyline, voronoi),
        }
    }

    /// The turning angles, curvatures and their gradients at the hinges of `polyline`
    /// (this geometry's), from the edges.
    #[inline(always)]
    fn update_hinges(&mut self, polyline: Polyline, voronoi: &[f64]) {
        for hinges in polyline.hinge_ranges() {
            for i in hinges {
                let (before, after) = polyline.edges_around(i);
                // A ghost edge is fixed: its polar angle has no gradient.
                let (a, ga) = before.map_or((self.held_tangents[0], Vec2::zeros()), |k| {
                    (self.edges[k], self.edge_angle_gradients[k])
                });
                let (b, gb) = after.map_or((self.held_tangents[1], Vec2::zeros()), |k| {
                    (self.edges[k], self.edge_angle_gradients[k])
                });
                let phi = turning_angle(a, b);
                let s = -1.0 / voronoi[i];
                self.turning[i] = phi;
                self.curvature[i] = phi * s;
                self.curvature_gradient[i] = [ga * s, (-ga - gb) * s, gb * s];
            }
        }
    }

    /// The edge vectors `(a, b) = (x_i − x_{i−1}, x_{i+1} − x_i)` meeting at hinge `i`
    /// (a held tangent for a ghost edge).
    #[inline]
    pub fn hinge_edges(&self, i: usize) -> (Vec2, Vec2) {
        let (before, after) = self.hinge_edge_indices(i);
        (
            before.map_or(self.held_tangents[0], |k| self.edges[k]),
            after.map_or(self.held_tangents[1], |k| self.edges[k]),
        )
    }

    /// The indices of the edges before and after hinge `i`; `None` for a ghost edge.
    #[inline]
    fn hinge_edge_indices(&self, i: usize) -> (Option<usize>, Option<usize>) {
        debug_assert!(self.polyline.is_hinge(i), "vertex {i} is not a hinge");
        self.polyline.edges_around(i)
    }

    /// `∇²κ_i = −∇²φ_i / ℓ̄_i` as 3×3 blocks over the hinge's stencil
    /// ([`Polyline::hinge_stencil`]) (1/length³); a ghost edge contributes nothing.
    pub fn curvature_hessian(&self, i: usize, voronoi: f64) -> [[Mat2; 3]; 3] {
        let (before, after) = self.hinge_edge_indices(i);
        let scale = -1.0 / voronoi;
        match (before, after) {
            (Some(a), Some(b)) => turning_angle_hessian(self.edges[a], self.edges[b]),
            (None, Some(b)) => {
                let hb = angle_hessian(self.edges[b]);
                let zero = Mat2::zeros();
                [[zero; 3], [zero, hb, -hb], [zero, -hb, hb]]
            }
            (Some(a), None) => {
                let ha = angle_hessian(self.edges[a]);
                let zero = Mat2::zeros();
                [[-ha, ha, zero], [ha, -ha, zero], [zero; 3]]
            }
            (None, None) => [[Mat2::zeros(); 3]; 3],
        }
        .map(|row| row.map(|h| h * scale))
    }

    /// The images (see [`Polyline::image`]) of hinge `i`'s stencil
    /// ([`Polyline::hinge_stencil`]): `[−1, 0, 0]` at vertex 0 of a periodic filament,
    /// `[0, 0, 1]` at vertex `N − 1`, zeros elsewhere.
    #[inline]
    pub fn hinge_images(&self, i: usize) -> [f64; 3] {
        let p = self.polyline;
        if p.is_periodic() {
            [p.image(i, -1), 0.0, p.image(i, 1)]
        } else {
            [0.0; 3]
        }
    }

    /// A vertex field (positions, velocities) on hinge `i`'s stencil as its turning angle
    /// sees it, unwrapped across a periodic filament's seam: `u_j + image · u_W`.
    #[inline(always)]
    pub fn hinge_values(&self, i: usize, u: &[Vec2]) -> [Vec2; 3] {
        let vertices = self.polyline.hinge_stencil(i).expect("hinge");
        let images = self.hinge_images(i);
        std::array::from_fn(|k| self.polyline.at_image(u, vertices[k], images[k]))
    }

    /// The gradient of `κ_i` with respect to the period vector of a periodic filament,
    /// `Σ_k image_k ∇_k κ_i` (zero away from the seam and on other polylines).
    #[inline]
    pub fn curvature_period_gradient(&self, i: usize) -> Vec2 {
        let g = &self.curvature_gradient[i];
        let [before, _, after] = self.hinge_images(i);
        g[0] * before + g[2] * after
    }

    /// Curvature rate `κ̇_i = ∇κ_i · v` at hinge `i` for vertex velocities `v`
    /// (1/(length·time)), and at a held end whose clamp turns the rate its turning adds
    /// ([`turning_rate`](Self::turning_rate)); on a periodic filament `v` includes the
    /// period's rate.
    #[inline(always)]
    pub fn curvature_rate(&self, i: usize, v: &[Vec2]) -> f64 {
        self.curvature_rate_on(self.polyline, i, v)
    }

    /// `out[k] += scale · κ̇_i` at the hinges `i = hinges.start + k` (see
    /// [`curvature_rate`](Self::curvature_rate)).
    pub fn add_curvature_rates(
        &self,
        hinges: Range<usize>,
        v: &[Vec2],
        scale: f64,
        out: &mut [f64],
    ) {
        let add = |polyline| {
            for (i, o) in hinges.zip(out) {
                *o += scale * self.curvature_rate_on(polyline, i, v);
            }
        };
        match self.polyline.one_filament() {
            Some(one) => add(one),
            None => add(self.polyline),
        }
    }

    /// [`curvature_rate`](Self::curvature_rate) with this geometry's `polyline`.
    #[inline(always)]
    fn curvature_rate_on(&self, polyline: Polyline, i: usize, v: &[Vec2]) -> f64 {
        let [p, _, n] = polyline.hinge_stencil(i).expect("hinge");
        let g = &self.curvature_gradient[i];
        let rate = g[0].dot(&v[p]) + g[1].dot(&v[i]) + g[2].dot(&v[n]) + self.turning_rate(i);
        // `Σ_k ∇_k κ · (v_k + image_k v_W)`, the images' part gathered.
        match self.polyline.period_index() {
            Some(w) => rate + self.curvature_period_gradient(i).dot(&v[w]),
            None => rate,
        }
    }
}
