//! `--solver`, and a mechanism file loaded for `simulate` and `eval`.

use flexloop_model::{Model, Plan, SlotNames};
use std::path::{Path, PathBuf};

/// `--solver`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SolverChoice {
    /// The generated solver: compiled in for the bundled mechanisms, else
    /// compiled on first use into the cache (`auto` is a synonym).
    #[default]
    #[value(alias = "auto")]
    Generated,
    /// The dense reference formulation.
    Reference,
}

/// `--cache`: where the solvers of files that are not bundled are compiled.
#[derive(clap::Args)]
pub struct CacheArgs {
    /// Compile cache of the solvers of mechanism files that are not bundled
    /// (default: $FLEXLOOP_CACHE, else the user's cache directory, e.g.
    /// ~/.cache/flexloop).
    #[arg(long, value_name = "DIR")]
    pub cache: Option<PathBuf>,
}

/// A loaded mechanism file with its slot names.
pub struct Mechanism {
    pub model: Model,
    pub names: SlotNames,
}

impl Mechanism {
    pub fn load(path: &Path) -> Result<Self, String> {
        let model = flexloop_model::load(path).map_err(|e| e.to_string())?;
        let names = SlotNames::new(&model, &Plan::new(&model));
        Ok(Mechanism { model, names })
    }
}
