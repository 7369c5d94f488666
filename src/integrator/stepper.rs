//! The integrator and its step: the implicit midpoint rule with edge-length constraints
//! (inertial rods, `ρ > 0`) and the overdamped midpoint stepper (`ρ = 0`), sharing one
//! Newton solve.
//!
//! With `h` the time step, `V` the velocity over the step (so `x_{n+1} = x_n + h V`),
//! `x_* = x_n + (h/2) V` the midpoint and `F(x, v)` the sum of all forces, a step is:
//!
//! 1. **Predict** `V` and the multipliers by polynomial extrapolation through the last
//!    steps' values, of the order (1–5) that best predicted the previous step — on a ring
//!    carrying a travelling wave, in the frame that moves and turns with the wave, if that
//!    predicted better (see [`super::predictor::travelling`]; [`Predictor`]).
//! 2. **Solve** for `V`, the edge multipliers `λ` (and, overdamped without friction, the
//!    rigid-motion multipliers `μ`) by Newton's method:
//!    * `R_v = M (V − v_n) − (h/2) F(x_*, V) − G(x_*)ᵀ λ − Pᵀ μ = 0`,
//!    * `R_g = g(x_n + h V) / h = 0` (every edge length to the tolerance),
//!    * `R_p = P V = 0`.
//!
//!    The Newton matrix `[[M − (h²/4) ∂F/∂x − (h/2) ∂F/∂v − (h/2) Σ λ_j ∇²g_j, −G(x_*)ᵀ],
//!    [G(x_{n+1}), 0]]` ([`super::residual`]) is sparse and banded
//!    ([`super::layout`]); its LU factorisation is reused across iterations and steps (in
//!    co-rotating vertex frames, [`super::frames`], and on rings under the cyclic shift by
//!    which a travelling wave has moved since; [`Reuse`]) and refreshed only when
//!    convergence slows; the iteration ([`super::newton`]) converges to the exact
//!    residual, to round-off.
//!
//!    2a. (Inertial, without dissipation.) After the first evaluation the predicted
//!    multipliers are replaced by those consistent with the predicted `V` (one
//!    tridiagonal solve; with dissipation the end velocities of step 4 are projected,
//!    and the multipliers extrapolate well as they are).
//!    2b. (Inertial, no held vertices.) The residual's net force and torque are removed
//!    by a rigid motion of `V`, so momentum and angular momentum are exact
//!    ([`super::gauge`], which also holds the overdamped rigid-motion gauge `P`).
//! 3. **Move**: `x_{n+1} = x_n + h V`.
//! 4. **Velocity** (inertial): `v_{n+1} = 2 V − v_n`, which by `R_v = 0` is
//!    `V + M⁻¹ ((h/2) F(x_*, V) + G(x_*)ᵀ λ)`; with dissipation, projected onto
//!    `G(x_{n+1}) v_{n+1} = 0` (an O(N) tridiagonal solve). Overdamped: `v_{n+1} = V`.
//!
//! A step whose Newton iteration fails is halved, up to
//! [`IntegratorParams::max_splits`] times.
//!
//! The edge constraints `g_j = (|e_j|² − ℓ_j²)/(2ℓ_j)` are quadratic, so their midpoint
//! gradient is exact across the step, `g(x_{n+1}) − g(x_n) = G(x_*) (x_{n+1} − x_n)`:
//! the constraint forces `G(x_*)ᵀ λ` do no work, and they are implicit — a filament under
//! tension `T` carries transverse waves of speed `√(T/ρ)`, which constraint forces taken
//! at `x_n` (RATTLE) step explicitly, stable only for `√(T/ρ) h/Δs ≲ 1`; at the midpoint
//! there is no such limit. Unprojected, `v_{n+1}` has a component across the constraints
//! that alternates in sign from step to step and is never damped — of order `h²` in
//! smooth motion, as large as the jump when a held vertex is set moving abruptly — which
//! does no work and has no momentum, but keeps a dissipative rod from coming to rest
//! and spoils the next steps' predictions. Without dissipation it is kept: projecting it
//! away would make the conservative scheme asymmetric and lose energy (a hanging chain
//! at dt = 0.016 lost 5·10⁻⁵ monotonically against a bounded 1.2·10⁻⁶). With dissipation
//! (viscosity or friction), where the scheme is not reversible anyway, it is projected
//! away, which takes O(h³) energy per unit time, below the scheme's order.
//!
//! With `η = β = ζ = 0` the scheme is the implicit midpoint rule on the constraint
//! manifold: time-reversible and second order, with constraint forces that do no work and
//! a bounded energy error (not exactly symplectic: the constraint forces at the midpoint
//! are not those of a discrete variational principle). The midpoint quadrature, rather
//! than the trapezoid, is also what makes the scheme stiffly stable: with the trapezoid,
//! elastic forces at the step ends and viscosity at the midpoint, the overdamped high
//! modes grow by `e^{+hA/η}` per step instead of decaying. Dissipative and active forces
//! enter as generalized forces at the midpoint (discrete Lagrange–d'Alembert). Since every
//! internal force, and every constraint force, is force- and torque-free about the
//! configuration it is evaluated at, the scheme conserves linear and angular momentum
//! exactly when `β = 0`.

