//! The corpus of malformed mechanism files: each must fail with exactly the
//! errors its trailing `# expect: [FILE:]LINE:COLUMN: MESSAGE` lines name.

use flexloop_model::load;
use std::path::{Path, PathBuf};

struct Expected {
    /// `None`: the mechanism file itself.
    file: Option<String>,
    line: usize,
    column: usize,
    message: String,
}

fn expectations(text: &str) -> Vec<Expected> {
    text.lines()
        .filter_map(|l| l.strip_prefix("# expect: "))
        .map(|e| {
            let (file, rest) = match e.split_once(':') {
                Some((f, rest)) if f.parse::<usize>().is_err() => (Some(f.to_string()), rest),
                _ => (None, e),
            };
            let mut parts = rest.splitn(3, ':').map(str::trim);
            let mut number = || {
                parts
                    .next()
                    .and_then(|n| n.parse().ok())
                    .unwrap_or_else(|| panic!("malformed `{e}`"))
            };
            let (line, column) = (number(), number());
            let message = parts
                .next()
                .unwrap_or_else(|| panic!("malformed `{e}`"))
                .to_string();
            Expected {
                file,
                line,
                column,
                message,
            }
        })
        .collect()
}

fn corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/invalid");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_malformed_file_reports_its_errors_at_their_positions() {
    let files = corpus();
    assert!(files.len() >= 30, "the corpus has {} files", files.len());
    let mut failures = Vec::new();
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let expected = expectations(&text);
        assert!(!expected.is_empty(), "{} has no `# expect:` line", path.display());
        let errors = match load(path) {
            Ok(_) => {
                failures.push(format!("{}: loaded without error", path.display()));
                continue;
            }
            Err(e) => e.0,
        };
        let actual: Vec<String> = errors.iter().map(|d| d.short()).collect();
        let matches = errors.len() == expected.len()
            && errors.iter().zip(&expected).all(|(d, x)| {
                let file_ok = match &x.file {
                    None => d.file == *path,
                    Some(f) => d.file.ends_with(f),
                };
                let loc = d.location.expect("every corpus error has a location");
                file_ok && (loc.line, loc.column) == (x.line, x.column) && d.message.contains(&x.message)
            });
        if !matches {
            failures.push(format!(
                "{}:\n  got      {}",
                path.display(),
                actual.join("\n           ")
            ));
        }
        for d in &errors {
            // What is wrong and how to fix it, with the offending line shown.
            assert!(
                d.help.as_ref().is_some_and(|h| !h.is_empty()),
                "{}: no help",
                d.short()
            );
            let rendered = d.to_string();
            assert!(
                rendered.contains('^') && rendered.contains("= help:"),
                "{rendered}"
            );
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} files differ:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

#[test]
fn a_missing_file_is_an_error_not_a_panic() {
    let err = load("no/such/mechanism.toml").unwrap_err();
    assert_eq!(err.0.len(), 1);
    assert!(err.0[0].location.is_none() && err.0[0].message.contains("cannot read"));
}
