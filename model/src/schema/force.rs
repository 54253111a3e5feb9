use crate::mechanism::LoadFrame;
use serde::Deserialize;
use toml::Spanned;

/// `[[spring]]`: a point-to-point spring-damper between two nodes.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawSpring {
    pub name: Spanned<String>,
    pub a: Spanned<String>,
    pub b: Spanned<String>,
    pub stiffness: Spanned<f64>,
    pub damping: Option<Spanned<f64>>,
    pub rest_length: Spanned<f64>,
}

/// `[[load]]`: an external force and/or torque at a node, given as inputs.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawLoad {
    pub name: Spanned<String>,
    pub node: Spanned<String>,
    pub force: Option<Spanned<bool>>,
    pub torque: Option<Spanned<bool>>,
    pub frame: Option<Spanned<LoadFrame>>,
}
