//! Tangents moved from a linear system's coefficients to its right-hand
//! side. Where every output depends on a coefficient matrix C only through
//! the solution x of a system A x + b = r that is linear in C and b
//! together (C a term of A), δA x + A δx + δb = δr shows that C's tangent
//! may be dropped if δC x is added to δb, x taken at its primal value.
//! The algorithm uses this for a child's inertia in its parent's equations
//! ([`crate::algorithm::articulated`]); sweeps ([`super::diff`]) apply it.

use super::graph::Id;
use rustc_hash::{FxHashMap, FxHashSet};

/// The coefficients whose tangents sweeps drop and the right-hand sides
/// that take them instead.
#[derive(Debug, Default)]
pub struct Redirects {
    dropped: FxHashSet<Id>,
    /// Right-hand-side entry → (dropped coefficient, primal unknown,
    /// negated) terms whose products' tangents it gains.
    gains: FxHashMap<Id, Vec<(Id, Id, bool)>>,
}

impl Redirects {
    /// Redirects the tangent of `coefficients` (rows × unknowns, row-major,
    /// each a node used nowhere else and whether the entry is its negation)
    /// into `rhs` (likewise, one per row): entry i of `rhs` gains
    /// Σⱼ δcoefficients[i, j] · unknowns[j].
    pub fn add(&mut self, coefficients: &[(Id, bool)], rhs: &[(Id, bool)], unknowns: &[Id]) {
        let cols = unknowns.len();
        assert_eq!(
            coefficients.len(),
            rhs.len() * cols,
            "a coefficient per row and unknown"
        );
        for (i, &(target, flip)) in rhs.iter().enumerate() {
            for (&(c, negated), &x) in coefficients[i * cols..(i + 1) * cols].iter().zip(unknowns) {
                self.dropped.insert(c);
                if x != Id::ZERO {
                    self.gains
                        .entry(target)
                        .or_default()
                        .push((c, x, negated != flip));
                }
            }
        }
    }

    /// Whether sweeps drop the tangent of `id`.
    pub fn drops(&self, id: Id) -> bool {
        self.dropped.contains(&id)
    }

    /// The (dropped coefficient, unknown, negated) terms whose tangents
    /// `id` gains.
    pub fn gains(&self, id: Id) -> &[(Id, Id, bool)] {
        self.gains.get(&id).map_or(&[], Vec::as_slice)
    }
}
