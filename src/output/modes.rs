//! Fourier modes of a ring's radial displacement.
//!
//! `u_i = |x_i − c| / r₀ − 1` with `c` the centre of mass and `r₀ = L/2π`, over the
//! material angle `θ_i = 2π i / N`; `û_m = (1/N) Σ_i u_i e^{−i m θ_i}`. A small mode then
//! evolves as `û_m ∝ e^{λ t}` with `λ` from the ring dispersion relation.

use crate::Vec2;
use num_complex::Complex64;

/// The mode numbers reported in `series.csv` (`re_m2, im_m2, …, re_m8, im_m8`).
pub const MODES: std::ops::RangeInclusive<u32> = 2..=8;

/// Radial-displacement statistics of a ring.
#[derive(Clone, Debug, PartialEq)]
pub struct RingModes {
    /// `√⟨u²⟩`, the rms relative radial displacement.
    pub amp_rms: f64,
    /// `û_m` for `m` in [`MODES`].
    pub coefficients: Vec<Complex64>,
}

/// `amp_rms` and `û_m` of a ring with positions `x`, weights `voronoi` (for the centre
/// of mass) and total rest length `length`.
pub fn ring_modes(x: &[Vec2], voronoi: &[f64], length: f64) -> RingModes {
    let n = x.len();
    let c = crate::ddg::centroid(x, voronoi);
    let r0 = length / std::f64::consts::TAU;
    let u: Vec<f64> = x.iter().map(|p| (p - c).norm() / r0 - 1.0).collect();
    let amp_rms = (u.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    let coefficients = MODES
        .map(|m| {
            u.iter()
                .enumerate()
                .map(|(i, &ui)| {
                    let theta = std::f64::consts::TAU * i as f64 / n as f64;
                    Complex64::from_polar(ui, -f64::from(m) * theta)
                })
                .sum::<Complex64>()
                / n as f64
        })
        .collect();
    RingModes {
        amp_rms,
        coefficients,
    }
}
