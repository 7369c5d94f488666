//! The Newton system of a step: the residual `(R_v, R_g, R_p)` of an iterate, its
//! matrix, and the corrections (step 2 of [`super::stepper`]).

use super::StepError;
use super::frames::{FramedAssembly, update_frames};
use super::stepper::{Integrator, InverseMasses, Scheme};
use crate::constraints::{ProjectionScratch, Support};
use crate::ddg::CurveGeometry;
use crate::forces::{JacobianBlocks, JacobianScale, Powers, RodState};
use crate::model::Model;
use crate::{Mat2, Vec2};

#[derive(Debug)]
pub(super) struct Workspace {
    pub(super) x0: Vec<Vec2>,
    pub(super) v0: Vec<Vec2>,
    pub(super) big_v: Vec<Vec2>,
    pub(super) lambda: Vec<f64>,
    pub(super) mu: Vec<f64>,
    pub(super) x_mid: Vec<Vec2>,
    pub(super) x_end: Vec<Vec2>,
    pub(super) geometry: CurveGeometry,
    pub(super) force: Vec<Vec2>,
    pub(super) residual: Vec<f64>,
    pub(super) frames: Vec<Mat2>,
    pub(super) blocks: JacobianBlocks,
    pub(super) projection: ProjectionScratch,
    /// Positions a trial motion would reach (for the crossing guard).
    pub(super) trial: Vec<Vec2>,
    /// The powers of the last evaluated force at its iterate, for the step's work.
    pub(super) powers: Powers,
}

/// Size of the residual of one Newton iterate.
#[derive(Clone, Copy, Debug)]
pub(super) struct Residual {
    /// Largest relative edge error at `x_{n+1}`.
    pub edge: f64,
    /// Force-balance residual relative to its largest term.
    pub force: f64,
    /// The supports' power `Σ J · V` (see [`Integrator::hold`]).
    pub support_power: f64,
}

impl Integrator {
    /// Step 2a (inertial, without dissipation): replaces the predicted multipliers by
    /// those consistent with the predicted `V`, `λ ← λ + μ` with
    /// `G(x_*) M⁻¹ (R_v − G(x_*)ᵀ μ) = 0` (one O(N) tridiagonal solve), and updates the
    /// residual and the supports' power (see [`hold`](Self::hold)) to match.
    ///
    /// The midpoint multipliers carry the velocity's alternating normal component (see
    /// [`finish_step`](Self::finish_step)), which no extrapolation predicts: left to the
    /// Newton iteration, its error is corrected through a lagged factorisation that has
    /// drifted from the current one in exactly those directions, and a near-linear ring
    /// needs two corrections per step instead of one.
    pub(super) fn consistent_multipliers(&mut self, residual: &mut Residual) {
        // Projected end velocities (with dissipation, see `finish_step`) carry no
        // alternating component, and their multipliers extrapolate well.
        if self.scheme != Scheme::Inertial || self.dissipative {
            return;
        }
        let ws = &mut self.ws;
        let r = &mut ws.residual;
        let row = |i: usize| Vec2::new(r[2 * i], r[2 * i + 1]);
        let mu = match &self.inverse_mass {
            InverseMasses::Isotropic(w) => {
                self.constraints
                    .normal_multipliers(&ws.x_mid, &w[..], row, &mut ws.projection)
            }
            InverseMasses::General(w) => {
                self.constraints
                    .normal_multipliers(&ws.x_mid, &w[..], row, &mut ws.projection)
            }
        };
        for (l, d) in ws.lambda.iter_mut().zip(mu) {
            *l += d;
        }
        self.constraints
            .multiplier_forces(&ws.x_mid, mu, |i, pull| add_vertex(r, i, -pull));
        residual.support_power = self.hold();
    }

