//! Solvers the benches compare beyond the bundled ones (which come from
//! `flexloop-generated`): the test mechanisms with every joint kind and a
//! flexible Hooke loop, the dense ablation of each (with feature
//! `ablation`, for the solvers bench), and the peer benchmark's rigid
//! spherical chains and URDF robots (`benches/peers`), with feature
//! `stiff` the paper mechanisms with their Jacobians, and with feature
//! `formulations` the standard-formulation and customary-speeds solvers and the sweeps,
//! generated into OUT_DIR.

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

/// The paper mechanisms the stiff bench integrates with their Jacobians.
const STIFF: [&str; 4] = [
    "whirling_chain_4",
    "whirling_chain_12",
    "multiloop_4",
    "multiloop_12",
];

/// The formulations bench (feature `formulations`): the paper mechanisms
/// in the standard formulation and in customary speeds (the bundled
/// recursive solvers are the efficient ones), ...
const PAPER: [&str; 8] = [
    "solar_sail",
    "antenna_spacecraft",
    "whirling_chain_4",
    "whirling_chain_12",
    "multiloop_0",
    "multiloop_4",
    "multiloop_8",
    "multiloop_12",
];

/// ... the multiloop topology at the modes per link the bundled files do
/// not have (all three formulations), ...
const EXTRA_MODES: [usize; 2] = [2, 16];

/// ... and spherical chains of rigid links and of 4-mode links, recursive
/// (both speeds) to the longest, standard to the longest that compiles in minutes (its
/// unrolled assembly is O(n³)).
const SWEEP_RIGID: [usize; 5] = [4, 8, 16, 32, 64];
const SWEEP_RIGID_STANDARD: usize = 32;
const SWEEP_FLEXIBLE: [usize; 4] = [4, 8, 16, 32];
const SWEEP_FLEXIBLE_STANDARD: usize = 8;

/// The peer benchmark's robots, read through the URDF import (`mechanisms/urdf/`).
const ROBOTS: [&str; 2] = ["ur5", "panda"];

/// Links of the peer benchmark's chains.
const CHAINS: [usize; 4] = [8, 16, 32, 64];

/// Links of the chains whose Jacobians the stiff bench times.
const JACOBIAN_CHAINS: [usize; 3] = [8, 16, 32];

/// Links of the chains the generator bench checks and generates (their
/// files only: compiling them is not what it measures).
const GENERATOR_CHAINS: [usize; 2] = [200, 2000];

/// The chain Pinocchio is timed on (`benches/peers/pinocchio_chain.cpp`):
/// `n` links on spherical joints, each of mass 1 and length 1 along x,
/// centre of mass (0.5, 0, 0), inertia about it diag(0.01, 1/12, 1/12).
fn chain(n: usize) -> String {
    let mut s = format!(
        "name = \"chain_{n}\"\ndescription = \"Rigid chain of {n} spherical links (peer benchmark).\"\n\
         gravity = [0.0, 0.0, -9.81]\n"
    );
    for i in 0..n {
        s += &format!(
            "\n[[body]]\nname = \"link{i}\"\nmass = 1.0\ncenter_of_mass = [0.5, 0.0, 0.0]\n\
             principal_inertia = [0.01, {0:?}, {0:?}]\n",
            1.0 / 12.0
        );
        if i + 1 < n {
            s += "nodes = { tip = [1.0, 0.0, 0.0] }\n";
        }
    }
    s + &spherical_joints(n)
}

/// The joints of a chain of `n` links `link0`, `link1`, … on spherical
/// joints, each at its parent's `tip` (the first at the ground's origin).
fn spherical_joints(n: usize) -> String {
    (0..n)
        .map(|i| {
            let parent = if i == 0 {
                "ground".to_string()
            } else {
                format!("link{}.tip", i - 1)
            };
            format!(
                "\n[[joint]]\nname = \"j{i}\"\nkind = \"spherical\"\nparent = \"{parent}\"\nchild = \"link{i}\"\n"
            )
        })
        .collect()
}

/// A chain of `n` flexible links on spherical joints under gravity: each an
/// aluminium tube 1 m long with `modes` modes (the multiloop's links).
fn flexible_chain(n: usize, modes: usize) -> String {
    let mut s = format!(
        "name = \"flexible_chain_{n}\"\ndescription = \"Chain of {n} flexible spherical links ({modes} modes each).\"\n\
         gravity = [0.0, 0.0, -9.81]\n"
    );
    for i in 0..n {
        s += &format!(
            "\n[[body]]\nname = \"link{i}\"\nmass = 0.1\nprincipal_inertia = [2.0e-4, 1.0e-4, 1.0e-4]\n\
             nodes = {{ tip = [1.0, 0.0, 0.0] }}\n\n[body.beam]\nlength = 1.0\nelements = 10\nmodes = {modes}\n\
             density = 2700.0\nyoungs_modulus = 70.0e9\nshear_modulus = 26.0e9\n\
             section = {{ shape = \"tube\", outer_diameter = 0.03, wall_thickness = 0.002 }}\n"
        );
    }
    s + &spherical_joints(n)
}

