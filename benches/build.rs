//! Solvers the benches compare beyond the bundled ones (which come from
//! `flexloop-generated`): the test mechanisms with every joint kind and a
//! flexible Hooke loop, and the dense ablation of each, generated into
//! OUT_DIR.

use std::path::Path;

const BUNDLED: [&str; 12] = [
    "pendulum",
    "four_bar",
    "flexible_arm",
    "satellite_boom",
    "antenna_spacecraft",
    "whirling_chain_4",
    "whirling_chain_12",
    "multiloop_0",
    "multiloop_4",
    "multiloop_8",
    "multiloop_12",
    "solar_sail",
];
const TEST: [&str; 3] = ["zoo_rigid", "zoo_flexible", "loop_hooke_flexible"];

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let files = BUNDLED
        .iter()
        .map(|m| (m, root.join(format!("mechanisms/{m}.toml"))))
        .chain(
            TEST.iter()
                .map(|m| (m, root.join(format!("reference/tests/data/{m}.toml")))),
        );
    for (m, file) in files {
        if TEST.contains(m) {
            flexloop_codegen::mechanism(&file).build();
        }
        flexloop_codegen::mechanism(&file)
            .module(format!("{m}_dense"))
            .skip_zero_blocks(false)
            .build();
    }
}
