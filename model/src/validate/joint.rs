//! Tree joints.

use super::check::{Checker, fmt_list};
use super::names::{NodeTable, suggest};
use super::rotation::rotation;
use crate::mechanism::{BodyId, Joint, JointKind, JointSpring};
use crate::schema::{JointKindName, RawJoint, RawJointInitial, RawJointSpring, ScalarOrList};
use nalgebra::{DVector, Rotation3, UnitQuaternion, Vector3};
use toml::Spanned;

/// Checks one joint; returns it with its child body.
pub fn joint(ck: &mut Checker, j: &Spanned<RawJoint>, table: &NodeTable) -> Option<(Joint, BodyId)> {
    let raw = j.get_ref();
    let name = raw.name.get_ref();
    let parent = table.resolve(ck, &raw.parent, "parent");
    let child = child_body(ck, &raw.child, table);
    let kind = kind(ck, raw);
    let (parent, child, kind) = (parent?, child?, kind?);
    if parent.body == Some(child) {
        ck.error(
            raw.child.span(),
            format!("joint `{name}` connects body `{}` to itself", raw.child.get_ref()),
            "a joint's parent node lies on another body or on ground",
        );
        return None;
    }
    if kind == JointKind::Free && parent.body.is_some() {
        ck.error(
            raw.parent.span(),
            "a free joint's parent must be ground (it makes a floating base)",
            "set parent = \"ground\"; relative 6-dof motion between bodies is not supported",
        );
        return None;
    }
    let context = format!("a {} joint", kind.name());
    let fixed_rotation = match &raw.rotation {
        Some(r) if matches!(kind, JointKind::Spherical | JointKind::Free) => {
            ck.error(
                r.span(),
                format!(
                    "`rotation` is not used by {context}: its quaternion is the whole relative orientation"
                ),
                "give the orientation as initial.orientation",
            );
            None
        }
        Some(r) => rotation(ck, r, "joint rotation"),
        None => Some(Rotation3::identity()),
    };
    let dofs = kind.dofs();
    let spring = match &raw.spring {
        Some(s) if !kind.has_scalar_coordinates() => {
            ck.error(
                s.span(),
                format!("`spring` is not supported on {context}"),
                "joint springs act on revolute, Hooke and slider coordinates; use a [[spring]] between nodes",
            );
            None
        }
        Some(s) => spring(ck, s, dofs).map(Some),
        None => Some(None),
    };
    let actuated = match &raw.actuated {
        Some(a) if dofs == 0 && *a.get_ref() => {
            ck.error(
                a.span(),
                "a weld joint has no dof to actuate",
                "remove `actuated`",
            );
            None
        }
        Some(a) => Some(*a.get_ref()),
        None => Some(false),
    };
    let prescribed = prescribed(ck, raw, &kind);
    let initial = initial(ck, raw.initial.as_ref(), &kind);
    let (initial_coordinates, initial_speeds) = initial?;
    Some((
        Joint {
            name: name.clone(),
            parent,
            kind,
            rotation: fixed_rotation?,
            spring: spring?,
            actuated: actuated?,
            prescribed: prescribed?,
            initial_coordinates,
            initial_speeds,
        },
        child,
    ))
}

fn child_body(ck: &mut Checker, child: &Spanned<String>, table: &NodeTable) -> Option<BodyId> {
    let c = child.get_ref();
    if c == "ground" {
        ck.error(
            child.span(),
            "ground cannot be a joint's child",
            "a joint's child is the body it moves; put ground in `parent`",
        );
        return None;
    }
    if c.contains('.') {
        ck.error(
            child.span(),
            format!("a joint's child is a body, not a node: `{c}`"),
            "the child's origin O sits at the parent node; give just the body name",
        );
        return None;
    }
    let id = table.body_id(c);
    if id.is_none() {
        let hint = suggest(c, table.bodies.iter().map(|(n, _)| n.as_str())).map_or_else(
            || "name a declared [[body]]".to_string(),
            |s| format!("did you mean `{s}`?"),
        );
        ck.error(child.span(), format!("child `{c}` is not a declared body"), hint);
    }
    id
}

