use super::Joint;
use crate::modal::{BeamSpec, ModalData};
use nalgebra::{DVector, Matrix3, Matrix3xX, Vector3};
use std::path::PathBuf;

/// Rigid-body mass properties of the undeformed body (the M₁ blocks, Eq. 12).
#[derive(Debug, Clone, PartialEq)]
pub struct MassProperties {
    pub mass: f64,
    pub center_of_mass: Vector3<f64>,
    /// Inertia about the body origin O (I^{j/O} of Eq. 12), body axes.
    pub inertia_origin: Matrix3<f64>,
}

impl MassProperties {
    /// From mass, center of mass and inertia about the center of mass (parallel axes).
    pub fn from_center(mass: f64, center_of_mass: Vector3<f64>, inertia_center: Matrix3<f64>) -> Self {
        MassProperties {
            mass,
            center_of_mass,
            inertia_origin: inertia_center + steiner(mass, &center_of_mass),
        }
    }

    /// First moment S = m c about O (S^{j/O} of Eq. 12).
    pub fn first_moment(&self) -> Vector3<f64> {
        self.center_of_mass * self.mass
    }

    /// Inertia about the center of mass.
    pub fn inertia_center(&self) -> Matrix3<f64> {
        self.inertia_origin - steiner(self.mass, &self.center_of_mass)
    }
}

/// Parallel-axis term m (|c|² I − c cᵀ).
pub(crate) fn steiner(mass: f64, c: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * mass
}

/// A named point of a body with its mode shapes (Eqs. 22–25): elastic
/// displacement φ_Q q and small elastic rotation ψ_Q q.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub name: String,
    /// Undeformed position r_Q from O, body axes.
    pub position: Vector3<f64>,
    /// Translational mode shapes φ_Q, 3×n.
    pub phi: Matrix3xX<f64>,
    /// Rotational mode shapes ψ_Q, 3×n.
    pub psi: Matrix3xX<f64>,
    /// The axial shortening of the beam the node sits on (beam bodies on
    /// exact kinematics).
    pub shortening: Option<crate::modal::NodeShortening>,
}

impl Node {
    /// The body origin O with `modes` zero mode shapes (modes are clamped at O).
    pub fn origin(modes: usize) -> Self {
        Node {
            name: super::ORIGIN_NODE.to_string(),
            position: Vector3::zeros(),
            phi: Matrix3xX::zeros(modes),
            psi: Matrix3xX::zeros(modes),
            shortening: None,
        }
    }
}

/// Where a body's mass and modal data came from.
#[derive(Debug, Clone, PartialEq)]
pub enum BodySource {
    Rigid,
    /// Computed by the FE beam preprocessing of `model::modal`: one or
    /// more beams clamped at the origin, and the rigid hub if any (mass
    /// properties of the body's own `mass` keys).
    Beam {
        beams: Vec<BeamSpec>,
        hub: Option<MassProperties>,
    },
    /// Given directly, inline or in the named file.
    Modal {
        file: Option<PathBuf>,
    },
}

/// One body with its inboard joint.
#[derive(Debug, Clone)]
pub struct Body {
    pub name: String,
    pub mass: MassProperties,
    /// n = 0 for a rigid body.
    pub modal: ModalData,
    /// Node 0 is the origin O (zero mode shapes).
    pub nodes: Vec<Node>,
    pub joint: Joint,
    /// Modal coordinates q at t = 0.
    pub initial_modal: DVector<f64>,
    /// Modal speeds σ (Eq. 4) at t = 0.
    pub initial_modal_speeds: DVector<f64>,
    pub source: BodySource,
    /// The velocity field of a flexible body (rigid bodies: any).
    pub kinematics: Kinematics,
}

/// Which velocity field a flexible body runs (`kinematics` and
/// `geometric_stiffness` in the mechanism file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kinematics {
    /// The paper's Eq. 5, v^P = v^O + ω × r + φσ: constant mass matrix,
    /// exact only where ω × φ lies in the span of the modes.
    #[default]
    Paper,
    /// Eq. 1 exactly, v^P = v^O + ω × (r + φq) + φq̇, in the speeds of
    /// Eq. 7 (needs ∫φ_k φ_iᵀ dm, `ModalData::phi_phi`).
    Exact,
    /// Eq. 1 with the beams' axial shortening to second order
    /// (`modal::Shortening`): the geometric stiffness of axial loads.
    ExactWithShortening,
}

impl Body {
    /// Exact floating-frame kinematics (Eq. 1): chosen, and possible with
    /// the body's modal data (validation refuses the choice without them).
    pub fn exact_kinematics(&self) -> bool {
        self.kinematics != Kinematics::Paper && self.modal.has_second_moments()
    }

    /// The beams' shortening (geometric stiffness) is modelled.
    pub fn shortening(&self) -> bool {
        self.kinematics == Kinematics::ExactWithShortening && self.exact_kinematics()
    }

    pub fn is_flexible(&self) -> bool {
        self.modal.modes() > 0
    }

    pub fn node_index(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.name == name)
    }
}
