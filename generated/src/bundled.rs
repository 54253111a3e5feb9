//! Finding a bundled solver at run time: a program that has loaded a
//! mechanism file (the `flexloop` command) asks for the compiled solver that
//! file generates, and gets it, with its compile-time sizes, in a visitor.

use flexloop_runtime::{Solver, State};

/// A bundled solver with its slot names and the file's initial state.
pub struct Bundled<'a, S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>
{
    /// The module's name (the mechanism's).
    pub name: &'static str,
    pub solver: &'a S,
    pub coordinates: &'static [&'static str; NQ],
    pub speeds: &'static [&'static str; NU],
    pub constraints: &'static [&'static str; NC],
    pub inputs: &'static [&'static str; NI],
    pub prescribed: &'static [&'static str; NP],
    pub initial: State<NQ, NU>,
}

/// Work to do with whichever bundled solver matches: generic over its sizes.
pub trait Visit {
    type Output;
    fn visit<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
        self,
        bundled: Bundled<'_, S, NQ, NU, NC, NI, NP>,
    ) -> Self::Output
    where
        S: Solver<NQ, NU, NC, NI, NP>;
}

/// Runs `visitor` on the bundled solver whose `DIGEST` equals `digest` (the
/// `flexloop_codegen::Generated::digest` of a mechanism file), or gives the
/// visitor back when no bundled solver is generated from that file.
pub fn find<V: Visit>(digest: u64, visitor: V) -> Result<V::Output, V> {
    super::visit_digest(digest, visitor)
}

/// The names of the bundled mechanisms.
pub fn names() -> &'static [&'static str] {
    super::NAMES
}
