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
    let f = Semidefinite::factor(s, rel_tol);
    (f.solve(b), f.rank)
}

/// P S Pᵀ = L Lᵀ on the leading `rank` block: Cholesky with diagonal
/// pivoting (the largest remaining diagonal first), stopped at the first
/// pivot at or below `rel_tol` times the largest diagonal entry.
#[derive(Debug, Clone, Copy)]
pub struct Semidefinite<const N: usize> {
    /// L in the leading block (below the rank: the trailing Schur complement).
    l: SMatrix<f64, N, N>,
    perm: [usize; N],
    pub rank: usize,
}

impl<const N: usize> Semidefinite<N> {
    pub fn factor(s: &SMatrix<f64, N, N>, rel_tol: f64) -> Self {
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
        Semidefinite { l: a, perm, rank }
    }

    /// The k-th pivot (0-based), L_kk² — for S = A Aᵀ it follows the
    /// squared singular values of A in size, within modest factors — or 0
    /// past the rank.
    pub fn pivot(&self, k: usize) -> f64 {
        if k < self.rank {
            self.l[(k, k)] * self.l[(k, k)]
        } else {
            0.0
        }
    }

    /// x of S x = b on the factored rows (0 along the dropped directions).
    pub fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        let (a, perm, rank) = (&self.l, &self.perm, self.rank);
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
        x
    }
}

/// Gaussian elimination with partial pivoting of `a` (n×n, row-major) in
/// place, leaving U on and above the diagonal and applying each row
/// exchange and multiplier to `b` (n×m) as it goes. With `rows` (n
/// entries) it also records the exchanges and keeps the multipliers below
/// the diagonal, for [`Lu::solve`] to replay in the same order (so both
/// round alike). Rows are exchanged from the pivot column on: the entries
/// left of it hold multipliers. False at a pivot that is zero or not finite.
#[inline]
fn eliminate(a: &mut [f64], n: usize, b: &mut [f64], m: usize, rows: &mut [usize]) -> bool {
    let keep = rows.len() == n;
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
            for j in k..n {
                a.swap(p * n + j, k * n + j);
            }
            for j in 0..m {
                b.swap(p * m + j, k * m + j);
            }
        }
        if keep {
            rows[k] = p;
        }
        for i in k + 1..n {
            let f = a[i * n + k] / pivot;
            for j in k + 1..n {
                a[i * n + j] -= f * a[k * n + j];
            }
            for j in 0..m {
                b[i * m + j] -= f * b[k * m + j];
            }
            if keep {
                a[i * n + k] = f;
            }
        }
    }
    true
}

/// Solves A X = B in place by LU with partial pivoting: `a` is n×n and `b`
/// n×m, both row-major; on success `b` holds X. False (and the buffers
/// overwritten) when a pivot is zero or not finite, or the lengths do not
/// match. Generated solvers call it through [`inverse`]; the generator's
/// interpreter calls it directly, so both round alike.
#[inline]
pub fn lu_solve_in_place(a: &mut [f64], n: usize, b: &mut [f64], m: usize) -> bool {
    if a.len() != n * n || b.len() != n * m {
        return false;
    }
    let ok = eliminate(a, n, b, m, &mut []);
    if ok {
        upper_solve(a, n, n, b, m);
    }
    ok
}

/// A factored once and solved with many right-hand sides: LU with partial
/// pivoting at a compile-time size (the stage solves of
/// [`crate::rosenbrock`]), the same elimination as [`lu_solve_in_place`].
#[derive(Debug, Clone)]
pub struct Lu<const N: usize> {
    /// U on and above the diagonal, the multipliers below; row-major.
    a: [[f64; N]; N],
    /// The row exchanged with row k at step k.
    rows: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// `None` when A is singular (a zero or non-finite pivot).
    pub fn factor(m: &SMatrix<f64, N, N>) -> Option<Self> {
        let mut lu = Self::storage();
        lu.refactor(|i, j| m[(i, j)]).then_some(lu)
    }

