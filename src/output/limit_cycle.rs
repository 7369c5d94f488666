//! Limit-cycle analysis of a ring run: the steady amplitude and frequency of a
//! saturated travelling wave, over the last part of the run.
//!
//! The amplitude is the mean of `amp_rms` over the window, with its spread and its drift
//! (how much the mean moved between the window's halves: a wave still growing or
//! decaying has not saturated). The dominant mode m is the one with the largest mean
//! `|û_m|`; its angular frequency is the least-squares slope of the unwrapped phase
//! `arg û_m(t)` (negative for waves travelling towards increasing s, as `û_m ∝ e^{λt}`
//! with `Im λ < 0`), measured at every step by a [`PhaseTracker`]. The same slope from
//! the outputs alone aliases once `|ω| Δt_out > π`; both are reported.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::{MODES, Series};

/// The part of a run, at its end, analysed for a limit cycle.
pub const LIMIT_CYCLE_FRACTION: f64 = 0.25;

/// Steady state of a saturated ring.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LimitCycle {
    /// Start and end of the analysed window.
    pub window: [f64; 2],
    /// Mean rms radial displacement `⟨amp_rms⟩`.
    pub amplitude: f64,
    /// `(max − min) / mean` of `amp_rms` over the window (small when saturated).
    pub amplitude_spread: f64,
    /// `(mean over the second half − mean over the first half) / mean` of `amp_rms`:
    /// how far from saturated the wave still is.
    pub amplitude_drift: f64,
    /// The dominant mode m.
    pub mode: u32,
    /// Mean `|û_m|` of the dominant mode.
    pub mode_amplitude: f64,
    /// `d arg û_m / dt` (rad per time unit) from the phase at every step of the window;
    /// `null` when the steps were not followed (a run resumed from a checkpoint written
    /// before they were).
    pub angular_frequency: Option<f64>,
    /// The same slope from the output rows alone: equal to `angular_frequency` only while
    /// the output interval resolves the wave (`|ω| Δt_out < π`).
    pub output_frequency: f64,
}

/// The least-squares slope of `y` against `x` from running sums.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Slope {
    n: f64,
    x: f64,
    y: f64,
    xx: f64,
    xy: f64,
}

impl Slope {
    fn add(&mut self, x: f64, y: f64) {
        self.n += 1.0;
        self.x += x;
        self.y += y;
        self.xx += x * x;
        self.xy += x * y;
    }

    fn slope(&self) -> Option<f64> {
        let var = self.n * self.xx - self.x * self.x;
        (self.n >= 2.0 && var > 0.0).then(|| (self.n * self.xy - self.x * self.y) / var)
    }
}

/// One mode's phase followed step by step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
struct ModeTrack {
    /// The unwrapped phase at the last step (`None` before the first).
    phase: Option<f64>,
    /// Its slope against time (times from the window's start).
    fit: Slope,
    /// Sum of `|û_m|` over the steps, for the dominant mode.
    magnitude: f64,
}

/// The phases of a ring's modes `û_m` (m in [`MODES`]), unwrapped at every step from a
/// time `from` on: a wave turns its phase by `ω dt` a step, far less than π, so the
/// frequency cannot alias however sparse the outputs are.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseTracker {
    from: f64,
    modes: Vec<ModeTrack>,
}

impl PhaseTracker {
    /// A tracker that starts at time `from`.
    pub fn new(from: f64) -> Self {
        Self {
            from,
            modes: vec![ModeTrack::default(); MODES.count()],
        }
    }

    /// When it starts.
    pub fn from(&self) -> f64 {
        self.from
    }

    /// Takes the modes `coefficients` (m in [`MODES`]) at time `t` (ignored before
    /// `from`).
    pub fn observe(&mut self, t: f64, coefficients: &[Complex64]) {
        if t < self.from {
            return;
        }
        for (track, c) in self.modes.iter_mut().zip(coefficients) {
            let p = c.arg();
            let unwrapped = match track.phase {
                Some(prev) => prev + wrap(p - prev),
                None => p,
            };
            track.phase = Some(unwrapped);
            track.fit.add(t - self.from, unwrapped);
            track.magnitude += c.norm();
        }
    }

    /// The dominant mode (largest mean `|û_m|`) and its angular frequency, once two steps
    /// were observed.
    pub fn frequency(&self) -> Option<(u32, f64)> {
        let (m, track) = MODES
            .zip(&self.modes)
            .max_by(|a, b| a.1.magnitude.total_cmp(&b.1.magnitude))?;
        Some((m, track.fit.slope()?))
    }
}

/// `a` wrapped into `[−π, π)`.
fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

