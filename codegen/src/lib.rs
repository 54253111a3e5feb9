//! flexloop code generator: validated model → unrolled Rust source of the
//! recursive algorithm in efficient variables (DESIGN §1, §4).
#![forbid(unsafe_code)]

pub mod algorithm;
pub mod builder;
pub mod emit;
pub mod eval;
pub mod render;

pub use builder::{BuildError, Builder, Output, mechanism};
pub use render::{GenerateError, Generated, Options, Report, generate, generate_source, report_only};
