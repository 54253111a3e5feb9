//! `find` returns the compiled solver a mechanism file generates, and only
//! that one: the digest of every bundled file picks its own module, and an
//! edited file (one parameter changed) picks none.

use flexloop_generated::{find, names};
use flexloop_runtime::Solver;
use flexloop_runtime::compiled::{Compiled, Visit};
use std::path::Path;

/// Reports the name of the module found.
struct Name;

impl Visit for Name {
    type Output = &'static str;
    fn visit<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
        self,
        compiled: Compiled<'_, S, NQ, NU, NC, NI, NP>,
    ) -> &'static str
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        compiled.name
    }
}

fn digest(model: &flexloop_model::Model) -> u64 {
    flexloop_codegen::generate(model, &flexloop_codegen::Options::default())
        .expect("generates")
        .digest
}

#[test]
fn each_bundled_file_finds_its_own_solver() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms");
    // Every mechanism file in mechanisms/ is compiled in.
    let mut files: Vec<String> = std::fs::read_dir(&root)
        .expect("mechanisms/")
        .filter_map(|e| {
            let path = e.ok()?.path();
            let toml = path.extension()? == "toml";
            toml.then(|| path.file_stem()?.to_str().map(str::to_owned))?
        })
        .collect();
    let mut compiled: Vec<String> = names().iter().map(|n| n.to_string()).collect();
    files.sort();
    compiled.sort();
    assert_eq!(compiled, files);
    for &name in names() {
        let model = flexloop_model::load(root.join(format!("{name}.toml"))).expect("loads");
        assert_eq!(find(digest(&model), Name).ok(), Some(name), "{name}");
    }
}

#[test]
fn an_edited_file_finds_none() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms/pendulum.toml");
    let text = std::fs::read_to_string(&path).expect("reads");
    let edited = text.replacen("mass = ", "mass = 1.5 * 0 + ", 0);
    assert_eq!(edited, text, "replacen(…, 0) must leave the text alone");
    // Change the value of gravity, nothing else.
    let edited = text.replacen("-9.81", "-9.80", 1);
    assert_ne!(edited, text, "pendulum.toml states gravity as -9.81");
    let model = flexloop_model::load_str(&edited, path.as_path()).expect("loads");
    assert!(find(digest(&model), Name).is_err());
}

#[test]
fn a_renamed_copy_finds_the_bundled_solver() {
    // The same text under another name and folder: the file name is in the
    // generated header, but it does not determine the solver.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms/four_bar.toml");
    let text = std::fs::read_to_string(&path).expect("reads");
    let copy = Path::new("/somewhere/else/my_four_bar.toml");
    let model = flexloop_model::load_str(&text, copy).expect("loads");
    assert_eq!(find(digest(&model), Name).ok(), Some("four_bar"));
}
