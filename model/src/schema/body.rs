use super::{Mat3, RawModal, RawNodes, Vec3};
use crate::modal::{Direction, MassModelKind};
use serde::Deserialize;
use toml::Spanned;

/// `[[body]]`: rigid (mass properties), beam (FE preprocessing) or modal data.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawBody {
    pub name: Spanned<String>,
    pub mass: Option<Spanned<f64>>,
    pub center_of_mass: Option<Spanned<Vec3>>,
    /// Full inertia about the center of mass, body axes.
    pub inertia: Option<Spanned<Mat3>>,
    /// Principal inertia about the center of mass along the body axes.
    pub principal_inertia: Option<Spanned<Vec3>>,
    pub nodes: Option<Spanned<RawNodes>>,
    pub beam: Option<Spanned<RawBeam>>,
    /// `[[body.beams]]`: several beams clamped at the origin.
    pub beams: Option<Spanned<Vec<Spanned<RawBeam>>>>,
    pub modal: Option<Spanned<RawModal>>,
    pub modal_file: Option<Spanned<String>>,
    /// Velocity field of a flexible body: `paper` (Eq. 5, the default) or
    /// `exact` (Eq. 1; needs ∫φφᵀ dm in the modal data).
    pub kinematics: Option<Spanned<RawKinematics>>,
    /// The beams' axial shortening (geometric stiffness), with exact
    /// kinematics; default false.
    pub geometric_stiffness: Option<Spanned<bool>>,
    pub initial: Option<Spanned<RawBodyInitial>>,
}

/// `kinematics = "exact" | "paper"`.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum RawKinematics {
    Exact,
    Paper,
}

/// `[body.initial]`: modal coordinates and modal speeds σ at t = 0.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawBodyInitial {
    pub modal: Option<Spanned<Vec<f64>>>,
    pub modal_speeds: Option<Spanned<Vec<f64>>>,
}

/// `[body.beam]` (or each `[[body.beams]]`): a straight Euler–Bernoulli beam
/// clamped at the body origin.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawBeam {
    pub length: Spanned<f64>,
    pub direction: Option<Spanned<Direction>>,
    pub elements: Spanned<i64>,
    pub modes: Spanned<i64>,
    pub mass_model: Option<Spanned<MassModelKind>>,
    pub density: Spanned<f64>,
    pub youngs_modulus: Spanned<f64>,
    pub shear_modulus: Spanned<f64>,
    pub section: Spanned<RawSection>,
    pub damping_ratio: Option<Spanned<f64>>,
    pub static_correction: Option<Spanned<bool>>,
}

/// `section = { shape = "...", ... }`; which fields apply depends on `shape`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawSection {
    pub shape: Spanned<SectionShape>,
    pub diameter: Option<Spanned<f64>>,
    pub outer_diameter: Option<Spanned<f64>>,
    pub wall_thickness: Option<Spanned<f64>>,
    pub width: Option<Spanned<f64>>,
    pub height: Option<Spanned<f64>>,
    pub area: Option<Spanned<f64>>,
    pub iyy: Option<Spanned<f64>>,
    pub izz: Option<Spanned<f64>>,
    pub torsion_constant: Option<Spanned<f64>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SectionShape {
    Circle,
    Tube,
    Rectangle,
    General,
}
