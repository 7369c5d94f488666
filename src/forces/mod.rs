//! Force models, one per file, behind one trait.
//!
//! A [`Force`] adds its generalized force `F(x, v)` (a physical force: `−∇E` for a
//! conservative model) into an output, and can add its Jacobians `∂F/∂x`, `∂F/∂v` as
//! 2×2 vertex blocks. Conservative models also report their energy; the others report
//! the power they inject or dissipate, so the energy budget `dE/dt = P_active − 2R`
//! can be checked.
//!
//! Every internal force comes from a bending moment `M_i` through the same map
//! `F = −Σ_i M_i ℓ̄_i ∇κ_i` (see [`moment`]): elastic bending `M = A (κ − κ₀)`, the
//! nonreciprocal moment `M = ζ D_s κ` and bending viscosity `M = η κ̇`. Because `κ_i` is
//! invariant under rigid motions, each of them has zero net force and zero net torque.
//! They implement [`HingeMoment`], so that [`add_forces`] and [`add_jacobians`] map their
//! summed moment once rather than each moment on its own.

mod barrier;
pub mod contact;
mod elastic;
mod field;
pub mod finite_difference;
mod friction;
mod load;
pub mod moment;
mod nonreciprocal;
mod obstacle;
pub mod parameters;
mod pressure;
mod tension;
mod viscous;

pub use contact::{SelfContact, VertexContact};
pub use elastic::ElasticBending;
pub use field::ExternalField;
pub use finite_difference::{JacobianCheck, check_jacobian, finite_difference_jacobian};
pub use friction::SubstrateFriction;
pub use load::EndLoad;
pub use moment::HingeMoment;
pub use nonreciprocal::NonreciprocalMoment;
pub use obstacle::{Disc, Obstacle, ObstacleFriction, Obstacles, Polygon, Wall};
pub use parameters::{Parameter, Range};
pub use pressure::Pressure;
pub use tension::AppliedTension;
pub use viscous::BendingViscosity;

use crate::ddg::{CurveGeometry, Polyline};
use crate::rod::RestShape;
use crate::{Mat2, Vec2};

/// What a force does to the energy budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForceKind {
    /// Derives from an energy: `F = −∇E`.
    Conservative,
    /// Non-variational and active: injects power `P = F · v`.
    Active,
    /// Rayleigh dissipation `R(v)`, quadratic in `v`: `F = −∂R/∂v`, `−F · v = 2R ≥ 0`.
    Dissipative,
}

/// The state a force is evaluated at: configuration, velocities, and the shared geometry.
#[derive(Clone, Copy, Debug)]
pub struct RodState<'a> {
    /// The rod's rest shape (rest lengths, Voronoi lengths).
    pub rest: &'a RestShape,
    /// Vertex positions.
    pub positions: &'a [Vec2],
    /// Vertex velocities.
    pub velocities: &'a [Vec2],
    /// Geometry of `positions` (edges, turning angles, curvatures, their gradients).
    pub geometry: &'a CurveGeometry,
    /// The time the state is at (time units): in a step from `t` of length `h` (a split
    /// step's own), the midpoint `t + h/2` at which the implicit midpoint rule evaluates
    /// every force.
    pub time: f64,
}

/// Weights of the two Jacobians a force adds: `position · ∂F/∂x + velocity · ∂F/∂v`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JacobianScale {
    /// Weight of `∂F/∂x`.
    pub position: f64,
    /// Weight of `∂F/∂v`.
    pub velocity: f64,
}

/// Reach of the banded part of a Jacobian: blocks couple vertices at most this far apart
/// along the filament (the nonreciprocal moment's stencil, `i − 3 … i + 3`).
pub const JACOBIAN_BAND: usize = 3;

/// 2×2 Jacobian blocks `(row vertex, column vertex)`, summed as they are added.
///
/// Blocks between vertices at most [`JACOBIAN_BAND`] apart along the filament (every
/// moment force) are accumulated in place in a band; any others (say between two
/// segments in contact) are kept as a list. Iteration visits the whole band in a fixed
/// order, so the sparsity pattern the integrator factorises depends only on the topology.
#[derive(Clone, Debug)]
pub struct JacobianBlocks {
    polyline: Polyline,
    band: Vec<[Mat2; 2 * JACOBIAN_BAND + 1]>,
    extra: Vec<(usize, usize, Mat2)>,
}

