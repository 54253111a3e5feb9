//! Bodies: rigid mass properties, FE beams, modal data, nodes.

use super::check::Checker;
use super::modal::modal_data;
use super::names::check_name;
use crate::diagnostic::{MAX_FILE_BYTES, ReadError, Source};
use crate::mechanism::{BodySource, Kinematics, MassProperties, Node, ORIGIN_NODE};
use crate::modal::{BeamBody, BeamSpec, Direction, MassModelKind, ModalData, Section};
use crate::schema::{RawBeam, RawBody, RawKinematics, RawNodes, RawSection, SectionShape, Vec3};
use nalgebra::{DVector, Matrix3, Matrix3xX, Vector3};
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

/// Largest beam mesh accepted: 1200 dofs keep the dense eigen-solve at a few seconds.
pub const MAX_ELEMENTS: usize = 200;

/// A body without its joint.
pub struct CheckedBody {
    pub name: String,
    pub mass: MassProperties,
    pub modal: ModalData,
    pub nodes: Vec<Node>,
    pub source: BodySource,
    pub initial_modal: DVector<f64>,
    pub initial_modal_speeds: DVector<f64>,
    pub kinematics: Kinematics,
}

pub fn body(ck: &mut Checker, b: &Spanned<RawBody>, dir: &Path) -> Option<CheckedBody> {
    let raw = b.get_ref();
    let name = raw.name.get_ref().clone();
    let at = raw.name.span();
    let has_modal = raw.modal.is_some() || raw.modal_file.is_some();
    if let (Some(_), Some(file)) = (&raw.modal, &raw.modal_file) {
        ck.error(
            file.span(),
            "a body takes modal data inline or from a file, not both",
            "remove `modal_file` or `[body.modal]`",
        );
        return None;
    }
    let beams: Option<(Range<usize>, Vec<&Spanned<RawBeam>>)> = match (&raw.beam, &raw.beams) {
        (Some(_), Some(many)) => {
            ck.error(
                many.span(),
                "a body has `[body.beam]` or `[[body.beams]]`, not both",
                "move the single beam into `[[body.beams]]`",
            );
            return None;
        }
        (Some(one), None) => Some((one.span(), vec![one])),
        (None, Some(many)) if many.get_ref().is_empty() => {
            ck.error(
                many.span(),
                "`beams` is empty",
                "give at least one `[[body.beams]]`",
            );
            return None;
        }
        (None, Some(many)) => Some((many.span(), many.get_ref().iter().collect())),
        (None, None) => None,
    };
    if let (Some((span, _)), true) = (&beams, has_modal) {
        ck.error(
            span.clone(),
            "a body is either made of beams or has given modal data, not both",
            "remove the beams or the modal data",
        );
        return None;
    }
    let (mass, modal, nodes, source) = if let Some((_, beams)) = &beams {
        beam_body(ck, raw, beams)?
    } else if has_modal {
        modal_body(ck, raw, dir)?
    } else {
        let mass = mass_properties(ck, raw, at.clone(), "a rigid body")?;
        let nodes = rigid_nodes(ck, &raw.nodes, 0, |_, _| {
            Some((Matrix3xX::zeros(0), Matrix3xX::zeros(0)))
        })?;
        (mass, ModalData::rigid(), nodes, BodySource::Rigid)
    };
    let (modal, nodes) = crate::modal::clean(modal, nodes);
    let n = modal.modes();
    let kinematics = kinematics(ck, raw, &modal)?;
    let initial = raw.initial.as_ref().map(|i| i.get_ref());
    let list = |ck: &mut Checker, v: Option<&Spanned<Vec<f64>>>, what| match v {
        Some(v) => ck.list(v, what, n),
        None => Some(DVector::zeros(n)),
    };
    let q0 = list(
        ck,
        initial.and_then(|i| i.modal.as_ref()),
        "initial modal coordinates",
    );
    let s0 = list(
        ck,
        initial.and_then(|i| i.modal_speeds.as_ref()),
        "initial modal speeds",
    );
    Some(CheckedBody {
        name,
        mass,
        modal,
        nodes,
        source,
        initial_modal: q0?,
        initial_modal_speeds: s0?,
        kinematics,
    })
}

