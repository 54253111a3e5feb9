//! URDF robot descriptions as mechanism files: `flexloop import urdf`, and
//! the route by which `load` reads a `.urdf` file.
//!
//! The root link is ground. Each moving joint (`revolute`, `continuous`,
//! `prismatic`, `floating`) makes its child link a rigid body whose frame is
//! the URDF joint frame, attached at a node of the parent named after the
//! joint, with the joint origin's rotation as `rotation` and the axis
//! carried into the parent node frame (flexloop axes are given there:
//! R_origin · axis). A `fixed` joint to a link with mass makes a `weld`; a
//! massless link on a fixed joint (a tool or sensor frame) becomes a node of
//! the body it is fixed to, and links fixed to the root become ground
//! nodes (their mass carries no dynamics). `<dynamics damping>` becomes the
//! joint's damping; limits, friction and mimic have no place in the model
//! and are reported as dropped.

mod names;
mod read;
mod write;

use crate::diagnostic::{Diagnostic, Diagnostics, Source};
use nalgebra::{Matrix3, Vector3};
use names::Names;
use read::{Inertial, Joint, Pose, Robot};
use std::collections::HashMap;

/// A URDF file as mechanism-file text, with what the conversion noticed.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    pub toml: String,
    /// Renamed elements, dropped limits, normalized axes, ignored visuals…
    pub notes: Vec<String>,
}

/// Gravity of an imported robot (URDF has none): −9.81 m/s² along z, as
/// ROS, Pinocchio and MuJoCo assume.
pub const GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// Converts URDF text; every error names the element and its line.
pub fn import(src: &Source) -> Result<Imported, Diagnostics> {
    let robot = read::robot(src).map_err(Diagnostics)?;
    Converter::new(src, &robot).run().map_err(Diagnostics)
}

/// Where a link ended up: the body (or ground) it moves with, and its frame
/// in that body's frame.
#[derive(Debug, Clone, Copy)]
struct Place {
    body: Option<usize>,
    pose: Pose,
}

/// A rigid body of the mechanism.
pub(crate) struct Body {
    pub name: String,
    pub link: String,
    pub mass: f64,
    pub center_of_mass: Vector3<f64>,
    /// About the center of mass, body axes.
    pub inertia: Matrix3<f64>,
    pub nodes: Vec<(String, Vector3<f64>)>,
}

pub(crate) enum Kind {
    Revolute { axis: Vector3<f64> },
    Slider { axis: Vector3<f64> },
    Free,
    Weld,
}

pub(crate) struct TreeJoint {
    pub name: String,
    pub urdf_name: String,
    pub urdf_kind: String,
    pub kind: Kind,
    /// `ground` or `body.node`.
    pub parent: String,
    pub child: String,
    pub rotation: Matrix3<f64>,
    /// A floating joint's initial position (its parent is ground's origin).
    pub position: Vector3<f64>,
    pub damping: f64,
}

pub(crate) struct Mechanism {
    pub name: String,
    pub robot: String,
    pub ground_nodes: Vec<(String, Vector3<f64>)>,
    pub bodies: Vec<Body>,
    pub joints: Vec<TreeJoint>,
}

struct Converter<'a> {
    src: &'a Source,
    robot: &'a Robot,
    names: Names,
    errors: Vec<Diagnostic>,
    notes: Vec<String>,
    mechanism: Mechanism,
}

/// Axes of unit length within this are taken as written.
const UNIT_TOL: f64 = 1e-9;

fn massive(i: &Option<Inertial>) -> bool {
    i.is_some_and(|i| i.mass > 0.0)
}

impl<'a> Converter<'a> {
    fn new(src: &'a Source, robot: &'a Robot) -> Self {
        // The mechanism's name is in a namespace of its own.
        let mut own = Names::default();
        let name = own.claim(&robot.name);
        let mut notes = Vec::new();
        for (from, to) in own.renamed {
            notes.push(format!(
                "robot `{from}` is named `{to}` (names must be identifiers)"
            ));
        }
        Converter {
            src,
            robot,
            names: Names::default(),
            errors: Vec::new(),
            notes,
            mechanism: Mechanism {
                name,
                robot: robot.name.clone(),
                ground_nodes: Vec::new(),
                bodies: Vec::new(),
                joints: Vec::new(),
            },
        }
    }

    fn error(&mut self, span: std::ops::Range<usize>, message: String, help: &str) {
        self.errors.push(self.src.error(span, message).with_help(help));
    }

