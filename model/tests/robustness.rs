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

#[cfg(unix)]
#[test]
fn a_named_pipe_is_refused_without_waiting_for_a_writer() {
    // Opening a FIFO with no writer blocks forever; the loader must refuse
    // it at once. Loaded on a thread so that a regression fails, not hangs.
    let fifo = scratch("pipe").join("m.toml");
    let _ = std::fs::remove_file(&fifo);
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let (send, receive) = std::sync::mpsc::channel();
    let path = fifo.clone();
    std::thread::spawn(move || send.send(load(&path).map(|_| ()).unwrap_err().0[0].message.clone()));
    let message = receive
        .recv_timeout(std::time::Duration::from_secs(10))
        .expect("the loader waited for a writer");
    assert!(message.contains("it is a named pipe (FIFO)"), "{message}");
    let _ = std::fs::remove_file(&fifo);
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

/// The pendulum with `from` replaced by `to` (which must occur once).
fn edited(from: &str, to: &str) -> String {
    let text = pendulum();
    assert_eq!(text.matches(from).count(), 1, "`{from}`");
    text.replace(from, to)
}

/// Loads the edited pendulum; its one error is at `line:column` and its
/// message equals `message`.
fn expect_error(from: &str, to: &str, line: usize, column: usize, message: &str) -> Diagnostic {
    let (d, rendered) = one_error(&edited(from, to));
    let loc = d.location.expect("located");
    assert_eq!(
        (loc.line, loc.column, d.message.as_str()),
        (line, column, message),
        "{rendered}"
    );
    d
}

#[test]
fn fixed_length_vectors_refuse_extra_entries() {
    let cases = [
        (
            "gravity = [0.0, 0.0, -9.81]",
            "gravity = [0.0, 0.0, -9.81, \"x\"]",
            4,
            11,
            "`gravity`: expected 3 numbers, found 4",
        ),
        (
            "center_of_mass = [0.5, 0.0, 0.0]",
            "center_of_mass = [0.5, 0.0, 0.0, 0.0]",
            9,
            18,
            "`body.center_of_mass`: expected 3 numbers, found 4",
        ),
        (
            "[5.0e-5, 0.083358, 0.083358]",
            "[5.0e-5, 0.083358, 0.083358, 1.0]",
            11,
            21,
            "`body.principal_inertia`: expected 3 numbers, found 4",
        ),
        (
            "axis = [0.0, -1.0, 0.0]",
            "axis = [0.0, -1.0, 0.0, 7]",
            20,
            8,
            "`joint.axis`: expected 3 numbers, found 4",
        ),
        (
            "tip = [1.0, 0.0, 0.0]",
            "tip = [1.0, 0.0, 0.0, 0.0]",
            12,
            17,
            "`body.nodes.tip`: expected 3 numbers, found 4",
        ),
        (
            "[[body]]\n",
            "[ground]\nnodes = { a = [1.0, 2.0, 3.0, 4.0] }\n\n[[body]]\n",
            7,
            15,
            "`ground.nodes.a`: expected 3 numbers, found 4",
        ),
        (
            "axis = [0.0, -1.0, 0.0]",
            "axis = [0.0, -1.0, 0.0]\nrotation = { quaternion = [1.0, 0.0, 0.0, 0.0, 0.0] }",
            21,
            27,
            "`joint.rotation.quaternion`: expected 4 numbers, found 5",
        ),
        (
            "principal_inertia = [5.0e-5, 0.083358, 0.083358]",
            "inertia = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]",
            11,
            11,
            "`body.inertia`: expected 3 rows, found 4",
        ),
        (
            "principal_inertia = [5.0e-5, 0.083358, 0.083358]",
            "inertia = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]",
            11,
            29,
            "`body.inertia`: expected 3 numbers, found 4",
        ),
    ];
    for (from, to, line, column, message) in cases {
        expect_error(from, to, line, column, message);
    }
}

#[test]
fn reserved_names_cannot_name_bodies_or_joints() {
    let (d, rendered) = one_error(&pendulum().replace("\"rod\"", "\"origin\""));
    let loc = d.location.unwrap();
    assert_eq!((loc.line, loc.column), (7, 8), "{rendered}");
    assert_eq!(d.message, "`origin` is reserved and cannot name a body");
    assert!(
        d.help
            .unwrap()
            .contains("choose another name, e.g. `origin_body`")
    );
    let d = expect_error(
        "name = \"pin\"",
        "name = \"ground\"",
        15,
        8,
        "`ground` is reserved and cannot name a joint",
    );
    assert!(d.help.unwrap().contains("`ground` names the inertial frame"));
}

const INITIAL: &str = "initial = { coordinates = [-1.0471975511965976] }";

#[test]
fn a_joint_spring_is_a_table_not_a_positional_list() {
    let d = expect_error(
        INITIAL,
        "spring = [100.0, 1.0, 0.0]",
        21,
        10,
        "`joint.spring`: expected a table like `spring = { stiffness = k, damping = c, rest = θ₀ }`, found an array",
    );
    assert!(d.help.is_some());
    // The documented forms: a number for every dof, or a list with one per dof.
    for spring in [
        "spring = { stiffness = 100.0, damping = 1, rest = 0.1 }",
        "spring = { stiffness = [100.0], damping = [1.0], rest = [0.0] }",
        "spring = { damping = 2 }",
    ] {
        load_str(&edited(INITIAL, spring), "m.toml").unwrap_or_else(|e| panic!("{spring}: {e}"));
    }
    // Any table-valued key refuses an array.
    expect_error(
        INITIAL,
        "initial = [1.0]",
        21,
        11,
        "`joint.initial`: expected a table like `initial = { coordinates = [...] }`, found an array",
    );
}

#[test]
fn format_errors_are_in_the_files_words() {
    expect_error(
        INITIAL,
        "initial = 1979-05-27",
        21,
        11,
        "`joint.initial`: a date/time is not a valid value here",
    );
    expect_error(
        "mass = 1.0",
        "mass = 07:32:00",
        8,
        8,
        "`body.mass`: a date/time is not a valid value here",
    );
    expect_error(
        "mass = 1.0",
        "mass = \"1\"",
        8,
        8,
        "`body.mass`: expected a number, found the string \"1\"",
    );
    expect_error(
        INITIAL,
        "actuated = 1",
        21,
        12,
        "`joint.actuated`: expected `true` or `false`, found the whole number 1",
    );
    expect_error(
        INITIAL,
        "spring = { stiffness = \"x\" }",
        21,
        24,
        "`joint.spring.stiffness`: expected a number or a list of numbers (one per dof), found the string \"x\"",
    );
    let beam = "nodes = { tip = [1.0, 0.0, 0.0] }\n[body.beam]\nlength = 1.0\nelements = 10.0\nmodes = 2\n\
        density = 1.0\nyoungs_modulus = 1.0\nshear_modulus = 1.0\nsection = { shape = \"circle\", diameter = 0.1 }";
    let d = expect_error(
        "nodes = { tip = [1.0, 0.0, 0.0] }",
        beam,
        15,
        12,
        "`body.beam.elements`: expected a whole number, found the number 10.0",
    );
    assert_eq!(
        d.help.as_deref(),
        Some("write the number without a decimal point or exponent, e.g. `10`")
    );
}

#[test]
fn misspelt_fields_and_values_get_a_suggestion() {
    let d = expect_error(
        "kind = \"revolute\"",
        "kind = \"revolut\"",
        16,
        8,
        "`joint.kind`: unknown value \"revolut\"",
    );
    assert_eq!(
        d.help.unwrap(),
        "did you mean \"revolute\"? the values are: \"revolute\", \"hooke\", \"spherical\", \"slider\", \"free\", \"weld\""
    );
    let d = expect_error(
        INITIAL,
        "spring = { stifness = 1.0 }",
        21,
        12,
        "unknown field `joint.spring.stifness`",
    );
    assert_eq!(
        d.help.unwrap(),
        "did you mean `stiffness`? the fields here are: `stiffness`, `damping`, `rest`"
    );
    let d = expect_error("mass = 1.0", "mas = 1.0", 8, 1, "unknown field `body.mas`");
    assert!(
        d.help
            .unwrap()
            .starts_with("did you mean `mass`? the fields here are: `name`, `mass`,")
    );
    let d = expect_error("gravity", "gravty", 4, 1, "unknown field `gravty`");
    assert!(d.help.unwrap().starts_with("did you mean `gravity`?"));
}

#[test]
fn mass_properties_are_range_checked() {
    const PRINCIPAL: &str = "principal_inertia = [5.0e-5, 0.083358, 0.083358]";
    let d = expect_error(
        PRINCIPAL,
        "principal_inertia = [1e308, 1e308, 1e308]",
        11,
        21,
        "principal_inertia has the entry 1e308, out of the range of mass properties (1e-100 to 1e100 in magnitude, or 0)",
    );
    assert!(d.help.unwrap().contains("SI units"));
    expect_error(
        "mass = 1.0",
        "mass = 1e-320",
        8,
        8,
        "mass has the entry 1e-320, out of the range of mass properties (1e-100 to 1e100 in magnitude, or 0)",
    );
    // Each value in range, the parallel-axes inertia about O out of it.
    expect_error(
        "mass = 1.0\ncenter_of_mass = [0.5, 0.0, 0.0]",
        "mass = 1e90\ncenter_of_mass = [1e10, 0.0, 0.0]",
        7,
        8,
        "the inertia about the body origin O (derived from mass, center of mass and inertia) has the entry 1e110, out of the range of mass properties (1e-100 to 1e100 in magnitude, or 0)",
    );
}

#[test]
fn format_errors_of_different_entries_are_reported_together() {
    let text = edited("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0]")
        .replace("mass = 1.0", "mass = \"heavy\"")
        .replace("kind = \"revolute\"", "kind = \"revolut\"")
        + "\n[[body]]\nname = \"bob\"\nmas = 1.0\n";
    let errors = load_str(&text, "m.toml").unwrap_err().0;
    let got: Vec<String> = errors.iter().map(|d| d.short()).collect();
    assert_eq!(
        got,
        [
            "m.toml:4:11: `gravity`: expected 3 numbers, found 2",
            "m.toml:8:8: `body.mass`: expected a number, found the string \"heavy\"",
            "m.toml:16:8: `joint.kind`: unknown value \"revolut\"",
            "m.toml:25:1: unknown field `body.mas`",
        ]
    );
}

#[test]
fn syntax_errors_are_reported_together() {
    let text = edited("mass = 1.0", "mass = 1.0.0").replace("child = \"rod\"", "child = \"rod");
    let errors = load_str(&text, "m.toml").unwrap_err().0;
    let got: Vec<String> = errors.iter().map(|d| d.short()).collect();
    assert_eq!(
        got,
        [
            "m.toml:8:11: invalid float",
            "m.toml:18:13: invalid basic string, expected `\"`"
        ]
    );
}

#[test]
fn format_errors_inside_one_entry_are_reported_together() {
    // Four errors in the one [[body]] (a required key among them, whose
    // removal must not be reported as missing) and two in an inline table
    // of the [[joint]].
    let text = edited("name = \"rod\"", "name = 7")
        .replace("mass = 1.0", "mass = \"heavy\"")
        .replace("center_of_mass = [0.5, 0.0, 0.0]", "center_of_mass = [0.5, 0.0]")
        .replace("nodes = { tip = [1.0, 0.0, 0.0] }", "nodes = { tip = [1.0, 0.0, 0.0] }\ncolour = 1")
        .replace(
            "initial = { coordinates = [-1.0471975511965976] }",
            "initial = { coordinates = \"up\", sped = [0.0] }",
        )
        // A second body really without its name: that one is reported.
        + "\n[[body]]\nmass = 1.0\n";
    let errors = load_str(&text, "m.toml").unwrap_err().0;
    let got: Vec<String> = errors.iter().map(|d| d.short()).collect();
    assert_eq!(
        got,
        [
            "m.toml:7:8: `body.name`: expected a string, found the whole number 7",
            "m.toml:8:8: `body.mass`: expected a number, found the string \"heavy\"",
            "m.toml:9:18: `body.center_of_mass`: expected 3 numbers, found 2",
            "m.toml:13:1: unknown field `body.colour`",
            "m.toml:22:27: `joint.initial.coordinates`: expected an array, found the string \"up\"",
            "m.toml:22:33: unknown field `joint.initial.sped`",
            "m.toml:24:1: `body`: missing field `name`",
        ]
    );
}
