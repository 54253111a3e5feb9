//! A URDF file's links and joints (the elements dynamics needs), with the
//! byte range of each element for errors. Visuals, collisions, transmissions
//! and Gazebo extensions are counted, not read.

use crate::diagnostic::{Diagnostic, Source};
use nalgebra::{Matrix3, Rotation3, Vector3};
use roxmltree::Node;
use std::ops::Range;

const HELP: &str = "the URDF format: http://wiki.ros.org/urdf/XML";

/// A frame relative to its parent: `<origin xyz="…" rpy="…"/>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub position: Vector3<f64>,
    /// Maps this frame's components to the parent's: Rz(yaw) Ry(pitch) Rx(roll).
    pub rotation: Matrix3<f64>,
}

impl Pose {
    pub const IDENTITY: Pose = Pose {
        position: Vector3::new(0.0, 0.0, 0.0),
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
    };

    /// `self` followed by `inner` (a frame given in this one).
    pub fn then(&self, inner: &Pose) -> Pose {
        Pose {
            position: self.position + self.rotation * inner.position,
            rotation: self.rotation * inner.rotation,
        }
    }
}

/// `<inertial>`: mass, and the inertia about the center of mass in the
/// frame `origin` gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    pub mass: f64,
    pub origin: Pose,
    pub inertia: Matrix3<f64>,
}

#[derive(Debug, Clone)]
pub struct Link {
    pub name: String,
    pub span: Range<usize>,
    pub inertial: Option<Inertial>,
}

#[derive(Debug, Clone)]
pub struct Joint {
    pub name: String,
    pub span: Range<usize>,
    /// `revolute`, `continuous`, `prismatic`, `fixed`, `floating`, `planar`.
    pub kind: String,
    pub parent: (String, Range<usize>),
    pub child: (String, Range<usize>),
    pub origin: Pose,
    /// As written (URDF's default [1, 0, 0]), in the joint frame.
    pub axis: Vector3<f64>,
    pub damping: f64,
    pub friction: f64,
    pub has_limit: bool,
    pub has_mimic: bool,
}

#[derive(Debug, Clone, Default)]
pub struct Robot {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    /// Elements read past: `<visual>`, `<collision>`, `<transmission>`, `<gazebo>`.
    pub ignored: usize,
}

/// Parses the robot, or every error found.
pub fn robot(src: &Source) -> Result<Robot, Vec<Diagnostic>> {
    let doc = roxmltree::Document::parse(&src.text).map_err(|e| {
        let pos = e.pos();
        let offset = offset_of(&src.text, pos.row as usize, pos.col as usize);
        vec![
            src.error(offset..offset + 1, format!("not well-formed XML: {e}"))
                .with_help(HELP),
        ]
    })?;
    let root = doc.root_element();
    let mut errors = Vec::new();
    if root.tag_name().name() != "robot" {
        errors.push(
            src.error(
                root.range(),
                format!("the root element is <{}>, not <robot>", root.tag_name().name()),
            )
            .with_help(HELP),
        );
        return Err(errors);
    }
    let mut robot = Robot {
        name: root.attribute("name").unwrap_or("robot").to_string(),
        ..Robot::default()
    };
    let mut r = Reader {
        src,
        errors: &mut errors,
    };
    for e in root.children().filter(Node::is_element) {
        match e.tag_name().name() {
            "link" => {
                if let Some(link) = r.link(e) {
                    robot.ignored += e
                        .children()
                        .filter(|c| matches!(c.tag_name().name(), "visual" | "collision"))
                        .count();
                    robot.links.push(link);
                }
            }
            "joint" => {
                if let Some(joint) = r.joint(e) {
                    robot.joints.push(joint);
                }
            }
            _ => robot.ignored += 1,
        }
    }
    if errors.is_empty() { Ok(robot) } else { Err(errors) }
}

/// The byte offset of a 1-based row and column.
fn offset_of(text: &str, row: usize, col: usize) -> usize {
    let line_start: usize = text
        .split_inclusive('\n')
        .take(row.saturating_sub(1))
        .map(str::len)
        .sum();
    let line = text[line_start.min(text.len())..].lines().next().unwrap_or("");
    let in_line: usize = line.chars().take(col.saturating_sub(1)).map(char::len_utf8).sum();
    (line_start + in_line).min(text.len())
}

struct Reader<'s, 'e> {
    src: &'s Source,
    errors: &'e mut Vec<Diagnostic>,
}

impl Reader<'_, '_> {
    fn error(&mut self, node: Node, message: String, help: &str) {
        self.errors
            .push(self.src.error(node.range(), message).with_help(help));
    }

