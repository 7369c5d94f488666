//! # oddrod — planar nonreciprocal active filaments
//!
//! Simulates inextensible, unshearable elastic rods and rings whose bending moment
//! breaks reciprocity, `M = A (κ − κ₀) + ζ ∂ₛκ + η ∂ₜκ`, and analyses their linear
//! stability. The physics is the model of Al-Izzi, Binysh, Du, Coulais & Carlson,
//! "Tuning nonlinear waves in nonreciprocal active filaments". The repository's
//! README is the user guide (scenarios, outputs, linear theory, figures); the
//! integrator's design and its measurements are in `docs/integrator.md`.
//!
//! ## Conventions (used everywhere)
//! * **Vertices and DOFs.** A rod has `N` vertices `x_i ∈ R²`; vertex `i` owns the
//!   degrees of freedom `2i` (x) and `2i + 1` (y). Edge `k` joins vertex `k` to
//!   `k + 1` (modulo `N` on a ring).
//! * **Orientation.** Rings are ordered counter-clockwise and arclength `s` increases
//!   with the vertex index.
//! * **Signs.** `t = ∂ₛx`, `n = J t` with `J` the rotation by +90°, and the curvature
//!   `κ = −n·∂ₛt` has the paper's sign: a counter-clockwise circle of radius `r` has
//!   `κ = −1/r`. For `ζ > 0` curvature patterns travel towards increasing `s`.
//! * **Units.** Every parameter is explicit; the defaults `ρ = A = η = 1` are the
//!   paper's dimensionless scheme (time `η/A`, length `(η/√(ρA))^{1/2}`).
//!
//! ## Layers
//! [`ddg`] (pure geometry) and [`rod`] (state) depend on nothing; [`forces`] and
//! [`constraints`] on those; [`integrator`] on forces and constraints; [`shapes`],
//! [`scenario`] and [`output`] on top; the command-line tool holds no physics.

#![warn(missing_docs)]

pub mod bench;
pub mod constraints;
pub mod ddg;
pub mod forces;
pub mod integrator;
pub mod linear;
pub mod model;
pub mod output;
pub mod rod;
pub mod scenario;
pub mod shapes;
pub mod sweep;

/// A planar vector (position, velocity, force).
pub type Vec2 = nalgebra::Vector2<f64>;
/// A 2×2 block of a Jacobian or Hessian.
pub type Mat2 = nalgebra::Matrix2<f64>;
