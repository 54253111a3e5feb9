//! The tree: one inboard joint per body, rooted at ground, no cycles.

use super::check::Checker;
use super::names::NodeTable;
use crate::mechanism::BodyId;
use crate::schema::{RawBody, RawJoint};
use toml::Spanned;

/// Checks the tree structure from the joints' `parent`/`child` names alone
/// (so that an error inside one joint does not cascade). Returns, for each
/// body, the index of its one inboard joint.
pub fn inboard_joints(
    ck: &mut Checker,
    bodies: &[Spanned<RawBody>],
    joints: &[Spanned<RawJoint>],
    table: &NodeTable,
) -> Option<Vec<usize>> {
    // A child written as a node (`body.node`) is reported by the joint check;
    // counting it for its body here avoids a second, misleading error.
    let child_of = |j: &RawJoint| table.body_id(owner(j.child.get_ref()));
    let mut inboard: Vec<Option<usize>> = vec![None; bodies.len()];
    let mut ok = true;
    for (ji, j) in joints.iter().enumerate() {
        let Some(b) = child_of(j.get_ref()) else { continue };
        match inboard[b] {
            None => inboard[b] = Some(ji),
            Some(first) => {
                let line = ck.src.locate(joints[first].get_ref().name.span().start).line;
                let raw = j.get_ref();
                ck.error(
                    raw.child.span(),
                    format!(
                        "body `{}` already has inboard joint `{}` (line {line}); a body has exactly one",
                        raw.child.get_ref(),
                        joints[first].get_ref().name.get_ref()
                    ),
                    "to close a structural loop, declare this connection as a [[loop]]",
                );
                ok = false;
            }
        }
    }
    for (b, body) in bodies.iter().enumerate() {
        // A duplicate name is already reported; its joints count for the first body.
        let duplicate = table.body_id(body.get_ref().name.get_ref()) != Some(b);
        if inboard[b].is_none() && !duplicate {
            let name = body.get_ref().name.get_ref();
            ck.error(
                body.get_ref().name.span(),
                format!("body `{name}` has no inboard joint"),
                format!("add a [[joint]] with child = \"{name}\" (kind = \"free\" and parent = \"ground\" if it floats)"),
            );
            ok = false;
        }
    }
    let parent_owner = |j: usize| -> Option<Option<BodyId>> {
        let p = owner(joints[j].get_ref().parent.get_ref());
        if p == "ground" {
            Some(None)
        } else {
            table.body_id(p).map(Some)
        }
    };
    if !bodies.is_empty() && !(0..joints.len()).any(|j| parent_owner(j) == Some(None)) {
        let at = joints
            .first()
            .map_or_else(|| bodies[0].get_ref().name.span(), |j| j.get_ref().parent.span());
        ck.error(
            at,
            "no joint attaches the mechanism to ground",
            "give the root body a joint with parent = \"ground\" (kind = \"free\" if it floats)",
        );
        ok = false;
    }
    // Follow parents from every body; a walk that returns to a body on its
    // own path has found a cycle. Each cycle is reported once.
    let mut state = vec![0u8; bodies.len()]; // 0 new, 1 on the current path, 2 done
    for start in 0..bodies.len() {
        let mut path = Vec::new();
        let mut b = start;
        loop {
            if state[b] == 2 {
                break;
            }
            if state[b] == 1 {
                let at = path.iter().position(|&x| x == b).unwrap_or(0);
                let cycle = &path[at..];
                let names: Vec<&str> = cycle
                    .iter()
                    .chain(std::iter::once(&b))
                    .map(|&x| bodies[x].get_ref().name.get_ref().as_str())
                    .collect();
                let first = *cycle.iter().min().unwrap_or(&b);
                let j = inboard[first].unwrap_or(0);
                ck.error(
                    joints[j].get_ref().parent.span(),
                    format!("tree joints form a cycle: {}", names.join(" → ")),
                    "every body must lead back to ground through its parents; declare one of these joints as a [[loop]]",
                );
                ok = false;
                break;
            }
            state[b] = 1;
            path.push(b);
            match inboard[b].and_then(parent_owner) {
                // A joint from a body to itself is reported by the joint check.
                Some(Some(p)) if p != b => b = p,
                _ => break,
            }
        }
        for x in path {
            state[x] = 2;
        }
    }
    if !ok {
        return None;
    }
    Some(inboard.into_iter().flatten().collect())
}

/// `body` of `body.node`.
fn owner(reference: &str) -> &str {
    reference.split_once('.').map_or(reference, |(o, _)| o)
}
