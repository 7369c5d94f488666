//! Continuum dispersion relations and their closed forms.

use num_complex::Complex64;

use super::Parameters;

/// The roots `λ` of a dispersion relation at one wavenumber or mode, larger real part
/// first (two roots, or one in the overdamped limit ρ = 0).
pub type Roots = Vec<Complex64>;

/// Roots of `a λ² + b λ + c = 0`, numerically stable, larger real part first; one root
/// when `a = 0`.
pub(crate) fn quadratic_roots(a: Complex64, b: Complex64, c: Complex64) -> Roots {
    let mut roots = if a == Complex64::new(0.0, 0.0) {
        vec![-c / b]
    } else {
        let d = (b * b - 4.0 * a * c).sqrt();
        // q = −(b ± √D)/2 with the sign that avoids cancellation; roots q/a and c/q.
        let q = if (b.conj() * d).re >= 0.0 {
            -(b + d) / 2.0
        } else {
            -(b - d) / 2.0
        };
        if q == Complex64::new(0.0, 0.0) {
            vec![Complex64::new(0.0, 0.0); 2]
        } else {
            vec![q / a, c / q]
        }
    };
    roots.sort_by(|x, y| y.re.total_cmp(&x.re));
    roots
}

/// Flat filament under tension Λ₀ at wavenumber q:
/// `ρ λ² + (β + η q⁴) λ + A q⁴ + Λ₀ q² + i ζ q⁵ = 0`.
pub fn flat_roots(p: &Parameters, tension: f64, q: f64) -> Roots {
    let q2 = q * q;
    let q4 = q2 * q2;
    quadratic_roots(
        Complex64::new(p.density, 0.0),
        Complex64::new(p.friction + p.viscosity * q4, 0.0),
        Complex64::new(p.bending * q4 + tension * q2, p.zeta * q4 * q),
    )
}

/// Ring of radius r, mode m:
/// `(ρ λ² + β λ)(m² + 1) r⁵ + η λ K r + K (A r + i ζ m) = 0`, `K = m² (m² − 1)²`.
pub fn ring_roots(p: &Parameters, radius: f64, m: u32) -> Roots {
    let m = f64::from(m);
    let k = m * m * (m * m - 1.0).powi(2);
    let r5 = radius.powi(5) * (m * m + 1.0);
    quadratic_roots(
        Complex64::new(p.density * r5, 0.0),
        Complex64::new(p.friction * r5 + p.viscosity * k * radius, 0.0),
        Complex64::new(k * p.bending * radius, k * p.zeta * m),
    )
}

/// Marginal wavenumber of the flat inertial instability (β = Λ₀ = 0): `Re λ₊ = 0` at
/// `q = ζ √ρ / (η √A)` (the paper's `q = ζ̄`); unstable for `0 < q < q_m`.
pub fn marginal_wavenumber(p: &Parameters) -> f64 {
    p.zeta * p.density.sqrt() / (p.viscosity * p.bending.sqrt())
}

/// Friction threshold of the flat filament (Λ₀ = 0): the instability first appears at
/// `q* = (3β/η)^{1/4}` when `ζ* = (4/3) η √(A/ρ) q*` (the paper's
/// `q* = (3β̄*)^{1/4} = (3/4) ζ̄*`). Returns `(q*, ζ*)`.
pub fn friction_threshold(p: &Parameters) -> (f64, f64) {
    let q = (3.0 * p.friction / p.viscosity).powf(0.25);
    (
        q,
        4.0 / 3.0 * p.viscosity * (p.bending / p.density).sqrt() * q,
    )
}

/// Buckling band of a compressed reciprocal filament (ζ = 0, Λ₀ < 0): unstable for
/// `q² < −Λ₀/A`; returns the band edge `√(−Λ₀/A)`, or `None` under tension.
pub fn buckling_band(p: &Parameters, tension: f64) -> Option<f64> {
    (tension < 0.0).then(|| (-tension / p.bending).sqrt())
}

/// Base tension of a ring of radius r with spontaneous curvature κ₀:
/// `Λ₀ = A/(2r²) − A κ₀²/2`.
pub fn ring_base_tension(p: &Parameters, radius: f64, kappa0: f64) -> f64 {
    0.5 * p.bending * (1.0 / (radius * radius) - kappa0 * kappa0)
}

/// Threshold of ring mode m without friction:
/// `ζ_c(m) = (η/r)(m² − 1) √(A / (ρ (m² + 1)))` (the paper's `(m² − 1)/(r √(m² + 1))`).
pub fn ring_threshold(p: &Parameters, radius: f64, m: u32) -> f64 {
    let m = f64::from(m);
    p.viscosity / radius * (m * m - 1.0) * (p.bending / (p.density * (m * m + 1.0))).sqrt()
}

/// Angular frequency `|Im λ|` of ring mode m at its threshold: `ζ_c m / (η r)`.
pub fn ring_threshold_frequency(p: &Parameters, radius: f64, m: u32) -> f64 {
    ring_threshold(p, radius, m) * f64::from(m) / (p.viscosity * radius)
}

/// The wavenumber in `(0, q_max]` where `Re λ₊` of the flat filament peaks, and that
/// peak rate: a fine scan refined by golden-section search.
pub fn flat_peak(p: &Parameters, tension: f64, q_max: f64) -> (f64, f64) {
    let rate = |q: f64| flat_roots(p, tension, q)[0].re;
    let samples = 2000;
    let step = q_max / samples as f64;
    let best = (1..=samples)
        .map(|k| k as f64 * step)
        .max_by(|a, b| rate(*a).total_cmp(&rate(*b)))
        .unwrap_or(q_max);
    let (mut lo, mut hi) = ((best - step).max(0.0), (best + step).min(q_max));
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let (a, b) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
        if rate(a) > rate(b) { hi = b } else { lo = a }
    }
    let q = 0.5 * (lo + hi);
    (q, rate(q))
}