impl JacobianBlocks {
    /// Empty blocks for a polyline.
    pub fn new(polyline: Polyline) -> Self {
        Self {
            polyline,
            band: vec![[Mat2::zeros(); 2 * JACOBIAN_BAND + 1]; polyline.vertices],
            extra: Vec::new(),
        }
    }

    /// Adds `block` at vertex row `i`, vertex column `j` (entries of the vertex arrays:
    /// the period vector of a periodic filament too).
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, block: Mat2) {
        match self.band_offset(i, j) {
            Some(d) => self.band[i][d] += block,
            None => self.extra.push((i, j, block)),
        }
    }

    /// Adds `block = ∂F_a/∂u_b` between vertices `a` and `b` as a term sees them,
    /// each with its image (see [`Polyline::image`], [`Polyline::imaged`]): on a periodic
    /// filament an image's block also goes to the period vector's row or column, times
    /// its image.
    #[inline]
    pub fn add_imaged(&mut self, (a, sa): (usize, f64), (b, sb): (usize, f64), block: Mat2) {
        self.add(a, b, block);
        if sa == 0.0 && sb == 0.0 {
            return;
        }
        let w = self
            .polyline
            .period_index()
            .expect("images only on a periodic filament");
        if sa != 0.0 {
            self.add(w, b, block * sa);
        }
        if sb != 0.0 {
            self.add(a, w, block * sb);
        }
        if sa != 0.0 && sb != 0.0 {
            self.add(w, w, block * (sa * sb));
        }
    }

    /// Zeroes every block, keeping the storage.
    pub fn clear(&mut self) {
        self.band.fill([Mat2::zeros(); 2 * JACOBIAN_BAND + 1]);
        self.extra.clear();
    }

    /// Every block `(i, j, block)`: the whole band (zeros included, in a fixed order),
    /// then the blocks outside it.
    pub fn iter(&self) -> impl Iterator<Item = (usize, usize, Mat2)> + '_ {
        let p = self.polyline;
        let banded = self.band.iter().enumerate().flat_map(move |(i, row)| {
            row.iter().enumerate().filter_map(move |(d, b)| {
                p.offset(i, d as isize - JACOBIAN_BAND as isize)
                    .map(|j| (i, j, *b))
            })
        });
        banded.chain(self.extra.iter().copied())
    }

    /// The band slot of `(i, j)`: the offset `j − i` (wrapped on a ring, smallest in
    /// magnitude) shifted to `0 … 2·JACOBIAN_BAND`, if within reach.
    #[inline]
    fn band_offset(&self, i: usize, j: usize) -> Option<usize> {
        let n = self.polyline.vertices as isize;
        if i.max(j) as isize >= n {
            // The period vector's blocks.
            return None;
        }
        let mut d = j as isize - i as isize;
        if self.polyline.is_cyclic() {
            // |d| < n: wrap into (−n/2, n/2] without an integer division.
            if d < 0 {
                d += n;
            }
            if d > n / 2 {
                d -= n;
            }
        }
        let reach = JACOBIAN_BAND as isize;
        (-reach..=reach).contains(&d).then(|| (d + reach) as usize)
    }
}

/// A vertex that a motion would bring (nearly) across a segment or into an obstacle: see
/// [`Force::time_of_impact`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact {
    /// Fraction `τ ∈ [0, 1)` of the motion by which it may have come within
    /// [`contact::IMPACT_KEEP`] of its distance to the target.
    pub time: f64,
    /// The vertex.
    pub vertex: usize,
    /// What it would have crossed.
    pub target: ContactTarget,
}

/// What a vertex comes into contact with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactTarget {
    /// A segment (edge index) of the filament.
    Segment(usize),
    /// An obstacle (its index among the model's obstacles).
    Obstacle(usize),
}

impl std::fmt::Display for ContactTarget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Segment(k) => write!(f, "segment {k}"),
            Self::Obstacle(k) => write!(f, "obstacle {k}"),
        }
    }
}