/// `kinematics` (default paper) and `geometric_stiffness` (default false,
/// needs exact kinematics and the beams' shortening data).
fn kinematics(ck: &mut Checker, raw: &RawBody, modal: &ModalData) -> Option<Kinematics> {
    let exact = match &raw.kinematics {
        Some(k) if *k.get_ref() == RawKinematics::Exact => {
            if !modal.has_second_moments() {
                ck.error(
                    k.span(),
                    "exact kinematics need the second moments ∫φ_k φ_iᵀ dm, which this body's modal data lack",
                    "add `phi_phi_dm` to the modal data (`flexloop modal beam` writes it), or set kinematics = \"paper\"",
                );
                return None;
            }
            true
        }
        _ => false,
    };
    match &raw.geometric_stiffness {
        Some(g) if *g.get_ref() => {
            if !exact {
                ck.error(
                    g.span(),
                    "geometric stiffness is part of the exact kinematics",
                    "add kinematics = \"exact\" to this body",
                );
                None
            } else if modal.shortening.is_empty() {
                ck.error(
                    g.span(),
                    "geometric stiffness needs the beams' shortening integrals, which this body's modal data lack",
                    "use [body.beam] or a modal file written by `flexloop modal beam` ([[shortening]] tables)",
                );
                None
            } else {
                Some(Kinematics::ExactWithShortening)
            }
        }
        _ => Some(if exact {
            Kinematics::Exact
        } else {
            Kinematics::Paper
        }),
    }
}

type Shapes = (Matrix3xX<f64>, Matrix3xX<f64>);
type BodyParts = (MassProperties, ModalData, Vec<Node>, BodySource);

/// Origin plus the declared nodes; `shapes` gives each node's `modes` mode shapes.
fn rigid_nodes(
    ck: &mut Checker,
    raw: &Option<Spanned<RawNodes>>,
    modes: usize,
    mut shapes: impl FnMut(&mut Checker, &Spanned<Vec3>) -> Option<Shapes>,
) -> Option<Vec<Node>> {
    let mut nodes = vec![Node::origin(modes)];
    let mut ok = true;
    for (name, pos) in raw.iter().flat_map(|t| t.get_ref()) {
        ok &= node_name(ck, name);
        let position = ck.vector(pos, "node position");
        let shape = position.and_then(|_| shapes(ck, pos));
        match (position, shape) {
            (Some(position), Some((phi, psi))) => nodes.push(Node {
                name: name.get_ref().clone(),
                position,
                phi,
                psi,
                shortening: None,
            }),
            _ => ok = false,
        }
    }
    ok.then_some(nodes)
}

pub fn node_name(ck: &mut Checker, name: &Spanned<String>) -> bool {
    if !check_name(ck, name, "node") {
        return false;
    }
    if name.get_ref() == ORIGIN_NODE {
        ck.error(
            name.span(),
            "`origin` is reserved: it always names the body origin O",
            "refer to the origin as the bare body name, or pick another node name",
        );
        return false;
    }
    true
}

/// mass, center_of_mass and one of inertia / principal_inertia (about the center of mass).
fn mass_properties(
    ck: &mut Checker,
    raw: &RawBody,
    at: Range<usize>,
    context: &str,
) -> Option<MassProperties> {
    let mass = ck.require(&raw.mass, "mass", context, at.clone()).and_then(|m| {
        ck.positive(m, "mass")
            .filter(|x| ck.mass_property(m.span(), &[*x], "mass"))
    });
    let com = match &raw.center_of_mass {
        Some(c) => ck
            .vector(c, "center_of_mass")
            .filter(|v| ck.mass_property(c.span(), v.as_slice(), "center_of_mass")),
        None => Some(Vector3::zeros()),
    };
    let inertia = match (&raw.inertia, &raw.principal_inertia) {
        (Some(_), Some(p)) => {
            ck.error(
                p.span(),
                "give `inertia` or `principal_inertia`, not both",
                "remove one of them",
            );
            None
        }
        (Some(i), None) => ck
            .matrix(i, "inertia")
            .filter(|m| ck.mass_property(i.span(), m.as_slice(), "inertia"))
            .and_then(|m| ck.inertia(i.span(), m, "inertia")),
        (None, Some(p)) => ck
            .vector(p, "principal_inertia")
            .filter(|v| ck.mass_property(p.span(), v.as_slice(), "principal_inertia"))
            .and_then(|v| ck.inertia(p.span(), Matrix3::from_diagonal(&v), "principal_inertia")),
        (None, None) => {
            ck.error(
                at.clone(),
                format!("{context} needs `inertia` (3×3) or `principal_inertia` (about the center of mass)"),
                "add `principal_inertia = [Ixx, Iyy, Izz]`",
            );
            None
        }
    };
    let props = MassProperties::from_center(mass?, com?, inertia?);
    derived_in_range(ck, at, &props).then_some(props)
}

