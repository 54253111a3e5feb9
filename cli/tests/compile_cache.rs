//! `flexloop simulate` and `eval` of files that are not bundled: the solver
//! is generated, compiled once into the cache and run as a child process
//! that writes what the bundled path writes.

mod common;

use common::{command, flexloop};
use flexloop_example_simulate::bar;
use flexloop_runtime::Inputs;
use flexloop_runtime::driver::{Columns, Options, simulate};
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};

fn temp(name: &str) -> PathBuf {
    common::temp("cache", name)
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The cached binaries of mechanism `name` in the tests' cache.
fn cached(name: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(common::cache().join("bin")) else {
        return Vec::new();
    };
    let prefix = format!("{name}-");
    entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let file = p.file_name().unwrap().to_string_lossy();
            file.starts_with(&prefix) && !file.contains(".tmp-")
        })
        .collect()
}

/// `examples/simulate/bar.toml` written fresh under another name, with
/// `edit` applied: a file that no list of flexloop's holds.
fn bar_file(file: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(common::root().join("examples/simulate/bar.toml")).unwrap();
    let path = temp(file);
    std::fs::write(&path, edit(text)).unwrap();
    path
}

fn simulate_file(file: &Path, csv: &Path, extra: &[&str]) -> Output {
    let args = [
        &[
            "simulate",
            file.to_str().unwrap(),
            "--end",
            "1",
            "--no-plot",
            "-o",
        ],
        &[csv.to_str().unwrap()][..],
        extra,
    ]
    .concat();
    let out = flexloop(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    out
}

#[test]
fn a_file_in_no_list_simulates_like_the_crate_that_generates_it_in_build_rs() {
    let file = bar_file("my_bar.toml", |t| t);
    for old in cached("bar") {
        std::fs::remove_file(old).unwrap();
    }
    let csv = temp("my_bar.csv");
    let first = simulate_file(&file, &csv, &[]);
    let log = stderr(&first);
    assert!(
        log.contains("compiling the solver of `bar` (first run only"),
        "{log}"
    );
    assert!(log.contains("solver: generated (compiled for this file"), "{log}");
    let binaries = cached("bar");
    assert_eq!(binaries.len(), 1, "{binaries:?}");
    let built = binaries[0].metadata().unwrap().modified().unwrap();

    // examples/simulate generates the same solver in its build script; the
    // same options (the CLI's defaults) give the same bytes.
    let columns = Columns::named(
        &bar::COORDINATES,
        &bar::SPEEDS,
        &bar::CONSTRAINTS,
        &bar::PRESCRIBED,
    );
    let options = Options {
        t_end: 1.0,
        ..Options::default()
    };
    let mut expected = Vec::new();
    let no_inputs = |_: f64, _: &bar::State| Inputs::zeros();
    simulate(
        &bar::Solver,
        bar::INITIAL,
        no_inputs,
        &options,
        &columns,
        &mut expected,
        |_| {},
    )
    .unwrap();
    let written = std::fs::read(&csv).unwrap();
    assert_eq!(
        String::from_utf8(written).unwrap(),
        String::from_utf8(expected).unwrap()
    );

    // The second run compiles nothing, and --compare runs the reference in
    // the same child.
    let again = temp("my_bar_again.csv");
    let second = simulate_file(&file, &again, &["--compare"]);
    let log = stderr(&second);
    assert!(!log.contains("compiling"), "{log}");
    assert_eq!(binaries[0].metadata().unwrap().modified().unwrap(), built);
    assert_eq!(std::fs::read(&again).unwrap(), std::fs::read(&csv).unwrap());
    let summary = String::from_utf8_lossy(&second.stdout);
    assert!(summary.contains("reference: "), "{summary}");
    assert!(again.with_extension("reference.csv").exists());

    // The cached binary is not a command of its own.
    let direct = std::process::Command::new(&binaries[0])
        .args(["eval", file.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!direct.status.success());
    assert!(
        stderr(&direct).contains("run `flexloop simulate FILE` instead"),
        "{}",
        stderr(&direct)
    );
}

#[test]
fn concurrent_first_runs_of_one_file_share_the_cache() {
    let file = bar_file("twin.toml", |t| {
        t.replacen("name = \"bar\"", "name = \"twin_bar\"", 1)
    });
    for old in cached("twin_bar") {
        std::fs::remove_file(old).unwrap();
    }
    let (a, b) = (temp("twin-a.csv"), temp("twin-b.csv"));
    let run = |csv: &Path| {
        command()
            .args([
                "simulate",
                file.to_str().unwrap(),
                "--end",
                "0.5",
                "--no-plot",
                "-o",
            ])
            .arg(csv)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (first, second) = (run(&a), run(&b));
    for child in [first, second] {
        let out = child.wait_with_output().unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
    }
    assert_eq!(cached("twin_bar").len(), 1);
    let rows = std::fs::read_to_string(&a).unwrap();
    assert_eq!(rows.lines().count(), 52, "a header and 51 samples");
    assert_eq!(rows, std::fs::read_to_string(&b).unwrap());
}

#[test]
fn a_missing_compiler_or_source_and_a_failed_build_are_clear_errors() {
    let file = bar_file("lonely.toml", |t| {
        t.replacen("name = \"bar\"", "name = \"lonely_bar\"", 1)
    });
    // A cache of its own, empty: every run below has to compile.
    let cache = temp("empty-cache");
    let run = |vars: &[(&str, &Path)]| {
        let mut c = command();
        c.args([
            "simulate",
            file.to_str().unwrap(),
            "--cache",
            cache.to_str().unwrap(),
        ]);
        for (k, v) in vars {
            c.env(k, v);
        }
        let out = c.output().unwrap();
        assert!(!out.status.success());
        assert!(!cache.join("bin").exists(), "nothing installed");
        stderr(&out)
    };

    let message = run(&[("CARGO", Path::new("/nonexistent/cargo"))]);
    assert!(
        message.contains("needs cargo, and `/nonexistent/cargo` did not start"),
        "{message}"
    );
    assert!(message.contains("https://rustup.rs"), "{message}");

    let message = run(&[("FLEXLOOP_SOURCE", Path::new("/nonexistent"))]);
    assert!(message.contains("needs the flexloop source"), "{message}");
    assert!(message.contains("FLEXLOOP_SOURCE"), "{message}");

    // A source tree whose crates do not build.
    let broken = temp("broken-source");
    for krate in ["runtime", "cli"] {
        std::fs::create_dir_all(broken.join(krate)).unwrap();
        std::fs::write(broken.join(krate).join("Cargo.toml"), "[package\n").unwrap();
    }
    let message = run(&[("FLEXLOOP_SOURCE", &broken)]);
    assert!(
        message.contains("compiling the solver of `lonely_bar` failed"),
        "{message}"
    );
    let log = message
        .split("the build log is ")
        .nth(1)
        .and_then(|rest| rest.split(';').next())
        .unwrap_or_else(|| panic!("no log path in {message}"));
    assert!(
        std::fs::read_to_string(log).unwrap().contains("Cargo.toml"),
        "{log}"
    );
}