/// The limit cycle over the last `fraction` of a ring series, if it has enough rows;
/// with the frequency of `tracker` where it followed the run's steps.
pub fn limit_cycle(
    series: &Series,
    fraction: f64,
    tracker: Option<&PhaseTracker>,
) -> Option<LimitCycle> {
    let t = series.column("t")?;
    let amp = series.column("amp_rms")?;
    let start = *t.last()? - fraction * (t.last()? - t.first()?);
    let rows: Vec<usize> = (0..t.len()).filter(|&k| t[k] >= start).collect();
    if rows.len() < 4 {
        return None;
    }
    let mean = |rows: &[usize]| rows.iter().map(|&k| amp[k]).sum::<f64>() / rows.len() as f64;
    let mean_amp = mean(&rows);
    let (first_half, second_half) = rows.split_at(rows.len() / 2);
    let (lo, hi) = rows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &k| {
            (a.min(amp[k]), b.max(amp[k]))
        });
    let modes: Vec<(u32, Vec<f64>, Vec<f64>)> = MODES
        .map(|m| {
            (
                m,
                series.column(&format!("re_m{m}")).unwrap(),
                series.column(&format!("im_m{m}")).unwrap(),
            )
        })
        .collect();
    let magnitude = |re: &[f64], im: &[f64]| {
        rows.iter().map(|&k| re[k].hypot(im[k])).sum::<f64>() / rows.len() as f64
    };
    let (mode, re, im) = modes
        .iter()
        .max_by(|a, b| magnitude(&a.1, &a.2).total_cmp(&magnitude(&b.1, &b.2)))?;
    // Unwrapped phase, then its least-squares slope.
    let mut fit = Slope::default();
    let mut phase = None;
    for &k in &rows {
        let p = im[k].atan2(re[k]);
        let unwrapped = phase.map_or(p, |prev: f64| prev + wrap(p - prev));
        phase = Some(unwrapped);
        fit.add(t[k] - start, unwrapped);
    }
    let relative = |x: f64| if mean_amp > 0.0 { x / mean_amp } else { 0.0 };
    let tracked = tracker
        .and_then(PhaseTracker::frequency)
        .filter(|&(m, _)| m == *mode)
        .map(|(_, omega)| omega);
    Some(LimitCycle {
        window: [t[rows[0]], *t.last()?],
        amplitude: mean_amp,
        amplitude_spread: relative(hi - lo),
        amplitude_drift: relative(mean(second_half) - mean(first_half)),
        mode: *mode,
        mode_amplitude: magnitude(re, im),
        angular_frequency: tracked,
        output_frequency: fit.slope().unwrap_or(f64::NAN),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mode-3 wave turning at ω = −3.878 with a growing second mode: followed step by
    /// step the frequency is exact; from outputs every 1.0 the phase advances by more
    /// than π between rows, and the slope aliases to ω + 2π = 2.405 (the issue seen on
    /// the set-up example's ring with `output_interval = 1`).
    #[test]
    fn steps_resolve_the_frequency_that_sparse_outputs_alias() {
        let omega = -3.878;
        let coefficients = |t: f64| -> Vec<Complex64> {
            MODES
                .map(|m| match m {
                    3 => Complex64::from_polar(0.05, omega * t + 0.3),
                    2 => Complex64::from_polar(0.001 * (1.0 + t), 0.0),
                    _ => Complex64::new(0.0, 0.0),
                })
                .collect()
        };
        let mut tracker = PhaseTracker::new(30.0);
        let dt = 0.01;
        for k in 0..=4000 {
            let t = k as f64 * dt;
            tracker.observe(t, &coefficients(t));
        }
        let (m, tracked) = tracker.frequency().expect("observed");
        assert_eq!(m, 3);
        assert!((tracked - omega).abs() < 1e-9, "{tracked}");
        let mut series = Series {
            columns: crate::output::series_columns(crate::ddg::Polyline::ring(3)),
            rows: Vec::new(),
        };
        for k in 0..=40 {
            let t = k as f64;
            let mut row = vec![0.0; series.columns.len()];
            row[0] = t;
            let amp = series.columns.iter().position(|c| c == "amp_rms").unwrap();
            row[amp] = 0.05;
            for (m, c) in MODES.zip(coefficients(t)) {
                let re = series
                    .columns
                    .iter()
                    .position(|c| *c == format!("re_m{m}"))
                    .unwrap();
                row[re] = c.re;
                row[re + 1] = c.im;
            }
            series.rows.push(row);
        }
        let cycle = limit_cycle(&series, 0.25, Some(&tracker)).expect("a cycle");
        assert_eq!(cycle.angular_frequency, Some(tracked));
        assert!((cycle.output_frequency - (omega + std::f64::consts::TAU)).abs() < 1e-9);
        assert!(cycle.amplitude_drift.abs() < 1e-15);
    }
}
