//! Seeded random mechanisms for property tests: random trees of 1–10
//! bodies with every joint kind, rigid and flexible (0–6 beam modes),
//! random axes, offsets and rotations, 0–3 loops of every loop kind, joint
//! and point springs, loads, actuators and prescribed dofs.
//!
//! [`random_mechanism`] returns mechanism-file text (TOML), so a failing
//! case can be saved, checked and generated like any user file. The same
//! seed gives the same text on every machine. With the `check` feature,
//! [`check`] compares a compiled solver with the reference.
#![forbid(unsafe_code)]

#[cfg(feature = "check")]
pub mod check;
mod generate;
mod rng;
mod text;

pub use generate::random_mechanism;
pub use rng::Rng;
