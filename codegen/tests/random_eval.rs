//! The algorithm on 200 seeded random mechanisms (every joint and loop
//! kind, 0–6 modes on each flexible-body model, prescribed dofs; see
//! `flexloop-testkit`), evaluated at
//! generation time against the dense reference. The compiled path is
//! tested on a subset in `tests/random` (its build script compiles them).
//! A failure names the seed; `flexloop-testkit`'s `random_mechanism(seed)`
//! gives the file.

mod common;

use flexloop_model::load_str;
use flexloop_testkit::random_mechanism;

#[test]
fn two_hundred_random_mechanisms_match_the_reference() {
    for seed in 0..200 {
        let text = random_mechanism(seed);
        let model = load_str(&text, format!("random_{seed}.toml")).unwrap();
        common::compare(&model, &format!("random mechanism seed {seed}"), 3, seed);
    }
}

/// The standard formulation (Eq. 117) and the recursive one in customary
/// speeds, through the generator, on the same mechanisms.
#[test]
fn two_hundred_random_mechanisms_other_formulations() {
    use flexloop_codegen::ir::{Formulation, Settings};
    for formulation in [Formulation::Standard, Formulation::RecursiveCustomary] {
        let settings = Settings {
            formulation,
            ..Settings::default()
        };
        for seed in 0..200 {
            let text = random_mechanism(seed);
            let model = load_str(&text, format!("random_{seed}.toml")).unwrap();
            common::compare_build(
                &model,
                &format!("random mechanism seed {seed} ({})", formulation.name()),
                3,
                seed,
                settings,
            );
        }
    }
}
