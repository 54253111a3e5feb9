//! The checked mechanism: what `validate` produces and every back end reads.
//!
//! Every vector and matrix is in SI units. A body's quantities are in its
//! body frame j (origin O at the inboard hinge point, where its modes are
//! clamped); ground quantities are inertial.

mod body;
mod force;
mod joint;
mod loop_joint;

pub(crate) use body::steiner;
pub use body::{Body, BodySource, Kinematics, MassProperties, Node};
pub use force::{LoadFrame, NodeLoad, PointSpring};
pub use joint::{Joint, JointKind, JointSpring};
pub use loop_joint::{LoopJoint, LoopKind, normal_pair};

use nalgebra::Vector3;
use std::path::PathBuf;

/// Index of a body in [`Model::bodies`] (file order).
pub type BodyId = usize;

/// Name of the implicit node at every body's (and ground's) origin.
pub const ORIGIN_NODE: &str = "origin";

/// A node on a body, or on ground when `body` is `None`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct NodeRef {
    pub body: Option<BodyId>,
    /// Index into the body's (or ground's) node list; 0 is the origin.
    pub node: usize,
}

/// A named point fixed in the inertial frame.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundNode {
    pub name: String,
    pub position: Vector3<f64>,
}

/// A validated mechanism: a tree of bodies rooted at ground, loop joints,
/// force elements and initial conditions.
#[derive(Debug, Clone)]
pub struct Model {
    pub name: String,
    pub description: String,
    /// The mechanism file this model was read from.
    pub source: PathBuf,
    /// Uniform gravitational acceleration, ground axes (m/s²).
    pub gravity: Vector3<f64>,
    /// Ground nodes; index 0 is the ground origin.
    pub ground: Vec<GroundNode>,
    /// Bodies in file order; each carries its one inboard joint.
    pub bodies: Vec<Body>,
    pub loops: Vec<LoopJoint>,
    pub springs: Vec<PointSpring>,
    pub loads: Vec<NodeLoad>,
}

impl Model {
    /// `ground`, `ground.pivot`, `link1`, `link1.tip`: the way files name nodes.
    pub fn node_label(&self, r: NodeRef) -> String {
        let (owner, node) = match r.body {
            None => ("ground", self.ground[r.node].name.as_str()),
            Some(b) => (
                self.bodies[b].name.as_str(),
                self.bodies[b].nodes[r.node].name.as_str(),
            ),
        };
        if r.node == 0 {
            owner.to_string()
        } else {
            format!("{owner}.{node}")
        }
    }

    /// `ground` or the body's name.
    pub fn body_label(&self, body: Option<BodyId>) -> &str {
        body.map_or("ground", |b| self.bodies[b].name.as_str())
    }

    /// Total number of elastic modes.
    pub fn modes(&self) -> usize {
        self.bodies.iter().map(|b| b.modal.modes()).sum()
    }
}
