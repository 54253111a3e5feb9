//! Small dense linear algebra that needs no allocation.

use nalgebra::{SMatrix, SVector};

/// Solves S x = b for symmetric positive semidefinite S by Cholesky with
/// diagonal pivoting, stopping at pivots below `rel_tol` times the largest
/// diagonal entry: the rank-deficient directions (redundant constraints)
/// get x = 0. Returns x and the rank. For b in the range of S this is an
/// exact solution.
pub fn solve_semidefinite<const N: usize>(
    s: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    rel_tol: f64,
) -> (SVector<f64, N>, usize) {
    let mut a = *s;
    let mut perm = [0usize; N];
    for (i, p) in perm.iter_mut().enumerate() {
        *p = i;
    }
    let scale = (0..N).map(|i| a[(i, i)]).fold(0.0_f64, f64::max);
    let mut rank = 0;
    for k in 0..N {
        let p = (k..N)
            .max_by(|&i, &j| a[(i, i)].total_cmp(&a[(j, j)]))
            .unwrap_or(k);
        // (NaN pivots stop the factorization too.)
        if a[(p, p)].partial_cmp(&(rel_tol * scale)) != Some(core::cmp::Ordering::Greater) {
            break;
        }
        a.swap_rows(k, p);
        a.swap_columns(k, p);
        perm.swap(k, p);
        let d = libm::sqrt(a[(k, k)]);
        a[(k, k)] = d;
        for i in k + 1..N {
            a[(i, k)] /= d;
        }
        // Update the whole trailing block, both triangles, so that it stays
        // symmetric and later pivot swaps move only valid entries.
        for j in k + 1..N {
            for i in k + 1..N {
                a[(i, j)] -= a[(i, k)] * a[(j, k)];
            }
        }
        rank = k + 1;
    }
    // L Lᵀ y = P b on the leading `rank` block.
    let mut y = SVector::<f64, N>::zeros();
    for i in 0..rank {
        let mut v = b[perm[i]];
        for k in 0..i {
            v -= a[(i, k)] * y[k];
        }
        y[i] = v / a[(i, i)];
    }
    for i in (0..rank).rev() {
        let mut v = y[i];
        for k in i + 1..rank {
            v -= a[(k, i)] * y[k];
        }
        y[i] = v / a[(i, i)];
    }
    let mut x = SVector::<f64, N>::zeros();
    for i in 0..rank {
        x[perm[i]] = y[i];
    }
    (x, rank)
}

/// Solves A X = B in place by LU with partial pivoting: `a` is n×n and `b`
/// n×m, both row-major; on success `b` holds X. False (and the buffers
/// overwritten) when a pivot is zero or not finite, or the lengths do not
/// match. Generated solvers call it through [`solve`] and [`inverse`];
/// the generator's interpreter calls it directly, so both round alike.
pub fn lu_solve_in_place(a: &mut [f64], n: usize, b: &mut [f64], m: usize) -> bool {
    if a.len() != n * n || b.len() != n * m {
        return false;
    }
    for k in 0..n {
        let mut p = k;
        for i in k + 1..n {
            if a[i * n + k].abs() > a[p * n + k].abs() {
                p = i;
            }
        }
        let pivot = a[p * n + k];
        if pivot == 0.0 || !pivot.is_finite() {
            return false;
        }
        if p != k {
            for j in 0..n {
                a.swap(p * n + j, k * n + j);
            }
            for j in 0..m {
                b.swap(p * m + j, k * m + j);
            }
        }
        for i in k + 1..n {
            let f = a[i * n + k] / pivot;
            for j in k + 1..n {
                a[i * n + j] -= f * a[k * n + j];
            }
            for j in 0..m {
                b[i * m + j] -= f * b[k * m + j];
            }
        }
    }
    for k in (0..n).rev() {
        let pivot = a[k * n + k];
        for j in 0..m {
            let mut v = b[k * m + j];
            for i in k + 1..n {
                v -= a[k * n + i] * b[i * m + j];
            }
            b[k * m + j] = v / pivot;
        }
    }
    true
}

/// A⁻¹ B for A N×N and B N×M (rows), or `None` when A is singular.
pub fn solve<const N: usize, const M: usize>(
    mut a: [[f64; N]; N],
    mut b: [[f64; M]; N],
) -> Option<[[f64; M]; N]> {
    lu_solve_in_place(a.as_flattened_mut(), N, b.as_flattened_mut(), M).then_some(b)
}

/// A⁻¹ for A N×N (rows), or `None` when A is singular.
pub fn inverse<const N: usize>(a: [[f64; N]; N]) -> Option<[[f64; N]; N]> {
    let mut identity = [[0.0; N]; N];
    for (i, row) in identity.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    solve(a, identity)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn solves_definite_and_consistent_semidefinite_systems() {
        let a = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
        let b = Vector3::new(1.0, -2.0, 0.5);
        let (x, rank) = solve_semidefinite(&a, &b, 1e-12);
        assert_eq!(rank, 3);
        assert!((a * x - b).amax() < 1e-14);
        // Rank 2: rows 1 and 3 equal; b in the range.
        let j = nalgebra::Matrix3x2::new(1.0, 0.0, 0.3, 2.0, 1.0, 0.0);
        let s = j * j.transpose();
        let b = s * Vector3::new(0.2, -0.7, 1.1);
        let (x, rank) = solve_semidefinite(&s, &b, 1e-12);
        assert_eq!(rank, 2);
        assert!((s * x - b).amax() < 1e-13);
        // A 6×6 whose pivots come in a scrambled order.
        let g = nalgebra::SMatrix::<f64, 6, 4>::from_fn(|i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 2.0 + 0.1 * (i + j) as f64
        });
        let s = g * g.transpose()
            + nalgebra::SMatrix::<f64, 6, 6>::from_diagonal(&nalgebra::SVector::from([
                0.0, 3.0, 0.0, 9.0, 0.0, 1.0,
            ]));
        let b = s * nalgebra::SVector::<f64, 6>::from([1.0, -2.0, 0.5, 0.3, -0.7, 2.0]);
        let (x, _) = solve_semidefinite(&s, &b, 1e-12);
        assert!((s * x - b).amax() < 1e-12 * b.amax(), "{}", (s * x - b).amax());
    }

    #[test]
    fn lu_solves_and_inverts_and_refuses_singular_matrices() {
        // Needs a row swap: a zero leading entry.
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.5, 4.0]];
        let m = nalgebra::Matrix3::from_fn(|i, j| a[i][j]);
        let x = solve(a, [[1.0], [2.0], [3.0]]).unwrap();
        let r = m * Vector3::new(x[0][0], x[1][0], x[2][0]) - Vector3::new(1.0, 2.0, 3.0);
        assert!(r.amax() < 1e-15, "{r}");
        let inv = inverse(a).unwrap();
        let p = m * nalgebra::Matrix3::from_fn(|i, j| inv[i][j]);
        assert!((p - nalgebra::Matrix3::identity()).amax() < 1e-15);
        assert!(inverse([[1.0, 2.0], [2.0, 4.0]]).is_none());
        assert!(solve([[f64::NAN]], [[1.0]]).is_none());
    }
}
