//! Holonomic constraints: inextensible edges, and the boundary conditions of open
//! filaments.
//!
//! Each edge carries `g_k(x) = (|e_k|² − ℓ⁰_k²) / (2 ℓ⁰_k)`, which equals `ℓ_k − ℓ⁰_k`
//! to first order, with gradient `∂g_k/∂x_{k+1} = −∂g_k/∂x_k = e_k / ℓ⁰_k` and constant
//! Hessian `(1/ℓ⁰_k) [[I, −I], [−I, I]]`. The multipliers of these constraints are the
//! discrete line tension.
//!
//! Boundary conditions act inside the solves, never as an overwrite afterwards: a fixed
//! vertex has its velocity prescribed (its rows of the Newton system are identity rows,
//! equivalently zero inverse mass), and an edge whose two vertices are both fixed is
//! kept by the prescribed motion itself and is not a constraint.

mod boundary;
mod edges;
mod motion;
mod tridiagonal;

pub use boundary::{Boundary, EndCondition, EndSupport, Support};
pub use edges::{EdgeLengths, InverseMass, ProjectionScratch};
pub use motion::{Motion, Path};
pub use tridiagonal::solve_tridiagonal;
