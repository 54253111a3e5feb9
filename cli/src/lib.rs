//! The `flexloop` command as a library. With the default feature `bundled`
//! it is the whole command ([`main`]); without it, what the solver binary
//! that `flexloop` compiles for a user's mechanism file needs to run
//! `simulate` and `eval` on that one solver ([`child`]).

pub mod child;
mod choice;
mod eval;
mod history;
mod interrupt;
mod output;
pub mod plot;
mod schedule;
mod simulate;
mod solvers;
mod state_file;

#[cfg(feature = "bundled")]
mod bench_report;
#[cfg(feature = "bundled")]
mod cache;
#[cfg(feature = "bundled")]
mod command;
#[cfg(feature = "bundled")]
mod generate;
#[cfg(feature = "bundled")]
mod import;
#[cfg(feature = "bundled")]
mod installed;
#[cfg(feature = "bundled")]
mod linearize;
#[cfg(feature = "bundled")]
mod modal_beam;
#[cfg(feature = "bundled")]
mod redundancy;
#[cfg(feature = "bundled")]
mod still_children;
#[cfg(feature = "bundled")]
mod summary;

#[cfg(feature = "bundled")]
pub use command::main;

/// How a command ended.
type Outcome = Result<(), output::Failure>;

/// The exit code of a command, after printing its error.
fn exit(outcome: Outcome) -> std::process::ExitCode {
    match outcome {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(output::Failure::Message(message)) => {
            eprintln!("{message}");
            std::process::ExitCode::FAILURE
        }
        Err(output::Failure::Status(code)) => std::process::ExitCode::from(code),
    }
}
