//! Forward-mode differentiation of the graph: the Jacobian of some nodes
//! with respect to others, as new nodes. Tangents are sparse (a body's
//! velocity depends only on its ancestors' speeds) and made with the same
//! rules as everything else, so a map linear in the seeds — q̇ = W(q) U,
//! A_c(q) U, U̇(λ) — yields its matrix directly, free of the seeds.

use super::graph::{Bin, Graph, Id, Op, Pass, Un};
use super::mat::Mat;
use super::trace::with;

/// A node no tangent rule covers lies between the seeds and the outputs.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("node {0:?} ({1}) depends on a seed but has no derivative rule")]
pub struct NotDifferentiable(pub Id, pub String);

type Tangent = Vec<(u32, Id)>;

/// ∂outputs/∂seeds: row i, column k is ∂outputs[i]/∂seeds[k]. The nodes it
/// makes belong to regions of `pass`, one per region of the nodes they
/// differentiate.
pub fn jacobian(outputs: &Mat, seeds: &Mat, pass: Pass) -> Result<Mat, NotDifferentiable> {
    with(|g| {
        let n = g.len();
        let mut needed = vec![false; n];
        for &o in outputs.ids() {
            needed[o.index()] = true;
        }
        for i in (0..n).rev() {
            if needed[i] {
                for &a in g.ops()[i].operands() {
                    needed[a.index()] = true;
                }
            }
        }
        let mut seed_of = vec![None; n];
        for (k, s) in seeds.ids().iter().enumerate() {
            seed_of[s.index()] = Some(k as u32);
        }
        let mut tangents: Vec<Option<Tangent>> = vec![None; n];
        let mut region = usize::MAX;
        for i in 0..n {
            if !needed[i] {
                continue;
            }
            if let Some(k) = seed_of[i] {
                tangents[i] = Some(vec![(k, Id::ONE)]);
                continue;
            }
            let op = g.ops()[i].clone();
            if op.operands().iter().all(|a| tangents[a.index()].is_none()) {
                continue;
            }
            let id = Id::from_index(i);
            let r = g.region_of(id);
            if r != region {
                region = r;
                let primal = g.regions[r].clone();
                g.begin_region(pass, &primal.label, &primal.doc);
            }
            let t = |a: &Id| tangents[a.index()].clone().unwrap_or_default();
            let tangent = match &op {
                Op::Bin(Bin::Add, [a, b]) => merge(g, &t(a), &t(b), |g, x, y| g.add(x, y)),
                Op::Bin(Bin::Sub, [a, b]) => merge(g, &t(a), &t(b), |g, x, y| g.sub(x, y)),
                Op::Bin(Bin::Mul, [a, b]) => {
                    let ta = scale(g, &t(a), *b);
                    let tb = scale(g, &t(b), *a);
                    merge(g, &ta, &tb, |g, x, y| g.add(x, y))
                }
                Op::Bin(Bin::Div, [a, b]) => {
                    // d(a/b) = (da − (a/b) db) / b.
                    let tb = scale(g, &t(b), id);
                    let num = merge(g, &t(a), &tb, |g, x, y| g.sub(x, y));
                    num.into_iter().map(|(k, x)| (k, g.div(x, *b))).collect()
                }
                Op::Un(Un::Neg, [a]) => t(a).into_iter().map(|(k, x)| (k, g.neg(x))).collect(),
                Op::Un(Un::Hold, [a]) => t(a),
                Op::Un(Un::Sqrt, [a]) => {
                    // d√a = da / (2√a).
                    let two = g.number(2.0);
                    let den = g.mul(two, id);
                    t(a).into_iter().map(|(k, x)| (k, g.div(x, den))).collect()
                }
                other => return Err(NotDifferentiable(id, format!("{other:?}"))),
            };
            let tangent: Tangent = tangent.into_iter().filter(|(_, x)| *x != Id::ZERO).collect();
            for &(k, x) in &tangent {
                g.name_derivative(x, id, seeds.ids()[k as usize]);
            }
            tangents[i] = Some(tangent);
        }
        let cols = seeds.ids().len();
        let mut e = vec![Id::ZERO; outputs.ids().len() * cols];
        for (r, o) in outputs.ids().iter().enumerate() {
            for (k, x) in tangents[o.index()].iter().flatten() {
                e[r * cols + *k as usize] = *x;
            }
        }
        Ok(Mat::from_ids(outputs.ids().len(), cols, e))
    })
}

fn scale(g: &mut Graph, t: &Tangent, by: Id) -> Tangent {
    t.iter().map(|&(k, x)| (k, g.mul(x, by))).collect()
}

/// Entry-wise f(a, b) of two sparse tangents, zero where one is absent.
fn merge(g: &mut Graph, a: &Tangent, b: &Tangent, mut f: impl FnMut(&mut Graph, Id, Id) -> Id) -> Tangent {
    let (mut i, mut j) = (0, 0);
    let mut out = Vec::with_capacity(a.len().max(b.len()));
    while i < a.len() || j < b.len() {
        let ka = a.get(i).map_or(u32::MAX, |x| x.0);
        let kb = b.get(j).map_or(u32::MAX, |x| x.0);
        let (k, x, y) = if ka < kb {
            i += 1;
            (ka, a[i - 1].1, Id::ZERO)
        } else if kb < ka {
            j += 1;
            (kb, Id::ZERO, b[j - 1].1)
        } else {
            i += 1;
            j += 1;
            (ka, a[i - 1].1, b[j - 1].1)
        };
        out.push((k, f(g, x, y)));
    }
    out
}
