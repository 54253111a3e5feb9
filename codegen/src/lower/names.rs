//! Identifiers of nodes in generated code: inputs by their slot names
//! (`q_shoulder_angle`), named values by owner, role and index
//! (`link3_m_hat_01`), unique within the module.

use crate::ir::graph::{NameRef, Op};
use crate::ir::{Field, Graph, Id};
use flexloop_model::SlotNames;
use std::collections::HashSet;

/// Identifiers the generated functions use for themselves.
const RESERVED: &[&str] = &[
    "state", "inputs", "q", "u", "a", "d", "x", "w", "finite", "residual", "jacobian", "response", "energy",
    "lambda",
];

/// A snake_case identifier from any text.
pub fn sanitize(text: &str) -> String {
    let mut s: String = text
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    while s.contains("__") {
        s = s.replace("__", "_");
    }
    let s = s.trim_matches('_').to_string();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        format!("v_{s}")
    } else {
        s
    }
}

/// The names of every named node and input: unique in the module, and
/// without their owner (for functions shared by several bodies).
pub struct Names {
    names: Vec<Option<String>>,
    roles: Vec<Option<String>>,
    /// A named node each unnamed one is a term of (its last named user).
    term_of: Vec<Option<Id>>,
}

impl Names {
    pub fn new(g: &Graph, slots: &SlotNames) -> Names {
        let mut used: HashSet<String> = RESERVED.iter().map(|s| s.to_string()).collect();
        let mut unique = |base: String| -> String {
            let base = if flexloop_model::is_keyword(&base) {
                format!("{base}_v")
            } else {
                base
            };
            let mut name = base.clone();
            let mut k = 1;
            while !used.insert(name.clone()) {
                k += 1;
                name = format!("{base}_{k}");
            }
            name
        };
        let mut names = vec![None; g.len()];
        let mut roles = vec![None; g.len()];
        for id in g.ids() {
            let (base, role) = match g.op(id) {
                Op::Input(field, i) => {
                    let list = match field {
                        Field::Q => &slots.coordinates,
                        Field::U => &slots.speeds,
                        Field::Inputs => &slots.inputs,
                        Field::Prescribed => &slots.prescribed,
                        Field::Lambda => &slots.constraints,
                        Field::DirectionQ => &slots.coordinates,
                        Field::DirectionU => &slots.speeds,
                        Field::DirectionInputs => &slots.inputs,
                        Field::Lane => &Vec::new(),
                    };
                    let slot = list.get(*i as usize).map_or_else(|| i.to_string(), |s| s.clone());
                    let part = slot.split_once('.').map_or(slot.as_str(), |(_, p)| p);
                    (
                        Some(format!("{}_{}", field.name(), sanitize(&slot))),
                        Some(format!("{}_{}", field.name(), sanitize(part))),
                    )
                }
                _ => match g.name_of(id) {
                    Some(r) => {
                        let (full, role) = (value_name(g, r, true), value_name(g, r, false));
                        // A derivative: ∂x/∂(seed), the seed an input or a named value.
                        let wrt = r.wrt.and_then(|w| match g.op(w) {
                            // Along a direction: the tangent of x is `x_d_tan`.
                            Op::Input(Field::DirectionQ | Field::DirectionU | Field::DirectionInputs, _) => {
                                Some("tan".to_string())
                            }
                            Op::Input(f, i) => Some(format!("{}{i}", f.name())),
                            _ => g.name_of(w).map(|s| value_name(g, s, false)),
                        });
                        match wrt {
                            Some(w) => (Some(format!("{full}_d_{w}")), Some(format!("{role}_d_{w}"))),
                            None => (Some(full), Some(role)),
                        }
                    }
                    None => (None, None),
                },
            };
            names[id.index()] = base.map(&mut unique);
            roles[id.index()] = role;
        }
        // Users have larger ids: from the last node back, each unnamed
        // operand takes its (latest) user's name, or what that user took.
        let mut term_of: Vec<Option<Id>> = vec![None; g.len()];
        for id in g.ids().collect::<Vec<_>>().into_iter().rev() {
            let user = if names[id.index()].is_some() {
                Some(id)
            } else {
                term_of[id.index()]
            };
            for &x in g.op(id).operands() {
                if names[x.index()].is_none() && term_of[x.index()].is_none() {
                    term_of[x.index()] = user;
                }
            }
        }
        Names {
            names,
            roles,
            term_of,
        }
    }

    /// `<name>_term` of the named value an unnamed node is a term of.
    pub fn term(&self, id: Id) -> Option<String> {
        let user = self.term_of[id.index()]?;
        Some(format!("{}_term", self.get(user)?))
    }

    /// [`Self::term`] without the owner.
    pub fn role_term(&self, id: Id) -> Option<String> {
        let user = self.term_of[id.index()]?;
        Some(format!("{}_term", self.role(user)?))
    }

    /// The module-unique name of a node.
    pub fn get(&self, id: Id) -> Option<&str> {
        self.names[id.index()].as_deref()
    }

    /// The name of a node without its owner (`omega_0`, `q_qw`).
    pub fn role(&self, id: Id) -> Option<String> {
        self.roles[id.index()].clone()
    }
}

/// `<owner>_<role>` (or `<role>`) plus the entry's index: none for
/// scalars, `_i` for vectors, `_ij` (or `_i_j` beyond 10) for matrices.
fn value_name(g: &Graph, r: NameRef, owner: bool) -> String {
    let v = &g.values[r.value as usize];
    let base = if owner {
        sanitize(&format!("{}_{}", v.owner, v.role))
    } else {
        sanitize(&v.role)
    };
    let (i, j) = (r.row as usize, r.col as usize);
    let name = match (v.rows, v.cols) {
        (1, 1) => base,
        (_, 1) => format!("{base}_{i}"),
        (1, _) => format!("{base}_{j}"),
        (rows, cols) if rows <= 10 && cols <= 10 => format!("{base}_{i}{j}"),
        _ => format!("{base}_{i}_{j}"),
    };
    if r.negated { format!("{name}_neg") } else { name }
}
