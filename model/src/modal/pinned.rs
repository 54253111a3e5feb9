//! A flexible body pinned at its origin about one axis: the frequencies of
//! the system (rotation about the axis, modal coordinates) at q = 0. It
//! shows how well a body's modes represent vibration with its root free to
//! turn, which clamped modes reach slowly (see `static_correction`).

use super::ModalData;
use super::eigen::symmetric_eigen;
use crate::mechanism::MassProperties;
use nalgebra::{DMatrix, Vector3};

/// The nonzero natural frequencies (Hz, ascending) of the body pinned at O
/// about the unit `axis` (body axes), over the modes the rotation couples
/// to (the others keep their own frequencies): mass matrix [[aᵀI_Oa,
/// aᵀ∫r̃φ dm], [·ᵀ, E]], stiffness diag(0, K) (Eqs. 12–13 at q = 0). `None`
/// when the mass matrix is not positive definite.
pub fn pinned_frequencies(mass: &MassProperties, modal: &ModalData, axis: &Vector3<f64>) -> Option<Vec<f64>> {
    let inertia = axis.dot(&(mass.inertia_origin * axis));
    let coupling = axis.transpose() * &modal.r_cross_phi;
    // Uncoupled: the modal integral is rounding beside the body's inertia.
    let coupled: Vec<usize> = (0..modal.modes())
        .filter(|&k| coupling[k].abs() > 1e-9 * inertia.sqrt())
        .collect();
    let n = coupled.len();
    let mut m = DMatrix::zeros(n + 1, n + 1);
    let mut k = DMatrix::zeros(n + 1, n + 1);
    m[(0, 0)] = inertia;
    for (i, &a) in coupled.iter().enumerate() {
        m[(0, i + 1)] = coupling[a];
        m[(i + 1, 0)] = coupling[a];
        for (j, &b) in coupled.iter().enumerate() {
            m[(i + 1, j + 1)] = modal.modal_mass[(a, b)];
            k[(i + 1, j + 1)] = modal.stiffness[(a, b)];
        }
    }
    // L⁻¹ K L⁻ᵀ with M = L Lᵀ: symmetric, the same eigenvalues as M⁻¹K.
    let l = m.cholesky()?.l();
    let li = l.try_inverse()?;
    let a = &li * k * li.transpose();
    let eig = symmetric_eigen((&a + a.transpose()) * 0.5)?;
    let mut w: Vec<f64> = eig
        .eigenvalues
        .iter()
        .map(|l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    w.sort_by(f64::total_cmp);
    w.remove(0); // the rigid rotation
    Some(w)
}
