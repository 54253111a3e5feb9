//! The generator's intermediate representation (DESIGN §4): the algorithm
//! is traced into one scalar expression graph ([`graph`]) through matrices
//! of its nodes ([`Mat`]), analysed per solver method, and lowered to Rust.
//!
//! - [`graph`]: hash-consed nodes, simplification rules, regions, names,
//!   run-time guards;
//! - [`mat`]: fixed-shape matrices of nodes with the algorithm's operators;
//! - [`linalg`]: unrolled LDLᵀ, solves and runtime LU calls;
//! - [`diff`]: forward-mode Jacobians of nodes with respect to nodes;
//! - [`redirect`]: tangents moved from coefficients to right-hand sides;
//! - [`eval`]: the interpreter (the generated code's exact numbers);
//! - [`trace`]: the tracing context.

pub mod diff;
pub mod eval;
pub mod graph;
pub mod linalg;
pub mod mat;
pub mod redirect;
pub mod trace;

pub use graph::{Field, Formulation, Graph, Id, Pass, Settings, Test};
pub use linalg::{DenseLdl, Ldl};
pub use mat::Mat;
pub use trace::{region, trace, with};
#[cfg(test)]
mod tests;