use super::frames::held_local_dofs;
use super::gauge::free_rigid_motions;
use super::kkt::KktSolver;
use super::layout::band_layout;
use super::predictor::travelling::MovingPredictor;
use super::predictor::{EXTRAPOLATION, HISTORY, best_order, extrapolate};
use super::residual::Workspace;
use super::reuse::lagged::{LaggedFactorization, ObservedRate};
use super::reuse::shift::{CyclicShift, PeriodEntry};
use super::{IntegratorParams, Predictor, Reuse, StepError, StepInfo};
use crate::constraints::{EdgeLengths, ProjectionScratch, Support};
use crate::forces::{Impact, JacobianBlocks, Powers};
use crate::model::Model;
use crate::{Mat2, Vec2};

/// Times the predicted start of a step is cut back to its first impact before the
/// step fails (once is enough unless held vertices move).
const GUARD_TRIES: usize = 4;

/// The first impact of the motion `from → to` among the forces that guard against
/// crossings (see [`crate::forces::Force::time_of_impact`]).
pub(super) fn first_impact(
    model: &Model,
    from: &[Vec2],
    to: &[Vec2],
    times: [f64; 2],
) -> Option<Impact> {
    model
        .forces
        .iter()
        .filter_map(|f| f.time_of_impact(&model.rod.rest, from, to, times))
        .min_by(|a, b| a.time.total_cmp(&b.time))
}

/// The solution of one step, kept for the predictor.
#[derive(Clone, Debug, Default)]
pub(super) struct Snapshot {
    velocity: Vec<Vec2>,
    multipliers: Vec<f64>,
}

/// The two integration schemes; they differ in the mass and the velocity update.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Scheme {
    /// `ρ > 0`: masses, `v_{n+1} = 2 V − v_n`.
    Inertial,
    /// `ρ = 0`: no mass, no velocity state (`v_{n+1} = V`).
    Overdamped,
}

