//! Forward-mode differentiation of the graph: the Jacobian of some nodes
//! with respect to others, as new nodes. Tangents are sparse (a body's
//! velocity depends only on its ancestors' speeds) and made with the same
//! rules as everything else, so a map linear in the seeds — q̇ = W(q) U,
//! A_c(q) U, U̇(λ) — yields its matrix directly, free of the seeds.

use super::graph::{Bin, Field, Func, Graph, Id, LANES, Op, Pass, Un};
use super::mat::{Mat, sum_of_products};
use super::trace::with;
use std::collections::HashMap;

/// A node no tangent rule covers lies between the seeds and the outputs.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("node {0:?} ({1}) depends on a seed but has no derivative rule")]
pub struct NotDifferentiable(pub Id, pub String);

type Tangent = Vec<(u32, Id)>;

/// A seed direction of a lane sweep: Σ coefficient · ∂/∂node over its
/// (node, coefficient) pairs, the coefficients primal nodes (a unit
/// coordinate is `[(node, Id::ONE)]`).
pub type Seed = Vec<(Id, Id)>;

/// Per seed group c, the (coefficient, unit lane input) terms of a seed
/// node's starting lane value Σ coefficient · unit.
type LaneTerms = Vec<(u32, Vec<(Id, Id)>)>;

/// The tangent a seed node starts with: given, or its [`LaneTerms`]' lane
/// values, made where the sweep reaches the node.
enum Start {
    Given(Tangent),
    Lanes(LaneTerms),
}

/// ∂outputs/∂seeds: row i, column k is ∂outputs[i]/∂seeds[k]. The nodes it
/// makes belong to regions of `pass`, one per region of the nodes they
/// differentiate.
pub fn jacobian(outputs: &Mat, seeds: &Mat, pass: Pass) -> Result<Mat, NotDifferentiable> {
    let initial = seeds
        .ids()
        .iter()
        .enumerate()
        .map(|(k, &s)| (s, Start::Given(vec![(k as u32, Id::ONE)])))
        .collect();
    sweep(outputs, initial, seeds.ids(), pass)
}

/// ∂outputs along seed directions in groups, lane-wise: entry (i, g) is a
/// lane value whose lane k is the derivative of outputs[i] along
/// groups[g][k] (lane input g·LANES + k, [`Field::Lane`], is the unit
/// vector of lane k). The seeds of a group share their tangents' sparsity
/// (one body's block), so each node made serves all of them at once.
pub fn lanes(outputs: &Mat, groups: &[Vec<Seed>], pass: Pass) -> Result<Mat, NotDifferentiable> {
    // Units of their own for each group (lane input c·LANES + k), so that
    // no node serves two groups: each group's tangents stay in its regions.
    let mut starts: HashMap<Id, LaneTerms> = HashMap::new();
    with(|g| {
        for (c, group) in groups.iter().enumerate() {
            assert!(group.len() <= LANES, "a group of at most LANES seeds");
            for (k, seed) in group.iter().enumerate() {
                let unit = g.input(Field::Lane, c * LANES + k);
                for &(node, coefficient) in seed {
                    let terms = starts.entry(node).or_default();
                    match terms.last_mut() {
                        Some((last, t)) if *last == c as u32 => t.push((coefficient, unit)),
                        _ => terms.push((c as u32, vec![(coefficient, unit)])),
                    }
                }
            }
        }
    });
    let initial = starts
        .into_iter()
        .map(|(node, t)| (node, Start::Lanes(t)))
        .collect();
    let wrt: Vec<Id> = groups.iter().map(|group| group[0][0].0).collect();
    with(|g| g.split_by_seed(true));
    let j = sweep(outputs, initial, &wrt, pass);
    with(|g| g.split_by_seed(false));
    j
}

