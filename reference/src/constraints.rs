//! Loop-closure constraints: the velocity-constraint matrix A_c(q) with
//! A_c U = 0 (paper Sec. V) and the position residual p(q) = 0.

use crate::kinematics::{Kinematics, NodeKin};
use crate::prepared::{PLoop, Prepared};
use crate::scalar::{Scalar, c};
use flexloop_model::{LoopJoint, LoopKind, Model, Plan};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Rows of A_c and entries of p for every loop, in loop order.
///
/// For a loop from node a to node b with constrained directions d (node-a
/// axes, C_a d in ground axes): translation rows (C_a d)ᵀ(v_b − v_a) and
/// p = (C_a d)·(x_b − x_a); rotation rows (C_a r)ᵀ(ω_b − ω_a). The rotation
/// residual uses R = C_aᵀ C_b C₀ᵀ (b relative to a) in a form whose rate is
/// those rows on the closed configurations: ½ vee(R − Rᵀ)·r when all three
/// rotations are constrained (R = I when closed); (−r₂·Rh, r₁·Rh) with
/// h = r₁ × r₂ when one axis is free (revolute loops, two components); and
/// −h₁·R h₂ for a Hooke loop, whose row direction h₁ × R h₂ follows the
/// cross-piece, so that its rate is the row at every configuration.
pub fn loop_constraints<T: Scalar>(
    model: &Model,
    plan: &Plan,
    prep: &Prepared<T>,
    kin: &Kinematics<T>,
    q: &DVector<T>,
) -> (DMatrix<T>, DVector<T>) {
    let (rows, n) = (plan.layout.constraint_rows, plan.layout.speeds);
    let mut a_c = DMatrix::zeros(rows, n);
    let mut p = DVector::zeros(rows);
    for (l, range) in plan.layout.constraints.iter().enumerate() {
        let (a, b) = (
            kin.node(model, plan, prep, q, model.loops[l].a),
            kin.node(model, plan, prep, q, model.loops[l].b),
        );
        let (dv, dw, dx) = (
            &b.velocity - &a.velocity,
            &b.omega - &a.omega,
            b.position - a.position,
        );
        for (row, r) in range
            .clone()
            .zip(loop_rows(&model.loops[l], &prep.loops[l], &a, &b))
        {
            let (dmap, residual) = match r.residual {
                Residual::Translation => (&dv, r.direction.dot(&dx)),
                Residual::Rotation(res) => (&dw, res),
            };
            a_c.row_mut(row).copy_from(&(r.direction.transpose() * dmap));
            p[row] = residual;
        }
    }
    (a_c, p)
}

/// One constraint row of a loop: its direction g in ground axes and its
/// position residual.
pub struct Row<T: Scalar> {
    pub direction: Vector3<T>,
    pub residual: Residual<T>,
}

/// A translation row's residual is g·(x_b − x_a); a rotation row's is its own.
pub enum Residual<T> {
    Translation,
    Rotation(T),
}

/// The rows of a loop with end nodes a and b, translations first.
pub fn loop_rows<T: Scalar>(lp: &LoopJoint, pl: &PLoop<T>, a: &NodeKin<T>, b: &NodeKin<T>) -> Vec<Row<T>> {
    let mut out: Vec<Row<T>> = (pl.translations.iter())
        .map(|d| Row {
            direction: a.rotation * d,
            residual: Residual::Translation,
        })
        .collect();
    let r = a.rotation.transpose() * b.rotation * pl.closure_rotation.transpose();
    let rows: Vec<(Vector3<T>, T)> = match (&lp.kind, pl.rotations.len()) {
        // The cross-piece normal h₁ × R h₂: p = −h₁·R h₂ has exactly this rate.
        (LoopKind::Hooke { .. }, _) => {
            let rh2 = r * pl.axes[1];
            vec![(pl.axes[0].cross(&rh2), -pl.axes[0].dot(&rh2))]
        }
        // One free axis h = r₁ × r₂ (revolute loops and two constrained
        // components): b's copy of h must stay on a's.
        (_, 2) => {
            let rh = r * pl.rotations[0].cross(&pl.rotations[1]);
            vec![
                (pl.rotations[0], -pl.rotations[1].dot(&rh)),
                (pl.rotations[1], pl.rotations[0].dot(&rh)),
            ]
        }
        _ => {
            let skew = vee(&(r - r.transpose())) * c::<T>(0.5);
            pl.rotations.iter().map(|d| (*d, d.dot(&skew))).collect()
        }
    };
    out.extend(rows.into_iter().map(|(d, res)| Row {
        direction: a.rotation * d,
        residual: Residual::Rotation(res),
    }));
    out
}

/// The vector of a skew-symmetric matrix.
fn vee<T: Scalar>(m: &Matrix3<T>) -> Vector3<T> {
    Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)])
}
