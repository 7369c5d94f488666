//! Edge-length constraints `g_k(x) = (|e_k|² − ℓ⁰_k²) / (2 ℓ⁰_k) = 0`.

use crate::rod::RestShape;
use crate::{Mat2, Vec2};

/// The active edge-length constraints of a rod (edges with at least one free vertex).
#[derive(Clone, Debug)]
pub struct EdgeLengths {
    /// The two vertices `(a, b)` of each active constraint's edge (from `a` to `b`), in
    /// the order of the edges along the rod.
    vertices: Vec<(usize, usize)>,
    /// Whether constraint `j` shares its end vertex with the start of the next one
    /// (`j + 1`, or the first of its filament after its last on a ring whose edges are
    /// all active).
    linked: Vec<bool>,
    /// The constraints of each filament (one range but on several filaments), whose
    /// normal systems are independent.
    blocks: Vec<std::ops::Range<usize>>,
    /// On a periodic filament, the constraint of the edge across the seam and the entry
    /// of the period vector `W` its edge vector `x_b − x_a + W` includes.
    seam: Option<(usize, usize)>,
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
        let vertices: Vec<(usize, usize)> =
            edges.iter().map(|&k| polyline.edge_vertices(k)).collect();
        let m = vertices.len();
        let cyclic = polyline.is_cyclic() && m == polyline.edge_count();
        let seam = polyline.period_index().map(|w| {
            let last = edges.iter().position(|&k| k + 1 == polyline.vertices);
            (last.expect("a periodic filament has no fixed vertex"), w)
        });
        let blocks: Vec<_> = if polyline.filaments() == 1 {
            std::iter::once(0..m).collect()
        } else {
            assert_eq!(m, polyline.edge_count(), "several filaments hold no vertex");
            (0..polyline.filaments())
                .map(|f| polyline.filament_edge_range(f))
                .collect()
        };
        let mut linked = vec![false; m];
        for block in &blocks {
            for j in block.clone() {
                let next = next_in(block, j);
                linked[j] = (next > j || cyclic) && vertices[j].1 == vertices[next].0;
            }
        }
        Self {
            vertices,
            linked,
            blocks,
            seam,
            rest,
            inverse_rest,
        }
    }

    /// Number of active constraints.
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// Whether there are no active constraints.
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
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
        self.vertices[j]
    }

    /// The entry of the period vector `W` in constraint `j`'s edge vector, if `j` is the
    /// edge across a periodic filament's seam (whose gradient with respect to `W` is
    /// that with respect to `x_b`).
    #[inline(always)]
    pub fn period(&self, j: usize) -> Option<usize> {
        match self.seam {
            Some((k, w)) if k == j => Some(w),
            _ => None,
        }
    }

    /// Constraint `j`'s edge vector `e_j = x_b − x_a` (`+ W` across a periodic seam).
    #[inline(always)]
    pub fn edge(&self, j: usize, x: &[Vec2]) -> Vec2 {
        let (a, b) = self.vertices[j];
        match self.period(j) {
            Some(w) => x[b] - x[a] + x[w],
            None => x[b] - x[a],
        }
    }

    /// `u_b − u_a` (`+ u_W` with the period vector's entry `w`, across a periodic seam)
    /// of a vertex field `u` over an edge `(a, b)`: the rate of change of its edge vector
    /// for velocities.
    #[inline(always)]
    fn difference((a, b): (usize, usize), w: Option<usize>, u: impl Fn(usize) -> Vec2) -> Vec2 {
        match w {
            Some(w) => u(b) - u(a) + u(w),
            None => u(b) - u(a),
        }
    }

    /// `g_j(x)` (length).
    #[inline]
    pub fn residual(&self, j: usize, x: &[Vec2]) -> f64 {
        let l0 = self.rest[j];
        (self.edge(j, x).norm_squared() - l0 * l0) * (0.5 * self.inverse_rest[j])
    }

    /// `∂g_j/∂x_b = e / ℓ⁰` (dimensionless); the gradient with respect to `x_a` is its
    /// negative, with respect to a period vector (see [`period`](Self::period)) the same.
    #[inline]
    pub fn gradient(&self, j: usize, x: &[Vec2]) -> Vec2 {
        self.edge(j, x) * self.inverse_rest[j]
    }

    /// Largest relative edge-length error `max_j |ℓ_j − ℓ⁰_j| / ℓ⁰_j` over active constraints.
    pub fn max_relative_error(&self, x: &[Vec2]) -> f64 {
        (0..self.len())
            .map(|j| (self.edge(j, x).norm() - self.rest[j]).abs() * self.inverse_rest[j])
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
        if let Some((j, w)) = self.seam
            && j < lambda.len()
        {
            add(w, self.gradient(j, x) * lambda[j]);
        }
    }

    /// The multipliers `μ` whose forces `G(x)ᵀ μ` remove the part of the per-vertex
    /// forces `f` that acts along the constraints, in the metric of the inverse masses
    /// `w` (see [`InverseMass`]): `(G W Gᵀ) μ = G W f`, so that `G W (f − Gᵀ μ) = 0`.
    /// `G W Gᵀ` is (cyclic) tridiagonal, so this costs O(N). The result lives in
    /// `scratch` until its next use.
    pub fn normal_multipliers<'s, W: InverseMass + ?Sized>(
        &self,
        x: &[Vec2],
        w: &W,
        f: impl Fn(usize) -> Vec2,
        scratch: &'s mut ProjectionScratch,
    ) -> &'s [f64] {
        self.solve_normal_system(
            x,
            w,
            |ends, period, g| g.dot(&Self::difference(ends, period, |i| w.apply(i, f(i)))),
            scratch,
        )
    }

    /// Projects `v` onto the velocity constraints `G(x) v = 0` in the metric of the
    /// per-vertex inverse masses `w` (see [`InverseMass`]): `v ← v + W Gᵀ ν` with
    /// `(G W Gᵀ) ν = −G v`, in O(N).
    pub fn project_velocities<W: InverseMass + ?Sized>(
        &self,
        x: &[Vec2],
        w: &W,
        v: &mut [Vec2],
        scratch: &mut ProjectionScratch,
    ) {
        let velocities = &*v;
        self.solve_normal_system(
            x,
            w,
            |ends, period, g| -g.dot(&Self::difference(ends, period, |i| velocities[i])),
            scratch,
        );
        let rows = scratch.rhs.iter().zip(&scratch.gradients);
        for (&(a, b), (nu, g)) in self.vertices.iter().zip(rows) {
            let g = g * *nu;
            v[b] += w.apply(b, g);
            v[a] -= w.apply(a, g);
        }
        if let Some((j, p)) = self.seam {
            v[p] += w.apply(p, scratch.gradients[j] * scratch.rhs[j]);
        }
    }

    /// Solves `(G W Gᵀ) ν = r` with `r_j = rhs((a, b), w, ∂g_j/∂x_b)` for constraint `j`
    /// between vertices `a` and `b` (and `w`, the period vector's entry, across a
    /// periodic seam), leaving the gradients in `scratch`. (The seam's constraint is the
    /// only one with the period vector in its edge, so it adds to its diagonal only: its
    /// row is redone after the others, which take the fast path.)
    fn solve_normal_system<'s, W: InverseMass + ?Sized>(
        &self,
        x: &[Vec2],
        w: &W,
        rhs_of: impl Fn((usize, usize), Option<usize>, Vec2) -> f64,
        scratch: &'s mut ProjectionScratch,
    ) -> &'s [f64] {
        let m = self.len();
        scratch.resize(m);
        if m == 0 {
            return &scratch.rhs;
        }
        let ProjectionScratch {
            gradients,
            sub,
            diag,
            sup,
            rhs,
            work,
        } = scratch;
        let rows = self.vertices.iter().zip(&self.inverse_rest);
        let unknowns = gradients
            .iter_mut()
            .zip(diag.iter_mut().zip(rhs.iter_mut()));
        for ((&(a, b), &inverse_rest), (g, (d, r))) in rows.zip(unknowns) {
            *g = (x[b] - x[a]) * inverse_rest;
            *d = g.dot(&(w.apply(a, *g) + w.apply(b, *g)));
            *r = rhs_of((a, b), None, *g);
        }
        if let Some((j, p)) = self.seam {
            let (a, b) = self.vertices[j];
            let g = self.edge(j, x) * self.inverse_rest[j];
            gradients[j] = g;
            diag[j] = g.dot(&(w.apply(a, g) + w.apply(b, g) + w.apply(p, g)));
            rhs[j] = rhs_of((a, b), Some(p), g);
        }
        // Row j couples to the next constraint through their shared vertex, if they share
        // one (+g_j · −g_next); a ring's last row wraps to its first.
        for block in &self.blocks {
            for j in block.clone() {
                let next = next_in(block, j);
                sup[j] = if self.linked[j] {
                    -gradients[j].dot(&w.apply(self.vertices[j].1, gradients[next]))
                } else {
                    0.0
                };
                sub[next] = sup[j];
            }
            let cyclic = self.linked[block.end - 1];
            let r = block.clone();
            super::solve_tridiagonal(
                &sub[r.clone()],
                &diag[r.clone()],
                &sup[r.clone()],
                &mut rhs[r.clone()],
                &mut work[3 * r.start..3 * r.end],
                cyclic,
            );
        }
        rhs
    }
}

