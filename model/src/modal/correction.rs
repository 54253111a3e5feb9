//! Static correction of a truncated modal basis (modal truncation
//! augmentation, Dickens & Wilson): the part of the static response to
//! given loads that the kept modes miss, appended as Ritz vectors.
//!
//! A clamped body whose joint lets its root turn freely (a beam on a light
//! hub) vibrates in modes with almost no bending moment at the root, which
//! every clamped mode has: the clamped series converges slowly for them
//! (on the validation beam, 3 in-plane clamped modes put its second system
//! frequency 3.4e-3 high, 5 put it 9.6e-5 high). The loads such motion
//! puts on the beam are its own inertia under the rigid-body accelerations
//! of the root, so their static responses K⁻¹MR, less their projection on
//! the kept modes, are what the basis lacks.

use super::eigen::{columns, symmetric_eigen};
use nalgebra::{DMatrix, DVector};

/// Relative M-norm below which a correction is taken to lie in the span of
/// the kept modes and the corrections before it (its residual is rounding).
const DEFLATION: f64 = 1e-8;

/// The residual static shapes of `loads` (columns, as forces on the free
/// dofs) for the pencil (K, M), M-orthogonal to `modes` (M-orthonormal
/// eigenvectors) and among themselves, and K-diagonal: the Rayleigh–Ritz
/// vectors of their span, eigenvalues ascending. Because each residual is
/// also K-orthogonal to the kept modes (Φᵀ K (K⁻¹F − ΦΦᵀMK⁻¹F) = ΦᵀF −
/// ΛΛ⁻¹ΦᵀF = 0), the kept modes stay exact eigenpairs of the augmented
/// basis. Loads already in the kept span are dropped. `None` when K is
/// not positive definite.
pub fn residual_shapes(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    modes: &DMatrix<f64>,
    loads: &DMatrix<f64>,
) -> Option<(Vec<f64>, DMatrix<f64>)> {
    let statics = k.clone().cholesky()?.solve(loads);
    let mut basis: Vec<DVector<f64>> = Vec::new();
    for s in statics.column_iter() {
        let mut x = s.into_owned();
        let before = m_norm(m, &x);
        // Two passes of M-Gram–Schmidt against the kept modes and the
        // corrections so far: one pass leaves O(ε κ) of them behind.
        for _ in 0..2 {
            for phi in modes.column_iter() {
                let c = phi.dot(&(m * &x));
                x.axpy(-c, &phi, 1.0);
            }
            for b in &basis {
                let c = b.dot(&(m * &x));
                x.axpy(-c, b, 1.0);
            }
        }
        let after = m_norm(m, &x);
        if after > DEFLATION * before && after.is_finite() {
            basis.push(x / after);
        }
    }
    if basis.is_empty() {
        return Some((Vec::new(), columns(k.nrows(), &[])));
    }
    let s = DMatrix::from_columns(&basis);
    let reduced = s.transpose() * k * &s;
    let eig = symmetric_eigen((&reduced + reduced.transpose()) * 0.5)?;
    let mut order: Vec<usize> = (0..basis.len()).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let mut shapes = Vec::with_capacity(order.len());
    for &i in &order {
        let mut x = &s * eig.eigenvectors.column(i);
        if x[x.iamax()] < 0.0 {
            x.neg_mut();
        }
        shapes.push(x);
    }
    let values = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    Some((values, columns(k.nrows(), &shapes)))
}

fn m_norm(m: &DMatrix<f64>, x: &DVector<f64>) -> f64 {
    x.dot(&(m * x)).max(0.0).sqrt()
}