    fn run(mut self) -> Result<Imported, Vec<Diagnostic>> {
        let links: HashMap<&str, usize> = self.links();
        let (children, has_parent) = self.tree(&links);
        let root = self.root(&has_parent);
        let Some(root) = root.filter(|_| self.errors.is_empty()) else {
            return Err(self.errors);
        };
        // Depth first from the root (each link's joints in file order), as
        // Pinocchio and RBDL order their bodies.
        let mut places: HashMap<usize, Place> = HashMap::new();
        let ground = Place {
            body: None,
            pose: Pose::IDENTITY,
        };
        places.insert(root, ground);
        let out_of = |link: usize| children.get(&link).into_iter().flatten().rev().copied();
        let mut stack: Vec<usize> = out_of(root).collect();
        while let Some(j) = stack.pop() {
            let joint = &self.robot.joints[j];
            let (parent, child) = (links[joint.parent.0.as_str()], links[joint.child.0.as_str()]);
            let from = places.get(&parent).copied().unwrap_or(ground);
            if let Some(place) = self.attach(joint, child, from) {
                places.insert(child, place);
                stack.extend(out_of(child));
            }
        }
        for (i, link) in self.robot.links.iter().enumerate() {
            if !places.contains_key(&i) && self.errors.is_empty() {
                let message = format!(
                    "link `{}` is not connected to the root link: its joints form a cycle",
                    link.name
                );
                self.error(
                    link.span.clone(),
                    message,
                    "URDF describes a tree: close loops in the mechanism file with a [[loop]]",
                );
            }
        }
        if !self.errors.is_empty() {
            return Err(self.errors);
        }
        self.summarize();
        Ok(Imported {
            toml: write::mechanism(&self.mechanism),
            notes: self.notes,
        })
    }