    /// The attribute `name` of `node`, required.
    fn required<'a>(&mut self, node: Node<'a, '_>, name: &str) -> Option<&'a str> {
        let value = node.attribute(name);
        if value.is_none() {
            let tag = node.tag_name().name();
            self.error(node, format!("<{tag}> has no `{name}` attribute"), HELP);
        }
        value
    }

    /// `n` numbers separated by whitespace in attribute `name`, or `default`
    /// when it is absent.
    fn numbers<const N: usize>(
        &mut self,
        node: Node,
        name: &str,
        default: Option<[f64; N]>,
    ) -> Option<[f64; N]> {
        let Some(text) = node.attribute(name) else {
            if default.is_none() {
                self.required(node, name);
            }
            return default;
        };
        let values: Vec<f64> = text.split_whitespace().filter_map(|t| t.parse().ok()).collect();
        let count = text.split_whitespace().count();
        match <[f64; N]>::try_from(values.as_slice()) {
            Ok(v) if count == N && v.iter().all(|x| x.is_finite()) => Some(v),
            _ => {
                let tag = node.tag_name().name();
                self.error(
                    node,
                    format!("<{tag} {name}=\"{text}\">: expected {N} finite number(s)"),
                    HELP,
                );
                None
            }
        }
    }

    fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
        node.children()
            .find(|c| c.is_element() && c.tag_name().name() == tag)
    }

    /// `<origin>` under `node`; identity when absent.
    fn origin(&mut self, node: Node) -> Option<Pose> {
        let Some(o) = Self::child(node, "origin") else {
            return Some(Pose::IDENTITY);
        };
        let xyz = self.numbers::<3>(o, "xyz", Some([0.0; 3]))?;
        let [roll, pitch, yaw] = self.numbers::<3>(o, "rpy", Some([0.0; 3]))?;
        Some(Pose {
            position: Vector3::from(xyz),
            rotation: *Rotation3::from_euler_angles(roll, pitch, yaw).matrix(),
        })
    }

    fn link(&mut self, node: Node) -> Option<Link> {
        let name = self.required(node, "name")?.to_string();
        let inertial = match Self::child(node, "inertial") {
            None => None,
            Some(i) => Some(self.inertial(i)?),
        };
        Some(Link {
            name,
            span: node.range(),
            inertial,
        })
    }

    fn inertial(&mut self, node: Node) -> Option<Inertial> {
        let origin = self.origin(node)?;
        let Some(m) = Self::child(node, "mass") else {
            self.error(node, "<inertial> has no <mass>".into(), HELP);
            return None;
        };
        let [mass] = self.numbers::<1>(m, "value", None)?;
        let Some(i) = Self::child(node, "inertia") else {
            self.error(node, "<inertial> has no <inertia>".into(), HELP);
            return None;
        };
        let mut entry = |k: &str| self.numbers::<1>(i, k, None).map(|[v]| v);
        let (xx, xy, xz) = (entry("ixx"), entry("ixy"), entry("ixz"));
        let (yy, yz, zz) = (entry("iyy"), entry("iyz"), entry("izz"));
        let (xx, xy, xz, yy, yz, zz) = (xx?, xy?, xz?, yy?, yz?, zz?);
        Some(Inertial {
            mass,
            origin,
            inertia: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
        })
    }

    /// `<NAME link="…"/>` under a joint.
    fn link_ref(&mut self, joint: Node, tag: &str) -> Option<(String, Range<usize>)> {
        let Some(e) = Self::child(joint, tag) else {
            self.error(joint, format!("<joint> has no <{tag} link=\"…\"/>"), HELP);
            return None;
        };
        Some((self.required(e, "link")?.to_string(), e.range()))
    }

    fn joint(&mut self, node: Node) -> Option<Joint> {
        let name = self.required(node, "name")?.to_string();
        let kind = self.required(node, "type")?.to_string();
        let parent = self.link_ref(node, "parent");
        let child = self.link_ref(node, "child");
        let origin = self.origin(node);
        let axis = match Self::child(node, "axis") {
            Some(a) => self.numbers::<3>(a, "xyz", Some([1.0, 0.0, 0.0])),
            None => Some([1.0, 0.0, 0.0]),
        };
        let (damping, friction) = match Self::child(node, "dynamics") {
            Some(d) => (
                self.numbers::<1>(d, "damping", Some([0.0])),
                self.numbers::<1>(d, "friction", Some([0.0])),
            ),
            None => (Some([0.0]), Some([0.0])),
        };
        Some(Joint {
            name,
            span: node.range(),
            kind,
            parent: parent?,
            child: child?,
            origin: origin?,
            axis: Vector3::from(axis?),
            damping: damping?[0],
            friction: friction?[0],
            has_limit: Self::child(node, "limit").is_some(),
            has_mimic: Self::child(node, "mimic").is_some(),
        })
    }
}
