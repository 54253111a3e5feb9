//! Hostile or malformed input gets a located, readable error: never a
//! panic, an unbounded read or a silent acceptance.

use flexloop_model::{Diagnostic, load, load_str};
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

/// A scratch folder of this test process.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flexloop-robust-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A one-body mechanism reading its modal data from `file`.
fn modal_mechanism(file: &str) -> String {
    format!(
        "[[body]]\nname = \"plate\"\nmodal_file = \"{file}\"\n\n[[joint]]\nname = \"pin\"\nkind = \"weld\"\nparent = \"ground\"\nchild = \"plate\"\n"
    )
}

#[cfg(unix)]
#[test]
fn an_endless_file_is_refused_at_the_size_limit() {
    let errors = load("/dev/zero").unwrap_err().0;
    assert_eq!(errors.len(), 1);
    assert_eq!(
        errors[0].message,
        "cannot read the file: it is larger than 64 MiB, the largest file read"
    );
    let (d, _) = one_error(&modal_mechanism("/dev/zero"));
    let loc = d.location.unwrap();
    assert_eq!((loc.line, loc.column), (3, 14));
    assert_eq!(
        d.message,
        "cannot read modal file `/dev/zero`: it is larger than 64 MiB, the largest file read"
    );
}

#[test]
fn the_size_limit_counts_bytes() {
    use flexloop_model::diagnostic::ReadError;
    let path = scratch("limit").join("m.toml");
    std::fs::write(&path, "name = \"x\"\n").unwrap();
    assert!(flexloop_model::Source::read_limited(&path, 11).is_ok());
    let e = flexloop_model::Source::read_limited(&path, 10).unwrap_err();
    assert!(matches!(e, ReadError::TooLarge { limit: 10 }), "{e:?}");
    assert_eq!(e.to_string(), "it is larger than 10 bytes, the largest file read");
}

#[test]
fn invalid_utf8_names_its_byte_offset_line_and_column() {
    let dir = scratch("utf8");
    let mut bytes = pendulum().into_bytes();
    let at = bytes.windows(5).position(|w| w == b"rod\"\n").unwrap() + 1;
    bytes[at] = 0xff; // name = "r\xffd"
    std::fs::write(dir.join("pendulum.toml"), &bytes).unwrap();
    let errors = load(dir.join("pendulum.toml")).unwrap_err().0;
    assert_eq!(errors.len(), 1);
    let d = &errors[0];
    let loc = d.location.unwrap();
    assert_eq!((loc.line, loc.column), (7, 10), "{d}");
    assert_eq!(
        d.message,
        format!("the file is not UTF-8 text: byte 0xff at byte offset {at} (line 7, column 10)")
    );
    assert!(d.to_string().contains("7 | name = \"r\u{fffd}d\""), "{d}");

    // In a modal file: located there, naming the body that read it.
    std::fs::write(dir.join("bad.modal.toml"), b"modes = 1\nmass = \"\xc3\x28\"\n").unwrap();
    let errors = load_str(&modal_mechanism("bad.modal.toml"), dir.join("m.toml"))
        .unwrap_err()
        .0;
    assert_eq!(errors.len(), 1);
    let d = &errors[0];
    assert_eq!(d.file, dir.join("bad.modal.toml"));
    let loc = d.location.unwrap();
    assert_eq!((loc.line, loc.column), (2, 9), "{d}");
    assert!(
        d.message
            .contains("byte 0xc3 at byte offset 18 (line 2, column 9)"),
        "{d}"
    );
    let m = dir.join("m.toml");
    assert_eq!(
        d.note.as_deref(),
        Some(format!("modal data of body `plate` (modal_file at {}:3:14)", m.display()).as_str())
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn errors_in_a_modal_file_name_the_body_that_read_it() {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/invalid");
    let path = corpus.join("modal_file_error.toml");
    let errors = load(&path).unwrap_err().0;
    assert_eq!(errors.len(), 1);
    let d = &errors[0];
    assert!(d.file.ends_with("data/bad.modal.toml"));
    let note = format!(
        "modal data of body `plate` (modal_file at {}:3:14)",
        path.display()
    );
    assert_eq!(d.note.as_deref(), Some(note.as_str()));
    assert!(d.to_string().contains(&format!("  = note: {note}\n")), "{d}");
}
