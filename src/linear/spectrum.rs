//! The spectrum of the discrete model about its symmetric states: the regular polygon
//! (a ring at rest) and the straight periodic filament.
//!
//! The simulator's own equations, `M ẍ = F(x, ẋ) + Gᵀλ` with `G(x) ẋ = 0`, are
//! linearised about the state at rest using the force models' analytic Jacobians
//! `K = ∂F/∂x`, `D = ∂F/∂v` and the constraint Hessians weighted by the base tension.
//! The regular polygon is symmetric under "shift every vertex by one and rotate by 2π/N",
//! the straight periodic filament under "shift every vertex by one edge", so in
//! per-vertex frames ((radial, tangential) on the ring, the lab's on the line) every
//! operator is block-circulant and a perturbation `δx_j = ξ e^{i θ j}` (`θ = 2πm/N`)
//! decouples: with the symbols `K̂`, `D̂`, `M̂ = ρ ℓ̄ I` and the edge-constraint symbol `Ĝ`
//! (1×2), the constrained displacement is `ξ = z`, `Ĝ z = 0`, and
//!
//! `(z* M̂ z) λ² − (z* D̂ z) λ − (z* K̂ z) = 0`
//!
//! gives the two discrete rates of the mode exactly (constraint forces `Ĝ* ν` drop out).
//! (A periodic filament's period does not enter: it moves at second order in a mode's
//! amplitude, and only its force sets the base tension.) As N grows these converge to
//! the continuum `ring_roots` and `flat_roots` at second order in Δs.

use num_complex::Complex64;

use super::dispersion::quadratic_roots;
use super::{Parameters, Roots};
use crate::constraints::EdgeLengths;
use crate::forces::{JacobianBlocks, JacobianScale};
use crate::model::Model;
use crate::{Mat2, Vec2};

/// The discrete ring of `vertices` with the parameters `p`, at rest as a regular polygon
/// of radius `radius`: the model whose [`ring_spectrum`] is the discrete counterpart of
/// [`super::ring_roots`].
pub fn resting_ring(p: &Parameters, radius: f64, vertices: usize) -> Result<Model, String> {
    resting(
        &format!(
            "[filament]\nshape = \"ring\"\nradius = {radius}\nvertices = {vertices}\n\
         [environment]\nfriction = {}\n",
            p.friction
        ),
        p,
    )
}

/// The discrete straight periodic filament of `vertices` per period of arclength
/// `length` under the applied tension `tension`, at rest: the model whose
/// [`flat_spectrum`] is the discrete counterpart of [`super::flat_roots`].
pub fn resting_periodic(
    p: &Parameters,
    tension: f64,
    length: f64,
    vertices: usize,
) -> Result<Model, String> {
    resting(
        &format!(
            "[filament]\nshape = \"periodic\"\nlength = {length}\nvertices = {vertices}\n\
         [environment]\nfriction = {}\ntension = {tension}\n",
            p.friction
        ),
        p,
    )
}

/// The model of a scenario's filament table and environment with the material `p`.
fn resting(filament_and_environment: &str, p: &Parameters) -> Result<Model, String> {
    let text = format!(
        "{filament_and_environment}[material]\nbending = {}\nviscosity = {}\ndensity = {}\n\
         zeta = {}\n[time]\ndt = 1.0\nduration = 1.0\noutput_interval = 1.0\n",
        p.bending, p.viscosity, p.density, p.zeta
    );
    let scenario = crate::scenario::Scenario::parse(&text, &[]).map_err(|e| e.0)?;
    crate::scenario::build(&scenario).map_err(|e| e.0)
}

/// Why the discrete spectrum cannot be computed for a model.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpectrumError {
    /// The model is not a ring.
    #[error("the discrete spectrum needs a ring")]
    NotARing,
    /// The model is not a periodic filament.
    #[error("the discrete flat spectrum needs a periodic filament")]
    NotPeriodic,
    /// The configuration is not a regular polygon (or a straight, evenly spaced
    /// periodic filament) at rest.
    #[error(
        "the filament must be a regular polygon or straight, at rest (deviation {deviation:.2e})"
    )]
    NotRegular {
        /// Largest deviation found.
        deviation: f64,
    },
    /// The forces do not balance with any uniform tension.
    #[error("the symmetric state is not an equilibrium of the forces (residual {residual:.2e})")]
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
    let mut rows = VertexRows::of(model);
    // Base tension: by symmetry uniform, from F_0 + Σ_j λ₀ ∂g_j/∂x_0 = 0.
    let constraints = EdgeLengths::new(&rod.rest, &[]);
    let pull = constraints.gradient(n - 1, x) - constraints.gradient(0, x);
    let lambda0 = -rows.force.dot(&pull) / pull.norm_squared();
    let scale = rows
        .force
        .norm()
        .max(rows.stiffness[0].amax() * radius * 1e-3)
        .max(f64::MIN_POSITIVE);
    let residual = (rows.force + pull * lambda0).norm() / scale;
    if residual > SYMMETRY_TOLERANCE {
        return Err(SpectrumError::NotEquilibrium { residual });
    }
    rows.add_tension(lambda0 / constraints.rest_length(0));
    let frame = |j: usize| {
        let (s, c) = angle(j).sin_cos();
        Mat2::new(c, -s, s, c) // columns: radial, tangential
    };
    Ok(modes
        .into_iter()
        .map(|m| {
            let roots = rows.roots(
                f64::from(m) * spacing,
                frame,
                constraints.gradient(0, x),
                rod.mass(0),
            );
            (m, roots)
        })
        .collect())
}