fn kind(ck: &mut Checker, raw: &RawJoint) -> Option<JointKind> {
    let name = *raw.kind.get_ref();
    let context = format!("a {} joint", format!("{name:?}").to_lowercase());
    let at = raw.kind.span();
    match name {
        JointKindName::Revolute => {
            ck.forbid(&raw.axes, "axes", &context);
            let axis = ck.require(&raw.axis, "axis", &context, at)?;
            let axis = ck.unit(axis, "revolute axis")?;
            raw.axes.is_none().then_some(JointKind::Revolute { axis })
        }
        JointKindName::Hooke => {
            ck.forbid(&raw.axis, "axis", &context);
            let axes = ck.require(&raw.axes, "axes", &context, at)?;
            let list = axes.get_ref();
            if list.len() != 2 {
                ck.error(
                    axes.span(),
                    format!("a hooke joint needs 2 axes, found {}", list.len()),
                    "give axes = [[first], [second]]",
                );
                return None;
            }
            let a = ck.orthonormal(list, "hooke axis")?;
            raw.axis
                .is_none()
                .then_some(JointKind::Hooke { axes: [a[0], a[1]] })
        }
        JointKindName::Slider => match (&raw.axis, &raw.axes) {
            (Some(_), Some(axes)) => {
                ck.error(
                    axes.span(),
                    "give a slider `axis` or `axes`, not both",
                    "remove one of them",
                );
                None
            }
            (Some(axis), None) => Some(JointKind::Slider {
                axes: vec![ck.unit(axis, "slider axis")?],
            }),
            (None, Some(axes)) => {
                let list = axes.get_ref();
                if list.is_empty() || list.len() > 3 {
                    ck.error(
                        axes.span(),
                        format!("a slider has 1 to 3 axes, found {}", list.len()),
                        "give `axis = [..]` or `axes = [[..], ..]` with 1 to 3 orthogonal unit vectors",
                    );
                    return None;
                }
                Some(JointKind::Slider {
                    axes: ck.orthonormal(list, "slider axis")?,
                })
            }
            (None, None) => {
                ck.error(
                    at,
                    "a slider joint needs `axis` (or 1–3 `axes`)",
                    "add `axis = [1, 0, 0]`",
                );
                None
            }
        },
        JointKindName::Spherical | JointKindName::Free | JointKindName::Weld => {
            ck.forbid(&raw.axis, "axis", &context);
            ck.forbid(&raw.axes, "axes", &context);
            if raw.axis.is_some() || raw.axes.is_some() {
                return None;
            }
            Some(match name {
                JointKindName::Spherical => JointKind::Spherical,
                JointKindName::Free => JointKind::Free,
                _ => JointKind::Weld,
            })
        }
    }
}

fn per_dof(
    ck: &mut Checker,
    v: &Option<Spanned<ScalarOrList>>,
    what: &str,
    dofs: usize,
    non_negative: bool,
) -> Option<Vec<f64>> {
    let Some(v) = v else {
        return Some(vec![0.0; dofs]);
    };
    let values = match v.get_ref() {
        ScalarOrList::Scalar(x) => vec![*x; dofs],
        ScalarOrList::List(list) if list.len() == dofs => list.clone(),
        ScalarOrList::List(list) => {
            ck.error(
                v.span(),
                format!(
                    "spring {what} needs one value or {dofs} (one per dof), found {}",
                    list.len()
                ),
                format!("write one number for all dofs, or a list of {dofs}"),
            );
            return None;
        }
    };
    if values
        .iter()
        .any(|x| !x.is_finite() || (non_negative && *x < 0.0))
    {
        let need = if non_negative {
            "finite and not negative"
        } else {
            "finite"
        };
        ck.error(
            v.span(),
            format!("spring {what} {} must be {need}", fmt_list(&values)),
            "stiffness and damping are zero or positive; rest may be any finite number",
        );
        return None;
    }
    Some(values)
}

fn spring(ck: &mut Checker, s: &Spanned<RawJointSpring>, dofs: usize) -> Option<JointSpring> {
    let raw = s.get_ref();
    if raw.stiffness.is_none() && raw.damping.is_none() {
        ck.error(
            s.span(),
            "a joint spring needs `stiffness` and/or `damping`",
            "add `stiffness = k` (N·m/rad or N/m) and/or `damping = c`",
        );
        return None;
    }
    let stiffness = per_dof(ck, &raw.stiffness, "stiffness", dofs, true);
    let damping = per_dof(ck, &raw.damping, "damping", dofs, true);
    let rest = per_dof(ck, &raw.rest, "rest", dofs, false);
    Some(JointSpring {
        stiffness: stiffness?,
        damping: damping?,
        rest: rest?,
    })
}

