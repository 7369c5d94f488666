//! Fourier modes of a ring's radial displacement, and of a periodic filament's
//! transverse one.
//!
//! `u_i = |x_i − c| / r₀ − 1` with `c` the centre of mass and `r₀ = ℓ / (2 sin(π/N))` the
//! circumradius of the regular N-gon of edge `ℓ = L/N` (so the unperturbed ring has
//! `u = 0` exactly), over the material angle `θ_i = 2π i / N`;
//! `û_m = (1/N) Σ_i u_i e^{−i m θ_i}`. A small mode then evolves as `û_m ∝ e^{λ t}` with
//! `λ` from the ring dispersion relation.

use crate::Vec2;
use num_complex::Complex64;

/// The mode numbers reported in `series.csv` (`re_m2, im_m2, …, re_m8, im_m8`).
pub const MODES: std::ops::RangeInclusive<u32> = 2..=8;

/// The wavenumbers `k` (`q = 2πk/P`) of a periodic filament reported in `series.csv`
/// (`re_q1, im_q1, …, re_q8, im_q8`).
pub const PERIODIC_MODES: std::ops::RangeInclusive<u32> = 1..=8;

/// `ŷ_k = (1/N) Σ_i y_i e^{−2πi k i/N}` for `k` in [`PERIODIC_MODES`]: the Fourier
/// coefficients of a periodic filament's transverse displacement over its material
/// coordinate `s_i = i L/N` (its `N` vertices, equal edges), so that
/// `y = a sin(2πk s/L + φ)` has `ŷ_k = (a/2i) e^{iφ}`; a small mode evolves as
/// `ŷ_k ∝ e^{λ t}` with `λ` from the flat dispersion relation at `q = 2πk/P`. (The mean
/// `y` is mode 0, not reported.)
pub fn periodic_modes(x: &[Vec2], vertices: usize) -> Vec<Complex64> {
    PERIODIC_MODES
        .map(|k| periodic_mode(x, vertices, k))
        .collect()
}

/// `ŷ_k` of any `k` (see [`periodic_modes`]).
pub fn periodic_mode(x: &[Vec2], vertices: usize, k: u32) -> Complex64 {
    let step = -std::f64::consts::TAU * f64::from(k) / vertices as f64;
    let sum: Complex64 = x[..vertices]
        .iter()
        .enumerate()
        .map(|(i, p)| Complex64::from_polar(p.y, step * i as f64))
        .sum();
    sum / vertices as f64
}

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
    let mut coefficients = vec![Complex64::new(0.0, 0.0); MODES.count()];
    let amp_rms = ModeBasis::new(x.len()).modes_into(x, voronoi, length, &mut coefficients);
    RingModes {
        amp_rms,
        coefficients,
    }
}

/// The material phases `e^{−i θ_i}` of a ring of `N` vertices, for computing its modes
/// without allocating or evaluating a sine per vertex.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeBasis {
    unit: Vec<Complex64>,
}

impl ModeBasis {
    /// The phases of a ring of `n` vertices.
    pub fn new(n: usize) -> Self {
        Self {
            unit: (0..n)
                .map(|i| Complex64::from_polar(1.0, -std::f64::consts::TAU * i as f64 / n as f64))
                .collect(),
        }
    }

    /// Writes `û_m` for `m` in [`MODES`] into `coefficients` and returns `amp_rms` (see
    /// [`ring_modes`]).
    pub fn modes_into(
        &self,
        x: &[Vec2],
        voronoi: &[f64],
        length: f64,
        coefficients: &mut [Complex64],
    ) -> f64 {
        let n = x.len();
        let c = crate::ddg::centroid(x, voronoi);
        let r0 = length / n as f64 / (2.0 * (std::f64::consts::PI / n as f64).sin());
        coefficients.fill(Complex64::new(0.0, 0.0));
        let mut squares = 0.0;
        // e^{−i m θ_i} as powers of e^{−i θ_i}.
        for (p, &unit) in x.iter().zip(&self.unit) {
            let u = (p - c).norm() / r0 - 1.0;
            squares += u * u;
            let mut phase = unit.powu(*MODES.start()) * u;
            for sum in coefficients.iter_mut() {
                *sum += phase;
                phase *= unit;
            }
        }
        for sum in coefficients.iter_mut() {
            *sum /= n as f64;
        }
        (squares / n as f64).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A periodic filament's modes are the Fourier coefficients of `y` over the vertex
    /// index: `a sin(θ + φ)` gives `(a/2i) e^{iφ}`.
    #[test]
    fn the_periodic_modes_are_the_fourier_coefficients_of_y() {
        let n = 64;
        let mut x: Vec<Vec2> = (0..n)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                Vec2::new(
                    i as f64,
                    0.3 + 0.01 * (2.0 * t + 0.7).sin() + 0.002 * (5.0 * t).cos(),
                )
            })
            .collect();
        x.push(Vec2::new(n as f64, 0.0));
        let modes = periodic_modes(&x, n);
        let expected = |k: u32| match k {
            2 => Complex64::from_polar(0.005, 0.7) / Complex64::i(),
            5 => Complex64::new(0.001, 0.0),
            _ => Complex64::new(0.0, 0.0),
        };
        for (k, c) in PERIODIC_MODES.zip(&modes) {
            assert!((c - expected(k)).norm() < 1e-15, "k = {k}: {c}");
        }
    }

    /// The regular polygon, the relaxed state of an unperturbed ring, has no radial
    /// displacement at all.
    #[test]
    fn the_regular_polygon_has_no_displacement() {
        for n in [4, 8, 128, 1000] {
            let x = crate::shapes::ring(1.0, n, &[]);
            let rest = crate::rod::RestShape::from_points(crate::ddg::Polyline::ring(n), &x);
            let modes = ring_modes(&x, &rest.voronoi, rest.length());
            assert!(modes.amp_rms < 1e-14, "N = {n}: {}", modes.amp_rms);
        }
    }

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
        // The length of the 96-gon inscribed in the unit circle.
        let length = 2.0 * n as f64 * (std::f64::consts::PI / n as f64).sin();
        let modes = ring_modes(&x, &voronoi, length);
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
