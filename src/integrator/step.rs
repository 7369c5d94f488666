//! One time step: the implicit midpoint rule with edge-length constraints (inertial rods,
//! `ρ > 0`) and the overdamped midpoint stepper (`ρ = 0`), sharing one Newton solve.
//!
//! With `h` the time step, `V` the velocity over the step (so `x_{n+1} = x_n + h V`),
//! `x_* = x_n + (h/2) V` the midpoint and `F(x, v)` the sum of all forces, a step is:
//!
//! 1. **Predict** `V` and the multipliers by polynomial extrapolation through the last
//!    steps' values, of the order (1–5) that best predicted the previous step — on a ring
//!    carrying a travelling wave, in the frame that moves and turns with the wave, if that
//!    predicted better (see [`super::travelling`]).
//! 2. **Solve** for `V`, the edge multipliers `λ` (and, overdamped without friction, the
//!    rigid-motion multipliers `μ`) by Newton's method:
//!    * `R_v = M (V − v_n) − (h/2) F(x_*, V) − G(x_*)ᵀ λ − Pᵀ μ = 0`,
//!    * `R_g = g(x_n + h V) / h = 0` (every edge length to the tolerance),
//!    * `R_p = P V = 0`.
//!
//!    The Newton matrix `[[M − (h²/4) ∂F/∂x − (h/2) ∂F/∂v − (h/2) Σ λ_j ∇²g_j, −G(x_*)ᵀ],
//!    [G(x_{n+1}), 0]]` is sparse and banded; its LU factorisation is reused across
//!    iterations and steps (in co-rotating vertex frames and, on rings, under the cyclic
//!    shift by which a travelling wave has moved since) and refreshed only when
//!    convergence slows; the iteration converges to the exact residual, to round-off.
//!
//!    2a. (Inertial.) After the first evaluation the predicted multipliers are replaced
//!    by those consistent with the predicted `V` (one tridiagonal solve).
//!    2b. (Inertial, no held vertices.) The residual's net force and torque are removed
//!    by a rigid motion of `V`, so momentum and angular momentum are exact.
//! 3. **Move**: `x_{n+1} = x_n + h V`.
//! 4. **Velocity** (inertial): `v_{n+1} = 2 V − v_n`, which by `R_v = 0` is
//!    `V + M⁻¹ ((h/2) F(x_*, V) + G(x_*)ᵀ λ)`. Overdamped: `v_{n+1} = V`.
//!
//! The edge constraints `g_j = (|e_j|² − ℓ_j²)/(2ℓ_j)` are quadratic, so their midpoint
//! gradient is exact across the step, `g(x_{n+1}) − g(x_n) = G(x_*) (x_{n+1} − x_n)`:
//! the constraint forces `G(x_*)ᵀ λ` do no work, and they are implicit — a filament under
//! tension `T` carries transverse waves of speed `√(T/ρ)`, which constraint forces taken
//! at `x_n` (RATTLE) step explicitly, stable only for `√(T/ρ) h/Δs ≲ 1`; at the midpoint
//! there is no such limit. `v_{n+1}` is not projected onto `G(x_{n+1}) v = 0`: its normal
//! component is of order `h²` and alternates in sign from step to step (bounded, never
//! growing), and projecting it away would make the scheme dissipative and asymmetric.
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

use super::kkt::{BandLayout, KktSolver};
use super::predictor::{EXTRAPOLATION, HISTORY, best_order, extrapolate};
use super::travelling::{MovingPredictor, shifted_mismatch};
use super::{IntegratorParams, Model, StepError, StepInfo};
use crate::constraints::{EdgeLengths, ProjectionScratch, Support};
use crate::ddg::{CurveGeometry, Polyline, perp};
use crate::forces::{JACOBIAN_BAND, JacobianBlocks, JacobianScale, RodState};
use crate::{Mat2, Vec2};
use num_complex::Complex64;

/// Newton corrections that move positions by less than this many ulps of the largest
/// coordinate are at round-off: the iteration has converged as far as it can.
const ROUNDOFF_ULPS: f64 = 8.0;

/// Corrections that stop shrinking (by at least half) below `(N / NOISE_VERTICES)^{3/2}`
/// ulps (N vertices, at least one) are noise: the stiff bending operator (∝ Δs⁻⁴)
/// amplifies round-off in the residual, so fine rods polish to a floor above an ulp that
/// grows with N. Measured with a fresh factorisation at every correction on a ring
/// released from rest with a large wave (ζ = 2, dt = 0.01): 1.5 ulps at N = 1024, 7.5 at
/// 4096, 60 at 16384; 1.5 ulps at N = 512 in the conservative limit (dt = 0.002). A floor
/// above the noise stops the chord iteration of a lagged factorisation with an error of
/// one sign in every step: at 16 ulps on that 512-vertex conservative ring, the energy
/// error's mean moved by 0.3 of its band in 4·10⁴ steps (at 1 ulp: 0.01, as with a fresh
/// factorisation at every correction).
const NOISE_VERTICES: f64 = 512.0;

/// A step's third Newton correction, predicted from the ratio of the first two, must be
/// below the noise floor by this factor for the iteration to stop without computing it:
/// that first ratio can be smaller than the iteration's rate (the predictor's error lies
/// mostly in quickly contracting directions), and an underestimate leaves an error of one
/// sign in every step, which shows as energy drift in the conservative limit.
const PREDICTION_MARGIN: f64 = 4.0;

/// Steps for which the contraction rates observed on a lagged factorisation are trusted
/// to stop after a step's first correction (see [`ObservedRate`]).
const RATE_LIFETIME: usize = 16;

/// Rates are observed, and used, only on corrections within this factor of the noise
/// floor: the ratio of a larger correction to the next understates the rate (the
/// predictor's error lies partly in quickly contracting directions).
const RATE_RANGE: f64 = 64.0;

/// The same for corrections from a matrix factorised in this step, with which Newton
/// converges quadratically down to the floor: a generous bound, so that still finer rods
/// converge (with a fresh factorisation) rather than fail.
const FRESH_NOISE_ULPS: f64 = 1e4;

/// Corrections shrinking at the rate of the last two need `ln(floor/last) / ln(rate)`
/// more to reach the noise floor; a factorisation of an earlier step is refreshed when
/// that is more than this many. A factorisation costs about ten corrections at 128
/// vertices (measured on a tension-dominated chain: 1.5 M instructions against 0.16 M),
/// and a refreshed one also serves the steps after, hence fewer.
const LAGGED_REFRESH_AFTER: f64 = 6.0;

/// The same for a factorisation made in this step, which serves only its own remaining
/// corrections (and, if kept, the next steps').
const FRESH_REFRESH_AFTER: f64 = 12.0;

