//! The recursive algorithm, evaluated at generation time, against the dense
//! reference formulation.

mod common;

use common::{compare, compare_build};
use flexloop_codegen::ir::{Formulation, Settings};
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
            compact: true,
            ..Settings::default()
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

/// Every flexible body of the bundled flexible mechanisms on exact
/// kinematics (Eq. 1), and with geometric stiffness where the state stays
/// within the second-order theory at the test's deflections (see
/// flexloop_testkit::MODAL): the same comparison, in both formulations.
#[test]
fn exact_kinematics_on_bundled_mechanisms() {
    use flexloop_model::Kinematics;
    let cases = [
        ("flexible_arm", Kinematics::ExactWithShortening),
        ("satellite_boom", Kinematics::ExactWithShortening),
        ("whirling_chain_4", Kinematics::ExactWithShortening),
        ("multiloop_4", Kinematics::ExactWithShortening),
        ("solar_sail", Kinematics::ExactWithShortening),
        ("antenna_spacecraft", Kinematics::Exact),
        ("whirling_chain_12", Kinematics::Exact),
    ];
    for (f, kinematics) in cases {
        let path = root().join(format!("mechanisms/{f}.toml"));
        let mut model = load(&path).unwrap();
        for b in model.bodies.iter_mut().filter(|b| b.is_flexible()) {
            b.kinematics = kinematics;
        }
        for formulation in [
            Formulation::Recursive,
            Formulation::Standard,
            Formulation::RecursiveCustomary,
        ] {
            let settings = Settings {
                formulation,
                ..Settings::default()
            };
            let name = format!("{} ({kinematics:?}, {})", path.display(), formulation.name());
            compare_build(&model, &name, 10, 3, settings);
        }
    }
}

/// Every bundled mechanism and every test mechanism of the reference's
/// data (exact kinematics: `exact_kinematics_on_bundled_mechanisms`).
fn every_mechanism() -> Vec<String> {
    let bundled = [
        "pendulum",
        "double_pendulum",
        "four_bar",
        "slider_crank",
        "flexible_arm",
        "satellite_boom",
        "antenna_spacecraft",
        "whirling_chain_4",
        "multiloop_4",
        "solar_sail",
        "spin_up_beam",
    ]
    .map(|f| format!("mechanisms/{f}.toml"));
    let test = [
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
        "bricard",
        "parallelogram",
    ]
    .map(|f| format!("reference/tests/data/{f}.toml"));
    bundled.into_iter().chain(test).collect()
}

/// The standard formulation (dense M, Lagrange multipliers; Eq. 117)
/// traced through the generator: the same comparison on every bundled and
/// test mechanism (exact kinematics: below), unrolled and by dense kernels.
#[test]
fn standard_formulation() {
    let settings = Settings {
        formulation: Formulation::Standard,
        ..Settings::default()
    };
    for f in every_mechanism() {
        let path = root().join(&f);
        compare_build(&load(&path).unwrap(), &f, 10, 5, settings);
    }
    // The dense kernels of M's assembly and factorization: in compact
    // builds, and beyond `UNROLLED_SPEEDS` speeds (whirling_chain_12, 75).
    let compact = Settings {
        compact: true,
        ..settings
    };
    for f in [
        "mechanisms/four_bar.toml",
        "mechanisms/antenna_spacecraft.toml",
        "reference/tests/data/zoo_flexible.toml",
        "reference/tests/data/loop_components_flexible.toml",
    ] {
        let path = root().join(f);
        compare_build(&load(&path).unwrap(), &format!("{f} (compact)"), 10, 5, compact);
    }
    let path = root().join("mechanisms/whirling_chain_12.toml");
    compare_build(&load(&path).unwrap(), "whirling_chain_12", 4, 5, settings);
}

/// The recursive algorithm in customary speeds (relative rates, modal q̇):
/// the same comparison, in the reference's speeds mapped to customary ones
/// (`common::compare_build`), on every mechanism, in compact builds and
/// on whirling_chain_12.
#[test]
fn customary_formulation() {
    let settings = Settings {
        formulation: Formulation::RecursiveCustomary,
        ..Settings::default()
    };
    for f in every_mechanism() {
        let path = root().join(&f);
        compare_build(
            &load(&path).unwrap(),
            &format!("{f} (customary)"),
            10,
            5,
            settings,
        );
    }
    let compact = Settings {
        compact: true,
        ..settings
    };
    for f in ["mechanisms/whirling_chain_4.toml", "mechanisms/multiloop_4.toml"] {
        let path = root().join(f);
        compare_build(
            &load(&path).unwrap(),
            &format!("{f} (customary, compact)"),
            10,
            3,
            compact,
        );
    }
    let path = root().join("mechanisms/whirling_chain_12.toml");
    compare_build(
        &load(&path).unwrap(),
        "whirling_chain_12 (customary)",
        4,
        5,
        settings,
    );
}
