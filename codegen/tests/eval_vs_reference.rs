//! The recursive algorithm, evaluated at generation time, against the dense
//! reference formulation.

mod common;

use common::{compare, compare_build};
use flexloop_codegen::ir::Settings;
use flexloop_model::load;
use std::path::Path;

fn root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn bundled_mechanisms() {
    for f in [
        "pendulum",
        "double_pendulum",
        "four_bar",
        "slider_crank",
        "flexible_arm",
        "satellite_boom",
    ] {
        let path = root().join(format!("mechanisms/{f}.toml"));
        compare(&load(&path).unwrap(), &path.display().to_string(), 20, 7);
    }
}

#[test]
fn test_mechanisms() {
    for f in [
        "zoo_rigid",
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
        "zoo_flexible",
    ] {
        let path = root().join(format!("reference/tests/data/{f}.toml"));
        compare(&load(&path).unwrap(), &path.display().to_string(), 20, 7);
    }
}

/// The compact build (dense loop kernels for the modal eliminations of
/// bodies with flexible children, 4 modes or more) on mechanisms that have
/// such bodies: the same comparison.
#[test]
fn compact_builds() {
    for f in ["mechanisms/whirling_chain_4.toml", "mechanisms/multiloop_4.toml"] {
        let path = root().join(f);
        let settings = Settings {
            specialize: true,
            compact: true,
        };
        compare_build(
            &load(&path).unwrap(),
            &path.display().to_string(),
            10,
            3,
            settings,
        );
    }
}