    /// Room for [`Lu::refactor`], holding no factorization yet (solves with
    /// it divide by its zero pivots).
    pub fn storage() -> Self {
        Lu {
            a: [[0.0; N]; N],
            rows: [0; N],
        }
    }

    /// Factors in place the matrix whose entry (i, j) is `entry(i, j)`, with
    /// no N × N temporary (a large N's factors live where their owner keeps
    /// them, not on the stack); false when it is singular, and then this
    /// holds no factorization.
    pub fn refactor(&mut self, entry: impl Fn(usize, usize) -> f64) -> bool {
        for (i, row) in self.a.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = entry(i, j);
            }
        }
        eliminate(self.a.as_flattened_mut(), N, &mut [], 0, &mut self.rows)
    }

    /// A⁻¹ B.
    pub fn solve<const M: usize>(&self, b: &SMatrix<f64, N, M>) -> SMatrix<f64, N, M> {
        let mut x = [[0.0; M]; N];
        for (i, row) in x.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = b[(i, j)];
            }
        }
        let flat = x.as_flattened_mut();
        for k in 0..N {
            let p = self.rows[k];
            if p != k {
                for j in 0..M {
                    flat.swap(p * M + j, k * M + j);
                }
            }
            for i in k + 1..N {
                let f = self.a[i][k];
                for j in 0..M {
                    flat[i * M + j] -= f * flat[k * M + j];
                }
            }
        }
        upper_solve(self.a.as_flattened(), N, N, flat, M);
        SMatrix::from_fn(|i, j| x[i][j])
    }
}

/// B ← U⁻¹B for U the leading r×r upper triangle of `a` (n×n, row-major)
/// and B the first r rows of `b` (m columns), bottom row first.
#[inline]
fn upper_solve(a: &[f64], n: usize, r: usize, b: &mut [f64], m: usize) {
    for i in (0..r).rev() {
        let pivot = a[i * n + i];
        for c in 0..m {
            let mut v = b[i * m + c];
            for j in i + 1..r {
                v -= a[i * n + j] * b[j * m + c];
            }
            b[i * m + c] = v / pivot;
        }
    }
}

/// Relative pivot threshold of [`rank_revealing_solve_in_place`]: a pivot
/// at or below `RANK_TOLERANCE` times the first (the largest entry of A)
/// ends the elimination. The loop system 𝒜 = A_c M⁻¹ A_cᵀ is quadratic in
/// A_c, so this drops directions whose singular value in A_c falls below
/// ~1e-5 of the largest: far above the round-off of a redundant row
/// (~1e-16 relative), far below any row a mechanism needs.
pub const RANK_TOLERANCE: f64 = 1e-10;

