//! Fixed-shape matrices of graph nodes, with the operators the algorithm is
//! written in (`m += gamma * p * gamma.t()`). Every entry is a node, so
//! structure is known per entry: products skip zero entries and ±1 factors,
//! and symmetric results ([`Mat::congruence`]) share one node per pair of
//! mirrored entries.

use super::graph::{Field, Graph, Id, Test, Value};
use super::trace::with;
use flexloop_runtime::SolverError;
use nalgebra::{Dim, Matrix, RawStorage};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A rows × cols matrix of nodes, row-major; 1×1 is a scalar.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Mat {
    rows: usize,
    cols: usize,
    e: Vec<Id>,
}

impl Mat {
    pub fn from_ids(rows: usize, cols: usize, e: Vec<Id>) -> Mat {
        assert_eq!(e.len(), rows * cols, "entries of a {rows}×{cols} matrix");
        Mat { rows, cols, e }
    }

    /// A matrix of nodes made by `f(graph, i, j)`.
    pub fn build(rows: usize, cols: usize, mut f: impl FnMut(&mut Graph, usize, usize) -> Id) -> Mat {
        with(|g| {
            let mut e = Vec::with_capacity(rows * cols);
            for i in 0..rows {
                for j in 0..cols {
                    e.push(f(g, i, j));
                }
            }
            Mat { rows, cols, e }
        })
    }

    /// Structural zeros (opaque in ablation builds).
    pub fn zeros(rows: usize, cols: usize) -> Mat {
        Mat::build(rows, cols, |g, _, _| g.konst(0.0))
    }

    pub fn identity(n: usize) -> Mat {
        Mat::build(n, n, |g, i, j| g.konst(if i == j { 1.0 } else { 0.0 }))
    }

    /// A model constant from any nalgebra matrix.
    pub fn konst<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> Mat {
        Mat::build(m.nrows(), m.ncols(), |g, i, j| g.konst(m[(i, j)]))
    }

    /// A 1×1 model constant.
    pub fn scalar(x: f64) -> Mat {
        Mat::build(1, 1, |g, _, _| g.konst(x))
    }

    /// A numeric factor of a formula (½, 2): foldable in every build.
    pub fn number(x: f64) -> Mat {
        Mat::build(1, 1, |g, _, _| g.number(x))
    }

