//! The spectrum of the discrete model about a regular polygon.
//!
//! The simulator's own equations, `M ẍ = F(x, ẋ) + Gᵀλ` with `G(x) ẋ = 0`, are
//! linearised about the ring at rest using the force models' analytic Jacobians
//! `K = ∂F/∂x`, `D = ∂F/∂v` and the constraint Hessians weighted by the base tension.
//! The regular polygon is symmetric under "shift every vertex by one and rotate by 2π/N",
//! so in per-vertex (radial, tangential) frames every operator is block-circulant and a
//! perturbation `δx_j = ξ e^{i m θ_j}` decouples: with the symbols `K̂(m)`, `D̂(m)`,
//! `M̂ = ρ ℓ̄ I` and the edge-constraint symbol `Ĝ(m)` (1×2), the constrained
//! displacement is `ξ = z`, `Ĝ z = 0`, and
//!
//! `(z* M̂ z) λ² − (z* D̂ z) λ − (z* K̂ z) = 0`
//!
//! gives the two discrete rates of mode m exactly (constraint forces `Ĝ* ν` drop out).
//! As N grows these converge to the continuum `ring_roots` at second order in Δs.

use num_complex::Complex64;

use super::Roots;
use super::dispersion::quadratic_roots;
use crate::constraints::EdgeLengths;
use crate::forces::{JacobianBlocks, JacobianScale, RodState};
use crate::integrator::Model;
use crate::{Mat2, Vec2};

/// Why the discrete spectrum cannot be computed for a model.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpectrumError {
    /// The model is not a ring.
    #[error("the discrete spectrum needs a ring")]
    NotARing,
    /// The configuration is not a regular polygon at rest.
    #[error("the ring must be a regular polygon at rest (deviation {deviation:.2e})")]
    NotRegular {
        /// Largest deviation found.
        deviation: f64,
    },
    /// The forces do not balance with any uniform tension.
    #[error("the regular polygon is not an equilibrium of the forces (residual {residual:.2e})")]
    NotEquilibrium {
        /// Relative force residual.
        residual: f64,
    },
}

/// Tolerance for "regular polygon at rest" and "in equilibrium", relative.
const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// The two rates λ of each requested mode of the discrete model linearised about its
/// (regular, resting) ring configuration, larger real part first.
pub fn ring_spectrum(
    model: &Model,
    modes: impl IntoIterator<Item = u32>,
) -> Result<Vec<(u32, Roots)>, SpectrumError> {
    let rod = &model.rod;
    let polyline = rod.polyline();
    if !polyline.is_closed() {
        return Err(SpectrumError::NotARing);
    }
    let n = polyline.vertices;
    let x = &rod.positions;
    let centre = rod.centroid();
    let radius = (x[0] - centre).norm();
    let angle = |j: usize| (x[j].y - centre.y).atan2(x[j].x - centre.x);
    let spacing = std::f64::consts::TAU / n as f64;
    let mut deviation: f64 = rod.velocities.iter().fold(0.0, |m, v| m.max(v.norm()));
    for (j, xj) in x.iter().enumerate() {
        let turn = (angle((j + 1) % n) - angle(j)).rem_euclid(std::f64::consts::TAU);
        deviation = deviation
            .max(((xj - centre).norm() - radius).abs() / radius)
            .max((turn - spacing).abs());
    }
    if deviation > SYMMETRY_TOLERANCE {
        return Err(SpectrumError::NotRegular { deviation });
    }

    let geometry = model.geometry();
    let state = RodState {
        rest: &rod.rest,
        positions: x,
        velocities: &rod.velocities,
        geometry: &geometry,
        time: rod.time,
    };
    let frame = |j: usize| {
        let (s, c) = angle(j).sin_cos();
        Mat2::new(c, -s, s, c) // columns: radial, tangential
    };
    // Rows of vertex 0 of K = ∂F/∂x and D = ∂F/∂v, in local frames, by column vertex.
    let mut k_row = vec![Mat2::zeros(); n];
    let mut d_row = vec![Mat2::zeros(); n];
    let mut force0 = Vec2::zeros();
    for f in &model.forces {
        let mut out = vec![Vec2::zeros(); n];
        f.add_force(&state, &mut out);
        force0 += out[0];
        for (scale, row) in [
            (
                JacobianScale {
                    position: 1.0,
                    velocity: 0.0,
                },
                &mut k_row,
            ),
            (
                JacobianScale {
                    position: 0.0,
                    velocity: 1.0,
                },
                &mut d_row,
            ),
        ] {
            let mut blocks = JacobianBlocks::new(polyline);
            f.add_jacobian(&state, scale, &mut blocks);
            for (a, b, block) in blocks.iter() {
                if a == 0 {
                    row[b] += block;
                }
            }
        }
    }
    // Base tension: by symmetry uniform, from F_0 + Σ_j λ₀ ∂g_j/∂x_0 = 0.
    let constraints = EdgeLengths::new(&rod.rest, &[]);
    let l0 = constraints.rest_length(0);
    let pull = constraints.gradient(n - 1, x) - constraints.gradient(0, x);
    let lambda0 = -force0.dot(&pull) / pull.norm_squared();
    let scale = force0
        .norm()
        .max(k_row[0].amax() * radius * 1e-3)
        .max(f64::MIN_POSITIVE);
    let residual = (force0 + pull * lambda0).norm() / scale;
    if residual > SYMMETRY_TOLERANCE {
        return Err(SpectrumError::NotEquilibrium { residual });
    }
    // λ₀ Σ_j ∇²g_j on vertex 0's rows: edges n−1 (0 is its end) and 0 (0 is its start).
    let c = lambda0 / l0;
    k_row[0] += Mat2::identity() * (2.0 * c);
    k_row[1] -= Mat2::identity() * c;
    k_row[n - 1] -= Mat2::identity() * c;

    let local = |row: &[Mat2], j: usize| frame(0).transpose() * row[j] * frame(j);
    let mass = rod.density * rod.rest.voronoi[0];
    let e0 = constraints.gradient(0, x);
    let out = modes
        .into_iter()
        .map(|m| {
            let phase = |j: usize| Complex64::from_polar(1.0, f64::from(m) * spacing * j as f64);
            let symbol = |row: &[Mat2]| {
                let mut s = [[Complex64::new(0.0, 0.0); 2]; 2];
                for j in 0..n {
                    let b = local(row, j);
                    for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                        s[r][c] += phase(j) * b[(r, c)];
                    }
                }
                s
            };
            let (k, d) = (symbol(&k_row), symbol(&d_row));
            // Ĝ(m) = −(e₀/ℓ⁰)ᵀ R_0 + (e₀/ℓ⁰)ᵀ R_1 e^{imΔθ}, and its null vector z.
            let (g_start, g_end) = (frame(0).transpose() * (-e0), frame(1).transpose() * e0);
            let g = [
                g_start.x + phase(1) * g_end.x,
                g_start.y + phase(1) * g_end.y,
            ];
            let z = [g[1], -g[0]];
            let quadratic = |s: &[[Complex64; 2]; 2]| {
                (0..2)
                    .flat_map(|r| (0..2).map(move |c| (r, c)))
                    .map(|(r, c)| z[r].conj() * s[r][c] * z[c])
                    .sum::<Complex64>()
            };
            let zz = z[0].norm_sqr() + z[1].norm_sqr();
            (
                m,
                quadratic_roots(
                    Complex64::new(mass * zz, 0.0),
                    -quadratic(&d),
                    -quadratic(&k),
                ),
            )
        })
        .collect();
    Ok(out)
}
