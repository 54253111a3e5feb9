//! `flexloop`: check mechanism files, compute modal data, generate and
//! evaluate solvers.

mod bench_report;
mod choice;
mod eval;
mod generate;
mod history;
mod modal_beam;
mod plot;
mod schedule;
mod simulate;
mod state_file;
mod summary;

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
        /// Mechanism file (TOML).
        file: PathBuf,
    },
    /// Generate the solver source of a mechanism (what a build script does).
    Generate(generate::GenerateArgs),
    /// Integrate a mechanism; write its time history (CSV) and a summary.
    Simulate(Box<simulate::SimulateArgs>),
    /// One derivative evaluation at a state, printed as JSON.
    Eval(eval::EvalArgs),
    /// Print the benchmark table (times and ratios) from criterion's output.
    BenchReport(bench_report::BenchReportArgs),
    /// Compute modal data.
    Modal {
        #[command(subcommand)]
        what: ModalCommand,
    },
}

#[derive(Subcommand)]
enum ModalCommand {
    /// Modal data of a straight beam clamped at the body origin, in the
    /// format `modal_file` reads.
    Beam(Box<modal_beam::BeamArgs>),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check { file } => check(&file),
        Command::Generate(args) => generate::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Eval(args) => eval::run(&args),
        Command::BenchReport(args) => bench_report::run(&args),
        Command::Modal {
            what: ModalCommand::Beam(args),
        } => modal_beam::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("{message}");
            ExitCode::FAILURE
        }
    }
}

fn check(file: &std::path::Path) -> Result<(), String> {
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
    print!(
        "{}",
        summary::summary(&model, &plan, (&flops(true)?, &flops(false)?))
    );
    Ok(())
}
