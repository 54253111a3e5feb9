//! Every bundled mechanism and the documented example are valid.

use flexloop_model::{Plan, load, load_str};
use std::path::Path;

fn mechanisms() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms")
}

#[test]
fn every_bundled_mechanism_is_valid() {
    let mut count = 0;
    for entry in std::fs::read_dir(mechanisms()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let model = load(&path).unwrap_or_else(|e| panic!("{}:\n{e}", path.display()));
            let plan = Plan::new(&model);
            assert_eq!(plan.order.len(), model.bodies.len());
            count += 1;
        }
    }
    assert!(count >= 6, "found {count} mechanisms");
}

/// The ```toml blocks of mechanisms/README.md that start with `# example:`.
#[test]
fn documented_example_is_valid_and_uses_every_kind_of_element() {
    let doc = std::fs::read_to_string(mechanisms().join("README.md")).unwrap();
    let blocks: Vec<&str> = doc
        .split("```toml\n")
        .skip(1)
        .filter_map(|b| b.split("```").next())
        .filter(|b| b.starts_with("# example:"))
        .collect();
    assert!(!blocks.is_empty(), "no example in mechanisms/README.md");
    for b in blocks {
        let model = load_str(b, mechanisms().join("example.toml")).unwrap_or_else(|e| panic!("{e}"));
        let plan = Plan::new(&model);
        // The documented example shows every body source, every element kind and a loop.
        assert!(model.bodies.iter().any(|b| b.is_flexible()));
        assert_eq!(model.loops.len(), 1);
        assert_eq!((model.springs.len(), model.loads.len()), (1, 1));
        // mast 1 + boom Hooke 2 + payload 3 + stay 3 + panel weld 0 joint speeds,
        // 4 + 1 modes, minus a spherical loop's 3 constraints.
        assert_eq!(plan.layout.speeds, 9 + 5);
        assert_eq!(plan.mobility(), 11);
        // slew.r and luff.r1 (r2 is prescribed), then the wind force.
        let inputs: Vec<&str> = plan.layout.inputs.iter().map(|i| i.name.as_str()).collect();
        assert_eq!(inputs, ["slew.r", "luff.r1", "wind.fx", "wind.fy", "wind.fz"]);
    }
}
