//! The entry point of a solver binary that `flexloop` compiles for one
//! mechanism file (its compile cache): `simulate` and `eval` with the
//! command line `flexloop` was given, on the one solver compiled in.

use crate::choice::Mechanism;
use crate::solvers::Solvers;
use clap::{Parser, Subcommand};
use flexloop_runtime::Solver;
use flexloop_runtime::compiled::{Compiled, Visit};
use std::process::ExitCode;

/// The environment variable by which `flexloop` tells the solver binary
/// which solver it expects (the generated module's `DIGEST`, hex).
pub const DIGEST_VARIABLE: &str = "FLEXLOOP_SOLVER_DIGEST";

#[derive(Parser)]
#[command(name = "flexloop")]
struct ChildCli {
    #[command(subcommand)]
    command: ChildCommand,
}

#[derive(Subcommand)]
enum ChildCommand {
    Simulate(Box<crate::simulate::SimulateArgs>),
    Eval(crate::eval::EvalArgs),
}

/// Runs this process's `simulate` or `eval` command line on `compiled`,
/// whose module's `DIGEST` is `digest`.
pub fn main<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    compiled: Compiled<'_, S, NQ, NU, NC, NI, NP>,
    digest: u64,
) -> ExitCode
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let expected = std::env::var(DIGEST_VARIABLE).ok();
    if expected.as_deref() != Some(&format!("{digest:#x}")) {
        return crate::exit(Err(format!(
            "error: this is the solver of `{}` that `flexloop` compiled into its cache; it runs \
             when `flexloop simulate` or `flexloop eval` is given that mechanism file\n  \
             = help: run `flexloop simulate FILE` instead",
            compiled.name
        )
        .into()));
    }
    let one = One(compiled);
    crate::exit(match ChildCli::parse().command {
        ChildCommand::Simulate(args) => crate::simulate::run(&args, &one),
        ChildCommand::Eval(args) => crate::eval::run(&args, &one),
    })
}

/// The one compiled solver, which `flexloop` chose by the file's digest.
struct One<'a, S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    Compiled<'a, S, NQ, NU, NC, NI, NP>,
);

impl<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize> Solvers
    for One<'_, S, NQ, NU, NC, NI, NP>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    const ORIGIN: &'static str = "compiled for this file, from the cache";

    fn find<V: Visit>(&self, _: &Mechanism, visitor: V) -> Result<V::Output, V> {
        Ok(visitor.visit(self.0))
    }

    fn run_elsewhere(&self, mechanism: &Mechanism) -> crate::Outcome {
        Err(format!(
            "internal error: the compiled solver of `{}` was not used; please report it",
            mechanism.model.name
        )
        .into())
    }
}
