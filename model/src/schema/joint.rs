use super::{RawRotation, Vec3};
use serde::Deserialize;
use serde::de::value::SeqAccessDeserializer;
use serde::de::{Deserializer, Error, SeqAccess, Visitor};
use std::fmt;
use toml::Spanned;

/// `[[joint]]`: a tree joint from a parent node (or ground) to a child body.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawJoint {
    pub name: Spanned<String>,
    pub kind: Spanned<JointKindName>,
    pub parent: Spanned<String>,
    pub child: Spanned<String>,
    pub axis: Option<Spanned<Vec3>>,
    pub axes: Option<Spanned<Vec<Spanned<Vec3>>>>,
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
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawJointSpring {
    pub stiffness: Option<Spanned<ScalarOrList>>,
    pub damping: Option<Spanned<ScalarOrList>>,
    pub rest: Option<Spanned<ScalarOrList>>,
}

/// One number for every dof, or one per dof.
#[derive(Debug, Clone)]
pub enum ScalarOrList {
    Scalar(f64),
    List(Vec<f64>),
}

/// By hand: an untagged enum's error is "data did not match any variant of
/// untagged enum ScalarOrList".
impl<'de> Deserialize<'de> for ScalarOrList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ScalarOrList;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or a list of numbers (one per dof)")
            }
            fn visit_f64<E: Error>(self, x: f64) -> Result<ScalarOrList, E> {
                Ok(ScalarOrList::Scalar(x))
            }
            fn visit_i64<E: Error>(self, x: i64) -> Result<ScalarOrList, E> {
                Ok(ScalarOrList::Scalar(x as f64))
            }
            fn visit_u64<E: Error>(self, x: u64) -> Result<ScalarOrList, E> {
                Ok(ScalarOrList::Scalar(x as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<ScalarOrList, A::Error> {
                Vec::deserialize(SeqAccessDeserializer::new(seq)).map(ScalarOrList::List)
            }
        }
        d.deserialize_any(V)
    }
}

/// `[joint.initial]`: joint coordinates and speeds at t = 0.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawJointInitial {
    /// Angles (rad) and displacements (m) of revolute, Hooke and slider joints.
    pub coordinates: Option<Spanned<Vec<f64>>>,
    /// Orientation of a spherical or free joint's child relative to the parent node.
    pub orientation: Option<Spanned<RawRotation>>,
    /// Position of a free joint's child origin in the parent node frame.
    pub position: Option<Spanned<Vec3>>,
    /// Generalized speeds, in dof order.
    pub speeds: Option<Spanned<Vec<f64>>>,
}
