//! Unrolled factorizations of small matrices of nodes: LDLᵀ for the
//! symmetric positive definite ones (articulated inertias ν, modal blocks
//! 𝕄₂₂), so that inverses are never formed and B ↦ Bᵀ A⁻¹ B stays
//! symmetric; runtime LU calls for the unsymmetric ones.

use super::graph::{Func, Id, Test};
use super::mat::Mat;
use super::trace::with;
use flexloop_runtime::SolverError;

/// A = L D Lᵀ with L unit lower triangular and D > 0 (each pivot tested at
/// run time).
#[derive(Clone, Debug)]
pub struct Ldl {
    /// Strictly lower part of L (the unit diagonal is implicit).
    pub l: Mat,
    /// 1 / D.
    pub d_inv: Mat,
}

impl Ldl {
    /// Factors symmetric `a` (only its lower triangle is read); the solver
    /// fails with `failure` at a pivot that is not positive.
    pub fn new(a: &Mat, failure: SolverError) -> Ldl {
        let n = a.rows();
        assert_eq!(n, a.cols(), "LDLᵀ of a square matrix");
        with(|g| {
            let mut l = vec![Id::ZERO; n * n];
            // e[i][k] = l_ik d_k, kept for the updates.
            let mut e = vec![Id::ZERO; n * n];
            let mut d_inv = vec![Id::ZERO; n];
            for j in 0..n {
                let mut c = vec![Id::ZERO; n];
                for (i, ci) in c.iter_mut().enumerate().skip(j) {
                    let mut x = a.id(i, j);
                    for k in 0..j {
                        let p = g.mul(l[i * n + k], e[j * n + k]);
                        x = g.sub(x, p);
                    }
                    *ci = x;
                }
                let d = g.guard(c[j], Test::Above(0.0), failure);
                let di = g.div(Id::ONE, d);
                d_inv[j] = di;
                for i in j + 1..n {
                    e[i * n + j] = c[i];
                    l[i * n + j] = g.mul(c[i], di);
                }
            }
            Ldl {
                l: Mat::from_ids(n, n, l),
                d_inv: Mat::from_ids(n, 1, d_inv),
            }
        })
    }

    pub fn n(&self) -> usize {
        self.d_inv.rows()
    }

    /// L⁻¹ B (forward substitution).
    pub fn forward(&self, b: &Mat) -> Mat {
        let n = self.n();
        assert_eq!(b.rows(), n, "rows of the right-hand side");
        let mut x = b.clone();
        with(|g| {
            let mut e: Vec<Id> = x.ids().to_vec();
            let m = b.cols();
            for i in 0..n {
                for k in 0..i {
                    for c in 0..m {
                        let p = g.mul(self.l.id(i, k), e[k * m + c]);
                        e[i * m + c] = g.sub(e[i * m + c], p);
                    }
                }
            }
            x = Mat::from_ids(n, m, e);
        });
        x
    }

    /// L⁻ᵀ B (back substitution).
    pub fn backward(&self, b: &Mat) -> Mat {
        let n = self.n();
        assert_eq!(b.rows(), n, "rows of the right-hand side");
        let m = b.cols();
        let e = with(|g| {
            let mut e: Vec<Id> = b.ids().to_vec();
            for i in (0..n).rev() {
                for k in i + 1..n {
                    for c in 0..m {
                        let p = g.mul(self.l.id(k, i), e[k * m + c]);
                        e[i * m + c] = g.sub(e[i * m + c], p);
                    }
                }
            }
            e
        });
        Mat::from_ids(n, m, e)
    }

    /// D⁻¹ B.
    pub fn scale(&self, b: &Mat) -> Mat {
        let m = b.cols();
        Mat::build(b.rows(), m, |g, i, j| g.mul(self.d_inv.at(i), b.id(i, j)))
    }

    /// A⁻¹ B = L⁻ᵀ D⁻¹ L⁻¹ B.
    pub fn solve(&self, b: &Mat) -> Mat {
        self.backward(&self.scale(&self.forward(b)))
    }

    /// Yᵀ D⁻¹ Y for Y = L⁻¹ B, which is Bᵀ A⁻¹ B: symmetric node for node.
    pub fn inverse_congruence(&self, y: &Mat) -> Mat {
        let n = self.n();
        let d = Mat::build(n, n, |_, i, j| if i == j { self.d_inv.at(i) } else { Id::ZERO });
        y.t().congruence(&d)
    }
}

