//! Writes the cross-check mechanisms (src/beam.rs) and generates their
//! solvers, as a user's build script does.

// The tip helpers serve the crate, not the build script.
#[allow(dead_code)]
#[path = "src/beam.rs"]
mod beam;

use beam::{Case, Drive, PENDULUM, SPIN_UP, Variant};
use std::fmt::Write;
use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    let pendulum = Case {
        gravity: 9.81,
        angle: -std::f64::consts::FRAC_PI_6,
        drive: Drive::Free,
        stiffness: 1.0,
    };
    let slew = Case {
        gravity: 0.0,
        angle: 0.0,
        drive: Drive::Torque,
        stiffness: 1.0,
    };
    // The test's mechanisms, or with feature `tables` the binary's too.
    let tables = std::env::var_os("CARGO_FEATURE_TABLES").is_some();
    let cases: &[(Case, &str)] = if tables {
        &[(pendulum, "pendulum"), (slew, "slew")]
    } else {
        &[(pendulum, "pendulum")]
    };
    let (modes, chains): (&[usize], &[usize]) = if tables {
        (&[4, 8], &[10, 20, 40, 80, 160])
    } else {
        (&[8], &[40, 80])
    };
    let mut files = Vec::new();
    for &(case, tag) in cases {
        for (variant, v) in [
            (Variant::Paper, "paper"),
            (Variant::Exact, "exact"),
            (Variant::Stiffened, "stiffened"),
        ] {
            for &modes in modes {
                let name = format!("{tag}_{v}_{modes}");
                files.push((name.clone(), beam::modal(&name, modes, variant, false, &case)));
            }
        }
        for &modes in modes {
            let name = format!("{tag}_corrected_{modes}");
            files.push((
                name.clone(),
                beam::modal(&name, modes, Variant::Stiffened, true, &case),
            ));
        }
        for &n in chains {
            let name = format!("{tag}_segments_{n}");
            files.push((name.clone(), beam::segments(&name, n, &PENDULUM, &case)));
        }
    }
    // The bundled spin-up beam as it is (geometric stiffness), without
    // geometric stiffness, on the paper's kinematics, and as slice chains.
    let bundled = "../mechanisms/spin_up_beam.toml";
    let text = std::fs::read_to_string(bundled).unwrap();
    let stiffened = "kinematics = \"exact\"\ngeometric_stiffness = true";
    assert!(text.contains(stiffened), "{bundled} is stiffened");
    let mut variants = vec![("exact", "kinematics = \"exact\""), ("stiffened", stiffened)];
    if tables {
        variants.push(("paper", "kinematics = \"paper\""));
    }
    for (tag, keys) in variants {
        let name = format!("spin_{tag}_8");
        let text = text
            .replace("name = \"spin_up_beam\"", &format!("name = \"{name}\""))
            .replace(stiffened, keys);
        files.push((name, text));
    }
    let spin = Case {
        gravity: 0.0,
        angle: 0.0,
        drive: Drive::Prescribed,
        stiffness: 1.0,
    };
    for &n in if tables { &[10, 20, 40][..] } else { &[10, 20][..] } {
        let name = format!("spin_segments_{n}");
        files.push((name.clone(), beam::segments(&name, n, &SPIN_UP, &spin)));
    }
    let mut index = String::new();
    for (name, text) in &files {
        let path = out.join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap();
        flexloop_codegen::mechanism(&path).build();
        writeln!(index, "include!(concat!(env!(\"OUT_DIR\"), \"/{name}.rs\"));").unwrap();
    }
    std::fs::write(out.join("mechanisms.rs"), index).unwrap();
    println!("cargo::rerun-if-changed=src/beam.rs");
    println!("cargo::rerun-if-changed={bundled}");
}
