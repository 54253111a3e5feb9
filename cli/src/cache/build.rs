//! Compiling a cached solver project with cargo, and installing its binary.

use super::project::Project;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Builds `project` in release into the shared `target` directory (its
/// output to `build.log` in the project) and installs the binary.
pub fn build(project: &Project<'_>, target: &Path) -> Result<(), String> {
    let name = project.name();
    let log_path = project.dir.join("build.log");
    let log = std::fs::File::create(&log_path)
        .map_err(|e| format!("error: cannot create {}: {e}", log_path.display()))?;
    let log_err = log
        .try_clone()
        .map_err(|e| format!("error: cannot write {}: {e}", log_path.display()))?;
    eprintln!(
        "compiling the solver of `{name}` (first run only; build log: {})",
        log_path.display()
    );
    let spinner = ProgressBar::new_spinner()
        .with_style(
            ProgressStyle::with_template("{spinner} compiling the solver of `{msg}`… {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        )
        .with_message(name.to_owned());
    spinner.enable_steady_tick(Duration::from_millis(200));
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let start = Instant::now();
    let status = Command::new(&cargo)
        .args(["build", "--release", "--bin", &project.package])
        .arg("--manifest-path")
        .arg(project.dir.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(target)
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(log_err)
        .status();
    spinner.finish_and_clear();
    let status = status.map_err(|e| {
        format!(
            "error: compiling the solver of `{name}` needs cargo, and `{}` did not start: {e}\n  \
             = help: install Rust (https://rustup.rs), or set CARGO to cargo's path; `flexloop \
             eval --solver reference` needs no compiler",
            cargo.to_string_lossy()
        )
    })?;
    if !status.success() {
        let text = std::fs::read_to_string(&log_path).unwrap_or_default();
        let tail: Vec<&str> = text.lines().rev().take(12).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        return Err(format!(
            "error: compiling the solver of `{name}` failed ({status})\n  = note: the build log \
             is {}; it ends:\n{}",
            log_path.display(),
            tail.join("\n")
        ));
    }
    eprintln!("compiled in {:.1} s", start.elapsed().as_secs_f64());
    install(project, target)
}

/// Copies the built binary into `bin/` under a temporary name and renames
/// it into place (its existence marks the solver as built).
fn install(project: &Project<'_>, target: &Path) -> Result<(), String> {
    let exe = format!("{}{}", project.package, std::env::consts::EXE_SUFFIX);
    let built = target.join("release").join(&exe);
    let installed = project.installed_binary();
    let temporary = installed.with_extension(format!("tmp-{}", std::process::id()));
    let fail = |e: std::io::Error| format!("error: cannot install {}: {e}", installed.display());
    if let Some(dir) = installed.parent() {
        std::fs::create_dir_all(dir).map_err(fail)?;
    }
    std::fs::copy(&built, &temporary).map_err(fail)?;
    std::fs::rename(&temporary, installed).map_err(fail)
}