/// The inertia about O, derived from the center of mass by parallel axes
/// (or from a beam's mesh), within the range of mass properties too.
fn derived_in_range(ck: &mut Checker, at: Range<usize>, props: &MassProperties) -> bool {
    let io = props.inertia_origin;
    ck.mass_property(
        at,
        io.as_slice(),
        "the inertia about the body origin O (derived from mass, center of mass and inertia)",
    )
}

fn beam_body(ck: &mut Checker, raw: &RawBody, beams: &[&Spanned<RawBeam>]) -> Option<BodyParts> {
    let has_hub = raw.mass.is_some()
        || raw.center_of_mass.is_some()
        || raw.inertia.is_some()
        || raw.principal_inertia.is_some();
    let hub = if has_hub {
        Some(mass_properties(
            ck,
            raw,
            raw.name.span(),
            "the rigid part of a beam body",
        )?)
    } else {
        None
    };
    let mut specs = Vec::new();
    let mut solved = Vec::new();
    for beam in beams {
        let Some(spec) = beam_spec(ck, beam) else {
            continue;
        };
        match spec.solve() {
            Ok(m) => solved.push(m),
            Err(e) => ck.error(
                beam.span(),
                format!("beam modal analysis failed: {e}"),
                "check the section and material values",
            ),
        }
        specs.push(spec);
    }
    if solved.len() != beams.len() {
        return None;
    }
    let body = BeamBody::new(solved, hub.as_ref());
    let mut nodes = rigid_nodes(ck, &raw.nodes, body.mass_model.modes, |ck, pos| {
        match body.node_shapes(&Vector3::from(*pos.get_ref())) {
            Ok(s) => Some(s),
            Err(e) => {
                ck.error(
                    pos.span(),
                    format!(
                        "node lies beyond the beam tip (station {} m, beam length {} m)",
                        e.station, e.length
                    ),
                    "nodes of a beam body lie on a beam (stations 0..length along its direction) or behind every beam's root",
                );
                None
            }
        }
    })?;
    for node in &mut nodes {
        node.shortening = body.node_shortening(&node.position);
    }
    let props = body.mass_properties();
    let all_beams = beams.first()?.span().start..beams.last()?.span().end;
    if !derived_in_range(ck, all_beams, &props) {
        return None;
    }
    Some((
        props,
        body.modal_data(),
        nodes,
        BodySource::Beam { beams: specs, hub },
    ))
}

fn beam_spec(ck: &mut Checker, b: &Spanned<RawBeam>) -> Option<BeamSpec> {
    let raw = b.get_ref();
    let length = ck.positive(&raw.length, "beam length");
    let elements = ck.count(&raw.elements, "beam elements", 1, MAX_ELEMENTS);
    let modes = ck.count(&raw.modes, "beam modes", 0, 6 * elements.unwrap_or(MAX_ELEMENTS));
    let density = ck.positive(&raw.density, "density");
    let youngs = ck.positive(&raw.youngs_modulus, "youngs_modulus");
    let shear = ck.positive(&raw.shear_modulus, "shear_modulus");
    let section = section(ck, &raw.section);
    let damping = match &raw.damping_ratio {
        Some(z) => ck.non_negative(z, "damping_ratio"),
        None => Some(0.0),
    };
    let (elements, modes) = (elements?, modes?);
    if modes > 6 * elements {
        ck.error(
            raw.modes.span(),
            format!(
                "a beam of {elements} elements has {} modes; asked for {modes}",
                6 * elements
            ),
            "use more elements or fewer modes",
        );
        return None;
    }
    Some(BeamSpec {
        length: length?,
        direction: raw.direction.as_ref().map_or(Direction::PlusX, |d| *d.get_ref()),
        elements,
        modes,
        mass_model: raw
            .mass_model
            .as_ref()
            .map_or(MassModelKind::Consistent, |m| *m.get_ref()),
        density: density?,
        youngs_modulus: youngs?,
        shear_modulus: shear?,
        section: section?,
        damping_ratio: damping?,
        static_correction: raw.static_correction.as_ref().is_some_and(|b| *b.get_ref()),
    })
}