/// The derivative of `outputs` along `direction`, Σₖ ∂outputs/∂seeds[k] ·
/// direction[k], one column: a single tangent per node, so a few times the
/// nodes of the outputs where [`jacobian`] makes one per seed.
pub fn directional(
    outputs: &Mat,
    seeds: &Mat,
    direction: &Mat,
    pass: Pass,
) -> Result<Mat, NotDifferentiable> {
    assert_eq!(
        seeds.ids().len(),
        direction.ids().len(),
        "a direction entry per seed"
    );
    let initial = seeds
        .ids()
        .iter()
        .zip(direction.ids())
        .filter(|(_, d)| **d != Id::ZERO)
        .map(|(&s, &d)| (s, Start::Given(vec![(0, d)])))
        .collect();
    let along = direction.ids().first().map_or(Vec::new(), |&d| vec![d]);
    sweep(outputs, initial, &along, pass)
}

/// Forward mode from the seeds' tangents (`initial`); column k of the
/// result is tangent k, whose nodes are named derivatives with respect to
/// `wrt[k]`.
fn sweep(outputs: &Mat, initial: Vec<(Id, Start)>, wrt: &[Id], pass: Pass) -> Result<Mat, NotDifferentiable> {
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
        let mut seeded: Vec<Option<Start>> = (0..n).map(|_| None).collect();
        for (s, t) in initial {
            seeded[s.index()] = Some(t);
        }
        let mut tangents: Vec<Option<Tangent>> = vec![None; n];
        // Tangents of the outputs of calls, by call node.
        let mut call_outputs: HashMap<Id, Vec<Tangent>> = HashMap::new();
        // Tangents dropped from coefficients ([`super::redirect`]), by node.
        let mut redirected: HashMap<Id, Tangent> = HashMap::new();
        let mut region = usize::MAX;
        for i in 0..n {
            if !needed[i] {
                continue;
            }
            let id = Id::from_index(i);
            if let Some(start) = seeded[i].take() {
                tangents[i] = Some(match start {
                    Start::Given(t) => t,
                    Start::Lanes(groups) => {
                        enter_region(g, id, &mut region, pass);
                        groups
                            .into_iter()
                            .map(|(c, terms)| {
                                let g = in_seed(g, c);
                                let sum = terms.into_iter().fold(Id::ZERO, |sum, (coefficient, unit)| {
                                    let term = g.mul(coefficient, unit);
                                    g.add(sum, term)
                                });
                                (c, sum)
                            })
                            .filter(|(_, x)| *x != Id::ZERO)
                            .collect()
                    }
                });
                continue;
            }
            let op = g.ops()[i].clone();
            if let Op::Out([c], k) = op {
                if let Some(t) = call_outputs.get(&c) {
                    tangents[i] = Some(t[k as usize].clone()).filter(|t| !t.is_empty());
                }
                continue;
            }
            let gains: Vec<(Tangent, Id, bool)> = g
                .redirects
                .gains(id)
                .iter()
                .filter_map(|&(c, x, negated)| redirected.get(&c).map(|t| (t.clone(), x, negated)))
                .collect();
            if gains.is_empty() && op.operands().iter().all(|a| tangents[a.index()].is_none()) {
                continue;
            }
            enter_region(g, id, &mut region, pass);
            let t = |a: &Id| tangents[a.index()].clone().unwrap_or_default();
            g.leave_seed();
            let tangent = match &op {
                Op::Bin(Bin::Add, [a, b]) => merge(g, &t(a), &t(b), |g, x, y| g.add(x, y)),
                Op::Bin(Bin::Sub, [a, b]) => merge(g, &t(a), &t(b), |g, x, y| g.sub(x, y)),
                Op::Bin(Bin::Mul, [a, b]) => {
                    let ta = scale(g, &t(a), *b);
                    let tb = scale(g, &t(b), *a);
                    merge(g, &ta, &tb, |g, x, y| g.add(x, y))
                }
                Op::Bin(Bin::Div, [a, b]) => {
                    // d(a/b) = (da − (a/b) db) · (1/b): one primal division
                    // (the node itself where a = 1) for all seeds, whose
                    // tangents only multiply.
                    let one = g.number(1.0);
                    let inverse = g.div(one, *b);
                    let tb = scale(g, &t(b), id);
                    let num = merge(g, &t(a), &tb, |g, x, y| g.sub(x, y));
                    scale(g, &num, inverse)
                }
                Op::Un(Un::Neg, [a]) => t(a).into_iter().map(|(k, x)| (k, in_seed(g, k).neg(x))).collect(),
                Op::Un(Un::Hold, [a]) => t(a),
                Op::Un(Un::Sqrt, [a]) => {
                    // d√a = da · (0.5/√a).
                    let half = g.number(0.5);
                    let factor = g.div(half, id);
                    scale(g, &t(a), factor)
                }
                Op::Call(f, args) => {
                    let t = match f {
                        Func::SinCos | Func::Rodrigues | Func::Solve { .. } | Func::Inverse { .. } => {
                            smooth_call_tangents(g, id, *f, args, &tangents)
                        }
                        _ => call_tangents(g, *f, args, &tangents),
                    }
                    .ok_or_else(|| NotDifferentiable(id, format!("{f:?}")))?;
                    call_outputs.insert(id, t);
                    continue;
                }
                other => return Err(NotDifferentiable(id, format!("{other:?}"))),
            };
            // δr ± δC x for the coefficients redirected into this node.
            let tangent = gains.iter().fold(tangent, |sum, (dc, x, negated)| {
                let term = scale(g, dc, *x);
                if *negated {
                    merge(g, &sum, &term, |g, a, b| g.sub(a, b))
                } else {
                    merge(g, &sum, &term, |g, a, b| g.add(a, b))
                }
            });
            let tangent: Tangent = tangent.into_iter().filter(|(_, x)| *x != Id::ZERO).collect();
            for &(k, x) in &tangent {
                g.name_derivative(x, id, wrt[k as usize]);
            }
            if g.redirects.drops(id) {
                redirected.insert(id, tangent);
                continue;
            }
            tangents[i] = Some(tangent);
        }
        let cols = wrt.len();
        let mut e = vec![Id::ZERO; outputs.ids().len() * cols];
        for (r, o) in outputs.ids().iter().enumerate() {
            for (k, x) in tangents[o.index()].iter().flatten() {
                e[r * cols + *k as usize] = *x;
            }
        }
        Ok(Mat::from_ids(outputs.ids().len(), cols, e))
    })
}

