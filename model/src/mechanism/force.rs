use super::NodeRef;
use serde::Deserialize;

/// Basis in which the components of a node load input are given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LoadFrame {
    /// Along the axes of the node's body frame.
    Body,
    /// Along the ground (inertial) axes.
    Ground,
}

/// A linear point-to-point spring-damper: tension k (ℓ − ℓ₀) + c ℓ̇ along the line a → b.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSpring {
    pub name: String,
    pub a: NodeRef,
    pub b: NodeRef,
    pub stiffness: f64,
    pub damping: f64,
    pub rest_length: f64,
}

/// An external force and/or torque applied at a body node, supplied as
/// inputs (force components first, then torque).
#[derive(Debug, Clone, PartialEq)]
pub struct NodeLoad {
    pub name: String,
    pub node: NodeRef,
    pub force: bool,
    pub torque: bool,
    pub frame: LoadFrame,
}

impl NodeLoad {
    /// Names of this load's input components, in input order.
    pub fn input_names(&self) -> Vec<&'static str> {
        let mut names = Vec::new();
        if self.force {
            names.extend(["fx", "fy", "fz"]);
        }
        if self.torque {
            names.extend(["tx", "ty", "tz"]);
        }
        names
    }
}