fn section(ck: &mut Checker, s: &Spanned<RawSection>) -> Option<Section> {
    let raw = s.get_ref();
    let shape = *raw.shape.get_ref();
    let fields = [
        ("diameter", &raw.diameter, matches!(shape, SectionShape::Circle)),
        (
            "outer_diameter",
            &raw.outer_diameter,
            matches!(shape, SectionShape::Tube),
        ),
        (
            "wall_thickness",
            &raw.wall_thickness,
            matches!(shape, SectionShape::Tube),
        ),
        ("width", &raw.width, matches!(shape, SectionShape::Rectangle)),
        ("height", &raw.height, matches!(shape, SectionShape::Rectangle)),
        ("area", &raw.area, matches!(shape, SectionShape::General)),
        ("iyy", &raw.iyy, matches!(shape, SectionShape::General)),
        ("izz", &raw.izz, matches!(shape, SectionShape::General)),
        (
            "torsion_constant",
            &raw.torsion_constant,
            matches!(shape, SectionShape::General),
        ),
    ];
    let context = format!("a {} section", format!("{shape:?}").to_lowercase());
    let mut values = Vec::new();
    let mut ok = true;
    for (key, field, used) in fields {
        if !used {
            ck.forbid(field, key, &context);
            ok &= field.is_none();
            continue;
        }
        let v = ck
            .require(field, key, &context, s.span())
            .and_then(|v| ck.positive(v, key));
        ok &= v.is_some();
        values.push(v.unwrap_or(0.0));
    }
    if !ok {
        return None;
    }
    Some(match shape {
        SectionShape::Circle => Section::circle(values[0]),
        SectionShape::Tube => {
            let (d, t) = (values[0], values[1]);
            if 2.0 * t >= d {
                let span = raw.wall_thickness.as_ref().map_or(s.span(), |w| w.span());
                ck.error(
                    span,
                    format!("wall_thickness {t} m is not below half the outer diameter {d} m"),
                    "use shape = \"circle\" for a solid section",
                );
                return None;
            }
            Section::tube(d, t)
        }
        SectionShape::Rectangle => Section::rectangle(values[0], values[1]),
        SectionShape::General => Section {
            area: values[0],
            iyy: values[1],
            izz: values[2],
            torsion_constant: values[3],
        },
    })
}

fn modal_body(ck: &mut Checker, raw: &RawBody, dir: &Path) -> Option<BodyParts> {
    let context = "a body with modal data (its mass properties and nodes come from the modal data)";
    ck.forbid(&raw.mass, "mass", context);
    ck.forbid(&raw.center_of_mass, "center_of_mass", context);
    ck.forbid(&raw.inertia, "inertia", context);
    ck.forbid(&raw.principal_inertia, "principal_inertia", context);
    ck.forbid(&raw.nodes, "nodes", context);
    if raw.mass.is_some()
        || raw.center_of_mass.is_some()
        || raw.inertia.is_some()
        || raw.principal_inertia.is_some()
        || raw.nodes.is_some()
    {
        return None;
    }
    if let Some(inline) = &raw.modal {
        let (mass, modal, nodes) = modal_data(ck, inline)?;
        return Some((mass, modal, nodes, BodySource::Modal { file: None }));
    }
    let file = raw.modal_file.as_ref()?;
    let path = dir.join(file.get_ref());
    let src = match Source::read_limited(&path, MAX_FILE_BYTES) {
        Ok(src) => src,
        Err(ReadError::NotUtf8(d)) => {
            ck.errors.push(d.with_note(referenced_by(ck, raw, file)));
            return None;
        }
        Err(e) => {
            ck.error(
                file.span(),
                format!("cannot read modal file `{}`: {e}", file.get_ref()),
                format!(
                    "looked for {}; the path is relative to the mechanism file's folder",
                    path.display()
                ),
            );
            return None;
        }
    };
    let parsed = super::parse(&src);
    let mut mck = Checker::new(&src);
    let result = match parsed {
        Ok(raw_modal) => modal_data(&mut mck, &Spanned::new(0..0, raw_modal)),
        Err(mut errors) => {
            mck.errors.append(&mut errors);
            None
        }
    };
    let note = referenced_by(ck, raw, file);
    ck.errors
        .extend(mck.errors.into_iter().map(|d| d.with_note(note.clone())));
    let (mass, modal, nodes) = result?;
    Some((mass, modal, nodes, BodySource::Modal { file: Some(path) }))
}

/// The note on errors inside a modal file: which body read it, and where.
fn referenced_by(ck: &Checker, raw: &RawBody, file: &Spanned<String>) -> String {
    let at = ck.src.locate(file.span().start);
    format!(
        "modal data of body `{}` (modal_file at {}:{}:{})",
        raw.name.get_ref(),
        ck.src.path.display(),
        at.line,
        at.column
    )
}