/// The integrator of a [`Model`]: parameters, and the reusable workspace of its steps.
#[derive(Debug)]
pub struct Integrator {
    pub(super) params: IntegratorParams,
    pub(super) scheme: Scheme,
    pub(super) constraints: EdgeLengths,
    /// How each vertex is held.
    pub(super) supports: Vec<Support>,
    /// Projector onto each vertex's free directions (`I`, `0`, or `I − n nᵀ`).
    pub(super) free: Vec<Mat2>,
    /// Which local (vertex-frame) directions each vertex has held.
    pub(super) held: Vec<[bool; 2]>,
    /// Free projector over mass (`0` when overdamped), for the consistent multipliers.
    pub(super) inverse_mass: InverseMasses,
    /// Rigid motions pinned in the overdamped limit without friction (gauge modes).
    pub(super) gauge: Vec<Vec<Vec2>>,
    /// Whether friction damped rigid motion when this integrator was built.
    pub(super) damped: bool,
    /// Whether some force dissipated energy when this integrator was built (the end
    /// velocities are then projected onto the constraints).
    pub(super) dissipative: bool,
    /// The addresses and names of the model's force objects when the integrator was
    /// built (a boxed zero-sized force has no address of its own, hence the names): a
    /// model whose forces were replaced, added or removed since needs a new integrator.
    pub(super) forces: Vec<(usize, &'static str)>,
    pub(super) ws: Workspace,
    pub(super) kkt: KktSolver,
    /// Time step of the predictor history and of the current factorisation.
    pub(super) factorized_dt: f64,
    /// `V` of the last steps (most recent first, at most [`HISTORY`]), for the
    /// predictor; cleared when the time step changes.
    pub(super) history: Vec<Snapshot>,
    /// Whether the current Newton solve started from a factorisation of an earlier step.
    pub(super) started_stale: bool,
    /// When steps refresh a lagged factorisation.
    pub(super) lagging: LaggedFactorization,
    /// Whether the model is a ring that cyclic shifts leave unchanged (see
    /// [`CyclicShift::applies`]), on which travelling waves can be followed.
    pub(super) uniform_ring: bool,
    /// Whether the ring's travelling waves are followed: from the first refresh of a
    /// lagged factorisation for slow convergence on (a ring whose factorisation serves
    /// anyway, as in the conservative limit or near equilibrium, is left as it is). Kept
    /// across checkpoints ([`IntegratorState::follows_waves`]).
    pub(super) follows_waves: bool,
    /// Rings, [`Reuse::Shifted`]: the index shift under which a lagged factorisation is
    /// applied.
    pub(super) shift: Option<CyclicShift>,
    /// Rings, [`Predictor::Travelling`]: the predictor in the frame of a travelling wave.
    pub(super) moving: Option<MovingPredictor>,
    /// The contraction rate of the current factorisation, once observed.
    pub(super) rate: Option<ObservedRate>,
    /// Newton iterations and factorisations spent on the current step, failed tries and
    /// sub-steps included.
    pub(super) spent: (usize, usize),
    /// Whether a force guards against crossings (every motion is then checked).
    pub(super) guarded: bool,
    /// Whether Newton corrections are cut where a force's linearisation is no longer
    /// trusted ([`IntegratorParams::limit_corrections`], and a force that limits them).
    pub(super) limited: bool,
    /// Whether any vertex is held in some direction.
    pub(super) any_held: bool,
    /// A held period's entry (strain control), and the axial force its support exerts
    /// at the last residual evaluation (NaN before the first).
    pub(super) held_period: Option<(usize, f64)>,
    /// The length of the last step taken (NaN before the first), whose multipliers are
    /// the constraint impulses over its half.
    pub(super) last_dt: f64,
    /// The level (ulps) at which the Newton corrections last stalled (see
    /// [`super::newton::NoiseLevel`]).
    pub(super) noise: super::newton::NoiseLevel,
    /// The last impact that cut a motion of the current step short.
    pub(super) impact: Option<Impact>,
}

/// The resumable state of an [`Integrator`] (serialisable; see [`Integrator::state`]):
/// the predictor's history and whether waves are followed. (A reused factorisation is not
/// part of it: checkpoints discard it, see [`Integrator::invalidate`].)
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IntegratorState {
    /// The time step of the history (`None` before the first step).
    pub time_step: Option<f64>,
    /// Midpoint velocities and multipliers of the last steps, most recent first.
    pub history: Vec<(Vec<[f64; 2]>, Vec<f64>)>,
    /// Whether the ring's travelling waves are followed: the lagged factorisation applied
    /// under the cyclic shift the wave has travelled, the predictor in its frame. Without
    /// it every checkpoint (every 50 steps of the reference problem) cost a factorisation
    /// to find the wave again. (Absent in older checkpoints: not followed.)
    #[serde(default)]
    pub follows_waves: bool,
    /// The level (ulps) at which the Newton corrections last stalled (0 in older
    /// checkpoints).
    #[serde(default)]
    pub noise: f64,
}

impl Integrator {
    /// An integrator for `model` (its topology, boundary and density fix the scheme).
    pub fn new(model: &Model, params: IntegratorParams) -> Result<Self, StepError> {
        let rod = &model.rod;
        let n = rod.positions.len();
        let polyline = rod.polyline();
        if model.supports.len() != n {
            return Err(StepError::IllPosed(format!(
                "{} supports for {n} vertices",
                model.supports.len()
            )));
        }
        for (end, (turn, held)) in ["start", "end"]
            .iter()
            .zip(rod.rest.clamp_turns.iter().zip(polyline.held_tangents))
        {
            if !turn.is_zero() && !held {
                return Err(StepError::IllPosed(format!(
                    "the clamp at the {end} turns, but that end holds no tangent"
                )));
            }
        }
        let supports = model.supports.clone();
        let fixed_list: Vec<usize> = (0..n)
            .filter(|&i| matches!(supports[i], Support::Fixed { .. }))
            .collect();
        let constraints = EdgeLengths::new(&rod.rest, &fixed_list);
        let free: Vec<Mat2> = supports.iter().map(Support::free_projector).collect();
        let scheme = if rod.density > 0.0 {
            Scheme::Inertial
        } else {
            Scheme::Overdamped
        };
        if !(rod.density >= 0.0 && rod.density.is_finite()) {
            return Err(StepError::IllPosed(format!(
                "density must be ≥ 0, got {}",
                rod.density
            )));
        }
        let inverse_mass = (0..n).map(|i| {
            if scheme == Scheme::Overdamped {
                Mat2::zeros()
            } else {
                supports[i].inverse_mass(rod.mass(i))
            }
        });
        let inverse_mass = if supports.iter().any(|s| matches!(s, Support::Across { .. })) {
            InverseMasses::General(inverse_mass.collect())
        } else {
            InverseMasses::Isotropic(inverse_mass.map(|w| w[(0, 0)]).collect())
        };
        let damped = model.forces.iter().any(|f| f.damps_rigid_motion());
        if scheme == Scheme::Overdamped && !damped && polyline.filaments() > 1 {
            return Err(StepError::IllPosed(
                "several overdamped filaments (density 0) need substrate friction \
                 (environment.friction > 0): each would have rigid motions nothing resists"
                    .into(),
            ));
        }
        let gauge_count = if scheme == Scheme::Overdamped && !damped {
            free_rigid_motions(polyline, &supports, &rod.positions, rod.centroid()).len
        } else {
            0
        };
        if gauge_count > 0 && model.forces.iter().any(|f| f.exerts_net_load()) {
            return Err(StepError::IllPosed(format!(
                "an overdamped filament (density 0) under an external load needs substrate \
                 friction (environment.friction > 0) or ends held so that no rigid motion is \
                 free (free here: {gauge_count} of 3)"
            )));
        }
        let m = constraints.len();
        let ws = Workspace {
            x0: vec![Vec2::zeros(); n],
            v0: vec![Vec2::zeros(); n],
            big_v: vec![Vec2::zeros(); n],
            lambda: vec![0.0; m],
            mu: vec![0.0; gauge_count],
            x_mid: vec![Vec2::zeros(); n],
            x_end: vec![Vec2::zeros(); n],
            geometry: model.rod.rest.geometry(),
            force: vec![Vec2::zeros(); n],
            residual: vec![0.0; 2 * n + m + gauge_count],
            frames: vec![Mat2::identity(); n],
            blocks: JacobianBlocks::new(polyline),
            projection: ProjectionScratch::default(),
            trial: vec![Vec2::zeros(); n],
            powers: Powers::default(),
        };
        let kkt = match band_layout(polyline, &constraints, gauge_count) {
            Some(layout) => KktSolver::with_layout(layout),
            None => KktSolver::default(),
        };
        let uniform_ring = CyclicShift::applies(model, gauge_count);
        let shifted = uniform_ring && params.reuse == Reuse::Shifted;
        let travelling =
            uniform_ring && !polyline.is_periodic() && params.predictor == Predictor::Travelling;
        // A periodic filament's period entry, if its support holds it (strain control).
        let held_period = polyline
            .period_index()
            .filter(|&w| matches!(model.supports[w], Support::Fixed { .. }));
        let period = match (polyline.period_index(), held_period) {
            (None, _) => PeriodEntry::None,
            (Some(_), Some(_)) => PeriodEntry::Held,
            (Some(_), None) => PeriodEntry::Free,
        };
        Ok(Self {
            params,
            scheme,
            constraints,
            held: supports.iter().map(held_local_dofs).collect(),
            supports,
            free,
            inverse_mass,
            gauge: vec![vec![Vec2::zeros(); n]; gauge_count],
            damped,
            dissipative: model.forces.iter().any(|f| f.dissipates()),
            forces: force_addresses(model).collect(),
            ws,
            kkt,
            factorized_dt: f64::NAN,
            history: Vec::with_capacity(HISTORY),
            started_stale: false,
            lagging: LaggedFactorization::default(),
            uniform_ring,
            follows_waves: false,
            shift: shifted.then(|| CyclicShift::new(polyline.vertices, period)),
            moving: travelling.then(|| MovingPredictor::new(n, m)),
            rate: None,
            spent: (0, 0),
            guarded: model.forces.iter().any(|f| f.guards_crossings()),
            limited: params.limit_corrections
                && model.forces.iter().any(|f| f.limits_corrections()),
            any_held: model.supports.iter().any(|s| *s != Support::Free),
            held_period: held_period.map(|w| (w, f64::NAN)),
            noise: 0.0,
            impact: None,
            last_dt: f64::NAN,
        })
    }