    /// Zeroes the residual's rows of held directions, and returns the power of the
    /// impulses the supports apply there, `Σ_i J_i · V_i` (`J_i` the held part of the
    /// momentum residual: what the support supplies over half the step). Over a whole
    /// step the supports do work `2 Σ_i J_i · V_i` (zero unless a held vertex moves).
    fn hold(&mut self) -> f64 {
        if !self.any_held {
            return 0.0;
        }
        let (r, v) = (&mut self.ws.residual, &self.ws.big_v);
        let mut power = 0.0;
        for (i, support) in self.supports.iter().enumerate() {
            if *support != Support::Free {
                let row = Vec2::new(r[2 * i], r[2 * i + 1]);
                let free = self.free[i] * row;
                power += (row - free).dot(&v[i]);
                set_vertex(r, i, free);
            }
        }
        power
    }

    /// The end positions `x_{n+1} = x_n + h V` of the current iterate, and their largest
    /// relative edge error.
    pub(super) fn end_edge_error(&mut self, h: f64) -> f64 {
        let ws = &mut self.ws;
        for ((end, x), v) in ws.x_end.iter_mut().zip(&ws.x0).zip(&ws.big_v) {
            *end = x + v * h;
        }
        self.constraints.max_relative_error(&ws.x_end)
    }

    /// Adds the Newton correction held in the residual buffer to `(V, λ, μ)`, or fails,
    /// leaving the iterate alone, if the correction is not finite (the largest-magnitude
    /// tests of convergence pass NaN over, so it must not reach them).
    pub(super) fn apply_correction(&mut self) -> Result<(), StepError> {
        let ws = &mut self.ws;
        let n = ws.big_v.len();
        let m = ws.lambda.len();
        let delta = &ws.residual;
        // Every entry tested, without stopping at the first: the test vectorises.
        if !delta.iter().fold(true, |finite, d| finite & d.is_finite()) {
            return Err(StepError::NonFinite {
                quantity: "Newton correction",
            });
        }
        for (i, v) in ws.big_v.iter_mut().enumerate() {
            // Held directions keep their prescribed values exactly.
            *v += self.free[i] * Vec2::new(delta[2 * i], delta[2 * i + 1]);
        }
        for (l, d) in ws.lambda.iter_mut().zip(&delta[2 * n..2 * n + m]) {
            *l += d;
        }
        for (mu, d) in ws.mu.iter_mut().zip(&delta[2 * n + m..]) {
            *mu += d;
        }
        Ok(())
    }

    /// The midpoint and end positions of the current iterate, and the midpoint geometry.
    pub(super) fn update_iterate_geometry(&mut self, model: &Model, h: f64) {
        let ws = &mut self.ws;
        for i in 0..ws.x0.len() {
            ws.x_mid[i] = ws.x0[i] + ws.big_v[i] * (0.5 * h);
            ws.x_end[i] = ws.x0[i] + ws.big_v[i] * h;
        }
        let rest = &model.rod.rest;
        if rest.turns() {
            let (tangents, rates) = rest.held_over(model.rod.time, model.rod.time + h);
            ws.geometry.hold_tangents(tangents, rates);
        }
        ws.geometry.update(&ws.x_mid, &rest.voronoi);
    }

    /// The work of the turning clamps over a step of `h` from the model's time: the
    /// conservative energies at the midpoint shape `x_*` with the held tangents of the
    /// step's end, less those with the tangents of its start — the midpoint rule's
    /// `h ∂E/∂t` exactly, the bending energy being quadratic in the held angle and the
    /// step's held tangents turned by the mean of its ends' angles
    /// ([`crate::rod::RestShape::held_over`]). Zero unless a clamp turns. It leaves the
    /// workspace geometry at the step's start tangents: the next iterate's evaluation
    /// holds its own.
    pub(super) fn turn_work(&mut self, model: &Model, h: f64) -> f64 {
        let rest = &model.rod.rest;
        if !rest.turns() {
            return 0.0;
        }
        let t = model.rod.time;
        let ws = &mut self.ws;
        let (_, rates) = rest.held_over(t, t + h);
        let mut energy = |tangents| {
            ws.geometry.hold_tangents(tangents, rates);
            ws.geometry.update(&ws.x_mid, &rest.voronoi);
            let state = RodState {
                rest,
                positions: &ws.x_mid,
                velocities: &ws.big_v,
                geometry: &ws.geometry,
                time: t + 0.5 * h,
            };
            crate::forces::potential_energy(&model.forces, &state)
        };
        energy(rest.held_tangents_at(t + h)) - energy(rest.held_tangents_at(t))
    }

