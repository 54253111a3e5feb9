//! Solvers generated from the bundled `mechanisms/*.toml` by this crate's
//! build script: `flexloop_generated::four_bar::Solver` and so on. Each
//! module also holds its sizes (`NQ`, `NU`, …), slot names and initial state.
#![no_std]
#![forbid(unsafe_code)]

flexloop_runtime::include_solver!("pendulum");
flexloop_runtime::include_solver!("double_pendulum");
flexloop_runtime::include_solver!("four_bar");
flexloop_runtime::include_solver!("slider_crank");
flexloop_runtime::include_solver!("flexible_arm");
flexloop_runtime::include_solver!("satellite_boom");
