//! Block matrices of emitter values: the rotation / translation / modal
//! partitions of a body's speeds. Products skip zero blocks (the emitter
//! skips zero and identity factors), which is where the structure of
//! spherical, Hooke and slider joints pays off.

use crate::emit::{Emitter, Val};

#[derive(Clone, Debug)]
pub struct BMat {
    pub rows: Vec<usize>,
    pub cols: Vec<usize>,
    /// `b[i][j]` is `rows[i] × cols[j]`.
    pub b: Vec<Vec<Val>>,
}

impl BMat {
    pub fn new(b: Vec<Vec<Val>>) -> Self {
        let rows = b.iter().map(|r| r[0].rows).collect();
        let cols = b[0].iter().map(|v| v.cols).collect();
        BMat { rows, cols, b }
    }

    pub fn zeros(em: &mut Emitter, rows: &[usize], cols: &[usize]) -> Self {
        let b = rows
            .iter()
            .map(|r| cols.iter().map(|c| em.zero(*r, *c)).collect())
            .collect();
        BMat {
            rows: rows.to_vec(),
            cols: cols.to_vec(),
            b,
        }
    }

    /// A block column vector.
    pub fn column(parts: Vec<Val>) -> Self {
        BMat::new(parts.into_iter().map(|p| vec![p]).collect())
    }

    pub fn get(&self, i: usize, j: usize) -> &Val {
        &self.b[i][j]
    }

    pub fn mul(em: &mut Emitter, a: &BMat, b: &BMat) -> BMat {
        assert_eq!(a.cols, b.rows, "block partitions");
        let mut out = Vec::with_capacity(a.rows.len());
        for i in 0..a.rows.len() {
            let mut row = Vec::with_capacity(b.cols.len());
            for j in 0..b.cols.len() {
                let mut acc = em.zero(a.rows[i], b.cols[j]);
                for k in 0..a.cols.len() {
                    let p = em.mul(&a.b[i][k], &b.b[k][j]);
                    acc = em.add(&acc, &p);
                }
                row.push(acc);
            }
            out.push(row);
        }
        BMat {
            rows: a.rows.clone(),
            cols: b.cols.clone(),
            b: out,
        }
    }

    fn zip(em: &mut Emitter, a: &BMat, b: &BMat, sub: bool) -> BMat {
        assert_eq!((&a.rows, &a.cols), (&b.rows, &b.cols), "block partitions");
        let b =
            a.b.iter()
                .zip(&b.b)
                .map(|(ra, rb)| {
                    ra.iter()
                        .zip(rb)
                        .map(|(x, y)| if sub { em.sub(x, y) } else { em.add(x, y) })
                        .collect()
                })
                .collect();
        BMat {
            rows: a.rows.clone(),
            cols: a.cols.clone(),
            b,
        }
    }

    pub fn add(em: &mut Emitter, a: &BMat, b: &BMat) -> BMat {
        BMat::zip(em, a, b, false)
    }

    pub fn sub(em: &mut Emitter, a: &BMat, b: &BMat) -> BMat {
        BMat::zip(em, a, b, true)
    }

    pub fn transpose(em: &mut Emitter, a: &BMat) -> BMat {
        let b = (0..a.cols.len())
            .map(|j| (0..a.rows.len()).map(|i| em.transpose(&a.b[i][j])).collect())
            .collect();
        BMat {
            rows: a.cols.clone(),
            cols: a.rows.clone(),
            b,
        }
    }

    /// Rows `from..to` of the block rows.
    pub fn row_blocks(&self, from: usize, to: usize) -> BMat {
        BMat {
            rows: self.rows[from..to].to_vec(),
            cols: self.cols.clone(),
            b: self.b[from..to].to_vec(),
        }
    }

    /// Columns `from..to` of the block columns.
    pub fn col_blocks(&self, from: usize, to: usize) -> BMat {
        BMat {
            rows: self.rows.clone(),
            cols: self.cols[from..to].to_vec(),
            b: self.b.iter().map(|r| r[from..to].to_vec()).collect(),
        }
    }

    /// One value holding the whole matrix.
    pub fn flatten(&self, em: &mut Emitter, hint: &str) -> Val {
        em.grid(hint, &self.b)
    }

    /// Splits a value into blocks of the given partitions.
    pub fn split(em: &mut Emitter, v: &Val, rows: &[usize], cols: &[usize]) -> BMat {
        let mut b = Vec::new();
        let mut r0 = 0;
        for r in rows {
            let mut row = Vec::new();
            let mut c0 = 0;
            for c in cols {
                row.push(em.block(v, r0, c0, *r, *c));
                c0 += c;
            }
            b.push(row);
            r0 += r;
        }
        BMat {
            rows: rows.to_vec(),
            cols: cols.to_vec(),
            b,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.rows.iter().sum::<usize>() == 0 || self.cols.iter().sum::<usize>() == 0
    }
}
