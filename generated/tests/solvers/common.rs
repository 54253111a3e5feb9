//! Shared by the tests of compiled solvers.

use flexloop_reference::FixedSize;
use std::path::{Path, PathBuf};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The reference solver of `file` (relative to the repository root).
pub fn reference<const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    file: &str,
) -> FixedSize<NQ, NU, NC, NI, NP> {
    flexloop_testkit::check::reference(&root().join(file))
}