/// Writes `text` to `file` unless it already holds it (so cargo does not
/// rebuild what depends on it).
fn write(file: &Path, text: &str) {
    if std::fs::read_to_string(file).ok().as_deref() != Some(text) {
        std::fs::write(file, text).expect("OUT_DIR is writable");
    }
}

/// The customary-speeds build of `file` as module `<name>_customary`.
fn customary(file: &Path, name: &str) {
    flexloop_codegen::mechanism(file)
        .module(format!("{name}_customary"))
        .formulation(flexloop_codegen::Formulation::RecursiveCustomary)
        .build();
}

/// The formulations bench's solvers (feature `formulations`).
fn formulations(root: &Path, out: &Path) {
    use flexloop_codegen::Formulation::Standard;
    for m in PAPER {
        let file = root.join(format!("mechanisms/{m}.toml"));
        flexloop_codegen::mechanism(&file)
            .module(format!("{m}_standard"))
            .formulation(Standard)
            .build();
        customary(&file, m);
    }
    // The antenna spacecraft without its prescribed absolute rate `wz`,
    // which customary speeds cannot express (they prescribe relative ones).
    let antenna =
        std::fs::read_to_string(root.join("mechanisms/antenna_spacecraft.toml")).expect("antenna_spacecraft");
    let file = out.join("antenna_unprescribed.toml");
    write(
        &file,
        &antenna
            .replace("prescribed = [\"wz\"]\n", "")
            .replace("name = \"antenna_spacecraft\"", "name = \"antenna_unprescribed\""),
    );
    flexloop_codegen::mechanism(&file).build();
    flexloop_codegen::mechanism(&file)
        .module("antenna_unprescribed_standard")
        .formulation(Standard)
        .build();
    customary(&file, "antenna_unprescribed");
    let multiloop = std::fs::read_to_string(root.join("mechanisms/multiloop_4.toml")).expect("multiloop_4");
    for k in EXTRA_MODES {
        let file = out.join(format!("multiloop_{k}.toml"));
        let text = multiloop
            .replace("modes = 4", &format!("modes = {k}"))
            .replace("name = \"multiloop_4\"", &format!("name = \"multiloop_{k}\""));
        write(&file, &text);
        flexloop_codegen::mechanism(&file).build();
        flexloop_codegen::mechanism(&file)
            .module(format!("multiloop_{k}_standard"))
            .formulation(Standard)
            .build();
        customary(&file, &format!("multiloop_{k}"));
    }
    for n in SWEEP_RIGID {
        let file = out.join(format!("chain_{n}.toml"));
        write(&file, &chain(n));
        if !CHAINS.contains(&n) {
            flexloop_codegen::mechanism(&file).build();
        }
        customary(&file, &format!("chain_{n}"));
        if n <= SWEEP_RIGID_STANDARD {
            flexloop_codegen::mechanism(&file)
                .module(format!("chain_{n}_standard"))
                .formulation(Standard)
                .build();
        }
    }
    for n in SWEEP_FLEXIBLE {
        let file = out.join(format!("flexible_chain_{n}.toml"));
        write(&file, &flexible_chain(n, 4));
        flexloop_codegen::mechanism(&file).build();
        customary(&file, &format!("flexible_chain_{n}"));
        if n <= SWEEP_FLEXIBLE_STANDARD {
            flexloop_codegen::mechanism(&file)
                .module(format!("flexible_chain_{n}_standard"))
                .formulation(Standard)
                .build();
        }
    }
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    for n in CHAINS.into_iter().chain(GENERATOR_CHAINS) {
        let file = out.join(format!("chain_{n}.toml"));
        write(&file, &chain(n));
        if CHAINS.contains(&n) {
            flexloop_codegen::mechanism(&file).build();
        }
    }
    for m in ROBOTS {
        flexloop_codegen::mechanism(root.join(format!("mechanisms/urdf/{m}.urdf"))).build();
    }
    // The stiff bench (feature `stiff`) alone needs the paper mechanisms
    // with their Jacobians.
    if std::env::var_os("CARGO_FEATURE_STIFF").is_some() {
        for m in STIFF {
            flexloop_codegen::mechanism(root.join(format!("mechanisms/{m}.toml")))
                .module(format!("{m}_jacobian"))
                .jacobian(true)
                .build();
        }
        // The peer chains with their Jacobians, against Pinocchio's
        // computeABADerivatives (benches/peers/derivatives.sh).
        for n in JACOBIAN_CHAINS {
            flexloop_codegen::mechanism(out.join(format!("chain_{n}.toml")))
                .module(format!("chain_{n}_jacobian"))
                .jacobian(true)
                .build();
        }
    }
    if std::env::var_os("CARGO_FEATURE_FORMULATIONS").is_some() {
        formulations(&root, &out);
    }
    // The solvers bench (feature `ablation`) alone needs these.
    if std::env::var_os("CARGO_FEATURE_ABLATION").is_none() {
        return;
    }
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
