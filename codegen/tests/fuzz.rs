//! Hostile mechanism files through what `flexloop check` and `eval` do:
//! seeded mutations of every bundled and every invalid test file are
//! loaded, and those that load are traced, counted (specialized and dense)
//! and evaluated at their initial state by the interpreter. Every mutant
//! must end in a model or located diagnostics, a generator error or a
//! solver error: never a panic, and within a bounded time.
//!
//! `FLEXLOOP_FUZZ_MUTANTS=N` sets the number (default 10 000, the CI run;
//! the long mode is e.g. 200 000), `FLEXLOOP_FUZZ_SEED` the seed.

use flexloop_codegen::eval::{Evaluator, Point};
use flexloop_codegen::{Options, report_only};
use flexloop_model::{Plan, load_str};
use flexloop_testkit::Rng;
use flexloop_testkit::mutate::mutate;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Mechanisms of more speeds than this are loaded but not traced: tracing
/// a 120-speed multiloop takes ~0.1 s, and the small ones exercise the same
/// generator code.
const TRACE_UP_TO_SPEEDS: usize = 40;

/// Any one mutant, loaded, traced twice and evaluated: the largest traced
/// mechanisms take ~20 ms; a second means a loop that does not end.
const PER_MUTANT: Duration = Duration::from_secs(2);

fn sources() -> Vec<(PathBuf, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut out = Vec::new();
    for dir in [root.join("mechanisms"), root.join("model/tests/data/invalid")] {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|e| e == "toml") && !p.to_string_lossy().ends_with(".modal.toml") {
                let text = std::fs::read_to_string(&p).unwrap();
                out.push((p, text));
            }
        }
    }
    out.sort();
    out
}

fn env(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// What became of one mutant.
#[derive(Default, Debug)]
struct Tally {
    rejected: usize,
    loaded: usize,
    traced: usize,
    generator_errors: usize,
    evaluated: usize,
    solver_errors: usize,
}

/// Runs one mutant; `Err` with what went wrong if it is a defect.
fn run(text: &str, path: &Path, tally: &mut Tally) -> Result<(), String> {
    let model = match load_str(text, path) {
        Err(diagnostics) => {
            tally.rejected += 1;
            if diagnostics.0.is_empty() {
                return Err("rejected without a diagnostic".into());
            }
            // A missing modal file is the one error about a file as a whole.
            let unlocated = diagnostics
                .0
                .iter()
                .find(|d| d.location.is_none() && !d.message.starts_with("cannot read the file"));
            return match unlocated {
                Some(d) => Err(format!("a diagnostic without a location: {d}")),
                None => Ok(()),
            };
        }
        Ok(m) => m,
    };
    tally.loaded += 1;
    let plan = Plan::new(&model);
    if plan.layout.speeds > TRACE_UP_TO_SPEEDS {
        return Ok(());
    }
    tally.traced += 1;
    for specialize in [true, false] {
        let options = Options {
            specialize,
            ..Default::default()
        };
        if let Err(e) = report_only(&model, &options) {
            tally.generator_errors += 1;
            if e.to_string().is_empty() {
                return Err("a generator error without a message".into());
            }
            return Ok(());
        }
    }
    let evaluator = Evaluator::new(&model, &plan)?;
    match evaluator.evaluate(&Point::initial(&model, &plan)) {
        Ok(_) => tally.evaluated += 1,
        Err(_) => tally.solver_errors += 1,
    }
    Ok(())
}

#[test]
fn mutated_files_are_refused_with_locations_or_generate_and_evaluate() {
    let (count, seed) = (
        env("FLEXLOOP_FUZZ_MUTANTS", 10_000),
        env("FLEXLOOP_FUZZ_SEED", 0x5eed_f022),
    );
    let files = sources();
    // Most mutants from the valid files: they reach the generator.
    let mechanisms = Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms");
    let (valid, invalid): (Vec<_>, Vec<_>) = files.iter().partition(|(p, _)| p.starts_with(&mechanisms));
    let mut rng = Rng::new(seed);
    let mut tally = Tally::default();
    let start = Instant::now();
    for i in 0..count {
        let pool = if rng.chance(0.8) { &valid } else { &invalid };
        let (path, text) = pool[rng.below(pool.len())];
        let mutant = mutate(&mut rng, text);
        let began = Instant::now();
        let outcome =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(&mutant, path, &mut tally)));
        let fail = |why: String| {
            panic!(
                "mutant {i} of {} (seed {seed:#x}): {why}\n{mutant}",
                path.display()
            )
        };
        match outcome {
            Err(_) => fail("panicked".into()),
            Ok(Err(why)) => fail(why),
            Ok(Ok(())) => {}
        }
        if began.elapsed() > PER_MUTANT {
            fail(format!("took {:?}", began.elapsed()));
        }
    }
    eprintln!(
        "{count} mutants in {:.1} s: {tally:?}",
        start.elapsed().as_secs_f64()
    );
    // The mutations must reach every stage, or the test checks little.
    assert!(
        tally.rejected > count as usize / 10 && tally.evaluated > count as usize / 20,
        "{tally:?}"
    );
}