    /// Evaluates the residual `(R_v, R_g, R_p)` of the current iterate into the residual
    /// buffer, leaving the midpoint geometry and force `F(x_*, V)` in the workspace.
    pub(super) fn evaluate(&mut self, model: &Model, h: f64) -> Result<Residual, StepError> {
        let rod = &model.rod;
        let n = rod.positions.len();
        let m = self.constraints.len();
        self.update_iterate_geometry(model, h);
        {
            let ws = &mut self.ws;
            ws.force.fill(Vec2::zeros());
            let state = RodState {
                rest: &rod.rest,
                positions: &ws.x_mid,
                velocities: &ws.big_v,
                geometry: &ws.geometry,
                time: rod.time + 0.5 * h,
            };
            ws.powers = crate::forces::add_forces_with_powers(&model.forces, &state, &mut ws.force);
        }
        // R_v = M (V − v_n) − (h/2) F − G(x_a)ᵀ λ − Pᵀ μ, zero in held directions.
        let mut scale: f64 = 0.0;
        let ws = &mut self.ws;
        let anchor = &ws.x_mid;
        let r = &mut ws.residual;
        for i in 0..n {
            let inertia = (ws.big_v[i] - ws.v0[i]) * rod.mass(i);
            let drive = ws.force[i] * (0.5 * h);
            if !matches!(self.supports[i], Support::Fixed { .. }) {
                scale = scale.max(inertia.amax()).max(drive.amax());
            }
            set_vertex(r, i, inertia - drive);
        }
        self.constraints
            .multiplier_forces(anchor, &ws.lambda, |i, pull| {
                scale = scale.max(pull.amax());
                add_vertex(r, i, -pull);
            });
        for (mode, mu) in self.gauge.iter().zip(&ws.mu) {
            for (i, p) in mode.iter().enumerate() {
                add_vertex(r, i, -p * *mu);
            }
        }
        if let Some((w, tension)) = &mut self.held_period {
            // What the held period's row lacks its support supplies, over half a step:
            // `(h/2) f`. Its x is the axial force.
            *tension = 2.0 * self.ws.residual[2 * *w] / h;
        }
        let support_power = self.hold();
        let r = &self.ws.residual;
        let force_norm = r[..2 * n].iter().fold(0.0, |acc: f64, x| acc.max(x.abs()));
        let mut force = if force_norm == 0.0 {
            0.0
        } else {
            force_norm / scale
        };
        // R_g = g(x_{n+1}) / h.
        let mut edge: f64 = 0.0;
        let inverse_h = 1.0 / h;
        for j in 0..m {
            let g = self.constraints.residual(j, &self.ws.x_end);
            self.ws.residual[2 * n + j] = g * inverse_h;
            edge = edge.max(g.abs() * self.constraints.inverse_rest_length(j));
        }
        // R_p = P V.
        for (k, mode) in self.gauge.iter().enumerate() {
            let (p, size) = mode
                .iter()
                .zip(&self.ws.big_v)
                .fold((0.0, 0.0), |(p, s), (m, v)| {
                    (p + m.dot(v), s + m.norm() * v.norm())
                });
            self.ws.residual[2 * n + m + k] = p;
            if p != 0.0 {
                force = force.max(p.abs() / size);
            }
        }
        if !(force.is_finite() && edge.is_finite()) {
            return Err(StepError::NonFinite { quantity: "state" });
        }
        Ok(Residual {
            edge,
            force,
            support_power,
        })
    }