    /// The integrator's parameters.
    pub fn params(&self) -> IntegratorParams {
        self.params
    }

    /// The tension of every edge of `polyline` over the last step (force, > 0 pulling):
    /// its length constraint's multiplier `λ_j`, an impulse over half the step on its
    /// end vertices, as the force `T_j = −2 λ_j / h` along the edge. NaN before a step,
    /// and on an edge whose two vertices are held (it has no constraint).
    pub fn edge_tensions(&self, polyline: crate::ddg::Polyline) -> Vec<f64> {
        let mut tensions = vec![f64::NAN; polyline.edge_count()];
        for (j, lambda) in self.ws.lambda.iter().enumerate() {
            let (a, _) = self.constraints.vertices(j);
            let edge = polyline
                .edge_after(a)
                .expect("a constraint's edge starts at a");
            tensions[edge] = -2.0 * lambda / self.last_dt;
        }
        tensions
    }

    /// The axial force `Λ` (force; > 0 pulling, < 0 compressing) that holds a periodic
    /// filament's period where it is held (strain control, `filament.period`): the
    /// support's force on the period vector over the last step, the tension a free
    /// period would need to stay. `None` unless the period is held; NaN before a step.
    pub fn held_period_tension(&self) -> Option<f64> {
        self.held_period.map(|(_, tension)| tension)
    }

