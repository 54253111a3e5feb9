//! Mechanism file → checked [`Model`], or every error found, each naming
//! file, line and column, what is wrong and how to fix it.

mod body;
mod check;
mod force;
mod joint;
mod loops;
mod modal;
mod names;
mod parse;
mod rotation;
mod tree;

pub use check::AXIS_TOL;
pub use names::{is_identifier, is_keyword};

use crate::diagnostic::{Diagnostics, Source};
use crate::mechanism::{Body, GroundNode, Model, ORIGIN_NODE};
use crate::schema::{Named, RawMechanism};
use check::Checker;
use nalgebra::Vector3;
use names::{Namespace, NodeTable};
pub(crate) use parse::parse;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Reads and checks a mechanism file; a `.urdf` file is imported first
/// ([`crate::urdf`]).
pub fn load(path: impl AsRef<Path>) -> Result<Model, Diagnostics> {
    let src = Source::read(path.as_ref())?;
    if path
        .as_ref()
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
    {
        return load_urdf(&src).map(|(model, _)| model);
    }
    check_source(&src)
}

/// A URDF robot imported ([`crate::urdf::import`]) and checked like a
/// mechanism file, with the imported text.
pub fn load_urdf(src: &Source) -> Result<(Model, crate::urdf::Imported), Diagnostics> {
    let imported = crate::urdf::import(src)?;
    match check_source(&Source::new(&src.path, imported.toml.as_str())) {
        Ok(model) => Ok((model, imported)),
        Err(Diagnostics(errors)) => {
            let note = format!(
                "the position is in the mechanism file imported from the URDF; `flexloop import urdf {}` writes it",
                src.path.display()
            );
            Err(Diagnostics(
                errors.into_iter().map(|d| d.with_note(note.clone())).collect(),
            ))
        }
    }
}

/// Checks mechanism text; `path` names it in diagnostics and anchors
/// relative modal-file paths.
pub fn load_str(text: &str, path: impl Into<PathBuf>) -> Result<Model, Diagnostics> {
    check_source(&Source::new(path, text))
}

fn check_source(src: &Source) -> Result<Model, Diagnostics> {
    let raw: RawMechanism = parse(src).map_err(Diagnostics)?;
    let mut ck = Checker::new(src);
    let model = check(&mut ck, &raw);
    match model {
        Some(m) if ck.errors.is_empty() => Ok(m),
        _ => Err(Diagnostics(ck.errors)),
    }
}

fn check(ck: &mut Checker, raw: &RawMechanism) -> Option<Model> {
    let src = ck.src;
    let dir = src.path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let name = mechanism_name(ck, raw);
    let gravity = match &raw.gravity {
        Some(g) => ck.vector(g, "gravity"),
        None => Some(Vector3::zeros()),
    };
    let mut ground = vec![GroundNode {
        name: ORIGIN_NODE.to_string(),
        position: Vector3::zeros(),
    }];
    for (n, p) in raw.ground.iter().flat_map(|g| &g.get_ref().nodes) {
        if body::node_name(ck, n)
            && let Some(position) = ck.vector(p, "ground node position")
        {
            ground.push(GroundNode {
                name: n.get_ref().clone(),
                position,
            });
        }
    }
    let mut names = Namespace::default();
    if raw.bodies.is_empty() {
        ck.error(
            0..0,
            "the mechanism has no bodies",
            "add a [[body]] and a [[joint]] that attaches it",
        );
        return None;
    }
    let bodies = each(ck, &mut names, &raw.bodies, "body", |ck, b| {
        body::body(ck, b, &dir)
    });
    let table = NodeTable {
        ground: ground.iter().map(|g| g.name.clone()).collect(),
        bodies: raw
            .bodies
            .iter()
            .zip(&bodies)
            .map(|(r, b)| {
                (
                    r.get_ref().name.get_ref().clone(),
                    b.as_ref()
                        .map(|b| b.nodes.iter().map(|n| n.name.clone()).collect()),
                )
            })
            .collect(),
    };
    let joints = each(ck, &mut names, &raw.joints, "joint", |ck, j| {
        joint::joint(ck, j, &table)
    });
    let inboard = tree::inboard_joints(ck, &raw.bodies, &raw.joints, &table);
    let loops = all(each(ck, &mut names, &raw.loops, "loop", |ck, l| {
        loops::loop_joint(ck, l, &table)
    }));
    let springs = all(each(ck, &mut names, &raw.springs, "spring", |ck, s| {
        force::spring(ck, s, &table)
    }));
    let loads = all(each(ck, &mut names, &raw.loads, "load", |ck, l| {
        force::load(ck, l, &table)
    }));
    let inboard = inboard?;
    let mut joints = joints;
    let bodies = bodies
        .into_iter()
        .zip(inboard)
        .map(|(b, j)| {
            let (joint, child) = joints[j].take()?;
            let b = b?;
            // Duplicate body names (already an error) map two bodies to one id.
            debug_assert!(!ck.errors.is_empty() || table.body_id(&b.name) == Some(child));
            Some(Body {
                name: b.name,
                mass: b.mass,
                modal: b.modal,
                nodes: b.nodes,
                joint,
                initial_modal: b.initial_modal,
                initial_modal_speeds: b.initial_modal_speeds,
                kinematics: b.kinematics,
                source: b.source,
            })
        })
        .collect::<Vec<_>>();
    Some(Model {
        name: name?,
        description: raw.description.clone().unwrap_or_default(),
        source: src.path.clone(),
        gravity: gravity?,
        ground,
        bodies: all(bodies)?,
        loops: loops?,
        springs: springs?,
        loads: loads?,
    })
}

/// Declares each element's name and checks the element; `None` marks failures.
fn each<R: Named, T>(
    ck: &mut Checker,
    names: &mut Namespace,
    items: &[Spanned<R>],
    what: &'static str,
    mut check: impl FnMut(&mut Checker, &Spanned<R>) -> Option<T>,
) -> Vec<Option<T>> {
    items
        .iter()
        .map(|item| {
            let named = names.declare(ck, item.get_ref().name(), what);
            check(ck, item).filter(|_| named)
        })
        .collect()
}

/// All present, or none.
fn all<T>(items: Vec<Option<T>>) -> Option<Vec<T>> {
    items.into_iter().collect()
}

/// `name = "..."`, else the file stem; an identifier either way.
fn mechanism_name(ck: &mut Checker, raw: &RawMechanism) -> Option<String> {
    if let Some(n) = &raw.name {
        if !names::check_name(ck, n, "mechanism") {
            return None;
        }
        if names::is_keyword(n.get_ref()) {
            ck.error(
                n.span(),
                format!(
                    "mechanism name `{}` is a Rust keyword; it names the generated module",
                    n.get_ref()
                ),
                "choose another name, e.g. with a suffix: `name = \"my_mechanism\"`",
            );
            return None;
        }
        return Some(n.get_ref().clone());
    }
    let stem = ck.src.path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    if is_identifier(stem) && !names::is_keyword(stem) {
        return Some(stem.to_string());
    }
    ck.error(
        0..0,
        format!("the file name `{stem}` is not an identifier (or is a Rust keyword), so it cannot name the mechanism"),
        "add `name = \"my_mechanism\"` at the top of the file",
    );
    None
}
