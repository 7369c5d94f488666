//! What a completed run says about itself when its physics or its outputs cannot be
//! trusted as they stand: each warning goes into `summary.json` and onto stderr.

use super::{LimitCycle, Series};
use crate::scenario::Simulation;

/// The energy budget's residual, relative to the energy that flowed (see
/// [`relative_budget_error`]), above which a run is warned about: a time step too large
/// for some fast process (typically contact, whose barrier the midpoint quadrature
/// resolves only with short steps).
pub const BUDGET_WARNING: f64 = 1e-3;

/// A limit cycle whose mean `amp_rms` moved by more than this fraction between the two
/// halves of its window has not saturated.
pub const SATURATION_DRIFT: f64 = 1e-2;

/// Amplitudes below this are rest (round-off), not a wave whose saturation could be judged.
const REST_AMPLITUDE: f64 = 1e-10;

/// A free period that moved by more than this fraction of the filament's length over a
/// run in which drag or inertia act on the vertices is warned about: how it moved depends
/// on where the seam is (equilibria and small modes, which move it at second order, do
/// not).
pub const PERIOD_MOTION_WARNING: f64 = 1e-2;

/// The largest `|x|` of a series column (0 if absent).
fn largest(series: &Series, name: &str) -> f64 {
    series
        .column(name)
        .map_or(0.0, |c| c.iter().fold(0.0f64, |m, x| m.max(x.abs())))
}

/// The energy that flowed: the largest stored energy `|E|` plus the work of every kind
/// done over the run.
fn flow(sim: &Simulation, series: &Series) -> f64 {
    let w = sim.stats.work;
    largest(series, "energy")
        + w.active.abs()
        + w.dissipated.abs()
        + w.supports.abs()
        + w.parameters.abs()
        + w.projected.abs()
}

/// The largest `|budget_error|` of the series, and that relative to the energy that
/// flowed.
pub fn relative_budget_error(sim: &Simulation, series: &Series) -> (f64, f64) {
    let (error, flow) = (largest(series, "budget_error"), flow(sim, series));
    (error, if flow > 0.0 { error / flow } else { 0.0 })
}

/// The warnings of a run with its `series` and limit cycle.
pub fn warnings(sim: &Simulation, series: &Series, cycle: Option<&LimitCycle>) -> Vec<String> {
    let mut out = Vec::new();
    let rows = series.rows.len();
    let crossing = series
        .column("self_intersecting")
        .map_or(0, |c| c.iter().filter(|&&x| x != 0.0).count());
    if crossing > 0 && sim.scenario.environment.contact.is_none() {
        out.push(format!(
            "the filament passes through itself in {crossing} of {rows} outputs: without \
             environment.contact those states are unphysical"
        ));
    }
    let splits = sim.stats.split_steps;
    if splits > 0 {
        out.push(format!(
            "{splits} of {} steps did not converge at dt and were split into shorter ones \
             (up to solver.max_splits halvings): dt is too large for some of the run",
            sim.steps_taken
        ));
    }
    let (error, relative) = relative_budget_error(sim, series);
    if relative > BUDGET_WARNING {
        out.push(format!(
            "the energy budget is off by {error:.3e} ({:.2}% of the energy that flowed, \
             more than {:.1}%): dt is too large for some process (contact?)",
            100.0 * relative,
            100.0 * BUDGET_WARNING
        ));
    }
    let projected = sim.stats.work.projected;
    if projected > BUDGET_WARNING * flow(sim, series) {
        out.push(format!(
            "projecting the velocities onto the constraints took {projected:.3e} of energy \
             ({:.2}% of the energy that flowed): motion too abrupt for dt (an impact, or a \
             driven support starting or stopping)",
            100.0 * projected / flow(sim, series)
        ));
    }
    if let Some(moved) = free_period_motion(sim, series) {
        out.push(format!(
            "the free period moved by {:.1}% of the length while drag or inertia acted on \
             the vertices: how it moved (not where it settles) depends on where the seam is \
             (docs/periodic.md); filament.period holds it, a model without that dependence",
            100.0 * moved
        ));
    }
    if let Some(c) = cycle {
        if c.amplitude > REST_AMPLITUDE && c.amplitude_drift.abs() > SATURATION_DRIFT {
            out.push(format!(
                "limit_cycle: amp_rms still changes by {:+.1}% across the window [{:.4}, {:.4}]: \
                 not saturated, run longer",
                100.0 * c.amplitude_drift,
                c.window[0],
                c.window[1]
            ));
        }
        let interval = sim.scenario.output_every() as f64 * sim.scenario.time.dt;
        match c.angular_frequency {
            Some(omega) if omega.abs() * interval > std::f64::consts::PI => out.push(format!(
                "the waves turn by |ω| Δt = {:.2} rad between outputs (ω = {omega:.4}, more \
                 than π): the output interval aliases them in series, plots and kymographs \
                 (from the outputs alone ω would read {:.4})",
                omega.abs() * interval,
                c.output_frequency
            )),
            None if c.amplitude > REST_AMPLITUDE => out.push(
                "limit_cycle.angular_frequency is null: the steps of the window were not \
                 followed (resumed from an older checkpoint); output_frequency may alias"
                    .to_string(),
            ),
            _ => {}
        }
    }
    out
}

/// How far a periodic filament's free period moved over the run (its range in the series,
/// over the length), if more than [`PERIOD_MOTION_WARNING`] while drag or inertia acted on
/// the vertices.
fn free_period_motion(sim: &Simulation, series: &Series) -> Option<f64> {
    let s = &sim.scenario;
    let (tangential, normal) = s.environment.friction.coefficients();
    let dragged = s.material.density > 0.0 || tangential > 0.0 || normal > 0.0;
    if !s.filament.is_periodic() || s.filament.period.is_some() || !dragged {
        return None;
    }
    let period = series.column("period")?;
    let (low, high) = period
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &p| {
            (a.min(p), b.max(p))
        });
    let moved = (high - low) / sim.model.rod.rest.length();
    (moved > PERIOD_MOTION_WARNING).then_some(moved)
}