    /// Forgets the reused factorisation (call after changing a model parameter; the
    /// Newton iteration would also notice by itself, at the cost of iterations).
    pub fn invalidate(&mut self) {
        self.kkt.invalidate();
        self.lagging = LaggedFactorization::default();
        self.rate = None;
        if let Some(shift) = &mut self.shift {
            shift.forget();
        }
        if let Some(moving) = &mut self.moving {
            moving.forget();
        }
    }

    /// Whether this integrator was built for `model` as it is now: the same force
    /// objects, supports, scheme and size, and [`fits`](Self::fits) its parameters.
    fn built_for(&self, model: &Model) -> bool {
        let scheme = if model.rod.density > 0.0 {
            Scheme::Inertial
        } else {
            Scheme::Overdamped
        };
        self.forces.len() == model.forces.len()
            && self
                .forces
                .iter()
                .zip(force_addresses(model))
                .all(|(a, b)| *a == b)
            && self.supports == model.supports
            && self.scheme == scheme
            && self.fits(model)
    }

    /// Whether this integrator still fits `model` after a parameter change (switching
    /// friction on or off changes the rigid-motion gauge of the overdamped stepper).
    pub fn fits(&self, model: &Model) -> bool {
        self.damped == model.forces.iter().any(|f| f.damps_rigid_motion())
            && self.dissipative == model.forces.iter().any(|f| f.dissipates())
    }