    /// Assembles the Newton matrix at the current iterate (after `evaluate`).
    pub(super) fn assemble(&mut self, model: &Model, h: f64) {
        let rod = &model.rod;
        let n = rod.positions.len();
        let m = self.constraints.len();
        update_frames(
            rod.polyline(),
            &self.ws.geometry.edges,
            &self.supports,
            &mut self.ws.frames,
        );
        let ws = &mut self.ws;
        self.kkt.begin(2 * n + m + self.gauge.len());
        let held = &self.held;
        let mut kkt = FramedAssembly {
            kkt: &mut self.kkt,
            frames: &ws.frames,
            held,
        };
        ws.blocks.clear();
        let state = RodState {
            rest: &rod.rest,
            positions: &ws.x_mid,
            velocities: &ws.big_v,
            geometry: &ws.geometry,
            time: rod.time + 0.5 * h,
        };
        // ∂R_v/∂V = M − (h/2) [(h/2) ∂F/∂x + ∂F/∂v] − …
        let scale = JacobianScale {
            position: -0.25 * h * h,
            velocity: -0.5 * h,
        };
        crate::forces::add_jacobians(&model.forces, &state, scale, &mut ws.blocks);
        if self.scheme == Scheme::Inertial {
            for i in 0..n {
                kkt.block(i, i, Mat2::identity() * rod.mass(i));
            }
        }
        for (a, b, block) in ws.blocks.iter() {
            kkt.block(a, b, block);
        }
        let anchor = &ws.x_mid;
        for j in 0..m {
            let (a, b) = self.constraints.vertices(j);
            let col = 2 * n + j;
            // The edge vector's signs on its entries: `e = x_b − x_a` (`+ W` on a seam).
            let ends = [(b, 1.0), (a, -1.0)];
            let period = self.constraints.period(j).map(|w| (w, 1.0));
            let ends = ends.iter().chain(period.iter());
            {
                // −∂(G(x_*)ᵀ λ)/∂V = −(h/2) λ_j ∇²g_j, ∇²g_j = (1/ℓ⁰) s sᵀ ⊗ I over the
                // edge vector's entries and signs s.
                let c = 0.5 * h * ws.lambda[j] / self.constraints.rest_length(j);
                for &(row, sr) in ends.clone() {
                    for &(other, so) in ends.clone() {
                        kkt.block(row, other, Mat2::identity() * (-c * sr * so));
                    }
                }
            }
            let ga = self.constraints.gradient(j, anchor);
            let ge = self.constraints.gradient(j, &ws.x_end);
            for &(vertex, sign) in ends {
                kkt.column(vertex, col, ga * -sign);
                kkt.row(col, vertex, ge * sign);
            }
        }
        for (k, mode) in self.gauge.iter().enumerate() {
            let col = 2 * n + m + k;
            for (i, p) in mode.iter().enumerate() {
                kkt.column(i, col, -p);
                kkt.row(col, i, *p);
            }
        }
        // Held local directions: identity rows (their corrections vanish).
        for (i, h) in held.iter().enumerate() {
            for d in (0..2).filter(|&d| h[d]) {
                kkt.kkt.push(2 * i + d, 2 * i + d, 1.0);
            }
        }
    }
}

/// Writes vertex `i`'s two components into a DOF vector.
#[inline]
pub(super) fn set_vertex(r: &mut [f64], i: usize, v: Vec2) {
    r[2 * i] = v.x;
    r[2 * i + 1] = v.y;
}