/// Whether corrections `before_last`, `last` shrink so slowly that refactorising is
/// cheaper than continuing to the noise `floor` (see [`LAGGED_REFRESH_AFTER`]), or would
/// not get there within the `budget` of iterations left.
fn slower_than(last: f64, before_last: f64, floor: f64, fresh: bool, budget: usize) -> bool {
    if !before_last.is_finite() || last <= floor {
        return false;
    }
    let rate = last / before_last;
    let remaining = if rate >= 1.0 {
        f64::INFINITY
    } else {
        (floor / last).ln() / rate.ln()
    };
    let worth = if fresh {
        FRESH_REFRESH_AFTER
    } else {
        LAGGED_REFRESH_AFTER
    };
    remaining > worth.min(budget as f64)
}

/// After this many consecutive steps in which the lagged factorisation converged too
/// slowly and was refreshed anyway, steps refresh it after their first correction (see
/// [`LaggedFactorization`]).
const SLOW_STREAK: usize = 2;

/// Steps refreshing early between two tries of the lagged factorisation alone, at first
/// and at most (doubling while the tries keep failing).
const PROBE_INTERVAL: (usize, usize) = (4, 32);

/// How many times a step that fails to converge is halved before the failure is reported
/// (down to `dt / 32`).
const MAX_SPLITS: u32 = 5;

/// When a step refreshes the factorisation it started from (one of an earlier step).
///
/// A lagged factorisation is the cheap start while it still contracts well. In a strongly
/// nonlinear regime — a saturated travelling wave, where the moment term changes at every
/// vertex as the wave passes — it is refreshed in every step anyway, after lagged
/// corrections that contract too slowly (the second and third of the reference
/// problem's five per step). Once [`SLOW_STREAK`] consecutive steps refreshed for slow
/// convergence, steps refresh right after their first correction (which still contracts
/// well); every [`PROBE_INTERVAL`] steps one tries the lagged factorisation alone again,
/// which ends the regime as soon as it converges without a refresh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct LaggedFactorization {
    /// Consecutive steps on the lagged factorisation alone that refreshed it for slow
    /// convergence.
    slow_streak: usize,
    /// Steps still to refresh early before the next try of the lagged factorisation.
    until_probe: usize,
    /// The current interval between tries.
    probe_interval: usize,
}

impl Default for LaggedFactorization {
    fn default() -> Self {
        Self {
            slow_streak: 0,
            until_probe: 0,
            probe_interval: PROBE_INTERVAL.0,
        }
    }
}

impl LaggedFactorization {
    /// Whether the step about to start refreshes early (counting it as one of the
    /// interval).
    fn begin_step(&mut self) -> bool {
        if self.until_probe > 0 {
            self.until_probe -= 1;
            return true;
        }
        false
    }

    /// Records how a step on the lagged factorisation alone ended: refreshed for slow
    /// convergence or not.
    fn record(&mut self, refreshed: bool) {
        if !refreshed {
            *self = Self::default();
            return;
        }
        self.slow_streak += 1;
        if self.slow_streak > SLOW_STREAK {
            // A failed try: wait longer before the next.
            self.probe_interval = (2 * self.probe_interval).min(PROBE_INTERVAL.1);
        }
        if self.slow_streak >= SLOW_STREAK {
            self.until_probe = self.probe_interval;
        }
    }
}

/// The contraction rate of the chord iteration on the current factorisation: the largest
/// ratio of two consecutive corrections near the noise floor (within [`RATE_RANGE`])
/// observed in the steps since `age` steps ago.
///
/// Near equilibrium, in slow motion and in a travelling wave predicted in its own frame,
/// the predictor is so good that a step's first correction is a few ulps — often just
/// above the round-off bound, so that a second, noise-level correction was computed only
/// to show convergence. With the rate known, the second correction is predicted as
/// `rate × first` and is not computed once that is below the noise floor. (Unlike a
/// step's first ratio, which [`PREDICTION_MARGIN`] guards, rates observed this close to
/// the floor overstate the contraction, if anything: noise shrinks by less.) The rate is
/// forgotten with the factorisation and after [`RATE_LIFETIME`] steps, so that it is
/// measured again while the motion changes. (Under a cyclic shift the rate varies from
/// step to step with the fraction of a vertex the shift is off by, hence the largest.)
#[derive(Clone, Copy, Debug, PartialEq)]
struct ObservedRate {
    rate: f64,
    age: usize,
}

/// How far (in vertices) a ring's curvature pattern has travelled along it since the
/// matrix was factorised.
///
/// On a uniform ring every force is equivariant under a cyclic shift of the vertices as
/// well as under rotations, so a travelling wave's Newton matrix, in the vertex frames, is
/// nearly the factorised one shifted by the distance the wave has travelled: a lagged
/// factorisation is applied to the residual shifted back by that many vertices (and the
/// correction shifted forward). Without it a saturated wave needs a fresh factorisation
/// every step; with it the factorisation is as good a few hundred steps later, up to
/// the fraction of a vertex an integer shift leaves.
///
/// The shift is the one that best matches the current turning angles to those at the
/// factorisation (least squares), searched near the current shift, near where last
/// step's drift predicts it, and near where the phase of the pattern's dominant Fourier
/// mode puts it (which finds fast waves on fine rings, that move tens of vertices a
/// step).
#[derive(Clone, Debug)]
struct CyclicShift {
    /// Turning angles of the factorised configuration.
    turning: Vec<f64>,
    /// Whether the shift is followed (and the predictor tries the wave's frame): from the
    /// first refresh of a lagged factorisation for slow convergence on (a ring whose
    /// factorisation serves anyway, as in the conservative limit or near equilibrium, is
    /// left as it is). Kept across checkpoints ([`IntegratorState::follows_waves`]).
    active: bool,
    /// The current shift `k`: vertex `i` now looks like vertex `i − k` did.
    offset: usize,
    /// How far the shift moved in the last step (a travelling wave moves steadily).
    drift: usize,
    /// `e^{−2πi i/N}`.
    unit: Vec<Complex64>,
    /// The factorised pattern's dominant Fourier mode and its coefficient.
    mode: usize,
    coefficient: Complex64,
    /// `Σ_i (φ_i − φ̄)²` of the factorised pattern.
    spread: f64,
}

/// Shifts tried on either side of each candidate.
const SHIFT_SEARCH: usize = 4;

/// Fourier modes considered for the dominant one.
const SHIFT_MODES: usize = 8;

impl CyclicShift {
    /// Whether `model` is a ring that shifts leave unchanged: closed, every vertex free,
    /// all rest edge lengths equal, no gauge rows.
    fn applies(model: &Model, gauge: usize) -> bool {
        let rod = &model.rod;
        let lengths = &rod.rest.edge_lengths;
        let Some(&first) = lengths.first() else {
            return false;
        };
        gauge == 0
            && rod.polyline().is_closed()
            && model.supports.iter().all(|s| *s == Support::Free)
            && lengths.iter().all(|l| (l - first).abs() <= 1e-9 * first)
    }

