//! Which loop constraint rows are implied by the others at a configuration,
//! for `flexloop check`: the rank of A_c(q) and, per loop, the rows a pass in
//! row order finds dependent on the rows before them, with the independent
//! `components` cut that remains.

use flexloop_model::{LoopKind, Model, Plan, SlotNames};
use flexloop_runtime::linalg::RANK_TOLERANCE;
use nalgebra::{DMatrix, DVector, Vector3};
use std::fmt::Write;

/// A row is implied when its part orthogonal to the rows kept before it is
/// at most this share of the largest row: the solvers drop a direction of
/// 𝒜 = A_c M⁻¹ A_cᵀ at RANK_TOLERANCE of the largest pivot, which is its
/// square root on A_c's rows.
fn threshold() -> f64 {
    RANK_TOLERANCE.sqrt()
}

/// The order rows are taken in: loop by loop, each loop's rotation rows
/// before its translation rows, so that a loop keeps its rotations when it
/// can (a `components` cut needs zero, two or three of them, never one).
fn order(model: &Model, plan: &Plan) -> Vec<usize> {
    let mut rows = Vec::new();
    for (lp, range) in model.loops.iter().zip(&plan.layout.constraints) {
        let t = lp.kind.translation_directions().len();
        rows.extend(range.start + t..range.end);
        rows.extend(range.start..range.start + t);
    }
    rows
}

/// The rank of `a` and its implied rows (indices), taken in `order`:
/// Gram–Schmidt, orthogonalized twice against the rows kept.
fn implied(a: &DMatrix<f64>, order: &[usize]) -> (usize, Vec<usize>) {
    let largest = (0..a.nrows()).map(|i| a.row(i).norm()).fold(0.0, f64::max);
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut dropped = Vec::new();
    for &i in order {
        let mut v = a.row(i).transpose();
        for _ in 0..2 {
            for b in &basis {
                v -= b * b.dot(&v);
            }
        }
        let norm = v.norm();
        if norm > threshold() * largest {
            basis.push(v / norm);
        } else {
            dropped.push(i);
        }
    }
    (basis.len(), dropped)
}

fn vectors(v: &[Vector3<f64>]) -> String {
    let each: Vec<String> = v.iter().map(|d| format!("[{}, {}, {}]", d.x, d.y, d.z)).collect();
    format!("[{}]", each.join(", "))
}

/// The report of A_c(q) at `where_` ("the initial state"), with p(q) in
/// `residual`: the rank, how far the loops are from closed, and for each
/// loop with implied rows their names and the components cut of its
/// independent rows. Empty without loops.
pub fn report(model: &Model, plan: &Plan, a: &DMatrix<f64>, residual: &DVector<f64>, where_: &str) -> String {
    let mut out = String::new();
    if model.loops.is_empty() {
        return out;
    }
    let rows = plan.layout.constraint_rows;
    let (rank, dropped) = implied(a, &order(model, plan));
    let _ = writeln!(
        out,
        "{:<13}{rank} of {rows} constraint rows at {where_}: mobility {} ({} speeds − rank); loops \
         closed to {:.1e}{}",
        "rank",
        plan.layout.speeds - rank,
        plan.layout.speeds,
        residual.amax(),
        if residual.amax() > 1e-6 {
            " (simulate assembles them first)"
        } else {
            ""
        }
    );
    if rank >= plan.layout.speeds && residual.amax() <= 1e-6 {
        let _ = writeln!(
            out,
            "warning: the loops leave no motion at {where_} (rank {rank} = {} speeds): the linkage is locked \
             there; check the joint axes and the loop geometry",
            plan.layout.speeds
        );
    }
    let names = SlotNames::new(model, plan).constraints;
    for (lp, range) in model.loops.iter().zip(&plan.layout.constraints) {
        let mine: Vec<usize> = dropped.iter().copied().filter(|i| range.contains(i)).collect();
        if mine.is_empty() {
            continue;
        }
        let listed: Vec<&str> = mine.iter().map(|&i| names[i].as_str()).collect();
        let _ = writeln!(
            out,
            "note: loop `{}`: row{} {} {} implied by the others at {where_}; the solvers drop implied \
             rows (their λ is the minimum-norm one)",
            lp.name,
            if mine.len() == 1 { "" } else { "s" },
            listed.join(", "),
            if mine.len() == 1 { "is" } else { "are" },
        );
        let t = lp.kind.translation_directions();
        let kept = |dirs: Vec<Vector3<f64>>, first: usize| -> Vec<Vector3<f64>> {
            (dirs.into_iter().enumerate())
                .filter(|(k, _)| !mine.contains(&(first + k)))
                .map(|(_, d)| d)
                .collect()
        };
        let rotations = kept(lp.kind.rotation_directions(), range.start + t.len());
        let translations = kept(t, range.start);
        if !matches!(lp.kind, LoopKind::Hooke { .. }) && rotations.len() != 1 {
            let _ = writeln!(
                out,
                "  = help: the independent rows as a cut of their own (independent here; a linkage that \
                 moves can make them dependent later, the full cut cannot): kind = \"components\", \
                 translations = {}, rotations = {}",
                vectors(&translations),
                vectors(&rotations)
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows 0 and 2 span the plane, row 1 is their sum (implied), row 3 is
    /// zero (implied): rank 2. Taken in reverse, row 3 goes first and is
    /// dropped, then 2 and 1 are kept and 0 is implied.
    #[test]
    fn rows_in_the_span_of_earlier_rows_are_implied() {
        let a = DMatrix::from_row_slice(
            4,
            3,
            &[1.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0],
        );
        assert_eq!(implied(&a, &[0, 1, 2, 3]), (2, vec![2, 3]));
        assert_eq!(implied(&a, &[3, 2, 1, 0]), (2, vec![3, 0]));
        // A row off the span by 1e-3 of the largest row is independent.
        let mut b = a.clone();
        b[(1, 2)] = 2.2e-3;
        assert_eq!(implied(&b, &[0, 1, 2, 3]).0, 3);
    }
}
