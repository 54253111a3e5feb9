//! Loop (cut) joints.

use super::check::Checker;
use super::names::NodeTable;
use super::rotation::rotation;
use crate::mechanism::{LoopJoint, LoopKind};
use crate::schema::{LoopKindName, RawLoop, Vec3};
use nalgebra::{Rotation3, Vector3};
use toml::Spanned;

pub fn loop_joint(ck: &mut Checker, l: &Spanned<RawLoop>, table: &NodeTable) -> Option<LoopJoint> {
    let raw = l.get_ref();
    let name = raw.name.get_ref();
    let a = table.resolve(ck, &raw.a, "loop end a");
    let b = table.resolve(ck, &raw.b, "loop end b");
    let kind = kind(ck, raw);
    let (a, b, kind) = (a?, b?, kind?);
    if a.body == b.body {
        ck.error(
            raw.b.span(),
            format!(
                "loop `{name}` connects `{}` to itself",
                raw.a.get_ref().split('.').next().unwrap_or("")
            ),
            "a loop joins two different bodies, or a body and ground",
        );
        return None;
    }
    let fixed = match &raw.rotation {
        Some(r) if kind == LoopKind::Spherical => {
            ck.error(
                r.span(),
                "`rotation` is not used by a spherical loop (it constrains positions only)",
                "remove `rotation`",
            );
            None
        }
        Some(r) => rotation(ck, r, "loop rotation"),
        None => Some(Rotation3::identity()),
    };
    Some(LoopJoint {
        name: name.clone(),
        a,
        b,
        kind,
        rotation: fixed?,
    })
}

fn kind(ck: &mut Checker, raw: &RawLoop) -> Option<LoopKind> {
    let name = *raw.kind.get_ref();
    let context = format!("a {} loop", format!("{name:?}").to_lowercase());
    let at = raw.kind.span();
    let unused = |ck: &mut Checker, axis: bool, axes: bool, components: bool| {
        if !axis {
            ck.forbid(&raw.axis, "axis", &context);
        }
        if !axes {
            ck.forbid(&raw.axes, "axes", &context);
        }
        if !components {
            ck.forbid(&raw.translations, "translations", &context);
            ck.forbid(&raw.rotations, "rotations", &context);
        }
        (axis || raw.axis.is_none())
            && (axes || raw.axes.is_none())
            && (components || (raw.translations.is_none() && raw.rotations.is_none()))
    };
    match name {
        LoopKindName::Spherical => unused(ck, false, false, false).then_some(LoopKind::Spherical),
        LoopKindName::Weld => unused(ck, false, false, false).then_some(LoopKind::Weld),
        LoopKindName::Revolute => {
            let clean = unused(ck, true, false, false);
            let axis = ck.require(&raw.axis, "axis", &context, at)?;
            let axis = ck.unit(axis, "loop axis")?;
            clean.then_some(LoopKind::Revolute { axis })
        }
        LoopKindName::Hooke => {
            let clean = unused(ck, false, true, false);
            let axes = ck.require(&raw.axes, "axes", &context, at)?;
            if axes.get_ref().len() != 2 {
                ck.error(
                    axes.span(),
                    format!("a hooke loop needs 2 axes, found {}", axes.get_ref().len()),
                    "give axes = [[first], [second]], two orthogonal unit vectors",
                );
                return None;
            }
            let a = ck.orthonormal(axes.get_ref(), "loop axis")?;
            clean.then_some(LoopKind::Hooke { axes: [a[0], a[1]] })
        }
        LoopKindName::Components => {
            let clean = unused(ck, false, false, true);
            let list = |ck: &mut Checker,
                        f: &Option<Spanned<Vec<Spanned<Vec3>>>>,
                        what: &str|
             -> Option<Vec<Vector3<f64>>> {
                let Some(f) = f else { return Some(Vec::new()) };
                if f.get_ref().len() > 3 {
                    ck.error(
                        f.span(),
                        format!("at most 3 {what} directions, found {}", f.get_ref().len()),
                        "three orthogonal directions already span space",
                    );
                    return None;
                }
                ck.orthonormal(f.get_ref(), &format!("constrained {what} direction"))
            };
            let t = list(ck, &raw.translations, "translation");
            let r = list(ck, &raw.rotations, "rotation");
            let (translations, rotations) = (t?, r?);
            if translations.is_empty() && rotations.is_empty() {
                ck.error(
                    at,
                    "a components loop constrains no component",
                    "list constrained directions in `translations` and/or `rotations`",
                );
                return None;
            }
            if rotations.len() == 1 {
                // With two relative rotations left free, a constraint on the
                // rotation rate about a direction fixed in a is not the rate of
                // any position constraint (finite rotations do not commute), so
                // loop closure could not be enforced.
                let span = raw.rotations.as_ref().map_or(at, |r| r.span());
                ck.error(
                    span,
                    "a single constrained rotation component is not integrable: it cannot be closed at position level",
                    "constrain two rotations (one free axis, as a revolute loop) or three; for a cross-piece use kind = \"hooke\"",
                );
                return None;
            }
            clean.then_some(LoopKind::Components {
                translations,
                rotations,
            })
        }
    }
}
