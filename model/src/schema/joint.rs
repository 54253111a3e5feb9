use super::RawRotation;
use serde::Deserialize;
use toml::Spanned;

/// `[[joint]]`: a tree joint from a parent node (or ground) to a child body.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawJoint {
    pub name: Spanned<String>,
    pub kind: Spanned<JointKindName>,
    pub parent: Spanned<String>,
    pub child: Spanned<String>,
    pub axis: Option<Spanned<[f64; 3]>>,
    pub axes: Option<Spanned<Vec<Spanned<[f64; 3]>>>>,
    pub rotation: Option<Spanned<RawRotation>>,
    pub spring: Option<Spanned<RawJointSpring>>,
    pub actuated: Option<Spanned<bool>>,
    pub prescribed: Option<Spanned<Vec<Spanned<String>>>>,
    pub initial: Option<Spanned<RawJointInitial>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKindName {
    Revolute,
    Hooke,
    Spherical,
    Slider,
    Free,
    Weld,
}

/// `spring = { stiffness = .., damping = .., rest = .. }`, per dof.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawJointSpring {
    pub stiffness: Option<Spanned<ScalarOrList>>,
    pub damping: Option<Spanned<ScalarOrList>>,
    pub rest: Option<Spanned<ScalarOrList>>,
}

/// One number for every dof, or one per dof.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum ScalarOrList {
    Scalar(f64),
    List(Vec<f64>),
}

/// `[joint.initial]`: joint coordinates and speeds at t = 0.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawJointInitial {
    /// Angles (rad) and displacements (m) of revolute, Hooke and slider joints.
    pub coordinates: Option<Spanned<Vec<f64>>>,
    /// Orientation of a spherical or free joint's child relative to the parent node.
    pub orientation: Option<Spanned<RawRotation>>,
    /// Position of a free joint's child origin in the parent node frame.
    pub position: Option<Spanned<[f64; 3]>>,
    /// Generalized speeds, in dof order.
    pub speeds: Option<Spanned<Vec<f64>>>,
}