    fn new(n: usize) -> Self {
        let unit = (0..n)
            .map(|i| Complex64::from_polar(1.0, -std::f64::consts::TAU * i as f64 / n as f64))
            .collect();
        Self {
            turning: vec![0.0; n],
            active: false,
            offset: 0,
            drift: 0,
            unit,
            mode: 1,
            coefficient: Complex64::ZERO,
            spread: 0.0,
        }
    }

    /// The Fourier coefficient `Σ_i φ_i e^{−2πi m i/N}` of `turning`.
    fn fourier(&self, turning: &[f64], mode: usize) -> Complex64 {
        let n = turning.len();
        turning
            .iter()
            .enumerate()
            .map(|(i, phi)| self.unit[i * mode % n] * phi)
            .sum()
    }

    /// Forgets the shift and its drift (with the factorisation). Whether waves are followed
    /// is kept: it belongs to the motion, and to the resumable state.
    fn forget(&mut self) {
        self.offset = 0;
        self.drift = 0;
    }

    /// A factorisation at the configuration with turning angles `turning`.
    fn factorized(&mut self, turning: &[f64]) {
        self.turning.copy_from_slice(turning);
        self.offset = 0;
        let n = turning.len();
        let mean = turning.iter().sum::<f64>() / n as f64;
        self.spread = turning.iter().map(|phi| (phi - mean) * (phi - mean)).sum();
        (self.mode, self.coefficient) = (1..=SHIFT_MODES.min(n / 4))
            .map(|m| (m, self.fourier(turning, m)))
            .max_by(|a, b| a.1.norm_sqr().total_cmp(&b.1.norm_sqr()))
            .unwrap_or((1, Complex64::ZERO));
    }

    /// Least-squares mismatch of `turning` against the factorised pattern shifted by `k`.
    fn mismatch(&self, turning: &[f64], k: usize) -> f64 {
        shifted_mismatch(turning, &self.turning, k)
    }

    /// Updates `best` (shift, mismatch) with the shifts within [`SHIFT_SEARCH`] of `centre`.
    fn search(&self, turning: &[f64], centre: usize, best: &mut (usize, f64)) {
        let n = turning.len();
        for k in (0..=2 * SHIFT_SEARCH).map(|d| (centre + n + d - SHIFT_SEARCH) % n) {
            let m = self.mismatch(turning, k);
            if m < best.1 {
                *best = (k, m);
            }
        }
    }

    /// Moves the shift to the best match of `turning` near the current shift and the one
    /// the last step's drift predicts or, failing those, near the dominant mode's phase —
    /// if it matches clearly better than the current one.
    fn follow(&mut self, turning: &[f64]) {
        let n = turning.len();
        let current = self.mismatch(turning, self.offset);
        let mut best = (self.offset, current);
        let predicted = (self.offset + self.drift) % n;
        self.search(turning, self.offset, &mut best);
        if predicted != self.offset {
            self.search(turning, predicted, &mut best);
        }
        let distance = |a: usize, b: usize| ((a + n - b) % n).min((b + n - a) % n);
        let at_edge =
            distance(best.0, self.offset).min(distance(best.0, predicted)) == SHIFT_SEARCH;
        let lost = best.1 >= 0.5 * current && current > 0.25 * self.spread;
        if at_edge || lost {
            // Further than the windows reach (a fast wave on a fine ring), or lost: the
            // phase of the dominant mode. φ(i) = φ_f(i − k) multiplies its coefficient by
            // e^{−2πi m k/N}, which fixes k up to multiples of N/m.
            let theta = (self.coefficient * self.fourier(turning, self.mode).conj()).arg();
            let m = self.mode as f64;
            for j in 0..self.mode {
                let k = (theta / std::f64::consts::TAU + j as f64) * n as f64 / m;
                let centre = (k.round() as isize).rem_euclid(n as isize) as usize;
                self.search(turning, centre, &mut best);
            }
        }
        if best.1 < 0.5 * current {
            self.drift = (best.0 + n - self.offset) % n;
            self.offset = best.0;
        } else {
            self.drift = 0;
        }
    }

    /// Solves with the factorised matrix shifted by the current offset: `r` (vertex-major
    /// velocities, then one multiplier per edge) is shifted back (`r_i` to `i − k`),
    /// solved, and shifted forward.
    fn solve(&self, kkt: &mut KktSolver, r: &mut [f64]) {
        let k = self.offset;
        let (velocities, multipliers) = r.split_at_mut(2 * self.turning.len());
        velocities.rotate_left(2 * k);
        multipliers.rotate_left(k);
        kkt.solve_in_place(r);
        let (velocities, multipliers) = r.split_at_mut(2 * self.turning.len());
        velocities.rotate_right(2 * k);
        multipliers.rotate_right(k);
    }
}

/// The solution of one step, kept for the predictor.
#[derive(Clone, Debug, Default)]
struct Snapshot {
    velocity: Vec<Vec2>,
    multipliers: Vec<f64>,
}

/// The two integration schemes; they differ only where the multipliers act and in the
/// velocity update.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scheme {
    /// `ρ > 0`: RATTLE, multipliers at `x_n`, exact velocity projection at `x_{n+1}`.
    Inertial,
    /// `ρ = 0`: multipliers at the midpoint, no velocity state.
    Overdamped,
}

/// The integrator of a [`Model`]: parameters, and the reusable workspace of its steps.
#[derive(Debug)]
pub struct Integrator {
    params: IntegratorParams,
    scheme: Scheme,
    constraints: EdgeLengths,
    /// How each vertex is held.
    supports: Vec<Support>,
    /// Projector onto each vertex's free directions (`I`, `0`, or `I − n nᵀ`).
    free: Vec<Mat2>,
    /// Which local (vertex-frame) directions each vertex has held.
    held: Vec<[bool; 2]>,
    /// Free projector over mass (`0` when overdamped).
    inverse_mass: InverseMasses,
    /// Rigid motions pinned in the overdamped limit without friction (gauge modes).
    gauge: Vec<Vec<Vec2>>,
    /// Whether friction damped rigid motion when this integrator was built.
    damped: bool,
    ws: Workspace,
    kkt: KktSolver,
    /// Time step of the predictor history and of the current factorisation.
    factorized_dt: f64,
    /// `V` of the last steps (most recent first, at most [`HISTORY`]), for the
    /// predictor; cleared when the time step changes.
    history: Vec<Snapshot>,
    /// Whether the current Newton solve started from a factorisation of an earlier step.
    started_stale: bool,
    /// When steps refresh a lagged factorisation.
    lagging: LaggedFactorization,
    /// Rings: the index shift under which a lagged factorisation is applied.
    shift: Option<CyclicShift>,
    /// Rings: the predictor in the frame of a travelling wave.
    moving: Option<MovingPredictor>,
    /// The contraction rate of the current factorisation, once observed.
    rate: Option<ObservedRate>,
    /// Newton iterations and factorisations spent on the current step, failed tries and
    /// sub-steps included.
    spent: (usize, usize),
}

