//! Operation counts of every bundled and test mechanism (and of the
//! smaller ones' unrolled Jacobians) against a committed snapshot (`tests/golden/operation_counts.txt`): a count that
//! grows fails until re-blessed with
//! `FLEXLOOP_BLESS=1 cargo test -p flexloop-codegen --test operation_counts`
//! (a count that shrinks is reported, to be blessed as the new floor).
//! Also: the matrices the generator gets from its graph's linear structure
//! cost little beside one derivative evaluation, and every value passed
//! between the generated steps has a name from the algorithm.

use flexloop_codegen::{Options, generate, report_only};
use std::collections::BTreeMap;
use std::path::Path;

fn root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The bundled mechanisms and the reference's test mechanisms.
fn mechanisms() -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = ["mechanisms", "reference/tests/data"]
        .iter()
        .flat_map(|d| std::fs::read_dir(root().join(d)).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

/// Mechanisms up to this many `derivatives` operations also have their
/// unrolled Jacobian's counted (tracing it is O(n) times the graph).
const JACOBIAN_COUNTED: u64 = 3_000;

#[test]
fn operation_counts_never_grow_unnoticed() {
    let snapshot = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/operation_counts.txt");
    let committed: BTreeMap<String, Vec<u64>> = std::fs::read_to_string(&snapshot)
        .unwrap_or_default()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let mut w = l.split('#').next().unwrap_or_default().split_whitespace();
            let name = w.next()?.to_string();
            Some((name, w.map(|x| x.parse().unwrap()).collect()))
        })
        .collect();
    let mut text =
        String::from("# mechanism, then operations of: derivatives, then each other method as named\n");
    let (mut grown, mut shrunk) = (Vec::new(), Vec::new());
    for file in mechanisms() {
        let Ok(model) = flexloop_model::load(&file) else {
            continue;
        };
        let r = report_only(&model, &Options::default()).unwrap();
        let mut entries = vec![(model.name.clone(), r.methods.clone())];
        // The unrolled Jacobians of the smaller mechanisms (a child's
        // inertia passing its tangent to its parent's bias shows here).
        if r.derivative_flops <= JACOBIAN_COUNTED {
            let options = Options {
                jacobian: true,
                ..Options::default()
            };
            let j = report_only(&model, &options).unwrap();
            let unrolled: Vec<_> = j.methods.into_iter().filter(|(m, _)| *m == "jacobian").collect();
            entries.push((format!("{}:jacobian", model.name), unrolled));
        }
        for (name, methods) in &entries {
            let counts: Vec<String> = methods.iter().map(|(_, f)| f.to_string()).collect();
            let labels: Vec<String> = methods.iter().map(|(m, f)| format!("{m}={f}")).collect();
            text.push_str(&format!("{name} {}  # {}\n", counts.join(" "), labels.join(" ")));
            match committed.get(name) {
                Some(old) => {
                    for ((m, new), old) in methods.iter().zip(old) {
                        if new > old {
                            grown.push(format!("{name} {m}: {old} → {new}"));
                        } else if new < old {
                            shrunk.push(format!("{name} {m}: {old} → {new}"));
                        }
                    }
                }
                None => grown.push(format!("{name}: not in the snapshot")),
            }
        }
        // W(q) and A_c(q) straight from the graph's linear structure, not
        // one kinematics pass per speed.
        let method = |name: &str| r.methods.iter().find(|(m, _)| *m == name).map_or(0, |(_, f)| *f);
        let d = method("derivatives") as f64;
        assert!(
            method("rate_matrix") as f64 <= 0.3 * d,
            "{}: rate_matrix {} vs derivatives {d}",
            model.name,
            method("rate_matrix")
        );
        assert!(
            method("constraints") as f64 <= 1.5 * d,
            "{}: constraints {} vs derivatives {d}",
            model.name,
            method("constraints")
        );
    }
    if std::env::var_os("FLEXLOOP_BLESS").is_some() {
        std::fs::write(&snapshot, text).unwrap();
        return;
    }
    if !shrunk.is_empty() {
        eprintln!(
            "operation counts that shrank (bless to make them the new floor):\n  {}",
            shrunk.join("\n  ")
        );
    }
    assert!(
        grown.is_empty(),
        "operation counts grew:\n  {}\nif that is intended, refresh with: FLEXLOOP_BLESS=1 cargo test -p flexloop-codegen --test operation_counts",
        grown.join("\n  ")
    );
}

#[test]
fn values_passed_between_steps_are_named() {
    for file in mechanisms() {
        let Ok(model) = flexloop_model::load(&file) else {
            continue;
        };
        let g = generate(&model, &Options::default()).unwrap();
        assert_eq!(
            g.unnamed_exports, 0,
            "{}: values passed between steps without a name",
            model.name
        );
    }
}