    /// The predictor's history, from which [`restore`](Self::restore) continues. Together
    /// with a fresh factorisation (see [`invalidate`](Self::invalidate)) it makes the next
    /// steps bit-for-bit what they would have been.
    pub fn state(&self) -> IntegratorState {
        let vec = |v: &[Vec2]| v.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
        IntegratorState {
            time_step: self.factorized_dt.is_finite().then_some(self.factorized_dt),
            history: self
                .history
                .iter()
                .map(|s| (vec(&s.velocity), s.multipliers.clone()))
                .collect(),
            follows_waves: self.follows_waves,
            noise: self.noise,
        }
    }

    /// An integrator for `model` continuing from `state` with a fresh factorisation: it
    /// steps exactly as the saved integrator would have after [`invalidate`](Self::invalidate).
    pub fn restore(
        model: &Model,
        params: IntegratorParams,
        state: &IntegratorState,
    ) -> Result<Self, StepError> {
        let mut it = Self::new(model, params)?;
        let n = model.rod.positions.len();
        for (velocity, multipliers) in &state.history {
            if velocity.len() != n || multipliers.len() != it.ws.lambda.len() {
                return Err(StepError::IllPosed(
                    "the saved integrator state does not fit this model".into(),
                ));
            }
            let velocity = velocity.iter().map(|p| Vec2::new(p[0], p[1])).collect();
            it.history.push(Snapshot {
                velocity,
                multipliers: multipliers.clone(),
            });
        }
        it.factorized_dt = state.time_step.unwrap_or(f64::NAN);
        it.follows_waves = state.follows_waves && it.uniform_ring;
        it.noise = state.noise;
        Ok(it)
    }

    /// Advances `model` by one step of size `dt`. On error the rod is left unchanged.
    pub fn step(&mut self, model: &mut Model, dt: f64) -> Result<StepInfo, StepError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(StepError::IllPosed(format!(
                "time step must be > 0, got {dt}"
            )));
        }
        if !self.built_for(model) {
            return Err(StepError::IllPosed(
                "the model changed after its integrator was built (its forces, supports, \
                 density or size, or a parameter that switches friction or dissipation on \
                 or off): build a new Integrator for it"
                    .into(),
            ));
        }
        self.spent = (0, 0);
        let mut info = self.split_step(model, dt, 0)?;
        (info.iterations, info.factorizations) = self.spent;
        Ok(info)
    }

    /// One step of `dt`, halved recursively (at most `max_splits` times) while the
    /// Newton iteration fails to converge. A failure leaves the rod and the predictor
    /// as they were before the step.
    fn split_step(
        &mut self,
        model: &mut Model,
        dt: f64,
        depth: u32,
    ) -> Result<StepInfo, StepError> {
        match self.single_step(model, dt) {
            Err(e) if e.is_retryable() && depth < self.params.max_splits => {
                let rod = &model.rod;
                let saved = (rod.positions.clone(), rod.velocities.clone(), rod.time);
                let (history, factorized_dt) = (self.history.clone(), self.factorized_dt);
                // The halves start afresh (no predictor history at dt/2), from the last
                // converged multipliers rather than the failed iterate's.
                if let Some(last) = history.first() {
                    self.ws.lambda.copy_from_slice(&last.multipliers);
                }
                let halves = self
                    .split_step(model, 0.5 * dt, depth + 1)
                    .and_then(|first| {
                        let second = self.split_step(model, 0.5 * dt, depth + 1)?;
                        Ok(first.then(second))
                    });
                if halves.is_err() {
                    let rod = &mut model.rod;
                    (rod.positions, rod.velocities, rod.time) = saved;
                    (self.history, self.factorized_dt) = (history, factorized_dt);
                    self.invalidate();
                } else {
                    // Two halves need not add up to `dt` in floating point.
                    model.rod.time = saved.2 + dt;
                }
                halves
            }
            result => result,
        }
    }

    /// One unsplit step of `dt`.
    fn single_step(&mut self, model: &mut Model, dt: f64) -> Result<StepInfo, StepError> {
        if dt != self.factorized_dt {
            self.invalidate();
            self.history.clear();
            self.factorized_dt = dt;
        }
        self.begin_step(model)?;
        let info = match self.newton(model, dt) {
            Ok(info) => info,
            Err(e) if e.is_retryable() && self.started_stale => {
                // A lagged factorisation can fail where a fresh one converges: retry once.
                self.kkt.invalidate();
                self.begin_step(model)?;
                self.newton(model, dt)?
            }
            Err(e) => return Err(e),
        };
        let mut info = info;
        info.work.projected = self.finish_step(model, dt);
        self.last_dt = dt;
        Ok(info)
    }
}

