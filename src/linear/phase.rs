//! Most-unstable-mode maps of the ring over (ζ, β) (the paper's Fig. 5a–c).

use super::{Parameters, ring_roots};

/// An evenly spaced grid `LO:HI:N` (N points from LO to HI inclusive; N = 1 is LO).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// First value.
    pub lo: f64,
    /// Last value.
    pub hi: f64,
    /// Number of points (≥ 1).
    pub n: usize,
}

impl Grid {
    /// The grid's values.
    pub fn values(&self) -> Vec<f64> {
        if self.n == 1 {
            return vec![self.lo];
        }
        // Rounded to 15 significant digits, so that 1.36 + 0.04 reads 1.4, not 1.4000000000000001.
        let clean = |v: f64| {
            format!("{v:.14e}")
                .parse::<f64>()
                .expect("a formatted number parses")
        };
        (0..self.n)
            .map(|k| clean(self.lo + (self.hi - self.lo) * k as f64 / (self.n - 1) as f64))
            .collect()
    }
}

impl std::str::FromStr for Grid {
    type Err = String;

    /// Parses `LO:HI:N`.
    fn from_str(s: &str) -> Result<Self, String> {
        let parts: Vec<&str> = s.split(':').collect();
        let [lo, hi, n] = parts.as_slice() else {
            return Err(format!("expected LO:HI:N, got `{s}`"));
        };
        let number = |t: &str| t.trim().parse::<f64>().ok().filter(|v| v.is_finite());
        let (Some(lo), Some(hi)) = (number(lo), number(hi)) else {
            return Err(format!("LO and HI must be finite numbers in `{s}`"));
        };
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("N must be a whole number ≥ 1 in `{s}`"))?;
        if n == 0 {
            return Err(format!("N must be ≥ 1 in `{s}`"));
        }
        if hi < lo {
            return Err(format!("HI must be ≥ LO in `{s}`"));
        }
        if n > 1 && hi == lo {
            return Err(format!("HI must be > LO when N > 1 in `{s}`"));
        }
        Ok(Self { lo, hi, n })
    }
}

/// The ring mode m ≥ 2 with the largest growth rate `Re λ₊`, or 0 if no mode grows.
/// Modes are searched up to `m = 8` or `2ζr√(ρ/A)/η + 4`, whichever is larger (beyond
/// `m ≈ ζ r` viscosity stabilises every mode).
pub fn most_unstable_mode(p: &Parameters, radius: f64) -> u32 {
    let reach = 2.0 * p.zeta.abs() * radius * (p.density / p.bending).sqrt() / p.viscosity;
    let m_max = (reach.ceil() as u32 + 4).clamp(8, 10_000);
    let mut best = (0, 0.0);
    for m in 2..=m_max {
        let rate = ring_roots(p, radius, m)[0].re;
        if rate > best.1 {
            best = (m, rate);
        }
    }
    best.0
}

/// `(ζ, β, most unstable mode)` over a grid, ζ varying fastest.
pub fn phase_map(base: &Parameters, radius: f64, zeta: Grid, beta: Grid) -> Vec<(f64, f64, u32)> {
    let mut out = Vec::with_capacity(zeta.n * beta.n);
    for b in beta.values() {
        for z in zeta.values() {
            let p = Parameters {
                zeta: z,
                friction: b,
                ..*base
            };
            out.push((z, b, most_unstable_mode(&p, radius)));
        }
    }
    out
}
