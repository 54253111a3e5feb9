//! A body made of one or more clamped beams sharing its origin (a boom, the
//! four booms of a sail), plus an optional rigid hub.
//!
//! Clamped at O, the beams do not couple elastically: the body's modes are
//! the union of each beam's cantilever modes (in beam order), its stiffness
//! and damping block-diagonal, and its mass model the union of the beams'
//! slices, each moving only in its own beam's modes. Every modal integral
//! (Eqs. 12–13), including the inertial coupling of modes of different
//! beams through the rigid motion, follows from that one mass model.

use super::{BeamModes, BeyondTip, MassModel, ModalData, NodeShortening, Shortening, Slice};
use crate::mechanism::MassProperties;
use nalgebra::{DMatrix, DVector, Matrix3xX, Vector3};

/// The solved beams of one body and its combined mass model.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamBody {
    beams: Vec<BeamModes>,
    /// Where each beam's modes start among the body's.
    offsets: Vec<usize>,
    pub mass_model: MassModel,
}

impl BeamBody {
    /// Combines the beams and a rigid hub (mass properties about O, with no
    /// elastic motion).
    pub fn new(beams: Vec<BeamModes>, hub: Option<&MassProperties>) -> Self {
        let mut offsets = Vec::with_capacity(beams.len());
        let mut modes = 0;
        for b in &beams {
            offsets.push(modes);
            modes += b.count();
        }
        let mut slices = Vec::new();
        for (b, &at) in beams.iter().zip(&offsets) {
            for s in &b.mass_model.slices {
                slices.push(Slice {
                    translation: widen(&s.translation, at, modes),
                    rotation: widen(&s.rotation, at, modes),
                    ..s.clone()
                });
            }
        }
        if let Some(hub) = hub {
            slices.push(Slice {
                mass: hub.mass,
                center: hub.center_of_mass,
                inertia: hub.inertia_center(),
                translation: Matrix3xX::zeros(modes),
                rotation: Matrix3xX::zeros(modes),
            });
        }
        BeamBody {
            beams,
            offsets,
            mass_model: MassModel { modes, slices },
        }
    }

    /// K = diag ω², C = diag 2ζω over every beam's mass-normalized modes;
    /// labels name the beam when there are several ("beam 2 bending-z 1").
    pub fn modal_data(&self) -> ModalData {
        let (mut k, mut c, mut labels) = (Vec::new(), Vec::new(), Vec::new());
        for (i, b) in self.beams.iter().enumerate() {
            for (w, label) in b.frequencies.iter().zip(&b.labels) {
                k.push(w * w);
                c.push(2.0 * b.spec().damping_ratio * w);
                labels.push(if self.beams.len() > 1 {
                    format!("beam {} {label}", i + 1)
                } else {
                    label.clone()
                });
            }
        }
        let diag = |v: Vec<f64>| DMatrix::from_diagonal(&DVector::from_vec(v));
        let mut data = self.mass_model.modal_data(diag(k), diag(c), labels);
        let n = self.mass_model.modes;
        data.shortening = self
            .beams
            .iter()
            .zip(&self.offsets)
            .map(|(b, &at)| {
                let (u, l) = b.shortening();
                Shortening {
                    axis: b.axis(),
                    uniform: widen_square(&u, at, n),
                    linear: widen_square(&l, at, n),
                }
            })
            .collect();
        data
    }

    /// The shortening of a node: that of the beam [`BeamBody::node_shapes`]
    /// puts it on (`None` on the hub).
    pub fn node_shortening(&self, position: &Vector3<f64>) -> Option<NodeShortening> {
        let n = self.mass_model.modes;
        let (b, at) = self.beam_of(position)?;
        Some(NodeShortening {
            axis: b.axis(),
            slopes: widen_square(&b.slopes_to(position), at, n),
        })
    }

    /// The beam a point moves with and where its modes start.
    fn beam_of(&self, position: &Vector3<f64>) -> Option<(&BeamModes, usize)> {
        self.beams
            .iter()
            .zip(&self.offsets)
            .filter_map(|(b, &at)| {
                let local = b.spec().direction.rotation().transpose() * position;
                (local.x > 0.0).then(|| (b, at, local.y.hypot(local.z)))
            })
            .min_by(|x, y| x.2.total_cmp(&y.2))
            .map(|(b, at, _)| (b, at))
    }

    pub fn mass_properties(&self) -> MassProperties {
        self.mass_model.mass_properties()
    }

    /// Mode shapes (φ_Q, ψ_Q) of a point, body axes: it moves with the
    /// section through it of the beam whose axis it lies nearest to, among
    /// the beams it is ahead of the root of; behind every root it is on the
    /// rigid hub and does not move elastically.
    pub fn node_shapes(
        &self,
        position: &Vector3<f64>,
    ) -> Result<(Matrix3xX<f64>, Matrix3xX<f64>), BeyondTip> {
        let n = self.mass_model.modes;
        match self.beam_of(position) {
            None => Ok((Matrix3xX::zeros(n), Matrix3xX::zeros(n))),
            Some((b, at)) => {
                let (phi, psi) = b.node_shapes(position)?;
                Ok((widen(&phi, at, n), widen(&psi, at, n)))
            }
        }
    }
}

/// A beam's 3×m shape columns placed at columns `at..at + m` of 3×n.
fn widen(m: &Matrix3xX<f64>, at: usize, n: usize) -> Matrix3xX<f64> {
    let mut out = Matrix3xX::zeros(n);
    out.columns_mut(at, m.ncols()).copy_from(m);
    out
}

/// A beam's m×m block placed at `at..at + m` of an n×n zero matrix.
fn widen_square(m: &DMatrix<f64>, at: usize, n: usize) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(n, n);
    out.view_mut((at, at), m.shape()).copy_from(m);
    out
}
