//! Seeded random mechanisms, compiled by this crate's build script, against
//! the reference formulation at 50 random states each (see
//! `flexloop_testkit::check::compare`), and the ablation's operation count.
//! Every failing seed is reported with its mechanism file; regenerate one
//! with `cargo run -p flexloop-testkit --example random_mechanism SEED`.

use flexloop_runtime::Solver;
use flexloop_testkit::check;
use std::path::Path;

include!(concat!(env!("OUT_DIR"), "/cases.rs"));

/// One compiled random mechanism.
struct Case {
    seed: u64,
    file: &'static str,
    /// Operations per evaluation, specialized and as the dense ablation.
    flops: u64,
    dense_flops: u64,
}

const STATES: usize = 50;

fn check<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    case: Case,
    solver: &S,
    coordinates: &[&str],
    failures: &mut Vec<String>,
) where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let file = Path::new(case.file);
    match check::compare(file, solver, coordinates, STATES, case.seed) {
        Ok(worst) => eprintln!("seed {}: worst relative error {worst:e}", case.seed),
        Err(m) => failures.push(format!("seed {}: {m}", case.seed)),
    }
    // Spherical and Hooke joints have zero blocks the specialized build
    // skips; the dense ablation computes them.
    let text = std::fs::read_to_string(file).unwrap_or_default();
    let gimbals = text.contains("kind = \"spherical\"") || text.contains("kind = \"hooke\"");
    if gimbals && case.flops >= case.dense_flops {
        failures.push(format!(
            "seed {}: {} flops specialized, not fewer than the dense ablation's {}",
            case.seed, case.flops, case.dense_flops
        ));
    }
}

#[test]
fn random_mechanisms_match_the_reference() {
    let mut failures = Vec::new();
    for_each_case!(check, &mut failures);
    assert!(
        failures.is_empty(),
        "{} of {COUNT} random mechanisms failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
