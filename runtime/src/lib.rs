//! flexloop runtime: what a user embeds next to a generated solver.
//!
//! `#![no_std]`, allocation-free and panic-free. The solver trait, the
//! integrators and the Newton loop-closure projection land here (issue #4);
//! until then the crate only fixes the `no_std` contract that CI builds.
#![no_std]
#![forbid(unsafe_code)]
