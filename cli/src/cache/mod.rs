//! The compile cache: the solver of a mechanism file that is not bundled is
//! generated, compiled once into a small cargo project under the cache
//! directory (one shared target directory, release profile), and run as a
//! child process with this process's command line, streaming the same CSV,
//! plot and summary. A second run of the same file finds the binary and
//! starts at once.
//!
//! Binaries are keyed by the file's solver digest and by this `flexloop`
//! executable (a rebuilt `flexloop` compiles again, against its own
//! runtime). Concurrent runs are safe: every file is written under a
//! temporary name and renamed into place, cargo locks the target directory,
//! and a binary is installed by a rename too.

mod build;
mod location;
mod project;

use crate::child::DIGEST_VARIABLE;
use flexloop_codegen::Generated;
use std::path::PathBuf;
use std::process::Command;

/// An opened cache directory and the flexloop source its solvers build
/// against.
pub struct Cache {
    dir: PathBuf,
    source: PathBuf,
}

impl Cache {
    /// The cache at `dir`, else at `$FLEXLOOP_CACHE`, else in the user's
    /// cache directory.
    pub fn open(dir: Option<&std::path::Path>) -> Result<Self, String> {
        let dir = match dir {
            Some(dir) => dir.to_owned(),
            None => location::default_dir()?,
        };
        Ok(Cache {
            dir,
            source: location::source()?,
        })
    }

    /// Runs this process's command line on the solver `generated` (of
    /// mechanism `name`), compiling it first if it is not in the cache.
    pub fn run(&self, name: &str, generated: &Generated) -> crate::Outcome {
        let project = project::Project::new(&self.dir, &self.source, name, generated);
        let binary = project.installed_binary();
        if !binary.exists() {
            project.write(&self.source)?;
            build::build(&project, &self.dir.join("target"))?;
        }
        let status = Command::new(binary)
            .args(std::env::args_os().skip(1))
            .env(DIGEST_VARIABLE, format!("{:#x}", generated.digest))
            .status()
            .map_err(|e| format!("error: cannot run the compiled solver {}: {e}", binary.display()))?;
        match status.code() {
            Some(0) => Ok(()),
            // The solver binary has printed its error (or found its output closed).
            Some(code) => Err(crate::output::Failure::Status(u8::try_from(code).unwrap_or(1))),
            None => Err(format!(
                "error: the compiled solver of `{name}` ({}) was stopped: {status}",
                binary.display()
            )
            .into()),
        }
    }
}
