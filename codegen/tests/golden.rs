//! The generated sources of four small mechanisms are committed
//! (`tests/golden/*.rs`): a rigid chain of revolute joints, a planar loop,
//! a flexible body and a spherical-joint loop, so any change to the
//! generator's output shows up here, to be reviewed and refreshed on
//! purpose with `FLEXLOOP_BLESS=1 cargo test -p flexloop-codegen --test golden`.
//! (That they compile and match the reference is tested in the
//! `flexloop-generated` crate, which builds the same mechanisms.)

use flexloop_codegen::generate_source;
use std::path::Path;

fn root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

const GOLDEN: [&str; 4] = [
    "mechanisms/double_pendulum.toml",
    "mechanisms/four_bar.toml",
    "mechanisms/flexible_arm.toml",
    "reference/tests/data/loop_spherical.toml",
];

#[test]
fn the_generated_sources_match_the_committed_golden_files() {
    let bless = std::env::var_os("FLEXLOOP_BLESS").is_some();
    for file in GOLDEN {
        let model = flexloop_model::load(root().join(file)).unwrap();
        let source = generate_source(&model);
        let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/golden/{}.rs", model.name));
        if bless {
            std::fs::write(&golden, &source).unwrap();
            continue;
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
