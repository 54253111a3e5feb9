//! flexloop runtime: what a user embeds next to a generated solver.
//!
//! `#![no_std]` (the `std` feature adds the simulation [`driver`]),
//! allocation-free and panic-free:
//! - [`Solver`]: the interface every generated solver implements (and the
//!   reference solver through an adapter), with compile-time sizes;
//! - [`integrate`]: RK4 fixed steps, and Kutta–Merson 4(5) (the paper's)
//!   and Dormand–Prince 5(4) adaptive steps with error control;
//! - [`projection`]: Newton projection onto the loop-closure constraints,
//!   velocity projection, and assembly of consistent initial states.
//!
//! Quaternion coordinates are renormalized after every step and every
//! projection iterate.
#![no_std]
#![forbid(unsafe_code)]

#[cfg(feature = "std")]
extern crate std;

#[cfg(feature = "std")]
pub mod driver;
pub mod integrate;
pub mod linalg;
pub mod projection;
pub mod solver;
mod state;
pub mod tableau;

pub use integrate::{Adaptive, AdaptiveOptions, Embedded, Stats, StepError, fixed_step};
pub use projection::{
    NewtonOptions, NewtonReport, Weighting, assemble, project_positions, project_velocities,
};
pub use solver::{Constraints, Derivatives, Inputs, Solver, SolverError};
pub use state::State;
pub use tableau::{DORMAND_PRINCE, KUTTA_MERSON, RK4, Tableau};
