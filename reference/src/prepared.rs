//! The model's constants converted once to the scalar type of a pass.

use crate::scalar::{Scalar, c};
use flexloop_model::{JointKind, LoopKind, Model};
use nalgebra::{DMatrix, Matrix3, Matrix3xX, Vector3};

/// A node: undeformed position r_Q and mode shapes φ_Q, ψ_Q (body axes).
pub struct PNode<T: Scalar> {
    pub r: Vector3<T>,
    pub phi: Matrix3xX<T>,
    pub psi: Matrix3xX<T>,
    /// The shortening's axis e and P_Q: the node moves by −½ qᵀP_Q q e.
    pub shortening: Option<(Vector3<T>, DMatrix<T>)>,
}

/// One body's constants.
pub struct PBody<T: Scalar> {
    pub nodes: Vec<PNode<T>>,
    /// E⁻¹ (Eq. 7).
    pub e_inv: DMatrix<T>,
    /// Components of ∫φ_k × φ_i dm (see `ModalData::phi_cross_phi`).
    pub cross: [DMatrix<T>; 3],
    pub mass: T,
    pub stiffness: DMatrix<T>,
    /// Joint axes (parent node frame) and the constant joint rotation C₀.
    pub axes: Vec<Vector3<T>>,
    pub joint_rotation: Matrix3<T>,
}

/// A loop's constrained directions (node-a axes) and closure rotation C₀.
pub struct PLoop<T: Scalar> {
    pub translations: Vec<Vector3<T>>,
    pub rotations: Vec<Vector3<T>>,
    pub closure_rotation: Matrix3<T>,
    /// The revolute axis, or the Hooke axes, that the position-level
    /// rotation residual is written with.
    pub axes: Vec<Vector3<T>>,
}

pub struct Prepared<T: Scalar> {
    pub bodies: Vec<PBody<T>>,
    pub loops: Vec<PLoop<T>>,
    pub ground: Vec<Vector3<T>>,
    pub gravity: Vector3<T>,
}

fn v3<T: Scalar>(v: &Vector3<f64>) -> Vector3<T> {
    v.map(c)
}

impl<T: Scalar> Prepared<T> {
    pub fn new(model: &Model) -> Self {
        let bodies = model
            .bodies
            .iter()
            .map(|b| {
                let d = &b.modal;
                let n = d.modes();
                let e_inv = d
                    .modal_mass
                    .clone()
                    .cholesky()
                    .map_or_else(|| DMatrix::zeros(n, n), |ch| ch.inverse());
                let p = &b.mass;
                let axes = match &b.joint.kind {
                    JointKind::Revolute { axis } => vec![*axis],
                    JointKind::Hooke { axes } => axes.to_vec(),
                    JointKind::Slider { axes } => axes.clone(),
                    _ => Vec::new(),
                };
                PBody {
                    nodes: b
                        .nodes
                        .iter()
                        .map(|nd| PNode {
                            r: v3(&nd.position),
                            phi: nd.phi.map(c),
                            psi: nd.psi.map(c),
                            shortening: nd.shortening.as_ref().map(|s| (v3(&s.axis), s.slopes.map(c))),
                        })
                        .collect(),
                    e_inv: e_inv.map(c),
                    cross: [0, 1, 2].map(|i| d.phi_cross_phi[i].map(c)),
                    mass: c(p.mass),
                    stiffness: d.stiffness.map(c),
                    axes: axes.iter().map(v3).collect(),
                    joint_rotation: b.joint.rotation.matrix().map(c),
                }
            })
            .collect();
        let loops = model
            .loops
            .iter()
            .map(|l| PLoop {
                translations: l.kind.translation_directions().iter().map(v3).collect(),
                rotations: l.kind.rotation_directions().iter().map(v3).collect(),
                closure_rotation: l.rotation.matrix().map(c),
                axes: match &l.kind {
                    LoopKind::Revolute { axis } => vec![v3(axis)],
                    LoopKind::Hooke { axes } => axes.iter().map(v3).collect(),
                    _ => Vec::new(),
                },
            })
            .collect();
        Prepared {
            bodies,
            loops,
            ground: model.ground.iter().map(|g| v3(&g.position)).collect(),
            gravity: v3(&model.gravity),
        }
    }
}
