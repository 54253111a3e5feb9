//! The generated source of a small mechanism is committed
//! (`tests/golden/double_pendulum.rs`): any change to the generator's
//! output shows up here, to be reviewed and refreshed on purpose with
//! `FLEXLOOP_BLESS=1 cargo test -p flexloop-codegen --test golden`.
//! (That it compiles and matches the reference is tested in the
//! `flexloop-generated` crate, which builds the same mechanism.)

use flexloop_codegen::generate_source;
use std::path::Path;

fn root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn the_generated_source_matches_the_committed_golden_file() {
    let model = flexloop_model::load(root().join("mechanisms/double_pendulum.toml")).unwrap();
    let source = generate_source(&model);
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/double_pendulum.rs");
    if std::env::var_os("FLEXLOOP_BLESS").is_some() {
        std::fs::write(&golden, &source).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&golden).unwrap_or_default();
    if committed != source {
        let line = committed
            .lines()
            .zip(source.lines())
            .position(|(a, b)| a != b)
            .map_or(committed.lines().count().min(source.lines().count()), |i| i);
        panic!(
            "the generated source differs from {} from line {} on:\n  committed: {:?}\n  generated: {:?}\n\
             review the change, then refresh with: FLEXLOOP_BLESS=1 cargo test -p flexloop-codegen --test golden",
            golden.display(),
            line + 1,
            committed.lines().nth(line).unwrap_or("<end of file>"),
            source.lines().nth(line).unwrap_or("<end of file>"),
        );
    }
}

#[test]
fn generation_is_deterministic_byte_for_byte() {
    // Every mechanism with loops, modes and all joint kinds; the generator's
    // hash maps are seeded differently on each run.
    for f in [
        "mechanisms/satellite_boom.toml",
        "reference/tests/data/zoo_flexible.toml",
        "reference/tests/data/loop_hooke_flexible.toml",
    ] {
        let model = flexloop_model::load(root().join(f)).unwrap();
        let first = generate_source(&model);
        for _ in 0..3 {
            assert!(generate_source(&model) == first, "{f}: two generations differ");
        }
    }
}
