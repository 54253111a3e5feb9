//! Generates the random mechanisms of the property test and their solvers,
//! and `cases.rs`, which includes them and lists one check per mechanism.

use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Seeds 0..count are compiled; `FLEXLOOP_RANDOM_MECHANISMS` sets another
/// count (200 in the long mode). 24 keeps the test suite's build inside the
/// CI budget (each mechanism is a solver to compile).
const DEFAULT_COUNT: u64 = 24;

/// Always compiled too: rare shapes the long mode found the generator's
/// output to break on — a loop of one constraint row (a scalar λ) and a
/// mechanism without speeds (a welded body).
const EDGE_SEEDS: [u64; 2] = [114, 186];

fn main() {
    println!("cargo::rerun-if-env-changed=FLEXLOOP_RANDOM_MECHANISMS");
    let count = match std::env::var("FLEXLOOP_RANDOM_MECHANISMS") {
        Ok(v) => v.parse().unwrap_or_else(|_| {
            eprintln!("error: FLEXLOOP_RANDOM_MECHANISMS={v} is not a count of mechanisms");
            std::process::exit(1)
        }),
        Err(_) => DEFAULT_COUNT,
    };
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let (mut includes, mut calls) = (String::new(), String::new());
    let seeds: std::collections::BTreeSet<u64> = (0..count).chain(EDGE_SEEDS).collect();
    for &seed in &seeds {
        let name = format!("random_{seed}");
        let file = out.join(format!("{name}.toml"));
        write_if_changed(&file, &flexloop_testkit::random_mechanism(seed));
        let report = flexloop_codegen::mechanism(&file).out_dir(&out).build().report;
        let model = model_of(&file);
        let dense = flexloop_codegen::report_only(
            &model,
            &flexloop_codegen::Options {
                specialize: false,
                ..Default::default()
            },
        )
        .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let _ = writeln!(includes, "include!(concat!(env!(\"OUT_DIR\"), \"/{name}.rs\"));");
        let _ = writeln!(
            calls,
            "        $check::<_, {{ {name}::NQ }}, {{ {name}::NU }}, {{ {name}::NC }}, {{ {name}::NI }}, {{ {name}::NP }}>(\
             Case {{ seed: {seed}, file: concat!(env!(\"OUT_DIR\"), \"/{name}.toml\"), flops: {}, dense_flops: {} }}, \
             &{name}::Solver, &{name}::COORDINATES, $($arg),*);",
            report.derivative_flops, dense.derivative_flops
        );
    }
    let cases = format!(
        "{includes}\n/// Calls `$check(case, &Solver, &COORDINATES, args…)` for every random mechanism.\n\
         macro_rules! for_each_case {{\n    ($check:ident $(, $arg:expr)*) => {{\n{calls}    }};\n}}\n\n\
         /// Number of random mechanisms compiled.\npub const COUNT: usize = {};\n",
        seeds.len()
    );
    write_if_changed(&out.join("cases.rs"), &cases);
}

/// The model `build` has just loaded without error.
fn model_of(file: &Path) -> flexloop_model::Model {
    flexloop_model::load(file).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1)
    })
}

fn write_if_changed(path: &Path, text: &str) {
    if std::fs::read_to_string(path).is_ok_and(|old| old == text) {
        return;
    }
    if let Err(e) = std::fs::write(path, text) {
        eprintln!("error: cannot write {}: {e}", path.display());
        std::process::exit(1);
    }
}
