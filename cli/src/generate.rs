//! `flexloop generate`: the solver source of a mechanism, to a file or stdout.

use flexloop_codegen::{Formulation, Options, Report};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct GenerateArgs {
    /// Mechanism file (TOML).
    file: PathBuf,
    /// Write the source here instead of stdout.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Ablation: emit every block dense, without skipping zeros or folding
    /// constants (same numbers, more operations).
    #[arg(long)]
    dense: bool,
    /// Eliminate the modes of bodies with flexible children by dense loop
    /// kernels: faster to compile, slower to run.
    #[arg(long)]
    compact: bool,
    /// Also emit the directional derivative of the dynamics (exact, forward
    /// mode), from which `Solver::jacobian` assembles the Jacobian: about
    /// three times the code.
    #[arg(long, conflicts_with = "compact")]
    jacobian: bool,
    /// The formulation of the equations of motion: the O(n) recursive
    /// algorithm in efficient variables; the standard dense one (paper
    /// Eq. 117: mass matrix, Cholesky, Lagrange multipliers); or the
    /// recursive one in customary variables (relative rates, modal q̇): the
    /// benchmarks' baselines.
    #[arg(long, value_enum, default_value_t = FormulationArg::Recursive)]
    formulation: FormulationArg,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum FormulationArg {
    Recursive,
    Standard,
    Customary,
}

pub fn run(args: &GenerateArgs) -> crate::Outcome {
    if let Some(path) = args
        .output
        .as_deref()
        .filter(|p| crate::output::same_file(p, &args.file))
    {
        return Err(format!(
            "error: -o {} is the mechanism file itself\n  = help: write the solver to a `.rs` file",
            path.display()
        )
        .into());
    }
    let model = flexloop_model::load(&args.file).map_err(|e| e.to_string())?;
    let options = Options {
        specialize: !args.dense,
        compact: args.compact,
        jacobian: args.jacobian,
        formulation: match args.formulation {
            FormulationArg::Recursive => Formulation::Recursive,
            FormulationArg::Standard => Formulation::Standard,
            FormulationArg::Customary => Formulation::RecursiveCustomary,
        },
    };
    let generated = flexloop_codegen::generate(&model, &options).map_err(|e| e.to_string())?;
    match &args.output {
        Some(path) => crate::output::write_atomic(path, generated.source.as_bytes())?,
        None => crate::output::print(&generated.source)?,
    }
    eprint!("{}", describe(&generated.report));
    Ok(())
}

/// The report as a few lines for the terminal.
pub fn describe(r: &Report) -> String {
    let mut s = format!(
        "solver `{}`: NQ = {}, NU = {}, NC = {}, NI = {}, NP = {}\n",
        r.name, r.coordinates, r.speeds, r.constraint_rows, r.inputs, r.prescribed
    );
    s.push_str(&format!(
        "  {} floating-point operations per derivatives call; {} graph nodes, {} statements\n",
        r.derivative_flops, r.nodes, r.statements
    ));
    for (pass, flops) in &r.passes {
        s.push_str(&format!("  {pass:<20} {flops:>8} flops\n"));
    }
    for (method, flops) in r.methods.iter().skip(1) {
        s.push_str(&format!("  method {method:<20} {flops:>8} flops\n"));
    }
    if let Some(f) = r.initial_failure {
        s.push_str(&format!(
            "  warning: at the initial state the solver fails: {f}\n"
        ));
    }
    s
}
