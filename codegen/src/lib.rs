//! flexloop code generator: validated model → specialized Rust source of
//! the recursive algorithm in efficient variables (DESIGN §1, §4), in three
//! stages: the algorithm is traced into a scalar graph ([`ir`],
//! [`algorithm`]), analysed per solver method ([`analyse`]) and lowered to
//! Rust ([`lower`], [`render`]).
#![forbid(unsafe_code)]

pub mod algorithm;
pub mod analyse;
pub mod builder;
pub mod eval;
pub mod ir;
pub mod lower;
pub mod render;

pub use builder::{BuildError, Builder, Output, mechanism};
pub use ir::Formulation;
pub use render::{GenerateError, Generated, Options, Report, generate, generate_source, report_only};
