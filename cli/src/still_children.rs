//! `check`'s note on joints whose speeds hold their child still under a
//! turning parent. Joint speeds are the child's absolute rates (efficient
//! variables; mechanisms/README.md, Joints), so speeds left at zero mean
//! "not turning", not "turning along": a tip mass on a spinning hub starts
//! still and swings.

use flexloop_model::{JointKind, Model, Plan};
use flexloop_reference::Reference;
use std::fmt::Write;

/// Relative rates below this (rad/s) are no motion worth a note.
const STILL: f64 = 1e-9;

/// One note per rotational joint with zero initial speeds whose child
/// turns relative to its parent at the initial state, with the speeds that
/// would make it turn along (relative rates zero: the reference's
/// customary-speed rows C, solved on the joint's own block).
pub fn notes(model: &Model, plan: &Plan, reference: &Reference) -> String {
    let state = reference.initial_state();
    let Ok(map) = reference.customary_map(&state.q) else {
        return String::new();
    };
    let relative = &map * &state.u;
    let mut out = String::new();
    for (body, slots) in model.bodies.iter().zip(&plan.layout.bodies) {
        let joint = &body.joint;
        let rotational = matches!(
            joint.kind,
            JointKind::Revolute { .. } | JointKind::Hooke { .. } | JointKind::Spherical
        );
        let r = slots.joint_speeds.clone();
        if !rotational || r.is_empty() || joint.initial_speeds.iter().any(|&s| s != 0.0) {
            continue;
        }
        let rates = relative.rows(r.start, r.len());
        if rates.amax() <= STILL {
            continue;
        }
        let block = map.view((r.start, r.start), (r.len(), r.len())).clone_owned();
        let Some(along) = block.lu().solve(&(-rates)) else {
            continue;
        };
        let along: Vec<String> = along.iter().map(|&v| number(v)).collect();
        let _ = writeln!(
            out,
            "note: joint `{}`: `{}` starts turning at {} rad/s relative to its parent: joint speeds are the \
             child's absolute rates (mechanisms/README.md, Joints), and these are zero\n  = help: if it should \
             turn along, set `initial = {{ speeds = [{}] }}` on joint `{}`",
            joint.name,
            body.name,
            number(rates.norm()),
            along.join(", "),
            joint.name
        );
    }
    out
}

/// `v` to 1e-9, as TOML writes a float (`20.0`, `-0.5`, never `-0.0`).
fn number(v: f64) -> String {
    let x = (v * 1e9).round() / 1e9 + 0.0;
    if x.fract() == 0.0 {
        format!("{x:.1}")
    } else {
        format!("{x}")
    }
}
