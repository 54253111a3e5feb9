//! Force elements: point-to-point spring-dampers and external node loads.

use super::check::Checker;
use super::names::NodeTable;
use crate::mechanism::{LoadFrame, NodeLoad, PointSpring};
use crate::schema::{RawLoad, RawSpring};
use toml::Spanned;

pub fn spring(ck: &mut Checker, s: &Spanned<RawSpring>, table: &NodeTable) -> Option<PointSpring> {
    let raw = s.get_ref();
    let a = table.resolve(ck, &raw.a, "spring end a");
    let b = table.resolve(ck, &raw.b, "spring end b");
    let stiffness = ck.non_negative(&raw.stiffness, "spring stiffness");
    let damping = match &raw.damping {
        Some(d) => ck.non_negative(d, "spring damping"),
        None => Some(0.0),
    };
    let rest_length = ck.non_negative(&raw.rest_length, "rest_length");
    let (a, b) = (a?, b?);
    if a == b || (a.body.is_none() && b.body.is_none()) {
        ck.error(
            raw.b.span(),
            format!(
                "spring `{}` has both ends fixed to the same point or to ground",
                raw.name.get_ref()
            ),
            "connect two different nodes, at least one on a body",
        );
        return None;
    }
    Some(PointSpring {
        name: raw.name.get_ref().clone(),
        a,
        b,
        stiffness: stiffness?,
        damping: damping?,
        rest_length: rest_length?,
    })
}

pub fn load(ck: &mut Checker, l: &Spanned<RawLoad>, table: &NodeTable) -> Option<NodeLoad> {
    let raw = l.get_ref();
    let node = table.resolve(ck, &raw.node, "load node")?;
    if node.body.is_none() {
        ck.error(
            raw.node.span(),
            "a load on ground does nothing",
            "apply the load at a body node",
        );
        return None;
    }
    let flag = |f: &Option<Spanned<bool>>| f.as_ref().is_some_and(|f| *f.get_ref());
    let (force, torque) = (flag(&raw.force), flag(&raw.torque));
    if !force && !torque {
        ck.error(
            raw.name.span(),
            format!("load `{}` applies neither force nor torque", raw.name.get_ref()),
            "set force = true and/or torque = true",
        );
        return None;
    }
    Some(NodeLoad {
        name: raw.name.get_ref().clone(),
        node,
        force,
        torque,
        frame: raw.frame.as_ref().map_or(LoadFrame::Body, |f| *f.get_ref()),
    })
}
