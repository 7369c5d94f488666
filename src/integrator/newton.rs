//! The Newton iteration of a step (stage 2 of [`super::stepper`]), and its stopping rule
//! as one object, [`Convergence`], that judges the sizes of the corrections.

use super::frames::{negate_into_frames, rotate_out_of_frames, update_frames};
use super::reuse::lagged::{ObservedRate, RATE_LIFETIME, RATE_RANGE, worth_refreshing};
use super::stepper::{Integrator, first_impact};
use super::{IntegratorParams, Reuse, StepError, StepInfo, Work};
use crate::Vec2;
use crate::forces::RodState;
use crate::model::Model;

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

/// The noise level the Newton corrections of a rod stall at depends on the step size
/// and the motion as well as on N (at N = 1024: 1.5 ulps at dt = 0.01 released from rest,
/// 12 ulps in a saturated wave at dt = 0.04), so the floor is also the level at which the
/// last step whose corrections stalled below the noise bound stalled (`noise` of the
/// integrator, in ulps): predictions stop against the noise there is, not the noise the
/// model of [`NOISE_VERTICES`] expects. Only corrections within the tolerance or the
/// floor, on a matrix factorised in the step (a lagged one's slow contraction would
/// pass for noise, and a floor above the noise leaves an error of one sign per step),
/// count, so the level cannot rise above them.
pub(super) type NoiseLevel = f64;

/// The floor is this many times the level at which corrections last stalled on a fresh
/// matrix: just above the noise, so that a prediction stops the iteration before it
/// computes a correction that is only noise (at 1024 vertices in a saturated wave at
/// dt = 0.04, 1.96 iterations per step at the level itself, 1.46 at twice it).
const NOISE_MARGIN: f64 = 2.0;

/// A step's third Newton correction, predicted from the ratio of the first two, must be
/// below the noise floor by this factor for the iteration to stop without computing it:
/// that first ratio can be smaller than the iteration's rate (the predictor's error lies
/// mostly in quickly contracting directions), and an underestimate leaves an error of one
/// sign in every step, which shows as energy drift in the conservative limit.
const PREDICTION_MARGIN: f64 = 4.0;

/// Corrections from a matrix factorised in this step (with which Newton converges
/// quadratically down to the floor) that stop shrinking below this many ulps are noise:
/// a generous bound, so that still finer rods converge rather than fail.
const FRESH_NOISE_ULPS: f64 = 1e4;

/// Edge lengths computed from coordinates rounded to an ulp carry a relative error of a
/// few ulps of the largest coordinate in units of the edge (`ε |x| / ℓ`), which outgrows
/// the default tolerance on long rods (at 30 000 vertices of a unit ring it is 1.1e−12):
/// edges are held to the tolerance or to this many such ulps, whichever is larger.
const EDGE_ROUNDOFF_ULPS: f64 = 4.0;

/// A correction this many times larger than the step's first (or than 1) diverges.
const DIVERGENCE: f64 = 1e8;

/// The stopping rule of one step's Newton iteration, from the sizes of its corrections:
/// the largest component by which each moved the end positions, in units of the shortest
/// edge.
///
/// The iteration has converged (if every edge length is also within the tolerance) when
/// the corrections have reached round-off: the last one moved the end positions by less
/// than a few ulps of the coordinates, or by less than the noise floor or the tolerance
/// and no longer shrinks, or the next one, predicted from the last two (after a step's
/// first correction on a lagged factorisation: from the rates observed in the last steps,
/// see [`ObservedRate`]), would be below the noise floor (an ulp on short rods, see
/// [`NOISE_VERTICES`]). Solving to round-off rather than to the tolerance is what keeps
/// energy in the conservative limit free of drift. (A test on the force residual cannot
/// be scaled honestly: for a nearly relaxed rod the forces are tiny while the round-off
/// of the constraint rows, `ε |x| / h`, is not.)
#[derive(Clone, Copy, Debug)]
pub(super) struct Convergence {
    /// The relative edge-length tolerance.
    tolerance: f64,
    /// One ulp of the largest coordinate, in units of the shortest edge.
    ulp: f64,
    /// The noise floor of the stiff bending operator (see [`NOISE_VERTICES`]).
    floor: f64,
    /// Corrections allowed.
    max_iterations: usize,
    /// Corrections taken in this step.
    iterations: usize,
    /// Factorisations made in this step.
    factorizations: usize,
    /// Corrections taken with the current matrix in this step.
    on_matrix: usize,
    /// The step's first correction, the one before the last, and the last.
    first: f64,
    before_last: f64,
    last: f64,
    /// Whether the last correction was cut short (to keep a vertex from crossing).
    cut_short: bool,
}

