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
#[cfg(feature = "check")]
pub mod differences;
mod generate;
pub mod mutate;
#[cfg(feature = "check")]
pub mod pinocchio;
mod rng;
mod text;

pub use generate::random_mechanism;
pub use rng::Rng;

/// Half-range of random modal coordinates (mass-normalized modes): small
/// deflections, slopes of a few hundredths of a radian. The beams' axial
/// shortening (geometric stiffness) is a second-order theory whose mass
/// matrix loses definiteness near slopes of 0.3 rad, which 0.02 reached in
/// the higher modes of a light beam.
pub const MODAL: f64 = 0.005;