impl Integrator {
    /// Step 1: copies the start state, predicts `V` (cut short if it would carry a
    /// vertex across a segment, see [`guard_prediction`](Self::guard_prediction)),
    /// updates the gauge modes.
    pub(super) fn begin_step(&mut self, model: &Model) -> Result<(), StepError> {
        let rod = &model.rod;
        let ws = &mut self.ws;
        ws.x0.copy_from_slice(&rod.positions);
        ws.v0.copy_from_slice(&rod.velocities);
        // Polynomial extrapolation of V and λ through the last steps' values. (Not
        // through v_n: for stiff, overdamped modes the midpoint rule makes the end-point
        // velocity ring, v_{n+1} + v_n ≈ 2V, while V itself stays smooth.)
        let history = &self.history;
        let len = history.len();
        let velocities: [&[Vec2]; HISTORY] =
            std::array::from_fn(|j| history.get(j).map_or(&[][..], |s| s.velocity.as_slice()));
        let multipliers: [&[f64]; HISTORY] =
            std::array::from_fn(|j| history.get(j).map_or(&[][..], |s| s.multipliers.as_slice()));
        let (order, error) = best_order(&velocities[..len]);
        // A travelling wave (once followed) is predicted in the frame that moves with it,
        // if that predicts better.
        let moving = self.follows_waves
            && self.moving.as_mut().is_some_and(|p| {
                p.predict(
                    &ws.x0,
                    self.factorized_dt,
                    &velocities[..len],
                    &multipliers[..len],
                    error,
                    &mut ws.big_v,
                    &mut ws.lambda,
                )
            });
        if len == 0 {
            ws.big_v.copy_from_slice(&ws.v0);
        } else if !moving {
            let weights = EXTRAPOLATION[order];
            extrapolate(&velocities[..order], weights, &mut ws.big_v);
            extrapolate(&multipliers[..order], weights, &mut ws.lambda);
        }
        let (t0, t1) = (model.rod.time, model.rod.time + self.factorized_dt);
        for ((v, support), free) in ws.big_v.iter_mut().zip(&self.supports).zip(&self.free) {
            if *support != Support::Free {
                *v = free * *v + support.mean_velocity(t0, t1);
            }
        }
        ws.mu.fill(0.0);
        self.update_gauge(model);
        self.guard_prediction(model)
    }

