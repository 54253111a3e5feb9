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
    if args
        .output
        .as_deref()
        .is_some_and(|out| same_file(out, &args.file))
    {
        return Err(format!(
            "error: the output {} is the URDF file itself",
            args.file.display()
        )
        .into());
    }
    let src = Source::read(&args.file).map_err(|d| d.to_string())?;
    // Checked as a mechanism file too: its errors (an inertia that is not
    // positive definite, say) are the URDF's, reported now.
    let (_, imported) = flexloop_model::load_urdf(&src).map_err(|e| e.to_string())?;
    for note in &imported.notes {
        eprintln!("note: {note}");
    }
    match &args.output {
        Some(out) => {
            write_atomic(out, imported.toml.as_bytes())?;
            eprintln!("wrote {}", out.display());
            Ok(())
        }
        None => print(&imported.toml),
    }
}