/// Solves A X = B in place for the minimum-norm X, revealing A's rank:
/// Gaussian elimination with complete pivoting stops at the first pivot at
/// or below [`RANK_TOLERANCE`] times the first; the equations left over are
/// taken as implied by the others (redundant constraints) and dropped.
/// Of the solutions of the kept equations, U₁₁ y₁ + U₁₂ y₂ = c₁, the one of
/// least ‖y‖ has y₁ = d − T y₂ with T = U₁₁⁻¹U₁₂, d = U₁₁⁻¹c₁ and
/// (TᵀT + I) y₂ = Tᵀd (positive definite, pivots ≥ 1, so it cannot fail).
///
/// `a` is n×n and `b` n×m, both row-major, `swaps` has n entries (scratch:
/// the column exchanges). On success `b` holds X and the rank is returned.
/// `None` (buffers overwritten) when an entry is not finite or a length does
/// not match. Generated solvers call it through [`solve_rank_revealing`];
/// the generator's interpreter and the reference call it directly, so all
/// three round alike. O(n³) work, no allocation. Inlined, so that the
/// fixed-size wrapper's constant sizes reach the loops (same operations in
/// the same order, so the same rounding).
#[inline]
pub fn rank_revealing_solve_in_place(
    a: &mut [f64],
    n: usize,
    b: &mut [f64],
    m: usize,
    swaps: &mut [usize],
) -> Option<usize> {
    if a.len() != n * n || b.len() != n * m || swaps.len() != n {
        return None;
    }
    if !a.iter().chain(b.iter()).all(|x| x.is_finite()) {
        return None;
    }
    let first = a.iter().fold(0.0_f64, |s, x| s.max(x.abs()));
    let mut rank = 0;
    for (k, s) in swaps.iter_mut().enumerate() {
        *s = k;
    }
    for k in 0..n {
        let (mut pi, mut pj, mut best) = (k, k, 0.0);
        for i in k..n {
            for j in k..n {
                if a[i * n + j].abs() > best {
                    (pi, pj, best) = (i, j, a[i * n + j].abs());
                }
            }
        }
        if best <= RANK_TOLERANCE * first {
            break;
        }
        if pi != k {
            for j in 0..n {
                a.swap(pi * n + j, k * n + j);
            }
            for j in 0..m {
                b.swap(pi * m + j, k * m + j);
            }
        }
        if pj != k {
            for i in 0..n {
                a.swap(i * n + pj, i * n + k);
            }
        }
        swaps[k] = pj;
        let pivot = a[k * n + k];
        for i in k + 1..n {
            let f = a[i * n + k] / pivot;
            if f != 0.0 {
                for j in k + 1..n {
                    a[i * n + j] -= f * a[k * n + j];
                }
                for j in 0..m {
                    b[i * m + j] -= f * b[k * m + j];
                }
            }
        }
        rank = k + 1;
    }
    let r = rank;
    // d = U₁₁⁻¹c₁ (in b's first r rows) and T = U₁₁⁻¹U₁₂ (in a's upper
    // right block), bottom row first.
    upper_solve(a, n, r, b, m);
    for i in (0..r).rev() {
        let pivot = a[i * n + i];
        for c in r..n {
            let mut v = a[i * n + c];
            for j in i + 1..r {
                v -= a[i * n + j] * a[j * n + c];
            }
            a[i * n + c] = v / pivot;
        }
    }
    if r < n {
        // G = TᵀT + I in a's lower right block, z = Tᵀd in b's last rows.
        for p in r..n {
            for q in r..=p {
                let mut v = if p == q { 1.0 } else { 0.0 };
                for i in 0..r {
                    v += a[i * n + p] * a[i * n + q];
                }
                a[p * n + q] = v;
            }
            for c in 0..m {
                let mut v = 0.0;
                for i in 0..r {
                    v += a[i * n + p] * b[i * m + c];
                }
                b[p * m + c] = v;
            }
        }
        // G = L Lᵀ (lower triangle, in place), then y₂ = G⁻¹z.
        for j in r..n {
            let mut d = a[j * n + j];
            for k in r..j {
                d -= a[j * n + k] * a[j * n + k];
            }
            let d = libm::sqrt(d);
            a[j * n + j] = d;
            for i in j + 1..n {
                let mut v = a[i * n + j];
                for k in r..j {
                    v -= a[i * n + k] * a[j * n + k];
                }
                a[i * n + j] = v / d;
            }
        }
        for c in 0..m {
            for i in r..n {
                let mut v = b[i * m + c];
                for k in r..i {
                    v -= a[i * n + k] * b[k * m + c];
                }
                b[i * m + c] = v / a[i * n + i];
            }
            for i in (r..n).rev() {
                let mut v = b[i * m + c];
                for k in i + 1..n {
                    v -= a[k * n + i] * b[k * m + c];
                }
                b[i * m + c] = v / a[i * n + i];
            }
            // y₁ = d − T y₂.
            for i in 0..r {
                let mut v = b[i * m + c];
                for p in r..n {
                    v -= a[i * n + p] * b[p * m + c];
                }
                b[i * m + c] = v;
            }
        }
    }
    // X = Q Y: undo the column exchanges, last first.
    for k in (0..r).rev() {
        let p = swaps[k];
        if p != k {
            for c in 0..m {
                b.swap(k * m + c, p * m + c);
            }
        }
    }
    Some(rank)
}