/// A force model.
pub trait Force: std::fmt::Debug + Send + Sync {
    /// Short name, used in diagnostics.
    fn name(&self) -> &'static str;

    /// Its role in the energy budget.
    fn kind(&self) -> ForceKind;

    /// Adds `F(x, v)` into `out` (one vector per vertex).
    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]);

    /// Adds `scale.position · ∂F/∂x + scale.velocity · ∂F/∂v` as vertex blocks.
    ///
    /// Defaults to central finite differences of [`add_force`](Self::add_force) (see
    /// [`finite_difference_jacobian`]): right, but `O(N)` force evaluations per Jacobian.
    /// A force meant for long rods implements it, checked with [`check_jacobian`].
    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        finite_difference_jacobian(self, state, scale, jac);
    }

    /// For a force that keeps filaments from passing through themselves: the first
    /// vertex the linear motion from `from` to `to` (positions at `times`, which a moving
    /// obstacle needs) would bring near a segment, with the fraction of the motion up to
    /// which it is safe. The integrator cuts every Newton update (and the step's
    /// predicted start) of a model with such a force short there, so that no iterate
    /// crosses. `None`: no impact, or a force that does not guard.
    fn time_of_impact(
        &self,
        _rest: &RestShape,
        _from: &[Vec2],
        _to: &[Vec2],
        _times: [f64; 2],
    ) -> Option<Impact> {
        None
    }

    /// Whether [`time_of_impact`](Self::time_of_impact) can report impacts (the
    /// integrator checks motions only for models with such a force).
    fn guards_crossings(&self) -> bool {
        false
    }

    /// The fraction of a Newton correction `dv` of the velocities at `state` (the
    /// iterate's midpoint) over which this force's linearisation can be trusted: 1 for a
    /// smooth force. The integrator cuts every correction short at the smallest fraction
    /// its forces report. A force whose derivative changes abruptly (Coulomb friction at
    /// its slip velocity) reports less for a correction that carries it past the change,
    /// which a tangent at one side cannot see.
    fn trusted_fraction(&self, _state: &RodState<'_>, _dv: &[Vec2]) -> f64 {
        1.0
    }

    /// Whether [`trusted_fraction`](Self::trusted_fraction) can be below 1 (the
    /// integrator asks only the forces that say so).
    fn limits_corrections(&self) -> bool {
        false
    }

    /// The bending-moment law of a force that acts through one (see [`moment`]).
    fn as_moment(&self) -> Option<&dyn HingeMoment> {
        None
    }

    /// The energy `E(x)` of a conservative force.
    fn energy(&self, _state: &RodState<'_>) -> Option<f64> {
        None
    }

    /// Whether this is an external load with a net force or torque (fields, end loads);
    /// internal forces never are. An overdamped rod needs friction or a fixed end to carry one.
    fn exerts_net_load(&self) -> bool {
        false
    }

    /// Whether this force takes energy out of the rod: a dissipative force whose
    /// coefficients are not all zero.
    fn dissipates(&self) -> bool {
        false
    }

    /// Whether this force resists rigid translations and rotations (friction with a
    /// substrate does; internal forces never do). Decides whether the overdamped stepper
    /// must fix the rigid-motion gauge.
    fn damps_rigid_motion(&self) -> bool {
        false
    }

    /// The parameters this force owns (name, unit, range), which
    /// [`set_parameter`](Self::set_parameter) and [`parameter`](Self::parameter) take:
    /// protocols may set and ramp them, and checkpoints save them.
    fn parameters(&self) -> &'static [Parameter] {
        &[]
    }

    /// Sets a named parameter (one of [`parameters`](Self::parameters), e.g. `"zeta"`),
    /// returning whether this force owns it. Used by protocols that change parameters
    /// during a run.
    fn set_parameter(&mut self, _name: &str, _value: f64) -> bool {
        false
    }

    /// The value of a named parameter this force owns.
    fn parameter(&self, _name: &str) -> Option<f64> {
        None
    }
}

