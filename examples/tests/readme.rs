//! The README's embedding snippet is the code compiled in `src/readme.rs`.

#[test]
fn the_readme_shows_the_compiled_snippet() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let source = std::fs::read_to_string(root.join("src/readme.rs")).unwrap();
    let snippet = source
        .split("// README snippet begin\n")
        .nth(1)
        .and_then(|rest| rest.split("// README snippet end\n").next())
        .expect("src/readme.rs marks its snippet");
    let readme = std::fs::read_to_string(root.join("../README.md")).unwrap();
    assert!(
        readme.contains(snippet),
        "README.md must show src/readme.rs's snippet verbatim:\n{snippet}"
    );
}
