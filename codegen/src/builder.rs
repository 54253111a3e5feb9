//! The build-script interface: mechanism file in, solver source in
//! `OUT_DIR`, for `flexloop_runtime::include_solver!`.
//!
//! In `build.rs`'s `main`:
//! ```no_run
//! flexloop_codegen::mechanism("mechanisms/arm.toml").build();
//! ```
//! and in the crate: `flexloop_runtime::include_solver!("arm");`, which
//! makes `arm::Solver` available.

use crate::render::{GenerateError, Options, Report, generate};
use flexloop_model::{BodySource, Diagnostics, Model};
use std::path::{Path, PathBuf};

/// Generates one mechanism's solver:
/// `Builder::new().mechanism(path).out_dir(dir).generate()`, or
/// [`mechanism`]`(path).build()` in a build script.
#[derive(Debug, Clone, Default)]
pub struct Builder {
    mechanism: PathBuf,
    out_dir: Option<PathBuf>,
    module: Option<String>,
    options: Options,
}

/// Starts a build of the solver of the mechanism file at `path`.
pub fn mechanism(path: impl Into<PathBuf>) -> Builder {
    Builder::new().mechanism(path)
}

/// What [`Builder::generate`] wrote.
#[derive(Debug, Clone)]
pub struct Output {
    /// The source file (`<out_dir>/<module>.rs`).
    pub path: PathBuf,
    /// Files the solver depends on: the mechanism and its modal files.
    pub inputs: Vec<PathBuf>,
    /// False when the file already held this source and was left alone.
    pub written: bool,
    pub report: Report,
}

/// Why a build failed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// The mechanism file has errors (each with file, line and column).
    #[error("{0}")]
    Model(Diagnostics),
    #[error(transparent)]
    Generate(#[from] GenerateError),
    #[error("error: {what} `{}`: {source}", path.display())]
    Io {
        what: &'static str,
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(
        "error: module name `{0}` is not a Rust identifier: use letters, digits and `_`, and not a keyword"
    )]
    ModuleName(String),
    #[error("error: no output folder: set `OUT_DIR` (cargo does for build scripts) or call `out_dir`")]
    NoOutDir,
}

impl Builder {
    pub fn new() -> Self {
        Builder::default()
    }

    /// The mechanism file (TOML) to generate the solver of.
    pub fn mechanism(mut self, path: impl Into<PathBuf>) -> Self {
        self.mechanism = path.into();
        self
    }

    /// Writes into `dir` instead of `$OUT_DIR`.
    pub fn out_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.out_dir = Some(dir.into());
        self
    }

    /// Names the module (and the file) instead of the mechanism's name.
    pub fn module(mut self, name: impl Into<String>) -> Self {
        self.module = Some(name.into());
        self
    }

    /// Whether to exploit known structure (default: yes). `false` is the
    /// ablation build: zero blocks of spherical and Hooke joints and of
    /// every other constant are computed like any other, with the same
    /// results and more operations.
    pub fn skip_zero_blocks(mut self, on: bool) -> Self {
        self.options.specialize = on;
        self
    }

    /// Dense loop kernels for large modal eliminations: faster to compile,
    /// slower to run (see [`Options::compact`]).
    pub fn compact(mut self, on: bool) -> Self {
        self.options.compact = on;
        self
    }

    /// Also emit `Solver::directional_derivatives`, the exact derivatives
    /// of the dynamics along four directions at once, so that
    /// `Solver::jacobian` returns the Jacobian (see [`Options::jacobian`]).
    pub fn jacobian(mut self, on: bool) -> Self {
        self.options.jacobian = on;
        self
    }

    /// The formulation of the equations of motion (default: the recursive
    /// algorithm in efficient variables; [`Formulation::Standard`] and
    /// [`Formulation::RecursiveCustomary`] are the baselines).
    pub fn formulation(mut self, formulation: crate::ir::Formulation) -> Self {
        self.options.formulation = formulation;
        self
    }

    /// Loads, generates and writes the solver; the file is rewritten only
    /// when its content changes, so dependent crates do not rebuild for
    /// nothing.
    pub fn generate(&self) -> Result<Output, BuildError> {
        let mut model = flexloop_model::load(&self.mechanism).map_err(BuildError::Model)?;
        if let Some(m) = &self.module {
            if !flexloop_model::is_identifier(m) || flexloop_model::is_keyword(m) {
                return Err(BuildError::ModuleName(m.clone()));
            }
            model.name = m.clone();
        }
        let generated = generate(&model, &self.options)?;
        let dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or(BuildError::NoOutDir)?,
        };
        std::fs::create_dir_all(&dir).map_err(|source| BuildError::Io {
            what: "cannot create folder",
            path: dir.clone(),
            source,
        })?;
        let path = dir.join(format!("{}.rs", model.name));
        let written = write_if_changed(&path, &generated.source)?;
        Ok(Output {
            path,
            inputs: inputs(&self.mechanism, &model),
            written,
            report: generated.report,
        })
    }

    /// For build scripts: [`Self::generate`], telling cargo to rerun when
    /// the mechanism or a modal file changes; on error, prints it and exits
    /// (cargo shows the message and fails the build).
    pub fn build(&self) -> Output {
        println!("cargo::rerun-if-changed={}", self.mechanism.display());
        match self.generate() {
            Ok(out) => {
                for f in out.inputs.iter().skip(1) {
                    println!("cargo::rerun-if-changed={}", f.display());
                }
                out
            }
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        }
    }
}

/// The mechanism file, then its modal files.
fn inputs(mechanism: &Path, model: &Model) -> Vec<PathBuf> {
    let mut files = vec![mechanism.to_path_buf()];
    for b in &model.bodies {
        if let BodySource::Modal { file: Some(f) } = &b.source
            && !files.contains(f)
        {
            files.push(f.clone());
        }
    }
    files
}

fn write_if_changed(path: &Path, source: &str) -> Result<bool, BuildError> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == source) {
        return Ok(false);
    }
    std::fs::write(path, source).map_err(|source| BuildError::Io {
        what: "cannot write",
        path: path.to_path_buf(),
        source,
    })?;
    Ok(true)
}
