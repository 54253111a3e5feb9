//! The property test of the code generator: the build script generates
//! `FLEXLOOP_RANDOM_MECHANISMS` (default 40) seeded random mechanisms
//! (`flexloop-testkit`) and compiles a solver for each; `tests/random.rs`
//! compares every one with the reference formulation. Long mode:
//! `FLEXLOOP_RANDOM_MECHANISMS=200 cargo test -p flexloop-random`.
#![no_std]