/// New nodes in a tangent region of `pass` for the region of `id`, begun
/// when it is not the one `region` holds (the last begun).
fn enter_region(g: &mut Graph, id: Id, region: &mut usize, pass: Pass) {
    let r = g.region_of(id);
    if r != *region {
        *region = r;
        let primal = g.regions[r].clone();
        g.begin_region(pass, &primal.label, &primal.doc);
    }
}

/// The seeds any of `args` has a tangent in, ascending.
fn seeds_of(args: &[Id], tangents: &[Option<Tangent>]) -> Vec<u32> {
    let mut seeds: Vec<u32> = args
        .iter()
        .filter_map(|a| tangents[a.index()].as_ref())
        .flat_map(|t| t.iter().map(|(k, _)| *k))
        .collect();
    seeds.sort_unstable();
    seeds.dedup();
    seeds
}

/// The tangent of node `a` in seed `k` (zero where it has none).
fn component(tangents: &[Option<Tangent>], a: Id, k: u32) -> Id {
    tangents[a.index()]
        .as_ref()
        .and_then(|t| t.iter().find(|(s, _)| *s == k))
        .map_or(Id::ZERO, |(_, x)| *x)
}

/// The tangents of the outputs of a helper that is not linear in its
/// arguments, from the call's own outputs: d(sin, cos) = (cos, −sin) dx;
/// Rodrigues's coefficients by their s-derivatives ([`Func::RodriguesRates`]
/// for the second ones); dA⁻¹ = −A⁻¹ dA A⁻¹; and for x = A⁺B, one solve of
/// A dx = dB − dA x for every seed at once. The last is the derivative
/// wherever A has full rank; where the rank drops (redundant loop rows) it
/// is the minimum-norm solution's derivative only along directions that
/// keep the rank, which is all the loop solve promises.
fn smooth_call_tangents(
    g: &mut Graph,
    call: Id,
    f: Func,
    args: &[Id],
    tangents: &[Option<Tangent>],
) -> Option<Vec<Tangent>> {
    let out: Vec<Id> = (0..f.outputs())
        .map(|k| g.output_of(call, k).expect("a call's outputs are made with it"))
        .collect();
    let t = |a: Id| tangents[a.index()].clone().unwrap_or_default();
    let seeds = seeds_of(args, tangents);
    match f {
        Func::SinCos => {
            let dx = t(args[0]);
            let dsin = scale(g, &dx, out[1]);
            let dcos = dx
                .iter()
                .map(|&(k, x)| {
                    let p = in_seed(g, k).mul(x, out[0]);
                    (k, g.neg(p))
                })
                .collect();
            Some(vec![dsin, dcos])
        }
        Func::Rodrigues => {
            let ds = t(args[0]);
            let second = g.call(Func::RodriguesRates, args);
            let rates = [out[2], out[3], second[0], second[1], second[2]];
            Some(rates.iter().map(|&r| scale(g, &ds, r)).collect())
        }
        Func::Inverse { n } => {
            let n = n as usize;
            let mut result: Vec<Tangent> = vec![Vec::new(); n * n];
            for &k in &seeds {
                g.enter_seed(k);
                // −K dA K with K = A⁻¹ (row-major `out`).
                let da: Vec<Id> = args.iter().map(|&a| component(tangents, a, k)).collect();
                let mut kda = vec![Id::ZERO; n * n];
                for i in 0..n {
                    for j in 0..n {
                        kda[i * n + j] = sum_of_products(g, (0..n).map(|m| (out[i * n + m], da[m * n + j])));
                    }
                }
                for i in 0..n {
                    for j in 0..n {
                        let x = sum_of_products(g, (0..n).map(|m| (kda[i * n + m], out[m * n + j])));
                        if x != Id::ZERO {
                            result[i * n + j].push((k, g.neg(x)));
                        }
                    }
                }
            }
            Some(result)
        }
        Func::Solve { n, m } if g.splitting() => {
            // A solve per seed, in its seed's region (one wide solve would
            // join the groups' steps).
            let mut result: Vec<Tangent> = vec![Vec::new(); n as usize * m as usize + 1];
            for &k in &seeds {
                g.enter_seed(k);
                for (o, t) in solve_tangents(g, n as usize, m as usize, args, &out, tangents, &[k])
                    .into_iter()
                    .enumerate()
                {
                    result[o].extend(t);
                }
            }
            Some(result)
        }
        Func::Solve { n, m } => Some(solve_tangents(
            g, n as usize, m as usize, args, &out, tangents, &seeds,
        )),
        _ => None,
    }
}