    /// Link indices by name; a repeated name is an error.
    fn links(&mut self) -> HashMap<&'a str, usize> {
        let mut links = HashMap::new();
        for (i, l) in self.robot.links.iter().enumerate() {
            if links.insert(l.name.as_str(), i).is_some() {
                let message = format!("a second link named `{}`", l.name);
                self.error(l.span.clone(), message, "link names must be unique");
            }
        }
        links
    }

    /// The joints out of each link, and which links have a parent joint;
    /// unknown links and a second parent are errors.
    fn tree(&mut self, links: &HashMap<&str, usize>) -> (HashMap<usize, Vec<usize>>, Vec<bool>) {
        let mut children: HashMap<usize, Vec<usize>> = HashMap::new();
        let mut parent_of: HashMap<usize, &str> = HashMap::new();
        for (j, joint) in self.robot.joints.iter().enumerate() {
            let known = |(name, span): &(String, std::ops::Range<usize>), this: &mut Self| {
                let found = links.get(name.as_str()).copied();
                if found.is_none() {
                    let message = format!(
                        "joint `{}` names link `{name}`, which is not in the file",
                        joint.name
                    );
                    this.error(
                        span.clone(),
                        message,
                        "check the spelling against the <link name=\"…\"> elements",
                    );
                }
                found
            };
            let (parent, child) = (known(&joint.parent, self), known(&joint.child, self));
            let (Some(parent), Some(child)) = (parent, child) else {
                continue;
            };
            if let Some(first) = parent_of.insert(child, &joint.name) {
                let message = format!(
                    "link `{}` has two parent joints, `{first}` and `{}`",
                    joint.child.0, joint.name
                );
                self.error(
                    joint.child.1.clone(),
                    message,
                    "URDF describes a tree: close loops in the mechanism file with a [[loop]]",
                );
                continue;
            }
            children.entry(parent).or_default().push(j);
        }
        let has_parent = (0..self.robot.links.len())
            .map(|i| parent_of.contains_key(&i))
            .collect();
        (children, has_parent)
    }

    /// The one link that is no joint's child.
    fn root(&mut self, has_parent: &[bool]) -> Option<usize> {
        let roots: Vec<usize> = (0..has_parent.len()).filter(|&i| !has_parent[i]).collect();
        match roots.as_slice() {
            [root] => Some(*root),
            [] => {
                let span = self.robot.links.first().map_or(0..0, |l| l.span.clone());
                self.error(
                    span,
                    "every link is a joint's child, so there is no root link: the joints form a cycle".into(),
                    "URDF describes a tree: close loops in the mechanism file with a [[loop]]",
                );
                None
            }
            [first, second, ..] => {
                let (a, b) = (&self.robot.links[*first], &self.robot.links[*second]);
                let message = format!(
                    "links `{}` and `{}` are both roots (no joint has them as its child)",
                    a.name, b.name
                );
                self.error(
                    b.span.clone(),
                    message,
                    "connect every link to one tree, e.g. by a fixed joint to the base",
                );
                None
            }
        }
    }

    /// Adds what `joint` makes of link `child` (attached to `from`), and
    /// returns where the child is.
    fn attach(&mut self, joint: &Joint, child: usize, from: Place) -> Option<Place> {
        let link = &self.robot.links[child];
        let frame = from.pose.then(&joint.origin);
        let moving = matches!(
            joint.kind.as_str(),
            "revolute" | "continuous" | "prismatic" | "floating"
        );
        if joint.kind == "fixed" && (from.body.is_none() || !massive(&link.inertial)) {
            // A frame of the parent (or of ground): a node.
            let node = self.names.claim(&link.name);
            match from.body {
                None => {
                    if massive(&link.inertial) {
                        self.notes.push(format!(
                            "link `{}` is fixed to the root: it is part of ground, and its mass is dropped",
                            link.name
                        ));
                    }
                    self.mechanism.ground_nodes.push((node, frame.position));
                }
                Some(b) => self.mechanism.bodies[b].nodes.push((node, frame.position)),
            }
            return Some(Place {
                body: from.body,
                pose: frame,
            });
        }
        if !moving && joint.kind != "fixed" {
            let message = match joint.kind.as_str() {
                "planar" => format!(
                    "joint `{}` is planar, which flexloop cannot import yet",
                    joint.name
                ),
                other => format!("joint `{}` has the unknown type `{other}`", joint.name),
            };
            self.error(joint.span.clone(), message, "types imported: revolute, continuous, prismatic, fixed, floating (a planar joint is two prismatic joints and a revolute one through massless links; give those links a small mass)");
            return None;
        }
        let Some(inertial) = link.inertial.filter(|i| i.mass > 0.0) else {
            let message = format!(
                "link `{}` moves on joint `{}` but has no mass",
                link.name, joint.name
            );
            self.error(
                link.span.clone(),
                message,
                "give the link an <inertial> with a positive <mass>, or attach it by a fixed joint",
            );
            return None;
        };
        if joint.kind == "floating" && from.body.is_some() {
            let message = format!(
                "joint `{}` is floating but its parent is not the root link",
                joint.name
            );
            self.error(
                joint.span.clone(),
                message,
                "flexloop's free joints connect to ground",
            );
            return None;
        }
        let axis = self.axis(joint)?;
        let name = self.names.claim(&link.name);
        let joint_name = self.names.claim(&joint.name);
        let parent = match from.body {
            None if joint.kind == "floating" => "ground".to_string(),
            None => {
                self.mechanism
                    .ground_nodes
                    .push((joint_name.clone(), frame.position));
                format!("ground.{joint_name}")
            }
            Some(b) => {
                let body = &mut self.mechanism.bodies[b];
                body.nodes.push((joint_name.clone(), frame.position));
                format!("{}.{joint_name}", body.name)
            }
        };
        let r = inertial.origin.rotation;
        self.mechanism.bodies.push(Body {
            name: name.clone(),
            link: link.name.clone(),
            mass: inertial.mass,
            center_of_mass: inertial.origin.position,
            inertia: r * inertial.inertia * r.transpose(),
            nodes: Vec::new(),
        });
        let kind = match joint.kind.as_str() {
            "revolute" | "continuous" => Kind::Revolute {
                axis: frame.rotation * axis,
            },
            "prismatic" => Kind::Slider {
                axis: frame.rotation * axis,
            },
            "floating" => Kind::Free,
            _ => Kind::Weld,
        };
        if joint.friction != 0.0 {
            self.notes.push(format!(
                "joint `{}`: friction {} dropped (no Coulomb friction in the model)",
                joint.name, joint.friction
            ));
        }
        if joint.has_mimic {
            self.notes.push(format!(
                "joint `{}`: <mimic> dropped, the joint moves on its own",
                joint.name
            ));
        }
        self.mechanism.joints.push(TreeJoint {
            name: joint_name,
            urdf_name: joint.name.clone(),
            urdf_kind: joint.kind.clone(),
            kind,
            parent,
            child: name,
            rotation: frame.rotation,
            position: frame.position,
            damping: joint.damping,
        });
        Some(Place {
            body: Some(self.mechanism.bodies.len() - 1),
            pose: Pose::IDENTITY,
        })
    }

    /// The joint's axis as a unit vector (noted when it was not one).
    fn axis(&mut self, joint: &Joint) -> Option<Vector3<f64>> {
        if matches!(joint.kind.as_str(), "fixed" | "floating") {
            return Some(joint.axis);
        }
        let n = joint.axis.norm();
        if !(n > 1e-12 && n.is_finite()) {
            let message = format!("joint `{}` has a zero axis", joint.name);
            self.error(
                joint.span.clone(),
                message,
                "give <axis xyz=\"…\"/> a direction, e.g. xyz=\"0 0 1\"",
            );
            return None;
        }
        if (n - 1.0).abs() > UNIT_TOL {
            self.notes
                .push(format!("joint `{}`: axis of length {n} normalized", joint.name));
        }
        Some(joint.axis / n)
    }

    fn summarize(&mut self) {
        let limits = self.robot.joints.iter().filter(|j| j.has_limit).count();
        if limits > 0 {
            self.notes.push(format!(
                "{limits} joint <limit>s dropped (the model has no joint limits)"
            ));
        }
        if self.robot.ignored > 0 {
            self.notes.push(format!(
                "{} visual, collision, transmission and other elements ignored (dynamics only)",
                self.robot.ignored
            ));
        }
        for (from, to) in &self.names.renamed {
            self.notes
                .push(format!("`{from}` is named `{to}` (names must be identifiers)"));
        }
    }
}
