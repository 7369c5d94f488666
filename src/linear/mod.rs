//! Linear stability theory: continuum dispersion relations of the flat
//! filament and the ring with their closed forms, most-unstable-mode maps, and the
//! spectrum of the discrete model itself.
//!
//! Dispersion relations, with every parameter explicit (the paper's are ρ = A = η = 1):
//!
//! * flat filament under tension Λ₀, perturbation `h ∝ e^{iqx + λt}`:
//!   `ρ λ² + (β + η q⁴) λ + A q⁴ + Λ₀ q² + i ζ q⁵ = 0`;
//! * ring of radius r, mode `u ∝ e^{imθ + λt}`, with `K = m² (m² − 1)²`:
//!   `(ρ λ² + β λ)(m² + 1) r⁵ + η λ K r + K (A r + i ζ m) = 0`.
//!
//! Roots are returned larger real part first. For ζ > 0 the growing branch has
//! `Im λ < 0` at `q, m > 0`: patterns travel towards increasing arclength.

mod dispersion;
mod phase;
mod spectrum;

pub use dispersion::{
    Roots, buckling_band, flat_peak, flat_roots, friction_threshold, marginal_wavenumber,
    ring_base_tension, ring_roots, ring_threshold, ring_threshold_frequency,
};
pub use phase::{Grid, most_unstable_mode, phase_map};
pub use spectrum::{SpectrumError, flat_spectrum, resting_periodic, resting_ring, ring_spectrum};

/// Material and environment parameters entering the linear theory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameters {
    /// Line density ρ (0: overdamped, one root per wavenumber).
    pub density: f64,
    /// Bending rigidity A.
    pub bending: f64,
    /// Bending viscosity η.
    pub viscosity: f64,
    /// Nonreciprocity ζ.
    pub zeta: f64,
    /// Substrate friction β.
    pub friction: f64,
}

impl Default for Parameters {
    /// The paper's dimensionless scheme: ρ = A = η = 1, ζ = β = 0.
    fn default() -> Self {
        Self {
            density: 1.0,
            bending: 1.0,
            viscosity: 1.0,
            zeta: 0.0,
            friction: 0.0,
        }
    }
}