/// The tangents of x = A⁺B (and of the rank, none) for `seeds`: one solve
/// of A dx = dB − dA x for all of them, their blocks side by side.
fn solve_tangents(
    g: &mut Graph,
    n: usize,
    m: usize,
    args: &[Id],
    out: &[Id],
    tangents: &[Option<Tangent>],
    seeds: &[u32],
) -> Vec<Tangent> {
    let s = seeds.len();
    let mut result: Vec<Tangent> = vec![Vec::new(); n * m + 1];
    if s == 0 {
        return result;
    }
    // Right-hand sides dB_k − dA_k x, seed blocks side by side.
    let (a, b) = args.split_at(n * n);
    let mut rhs = vec![Id::ZERO; n * m * s];
    for i in 0..n {
        for (c, &k) in seeds.iter().enumerate() {
            for j in 0..m {
                let dax = sum_of_products(
                    g,
                    (0..n).map(|p| (component(tangents, a[i * n + p], k), out[p * m + j])),
                );
                let db = component(tangents, b[i * m + j], k);
                rhs[i * m * s + c * m + j] = g.sub(db, dax);
            }
        }
    }
    let mut wide = a.to_vec();
    wide.extend(rhs);
    let dx = g.call(
        Func::Solve {
            n: n as u16,
            m: (m * s) as u16,
        },
        &wide,
    );
    for i in 0..n {
        for (c, &k) in seeds.iter().enumerate() {
            for j in 0..m {
                let x = dx[i * m * s + c * m + j];
                if x != Id::ZERO {
                    result[i * m + j].push((k, x));
                }
            }
        }
    }
    result
}

