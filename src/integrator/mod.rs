//! Time integration: the implicit midpoint rule with exact edge-length constraints for
//! inertial rods and an overdamped stepper for `ρ = 0`, sharing one Newton solve (see
//! [`Integrator`] and the stage list of its module, `stepper`).

mod banded;
mod frames;
mod gauge;
mod kkt;
mod layout;
mod newton;
mod predictor;
mod residual;
mod reuse;
mod stepper;

pub use stepper::{Integrator, IntegratorState};

impl StepError {
    /// Whether a smaller step may succeed (the step is then split).
    pub fn is_retryable(&self) -> bool {
        matches!(
            self,
            Self::NotConverged { .. } | Self::ContactUnresolved { .. }
        )
    }
}

/// Numerical parameters of the integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorParams {
    /// Relative tolerance on every edge length (`|ℓ − ℓ⁰|/ℓ⁰`) after each step. Default
    /// `1e−12`; on rods so long that edge lengths cannot be computed that accurately from
    /// coordinates in floating point (a few `ε max|x| / ℓ`: beyond about 10⁴ vertices on a
    /// unit ring), to that round-off instead. Newton corrections are iterated further, until they reach round-off (or
    /// stop shrinking at the noise floor of the stiff bending operator), so that momentum
    /// and energy are not biased by a lagging solve.
    pub tolerance: f64,
    /// Newton iterations allowed per step before it is halved. Default 30.
    pub max_iterations: usize,
    /// How many times a step that does not converge (or cannot resolve a contact) is
    /// halved before it fails. Default 10 (down to `dt / 1024`): fast collisions may need
    /// substeps that short.
    pub max_splits: u32,
    /// How the factorisation of the Newton matrix is reused. Default [`Reuse::Shifted`].
    pub reuse: Reuse,
    /// How the Newton iteration's start is predicted. Default [`Predictor::Travelling`].
    pub predictor: Predictor,
    /// Whether Newton corrections are cut short where a force's linearisation stops
    /// being trusted (see [`crate::forces::Force::trusted_fraction`]: Coulomb friction
    /// across its slip velocity). Default `true`; without it an overdamped filament
    /// sliding on an obstacle with friction fails to converge. The converged steps do
    /// not depend on it.
    pub limit_corrections: bool,
}

impl Default for IntegratorParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            max_iterations: 30,
            max_splits: 10,
            reuse: Reuse::Shifted,
            predictor: Predictor::Travelling,
            limit_corrections: true,
        }
    }
}

/// How the LU factorisation of the Newton matrix is reused. Every setting converges each
/// step to the same tolerance and round-off; they differ only in the work it takes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Reuse {
    /// A fresh factorisation at every Newton iteration (Newton's method proper).
    Off,
    /// A factorisation kept across iterations and steps (in co-rotating vertex frames)
    /// while the corrections it gives shrink fast enough to be worth it.
    Lagged,
    /// As `Lagged`, and on a uniform ring applied under the cyclic shift by which a
    /// travelling wave has moved since it was made.
    #[default]
    Shifted,
}

/// How the start of each step's Newton iteration is predicted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Predictor {
    /// Polynomial extrapolation (order 1–5) through the last steps' values.
    Polynomial,
    /// As `Polynomial`, and on a uniform ring whose travelling waves are followed, also
    /// in the frame that moves and turns with the wave, whichever predicted better.
    #[default]
    Travelling,
}

/// Statistics of one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepInfo {
    /// Sub-steps the step was split into (1 unless the Newton iteration failed at the
    /// full step and it was halved).
    pub substeps: usize,
    /// Newton iterations (linear solves) taken, failed tries included.
    pub iterations: usize,
    /// Numeric factorisations of the Newton matrix performed.
    pub factorizations: usize,
    /// Largest relative edge-length error after the step.
    pub edge_error: f64,
    /// Relative force-balance residual of the last iterate whose forces were evaluated
    /// (the one before the last Newton correction, which is below the noise floor).
    pub force_residual: f64,
    /// The energy that flowed in the step (midpoint quadrature of the powers, second
    /// order): see [`Work`].
    pub work: Work,
}