/// A⁻¹ of a general square matrix: 1 / a (the solver fails with `failure`
/// unless a > 0, a pivot of a positive inertia) or a runtime LU call.
pub fn inverse(a: &Mat, failure: SolverError) -> Mat {
    let n = a.rows();
    if n == 1 {
        return a.guarded(Test::Above(0.0), failure).recip();
    }
    let out = with(|g| g.call(Func::Inverse { n: n as u16 }, a.ids()));
    Mat::from_ids(n, n, out)
}

/// The minimum-norm A⁻¹ B of a square A that may be rank deficient, and
/// A's numerical rank (1×1): a runtime call of
/// `linalg::solve_rank_revealing` (complete pivoting, relative threshold
/// `linalg::RANK_TOLERANCE`). It fails only on entries that are not finite.
pub fn solve_rank_revealing(a: &Mat, b: &Mat) -> (Mat, Mat) {
    let (n, m) = (a.rows(), b.cols());
    let mut args = a.ids().to_vec();
    args.extend_from_slice(b.ids());
    let out = with(|g| {
        g.call(
            Func::Solve {
                n: n as u16,
                m: m as u16,
            },
            &args,
        )
    });
    (
        Mat::from_ids(n, m, out[..n * m].to_vec()),
        Mat::from_ids(1, 1, vec![out[n * m]]),
    )
}

/// The modal eliminations' dense kernels (runtime `linalg::dense`) as
/// calls of the graph: for a large block whose entries are all computed,
/// one loop-based helper per operation compiles to far less code than its
/// unrolled scalar form and runs as fast. A = L D Lᵀ.
#[derive(Clone, Debug)]
pub struct DenseLdl {
    /// L's strict lower part (zeros elsewhere: the helpers do not read them).
    pub l: Mat,
    /// 1/D (n×1).
    pub d_inv: Mat,
}

fn call(f: Func, blocks: &[&Mat], rows: usize, cols: usize) -> Mat {
    let args: Vec<Id> = blocks.iter().flat_map(|b| b.ids().iter().copied()).collect();
    Mat::from_ids(rows, cols, with(|g| g.call(f, &args)))
}

impl DenseLdl {
    /// Factors symmetric positive definite `a` (its lower triangle); the
    /// solver fails with `SingularMassMatrix` at a pivot that is not positive.
    pub fn new(a: &Mat) -> DenseLdl {
        let n = a.rows();
        let out = call(Func::DenseFactor { n: n as u16 }, &[a], n * n + n, 1);
        let l = Mat::build(n, n, |_, i, j| if i > j { out.at(i * n + j) } else { Id::ZERO });
        DenseLdl {
            l,
            d_inv: out.rows_at(n * n, n),
        }
    }

    fn n(&self) -> usize {
        self.d_inv.rows()
    }

    /// L⁻¹ B.
    pub fn forward(&self, b: &Mat) -> Mat {
        let (n, m) = (self.n(), b.cols());
        call(
            Func::DenseSolveLower {
                n: n as u16,
                m: m as u16,
            },
            &[&self.l, b],
            n,
            m,
        )
    }

    /// Yᵀ D⁻¹ P.
    pub fn product(&self, y: &Mat, p: &Mat) -> Mat {
        let (n, r, c) = (self.n(), y.cols(), p.cols());
        let f = Func::DenseProduct {
            n: n as u16,
            r: r as u16,
            c: c as u16,
        };
        call(f, &[y, &self.d_inv, p], r, c)
    }

    /// Yᵀ D⁻¹ Y, its upper triangle mirrored (symmetric node for node).
    pub fn inverse_congruence(&self, y: &Mat) -> Mat {
        let full = self.product(y, y);
        Mat::build(full.rows(), full.cols(), |_, i, j| full.id(i.min(j), i.max(j)))
    }

    /// L⁻ᵀ D⁻¹ (P − Y V).
    pub fn back(&self, p: &Mat, y: &Mat, v: &Mat) -> Mat {
        let (n, k, c) = (self.n(), y.cols(), p.cols());
        let f = Func::DenseBack {
            n: n as u16,
            k: k as u16,
            c: c as u16,
        };
        call(f, &[&self.l, &self.d_inv, p, y, v], n, c)
    }
}
