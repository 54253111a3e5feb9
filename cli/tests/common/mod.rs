//! Running the `flexloop` binary as a user runs it, from the repository root.
// Each test binary compiles this module and uses a part of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

pub fn flexloop(args: &[&str]) -> Output {
    command().args(args).output().unwrap()
}

/// The `flexloop` command, run from the repository root, with the compile
/// cache every CLI test shares (under cargo's target directory, so a test
/// run never writes to the user's cache).
pub fn command() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_flexloop"));
    c.current_dir(root()).env("FLEXLOOP_CACHE", cache());
    // The cache's release builds unoptimized: the tests check what is
    // built and run, not its speed, and the first build (the runtime,
    // reference, plotting and argument crates) takes half the time.
    c.env("CARGO_PROFILE_RELEASE_OPT_LEVEL", "0");
    // The cache builds the CLI library without its `bundled` feature, the
    // only build of that configuration: denying warnings makes the tests
    // fail on code that is dead or unused only there (the workspace clippy
    // lints everything else the library holds).
    c.env("RUSTFLAGS", "-D warnings");
    c
}

/// The compile cache of the CLI tests.
pub fn cache() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("solver-cache")
}

/// `name` in a temporary folder of this test process (`group` keeps the
/// test files apart).
pub fn temp(group: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flexloop-{group}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}
