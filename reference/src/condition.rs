//! Skeel's condition numbers of the constrained system (Eq. 117) at its
//! solution: how far any componentwise backward-stable solver may land
//! from the exact U̇ and μ (Higham, Accuracy and Stability of Numerical
//! Algorithms, §7.2). Unlike κ(M) they do not grow with the badly scaled
//! but harmless parts of M (a thin link's spin inertia beside unit modal
//! masses) nor with A_c's scaling.

use nalgebra::{DMatrix, DVector};

/// Relative forward-error amplification of each block of the solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Condition {
    /// ‖(|K⁻¹|(|K||x| + |r|))_U̇‖∞ / ‖U̇‖∞.
    pub udot: f64,
    /// The same over the multipliers μ (0 without constraint rows).
    pub multipliers: f64,
}

/// The condition of K x = r, K = [[M, −Hᵀ], [G, 0]], x = (U̇, μ), r = (f,
/// b), at the solution `x`: c = |K⁻¹|(|K||x| + |r|), each block's largest
/// entry relative to its own. `None` when K is singular (redundant
/// constraint rows: μ is not unique) or not finite.
pub fn skeel(
    m: &DMatrix<f64>,
    f: &DVector<f64>,
    g: &DMatrix<f64>,
    h: &DMatrix<f64>,
    b: &DVector<f64>,
    udot: &DVector<f64>,
    mu: &DVector<f64>,
) -> Option<Condition> {
    let (n, r) = (m.nrows(), g.nrows());
    if n + r == 0 {
        return Some(Condition {
            udot: 0.0,
            multipliers: 0.0,
        });
    }
    let mut k = DMatrix::zeros(n + r, n + r);
    k.view_mut((0, 0), (n, n)).copy_from(m);
    k.view_mut((0, n), (n, r)).copy_from(&(-h.transpose()));
    k.view_mut((n, 0), (r, n)).copy_from(g);
    let x = DVector::from_iterator(n + r, udot.iter().chain(mu.iter()).copied());
    let rhs = DVector::from_iterator(n + r, f.iter().chain(b.iter()).copied());
    let inverse = k.clone().full_piv_lu().try_inverse()?;
    let c = inverse.abs() * (k.abs() * x.abs() + rhs.abs());
    let block = |at: usize, len: usize, v: &DVector<f64>| {
        let top = v.rows(at, len).amax();
        if len == 0 || top == 0.0 {
            0.0
        } else {
            c.rows(at, len).amax() / top
        }
    };
    let out = Condition {
        udot: block(0, n, &x),
        multipliers: block(n, r, &x),
    };
    (out.udot.is_finite() && out.multipliers.is_finite()).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_badly_scaled_diagonal_system_is_well_conditioned() {
        // M = diag(1e-6, 1, 1e6): κ(M) = 1e12, but each U̇_i = f_i/M_ii is
        // one division, exact to rounding: |M⁻¹|(|M||x| + |f|) = 2|x|.
        let m = DMatrix::from_diagonal(&DVector::from_vec(vec![1e-6, 1.0, 1e6]));
        let f = DVector::from_vec(vec![3.0, -2.0, 5.0]);
        let x = DVector::from_vec(vec![3e6, -2.0, 5e-6]);
        let none = DMatrix::zeros(0, 3);
        let c = skeel(&m, &f, &none, &none, &DVector::zeros(0), &x, &DVector::zeros(0)).unwrap();
        assert!((c.udot - 2.0).abs() < 1e-12, "{c:?}");
        assert_eq!(c.multipliers, 0.0);
    }

    #[test]
    fn a_constraint_makes_the_multiplier_block_and_redundancy_is_refused() {
        // M = I₂, one row u̇₁ − u̇₂ = 0, f = (1, −1): U̇ = 0, μ = −1 (M U̇ =
        // f + Hᵀμ). K = [[1, 0, −1], [0, 1, 1], [1, −1, 0]], K⁻¹ by hand:
        // [[½, ½, ½], [½, ½, −½], [−½, ½, ½]]; |K||x| = (1, 1, 0), |r| =
        // (1, 1, 0), so c = |K⁻¹|(2, 2, 0) = (2, 2, 2): cond(μ) = 2/1, and
        // U̇ = 0 has no relative condition (0 by convention).
        let m = DMatrix::identity(2, 2);
        let g = DMatrix::from_row_slice(1, 2, &[1.0, -1.0]);
        let f = DVector::from_vec(vec![1.0, -1.0]);
        let b = DVector::zeros(1);
        let (x, mu) = (DVector::zeros(2), DVector::from_vec(vec![-1.0]));
        let c = skeel(&m, &f, &g, &g, &b, &x, &mu).unwrap();
        assert_eq!(c.udot, 0.0);
        assert!((c.multipliers - 2.0).abs() < 1e-12, "{c:?}");
        // The same row twice: K is singular and μ not unique.
        let twice = DMatrix::from_row_slice(2, 2, &[1.0, -1.0, 1.0, -1.0]);
        let mu2 = DVector::from_vec(vec![-0.5, -0.5]);
        assert!(skeel(&m, &f, &twice, &twice, &DVector::zeros(2), &x, &mu2).is_none());
    }
}
