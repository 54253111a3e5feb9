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
    /// Names of the six possible components: force, then torque.
    pub const COMPONENTS: [&'static str; 6] = ["fx", "fy", "fz", "tx", "ty", "tz"];

    /// This load's input components (indices into [`Self::COMPONENTS`]), in input order.
    pub fn components(&self) -> Vec<usize> {
        let mut c = Vec::new();
        if self.force {
            c.extend(0..3);
        }
        if self.torque {
            c.extend(3..6);
        }
        c
    }
}