/// The resumable state of an [`Integrator`] (serialisable; see [`Integrator::state`]):
/// the predictor's history and whether waves are followed. (A reused factorisation is not
/// part of it: checkpoints discard it, see [`Integrator::invalidate`].)
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IntegratorState {
    /// The time step of the history (NaN before the first step).
    pub time_step: f64,
    /// Midpoint velocities and multipliers of the last steps, most recent first.
    pub history: Vec<(Vec<[f64; 2]>, Vec<f64>)>,
    /// Whether the ring's travelling waves are followed: the lagged factorisation applied
    /// under the cyclic shift the wave has travelled, the predictor in its frame. Without
    /// it every checkpoint (every 50 steps of the reference problem) cost a factorisation
    /// to find the wave again. (Absent in older checkpoints: not followed.)
    #[serde(default)]
    pub follows_waves: bool,
}

/// The ordering of the Newton unknowns `(V, λ)` that makes the matrix banded: vertex by
/// vertex, `V_i` followed by the multipliers of the edges whose other vertex comes later
/// (on an open rod, the edge leaving vertex `i`). A vertex's tangential velocity has a
/// weak diagonal and, in stiff steps, takes its edge constraint's row as pivot: two
/// places down, that exchange widens `U` by two super-diagonals, where a multiplier
/// after the later of its vertices would be eight down. Forces couple
/// vertices at most [`JACOBIAN_BAND`] apart along the rod, so an open rod's matrix has
/// about `3 (JACOBIAN_BAND + 1)` sub- and super-diagonals. A ring is visited zig-zag,
/// `0, n−1, 1, n−2, …`, which keeps its periodic wrap inside a band twice as wide
/// (rather than in a dense border, whose Schur complement loses digits to the soft
/// modes of the cut-open ring). `None` with gauge rows, which couple every vertex.
fn band_layout(polyline: Polyline, constraints: &EdgeLengths, gauge: usize) -> Option<BandLayout> {
    let n = polyline.vertices;
    if gauge > 0 || n < 4 * JACOBIAN_BAND {
        return None;
    }
    let m = constraints.len();
    let visits: Vec<usize> = (0..n)
        .map(|k| match (polyline.is_closed(), k % 2) {
            (false, _) => k,
            (true, 0) => k / 2,
            (true, _) => n - 1 - k / 2,
        })
        .collect();
    let mut visited_at = vec![0; n];
    for (k, &i) in visits.iter().enumerate() {
        visited_at[i] = k;
    }
    // Each multiplier follows the first visited of its edge's two vertices.
    let mut multipliers_after = vec![Vec::new(); n];
    for j in 0..m {
        let (a, b) = constraints.vertices(j);
        let first = if visited_at[b] < visited_at[a] { b } else { a };
        multipliers_after[first].push(j);
    }
    let mut order = vec![0; 2 * n + m];
    let mut next = 0;
    for &i in &visits {
        for unknown in [2 * i, 2 * i + 1]
            .into_iter()
            .chain(multipliers_after[i].iter().map(|j| 2 * n + j))
        {
            order[unknown] = next;
            next += 1;
        }
    }
    Some(BandLayout { order })
}

