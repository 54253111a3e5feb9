//! The constrained system of Eq. 117: M U̇ = F + A_cᵀλ (+ loads of
//! prescribed dofs), A_c U̇ = −Ȧ_c U, solved densely.

use crate::error::Error;
use flexloop_runtime::linalg;
use nalgebra::{DMatrix, DVector};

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
/// solved by Gaussian elimination with complete pivoting, which reveals its
/// rank: redundant constraints leave pivots at round-off level, their rows
/// are dropped, μ is the minimum-norm solution of the rest, and U̇ is still
/// the unique solution.
/// (nalgebra's SVD was tried first and loses accuracy on some of these
/// well-conditioned matrices; see its issue #1172.)
pub fn solve(
    m: &DMatrix<f64>,
    f: &DVector<f64>,
    g: &DMatrix<f64>,
    h: &DMatrix<f64>,
    b: &DVector<f64>,
) -> Result<Solution, Error> {
    let chol = m.clone().cholesky().ok_or(Error::SingularMassMatrix)?;
    let minv_f = chol.solve(f);
    if g.nrows() == 0 {
        return finite(Solution {
            udot: minv_f,
            multipliers: DVector::zeros(0),
            rank: 0,
        });
    }
    let minv_ht = chol.solve(&h.transpose());
    let s = g * &minv_ht;
    let rhs = b - g * &minv_f;
    let (mu, rank) = minimum_norm(s, rhs).ok_or(Error::NonFiniteResult)?;
    finite(Solution {
        udot: minv_f + minv_ht * &mu,
        multipliers: mu,
        rank,
    })
}

/// The minimum-norm x of S x = r and S's rank, by the runtime's
/// rank-revealing elimination (complete pivoting, relative threshold
/// `flexloop_runtime::linalg::RANK_TOLERANCE`): the generated solvers solve
/// their loop system with the same routine, so redundant rows are dropped
/// and λ chosen alike. `None` when an entry is not finite.
fn minimum_norm(s: DMatrix<f64>, r: DVector<f64>) -> Option<(DVector<f64>, usize)> {
    let n = s.nrows();
    // Row-major for the slice routine.
    let mut a: Vec<f64> = s.transpose().as_slice().to_vec();
    let mut x: Vec<f64> = r.as_slice().to_vec();
    let rank = linalg::rank_revealing_solve_in_place(&mut a, n, &mut x, 1, &mut vec![0; n])?;
    Some((DVector::from_vec(x), rank))
}

fn finite(s: Solution) -> Result<Solution, Error> {
    if s.udot.iter().chain(s.multipliers.iter()).all(|x| x.is_finite()) {
        Ok(s)
    } else {
        Err(Error::NonFiniteResult)
    }
}
