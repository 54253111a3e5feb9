//! The linearization's state coordinates: the tangent coordinates θ of q
//! (`flexloop_runtime::tangent`: a quaternion's rotation in its own axes),
//! in which the Jacobian's columns are, and their rates.

use flexloop_runtime::tangent::{Slot, components, slot};
use nalgebra::{DMatrix, DVector, Vector3};

/// Ξ(q) m: the tangent components (rows, one per speed) of each column
/// of `m` (rows, one per coordinate).
pub fn of(q: &DVector<f64>, quaternions: &[usize], m: &DMatrix<f64>, nu: usize) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(nu, m.ncols());
    let mut c = vec![0.0; nu];
    for (k, column) in m.column_iter().enumerate() {
        let column: Vec<f64> = column.iter().copied().collect();
        components(q.as_slice(), quaternions, &column, &mut c);
        out.column_mut(k).copy_from_slice(&c);
    }
    out
}

/// ∂θ̇/∂θ from ∂q̇/∂θ (`qdot_theta`): with e' = e ⊗ exp(δθ/2) and
/// ė = ½ e ⊗ (0, w), δθ̇ = δw − w × δθ = Ξ δė + ½ δθ × w, the last term
/// on a quaternion's own three columns (w = Ξ ė).
pub fn rates(
    q: &DVector<f64>,
    qdot: &DVector<f64>,
    quaternions: &[usize],
    qdot_theta: &DMatrix<f64>,
) -> DMatrix<f64> {
    let nu = qdot_theta.ncols();
    let mut a = of(q, quaternions, qdot_theta, nu);
    let w = of(
        q,
        quaternions,
        &DMatrix::from_column_slice(qdot.len(), 1, qdot.as_slice()),
        nu,
    );
    for k in 0..nu {
        if let Slot::Rotation { axis: 0, .. } = slot(quaternions, k) {
            let wk = Vector3::new(w[(k, 0)], w[(k + 1, 0)], w[(k + 2, 0)]);
            for axis in 0..3 {
                let term = Vector3::ith(axis, 0.5).cross(&wk);
                for r in 0..3 {
                    a[(k + r, k + axis)] += term[r];
                }
            }
        }
    }
    a
}

/// Names of θ: a coordinate's own, `joint.rx`, `.ry`, `.rz` for a
/// quaternion's rotation (its coordinates are named `joint.qw`…).
pub fn names(coordinates: &[String], quaternions: &[usize], nu: usize) -> Vec<String> {
    (0..nu)
        .map(|k| match slot(quaternions, k) {
            Slot::Coordinate(i) => coordinates[i].clone(),
            Slot::Rotation { offset, axis } => {
                let joint = coordinates[offset].trim_end_matches(".qw");
                format!("{joint}.r{}", ["x", "y", "z"][axis])
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Quaternion, UnitQuaternion};

    /// A body spinning at a constant body rate w: e' = e ⊗ exp(δθ/2)
    /// moves with δθ̇ = −w × δθ (closed form), whatever e.
    #[test]
    fn constant_spin_rotates_the_perturbation_back() {
        let e = UnitQuaternion::from_euler_angles(0.3, -1.1, 2.0).into_inner();
        let w = Vector3::new(0.7, -0.2, 1.3);
        let rate = |e: &Quaternion<f64>| e * Quaternion::from_parts(0.0, w) * 0.5;
        let wxyz = |e: Quaternion<f64>| [e.w, e.i, e.j, e.k];
        let q = DVector::from_column_slice(&wxyz(e));
        let qdot = DVector::from_column_slice(&wxyz(rate(&e)));
        // ∂q̇/∂θ: q̇ is linear in e, along δe = ½ e ⊗ (0, ê).
        let columns: Vec<f64> = (0..3)
            .flat_map(|axis| wxyz(rate(&(e * Quaternion::from_parts(0.0, Vector3::ith(axis, 0.5))))))
            .collect();
        let a = rates(&q, &qdot, &[0], &DMatrix::from_column_slice(4, 3, &columns));
        let want = -w.cross_matrix();
        // A few roundings of unit-size products.
        assert!((&a - want).norm() < 1e-14, "{a}");
    }
}