/// The constraint after `j` in its filament's `block`, the first after the last.
#[inline]
fn next_in(block: &std::ops::Range<usize>, j: usize) -> usize {
    if j + 1 < block.end {
        j + 1
    } else {
        block.start
    }
}

/// Per-vertex inverse masses `W_i`, 2×2: `I/m` for a free vertex, 0 for a fixed one,
/// `(I − n nᵀ)/m` for one held across `n`. A slice of scalars holds them when every
/// one is a multiple of the identity (no vertex held across a direction), a slice of
/// matrices in general.
pub trait InverseMass {
    /// `W_i u`.
    fn apply(&self, i: usize, u: Vec2) -> Vec2;
}

impl InverseMass for [f64] {
    #[inline]
    fn apply(&self, i: usize, u: Vec2) -> Vec2 {
        u * self[i]
    }
}

impl InverseMass for [Mat2] {
    #[inline]
    fn apply(&self, i: usize, u: Vec2) -> Vec2 {
        self[i] * u
    }
}

/// Reusable storage for [`EdgeLengths::normal_multipliers`].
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ddg::Polyline;

    /// A wavy rod of `n` vertices and vectors (velocities, forces) that stretch its edges.
    fn wavy(polyline: Polyline, n: usize) -> (RestShape, Vec<Vec2>, Vec<Vec2>) {
        let x: Vec<Vec2> = (0..n)
            .map(|i| {
                let s = i as f64 / n as f64 * std::f64::consts::TAU;
                Vec2::new(s.cos(), s.sin()) * (1.0 + 0.2 * (3.0 * s).sin())
            })
            .collect();
        let v = (0..n)
            .map(|i| Vec2::new((0.7 * i as f64).sin(), (1.3 * i as f64).cos()))
            .collect();
        (RestShape::from_points(polyline, &x), x, v)
    }

    /// Masses of 12 vertices, and their inverses with vertex 0 fixed (W = 0) and vertex 5
    /// held across the direction `n` returned (W = (I − n nᵀ)/m).
    fn held_inverse_masses() -> (Vec<f64>, Vec<Mat2>, Vec2) {
        let normal = Vec2::new(0.6, 0.8);
        let masses: Vec<f64> = (0..12).map(|i| 1.0 + 0.1 * i as f64).collect();
        let mut w: Vec<Mat2> = masses.iter().map(|m| Mat2::identity() / *m).collect();
        w[0] = Mat2::zeros();
        w[5] = (Mat2::identity() - normal * normal.transpose()) / masses[5];
        (masses, w, normal)
    }

    /// The largest `|g_j'(x) v|` over the constraints.
    fn largest_rate(c: &EdgeLengths, x: &[Vec2], v: &[Vec2]) -> f64 {
        (0..c.len())
            .map(|j| {
                let (a, b) = c.vertices(j);
                c.gradient(j, x).dot(&(v[b] - v[a])).abs()
            })
            .fold(0.0, f64::max)
    }

    /// Velocities projected with vertex 0 fixed (W = 0) and vertex 5 held across a
    /// direction `n` (W = (I − n nᵀ)/m) meet every constraint, leave the fixed vertex
    /// alone and move the held one only along its free direction; with scalar inverse
    /// masses they match the matrix form of the same masses.
    #[test]
    fn projected_velocities_meet_the_constraints_in_the_inverse_mass_metric() {
        for polyline in [Polyline::ring(12), Polyline::open(12)] {
            let (rest, x, v0) = wavy(polyline, 12);
            let constraints = EdgeLengths::new(&rest, &[]);
            let mut scratch = ProjectionScratch::default();
            let (masses, w, normal) = held_inverse_masses();
            let mut v = v0.clone();
            constraints.project_velocities(&x, &w[..], &mut v, &mut scratch);
            let scale = v0.iter().fold(0.0f64, |m, v| m.max(v.amax()));
            assert!(largest_rate(&constraints, &x, &v0) > 0.1 * scale);
            assert!(largest_rate(&constraints, &x, &v) < 1e-13 * scale);
            assert_eq!(v[0], v0[0]);
            assert!((v[5] - v0[5]).dot(&normal).abs() < 1e-15 * scale);

            let scalars: Vec<f64> = masses.iter().map(|m| 1.0 / m).collect();
            let matrices: Vec<Mat2> = scalars.iter().map(|w| Mat2::identity() * *w).collect();
            let (mut a, mut b) = (v0.clone(), v0.clone());
            constraints.project_velocities(&x, &scalars[..], &mut a, &mut scratch);
            constraints.project_velocities(&x, &matrices[..], &mut b, &mut scratch);
            assert!(largest_rate(&constraints, &x, &a) < 1e-13 * scale);
            for (a, b) in a.iter().zip(&b) {
                assert!((a - b).amax() < 1e-14 * scale, "{a} vs {b}");
            }
        }
    }

    /// Forces less those of the normal multipliers, with vertex 0 fixed (W = 0) and
    /// vertex 5 held across a direction `n` (W = (I − n nᵀ)/m), have no component along
    /// the constraints in the inverse-mass metric (`G W (f − Gᵀ μ) = 0`), and scalar
    /// inverse masses give the multipliers of the same masses as matrices.
    #[test]
    fn normal_multipliers_cancel_the_constraint_part_of_a_force() {
        for polyline in [Polyline::ring(12), Polyline::open(12)] {
            let (rest, x, f) = wavy(polyline, 12);
            let constraints = EdgeLengths::new(&rest, &[]);
            let mut scratch = ProjectionScratch::default();
            let (masses, w, _) = held_inverse_masses();
            let mu = constraints
                .normal_multipliers(&x, &w[..], |i| f[i], &mut scratch)
                .to_vec();
            let mut rest_force = f.clone();
            constraints.multiplier_forces(&x, &mu, |i, pull| rest_force[i] -= pull);
            let accelerations: Vec<Vec2> = (0..12).map(|i| w[i] * rest_force[i]).collect();
            let before: Vec<Vec2> = (0..12).map(|i| w[i] * f[i]).collect();
            let scale = before.iter().fold(0.0f64, |m, v| m.max(v.amax()));
            assert!(largest_rate(&constraints, &x, &before) > 0.1 * scale);
            assert!(largest_rate(&constraints, &x, &accelerations) < 1e-13 * scale);

            let scalars: Vec<f64> = masses.iter().map(|m| 1.0 / m).collect();
            let matrices: Vec<Mat2> = scalars.iter().map(|w| Mat2::identity() * *w).collect();
            let a = constraints
                .normal_multipliers(&x, &scalars[..], |i| f[i], &mut scratch)
                .to_vec();
            let b = constraints
                .normal_multipliers(&x, &matrices[..], |i| f[i], &mut scratch)
                .to_vec();
            for (a, b) in a.iter().zip(&b) {
                assert!((a - b).abs() < 1e-14 * scale, "{a} vs {b}");
            }
        }
    }
}
