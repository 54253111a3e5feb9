//! Solvers generated from `mechanisms/*.toml` by a build script (issue #5).
#![no_std]
#![forbid(unsafe_code)]
