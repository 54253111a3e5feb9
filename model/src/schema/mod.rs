//! The mechanism file as written: serde types that keep the source span of
//! every value so that validation can point at it. Nothing here is checked
//! beyond TOML syntax and value types; `validate` turns these into a `Model`.
//!
//! Enum-like choices with kind-specific fields are flat structs with optional
//! fields (not serde-tagged enums): serde's tagged and untagged enums buffer
//! their content and lose the spans, and a flat struct lets validation say
//! "`axis` is not used by a spherical joint" instead of a generic serde error.

mod body;
mod fixed;
mod force;
mod joint;
mod loop_joint;
mod modal;
mod table;

pub use body::{RawBeam, RawBody, RawBodyInitial, RawKinematics, RawSection, SectionShape};
pub use fixed::{Entry, Fixed, Mat3, Vec3};
pub use force::{RawLoad, RawSpring};
pub use joint::{JointKindName, RawJoint, RawJointInitial, RawJointSpring, ScalarOrList};
pub use loop_joint::{LoopKindName, RawLoop};
pub use modal::{MatrixGrid, RawModal, RawModalNode, RawNodeShortening, RawShortening};

use serde::Deserialize;
use std::collections::BTreeMap;
pub use toml::Spanned;

/// A top-level element with a `name` field.
pub trait Named {
    fn name(&self) -> &Spanned<String>;
}

macro_rules! named {
    ($($t:ty),*) => {$(
        impl Named for $t {
            fn name(&self) -> &Spanned<String> {
                &self.name
            }
        }
    )*};
}
named!(RawBody, RawJoint, RawLoop, RawSpring, RawLoad);

table::tables_only! {
    RawMechanism => "a mechanism file: a TOML table of keys and [[body]], [[joint]] … tables",
    RawGround => "a table like `[ground] nodes = { name = [x, y, z] }`",
    RawBody => "a [[body]] table",
    RawBodyInitial => "a table like `initial = { modal = [...], modal_speeds = [...] }`",
    RawBeam => "a [body.beam] table",
    RawSection => "a table like `section = { shape = \"circle\", diameter = d }`",
    RawJoint => "a [[joint]] table",
    RawJointSpring => "a table like `spring = { stiffness = k, damping = c, rest = θ₀ }`",
    RawJointInitial => "a table like `initial = { coordinates = [...] }`",
    RawLoop => "a [[loop]] table",
    RawSpring => "a [[spring]] table",
    RawLoad => "a [[load]] table",
    RawRotation => "a table like `{ axis = [x, y, z], angle_deg = a }`, `{ matrix = [...] }` or `{ quaternion = [w, x, y, z] }`",
    RawModal => "a table of modal data",
    RawModalNode => "a table like `[nodes.NAME]` with `position`, `phi` and `psi`",
    RawShortening => "a [[shortening]] table with `axis`, `uniform` and `linear`",
    RawNodeShortening => "a table like `shortening = { axis = [x, y, z], slopes = [...] }`",
}

/// Named points: `name = [x, y, z]`.
pub type RawNodes = BTreeMap<Spanned<String>, Spanned<Vec3>>;

/// A whole mechanism file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawMechanism {
    pub name: Option<Spanned<String>>,
    pub description: Option<String>,
    pub gravity: Option<Spanned<Vec3>>,
    pub ground: Option<Spanned<RawGround>>,
    #[serde(default, rename = "body")]
    pub bodies: Vec<Spanned<RawBody>>,
    #[serde(default, rename = "joint")]
    pub joints: Vec<Spanned<RawJoint>>,
    #[serde(default, rename = "loop")]
    pub loops: Vec<Spanned<RawLoop>>,
    #[serde(default, rename = "spring")]
    pub springs: Vec<Spanned<RawSpring>>,
    #[serde(default, rename = "load")]
    pub loads: Vec<Spanned<RawLoad>>,
}

/// `[ground]`: named points fixed in the inertial frame.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawGround {
    #[serde(default)]
    pub nodes: RawNodes,
}

/// A constant rotation, in exactly one of three forms.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawRotation {
    pub axis: Option<Spanned<Vec3>>,
    pub angle_deg: Option<Spanned<f64>>,
    /// Rotation matrix, rows; maps child components to parent components.
    pub matrix: Option<Spanned<Mat3>>,
    /// Unit quaternion `[w, x, y, z]`.
    pub quaternion: Option<Spanned<Fixed<f64, 4>>>,
}
