//! Limit-cycle analysis of a ring run: the steady amplitude and frequency of a
//! saturated travelling wave.
//!
//! Over the last part of the run, the amplitude is the mean of `amp_rms` and the
//! dominant mode m the one with the largest mean `|û_m|`; the angular frequency is the
//! least-squares slope of the unwrapped phase `arg û_m(t)` (negative for waves travelling
//! towards increasing s, as `û_m ∝ e^{λt}` with `Im λ < 0`). The output interval must
//! resolve the oscillation (`|ω| Δt < π`).

use serde::Serialize;

use super::{MODES, Series};

/// Steady state of a saturated ring.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LimitCycle {
    /// Start and end of the analysed window.
    pub window: [f64; 2],
    /// Mean rms radial displacement `⟨amp_rms⟩`.
    pub amplitude: f64,
    /// `(max − min) / mean` of `amp_rms` over the window (small when saturated).
    pub amplitude_spread: f64,
    /// The dominant mode m.
    pub mode: u32,
    /// Mean `|û_m|` of the dominant mode.
    pub mode_amplitude: f64,
    /// `d arg û_m / dt` (rad per time unit).
    pub angular_frequency: f64,
}

/// The limit cycle over the last `fraction` of a ring series, if it has enough rows.
pub fn limit_cycle(series: &Series, fraction: f64) -> Option<LimitCycle> {
    let t = series.column("t")?;
    let amp = series.column("amp_rms")?;
    let start = *t.last()? - fraction * (t.last()? - t.first()?);
    let rows: Vec<usize> = (0..t.len()).filter(|&k| t[k] >= start).collect();
    if rows.len() < 4 {
        return None;
    }
    let mean_amp = rows.iter().map(|&k| amp[k]).sum::<f64>() / rows.len() as f64;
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
    let mut phase: Vec<f64> = Vec::with_capacity(rows.len());
    for &k in &rows {
        let p = im[k].atan2(re[k]);
        let unwrapped = match phase.last() {
            Some(&prev) => {
                prev + (p - prev + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI
            }
            None => p,
        };
        phase.push(unwrapped);
    }
    let ts: Vec<f64> = rows.iter().map(|&k| t[k]).collect();
    let n = ts.len() as f64;
    let (mt, mp) = (ts.iter().sum::<f64>() / n, phase.iter().sum::<f64>() / n);
    let cov: f64 = ts
        .iter()
        .zip(&phase)
        .map(|(a, b)| (a - mt) * (b - mp))
        .sum();
    let var: f64 = ts.iter().map(|a| (a - mt) * (a - mt)).sum();
    Some(LimitCycle {
        window: [ts[0], *ts.last()?],
        amplitude: mean_amp,
        amplitude_spread: if mean_amp > 0.0 {
            (hi - lo) / mean_amp
        } else {
            0.0
        },
        mode: *mode,
        mode_amplitude: magnitude(re, im),
        angular_frequency: cov / var,
    })
}
