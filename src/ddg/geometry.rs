//! The geometry of one configuration, evaluated once and shared by every force.

use super::{Polyline, angle_gradient, turning_angle, turning_angle_hessian};
use crate::{Mat2, Vec2};

/// Edges, turning angles, curvatures and curvature gradients of a configuration.
///
/// Curvature is measured against fixed Voronoi lengths `ℓ̄_i` (the rod's rest values:
/// edge lengths are constrained, so they equal the current ones to the constraint
/// tolerance): `κ_i = −φ_i / ℓ̄_i`, `∇κ_i = −∇φ_i / ℓ̄_i`. End vertices of an open
/// polyline carry `κ = 0` and a zero gradient.
#[derive(Clone, Debug)]
pub struct CurveGeometry {
    polyline: Polyline,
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
    /// Storage for a polyline's geometry (all zeros until [`update`](Self::update)).
    pub fn new(polyline: Polyline) -> Self {
        let n = polyline.vertices;
        Self {
            polyline,
            edges: vec![Vec2::zeros(); polyline.edge_count()],
            turning: vec![0.0; n],
            curvature: vec![0.0; n],
            curvature_gradient: vec![[Vec2::zeros(); 3]; n],
            edge_angle_gradients: vec![Vec2::zeros(); polyline.edge_count()],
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
        for (g, e) in self.edge_angle_gradients.iter_mut().zip(&self.edges) {
            *g = angle_gradient(*e);
        }
        for i in self.polyline.hinges() {
            let (before, after) = self.hinge_edge_indices(i);
            let (ga, gb) = (
                self.edge_angle_gradients[before],
                self.edge_angle_gradients[after],
            );
            let phi = turning_angle(self.edges[before], self.edges[after]);
            let s = -1.0 / voronoi[i];
            self.turning[i] = phi;
            self.curvature[i] = phi * s;
            self.curvature_gradient[i] = [ga * s, (-ga - gb) * s, gb * s];
        }
    }

    /// The edge vectors `(a, b) = (x_i − x_{i−1}, x_{i+1} − x_i)` meeting at hinge `i`.
    #[inline]
    pub fn hinge_edges(&self, i: usize) -> (Vec2, Vec2) {
        let (before, after) = self.hinge_edge_indices(i);
        (self.edges[before], self.edges[after])
    }

    /// The indices of the edges before and after hinge `i`.
    #[inline]
    fn hinge_edge_indices(&self, i: usize) -> (usize, usize) {
        let before = self
            .polyline
            .edge_before(i)
            .expect("hinge has an edge before");
        let after = self
            .polyline
            .edge_after(i)
            .expect("hinge has an edge after");
        (before, after)
    }

    /// `∇²κ_i = −∇²φ_i / ℓ̄_i` as 3×3 blocks over `(x_{i−1}, x_i, x_{i+1})` (1/length³).
    pub fn curvature_hessian(&self, i: usize, voronoi: f64) -> [[Mat2; 3]; 3] {
        let (a, b) = self.hinge_edges(i);
        turning_angle_hessian(a, b).map(|row| row.map(|h| h * (-1.0 / voronoi)))
    }

    /// Curvature rate `κ̇_i = ∇κ_i · v` at hinge `i` for vertex velocities `v` (1/(length·time)).
    #[inline]
    pub fn curvature_rate(&self, i: usize, v: &[Vec2]) -> f64 {
        let (p, n) = self.polyline.neighbours(i).expect("hinge");
        let g = &self.curvature_gradient[i];
        g[0].dot(&v[p]) + g[1].dot(&v[i]) + g[2].dot(&v[n])
    }
}
