//! Running the `flexloop` binary as a user runs it, from the repository root.
// Each test binary compiles this module and uses a part of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

pub fn flexloop(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flexloop"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap()
}

/// `name` in a temporary folder of this test process (`group` keeps the
/// test files apart).
pub fn temp(group: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flexloop-{group}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}