impl Convergence {
    /// The rule for a step from positions `x` of a rod with shortest edge
    /// `shortest_edge`, where earlier steps stalled at `noise` ulps (see [`NoiseLevel`]).
    fn new(params: &IntegratorParams, x: &[crate::Vec2], shortest_edge: f64, noise: f64) -> Self {
        let extent = x.iter().fold(0.0f64, |m, p| m.max(p.amax()));
        let ulp = f64::EPSILON * extent.max(shortest_edge) / shortest_edge;
        let vertices = x.len() as f64;
        Self {
            tolerance: params.tolerance,
            ulp,
            floor: (vertices / NOISE_VERTICES).powf(1.5).max(1.0).max(noise) * ulp,
            max_iterations: params.max_iterations,
            iterations: 0,
            factorizations: 0,
            on_matrix: 0,
            first: f64::NAN,
            before_last: f64::INFINITY,
            last: f64::INFINITY,
            cut_short: false,
        }
    }

    /// The relative edge-length error a converged step may keep: the tolerance, or the
    /// round-off of edge lengths if that is larger (see [`EDGE_ROUNDOFF_ULPS`]).
    pub(super) fn edge_tolerance(&self) -> f64 {
        self.tolerance.max(EDGE_ROUNDOFF_ULPS * self.ulp)
    }

    /// The larger of the tolerance and the noise floor: below it, ratios of corrections
    /// are mostly noise.
    fn noise(&self) -> f64 {
        self.tolerance.max(self.floor)
    }

    /// Whether the iteration has failed: out of corrections, or diverging.
    fn failed(&self) -> bool {
        let diverging = !self.first.is_nan() && self.last > DIVERGENCE * self.first.max(1.0);
        self.iterations >= self.max_iterations || diverging
    }

    /// Whether the corrections shrink too slowly to be worth continuing on the current
    /// matrix (see [`worth_refreshing`]) — never while polishing within the tolerance,
    /// where the ratio of tiny corrections is mostly noise.
    fn slow(&self) -> bool {
        self.last > self.noise()
            && worth_refreshing(
                self.last,
                self.before_last,
                self.floor,
                self.factorizations > 0,
                self.max_iterations - self.iterations,
            )
    }

    /// Whether the step's first correction was made with a lagged factorisation and is
    /// above the noise.
    fn first_lagged_above_noise(&self) -> bool {
        self.iterations == 1 && self.factorizations == 0 && self.last > self.noise()
    }

    /// A fresh factorisation.
    fn refactorized(&mut self) {
        self.factorizations += 1;
        self.on_matrix = 0;
    }

    /// A correction of size `moved` (in units of the shortest edge), `cut_short` if only
    /// part of it was applied.
    fn record(&mut self, moved: f64, cut_short: bool) {
        self.cut_short = cut_short;
        self.before_last = self.last;
        self.last = moved;
        if self.first.is_nan() {
            self.first = moved;
        }
        self.iterations += 1;
        self.on_matrix += 1;
    }

    /// The contraction of the last two corrections on one matrix, when they are near
    /// enough to the floor to show the chord iteration's rate (see [`RATE_RANGE`]) but
    /// the first of them was above it (noise following noise shrinks by about nothing,
    /// which is not the rate).
    fn observed_rate(&self) -> Option<f64> {
        let near = self.floor < self.before_last && self.before_last <= RATE_RANGE * self.floor;
        (self.on_matrix >= 2 && near).then(|| self.last / self.before_last)
    }

    /// Whether the last correction stalled below the noise bound.
    fn stalled(&self) -> bool {
        self.last > 0.5 * self.before_last && self.last <= self.noise()
    }

    /// The last correction's size in ulps, if it stalled below the noise bound on a
    /// matrix factorised in this step (with which Newton converges quadratically, so that
    /// a stall is noise, not a lagged matrix's slow contraction): the level the
    /// corrections of this rod at this step size cannot go below.
    fn noise_stall(&self) -> Option<f64> {
        (self.stalled() && self.factorizations > 0).then(|| self.last / self.ulp)
    }

