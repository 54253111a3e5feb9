//! The generalized symmetric eigenproblem K x = λ M x of a clamped structure.

use nalgebra::{DMatrix, DVector, Dyn, SymmetricEigen};

/// Relative eigenvalue gap below which modes are treated as one degenerate cluster.
const CLUSTER_GAP: f64 = 1e-8;

/// Eigen-decomposition of a symmetric matrix, or `None` for non-finite
/// entries or (never seen in practice) no convergence within a bounded
/// number of QR sweeps: an unbounded solver could spin on NaN input.
pub fn symmetric_eigen(m: DMatrix<f64>) -> Option<SymmetricEigen<f64, Dyn>> {
    if m.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let max_sweeps = 1000 + 100 * m.nrows();
    SymmetricEigen::try_new(m, f64::EPSILON, max_sweeps)
}

/// The lowest `count` eigenpairs of K x = λ M x for symmetric positive
/// definite K and M: eigenvalues ascending, eigenvectors as M-normalized
/// columns (xᵀ M x = 1).
///
/// The problem is solved as the standard symmetric problem of
/// B = L⁻¹ M L⁻ᵀ with K = L Lᵀ, whose eigenvalues are 1/λ: the lowest
/// modes, which are the ones kept, then carry the largest eigenvalues and
/// are computed to full relative accuracy. Eigenvalues are refined by the
/// Rayleigh quotient. Results are made independent of the solver's
/// arbitrary choices: inside a degenerate cluster the basis is put in
/// reduced echelon form on its largest entries and M-orthonormalized, and
/// each vector's largest entry is made positive.
pub fn lowest_modes(k: &DMatrix<f64>, m: &DMatrix<f64>, count: usize) -> Option<(Vec<f64>, DMatrix<f64>)> {
    let l = k.clone().cholesky()?.l();
    let linv_m = l.solve_lower_triangular(m)?;
    let b = l.solve_lower_triangular(&linv_m.transpose())?;
    let eig = symmetric_eigen((&b + b.transpose()) * 0.5)?;
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
    let lt = l.transpose();
    let mut vectors = Vec::with_capacity(order.len());
    let mut values = Vec::with_capacity(order.len());
    for &i in &order {
        let x = lt.solve_upper_triangular(&eig.eigenvectors.column(i).into_owned())?;
        let x = m_normalize(m, x)?;
        values.push(x.dot(&(k * &x)));
        vectors.push(x);
    }
    canonicalize_clusters(m, &values, &mut vectors)?;
    for x in &mut vectors {
        let big = x.iamax();
        if x[big] < 0.0 {
            x.neg_mut();
        }
    }
    let count = count.min(vectors.len());
    Some((values[..count].to_vec(), columns(k.nrows(), &vectors[..count])))
}

/// The matrix of these columns of length `rows` (none: rows × 0).
pub fn columns(rows: usize, vectors: &[DVector<f64>]) -> DMatrix<f64> {
    if vectors.is_empty() {
        DMatrix::zeros(rows, 0)
    } else {
        DMatrix::from_columns(vectors)
    }
}

fn m_normalize(m: &DMatrix<f64>, x: DVector<f64>) -> Option<DVector<f64>> {
    let norm2 = x.dot(&(m * &x));
    (norm2 > 0.0 && norm2.is_finite()).then(|| x / norm2.sqrt())
}

/// Replaces the basis of every cluster of (numerically) equal eigenvalues
/// by a canonical one that does not depend on the input basis.
fn canonicalize_clusters(m: &DMatrix<f64>, values: &[f64], vectors: &mut [DVector<f64>]) -> Option<()> {
    let mut start = 0;
    while start < values.len() {
        let mut end = start + 1;
        while end < values.len() && (values[end] - values[end - 1]).abs() <= CLUSTER_GAP * values[end].abs() {
            end += 1;
        }
        if end - start > 1 {
            canonical_basis(m, &mut vectors[start..end])?;
        }
        start = end;
    }
    Some(())
}

/// Reduced echelon form with complete pivoting (pivot rows sorted, so the
/// result is unique for a given subspace), then M-Gram–Schmidt.
fn canonical_basis(m: &DMatrix<f64>, cluster: &mut [DVector<f64>]) -> Option<()> {
    let c = cluster.len();
    let mut pivots = Vec::with_capacity(c);
    for j in 0..c {
        let (col, row) = (j..c)
            .flat_map(|col| {
                cluster[col]
                    .iter()
                    .enumerate()
                    .map(move |(row, v)| (col, row, v.abs()))
            })
            .filter(|(_, row, _)| !pivots.contains(row))
            .max_by(|a, b| a.2.total_cmp(&b.2).then(b.1.cmp(&a.1)))
            .map(|(col, row, _)| (col, row))?;
        cluster.swap(j, col);
        let p = cluster[j][row];
        cluster[j] /= p;
        let pivot_vec = cluster[j].clone();
        for (other, x) in cluster.iter_mut().enumerate() {
            if other != j {
                let f = x[row];
                x.axpy(-f, &pivot_vec, 1.0);
            }
        }
        pivots.push(row);
    }
    let mut by_pivot: Vec<(usize, DVector<f64>)> = pivots.into_iter().zip(cluster.iter().cloned()).collect();
    by_pivot.sort_by_key(|(row, _)| *row);
    for (slot, (_, x)) in cluster.iter_mut().zip(by_pivot) {
        *slot = x;
    }
    for j in 0..c {
        for i in 0..j {
            let proj = cluster[i].dot(&(m * &cluster[j]));
            let prev = cluster[i].clone();
            cluster[j].axpy(-proj, &prev, 1.0);
        }
        cluster[j] = m_normalize(m, cluster[j].clone())?;
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_small_pencil_and_canonicalizes_a_degenerate_pair() {
        // K = diag(2, 2, 5), M = I rotated: eigenvalues 2, 2, 5 with a
        // degenerate pair whose basis the solver may mix arbitrarily.
        let q = nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 0.9).into_inner();
        let q = DMatrix::from_fn(3, 3, |i, j| q[(i, j)]);
        let k = &q * DMatrix::from_diagonal(&DVector::from_vec(vec![2.0, 2.0, 5.0])) * q.transpose();
        let m = DMatrix::identity(3, 3);
        let (values, x) = lowest_modes(&k, &m, 3).unwrap();
        for (v, expect) in values.iter().zip([2.0, 2.0, 5.0]) {
            assert!((v - expect).abs() < 1e-13, "{values:?}");
        }
        // M-orthonormal and satisfying K x = λ M x.
        assert!((x.transpose() * &m * &x - DMatrix::identity(3, 3)).norm() < 1e-13);
        for (j, v) in values.iter().enumerate() {
            assert!((&k * x.column(j) - x.column(j) * *v).norm() < 1e-12);
        }
        // Another basis of the degenerate subspace canonicalizes to the same vectors.
        let (c, s) = (0.6_f64, 0.8_f64);
        let mut mixed = [
            x.column(0) * c + x.column(1) * s,
            x.column(1) * c - x.column(0) * s,
        ];
        let mut plain = [x.column(0).into_owned(), x.column(1).into_owned()];
        canonical_basis(&m, &mut mixed).unwrap();
        canonical_basis(&m, &mut plain).unwrap();
        for (a, b) in mixed.iter().zip(&plain) {
            assert!((a - b).norm() < 1e-12, "{a} vs {b}");
        }
    }
}
