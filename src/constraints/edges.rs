//! Edge-length constraints `g_k(x) = (|e_k|² − ℓ⁰_k²) / (2 ℓ⁰_k) = 0`.

use crate::ddg::Polyline;
use crate::rod::RestShape;
use crate::{Mat2, Vec2};

/// The active edge-length constraints of a rod (edges with at least one free vertex).
#[derive(Clone, Debug)]
pub struct EdgeLengths {
    polyline: Polyline,
    /// Edge index of each active constraint, increasing.
    edges: Vec<usize>,
    /// Rest length of each active constraint.
    rest: Vec<f64>,
    /// `1 / ℓ⁰` of each active constraint (the gradients and residuals are evaluated
    /// several times per Newton iteration; a multiplication is several times cheaper
    /// than a division).
    inverse_rest: Vec<f64>,
}

impl EdgeLengths {
    /// The constraints of `rest`, leaving out edges whose two vertices are both in `fixed`.
    pub fn new(rest: &RestShape, fixed: &[usize]) -> Self {
        let polyline = rest.polyline;
        let edges: Vec<usize> = (0..polyline.edge_count())
            .filter(|&k| {
                let (a, b) = polyline.edge_vertices(k);
                !(fixed.contains(&a) && fixed.contains(&b))
            })
            .collect();
        let rest: Vec<f64> = edges.iter().map(|&k| rest.edge_lengths[k]).collect();
        let inverse_rest = rest.iter().map(|l| 1.0 / l).collect();
        Self {
            polyline,
            edges,
            rest,
            inverse_rest,
        }
    }

    /// Number of active constraints.
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// Whether there are no active constraints.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    /// Rest length `ℓ⁰` of constraint `j`.
    pub fn rest_length(&self, j: usize) -> f64 {
        self.rest[j]
    }

    /// `1 / ℓ⁰` of constraint `j`.
    #[inline]
    pub fn inverse_rest_length(&self, j: usize) -> f64 {
        self.inverse_rest[j]
    }

    /// The two vertices `(a, b)` of constraint `j` (its edge runs from `a` to `b`).
    #[inline]
    pub fn vertices(&self, j: usize) -> (usize, usize) {
        self.polyline.edge_vertices(self.edges[j])
    }

    /// `g_j(x)` (length).
    #[inline]
    pub fn residual(&self, j: usize, x: &[Vec2]) -> f64 {
        let (a, b) = self.vertices(j);
        let l0 = self.rest[j];
        ((x[b] - x[a]).norm_squared() - l0 * l0) * (0.5 * self.inverse_rest[j])
    }

    /// `∂g_j/∂x_b = e / ℓ⁰` (dimensionless); the gradient with respect to `x_a` is its negative.
    #[inline]
    pub fn gradient(&self, j: usize, x: &[Vec2]) -> Vec2 {
        let (a, b) = self.vertices(j);
        (x[b] - x[a]) * self.inverse_rest[j]
    }

    /// Largest relative edge-length error `max_j |ℓ_j − ℓ⁰_j| / ℓ⁰_j` over active constraints.
    pub fn max_relative_error(&self, x: &[Vec2]) -> f64 {
        (0..self.len())
            .map(|j| {
                let (a, b) = self.vertices(j);
                ((x[b] - x[a]).norm() - self.rest[j]).abs() * self.inverse_rest[j]
            })
            .fold(0.0, f64::max)
    }

    /// The forces `G(x)ᵀ λ` of the multipliers `λ` (one per constraint) on the vertices:
    /// `± λ_j ∂g_j/∂x_b` at the two ends of edge `j`, passed to `add(vertex, force)`.
    #[inline]
    pub fn multiplier_forces(&self, x: &[Vec2], lambda: &[f64], mut add: impl FnMut(usize, Vec2)) {
        for (j, &l) in lambda.iter().enumerate() {
            let (a, b) = self.vertices(j);
            let pull = self.gradient(j, x) * l;
            add(b, pull);
            add(a, -pull);
        }
    }

    /// Projects `v` onto the velocity constraints `G(x) v = 0` in the metric of the
    /// per-vertex inverse masses `w` (2×2: `I/m` for a free vertex, 0 for a fixed one,
    /// `(I − n nᵀ)/m` for one held across `n`): `v ← v + W Gᵀ ν` with
    /// `(G W Gᵀ) ν = −G v`. `G W Gᵀ` is (cyclic) tridiagonal, so this costs O(N).
    pub fn project_velocities(
        &self,
        x: &[Vec2],
        w: &[Mat2],
        v: &mut [Vec2],
        scratch: &mut ProjectionScratch,
    ) {
        let m = self.len();
        if m == 0 {
            return;
        }
        scratch.resize(m);
        let ProjectionScratch {
            gradients,
            sub,
            diag,
            sup,
            rhs,
            work,
        } = scratch;
        let cyclic = self.polyline.is_closed() && m == self.polyline.edge_count();
        for (j, (g, (d, r))) in gradients
            .iter_mut()
            .zip(diag.iter_mut().zip(rhs.iter_mut()))
            .enumerate()
        {
            let (a, b) = self.vertices(j);
            *g = self.gradient(j, x);
            *d = g.dot(&((w[a] + w[b]) * *g));
            *r = -g.dot(&(v[b] - v[a]));
        }
        // Row j couples to the next constraint through their shared vertex, if they share
        // one (+g_j · −g_next); the last row wraps to the first on a ring.
        sub.fill(0.0);
        sup.fill(0.0);
        for j in 0..m {
            let next = if j + 1 < m { j + 1 } else { 0 };
            let shared = self.vertices(j).1;
            if (next > j || cyclic) && shared == self.vertices(next).0 {
                sup[j] = -gradients[j].dot(&(w[shared] * gradients[next]));
                sub[next] = sup[j];
            }
        }
        super::solve_tridiagonal(sub, diag, sup, rhs, work, cyclic);
        for (j, (nu, g)) in rhs.iter().zip(gradients.iter()).enumerate() {
            let (a, b) = self.vertices(j);
            let g = g * *nu;
            v[b] += w[b] * g;
            v[a] -= w[a] * g;
        }
    }
}

/// Reusable storage for [`EdgeLengths::project_velocities`].
#[derive(Clone, Debug, Default)]
pub struct ProjectionScratch {
    /// `∂g_j/∂x_b` of each constraint.
    gradients: Vec<Vec2>,
    sub: Vec<f64>,
    diag: Vec<f64>,
    sup: Vec<f64>,
    rhs: Vec<f64>,
    work: Vec<f64>,
}

impl ProjectionScratch {
    fn resize(&mut self, m: usize) {
        self.gradients.resize(m, Vec2::zeros());
        for v in [&mut self.sub, &mut self.diag, &mut self.sup, &mut self.rhs] {
            v.resize(m, 0.0);
        }
        self.work.resize(3 * m, 0.0);
    }
}
