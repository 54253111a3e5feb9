//! A compiled solver handed to code that is generic over its sizes: a
//! program that has loaded a mechanism file (the `flexloop` command, or the
//! solver binary it compiles for a user's file) gets the solver that file
//! generates, with its compile-time sizes, in a [`Visit`]or.

use crate::{Solver, State};

/// A compiled solver with its slot names and the file's initial state.
pub struct Compiled<
    'a,
    S,
    const NQ: usize,
    const NU: usize,
    const NC: usize,
    const NI: usize,
    const NP: usize,
> {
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

impl<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize> Clone
    for Compiled<'_, S, NQ, NU, NC, NI, NP>
{
    fn clone(&self) -> Self {
        *self
    }
}

impl<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize> Copy
    for Compiled<'_, S, NQ, NU, NC, NI, NP>
{
}

/// Work to do with whichever compiled solver matches: generic over its sizes.
pub trait Visit {
    type Output;
    fn visit<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
        self,
        compiled: Compiled<'_, S, NQ, NU, NC, NI, NP>,
    ) -> Self::Output
    where
        S: Solver<NQ, NU, NC, NI, NP>;
}

/// A [`Compiled`] for module `$m` of a generated solver (its `Solver`, slot
/// names and `INITIAL`), named `$name`.
#[macro_export]
macro_rules! compiled {
    ($m:ident, $name:expr) => {
        $crate::compiled::Compiled {
            name: $name,
            solver: &$m::Solver,
            coordinates: &$m::COORDINATES,
            speeds: &$m::SPEEDS,
            constraints: &$m::CONSTRAINTS,
            inputs: &$m::INPUTS,
            prescribed: &$m::PRESCRIBED,
            initial: $m::INITIAL,
        }
    };
}
