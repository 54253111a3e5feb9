//! Which solver runs a mechanism: the compiled one when this build of
//! `flexloop` bundles the solver the file generates (same digest), else the
//! dense reference.

use flexloop_generated::Visit;
use flexloop_model::{Model, Plan, SlotNames};
use std::path::Path;

/// `--solver`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SolverChoice {
    /// The generated solver if it is compiled in, else the reference.
    #[default]
    Auto,
    /// The compiled generated solver (an error if it is not compiled in).
    Generated,
    /// The dense reference formulation.
    Reference,
}

/// A loaded mechanism file with what choosing its solver needs.
pub struct Mechanism {
    pub model: Model,
    pub names: SlotNames,
    /// `flexloop_codegen::Generated::digest` of the file.
    pub digest: u64,
}

impl Mechanism {
    pub fn load(path: &Path) -> Result<Self, String> {
        let model = flexloop_model::load(path).map_err(|e| e.to_string())?;
        let names = SlotNames::new(&model, &Plan::new(&model));
        let digest = flexloop_codegen::generate(&model, &flexloop_codegen::Options::default())
            .map_err(|e| e.to_string())?
            .digest;
        Ok(Mechanism { model, names, digest })
    }

    /// Runs `visitor` on the compiled solver when the choice allows it and
    /// one is compiled in; gives the visitor back when the reference is to
    /// run instead.
    pub fn generated<V: Visit>(
        &self,
        choice: SolverChoice,
        visitor: V,
    ) -> Result<Result<V::Output, V>, String> {
        if choice == SolverChoice::Reference {
            return Ok(Err(visitor));
        }
        match flexloop_generated::find(self.digest, visitor) {
            Err(_) if choice == SolverChoice::Generated => Err(format!(
                "error: no generated solver for `{}` is compiled into this flexloop\n  \
                 = note: compiled in: the bundled mechanisms as shipped ({}); an edited copy differs\n  \
                 = help: use `--solver reference`, or generate the solver into your own crate",
                self.model.name,
                flexloop_generated::names().join(", ")
            )),
            found => Ok(found),
        }
    }
}
