use super::{RawRotation, Vec3};
use serde::Deserialize;
use toml::Spanned;

/// `[[loop]]`: a cut joint between two nodes (or a node and ground).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawLoop {
    pub name: Spanned<String>,
    pub kind: Spanned<LoopKindName>,
    pub a: Spanned<String>,
    pub b: Spanned<String>,
    pub axis: Option<Spanned<Vec3>>,
    pub axes: Option<Spanned<Vec<Spanned<Vec3>>>>,
    pub translations: Option<Spanned<Vec<Spanned<Vec3>>>>,
    pub rotations: Option<Spanned<Vec<Spanned<Vec3>>>>,
    pub rotation: Option<Spanned<RawRotation>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LoopKindName {
    Spherical,
    Revolute,
    Hooke,
    Weld,
    Components,
}
