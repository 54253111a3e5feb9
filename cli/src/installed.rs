//! The solvers of the full `flexloop` command: the bundled ones compiled
//! in, found by the digest of the source a file generates, and for any
//! other file the solver binary of the compile cache.

use crate::cache::Cache;
use crate::choice::{CacheArgs, Mechanism};
use crate::solvers::Solvers;
use flexloop_codegen::{Generated, Options};
use flexloop_runtime::compiled::Visit;
use std::cell::OnceCell;

pub struct Installed<'a> {
    cache: &'a CacheArgs,
    /// The solver the file generates (generated once, on first need).
    generated: OnceCell<Result<Generated, String>>,
}

impl<'a> Installed<'a> {
    pub fn new(cache: &'a CacheArgs) -> Self {
        Installed {
            cache,
            generated: OnceCell::new(),
        }
    }

    fn generated(&self, mechanism: &Mechanism) -> Result<&Generated, String> {
        self.generated
            .get_or_init(|| {
                flexloop_codegen::generate(&mechanism.model, &Options::default()).map_err(|e| e.to_string())
            })
            .as_ref()
            .map_err(Clone::clone)
    }
}

impl Solvers for Installed<'_> {
    const ORIGIN: &'static str = "compiled in";

    fn find<V: Visit>(&self, mechanism: &Mechanism, visitor: V) -> Result<V::Output, V> {
        match self.generated(mechanism) {
            Ok(generated) => flexloop_generated::find(generated.digest, visitor),
            Err(_) => Err(visitor),
        }
    }

    fn run_elsewhere(&self, mechanism: &Mechanism) -> crate::Outcome {
        let generated = self.generated(mechanism)?;
        Cache::open(self.cache.cache.as_deref())?.run(&mechanism.model.name, generated)
    }
}