    /// Whether the corrections have reached round-off, given the rate observed on a
    /// lagged factorisation in the last steps (never after a correction cut short).
    fn at_roundoff(&self, known_rate: Option<f64>) -> bool {
        if self.cut_short {
            return false;
        }
        let (last, before_last) = (self.last, self.before_last);
        // A correction that stops shrinking is noise below the noise floor, or below a
        // generous bound under a matrix factorised in this step.
        let stalled = self.stalled()
            || (last > 0.5 * before_last
                && self.factorizations > 0
                && last <= FRESH_NOISE_ULPS * self.ulp);
        // Newton's corrections shrink at least as fast as the last two did (a chord
        // iteration's at the same rate, Newton's faster): once the next one, so
        // predicted, is below the noise floor, it need not be computed — on long rods it
        // would be noise, and the one after it too, to show the stall. (On short rods the
        // floor is an ulp: stopping on a prediction of a few ulps leaves an error of one
        // sign every step, which shows as energy drift in the conservative limit.)
        let margin = if self.iterations == 2 {
            PREDICTION_MARGIN
        } else {
            1.0
        };
        let next_below_floor = before_last.is_finite()
            && last < 0.5 * before_last
            && margin * last / before_last * last <= self.floor;
        // The first correction on a lagged factorisation whose rate is known.
        let second_below_floor = self.iterations == 1
            && self.factorizations == 0
            && last <= RATE_RANGE * self.floor
            && known_rate.is_some_and(|rate| rate < 0.5 && rate * last <= self.floor);
        last <= ROUNDOFF_ULPS * self.ulp || stalled || next_below_floor || second_below_floor
    }
}

impl Integrator {
    /// The fraction of the Newton correction in the residual buffer that can be applied:
    /// without a vertex crossing a segment, in the motion of the end positions `x_{n+1}`
    /// or of the midpoint `x_*` it makes (see [`crate::forces::Force::time_of_impact`]),
    /// and within what every force's linearisation is trusted over (see
    /// [`crate::forces::Force::trusted_fraction`]); 1 for models of smooth forces that no
    /// force guards.
    fn guard_correction(&mut self, model: &Model, h: f64) -> f64 {
        let mut fraction: f64 = 1.0;
        if self.guarded {
            for midpoint in [false, true] {
                let ws = &mut self.ws;
                let (from, scale) = if midpoint {
                    (&ws.x_mid, 0.5 * h)
                } else {
                    (&ws.x_end, h)
                };
                // A correction changes the positions at one time: the midpoint's or the end's.
                let at = model.rod.time + scale;
                for (i, trial) in ws.trial.iter_mut().enumerate() {
                    let d = self.free[i] * Vec2::new(ws.residual[2 * i], ws.residual[2 * i + 1]);
                    *trial = from[i] + d * scale;
                }
                if let Some(impact) = first_impact(model, from, &ws.trial, [at, at])
                    && impact.time < fraction
                {
                    fraction = impact.time;
                    self.impact = Some(impact);
                }
            }
        }
        if self.limited {
            let ws = &mut self.ws;
            for (i, d) in ws.trial.iter_mut().enumerate() {
                *d = self.free[i] * Vec2::new(ws.residual[2 * i], ws.residual[2 * i + 1]);
            }
            let state = RodState {
                rest: &model.rod.rest,
                positions: &ws.x_mid,
                velocities: &ws.big_v,
                geometry: &ws.geometry,
                time: model.rod.time + 0.5 * h,
            };
            for force in model.forces.iter().filter(|f| f.limits_corrections()) {
                fraction = fraction.min(force.trusted_fraction(&state, &ws.trial));
            }
        }
        fraction
    }

    /// The energy that flowed in the converged step: the active and dissipative powers
    /// at the midpoint `(x_*, V)` times `h` (the midpoint quadrature, of the scheme's
    /// order; those of the last evaluation, the converged iterate to round-off), and the
    /// supports' `2 Σ J · V` (see `hold`) with what a turning clamp supplies to the
    /// dissipative moments at its hinge.
    fn step_work(&self, h: f64, support_power: f64) -> Work {
        let p = self.ws.powers;
        Work {
            active: h * p.active,
            dissipated: h * p.dissipation,
            supports: 2.0 * support_power + h * p.clamp,
            parameters: 0.0,
            projected: 0.0,
        }
    }

