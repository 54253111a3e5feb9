//! Generates a solver for every bundled mechanism (the library's modules),
//! for the test mechanisms of the reference crate and the URDF robots, dense ablation builds
//! of a few, builds of a few with the Jacobian, in the standard formulation
//! and in customary speeds (all for the tests in `tests/`).

use std::path::Path;

const BUNDLED: [&str; 15] = [
    "pendulum",
    "double_pendulum",
    "four_bar",
    "slider_crank",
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
    "spin_up_beam",
];

const TEST: [&str; 16] = [
    "zoo_rigid",
    "zoo_flexible",
    "loop_spherical",
    "loop_revolute",
    "loop_hooke",
    "loop_weld",
    "loop_components",
    "loop_spherical_flexible",
    "loop_revolute_flexible",
    "loop_hooke_flexible",
    "loop_weld_flexible",
    "loop_components_flexible",
    "ur5_flexible_forearm",
    "bricard",
    "four_bar_revolute",
    "parallelogram",
];

/// Robot descriptions read through the URDF import (`mechanisms/urdf/`).
const URDF: [&str; 2] = ["ur5", "panda"];

/// Mechanisms also built without structure exploitation (ablation).
const DENSE: [&str; 5] = [
    "zoo_rigid",
    "zoo_flexible",
    "loop_spherical",
    "loop_hooke",
    "loop_hooke_flexible",
];

/// Mechanisms also built with the directional derivative (`jacobian`):
/// loops, every joint kind and prescribed dofs, a free flexible body
/// (mechanisms/ first, then reference/tests/data/).
const JACOBIAN: [&str; 4] = [
    "mechanisms/four_bar",
    "mechanisms/satellite_boom",
    "reference/tests/data/zoo_rigid",
    "reference/tests/data/loop_components_flexible",
];

/// Mechanisms also built in the standard formulation (paper Eq. 117, the
/// benchmarks' baseline): loops, every joint kind and prescribed dofs, a
/// free flexible body, a flexible loop and a prescribed spin-up.
const STANDARD: [&str; 5] = [
    "mechanisms/four_bar",
    "mechanisms/satellite_boom",
    "mechanisms/spin_up_beam",
    "reference/tests/data/zoo_rigid",
    "reference/tests/data/loop_components_flexible",
];

/// Mechanisms also built in customary speeds (relative rates, modal q̇):
/// every joint kind and prescribed dofs, loops, flexible bodies on both
/// kinematics.
const CUSTOMARY: [&str; 4] = [
    "mechanisms/satellite_boom",
    "mechanisms/spin_up_beam",
    "reference/tests/data/zoo_rigid",
    "reference/tests/data/loop_components_flexible",
];

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for m in BUNDLED {
        flexloop_codegen::mechanism(root.join(format!("mechanisms/{m}.toml"))).build();
    }
    for m in URDF {
        flexloop_codegen::mechanism(root.join(format!("mechanisms/urdf/{m}.urdf"))).build();
    }
    let data = root.join("reference/tests/data");
    for m in TEST {
        flexloop_codegen::mechanism(data.join(format!("{m}.toml"))).build();
    }
    for m in JACOBIAN {
        let name = m.rsplit('/').next().expect("a file name");
        flexloop_codegen::mechanism(root.join(format!("{m}.toml")))
            .module(format!("{name}_jacobian"))
            .jacobian(true)
            .build();
    }
    for m in STANDARD {
        let name = m.rsplit('/').next().expect("a file name");
        flexloop_codegen::mechanism(root.join(format!("{m}.toml")))
            .module(format!("{name}_standard"))
            .formulation(flexloop_codegen::Formulation::Standard)
            .build();
    }
    for m in CUSTOMARY {
        let name = m.rsplit('/').next().expect("a file name");
        flexloop_codegen::mechanism(root.join(format!("{m}.toml")))
            .module(format!("{name}_customary"))
            .formulation(flexloop_codegen::Formulation::RecursiveCustomary)
            .build();
    }
    // M factorized by the dense kernels (as beyond 60 speeds), without the
    // loop solve: the kernels' imports alone.
    flexloop_codegen::mechanism(root.join("mechanisms/satellite_boom.toml"))
        .module("satellite_boom_standard_compact")
        .formulation(flexloop_codegen::Formulation::Standard)
        .compact(true)
        .build();
    for m in DENSE {
        flexloop_codegen::mechanism(data.join(format!("{m}.toml")))
            .module(format!("{m}_dense"))
            .skip_zero_blocks(false)
            .build();
    }
}