    /// Entries `start..start + len` of an input vector, as a column.
    pub fn input(field: Field, start: usize, len: usize) -> Mat {
        Mat::build(len, 1, |g, i, _| g.input(field, start + i))
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    pub fn cols(&self) -> usize {
        self.cols
    }

    pub fn shape(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }

    pub fn id(&self, i: usize, j: usize) -> Id {
        assert!(
            i < self.rows && j < self.cols,
            "entry ({i}, {j}) of {}×{}",
            self.rows,
            self.cols
        );
        self.e[i * self.cols + j]
    }

    /// Entry i of a vector (row or column).
    pub fn at(&self, i: usize) -> Id {
        assert!(self.rows == 1 || self.cols == 1, "at() indexes vectors");
        self.e[i]
    }

    /// The node of a 1×1 matrix.
    pub fn s(&self) -> Id {
        assert_eq!((self.rows, self.cols), (1, 1), "a scalar");
        self.e[0]
    }

    pub fn ids(&self) -> &[Id] {
        &self.e
    }

    pub fn is_scalar(&self) -> bool {
        self.rows == 1 && self.cols == 1
    }

    /// Every entry is the structural zero.
    pub fn is_zero(&self) -> bool {
        self.e.iter().all(|&x| x == Id::ZERO)
    }

    pub fn is_empty(&self) -> bool {
        self.e.is_empty()
    }

    /// Entry (i, j) as a 1×1 matrix.
    pub fn entry(&self, i: usize, j: usize) -> Mat {
        Mat::from_ids(1, 1, vec![self.id(i, j)])
    }

    /// Entry i of a vector as a 1×1 matrix.
    pub fn el(&self, i: usize) -> Mat {
        Mat::from_ids(1, 1, vec![self.at(i)])
    }

    pub fn t(&self) -> Mat {
        let mut e = Vec::with_capacity(self.e.len());
        for j in 0..self.cols {
            for i in 0..self.rows {
                e.push(self.e[i * self.cols + j]);
            }
        }
        Mat::from_ids(self.cols, self.rows, e)
    }

    pub fn block(&self, r0: usize, c0: usize, rows: usize, cols: usize) -> Mat {
        assert!(
            r0 + rows <= self.rows && c0 + cols <= self.cols,
            "block out of range"
        );
        let mut e = Vec::with_capacity(rows * cols);
        for i in r0..r0 + rows {
            e.extend_from_slice(&self.e[i * self.cols + c0..i * self.cols + c0 + cols]);
        }
        Mat::from_ids(rows, cols, e)
    }

    /// Rows `r0..r0 + n`.
    pub fn rows_at(&self, r0: usize, n: usize) -> Mat {
        self.block(r0, 0, n, self.cols)
    }

    /// Columns `c0..c0 + n`.
    pub fn cols_at(&self, c0: usize, n: usize) -> Mat {
        self.block(0, c0, self.rows, n)
    }

    /// The given rows, in order.
    pub fn select_rows(&self, rows: &[usize]) -> Mat {
        let parts: Vec<Mat> = rows.iter().map(|&r| self.rows_at(r, 1)).collect();
        Mat::vstack(&parts.iter().collect::<Vec<_>>())
    }

    /// The given columns, in order.
    pub fn select_cols(&self, cols: &[usize]) -> Mat {
        self.t().select_rows(cols).t()
    }

    /// Replaces the block at (r0, c0) by `b`.
    pub fn set_block(&mut self, r0: usize, c0: usize, b: &Mat) {
        assert!(
            r0 + b.rows <= self.rows && c0 + b.cols <= self.cols,
            "block out of range"
        );
        for i in 0..b.rows {
            for j in 0..b.cols {
                self.e[(r0 + i) * self.cols + c0 + j] = b.e[i * b.cols + j];
            }
        }
    }

    /// Blocks side by side (equal heights).
    pub fn hstack(parts: &[&Mat]) -> Mat {
        Mat::grid(&[parts.to_vec()])
    }

    /// Blocks on top of each other (equal widths).
    pub fn vstack(parts: &[&Mat]) -> Mat {
        let rows: Vec<Vec<&Mat>> = parts.iter().map(|p| vec![*p]).collect();
        Mat::grid(&rows)
    }

    /// A matrix from a grid of blocks: rows of equal heights, columns of
    /// equal widths.
    pub fn grid(blocks: &[Vec<&Mat>]) -> Mat {
        let heights: Vec<usize> = blocks.iter().map(|r| r.first().map_or(0, |b| b.rows)).collect();
        let widths: Vec<usize> = blocks
            .first()
            .map_or(Vec::new(), |r| r.iter().map(|b| b.cols).collect());
        let (rows, cols) = (heights.iter().sum(), widths.iter().sum());
        let mut m = Mat::from_ids(rows, cols, vec![Id::ZERO; rows * cols]);
        let mut r0 = 0;
        for (row, h) in blocks.iter().zip(&heights) {
            let mut c0 = 0;
            for (b, w) in row.iter().zip(&widths) {
                assert_eq!((b.rows, b.cols), (*h, *w), "grid block shape");
                m.set_block(r0, c0, b);
                c0 += w;
            }
            r0 += h;
        }
        m
    }

    /// Applies `f` to every entry.
    pub fn map(&self, mut f: impl FnMut(&mut Graph, Id) -> Id) -> Mat {
        let e = with(|g| self.e.iter().map(|&x| f(g, x)).collect());
        Mat::from_ids(self.rows, self.cols, e)
    }

    /// Applies `f` to every pair of entries.
    pub fn zip(&self, other: &Mat, mut f: impl FnMut(&mut Graph, Id, Id) -> Id) -> Mat {
        assert_eq!(self.shape(), other.shape(), "shapes");
        let e = with(|g| self.e.iter().zip(&other.e).map(|(&a, &b)| f(g, a, b)).collect());
        Mat::from_ids(self.rows, self.cols, e)
    }

    /// The skew-symmetric matrix ṽ of a 3-vector: ṽ x = v × x.
    pub fn skew(&self) -> Mat {
        assert_eq!(self.e.len(), 3, "skew of a 3-vector");
        let v = &self.e;
        let n: Vec<Id> = with(|g| v.iter().map(|&x| g.neg(x)).collect());
        let z = Id::ZERO;
        Mat::from_ids(3, 3, vec![z, n[2], v[1], v[2], z, n[0], n[1], v[0], z])
    }

    /// self × b for 3-vectors (columns).
    pub fn cross(&self, b: &Mat) -> Mat {
        assert_eq!((self.shape(), b.shape()), ((3, 1), (3, 1)), "cross of columns");
        let (x, y) = (&self.e, &b.e);
        Mat::build(3, 1, |g, i, _| {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let p = g.mul(x[j], y[k]);
            let q = g.mul(x[k], y[j]);
            g.sub(p, q)
        })
    }

    /// selfᵀ b for vectors of equal length, a 1×1 matrix.
    pub fn dot(&self, b: &Mat) -> Mat {
        assert_eq!(self.e.len(), b.e.len(), "dot of equal lengths");
        Mat::from_ids(
            1,
            1,
            vec![with(|g| {
                sum_of_products(g, self.e.iter().copied().zip(b.e.iter().copied()))
            })],
        )
    }

    /// A P Aᵀ for symmetric P: the upper triangle computed, mirrored below,
    /// so that the result is symmetric node for node.
    pub fn congruence(&self, p: &Mat) -> Mat {
        assert_eq!(
            (p.rows, p.cols),
            (self.cols, self.cols),
            "congruence with a square matrix"
        );
        let ap = self * p;
        let n = self.rows;
        with(|g| {
            let mut e = vec![Id::ZERO; n * n];
            for i in 0..n {
                for j in i..n {
                    let pairs = (0..self.cols).map(|k| (ap.e[i * ap.cols + k], self.e[j * self.cols + k]));
                    let x = sum_of_products(g, pairs);
                    e[i * n + j] = x;
                    e[j * n + i] = x;
                }
            }
            Mat::from_ids(n, n, e)
        })
    }

    /// The upper triangle mirrored below: a square matrix that is
    /// symmetric in value made symmetric node for node.
    pub fn upper_mirrored(&self) -> Mat {
        assert_eq!(self.rows, self.cols, "a square matrix");
        let n = self.rows;
        Mat::from_ids(
            n,
            n,
            (0..n * n)
                .map(|x| self.id((x / n).min(x % n), (x / n).max(x % n)))
                .collect(),
        )
    }

    /// Whether entry (i, j) is the node of entry (j, i) for every pair.
    pub fn is_symmetric(&self) -> bool {
        self.rows == self.cols && (0..self.rows).all(|i| (0..i).all(|j| self.id(i, j) == self.id(j, i)))
    }

    /// Tests every entry at run time: the solver fails with `failure`
    /// unless it passes `test`.
    pub fn guarded(&self, test: Test, failure: SolverError) -> Mat {
        self.map(|g, x| g.guard(x, test, failure))
    }

    /// The entries as leaves no simplification rule looks through, so that
    /// other values can be differentiated with respect to them.
    pub fn held(&self) -> Mat {
        self.map(|g, x| g.hold(x))
    }

    pub fn sqrt(&self) -> Mat {
        self.map(|g, x| g.sqrt(x))
    }

    /// 1 / x entry-wise.
    pub fn recip(&self) -> Mat {
        self.map(|g, x| g.div(Id::ONE, x))
    }

    /// Names the entries `<owner>_<role>…` in generated code, with an
    /// equation reference for the comment; returns the matrix.
    pub fn name(self, owner: &str, role: &str, eq: &str) -> Mat {
        with(|g| {
            let v = g.add_value(Value {
                owner: owner.to_string(),
                role: role.to_string(),
                eq: eq.to_string(),
                rows: self.rows,
                cols: self.cols,
            });
            for i in 0..self.rows {
                for j in 0..self.cols {
                    g.set_name(self.e[i * self.cols + j], v, i, j);
                }
            }
        });
        self
    }
}

/// Σ aₖbₖ, skipping structural zeros, summed left to right.
pub fn sum_of_products(g: &mut Graph, pairs: impl Iterator<Item = (Id, Id)>) -> Id {
    let mut acc = Id::ZERO;
    for (a, b) in pairs {
        let p = g.mul(a, b);
        acc = g.add(acc, p);
    }
    acc
}

fn product(a: &Mat, b: &Mat) -> Mat {
    if a.is_scalar() != b.is_scalar() {
        let (s, m) = if a.is_scalar() { (a.e[0], b) } else { (b.e[0], a) };
        return m.map(|g, x| g.mul(s, x));
    }
    assert_eq!(
        a.cols, b.rows,
        "inner dimensions of a {}×{} by {}×{} product",
        a.rows, a.cols, b.rows, b.cols
    );
    let (r, c, k) = (a.rows, b.cols, a.cols);
    with(|g| {
        let mut e = Vec::with_capacity(r * c);
        for i in 0..r {
            for j in 0..c {
                let pairs = (0..k).map(|t| (a.e[i * k + t], b.e[t * c + j]));
                e.push(sum_of_products(g, pairs));
            }
        }
        Mat::from_ids(r, c, e)
    })
}

impl Mul<&Mat> for &Mat {
    type Output = Mat;
    fn mul(self, b: &Mat) -> Mat {
        product(self, b)
    }
}

impl Add<&Mat> for &Mat {
    type Output = Mat;
    fn add(self, b: &Mat) -> Mat {
        self.zip(b, |g, x, y| g.add(x, y))
    }
}

impl Sub<&Mat> for &Mat {
    type Output = Mat;
    fn sub(self, b: &Mat) -> Mat {
        self.zip(b, |g, x, y| g.sub(x, y))
    }
}

impl Neg for &Mat {
    type Output = Mat;
    fn neg(self) -> Mat {
        self.map(|g, x| g.neg(x))
    }
}

impl Neg for Mat {
    type Output = Mat;
    fn neg(self) -> Mat {
        -&self
    }
}

/// The owned and mixed forms of a binary operator, by reference.
macro_rules! owned_forms {
    ($($trait:ident $method:ident),*) => {$(
        impl $trait<Mat> for Mat {
            type Output = Mat;
            fn $method(self, b: Mat) -> Mat {
                (&self).$method(&b)
            }
        }
        impl $trait<&Mat> for Mat {
            type Output = Mat;
            fn $method(self, b: &Mat) -> Mat {
                (&self).$method(b)
            }
        }
        impl $trait<Mat> for &Mat {
            type Output = Mat;
            fn $method(self, b: Mat) -> Mat {
                self.$method(&b)
            }
        }
    )*};
}
owned_forms!(Mul mul, Add add, Sub sub);

impl AddAssign<&Mat> for Mat {
    fn add_assign(&mut self, b: &Mat) {
        *self = &*self + b;
    }
}

impl AddAssign<Mat> for Mat {
    fn add_assign(&mut self, b: Mat) {
        *self = &*self + &b;
    }
}

impl SubAssign<&Mat> for Mat {
    fn sub_assign(&mut self, b: &Mat) {
        *self = &*self - b;
    }
}

impl SubAssign<Mat> for Mat {
    fn sub_assign(&mut self, b: Mat) {
        *self = &*self - &b;
    }
}

/// A matrix times a numeric factor of a formula (½, 2, −1).
impl Mul<f64> for &Mat {
    type Output = Mat;
    fn mul(self, x: f64) -> Mat {
        self * &Mat::number(x)
    }
}

impl Mul<f64> for Mat {
    type Output = Mat;
    fn mul(self, x: f64) -> Mat {
        &self * &Mat::number(x)
    }
}