/// The minimum-norm A⁻¹ B of the loop system (Eq. 115) for A N×N and B
/// N×M (rows) by [`rank_revealing_solve_in_place`], with the rank as an
/// f64 (an exact integer: the generated graph's one scalar type); `None`
/// when an entry is not finite.
pub fn solve_rank_revealing<const N: usize, const M: usize>(
    mut a: [[f64; N]; N],
    mut b: [[f64; M]; N],
) -> Option<([[f64; M]; N], f64)> {
    let mut swaps = [0usize; N];
    let rank = rank_revealing_solve_in_place(a.as_flattened_mut(), N, b.as_flattened_mut(), M, &mut swaps)?;
    Some((b, rank as f64))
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

/// The dense kernels of the generated solvers' modal eliminations: a
/// symmetric positive definite block A = L D Lᵀ of a flexible body's
/// articulated inertia, eliminated by Schur complement (`flexloop_codegen`'s
/// `Schur`). Slice cores, which the generator's interpreter calls, and
/// fixed-size wrappers, which generated code calls, so both round alike.
/// Matrices are row-major; L is n×n unit lower triangular: only its strict
/// lower part is read (the factorization keeps scratch above the diagonal).
/// No allocation, no panics on any input (mismatched lengths do nothing).
pub mod dense {
    /// A = L D Lᵀ from A's lower triangle: L's strict lower part and 1/D.
    /// False at a pivot that is not positive (or NaN).
    ///
    /// Right-looking: step j subtracts l_ij c_kj from every row i > j of
    /// the trailing block, with column j's c_kj first copied into row j
    /// above the diagonal, so the update is a contiguous axpy (which
    /// vectorizes) rather than a strided dot product. Each entry receives
    /// the same products in the same order as the left-looking sum
    /// a_ik − Σ_j l_ij c_kj, so the result is the same to the bit.
    pub fn ldl_factor(a: &[f64], n: usize, l: &mut [f64], d_inv: &mut [f64]) -> bool {
        if a.len() != n * n || l.len() != n * n || d_inv.len() != n {
            return false;
        }
        for i in 0..n {
            l[i * n..=i * n + i].copy_from_slice(&a[i * n..=i * n + i]);
        }
        for j in 0..n {
            let d = l[j * n + j];
            if d.is_nan() || d <= 0.0 {
                return false;
            }
            let di = 1.0 / d;
            d_inv[j] = di;
            for i in j + 1..n {
                l[j * n + i] = l[i * n + j];
            }
            for i in j + 1..n {
                let (head, tail) = l.split_at_mut(i * n);
                let c = &head[j * n + j + 1..=j * n + i];
                let m = head[j * n + i] * di;
                for (x, &ck) in tail[j + 1..=i].iter_mut().zip(c) {
                    *x -= m * ck;
                }
                tail[j] = m;
            }
        }
        true
    }

    /// B ← L⁻¹ B for B n×m.
    pub fn forward(l: &[f64], n: usize, b: &mut [f64], m: usize) {
        if l.len() != n * n || b.len() != n * m {
            return;
        }
        for i in 0..n {
            for k in 0..i {
                let lik = l[i * n + k];
                for c in 0..m {
                    b[i * m + c] -= lik * b[k * m + c];
                }
            }
        }
    }

    /// B ← L⁻ᵀ B for B n×m.
    pub fn backward(l: &[f64], n: usize, b: &mut [f64], m: usize) {
        if l.len() != n * n || b.len() != n * m {
            return;
        }
        for i in (0..n).rev() {
            for k in i + 1..n {
                let lki = l[k * n + i];
                for c in 0..m {
                    b[i * m + c] -= lki * b[k * m + c];
                }
            }
        }
    }

    /// R = Yᵀ D⁻¹ P for Y n×r, P n×c, R r×c: R_ij = Σ_k y_ki (d_k p_kj).
    pub fn scaled_t_product(
        y: &[f64],
        d_inv: &[f64],
        p: &[f64],
        (n, r, c): (usize, usize, usize),
        out: &mut [f64],
    ) {
        if y.len() != n * r || d_inv.len() != n || p.len() != n * c || out.len() != r * c {
            return;
        }
        for i in 0..r {
            for j in 0..c {
                let mut acc = 0.0;
                for k in 0..n {
                    acc += y[k * r + i] * (d_inv[k] * p[k * c + j]);
                }
                out[i * c + j] = acc;
            }
        }
    }

    /// X = L⁻ᵀ D⁻¹ (P − Y V) for P n×c, Y n×k, V k×c: the eliminated
    /// unknowns once the kept ones V are known; X overwrites P.
    pub fn back_substitute(
        l: &[f64],
        d_inv: &[f64],
        p: &mut [f64],
        y: &[f64],
        v: &[f64],
        (n, k, c): (usize, usize, usize),
    ) {
        if l.len() != n * n || d_inv.len() != n || p.len() != n * c || y.len() != n * k || v.len() != k * c {
            return;
        }
        for i in 0..n {
            for j in 0..c {
                let mut x = p[i * c + j];
                for t in 0..k {
                    x -= y[i * k + t] * v[t * c + j];
                }
                p[i * c + j] = d_inv[i] * x;
            }
        }
        backward(l, n, p, c);
    }

    /// [`ldl_factor`] of a fixed-size matrix: (L, 1/D), or `None`.
    pub fn factor<const N: usize>(mut a: [[f64; N]; N]) -> Option<([[f64; N]; N], [f64; N])> {
        let mut l = [[0.0; N]; N];
        let mut d = [0.0; N];
        ldl_factor(a.as_flattened_mut(), N, l.as_flattened_mut(), &mut d).then_some((l, d))
    }

    /// L⁻¹ B.
    pub fn solve_lower<const N: usize, const M: usize>(
        l: &[[f64; N]; N],
        mut b: [[f64; M]; N],
    ) -> [[f64; M]; N] {
        forward(l.as_flattened(), N, b.as_flattened_mut(), M);
        b
    }

    /// Yᵀ D⁻¹ P.
    pub fn product<const N: usize, const R: usize, const C: usize>(
        y: &[[f64; R]; N],
        d_inv: &[f64; N],
        p: &[[f64; C]; N],
    ) -> [[f64; C]; R] {
        let mut out = [[0.0; C]; R];
        scaled_t_product(
            y.as_flattened(),
            d_inv,
            p.as_flattened(),
            (N, R, C),
            out.as_flattened_mut(),
        );
        out
    }

    /// L⁻ᵀ D⁻¹ (P − Y V).
    pub fn back<const N: usize, const K: usize, const C: usize>(
        l: &[[f64; N]; N],
        d_inv: &[f64; N],
        mut p: [[f64; C]; N],
        y: &[[f64; K]; N],
        v: &[[f64; C]; K],
    ) -> [[f64; C]; N] {
        back_substitute(
            l.as_flattened(),
            d_inv,
            p.as_flattened_mut(),
            y.as_flattened(),
            v.as_flattened(),
            (N, K, C),
        );
        p
    }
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
    fn a_factored_lu_solves_like_the_one_shot_elimination() {
        // Rows ordered so that every step pivots (the largest entry of
        // each column sits below the diagonal).
        let a = nalgebra::SMatrix::<f64, 5, 5>::from_fn(|i, j| {
            1.0 / (1.0 + i as f64 + 2.0 * j as f64) + if (i + 2) % 5 == j { 3.0 } else { 0.0 }
        });
        let b = nalgebra::SMatrix::<f64, 5, 2>::from_fn(|i, j| (i as f64 - 2.0) * (j as f64 + 0.5));
        let x = Lu::factor(&a).expect("regular").solve(&b);
        assert!((a * x - b).amax() < 1e-14, "{}", (a * x - b).amax());
        // The same operations in the same order as lu_solve_in_place: the same bits.
        let mut rows = [[0.0; 5]; 5];
        let mut rhs = [[0.0; 2]; 5];
        for i in 0..5 {
            for j in 0..5 {
                rows[i][j] = a[(i, j)];
            }
            for j in 0..2 {
                rhs[i][j] = b[(i, j)];
            }
        }
        assert!(lu_solve_in_place(
            rows.as_flattened_mut(),
            5,
            rhs.as_flattened_mut(),
            2
        ));
        for i in 0..5 {
            for j in 0..2 {
                assert_eq!(x[(i, j)], rhs[i][j]);
            }
        }
        let singular = nalgebra::SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 4.0);
        assert!(Lu::factor(&singular).is_none());
        // Storage refactored in place (the Rosenbrock method's S), after a
        // singular matrix: the same bits as a fresh factorization.
        let mut lu = Lu::<5>::storage();
        assert!(!lu.refactor(|i, j| if j == 3 { 0.0 } else { a[(i, j)] }));
        assert!(lu.refactor(|i, j| a[(i, j)]));
        assert_eq!(lu.solve(&b), x);
    }

    /// x and rank of A x = b by the rank-revealing routine.
    fn rank_revealing<const N: usize>(
        a: &SMatrix<f64, N, N>,
        b: &SVector<f64, N>,
    ) -> (SVector<f64, N>, usize) {
        // Aᵀ column-major is A row-major.
        let (mut rows, mut x) = (a.transpose(), *b);
        let rank =
            rank_revealing_solve_in_place(rows.as_mut_slice(), N, x.as_mut_slice(), 1, &mut [0; N]).unwrap();
        (x, rank)
    }

    #[test]
    fn rank_revealing_solve_gives_the_minimum_norm_solution_and_the_rank() {
        // Full rank, unsymmetric: the exact solution.
        let a = SMatrix::<f64, 4, 4>::from_fn(|i, j| {
            1.0 / (1.0 + i as f64 + 2.0 * j as f64) + (i == j) as u8 as f64
        });
        let b = SVector::<f64, 4>::from([1.0, -2.0, 0.5, 3.0]);
        let (x, rank) = rank_revealing(&a, &b);
        assert_eq!(rank, 4);
        assert!((a * x - b).amax() < 1e-14, "{}", (a * x - b).amax());
        // Symmetric semidefinite of rank 4 (a loop system with two redundant
        // rows), consistent b: the pseudo-inverse's solution. The SVD of
        // this well-separated spectrum (nonzero singular values ≥ 0.3) is
        // accurate to ~1e-15, so 1e-12 relative is a tight bar.
        let j =
            SMatrix::<f64, 6, 4>::from_fn(|i, k| ((i * 7 + k * 3) % 5) as f64 - 2.0 + 0.1 * (i + k) as f64);
        let s = j * j.transpose();
        let b = s * SVector::<f64, 6>::from([1.0, -2.0, 0.5, 0.3, -0.7, 2.0]);
        let (x, rank) = rank_revealing(&s, &b);
        assert_eq!(rank, 4);
        let pinv = s.pseudo_inverse(1e-9).unwrap() * b;
        assert!((x - pinv).amax() < 1e-12 * pinv.amax(), "{}", (x - pinv).amax());
        // Unsymmetric of rank 3 (prescribed motion makes 𝒜 unsymmetric): x
        // solves the system and has no component in A's null space.
        let l = SMatrix::<f64, 5, 3>::from_fn(|i, k| (i as f64 + 1.0).powi(k as i32) / 3.0);
        let r = SMatrix::<f64, 3, 5>::from_fn(|i, k| ((i * 3 + k * k) % 5) as f64 - 1.5);
        let a = l * r;
        let b = a * SVector::<f64, 5>::from([0.3, -1.0, 2.0, 0.7, 0.1]);
        let (x, rank) = rank_revealing(&a, &b);
        assert_eq!(rank, 3);
        assert!((a * x - b).amax() < 1e-12 * b.amax());
        let null = a.svd(false, true).v_t.unwrap().rows(3, 2).into_owned();
        let along = null * x;
        assert!(along.amax() < 1e-12 * x.amax(), "{along}");
        // Zero: rank 0, x = 0. Not finite, or lengths that do not match: None.
        let (x, rank) = rank_revealing(&SMatrix::<f64, 3, 3>::zeros(), &SVector::from([1.0, 0.0, 0.0]));
        assert_eq!((rank, x.amax()), (0, 0.0));
        let mut nan = [1.0, f64::NAN, 0.0, 1.0];
        assert_eq!(
            rank_revealing_solve_in_place(&mut nan, 2, &mut [1.0, 1.0], 1, &mut [0; 2]),
            None
        );
        assert_eq!(
            rank_revealing_solve_in_place(&mut [1.0; 4], 2, &mut [1.0], 1, &mut [0; 2]),
            None
        );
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

    #[test]
    fn the_right_looking_factorization_is_the_left_looking_sum_to_the_bit() {
        // A = G Gᵀ + I, 12 × 12; the left-looking definition
        // c_ij = a_ij − Σ_k l_ik c_jk, l_ij = c_ij · (1 / c_jj), written out here.
        const N: usize = 12;
        let a: [[f64; N]; N] = core::array::from_fn(|i| {
            core::array::from_fn(|j| {
                let g = |r: usize, c: usize| (((r * 7 + c * 3) % 11) as f64 - 5.0) * 0.17;
                (0..N).map(|k| g(i, k) * g(j, k)).sum::<f64>() + if i == j { 1.0 } else { 0.0 }
            })
        });
        let (mut l, mut c) = ([[0.0; N]; N], [[0.0; N]; N]);
        for j in 0..N {
            for i in j..N {
                let mut x = a[i][j];
                for k in 0..j {
                    x -= l[i][k] * c[j][k];
                }
                c[i][j] = x;
                l[i][j] = x * (1.0 / c[j][j]);
            }
        }
        let (got, d_inv) = dense::factor(a).unwrap();
        for i in 0..N {
            assert_eq!(d_inv[i].to_bits(), (1.0 / c[i][i]).to_bits());
            for j in 0..i {
                assert_eq!(got[i][j].to_bits(), l[i][j].to_bits(), "({i}, {j})");
            }
        }
    }

    #[test]
    fn dense_kernels_factor_solve_and_back_substitute() {
        // A = G Gᵀ + I (SPD) against nalgebra.
        let g = nalgebra::SMatrix::<f64, 4, 3>::from_fn(|i, j| ((i * 5 + j * 3) % 7) as f64 * 0.3 - 0.8);
        let a = g * g.transpose() + nalgebra::Matrix4::identity();
        let rows = |m: &nalgebra::Matrix4<f64>| -> [[f64; 4]; 4] {
            core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
        };
        let (l, d) = dense::factor(rows(&a)).unwrap();
        let lm = nalgebra::Matrix4::from_fn(|i, j| {
            if i == j {
                1.0
            } else if i > j {
                l[i][j]
            } else {
                0.0
            }
        });
        let dm = nalgebra::Matrix4::from_diagonal(&nalgebra::Vector4::from_fn(|i, _| 1.0 / d[i]));
        assert!((lm * dm * lm.transpose() - a).amax() < 1e-14);
        // A⁻¹ b = L⁻ᵀ D⁻¹ L⁻¹ b, by the kernels.
        let b = [[1.0], [-2.0], [0.5], [3.0]];
        let y = dense::solve_lower(&l, b);
        let x = dense::back(&l, &d, y, &[[0.0]; 4], &[[0.0]]);
        let want = a
            .lu()
            .solve(&nalgebra::Vector4::new(1.0, -2.0, 0.5, 3.0))
            .unwrap();
        for i in 0..4 {
            assert!((x[i][0] - want[i]).abs() < 1e-14);
        }
        // bᵀ A⁻¹ b = yᵀ D⁻¹ y.
        let q = dense::product(&y, &d, &y);
        assert!((q[0][0] - want.dot(&nalgebra::Vector4::new(1.0, -2.0, 0.5, 3.0))).abs() < 1e-13);
        assert!(dense::factor([[1.0, 2.0], [2.0, 1.0]]).is_none());
    }
}
