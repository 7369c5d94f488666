//! Rigid motions: the gauge the overdamped stepper pins when nothing resists them, and
//! the momentum fix of the inertial step (step 2b of [`super::stepper`]).

use super::residual::set_vertex;
use super::stepper::{Integrator, Scheme};
use crate::Vec2;
use crate::constraints::Support;
use crate::ddg::{Polyline, perp};
use crate::model::Model;

/// The rigid motions `(a, b, ω)` — velocity `(a, b) + ω J (x − c)` — that the supports
/// leave free, as an orthonormal basis of the null space of their constraints. A held
/// end tangent (a clamp's end hinge) resists every rotation.
pub(super) fn free_rigid_motions(
    polyline: Polyline,
    supports: &[Support],
    x: &[Vec2],
    c: Vec2,
) -> Basis3 {
    let mut constrained = Basis3::default();
    // A held tangent, or periodicity along x, fixes the orientation.
    if polyline.held_tangents.contains(&true) || polyline.is_periodic() {
        constrained.add([0.0, 0.0, 1.0]);
    }
    // (A periodic filament's period vector is not a point: its support is no hold.)
    for (s, p) in supports.iter().zip(x).take(polyline.vertices) {
        let r = perp(p - c);
        match s {
            Support::Free => {}
            Support::Fixed { .. } => {
                constrained.add([1.0, 0.0, r.x]);
                constrained.add([0.0, 1.0, r.y]);
            }
            Support::Across { normal } => constrained.add([normal.x, normal.y, normal.dot(&r)]),
        }
    }
    let rank = constrained.len;
    for e in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
        constrained.add(e);
    }
    // The vectors completing the constrained directions to R³ span the null space.
    let mut free = Basis3::default();
    for v in &constrained.vectors[rank..] {
        free.add(*v);
    }
    free
}

/// An orthonormal set of at most three vectors of R³, grown by Gram–Schmidt (no
/// allocation: it runs every overdamped step).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Basis3 {
    vectors: [[f64; 3]; 3],
    pub(super) len: usize,
}

impl Basis3 {
    /// Adds the part of `v` orthogonal to the set, if it is not (nearly) dependent.
    fn add(&mut self, v: [f64; 3]) {
        let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        if self.len == 3 {
            return;
        }
        let mut w = v;
        for b in &self.vectors[..self.len] {
            let d = dot(&w, b);
            for k in 0..3 {
                w[k] -= d * b[k];
            }
        }
        let norm = dot(&w, &w).sqrt();
        if norm > 1e-9 * dot(&v, &v).sqrt().max(f64::MIN_POSITIVE) {
            self.vectors[self.len] = w.map(|x| x / norm);
            self.len += 1;
        }
    }

    pub(super) fn as_slice(&self) -> &[[f64; 3]] {
        &self.vectors[..self.len]
    }
}

impl Integrator {
    /// The rigid-motion generators pinned by the overdamped stepper, at `x_n`, weighted
    /// by the Voronoi lengths (so `P V = 0` means zero mean velocity / angular velocity of
    /// whatever rigid motions the supports leave free).
    pub(super) fn update_gauge(&mut self, model: &Model) {
        if self.gauge.is_empty() {
            return;
        }
        let voronoi = &model.rod.rest.voronoi;
        let x = &self.ws.x0;
        let c = crate::ddg::centroid(x, voronoi);
        for (mode, &[a, b, w]) in self
            .gauge
            .iter_mut()
            .zip(free_rigid_motions(model.rod.polyline(), &self.supports, x, c).as_slice())
        {
            for (i, g) in mode.iter_mut().enumerate() {
                *g = self.free[i] * (Vec2::new(a, b) + perp(x[i] - c) * w) * voronoi[i];
            }
        }
    }

    /// Step 2b (inertial, no held vertices): removes the net force and torque of the
    /// Newton residual.
    ///
    /// With the velocity update of step 4, a step changes the momentum by exactly
    /// `2 Σ_i R_{v,i}` and the angular momentum by `2 Σ_i x_{*,i} × R_{v,i}` beyond the
    /// physical impulses (friction, loads), since every internal force is force- and
    /// torque-free about the configuration it acts at, and the multipliers' forces
    /// `G(x_*)ᵀ λ` (pairs along each edge) about `x_*`, whatever `V` is. The residual of
    /// the converged iterate is not evaluated: its net force and torque are those of
    /// `Q = M (V − v_n)` less those of `(h/2) F`, which are the physical ones and are
    /// taken from the last evaluation (about its own midpoint).
    /// Adding the rigid motion `u + ω J (x_n − c)` to `V` (c the centre of mass) changes
    /// both linearly — net force by `(Σ m) u`, torque by
    /// `(h/2) (Σ m V − Σ Q) × u + ω [Σ m (x_* − c)·(x_n − c) + (h/2) Σ J (x_n − c) × Q]` —
    /// so one such motion cancels them, and momentum and angular momentum are conserved
    /// to round-off whatever the Newton iteration left. The change is of the size of the
    /// residual, and so is the change it makes to the edge lengths. On a periodic
    /// filament only the momentum is conserved, and the motion is a translation of its
    /// vertices, which leaves the period alone.
    pub(super) fn remove_residual_impulse(&mut self, model: &Model, h: f64) {
        let rod = &model.rod;
        // A periodic filament's vertices: translations are free, rotations are not.
        let (n, periodic) = (rod.polyline().vertices, rod.polyline().is_periodic());
        if self.scheme != Scheme::Inertial || self.supports[..n].iter().any(|s| *s != Support::Free)
        {
            return;
        }
        let ws = &mut self.ws;
        let c = crate::ddg::centroid(&ws.x0, &rod.rest.voronoi);
        // Q in the residual's velocity rows (the residual itself is no longer needed).
        let q = &mut ws.residual[..2 * n];
        for i in 0..n {
            set_vertex(q, i, (ws.big_v[i] - ws.v0[i]) * rod.mass(i));
        }
        let (mut net, mut torque, mut q_sum, mut p) =
            (Vec2::zeros(), 0.0, Vec2::zeros(), Vec2::zeros());
        let (mut mass, mut inertia) = (0.0, 0.0);
        for i in 0..n {
            let q = Vec2::new(q[2 * i], q[2 * i + 1]);
            let (arm, mid) = (ws.x0[i] - c, ws.x0[i] + ws.big_v[i] * (0.5 * h) - c);
            let drive = ws.force[i] * (0.5 * h);
            net += q - drive;
            torque += crate::ddg::cross(mid, q) - crate::ddg::cross(ws.x_mid[i] - c, drive);
            q_sum += q;
            p += ws.big_v[i] * rod.mass(i);
            mass += rod.mass(i);
            inertia += rod.mass(i) * mid.dot(&arm) + 0.5 * h * crate::ddg::cross(perp(arm), q);
        }
        let shift = -net / mass;
        let spin = if periodic {
            0.0
        } else {
            -(torque + 0.5 * h * crate::ddg::cross(p - q_sum, shift)) / inertia
        };
        for i in 0..n {
            ws.big_v[i] += shift + perp(ws.x0[i] - c) * spin;
            ws.x_end[i] = ws.x0[i] + ws.big_v[i] * h;
        }
    }
}
