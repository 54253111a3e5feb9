//! Writes the cross-check mechanisms (src/beam.rs) and generates their
//! solvers, as a user's build script does.

// The tip helpers serve the crate, not the build script.
#[allow(dead_code)]
#[path = "src/beam.rs"]
mod beam;

use beam::{Case, Variant};
use std::fmt::Write;
use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    let pendulum = Case {
        gravity: 9.81,
        angle: -std::f64::consts::FRAC_PI_6,
        actuated: false,
        stiffness: 1.0,
    };
    let slew = Case {
        gravity: 0.0,
        angle: 0.0,
        actuated: true,
        stiffness: 1.0,
    };
    let mut files = Vec::new();
    for (case, tag) in [(pendulum, "pendulum"), (slew, "slew")] {
        for (variant, v) in [
            (Variant::Paper, "paper"),
            (Variant::Exact, "exact"),
            (Variant::Stiffened, "stiffened"),
        ] {
            for modes in [4, 8] {
                let name = format!("{tag}_{v}_{modes}");
                files.push((name.clone(), beam::modal(&name, modes, variant, &case)));
            }
        }
        for n in [10, 20, 40] {
            let name = format!("{tag}_segments_{n}");
            files.push((name.clone(), beam::segments(&name, n, &case)));
        }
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
}