/// Energy supplied to and taken from the rod over a time (energy).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Work {
    /// Injected by the active forces, `∫ P_active dt`.
    pub active: f64,
    /// Dissipated, `∫ 2R dt`.
    pub dissipated: f64,
    /// Done by the supports on the vertices they drive, `∫ F_support · v dt`, and by
    /// turning clamps: `∫ ∂E/∂t dt` (the conservative energies' change as the held
    /// tangents turn at fixed shape) and what they supply to the dissipative moments at
    /// their hinges (see [`crate::forces::Powers::clamp`]).
    pub supports: f64,
    /// Done by changing the conservative forces' parameters (a protocol's step or ramp
    /// of, say, bending or pressure): the energy change each change makes at fixed shape.
    pub parameters: f64,
    /// Taken by projecting the end-of-step velocities onto the constraints (with
    /// dissipation, see [`Integrator`]): of order `h³` per unit time in smooth motion,
    /// the energy of a velocity jump when a held vertex is set moving abruptly.
    #[serde(default)]
    pub projected: f64,
}

impl Work {
    /// The net energy supplied: `active − dissipated + supports + parameters − projected`.
    pub fn net(&self) -> f64 {
        self.active - self.dissipated + self.supports + self.parameters - self.projected
    }
}

impl std::ops::Add for Work {
    type Output = Work;
    fn add(self, other: Work) -> Work {
        Work {
            active: self.active + other.active,
            dissipated: self.dissipated + other.dissipated,
            supports: self.supports + other.supports,
            parameters: self.parameters + other.parameters,
            projected: self.projected + other.projected,
        }
    }
}

impl StepInfo {
    /// The statistics of `self` followed by `next` (two sub-steps as one step).
    pub fn then(self, next: StepInfo) -> StepInfo {
        StepInfo {
            substeps: self.substeps + next.substeps,
            iterations: self.iterations + next.iterations,
            factorizations: self.factorizations + next.factorizations,
            edge_error: self.edge_error.max(next.edge_error),
            force_residual: self.force_residual.max(next.force_residual),
            work: self.work + next.work,
        }
    }
}

/// Why a step failed. The rod is left at the start of the failed step.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StepError {
    /// The Newton iteration did not reach the tolerance.
    #[error(
        "the implicit step did not converge, even halved to {time_step:.3e}, in {iterations} Newton \
         iterations (edge-length error {edge_error:.3e}, force residual {force_residual:.3e}); \
         try a smaller dt"
    )]
    NotConverged {
        /// The (smallest) time step tried.
        time_step: f64,
        /// Iterations taken.
        iterations: usize,
        /// Relative edge-length error reached.
        edge_error: f64,
        /// Relative force residual reached.
        force_residual: f64,
    },
    /// Contact could not be resolved: the Newton iteration kept being cut short to keep a
    /// vertex from crossing a segment or entering an obstacle.
    #[error(
        "contact not resolved, even with the step halved to {time_step:.3e}: vertex {vertex} \
         kept being stopped short of {target} ({iterations} Newton iterations); \
         try a smaller dt, or a thicker or stiffer contact"
    )]
    ContactUnresolved {
        /// The (smallest) time step tried.
        time_step: f64,
        /// The vertex that would have crossed.
        vertex: usize,
        /// What it would have crossed.
        target: crate::forces::ContactTarget,
        /// Iterations taken.
        iterations: usize,
    },
    /// A non-finite number appeared (the state blew up).
    #[error("non-finite {quantity} (the state blew up; try a smaller dt)")]
    NonFinite {
        /// What was non-finite.
        quantity: &'static str,
    },
    /// The Newton matrix could not be factorised.
    #[error("the Newton matrix is singular: {detail}")]
    SingularMatrix {
        /// Solver message.
        detail: String,
    },
    /// The model cannot be integrated as set up.
    #[error("{0}")]
    IllPosed(String),
}