    /// Step 2: the Newton iteration on `(V, λ, μ)`, until [`Convergence`] says it has
    /// converged and every edge is within the tolerance.
    ///
    /// The factorisation is refreshed when corrections above the tolerance shrink too
    /// slowly to reach the noise floor in a few more (see [`worth_refreshing`]), and, in
    /// a regime of steps that all refresh, after a step's first correction (see
    /// [`super::reuse::lagged::LaggedFactorization`]); with [`Reuse::Off`], at every
    /// correction.
    pub(super) fn newton(&mut self, model: &Model, h: f64) -> Result<StepInfo, StepError> {
        let shortest_edge = model
            .rod
            .rest
            .edge_lengths
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let mut convergence =
            Convergence::new(&self.params, &self.ws.x0, shortest_edge, self.noise);
        let reuse = self.params.reuse != Reuse::Off;
        self.started_stale = reuse && self.kkt.is_factorized();
        let mut refresh = !self.started_stale;
        let refresh_early = self.started_stale && self.lagging.begin_step();
        if let Some(rate) = &mut self.rate {
            rate.age += 1;
        }
        self.rate = self.rate.filter(|r| r.age <= RATE_LIFETIME);
        loop {
            let mut residual = self.evaluate(model, h)?;
            if convergence.iterations == 0 {
                self.consistent_multipliers(&mut residual);
            }
            if convergence.failed() {
                return Err(match self.impact.filter(|_| convergence.cut_short) {
                    Some(impact) => StepError::ContactUnresolved {
                        time_step: h,
                        vertex: impact.vertex,
                        target: impact.target,
                        iterations: convergence.iterations,
                    },
                    None => StepError::NotConverged {
                        time_step: h,
                        iterations: convergence.iterations,
                        edge_error: residual.edge,
                        force_residual: residual.force,
                    },
                });
            }
            if convergence.slow() {
                refresh = true;
                if convergence.factorizations == 0 && self.uniform_ring {
                    // A lagged factorisation too far from this step: follow waves.
                    self.follows_waves = true;
                }
            }
            refresh |= refresh_early && convergence.first_lagged_above_noise();
            // Near a contact the barrier's Hessian changes fast: a correction cut short
            // is followed by a fresh matrix.
            refresh |= !reuse || convergence.cut_short;
            if refresh {
                self.assemble(model, h);
                self.kkt.factorize()?;
                convergence.refactorized();
                self.spent.1 += 1;
                refresh = false;
                self.rate = None;
                if let Some(shift) = &mut self.shift {
                    shift.factorized(&self.ws.geometry.turning);
                }
            } else if convergence.iterations == 0
                && self.follows_waves
                && let Some(shift) = &mut self.shift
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
                Some(shift) if shift.offset != 0 => shift.solve(&mut self.kkt, r, &self.ws.frames),
                _ => self.kkt.solve_in_place(r),
            }
            let moved = rotate_out_of_frames(r, &self.ws.frames) * h;
            let fraction = self.guard_correction(model, h);
            if fraction < 1.0 {
                for d in &mut self.ws.residual {
                    *d *= fraction;
                }
            }
            self.apply_correction()?;
            convergence.record(fraction * moved / shortest_edge, fraction < 1.0);
            self.spent.0 += 1;
            if let Some(observed) = convergence.observed_rate() {
                let rate = self.rate.get_or_insert(ObservedRate {
                    rate: observed,
                    age: 0,
                });
                rate.rate = rate.rate.max(observed);
            }
            if convergence.at_roundoff(self.rate.map(|r| r.rate)) {
                if let Some(level) = convergence.noise_stall() {
                    self.noise = NOISE_MARGIN * level;
                }
                // Converged if the edges are within the tolerance: the forces at this
                // iterate are not needed (see `finish_step`).
                let edge = self.end_edge_error(h);
                if edge <= convergence.edge_tolerance() {
                    if self.started_stale && !refresh_early {
                        self.lagging.record(convergence.factorizations > 0);
                    }
                    self.remove_residual_impulse(model, h);
                    let mut work = self.step_work(h, residual.support_power);
                    work.supports += self.turn_work(model, h);
                    return Ok(StepInfo {
                        substeps: 1,
                        iterations: convergence.iterations,
                        factorizations: convergence.factorizations,
                        edge_error: edge,
                        force_residual: residual.force,
                        work,
                    });
                }
            }
        }
    }
}
