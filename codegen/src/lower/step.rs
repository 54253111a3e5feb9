//! A method's live nodes cut into steps: one per region (one body of one
//! pass), each a function of the values it reads from earlier steps and
//! the state. Steps with the same canonical form — the same operations on
//! the same constants, up to which values they read (the links of a
//! uniform chain) — share one function.

use crate::analyse::Analysis;
use crate::ir::graph::Op;
use crate::ir::{Graph, Id, Pass};
use std::collections::HashMap;
use std::fmt::Write;

/// One region's part of one method.
#[derive(Debug, Clone)]
pub struct Step {
    pub region: usize,
    /// Its live nodes (not constants or inputs), in graph order.
    pub nodes: Vec<Id>,
    /// The values it reads from outside: earlier steps' outputs and state
    /// entries, in order of first use.
    pub params: Vec<Id>,
    /// Its nodes read by later steps or returned by the method, in graph order.
    pub outputs: Vec<Id>,
}

fn external(g: &Graph, id: Id) -> bool {
    matches!(g.op(id), Op::Input(..))
}

/// The region each live node is computed in by a method running `passes`:
/// its own, or, when another pass made it, its earliest user's.
fn homes(g: &Graph, a: &Analysis, passes: &[Pass]) -> Vec<usize> {
    let mut home: Vec<usize> = (0..g.len()).map(|i| g.region_of(Id::from_index(i))).collect();
    let mut first_user = vec![usize::MAX; g.len()];
    for i in (0..g.len()).rev() {
        if !a.live[i] {
            continue;
        }
        let id = Id::from_index(i);
        if !passes.contains(&g.regions[home[i]].pass) && first_user[i] != usize::MAX {
            home[i] = first_user[i];
        }
        for &x in g.op(id).operands() {
            first_user[x.index()] = first_user[x.index()].min(home[i]);
        }
    }
    // A call's outputs are read where the call is made (its earliest).
    for i in 0..g.len() {
        if let Op::Out([c], _) = g.op(Id::from_index(i)) {
            home[i] = home[c.index()];
        }
    }
    home
}

/// The steps of a method, in order of their regions.
pub fn steps(g: &Graph, a: &Analysis, roots: &[Id], passes: &[Pass]) -> Vec<Step> {
    let home = homes(g, a, passes);
    let mut by_region: HashMap<usize, usize> = HashMap::new();
    let mut steps: Vec<Step> = Vec::new();
    let mut is_output = vec![false; g.len()];
    for &r in roots {
        is_output[r.index()] = true;
    }
    for id in g.ids().filter(|i| a.live[i.index()]) {
        let op = g.op(id);
        if op.is_constant() || external(g, id) {
            continue;
        }
        let region = home[id.index()];
        let s = *by_region.entry(region).or_insert_with(|| {
            steps.push(Step {
                region,
                nodes: Vec::new(),
                params: Vec::new(),
                outputs: Vec::new(),
            });
            steps.len() - 1
        });
        steps[s].nodes.push(id);
        for &x in op.operands() {
            let xop = g.op(x);
            if xop.is_constant() {
                continue;
            }
            if external(g, x) || home[x.index()] != region {
                if !external(g, x) {
                    is_output[x.index()] = true;
                }
                if !steps[s].params.contains(&x) {
                    steps[s].params.push(x);
                }
            }
        }
    }
    for s in &mut steps {
        s.outputs = s.nodes.iter().copied().filter(|n| is_output[n.index()]).collect();
    }
    steps.sort_by_key(|s| s.region);
    steps
}

impl Step {
    /// The canonical form: every node's operation with operands as local
    /// positions, parameter positions or constant bits, guards, and the
    /// outputs' positions, which parameters are lane values. Equal forms
    /// compute the same function.
    pub fn key(&self, g: &Graph, lane: &[bool]) -> String {
        let local: HashMap<Id, usize> = self.nodes.iter().enumerate().map(|(k, n)| (*n, k)).collect();
        let param: HashMap<Id, usize> = self.params.iter().enumerate().map(|(k, n)| (*n, k)).collect();
        let mut key = String::new();
        let operand = |key: &mut String, x: Id| {
            let _ = match (local.get(&x), param.get(&x)) {
                (Some(k), _) => write!(key, "l{k},"),
                (_, Some(k)) => write!(key, "p{k},"),
                _ => write!(key, "c{:x},", g.any_constant(x).map_or(0, f64::to_bits)),
            };
        };
        for &n in &self.nodes {
            let op = g.op(n);
            let _ = match op {
                Op::Bin(b, _) => write!(key, "{b:?}("),
                Op::Un(u, _) => write!(key, "{u:?}("),
                Op::Call(f, _) => write!(key, "{f:?}("),
                Op::Out(_, k) => write!(key, "Out{k}("),
                other => write!(key, "{other:?}("),
            };
            for &x in op.operands() {
                operand(&mut key, x);
            }
            if let Some(gd) = g.guards.get(&n) {
                let _ = write!(key, "guard{gd:?}");
            }
            key.push(')');
        }
        key.push('|');
        for o in &self.outputs {
            let _ = write!(key, "{},", local[o]);
        }
        let _ = write!(key, "|{}|", self.params.len());
        for p in &self.params {
            key.push(if lane[p.index()] { 'l' } else { 's' });
        }
        key
    }
}
