//! flexloop code generator: validated model → unrolled Rust source of the
//! recursive algorithm (DESIGN §1, §4). The emitters land with issue #5; the
//! crate exists now so that the workspace layout of DESIGN §1 is in place.
#![forbid(unsafe_code)]
