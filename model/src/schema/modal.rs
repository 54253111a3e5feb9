use super::{Mat3, Vec3};
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

/// `[k][i]` → a 3×3 matrix (array of rows).
pub type MatrixGrid = Vec<Vec<Mat3>>;

/// Modal data of one flexible body, inline (`[body.modal]`) or in a file
/// (`modal_file = "..."`); `flexloop modal beam` writes this format.
///
/// Matrices are arrays of rows. All integrals are over the body's mass in
/// the undeformed configuration, in body axes, about the body origin O.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawModal {
    /// Number of modes n.
    pub modes: Spanned<i64>,
    pub mass: Spanned<f64>,
    pub center_of_mass: Spanned<Vec3>,
    /// Second moment of inertia about O (not about the center of mass), 3×3.
    pub inertia_origin: Spanned<Mat3>,
    /// E = ∫φᵀφ dm, n×n.
    pub modal_mass: Spanned<Vec<Vec<f64>>>,
    /// Natural frequencies (Hz); requires a diagonal modal mass.
    pub frequencies_hz: Option<Spanned<Vec<f64>>>,
    /// Modal damping ratios ζ (with `frequencies_hz`).
    pub damping_ratios: Option<Spanned<Vec<f64>>>,
    /// Modal stiffness matrix K, n×n (instead of `frequencies_hz`).
    pub stiffness: Option<Spanned<Vec<Vec<f64>>>>,
    /// Modal damping matrix C, n×n (with `stiffness`).
    pub damping: Option<Spanned<Vec<Vec<f64>>>>,
    /// ∫φ dm, 3×n.
    pub phi_dm: Spanned<Vec<Vec<f64>>>,
    /// ∫ r̃ φ dm, 3×n.
    pub r_cross_phi_dm: Spanned<Vec<Vec<f64>>>,
    /// `[k][i]` = ∫ φ_k × φ_i dm, n×n×3.
    pub phi_cross_phi_dm: Spanned<Vec<Vec<Vec3>>>,
    /// `[k]` = ∫ φ_k rᵀ dm, n×3×3.
    pub phi_r_dm: Spanned<Vec<Mat3>>,
    /// `[k][i]` = ∫ φ_k φ_iᵀ dm, n×n×3×3; without it the body runs the
    /// paper's efficient kinematics (Eq. 5) instead of the exact ones.
    pub phi_phi_dm: Option<Spanned<MatrixGrid>>,
    /// Optional description of each mode.
    #[serde(default)]
    pub labels: Vec<String>,
    /// `[[shortening]]`: the axial shortening of each beam of the body
    /// (geometric stiffness; `flexloop modal beam` writes it).
    #[serde(default)]
    pub shortening: Vec<RawShortening>,
    /// Mode shapes at named nodes.
    #[serde(default)]
    pub nodes: BTreeMap<Spanned<String>, Spanned<RawModalNode>>,
}

/// Position and mode shapes of one node: translation φ_Q and small rotation ψ_Q, 3×n each.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawModalNode {
    pub position: Spanned<Vec3>,
    pub phi: Spanned<Vec<Vec<f64>>>,
    pub psi: Spanned<Vec<Vec<f64>>>,
    /// The node's axial shortening on its beam.
    pub shortening: Option<RawNodeShortening>,
}

/// One beam's shortening integrals U and L (n×n) along its unit `axis`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawShortening {
    pub axis: Spanned<Vec3>,
    pub uniform: Spanned<Vec<Vec<f64>>>,
    pub linear: Spanned<Vec<Vec<f64>>>,
}

/// A node's shortening: P(x_Q) (n×n) along the unit `axis` of its beam.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct RawNodeShortening {
    pub axis: Spanned<Vec3>,
    pub slopes: Spanned<Vec<Vec<f64>>>,
}