fn prescribed(ck: &mut Checker, raw: &RawJoint, kind: &JointKind) -> Option<Vec<usize>> {
    let Some(list) = &raw.prescribed else {
        return Some(Vec::new());
    };
    let names = kind.dof_names();
    let mut out = Vec::new();
    for dof in list.get_ref() {
        let d = dof.get_ref();
        match names.iter().position(|n| n == d) {
            Some(i) if out.contains(&i) => {
                ck.error(
                    dof.span(),
                    format!("dof `{d}` is listed twice in `prescribed`"),
                    "list each prescribed dof once",
                );
                return None;
            }
            Some(i) => out.push(i),
            None => {
                let have = if names.is_empty() {
                    format!("a {} joint has no dofs; remove `prescribed`", kind.name())
                } else {
                    format!("its dofs are {}", names.join(", "))
                };
                ck.error(
                    dof.span(),
                    format!("`{d}` is not a dof of a {} joint", kind.name()),
                    have,
                );
                return None;
            }
        }
    }
    out.sort_unstable();
    Some(out)
}

/// Initial coordinates and speeds, defaults zero / identity.
fn initial(
    ck: &mut Checker,
    i: Option<&Spanned<RawJointInitial>>,
    kind: &JointKind,
) -> Option<(DVector<f64>, DVector<f64>)> {
    let dofs = kind.dofs();
    let identity = || DVector::from_vec(vec![1.0, 0.0, 0.0, 0.0]);
    let Some(i) = i else {
        let q = match kind {
            JointKind::Spherical => identity(),
            JointKind::Free => identity().push(0.0).push(0.0).push(0.0),
            _ => DVector::zeros(kind.coordinates()),
        };
        return Some((q, DVector::zeros(dofs)));
    };
    let raw = i.get_ref();
    let context = format!("the initial state of a {} joint", kind.name());
    let speeds = match &raw.speeds {
        Some(s) => ck.list(s, "initial speeds", dofs),
        None => Some(DVector::zeros(dofs)),
    };
    let quaternion = |ck: &mut Checker| -> Option<DVector<f64>> {
        let r = match &raw.orientation {
            Some(o) => rotation(ck, o, "initial orientation")?,
            None => Rotation3::identity(),
        };
        let mut q = UnitQuaternion::from_rotation_matrix(&r).into_inner();
        if q.w < 0.0 {
            q = -q;
        }
        Some(DVector::from_vec(vec![q.w, q.i, q.j, q.k]))
    };
    let coordinates = match kind {
        JointKind::Spherical | JointKind::Free => {
            ck.forbid(
                &raw.coordinates,
                "coordinates",
                &format!("{context} (give `orientation`)"),
            );
            if kind == &JointKind::Spherical {
                ck.forbid(&raw.position, "position", &context);
            }
            let q = quaternion(ck);
            let p = match &raw.position {
                Some(p) => ck.vector(p, "initial position"),
                None => Some(Vector3::zeros()),
            };
            match (q, p, kind) {
                (Some(q), Some(_), JointKind::Spherical)
                    if raw.coordinates.is_none() && raw.position.is_none() =>
                {
                    Some(q)
                }
                (Some(q), Some(p), JointKind::Free) if raw.coordinates.is_none() => Some(
                    DVector::from_iterator(7, q.iter().copied().chain(p.iter().copied())),
                ),
                _ => None,
            }
        }
        _ => {
            ck.forbid(&raw.orientation, "orientation", &context);
            ck.forbid(&raw.position, "position", &context);
            let q = match &raw.coordinates {
                Some(c) => ck.list(c, "initial coordinates", kind.coordinates()),
                None => Some(DVector::zeros(kind.coordinates())),
            };
            q.filter(|_| raw.orientation.is_none() && raw.position.is_none())
        }
    };
    Some((coordinates?, speeds?))
}
