//! The constrained system of Eq. 117: M U̇ = F + A_cᵀλ (+ loads of
//! prescribed dofs), A_c U̇ = −Ȧ_c U, solved densely.

use crate::error::Error;
use nalgebra::{DMatrix, DVector, SVD};

/// Relative singular-value threshold below which a constraint direction is
/// taken as dependent on the others.
const RANK_TOL: f64 = 1e-10;

pub struct Solution {
    pub udot: DVector<f64>,
    /// Multipliers of the constraint rows, in row order.
    pub multipliers: DVector<f64>,
    /// Numerical rank of the constraint system.
    pub rank: usize,
}

/// Solves M U̇ = F + Hᵀμ, G U̇ = b for U̇ and μ.
///
/// G holds the constraint rows (A_c, then a selection row per prescribed
/// speed), H the directions their multipliers act along (A_c again, then
/// the relative-rate rows of the prescribed dofs). With M = LLᵀ (Cholesky),
/// U̇ = M⁻¹(F + Hᵀμ) and (G M⁻¹ Hᵀ) μ = b − G M⁻¹ F. That small system is
/// solved by SVD: redundant constraints give a zero singular value, and the
/// minimum-norm μ (with the rank reported) still gives the unique U̇.
pub fn solve(
    m: &DMatrix<f64>,
    f: &DVector<f64>,
    g: &DMatrix<f64>,
    h: &DMatrix<f64>,
    b: &DVector<f64>,
) -> Result<Solution, Error> {
    let chol = m.clone().cholesky().ok_or(Error::SingularMassMatrix)?;
    let minv_f = chol.solve(f);
    let rows = g.nrows();
    if rows == 0 {
        return finite(Solution {
            udot: minv_f,
            multipliers: DVector::zeros(0),
            rank: 0,
        });
    }
    let minv_ht = chol.solve(&h.transpose());
    let s = g * &minv_ht;
    let rhs = b - g * &minv_f;
    if s.iter().chain(rhs.iter()).any(|x| !x.is_finite()) {
        return Err(Error::NonFiniteResult);
    }
    let svd = SVD::try_new(s, true, true, f64::EPSILON, 1000 + 100 * rows).ok_or(Error::NonFiniteResult)?;
    let tol = RANK_TOL * svd.singular_values.max();
    let rank = svd.rank(tol);
    let mu = svd.solve(&rhs, tol).map_err(|_| Error::NonFiniteResult)?;
    finite(Solution {
        udot: minv_f + minv_ht * &mu,
        multipliers: mu,
        rank,
    })
}

fn finite(s: Solution) -> Result<Solution, Error> {
    if s.udot.iter().chain(s.multipliers.iter()).all(|x| x.is_finite()) {
        Ok(s)
    } else {
        Err(Error::NonFiniteResult)
    }
}
