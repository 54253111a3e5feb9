//! Where the compile cache lives, and the flexloop source its solver
//! projects depend on.

use std::path::PathBuf;

/// The environment variable that moves the cache (`--cache` overrides it).
const CACHE_VARIABLE: &str = "FLEXLOOP_CACHE";
/// The environment variable that points the cache at another flexloop
/// source tree than the one this executable was built from.
const SOURCE_VARIABLE: &str = "FLEXLOOP_SOURCE";

/// `$FLEXLOOP_CACHE`, else the platform's user cache directory
/// (`$XDG_CACHE_HOME` or `~/.cache` on Linux, `~/Library/Caches` on macOS,
/// `%LOCALAPPDATA%` on Windows) with `flexloop` appended.
pub fn default_dir() -> Result<PathBuf, String> {
    let var = |name: &str| {
        std::env::var_os(name)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    if let Some(dir) = var(CACHE_VARIABLE) {
        return Ok(dir);
    }
    let base = if cfg!(windows) {
        var("LOCALAPPDATA")
    } else if cfg!(target_os = "macos") {
        var("HOME").map(|h| h.join("Library/Caches"))
    } else {
        var("XDG_CACHE_HOME").or_else(|| var("HOME").map(|h| h.join(".cache")))
    };
    base.map(|b| b.join("flexloop")).ok_or_else(|| {
        format!(
            "error: no cache directory for compiling the solver (no home directory found)\n  \
             = help: pass --cache DIR or set {CACHE_VARIABLE}"
        )
    })
}

/// The flexloop source tree (`$FLEXLOOP_SOURCE`, else the one this
/// executable was built from), checked to hold the crates a solver needs.
pub fn source() -> Result<PathBuf, String> {
    let built_from = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let root = std::env::var_os(SOURCE_VARIABLE).map_or(built_from, PathBuf::from);
    let has = |crate_dir: &str| root.join(crate_dir).join("Cargo.toml").is_file();
    if !(has("runtime") && has("cli")) {
        return Err(format!(
            "error: compiling the solver needs the flexloop source this program was built from, \
             and {} holds none (no runtime/Cargo.toml and cli/Cargo.toml)\n  \
             = help: set {SOURCE_VARIABLE} to a checkout of flexloop {}",
            root.display(),
            env!("CARGO_PKG_VERSION")
        ));
    }
    root.canonicalize()
        .map_err(|e| format!("error: cannot resolve {}: {e}", root.display()))
}
