//! The full `flexloop` command: every subcommand, with the bundled solvers
//! and the compile cache behind `simulate` and `eval`.

use crate::installed::Installed;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "flexloop",
    version,
    about = "Specialized O(n) solvers for flexible multibody mechanisms with loops"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a mechanism file and print its summary (or every error in it).
    Check {
        /// Mechanism file (TOML, or URDF by its `.urdf` extension).
        file: PathBuf,
    },
    /// Generate the solver source of a mechanism (what a build script does).
    Generate(crate::generate::GenerateArgs),
    /// Integrate a mechanism; write its time history (CSV) and a summary.
    Simulate(Box<crate::simulate::SimulateArgs>),
    /// One derivative evaluation at a state, printed as JSON.
    Eval(crate::eval::EvalArgs),
    /// The dynamics linearized about a state: its modes (frequency,
    /// damping ratio, dominant coordinates), and A, B as JSON.
    Linearize(crate::linearize::LinearizeArgs),
    /// Print the benchmark table (times and ratios) from criterion's output.
    BenchReport(crate::bench_report::BenchReportArgs),
    /// Convert a robot description into a mechanism file.
    Import {
        #[command(subcommand)]
        what: ImportCommand,
    },
    /// Compute modal data.
    Modal {
        #[command(subcommand)]
        what: ModalCommand,
    },
}

#[derive(Subcommand)]
enum ImportCommand {
    /// A URDF file (links, joints, inertials; visuals and collisions are
    /// ignored). `check`, `simulate`, `eval` and `generate` also read a
    /// `.urdf` file directly, through the same conversion.
    Urdf(crate::import::UrdfArgs),
}

#[derive(Subcommand)]
enum ModalCommand {
    /// Modal data of a straight beam clamped at the body origin, in the
    /// format `modal_file` reads.
    Beam(Box<crate::modal_beam::BeamArgs>),
}

/// Runs the command line of this process.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check { file } => check(&file),
        Command::Generate(args) => crate::generate::run(&args),
        Command::Simulate(args) => crate::simulate::run(&args, &Installed::new(&args.cache)),
        Command::Eval(args) => crate::eval::run(&args, &Installed::new(&args.cache)),
        Command::Linearize(args) => crate::linearize::run(&args),
        Command::BenchReport(args) => crate::bench_report::run(&args),
        Command::Import {
            what: ImportCommand::Urdf(args),
        } => crate::import::run(&args),
        Command::Modal {
            what: ModalCommand::Beam(args),
        } => crate::modal_beam::run(&args),
    };
    crate::exit(result)
}

fn check(file: &std::path::Path) -> crate::Outcome {
    let model = flexloop_model::load(file).map_err(|e| e.to_string())?;
    let plan = flexloop_model::Plan::new(&model);
    let flops = |specialize| {
        flexloop_codegen::report_only(
            &model,
            &flexloop_codegen::Options {
                specialize,
                ..Default::default()
            },
        )
        .map_err(|e| e.to_string())
    };
    let fast = flops(true)?;
    let dense = flops(false)?;
    let reference = flexloop_reference::Reference::new(model.clone());
    let rank = match reference.constraints(&reference.initial_state().q) {
        Ok((a, p)) => crate::redundancy::report(&model, &plan, &a, &p, "the initial state"),
        Err(e) => format!(
            "note: the constraint rank is unknown: A_c cannot be evaluated at the initial state ({e})\n"
        ),
    };
    let rank = rank + &crate::still_children::notes(&model, &plan, &reference);
    crate::output::print(&crate::summary::summary(&model, &plan, (&fast, &dense), &rank))
}
