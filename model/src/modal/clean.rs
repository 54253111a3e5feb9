//! Round-off removed at the source. Modal data computed by a mass model or
//! read from an FE code carries rounding noise where the exact value is
//! zero (the couplings between bending modes of a straight beam in two
//! orthogonal planes, the off-diagonal entries of E for orthogonal modes,
//! mode-shape components off a beam's plane of bending: ~1e-20 beside
//! entries of order 1) and last-bit asymmetry in E, K and C. Left in, the
//! noise becomes generated code (a multiply by -6.7e-20 per entry) and
//! the asymmetry breaks the symmetric factorizations. So every body's
//! modal data is cleaned once, when the model is validated, and the
//! reference and the generated solver see the same numbers:
//!
//! - E, K, C and the shortening integrals are symmetrized, (A + Aᵀ)/2;
//! - every entry whose magnitude is below [`RELATIVE_ZERO`] times the
//!   largest entry of its matrix (for ∫φ×φ, ∫φrᵀ and ∫φφᵀ: of all their
//!   components; for node shapes: of that node's φ_Q, resp. ψ_Q) is set to
//!   exact zero.
//!
//! The threshold sits three orders above the rounding of the mass-model
//! sums (≈ ε·√(slices) ≈ 1e-15 relative) and far below any physical
//! coupling (mode couplings and shape components that matter are ≥ 1e-8 of
//! their matrix), so it removes noise and nothing else.

use super::ModalData;
use crate::mechanism::Node;
use nalgebra::{DMatrix, Dim, Matrix, RawStorageMut};

/// Entries below this fraction of their matrix's largest are noise.
pub const RELATIVE_ZERO: f64 = 1e-13;

/// Zeros the entries of `ms` below `RELATIVE_ZERO` times their largest.
fn zero_small<R: Dim, C: Dim, S: RawStorageMut<f64, R, C>>(ms: &mut [&mut Matrix<f64, R, C, S>]) {
    let largest = ms.iter().map(|m| m.amax()).fold(0.0, f64::max);
    let below = RELATIVE_ZERO * largest;
    for m in ms.iter_mut() {
        m.apply(|x| {
            if x.abs() < below {
                *x = 0.0;
            }
        });
    }
}

fn symmetrize(m: &mut DMatrix<f64>) {
    if m.is_square() {
        *m = (&*m + m.transpose()) * 0.5;
    }
}

/// The modal data and node shapes of one body, cleaned (see the module doc).
pub fn clean(mut modal: ModalData, mut nodes: Vec<Node>) -> (ModalData, Vec<Node>) {
    for m in [&mut modal.modal_mass, &mut modal.stiffness, &mut modal.damping] {
        symmetrize(m);
        zero_small(&mut [m]);
    }
    zero_small(&mut [&mut modal.phi]);
    zero_small(&mut [&mut modal.r_cross_phi]);
    let [a, b, c] = &mut modal.phi_cross_phi;
    zero_small(&mut [a, b, c]);
    zero_small(&mut modal.phi_r.iter_mut().collect::<Vec<_>>());
    if let Some(pp) = &mut modal.phi_phi {
        zero_small(&mut pp.iter_mut().collect::<Vec<_>>());
    }
    for s in &mut modal.shortening {
        for m in [&mut s.uniform, &mut s.linear] {
            symmetrize(m);
            zero_small(&mut [m]);
        }
    }
    for n in &mut nodes {
        zero_small(&mut [&mut n.phi]);
        zero_small(&mut [&mut n.psi]);
        if let Some(s) = &mut n.shortening {
            symmetrize(&mut s.slopes);
            zero_small(&mut [&mut s.slopes]);
        }
    }
    (modal, nodes)
}
