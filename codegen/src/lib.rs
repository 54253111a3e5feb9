//! flexloop code generator: validated model → unrolled Rust source of the
//! recursive algorithm in efficient variables (DESIGN §1, §4).
#![forbid(unsafe_code)]

pub mod algorithm;
pub mod emit;
pub mod eval;
