//! The geometry of one configuration, evaluated once and shared by every force.

use super::{Polyline, turning_angle, turning_angle_gradient, turning_angle_hessian};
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
        }
    }

    /// The polyline this geometry belongs to.
    pub fn polyline(&self) -> Polyline {
        self.polyline
    }

    /// Re-evaluates everything at `points`, with curvature normalised by `voronoi`.
    pub fn update(&mut self, points: &[Vec2], voronoi: &[f64]) {
        super::edges(self.polyline, points, &mut self.edges);
        for i in self.polyline.hinges() {
            let (a, b) = self.hinge_edges(i);
            let phi = turning_angle(a, b);
            self.turning[i] = phi;
            self.curvature[i] = -phi / voronoi[i];
            let g = turning_angle_gradient(a, b);
            let s = -1.0 / voronoi[i];
            self.curvature_gradient[i] = [g[0] * s, g[1] * s, g[2] * s];
        }
    }

    /// The edge vectors `(a, b) = (x_i − x_{i−1}, x_{i+1} − x_i)` meeting at hinge `i`.
    #[inline]
    pub fn hinge_edges(&self, i: usize) -> (Vec2, Vec2) {
        let before = self
            .polyline
            .edge_before(i)
            .expect("hinge has an edge before");
        let after = self
            .polyline
            .edge_after(i)
            .expect("hinge has an edge after");
        (self.edges[before], self.edges[after])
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