    /// Scales the predicted `V` (its free part) back to the time of the first impact
    /// its motion `x_n → x_n + h V` would have (see [`crate::forces::Force::time_of_impact`]),
    /// so that the iteration starts from a step that crosses nothing; every correction is
    /// then cut short likewise (see [`super::newton`]). Held vertices keep their
    /// prescribed motion: if it alone would carry a vertex across, the step fails.
    fn guard_prediction(&mut self, model: &Model) -> Result<(), StepError> {
        if !self.guarded {
            return Ok(());
        }
        let h = self.factorized_dt;
        for _ in 0..GUARD_TRIES {
            let ws = &mut self.ws;
            for ((end, x), v) in ws.x_end.iter_mut().zip(&ws.x0).zip(&ws.big_v) {
                *end = x + v * h;
            }
            let times = [model.rod.time, model.rod.time + h];
            let Some(impact) = first_impact(model, &ws.x0, &ws.x_end, times) else {
                return Ok(());
            };
            let held_only = impact.time == 0.0;
            for (v, free) in ws.big_v.iter_mut().zip(&self.free) {
                let prescribed = *v - free * *v;
                *v = prescribed + (*v - prescribed) * if held_only { 0.0 } else { impact.time };
            }
            self.impact = Some(impact);
        }
        let impact = self.impact.expect("an impact");
        Err(StepError::ContactUnresolved {
            time_step: h,
            vertex: impact.vertex,
            target: impact.target,
            iterations: 0,
        })
    }

    /// Steps 3 and 4: moves the rod and sets its new velocities.
    /// Returns the kinetic energy the projection of the velocities removed.
    pub(super) fn finish_step(&mut self, model: &mut Model, h: f64) -> f64 {
        let ws = &mut self.ws;
        let rod = &mut model.rod;
        let mut projected = 0.0;
        match self.scheme {
            Scheme::Inertial => {
                // v_{n+1} = V + M⁻¹ ((h/2) F + G(x_*)ᵀ λ) = 2 V − v_n by R_v = 0, in the
                // free directions; the prescribed velocity in the held ones.
                let t1 = rod.time + h;
                for (i, v) in rod.velocities.iter_mut().enumerate() {
                    let update = ws.big_v[i] * 2.0 - ws.v0[i];
                    *v = match &self.supports[i] {
                        Support::Free => update,
                        held => self.free[i] * update + held.velocity_at(t1),
                    };
                }
                if self.dissipative {
                    // The midpoint rule carries an undamped component of the velocities
                    // across the constraints, alternating in sign (see the module docs);
                    // with dissipation the scheme is not reversible anyway, and it is
                    // projected away.
                    projected = rod.kinetic_energy();
                    match &self.inverse_mass {
                        InverseMasses::Isotropic(w) => self.constraints.project_velocities(
                            &ws.x_end,
                            &w[..],
                            &mut rod.velocities,
                            &mut ws.projection,
                        ),
                        InverseMasses::General(w) => self.constraints.project_velocities(
                            &ws.x_end,
                            &w[..],
                            &mut rod.velocities,
                            &mut ws.projection,
                        ),
                    }
                    projected -= rod.kinetic_energy();
                }
            }
            Scheme::Overdamped => rod.velocities.copy_from_slice(&ws.big_v),
        }
        rod.positions.copy_from_slice(&ws.x_end);
        rod.time += h;
        let mut latest = if self.history.len() == HISTORY {
            self.history.pop().expect("full history")
        } else {
            Snapshot::default()
        };
        latest.velocity.clear();
        latest.velocity.extend_from_slice(&ws.big_v);
        latest.multipliers.clear();
        latest.multipliers.extend_from_slice(&ws.lambda);
        self.history.insert(0, latest);
        projected
    }
}

/// Per-vertex inverse masses `W_i` (see [`crate::constraints::InverseMass`]).
#[derive(Clone, Debug)]
pub(super) enum InverseMasses {
    /// Multiples of the identity (every vertex free or fixed), the common case.
    Isotropic(Vec<f64>),
    /// Some vertex is held across a direction.
    General(Vec<Mat2>),
}

/// The addresses and names of `model`'s force objects (what [`Integrator::built_for`]
/// compares).
fn force_addresses(model: &Model) -> impl Iterator<Item = (usize, &'static str)> + '_ {
    model.forces.iter().map(|f| {
        let address = (&**f as *const dyn crate::forces::Force).cast::<()>() as usize;
        (address, f.name())
    })
}
