//! Hostile or malformed input gets a located, readable error: never a
//! panic, an unbounded read or a silent acceptance.

use flexloop_model::{Diagnostic, load_str};
use std::path::{Path, PathBuf};

fn mechanisms() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms")
}

fn pendulum() -> String {
    std::fs::read_to_string(mechanisms().join("pendulum.toml")).unwrap()
}

/// The one error of loading `text`, rendered in full too.
fn one_error(text: &str) -> (Diagnostic, String) {
    let errors = load_str(text, mechanisms().join("m.toml"))
        .expect_err("must not load")
        .0;
    assert_eq!(errors.len(), 1, "{errors:#?}");
    let d = errors.into_iter().next().unwrap();
    let rendered = d.to_string();
    (d, rendered)
}

#[test]
fn an_error_past_column_65535_renders_a_window_of_its_line() {
    let text = pendulum().replace(
        "name = \"pendulum\"",
        &format!("name = \"pendulum\"{}x = 1", " ".repeat(70_000)),
    );
    let (d, rendered) = one_error(&text);
    let column = "name = \"pendulum\"".len() + 70_000 + 1;
    let loc = d.location.unwrap();
    assert_eq!((loc.line, loc.column), (2, column), "{rendered}");
    assert!(
        rendered.contains(&format!("(column {column}; the line is cut to fit)")),
        "{rendered}"
    );
    assert!(rendered.contains("x = 1"), "{rendered}");
    assert!(rendered.len() < 1000, "{rendered}");
}