/// The rigid motions `(a, b, ω)` — velocity `(a, b) + ω J (x − c)` — that the supports
/// leave free, as an orthonormal basis of the null space of their constraints.
fn free_rigid_motions(supports: &[Support], x: &[Vec2], c: Vec2) -> Basis3 {
    let mut constrained = Basis3::default();
    for (s, p) in supports.iter().zip(x) {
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
struct Basis3 {
    vectors: [[f64; 3]; 3],
    len: usize,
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

    fn as_slice(&self) -> &[[f64; 3]] {
        &self.vectors[..self.len]
    }
}

#[derive(Debug)]
struct Workspace {
    x0: Vec<Vec2>,
    v0: Vec<Vec2>,
    big_v: Vec<Vec2>,
    lambda: Vec<f64>,
    mu: Vec<f64>,
    x_mid: Vec<Vec2>,
    x_end: Vec<Vec2>,
    geometry: CurveGeometry,
    force: Vec<Vec2>,
    residual: Vec<f64>,
    frames: Vec<Mat2>,
    blocks: JacobianBlocks,
    projection: ProjectionScratch,
}

/// Size of the residual of one Newton iterate.
#[derive(Clone, Copy, Debug)]
struct Residual {
    /// Largest relative edge error at `x_{n+1}`.
    edge: f64,
    /// Force-balance residual relative to its largest term.
    force: f64,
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
                free[i] / rod.mass(i)
            }
        });
        let inverse_mass = if supports.iter().any(|s| matches!(s, Support::Across { .. })) {
            InverseMasses::General(inverse_mass.collect())
        } else {
            InverseMasses::Isotropic(inverse_mass.map(|w| w[(0, 0)]).collect())
        };
        let damped = model.forces.iter().any(|f| f.damps_rigid_motion());
        let gauge_count = if scheme == Scheme::Overdamped && !damped {
            free_rigid_motions(&supports, &rod.positions, rod.centroid()).len
        } else {
            0
        };
        if gauge_count > 0 && model.forces.iter().any(|f| f.exerts_net_load()) {
            return Err(StepError::IllPosed(
                "an overdamped filament (density 0) under an external load needs friction or a held end"
                    .into(),
            ));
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
            geometry: CurveGeometry::new(polyline),
            force: vec![Vec2::zeros(); n],
            residual: vec![0.0; 2 * n + m + gauge_count],
            frames: vec![Mat2::identity(); n],
            blocks: JacobianBlocks::new(polyline),
            projection: ProjectionScratch::default(),
        };
        let kkt = match band_layout(polyline, &constraints, gauge_count) {
            Some(layout) => KktSolver::with_layout(layout),
            None => KktSolver::default(),
        };
        let uniform_ring = CyclicShift::applies(model, gauge_count);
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
            ws,
            kkt,
            factorized_dt: f64::NAN,
            history: Vec::with_capacity(HISTORY),
            started_stale: false,
            lagging: LaggedFactorization::default(),
            shift: uniform_ring.then(|| CyclicShift::new(n)),
            moving: uniform_ring.then(|| MovingPredictor::new(n, m)),
            rate: None,
            spent: (0, 0),
        })
    }

    /// The integrator's parameters.
    pub fn params(&self) -> IntegratorParams {
        self.params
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

    /// Whether this integrator still fits `model` after a parameter change (switching
    /// friction on or off changes the rigid-motion gauge of the overdamped stepper).
    pub fn fits(&self, model: &Model) -> bool {
        self.damped == model.forces.iter().any(|f| f.damps_rigid_motion())
    }

    /// The predictor's history, from which [`restore`](Self::restore) continues. Together
    /// with a fresh factorisation (see [`invalidate`](Self::invalidate)) it makes the next
    /// steps bit-for-bit what they would have been.
    pub fn state(&self) -> IntegratorState {
        let vec = |v: &[Vec2]| v.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
        IntegratorState {
            time_step: self.factorized_dt,
            history: self
                .history
                .iter()
                .map(|s| (vec(&s.velocity), s.multipliers.clone()))
                .collect(),
            follows_waves: self.shift.as_ref().is_some_and(|s| s.active),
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
        it.factorized_dt = state.time_step;
        if let Some(shift) = &mut it.shift {
            shift.active = state.follows_waves;
        }
        Ok(it)
    }

    /// Advances `model` by one step of size `dt`. On error the rod is left unchanged.
    pub fn step(&mut self, model: &mut Model, dt: f64) -> Result<StepInfo, StepError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(StepError::IllPosed(format!(
                "time step must be > 0, got {dt}"
            )));
        }
        self.spent = (0, 0);
        let mut info = self.split_step(model, dt, 0)?;
        (info.iterations, info.factorizations) = self.spent;
        Ok(info)
    }

    /// One step of `dt`, halved recursively (at most [`MAX_SPLITS`] times) while the
    /// Newton iteration fails to converge. A failure leaves the rod and the predictor
    /// as they were before the step.
    fn split_step(
        &mut self,
        model: &mut Model,
        dt: f64,
        depth: u32,
    ) -> Result<StepInfo, StepError> {
        match self.single_step(model, dt) {
            Err(StepError::NotConverged { .. }) if depth < MAX_SPLITS => {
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
        self.begin_step(model);
        let info = match self.newton(model, dt) {
            Ok(info) => info,
            Err(StepError::NotConverged { .. }) if self.started_stale => {
                // A lagged factorisation can fail where a fresh one converges: retry once.
                self.kkt.invalidate();
                self.begin_step(model);
                self.newton(model, dt)?
            }
            Err(e) => return Err(e),
        };
        self.finish_step(model, dt);
        Ok(info)
    }
}

impl Integrator {
    /// Step 1: copies the start state, predicts `V`, updates the gauge modes.
    fn begin_step(&mut self, model: &Model) {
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
        // A travelling wave (once followed, see `CyclicShift`) is predicted in the frame
        // that moves with it, if that predicts better.
        let following = self.shift.as_ref().is_some_and(|s| s.active);
        let moving = following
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
    }

    /// The rigid-motion generators pinned by the overdamped stepper, at `x_n`, weighted
    /// by the Voronoi lengths (so `P V = 0` means zero mean velocity / angular velocity of
    /// whatever rigid motions the supports leave free).
    fn update_gauge(&mut self, model: &Model) {
        if self.gauge.is_empty() {
            return;
        }
        let voronoi = &model.rod.rest.voronoi;
        let x = &self.ws.x0;
        let c = crate::ddg::centroid(x, voronoi);
        for (mode, &[a, b, w]) in self
            .gauge
            .iter_mut()
            .zip(free_rigid_motions(&self.supports, x, c).as_slice())
        {
            for (i, g) in mode.iter_mut().enumerate() {
                *g = self.free[i] * (Vec2::new(a, b) + perp(x[i] - c) * w) * voronoi[i];
            }
        }
    }

    /// Step 2: the Newton iteration on `(V, λ, μ)`.
    ///
    /// Converged when every edge length is within the tolerance and the corrections have
    /// reached round-off: the last one moved the end positions by less than a few ulps of
    /// the coordinates, or by less than the noise floor or the tolerance (relative to the
    /// shortest edge) and no longer shrinks, or the next one, predicted from the last two
    /// (after a step's first correction on a lagged factorisation: from the rates observed
    /// in the last steps, see [`ObservedRate`]), would be below the noise floor (an ulp on
    /// short rods, see [`NOISE_VERTICES`]).
    /// Solving to round-off rather than to the tolerance is what keeps energy in the
    /// conservative limit free of drift. (A test on the force residual cannot be scaled
    /// honestly: for a nearly relaxed rod the forces are tiny while the round-off of the
    /// constraint rows, `ε |x| / h`, is not.)
    ///
    /// The factorisation is refreshed when corrections above the tolerance shrink too
    /// slowly to reach the noise floor in a few more (see [`LAGGED_REFRESH_AFTER`]).
    fn newton(&mut self, model: &Model, h: f64) -> Result<StepInfo, StepError> {
        let tol = self.params.tolerance;
        let shortest_edge = model
            .rod
            .rest
            .edge_lengths
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let extent = self.ws.x0.iter().fold(0.0f64, |m, x| m.max(x.amax()));
        // One ulp of the largest coordinate, in units of the shortest edge (the unit of
        // the corrections below).
        let ulp = f64::EPSILON * extent.max(shortest_edge) / shortest_edge;
        let vertices = model.rod.positions.len() as f64;
        let roundoff = ROUNDOFF_ULPS * ulp;
        // The noise floor of the stiff bending operator: an ulp on rods of up to
        // NOISE_VERTICES vertices, more on longer ones.
        let floor = (vertices / NOISE_VERTICES).powf(1.5).max(1.0) * ulp;
        let noise = tol.max(floor);
        self.started_stale = self.kkt.is_factorized();
        let mut refresh = !self.kkt.is_factorized();
        let refresh_early = self.started_stale && self.lagging.begin_step();
        let (mut iterations, mut factorizations) = (0, 0);
        let (mut last, mut before_last) = (f64::INFINITY, f64::INFINITY);
        let mut first = f64::NAN;
        // Corrections computed with the current matrix in this step.
        let mut on_matrix = 0;
        if let Some(rate) = &mut self.rate {
            rate.age += 1;
        }
        self.rate = self.rate.filter(|r| r.age <= RATE_LIFETIME);
        loop {
            let residual = self.evaluate(model, h)?;
            if iterations == 0 {
                self.consistent_multipliers();
            }
            let diverging = !first.is_nan() && last > 1e8 * first.max(1.0);
            if iterations >= self.params.max_iterations || diverging {
                return Err(StepError::NotConverged {
                    time_step: h,
                    iterations,
                    edge_error: residual.edge,
                    force_residual: residual.force,
                });
            }
            // Refresh when the corrections shrink too slowly to be worth continuing on
            // this matrix — but not while polishing within the tolerance, where the ratio
            // of tiny corrections is mostly noise.
            let budget = self.params.max_iterations - iterations;
            let slow = slower_than(last, before_last, floor, factorizations > 0, budget);
            if last > noise && slow {
                refresh = true;
                if factorizations == 0
                    && let Some(shift) = &mut self.shift
                {
                    // A lagged factorisation too far from this step: follow waves.
                    shift.active = true;
                }
            }
            if refresh_early && iterations == 1 && factorizations == 0 && last > noise {
                refresh = true;
            }
            if refresh {
                self.assemble(model, h);
                self.kkt.factorize()?;
                factorizations += 1;
                self.spent.1 += 1;
                refresh = false;
                on_matrix = 0;
                self.rate = None;
                if let Some(shift) = &mut self.shift {
                    shift.factorized(&self.ws.geometry.turning);
                }
            } else if iterations == 0
                && let Some(shift) = self.shift.as_mut().filter(|s| s.active)
            {
                shift.follow(&self.ws.geometry.turning);
            }
            // The matrix lives in co-rotating vertex frames (see `update_frames`).
            update_frames(
                model.rod.polyline(),
                &self.ws.geometry.edges,
                &self.supports,
                &mut self.ws.frames,
            );
            let r = &mut self.ws.residual;
            negate_into_frames(r, &self.ws.frames);
            match &mut self.shift {
                Some(shift) if shift.offset != 0 => shift.solve(&mut self.kkt, r),
                _ => self.kkt.solve_in_place(r),
            }
            let moved = rotate_out_of_frames(r, &self.ws.frames) * h;
            self.apply_correction()?;
            before_last = last;
            last = moved / shortest_edge;
            if first.is_nan() {
                first = last;
            }
            iterations += 1;
            self.spent.0 += 1;
            on_matrix += 1;
            if on_matrix >= 2 && before_last <= RATE_RANGE * floor {
                let observed = last / before_last;
                let rate = self.rate.get_or_insert(ObservedRate {
                    rate: observed,
                    age: 0,
                });
                rate.rate = rate.rate.max(observed);
            }
            // A correction that stops shrinking is noise below the noise floor, or below
            // a generous bound under a matrix factorised in this step.
            let stalled = last > 0.5 * before_last
                && (last <= noise || (factorizations > 0 && last <= FRESH_NOISE_ULPS * ulp));
            // Newton's corrections shrink at least as fast as the last two did (a chord
            // iteration's at the same rate, Newton's faster): once the next one, so
            // predicted, is below the noise floor, it need not be computed — on long
            // rods it would be noise, and the one after it too, to show the stall.
            // (On short rods the floor is an ulp: stopping on a prediction of a few ulps
            // leaves an error of one sign every step, which shows as energy drift in the
            // conservative limit.)
            let margin = if iterations == 2 {
                PREDICTION_MARGIN
            } else {
                1.0
            };
            let next_below_roundoff = before_last.is_finite()
                && last < 0.5 * before_last
                && margin * last / before_last * last <= floor;
            // The first correction on a lagged factorisation whose rate is known.
            let second_below_roundoff = iterations == 1
                && factorizations == 0
                && last <= RATE_RANGE * floor
                && self
                    .rate
                    .is_some_and(|r| r.rate < 0.5 && r.rate * last <= floor);
            if last <= roundoff || stalled || next_below_roundoff || second_below_roundoff {
                // Converged if the edges are within the tolerance: the forces at this
                // iterate are not needed (see `finish_step`).
                let edge = self.end_edge_error(h);
                if edge <= tol {
                    if self.started_stale && !refresh_early {
                        self.lagging.record(factorizations > 0);
                    }
                    self.remove_residual_impulse(model, h);
                    return Ok(StepInfo {
                        substeps: 1,
                        iterations,
                        factorizations,
                        edge_error: edge,
                        force_residual: residual.force,
                    });
                }
            }
        }
    }

    /// Step 2a (inertial): replaces the predicted multipliers by those consistent with
    /// the predicted `V`, `λ ← λ + μ` with `G(x_*) M⁻¹ (R_v − G(x_*)ᵀ μ) = 0` (one O(N)
    /// tridiagonal solve), and updates the residual to match.
    ///
    /// The midpoint multipliers carry the velocity's alternating normal component (see
    /// [`finish_step`](Self::finish_step)), which no extrapolation predicts: left to the
    /// Newton iteration, its error is corrected through a lagged factorisation that has
    /// drifted from the current one in exactly those directions, and a near-linear ring
    /// needs two corrections per step instead of one.
    fn consistent_multipliers(&mut self) {
        if self.scheme != Scheme::Inertial {
            return;
        }
        let ws = &mut self.ws;
        let r = &mut ws.residual;
        let residual = |i: usize| Vec2::new(r[2 * i], r[2 * i + 1]);
        let mu = match &self.inverse_mass {
            InverseMasses::Isotropic(w) => {
                self.constraints
                    .normal_multipliers(&ws.x_mid, &w[..], residual, &mut ws.projection)
            }
            InverseMasses::General(w) => {
                self.constraints
                    .normal_multipliers(&ws.x_mid, &w[..], residual, &mut ws.projection)
            }
        };
        for (l, d) in ws.lambda.iter_mut().zip(mu) {
            *l += d;
        }
        self.constraints
            .multiplier_forces(&ws.x_mid, mu, |i, pull| add_vertex(r, i, -pull));
        for (i, support) in self.supports.iter().enumerate() {
            if *support != Support::Free {
                let held = Vec2::new(r[2 * i], r[2 * i + 1]);
                set_vertex(r, i, self.free[i] * held);
            }
        }
    }

    /// The end positions `x_{n+1} = x_n + h V` of the current iterate, and their largest
    /// relative edge error.
    fn end_edge_error(&mut self, h: f64) -> f64 {
        let ws = &mut self.ws;
        for ((end, x), v) in ws.x_end.iter_mut().zip(&ws.x0).zip(&ws.big_v) {
            *end = x + v * h;
        }
        self.constraints.max_relative_error(&ws.x_end)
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
    /// residual, and so is the change it makes to the edge lengths.
    fn remove_residual_impulse(&mut self, model: &Model, h: f64) {
        if self.scheme != Scheme::Inertial || self.supports.iter().any(|s| *s != Support::Free) {
            return;
        }
        let rod = &model.rod;
        let n = rod.positions.len();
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
        let spin = -(torque + 0.5 * h * crate::ddg::cross(p - q_sum, shift)) / inertia;
        for i in 0..n {
            ws.big_v[i] += shift + perp(ws.x0[i] - c) * spin;
            ws.x_end[i] = ws.x0[i] + ws.big_v[i] * h;
        }
    }

    /// Adds the Newton correction held in the residual buffer to `(V, λ, μ)`, or fails,
    /// leaving the iterate alone, if the correction is not finite (the largest-magnitude
    /// tests of convergence pass NaN over, so it must not reach them).
    fn apply_correction(&mut self) -> Result<(), StepError> {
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
    fn update_iterate_geometry(&mut self, model: &Model, h: f64) {
        let ws = &mut self.ws;
        for i in 0..ws.x0.len() {
            ws.x_mid[i] = ws.x0[i] + ws.big_v[i] * (0.5 * h);
            ws.x_end[i] = ws.x0[i] + ws.big_v[i] * h;
        }
        ws.geometry.update(&ws.x_mid, &model.rod.rest.voronoi);
    }

    /// Evaluates the residual `(R_v, R_g, R_p)` of the current iterate into the residual
    /// buffer, leaving the midpoint geometry and force `F(x_*, V)` in the workspace.
    fn evaluate(&mut self, model: &Model, h: f64) -> Result<Residual, StepError> {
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
            };
            crate::forces::add_forces(&model.forces, &state, &mut ws.force);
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
        for (i, support) in self.supports.iter().enumerate() {
            if *support != Support::Free {
                let held = Vec2::new(r[2 * i], r[2 * i + 1]);
                set_vertex(r, i, self.free[i] * held);
            }
        }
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
        Ok(Residual { edge, force })
    }
}

impl Integrator {
    /// Assembles the Newton matrix at the current iterate (after `evaluate`).
    fn assemble(&mut self, model: &Model, h: f64) {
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
            {
                // −∂(G(x_*)ᵀ λ)/∂V = −(h/2) λ_j ∇²g_j, ∇²g_j = (1/ℓ⁰) [[I, −I], [−I, I]].
                let c = 0.5 * h * ws.lambda[j] / self.constraints.rest_length(j);
                for (row, other) in [(a, b), (b, a)] {
                    kkt.block(row, row, Mat2::identity() * -c);
                    kkt.block(row, other, Mat2::identity() * c);
                }
            }
            let ga = self.constraints.gradient(j, anchor);
            let ge = self.constraints.gradient(j, &ws.x_end);
            for (vertex, sign) in [(b, 1.0), (a, -1.0)] {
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

    /// Steps 3 and 4: moves the rod and sets its new velocities.
    fn finish_step(&mut self, model: &mut Model, h: f64) {
        let ws = &mut self.ws;
        let rod = &mut model.rod;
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
    }
}

/// Per-vertex inverse masses `W_i` (see [`InverseMass`]).
#[derive(Clone, Debug)]
enum InverseMasses {
    /// Multiples of the identity (every vertex free or fixed), the common case.
    Isotropic(Vec<f64>),
    /// Some vertex is held across a direction.
    General(Vec<Mat2>),
}

/// Per-vertex frames `R_i = [t_i, J t_i]` with `t_i` the unit bisector of the edges at
/// vertex `i`.
///
/// The Newton matrix is factorised in these frames, `J_loc = Dᵀ J D` with `D` the
/// block-diagonal frame rotations, and applied with the frames of the current iterate.
/// Every force and constraint is rotation-equivariant, so `J_loc` is unchanged by rigid
/// motions and barely changed by local rotations of the filament: a factorisation stays
/// a good approximate inverse while the rod translates, spins or carries travelling
/// waves, and is refreshed far less often than a matrix kept in the lab frame.
fn update_frames(polyline: Polyline, edges: &[Vec2], supports: &[Support], frames: &mut [Mat2]) {
    for (i, frame) in frames.iter_mut().enumerate() {
        // Held vertices keep lab-fixed frames whose second axis is the held direction.
        match supports[i] {
            Support::Free => {}
            Support::Fixed { .. } => {
                *frame = Mat2::identity();
                continue;
            }
            Support::Across { normal } => {
                *frame = Mat2::new(normal.y, normal.x, -normal.x, normal.y);
                continue;
            }
        }
        let before = polyline.edge_before(i).map(|k| edges[k]);
        let after = polyline.edge_after(i).map(|k| edges[k]);
        let mut t = before.unwrap_or_default() + after.unwrap_or_default();
        let mut length_squared = t.norm_squared();
        if length_squared <= f64::MIN_POSITIVE {
            t = after.or(before).unwrap_or_else(Vec2::x);
            length_squared = t.norm_squared();
        }
        // One division for both components.
        let t = t * (1.0 / length_squared.sqrt());
        *frame = Mat2::new(t.x, -t.y, t.y, t.x);
    }
}

/// The Newton right-hand side `−r` in the vertex frames: `−R_iᵀ r_i` for each vertex's
/// components of the residual `r`, the multiplier components negated (they are scalars).
fn negate_into_frames(r: &mut [f64], frames: &[Mat2]) {
    let (vertices, multipliers) = r.split_at_mut(2 * frames.len());
    for (v, frame) in vertices.chunks_exact_mut(2).zip(frames) {
        let w = frame.transpose() * -Vec2::new(v[0], v[1]);
        (v[0], v[1]) = (w.x, w.y);
    }
    for x in multipliers {
        *x = -*x;
    }
}

/// Rotates each vertex's components of a correction out of its frame (`R_i d_i`), and
/// returns the largest of them in magnitude.
fn rotate_out_of_frames(r: &mut [f64], frames: &[Mat2]) -> f64 {
    let mut largest: f64 = 0.0;
    for (v, frame) in r.chunks_exact_mut(2).zip(frames) {
        let w = frame * Vec2::new(v[0], v[1]);
        (v[0], v[1]) = (w.x, w.y);
        largest = largest.max(w.amax());
    }
    largest
}

/// The local DOFs a support holds (in its vertex frame): both for a fixed vertex, the
/// second (the held direction) for one held across a direction.
fn held_local_dofs(s: &Support) -> [bool; 2] {
    match s {
        Support::Free => [false, false],
        Support::Fixed { .. } => [true, true],
        Support::Across { .. } => [false, true],
    }
}

/// Pushes Newton-matrix entries transformed into the vertex frames (`Dᵀ J D`), leaving
/// out the rows of held local DOFs (which get identity rows instead).
struct FramedAssembly<'a> {
    kkt: &'a mut KktSolver,
    frames: &'a [Mat2],
    held: &'a [[bool; 2]],
}

impl FramedAssembly<'_> {
    /// A 2×2 block coupling vertex rows `a` to vertex columns `b`: `R_aᵀ B R_b`.
    fn block(&mut self, a: usize, b: usize, block: Mat2) {
        let local = self.frames[a].transpose() * block * self.frames[b];
        for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            if !self.held[a][r] {
                self.kkt.push(2 * a + r, 2 * b + c, local[(r, c)]);
            }
        }
    }

    /// A column `v` of vertex rows `a` in a multiplier column: `R_aᵀ v`.
    fn column(&mut self, a: usize, col: usize, v: Vec2) {
        let local = self.frames[a].transpose() * v;
        for (r, value) in [local.x, local.y].into_iter().enumerate() {
            if !self.held[a][r] {
                self.kkt.push(2 * a + r, col, value);
            }
        }
    }

    /// A row `w` of a multiplier row over vertex columns `b`: `(R_bᵀ w)ᵀ`.
    fn row(&mut self, row: usize, b: usize, w: Vec2) {
        let local = self.frames[b].transpose() * w;
        self.kkt.push(row, 2 * b, local.x);
        self.kkt.push(row, 2 * b + 1, local.y);
    }
}

/// Writes vertex `i`'s two components into a DOF vector.
#[inline]
fn set_vertex(r: &mut [f64], i: usize, v: Vec2) {
    r[2 * i] = v.x;
    r[2 * i + 1] = v.y;
}

/// Adds to vertex `i`'s two components of a DOF vector.
#[inline]
fn add_vertex(r: &mut [f64], i: usize, v: Vec2) {
    r[2 * i] += v.x;
    r[2 * i + 1] += v.y;
}

#[cfg(test)]
mod tests {
    use super::*;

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
    /// overdamped ring with tension in its multipliers, at a large step.
    #[test]
    fn the_newton_matrix_is_the_derivative_of_the_residual() {
        for density in [1.0, 0.0] {
            let text = format!(
                "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 16\n\
                 perturbation = [{{ mode = 2, amplitude = 0.1 }}, {{ mode = 3, amplitude = 0.05 }}]\n\
                 [material]\nzeta = 1.5\ndensity = {density}\n[environment]\nfriction = 0.5\n\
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
            it.begin_step(&model);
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
            let expected = d.transpose() * &fd * &d;
            let scale = expected.amax();
            let error = (&local - &expected).amax();
            assert!(
                error < 1e-6 * scale,
                "density {density}: {error:e} of {scale:e}"
            );
        }
    }

    /// A ring's turning-angle pattern (modes 2 and 3) moved by `k` vertices.
    fn pattern(n: usize, k: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let theta = std::f64::consts::TAU * ((i + n - k) % n) as f64 / n as f64;
                std::f64::consts::TAU / n as f64
                    + 0.05 * (2.0 * theta).cos()
                    + 0.02 * (3.0 * theta).sin()
            })
            .collect()
    }

    /// Every unknown has one place; each edge's multiplier comes right after the
    /// velocity of the first visited of its two vertices (on a ring, after the zig-zag's
    /// earlier vertex on either side), and every coupling of neighbouring vertices stays
    /// within the band.
    #[test]
    fn each_multiplier_follows_the_first_of_its_vertices() {
        for polyline in [Polyline::ring(40), Polyline::ring(41), Polyline::open(40)] {
            let n = polyline.vertices;
            let points = crate::shapes::ring(1.0, n, &[]);
            let constraints =
                EdgeLengths::new(&crate::rod::RestShape::from_points(polyline, &points), &[]);
            let order = band_layout(polyline, &constraints, 0)
                .expect("banded")
                .order;
            let mut places = order.clone();
            places.sort_unstable();
            assert_eq!(places, (0..order.len()).collect::<Vec<_>>());
            for j in 0..constraints.len() {
                let (a, b) = constraints.vertices(j);
                let (first, second) = (
                    order[2 * a].min(order[2 * b]),
                    order[2 * a].max(order[2 * b]),
                );
                let place = order[2 * n + j];
                assert!(
                    place > first + 1 && place <= first + 3,
                    "{polyline:?} edge {j}"
                );
                assert!(place < second, "{polyline:?} edge {j}");
                assert!(
                    second - first <= 7,
                    "{polyline:?} edge {j}: {first}, {second}"
                );
            }
        }
    }

    /// The shift follows a pattern moving a few vertices per step (found near the current
    /// shift, then where its drift predicts it) and finds it after a jump of hundreds of
    /// vertices (from the dominant mode's phase); a pattern that has not moved keeps it.
    #[test]
    fn the_shift_follows_a_travelling_pattern_near_and_far() {
        let n = 1024;
        let mut shift = CyclicShift::new(n);
        shift.factorized(&pattern(n, 0));
        assert_eq!(shift.mode, 2);
        for k in [3, 9, 15, 15, 221, 227] {
            shift.follow(&pattern(n, k));
            assert_eq!(shift.offset, k);
        }
        shift.forget();
        assert_eq!((shift.active, shift.offset, shift.drift), (false, 0, 0));
    }

    /// Solving under a shift `k` solves the factorised system for the residual shifted
    /// back by `k` vertices (velocities and edge multipliers alike) and shifts the
    /// solution forward.
    #[test]
    fn the_shifted_solve_is_the_factorised_solve_of_the_shifted_system() {
        let (n, k) = (8, 3);
        let size = 3 * n;
        let entry = |r: usize, c: usize| match r.abs_diff(c) {
            0 => 4.0 + r as f64,
            1 => 0.5 + 0.1 * c as f64,
            5 => -0.3,
            _ => 0.0,
        };
        let mut kkt = KktSolver::default();
        kkt.begin(size);
        let mut dense = nalgebra::DMatrix::zeros(size, size);
        for r in 0..size {
            for c in 0..size {
                if entry(r, c) != 0.0 {
                    kkt.push(r, c, entry(r, c));
                    dense[(r, c)] = entry(r, c);
                }
            }
        }
        kkt.factorize().expect("nonsingular");
        let r: Vec<f64> = (0..size).map(|i| (i as f64 * 0.37).sin()).collect();
        // y_{i − k} = r_i, vertex by vertex (two velocity entries, one multiplier).
        let back = |i: usize| (i + n - k) % n;
        let mut y = nalgebra::DVector::zeros(size);
        for i in 0..n {
            y[2 * back(i)] = r[2 * i];
            y[2 * back(i) + 1] = r[2 * i + 1];
            y[2 * n + back(i)] = r[2 * n + i];
        }
        let x = dense.lu().solve(&y).expect("nonsingular");
        let mut shift = CyclicShift::new(n);
        shift.offset = k;
        let mut solved = r.clone();
        shift.solve(&mut kkt, &mut solved);
        for i in 0..n {
            let expected = [x[2 * back(i)], x[2 * back(i) + 1], x[2 * n + back(i)]];
            let got = [solved[2 * i], solved[2 * i + 1], solved[2 * n + i]];
            for (e, g) in expected.iter().zip(got) {
                assert!((e - g).abs() < 1e-12, "vertex {i}: {e} vs {g}");
            }
        }
    }

    /// Two slow steps in a row start early refreshing; a failed try of the lagged
    /// factorisation doubles the wait for the next; a try that needs no refresh ends the
    /// regime; isolated slow steps never start it.
    #[test]
    fn early_refreshing_starts_after_a_slow_streak_and_ends_when_lagging_suffices() {
        let mut lagging = LaggedFactorization::default();
        for _ in 0..SLOW_STREAK {
            assert!(!lagging.begin_step());
            lagging.record(true);
        }
        let (first, _) = PROBE_INTERVAL;
        for interval in [first, 2 * first, 4 * first] {
            for _ in 0..interval {
                assert!(lagging.begin_step());
            }
            assert!(!lagging.begin_step(), "a try after {interval} steps");
            lagging.record(true);
        }
        for _ in 0..8 * first {
            assert!(lagging.begin_step());
        }
        assert!(!lagging.begin_step());
        lagging.record(false);
        assert_eq!(lagging, LaggedFactorization::default());
        for refreshed in [true, false, true, false, true] {
            assert!(!lagging.begin_step());
            lagging.record(refreshed);
        }
        assert!(!lagging.begin_step());
    }
}
