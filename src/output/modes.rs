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
    // e^{−i m θ_i} as powers of e^{−i θ_i}: one sine and cosine per vertex.
    let mut sums = vec![Complex64::new(0.0, 0.0); MODES.count()];
    for (i, &ui) in u.iter().enumerate() {
        let unit = Complex64::from_polar(1.0, -std::f64::consts::TAU * i as f64 / n as f64);
        let mut phase = unit.powu(*MODES.start()) * ui;
        for sum in &mut sums {
            *sum += phase;
            phase *= unit;
        }
    }
    let coefficients = sums.into_iter().map(|s| s / n as f64).collect();
    RingModes {
        amp_rms,
        coefficients,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_modes_are_the_fourier_coefficients_of_the_radial_displacement() {
        let n = 96;
        let theta = |i: usize| std::f64::consts::TAU * i as f64 / n as f64;
        let x: Vec<Vec2> = (0..n)
            .map(|i| {
                let t = theta(i);
                let r = 1.0 + 0.01 * (3.0 * t + 0.4).cos() + 0.005 * (5.0 * t).sin();
                Vec2::new(r * t.cos(), r * t.sin())
            })
            .collect();
        let voronoi = vec![std::f64::consts::TAU / n as f64; n];
        let modes = ring_modes(&x, &voronoi, std::f64::consts::TAU);
        // û_3 = 0.005 e^{0.4 i}, û_5 = 0.0025 / i, the rest zero (the ring's centre stays
        // at the origin).
        let expected = |m: u32| match m {
            3 => Complex64::from_polar(0.005, 0.4),
            5 => Complex64::new(0.0, -0.0025),
            _ => Complex64::new(0.0, 0.0),
        };
        for (m, c) in MODES.zip(&modes.coefficients) {
            assert!(
                (c - expected(m)).norm() < 1e-15,
                "m = {m}: {c} vs {}",
                expected(m)
            );
        }
    }
}