/// The two rates λ at each requested wavenumber `q` of the discrete periodic filament
/// linearised about its straight, evenly spaced state at rest, larger real part first
/// (`δy ∝ e^{i q x + λ t}`, as `flat_roots`). Its own modes are `q = 2πk/P`; between
/// them these are the rates of its lattice (spacing `Δs = P/N`) on the infinite line,
/// `θ = q Δs`. The base tension is the applied one, read off the force on the period.
pub fn flat_spectrum(
    model: &Model,
    wavenumbers: impl IntoIterator<Item = f64>,
) -> Result<Vec<(f64, Roots)>, SpectrumError> {
    let rod = &model.rod;
    let polyline = rod.polyline();
    let Some(w) = polyline.period_index() else {
        return Err(SpectrumError::NotPeriodic);
    };
    let n = polyline.vertices;
    let x = &rod.positions;
    let spacing = x[w].x / n as f64;
    let mut deviation: f64 = rod.velocities.iter().fold(0.0, |m, v| m.max(v.norm()));
    for (j, xj) in x[..n].iter().enumerate() {
        let expected = x[0] + Vec2::new(spacing * j as f64, 0.0);
        deviation = deviation.max((xj - expected).norm() / spacing);
    }
    deviation = deviation.max(x[w].y.abs() / spacing);
    if deviation > SYMMETRY_TOLERANCE {
        return Err(SpectrumError::NotRegular { deviation });
    }
    let mut rows = VertexRows::of(model);
    // Base tension: the period's balance, F_W + λ₀ ∂g_seam/∂W = 0 (the straight
    // filament's vertices take no force whatever it is).
    let constraints = EdgeLengths::new(&rod.rest, &[]);
    let seam = constraints.gradient(n - 1, x);
    let lambda0 = -rows.period_force.dot(&seam) / seam.norm_squared();
    let scale = rows
        .period_force
        .norm()
        .max(rows.stiffness[0].amax() * spacing)
        .max(f64::MIN_POSITIVE);
    let residual = rows
        .force
        .norm()
        .max((rows.period_force + seam * lambda0).norm())
        / scale;
    if residual > SYMMETRY_TOLERANCE {
        return Err(SpectrumError::NotEquilibrium { residual });
    }
    rows.add_tension(lambda0 / constraints.rest_length(0));
    Ok(wavenumbers
        .into_iter()
        .map(|q| {
            let roots = rows.roots(
                q * spacing,
                |_| Mat2::identity(),
                constraints.gradient(0, x),
                rod.mass(0),
            );
            (q, roots)
        })
        .collect())
}

/// The rows of vertex 0 of `K = ∂F/∂x` and `D = ∂F/∂v` (lab frame, by column vertex),
/// and the total force on vertex 0 and on a periodic filament's period.
struct VertexRows {
    stiffness: Vec<Mat2>,
    damping: Vec<Mat2>,
    force: Vec2,
    period_force: Vec2,
}

impl VertexRows {
    fn of(model: &Model) -> Self {
        let rod = &model.rod;
        let polyline = rod.polyline();
        let (n, entries) = (polyline.vertices, polyline.entries());
        let geometry = model.geometry();
        let state = model.state(&geometry);
        let mut rows = Self {
            stiffness: vec![Mat2::zeros(); n],
            damping: vec![Mat2::zeros(); n],
            force: Vec2::zeros(),
            period_force: Vec2::zeros(),
        };
        for f in &model.forces {
            let mut out = vec![Vec2::zeros(); entries];
            f.add_force(&state, &mut out);
            rows.force += out[0];
            if let Some(w) = polyline.period_index() {
                rows.period_force += out[w];
            }
            for (position, velocity) in [(1.0, 0.0), (0.0, 1.0)] {
                let mut blocks = JacobianBlocks::new(polyline);
                f.add_jacobian(&state, JacobianScale { position, velocity }, &mut blocks);
                let row = if position == 1.0 {
                    &mut rows.stiffness
                } else {
                    &mut rows.damping
                };
                // (A period's column does not enter the modes: see the module docs.)
                for (_, b, block) in blocks.iter().filter(|&(a, b, _)| a == 0 && b < n) {
                    row[b] += block;
                }
            }
        }
        rows
    }

    /// Adds `λ₀ Σ_j ∇²g_j` on vertex 0's rows, `c = λ₀/ℓ⁰`: edges `N − 1` (0 is its end)
    /// and 0 (0 is its start).
    fn add_tension(&mut self, c: f64) {
        let n = self.stiffness.len();
        self.stiffness[0] += Mat2::identity() * (2.0 * c);
        self.stiffness[1] -= Mat2::identity() * c;
        self.stiffness[n - 1] -= Mat2::identity() * c;
    }

    /// The two rates of the mode `δx_j = R_j ξ e^{i θ j}` in per-vertex frames `R_j`, for
    /// edge 0's vector `e₀/ℓ⁰` (`∂g_0/∂x_1`) and vertex 0's mass.
    fn roots(&self, theta: f64, frame: impl Fn(usize) -> Mat2, e0: Vec2, mass: f64) -> Roots {
        let n = self.stiffness.len();
        let phase = |j: usize| Complex64::from_polar(1.0, theta * j as f64);
        let local = |row: &[Mat2], j: usize| frame(0).transpose() * row[j] * frame(j);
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
        let (k, d) = (symbol(&self.stiffness), symbol(&self.damping));
        // Ĝ = −(e₀/ℓ⁰)ᵀ R_0 + (e₀/ℓ⁰)ᵀ R_1 e^{iθ}, and its null vector z.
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
        quadratic_roots(
            Complex64::new(mass * zz, 0.0),
            -quadratic(&d),
            -quadratic(&k),
        )
    }
}
