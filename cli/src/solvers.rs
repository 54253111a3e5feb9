//! Where `simulate` and `eval` find the compiled solver of a mechanism file:
//! among the solvers compiled into this program, or — when none matches —
//! in a program that has it (the solver binary of the compile cache, run
//! with the same command line).

use crate::choice::Mechanism;
use flexloop_runtime::compiled::Visit;

pub trait Solvers {
    /// Where the solvers `find` gives come from, for the log line.
    const ORIGIN: &'static str;

    /// Runs `visitor` on the compiled solver `mechanism` generates, or gives
    /// the visitor back when this program has none.
    fn find<V: Visit>(&self, mechanism: &Mechanism, visitor: V) -> Result<V::Output, V>;

    /// Runs this process's command in a program that has the solver of
    /// `mechanism` compiled in, after `find` found none here.
    fn run_elsewhere(&self, mechanism: &Mechanism) -> crate::Outcome;
}
