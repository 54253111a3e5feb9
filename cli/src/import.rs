//! `flexloop import urdf`: a URDF robot description as a mechanism file.

use crate::output::{print, same_file, write_atomic};
use clap::Args;
use flexloop_model::Source;
use std::path::PathBuf;

#[derive(Args)]
pub struct UrdfArgs {
    /// URDF file.
    file: PathBuf,
    /// Mechanism file to write (default: standard output).
    #[arg(short, long)]
    output: Option<PathBuf>,
}

pub fn run(args: &UrdfArgs) -> crate::Outcome {
    let src = Source::read(&args.file).map_err(|d| d.to_string())?;
    let imported = flexloop_model::urdf::import(&src).map_err(|e| e.to_string())?;
    // The result must load: its own errors (an inertia that is not
    // positive definite, say) are the URDF's, reported now.
    if let Err(e) = flexloop_model::load(&args.file) {
        return Err(e.to_string().into());
    }
    for note in &imported.notes {
        eprintln!("note: {note}");
    }
    match &args.output {
        Some(out) if same_file(out, &args.file) => {
            Err(format!("error: the output {} is the URDF file itself", out.display()).into())
        }
        Some(out) => {
            write_atomic(out, imported.toml.as_bytes())?;
            eprintln!("wrote {}", out.display());
            Ok(())
        }
        None => print(&imported.toml),
    }
}