/// Adds to vertex `i`'s two components of a DOF vector.
#[inline]
pub(super) fn add_vertex(r: &mut [f64], i: usize, v: Vec2) {
    r[2 * i] += v.x;
    r[2 * i + 1] += v.y;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrator::IntegratorParams;

    /// The residual of the Newton unknowns `z = (V, λ)` of a step of `h` from the
    /// model's state.
    fn residual_at(it: &mut Integrator, model: &Model, h: f64, z: &[f64]) -> Vec<f64> {
        let n = model.rod.positions.len();
        for i in 0..n {
            it.ws.big_v[i] = Vec2::new(z[2 * i], z[2 * i + 1]);
        }
        it.ws.lambda.copy_from_slice(&z[2 * n..]);
        it.evaluate(model, h).expect("finite");
        it.ws.residual.clone()
    }

    /// The Newton matrix is the derivative of the residual with respect to `(V, λ)`
    /// (in the vertex frames), against central differences, for an inertial and an
    /// overdamped ring and periodic filament (its period vector and applied tension
    /// included) with tension in its multipliers, at a large step.
    #[test]
    fn the_newton_matrix_is_the_derivative_of_the_residual() {
        let ring = "shape = \"ring\"\nradius = 1.0\nvertices = 16\n\
                    perturbation = [{ mode = 2, amplitude = 0.1 }, { mode = 3, amplitude = 0.05 }]";
        let periodic = "shape = \"periodic\"\nlength = 3.0\nvertices = 16\n\
                        perturbation = [{ mode = 1, amplitude = 0.2 }, { mode = 3, amplitude = 0.02 }]";
        let cases = [
            (ring, 1.0, ""),
            (ring, 0.0, ""),
            (periodic, 1.0, "tension = -0.7\n"),
        ];
        for (filament, density, tension) in cases.into_iter().chain([(periodic, 0.0, "")]) {
            let text = format!(
                "[filament]\n{filament}\n\
                 [material]\nzeta = 1.5\ndensity = {density}\n[environment]\nfriction = 0.5\n{tension}\
                 [time]\ndt = 0.05\nduration = 1\noutput_interval = 1\n"
            );
            let scenario = crate::scenario::Scenario::parse(&text, &[]).expect("scenario");
            let mut model = crate::scenario::build(&scenario).expect("model");
            let n = model.rod.positions.len();
            for (i, v) in model.rod.velocities.iter_mut().enumerate() {
                *v = Vec2::new((0.7 * i as f64).sin(), (1.3 * i as f64).cos()) * 0.3;
            }
            let mut it = Integrator::new(&model, IntegratorParams::default()).expect("integrator");
            let h = 0.05;
            it.begin_step(&model).expect("no contact to guard");
            let m = it.constraints.len();
            let z: Vec<f64> = (0..2 * n + m)
                .map(|k| {
                    if k < 2 * n {
                        0.2 * (0.37 * k as f64).sin()
                    } else {
                        0.02 * (1.0 + 0.3 * (0.91 * k as f64).cos())
                    }
                })
                .collect();
            residual_at(&mut it, &model, h, &z);
            it.assemble(&model, h);
            let local = it.kkt.dense();
            let size = 2 * n + m;
            let mut fd = nalgebra::DMatrix::zeros(size, size);
            for k in 0..size {
                let eps = 1e-6 * z[k].abs().max(1e-3);
                let (mut up, mut down) = (z.clone(), z.clone());
                up[k] += eps;
                down[k] -= eps;
                let (a, b) = (
                    residual_at(&mut it, &model, h, &up),
                    residual_at(&mut it, &model, h, &down),
                );
                for r in 0..size {
                    fd[(r, k)] = (a[r] - b[r]) / (2.0 * eps);
                }
            }
            residual_at(&mut it, &model, h, &z);
            // Into the frames: rows and columns of vertex i rotated by its frame.
            let mut d = nalgebra::DMatrix::identity(size, size);
            for (i, f) in it.ws.frames.iter().enumerate() {
                for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                    d[(2 * i + r, 2 * i + c)] = f[(r, c)];
                }
            }
            let mut expected = d.transpose() * &fd * &d;
            // Held local directions (a periodic filament's period's y) have identity rows.
            for (i, held) in it.held.iter().enumerate() {
                for k in (0..2).filter(|&k| held[k]) {
                    expected[(2 * i + k, 2 * i + k)] = 1.0;
                }
            }
            let scale = expected.amax();
            let error = (&local - &expected).amax();
            assert!(
                error < 1e-6 * scale,
                "{filament}, density {density}: {error:e} of {scale:e}"
            );
        }
    }
}
