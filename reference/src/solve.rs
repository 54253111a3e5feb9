//! The constrained system of Eq. 117: M U̇ = F + A_cᵀλ (+ loads of
//! prescribed dofs), A_c U̇ = −Ȧ_c U, solved densely.

use crate::error::Error;
use nalgebra::{DMatrix, DVector};

/// Relative pivot threshold below which a constraint direction is taken as
/// dependent on the others.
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
/// solved by Gaussian elimination with complete pivoting, which reveals its
/// rank: redundant constraints leave pivots at round-off level, their
/// multipliers are set to zero, and U̇ is still the unique solution.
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
    if s.iter().chain(rhs.iter()).any(|x| !x.is_finite()) {
        return Err(Error::NonFiniteResult);
    }
    let (mu, rank) = complete_pivoting(s, rhs);
    finite(Solution {
        udot: minv_f + minv_ht * &mu,
        multipliers: mu,
        rank,
    })
}

/// x with S x = r by Gaussian elimination with complete pivoting; pivots
/// below RANK_TOL times the first end the elimination (the remaining
/// unknowns are zero). Returns x and the rank.
fn complete_pivoting(mut s: DMatrix<f64>, mut r: DVector<f64>) -> (DVector<f64>, usize) {
    let n = s.nrows();
    let mut cols: Vec<usize> = (0..n).collect();
    let mut rank = 0;
    let mut first = 0.0;
    for k in 0..n {
        let (mut pi, mut pj, mut best) = (k, k, 0.0);
        for i in k..n {
            for j in k..n {
                if s[(i, j)].abs() > best {
                    (pi, pj, best) = (i, j, s[(i, j)].abs());
                }
            }
        }
        if k == 0 {
            first = best;
        }
        if best <= RANK_TOL * first || best == 0.0 {
            break;
        }
        s.swap_rows(k, pi);
        r.swap_rows(k, pi);
        s.swap_columns(k, pj);
        cols.swap(k, pj);
        for i in k + 1..n {
            let f = s[(i, k)] / s[(k, k)];
            if f != 0.0 {
                for j in k..n {
                    s[(i, j)] -= f * s[(k, j)];
                }
                r[i] -= f * r[k];
            }
        }
        rank = k + 1;
    }
    let mut y = DVector::zeros(n);
    for i in (0..rank).rev() {
        let mut v = r[i];
        for j in i + 1..rank {
            v -= s[(i, j)] * y[j];
        }
        y[i] = v / s[(i, i)];
    }
    let mut x = DVector::zeros(n);
    for (k, &c) in cols.iter().enumerate() {
        x[c] = y[k];
    }
    (x, rank)
}

fn finite(s: Solution) -> Result<Solution, Error> {
    if s.udot.iter().chain(s.multipliers.iter()).all(|x| x.is_finite()) {
        Ok(s)
    } else {
        Err(Error::NonFiniteResult)
    }
}