/// The tangents of a call's outputs, one new call per seed with the
/// arguments the outputs are linear in replaced by their tangents; `None`
/// when another argument has a tangent.
fn call_tangents(g: &mut Graph, f: Func, args: &[Id], tangents: &[Option<Tangent>]) -> Option<Vec<Tangent>> {
    let mut linear = vec![false; args.len()];
    let mut start = 0;
    for (b, (r, c)) in f.arguments().into_iter().enumerate() {
        linear[start..start + r * c].fill(f.linear_arguments().contains(&b));
        start += r * c;
    }
    if args
        .iter()
        .zip(&linear)
        .any(|(a, l)| !l && tangents[a.index()].is_some())
    {
        return None;
    }
    let seeds = seeds_of(args, tangents);
    if let Some(wide) = widened(f, seeds.len()) {
        return Some(batched(g, f, wide, args, &linear, tangents, &seeds));
    }
    let mut out: Vec<Tangent> = vec![Vec::new(); f.outputs()];
    for k in seeds {
        g.enter_seed(k);
        let varied: Vec<Id> = args
            .iter()
            .zip(&linear)
            .map(|(a, l)| {
                if !l {
                    return *a;
                }
                component(tangents, *a, k)
            })
            .collect();
        for (o, x) in g.call(f, &varied).into_iter().enumerate() {
            if x != Id::ZERO {
                out[o].push((k, x));
            }
        }
    }
    Some(out)
}

/// A dense kernel whose outputs are column-separable in its linear
/// arguments, with those `seeds` times as wide: all seeds in one call.
fn widened(f: Func, seeds: usize) -> Option<Func> {
    let s = seeds as u16;
    match f {
        Func::DenseSolveLower { n, m } => Some(Func::DenseSolveLower { n, m: m * s }),
        Func::DenseProduct { n, r, c } => Some(Func::DenseProduct { n, r, c: c * s }),
        Func::DenseBack { n, k, c } => Some(Func::DenseBack { n, k, c: c * s }),
        _ => None,
    }
}

/// The tangents of a column-separable kernel's outputs for every seed at
/// once: the linear argument blocks side by side, one block per seed.
fn batched(
    g: &mut Graph,
    f: Func,
    wide: Func,
    args: &[Id],
    linear: &[bool],
    tangents: &[Option<Tangent>],
    seeds: &[u32],
) -> Vec<Tangent> {
    let mut varied = Vec::new();
    let mut start = 0;
    for (r, c) in f.arguments() {
        let block = &args[start..start + r * c];
        if linear[start] {
            for i in 0..r {
                for &k in seeds {
                    varied.extend(
                        block[i * c..(i + 1) * c]
                            .iter()
                            .map(|&a| component(tangents, a, k)),
                    );
                }
            }
        } else {
            varied.extend_from_slice(block);
        }
        start += r * c;
    }
    let wide_out = g.call(wide, &varied);
    // Outputs are (rows × cols) per seed, side by side.
    let cols = f.outputs()
        / match f {
            Func::DenseProduct { r, .. } => r as usize,
            Func::DenseSolveLower { n, .. } | Func::DenseBack { n, .. } => n as usize,
            _ => unreachable!("column-separable kernels only"),
        };
    let mut out: Vec<Tangent> = vec![Vec::new(); f.outputs()];
    for (o, t) in out.iter_mut().enumerate() {
        let (i, j) = (o / cols, o % cols);
        for (s, &k) in seeds.iter().enumerate() {
            let x = wide_out[i * cols * seeds.len() + s * cols + j];
            if x != Id::ZERO {
                t.push((k, x));
            }
        }
    }
    out
}

fn scale(g: &mut Graph, t: &Tangent, by: Id) -> Tangent {
    t.iter().map(|&(k, x)| (k, in_seed(g, k).mul(x, by))).collect()
}

/// The graph, its new nodes in seed `k`'s region while a lane sweep
/// splits them ([`Graph::enter_seed`]).
fn in_seed(g: &mut Graph, k: u32) -> &mut Graph {
    g.enter_seed(k);
    g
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
        out.push((k, f(in_seed(g, k), x, y)));
    }
    out
}
