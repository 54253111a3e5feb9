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

/// `flexloop_testkit::check::compare_in` of a compiled solver of `file`
/// at 30 random states, panicking with the failure; prints the worst error
/// under `label`.
pub fn compare_labelled<
    S,
    const NQ: usize,
    const NU: usize,
    const NC: usize,
    const NI: usize,
    const NP: usize,
>(
    file: &str,
    solver: &S,
    coordinates: &[&str],
    (label, seed, speeds): (&str, u64, flexloop_testkit::check::Speeds),
) where
    S: flexloop_runtime::Solver<NQ, NU, NC, NI, NP>,
{
    let worst =
        flexloop_testkit::check::compare_in(&root().join(file), solver, coordinates, 30, seed, speeds)
            .unwrap_or_else(|m| panic!("{m}"));
    eprintln!("{file} ({label}): worst relative error {worst:e} over 30 states");
}