/// Adds the total force of `forces` into `out`: the summed moment of those with a
/// [`HingeMoment`] law through one pass of [`moment::add_moment_forces`], the others one
/// by one.
pub fn add_forces(forces: &[Box<dyn Force>], state: &RodState<'_>, out: &mut [Vec2]) {
    if moment_laws(forces).next().is_some() {
        moment::add_moment_forces(moment_laws(forces), state, out);
    }
    for f in forces.iter().filter(|f| f.as_moment().is_none()) {
        f.add_force(state, out);
    }
}

/// Adds the Jacobians of the total force of `forces` (see [`add_forces`]).
pub fn add_jacobians(
    forces: &[Box<dyn Force>],
    state: &RodState<'_>,
    scale: JacobianScale,
    jac: &mut JacobianBlocks,
) {
    if moment_laws(forces).next().is_some() {
        moment::add_moment_jacobians(moment_laws(forces), state, scale, jac);
    }
    for f in forces.iter().filter(|f| f.as_moment().is_none()) {
        f.add_jacobian(state, scale, jac);
    }
}

/// The moment laws among `forces`.
fn moment_laws(forces: &[Box<dyn Force>]) -> impl Iterator<Item = &dyn HingeMoment> + Clone {
    forces.iter().filter_map(|f| f.as_moment())
}

/// `F · v` summed over vertices.
pub fn power(force: &[Vec2], velocities: &[Vec2]) -> f64 {
    force.iter().zip(velocities).map(|(f, v)| f.dot(v)).sum()
}

/// The power flowing through a state: injected by the active forces and dissipated by
/// the dissipative ones (energy/time).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Powers {
    /// `P = Σ F_active · v`.
    pub active: f64,
    /// `2R ≥ 0`: `−Σ F_dissipative · v`, and at a turning clamp the dissipative moments'
    /// share of `clamp`.
    pub dissipation: f64,
    /// The power a turning clamp supplies through the dissipative moments at its hinge,
    /// `Σ M_i ℓ̄_i ∂κ_i/∂t` (see [`crate::ddg::CurveGeometry::turning_rate`]): dissipated
    /// within the rod, but supplied by the clamp, not by the vertices' motion.
    pub clamp: f64,
}

/// [`add_forces`], returning the powers of the active and dissipative forces at the
/// state's velocities (at no extra evaluation: the moment laws' from their moments and
/// the curvature gradients, `F · v = −Σ_i M_i ℓ̄_i κ̇_i`; any other force's as the change
/// it makes to `out · v`).
pub fn add_forces_with_powers(
    forces: &[Box<dyn Force>],
    state: &RodState<'_>,
    out: &mut [Vec2],
) -> Powers {
    let mut powers = Powers::default();
    let laws = forces
        .iter()
        .filter_map(|f| f.as_moment().map(|law| (law, f.kind())));
    if laws.clone().next().is_some() {
        moment::add_moment_forces_with_powers(laws, state, out, Some(&mut powers));
    }
    for f in forces.iter().filter(|f| f.as_moment().is_none()) {
        let kind = f.kind();
        // (Dissipative forces with zero coefficients have no power to measure.)
        if kind == ForceKind::Conservative || (kind == ForceKind::Dissipative && !f.dissipates()) {
            f.add_force(state, out);
            continue;
        }
        let before = power(out, state.velocities);
        f.add_force(state, out);
        let p = power(out, state.velocities) - before;
        match kind {
            ForceKind::Active => powers.active += p,
            _ => powers.dissipation -= p,
        }
    }
    powers
}

/// The sum of the conservative forces' energies at `state` (energy).
pub fn potential_energy(forces: &[Box<dyn Force>], state: &RodState<'_>) -> f64 {
    forces
        .iter()
        .filter(|f| f.kind() == ForceKind::Conservative)
        .filter_map(|f| f.energy(state))
        .sum()
}

/// The powers of the non-conservative `forces` at `state` (its velocities are the `v`
/// of `F · v`), from one evaluation of all of them into `scratch`.
pub fn powers(forces: &[Box<dyn Force>], state: &RodState<'_>, scratch: &mut Vec<Vec2>) -> Powers {
    scratch.clear();
    scratch.resize(state.positions.len(), Vec2::zeros());
    add_forces_with_powers(forces, state, scratch)
}
