//! The cargo project of one cached solver: the generated module and a
//! `main` that hands it to [`crate::child::main`].

use crate::output::write_atomic;
use flexloop_codegen::Generated;
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};

pub struct Project<'a> {
    /// `<cache>/solvers/<package>`.
    pub dir: PathBuf,
    /// Package and binary name: `<mechanism>-<key>`.
    pub package: String,
    /// Where the built binary is installed: `<cache>/bin/<package>`.
    binary: PathBuf,
    name: &'a str,
    generated: &'a Generated,
}

impl<'a> Project<'a> {
    pub fn new(cache: &Path, source: &Path, name: &'a str, generated: &'a Generated) -> Self {
        let package = format!("{name}-{:016x}", key(generated.digest, source));
        Project {
            dir: cache.join("solvers").join(&package),
            binary: cache
                .join("bin")
                .join(format!("{package}{}", std::env::consts::EXE_SUFFIX)),
            package,
            name,
            generated,
        }
    }

    pub fn installed_binary(&self) -> &Path {
        &self.binary
    }

    /// The mechanism's name, for messages.
    pub fn name(&self) -> &str {
        self.name
    }

    /// Writes the project (each file under a temporary name, then renamed:
    /// a concurrent run writing the same project never sees half a file).
    pub fn write(&self, source: &Path) -> Result<(), String> {
        let path = |p: &str| toml::Value::String(source.join(p).to_string_lossy().into_owned());
        let (name, package) = (self.name, &self.package);
        let manifest = format!(
            "# The solver of `{name}`, generated and compiled by `flexloop` (its compile cache).\n\
             [package]\nname = \"{package}\"\nversion = \"0.0.0\"\nedition = \"2024\"\npublish = false\n\n\
             [dependencies]\n\
             flexloop = {{ path = {}, default-features = false }}\n\
             flexloop-runtime = {{ path = {}, features = [\"std\"] }}\n\n\
             # A project of its own, not a member of a workspace above the cache.\n[workspace]\n",
            path("cli"),
            path("runtime"),
        );
        let main = format!(
            "//! The solver of `{name}`, compiled by `flexloop` for `simulate` and `eval`.\n\n\
             include!(\"solver.rs\");\n\n\
             fn main() -> std::process::ExitCode {{\n    \
             flexloop::child::main(flexloop_runtime::compiled!({name}, \"{name}\"), {name}::DIGEST)\n}}\n"
        );
        write_atomic(&self.dir.join("Cargo.toml"), manifest.as_bytes())?;
        write_atomic(&self.dir.join("src/main.rs"), main.as_bytes())?;
        write_atomic(&self.dir.join("src/solver.rs"), self.generated.source.as_bytes())?;
        // The versions this flexloop was built with: no resolution, no
        // index download, the crates already in cargo's cache.
        if let Ok(lock) = std::fs::read(source.join("Cargo.lock")) {
            write_atomic(&self.dir.join("Cargo.lock"), &lock)?;
        }
        Ok(())
    }
}

/// The cache key of a solver: its digest, the source it builds against,
/// and this executable (its version, size and modification time), so that
/// a rebuilt `flexloop` never runs a solver compiled against another
/// runtime.
fn key(digest: u64, source: &Path) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    digest.hash(&mut h);
    source.hash(&mut h);
    env!("CARGO_PKG_VERSION").hash(&mut h);
    if let Some(meta) = std::env::current_exe().ok().and_then(|exe| exe.metadata().ok()) {
        meta.len().hash(&mut h);
        meta.modified().ok().hash(&mut h);
    }
    h.finish()
}
