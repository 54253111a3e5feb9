//! The tangent coordinates θ of q, in which Jacobians are taken: each
//! coordinate itself, except that a quaternion e has the three components of
//! its rotation δθ in its own (child) axes, e ⊗ exp(δθ/2), so that
//! δe = ½ e ⊗ (0, δθ). There is one per speed and they come in the speeds'
//! order (a joint's rotation where its angular speeds are). Pinocchio's
//! derivatives use the same convention.

/// Where tangent coordinate `k` lives in q: a coordinate, or one axis of
/// the rotation of the quaternion at `offset`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    Coordinate(usize),
    Rotation { offset: usize, axis: usize },
}

/// The slot of tangent coordinate `k`; `quaternions` are the quaternions'
/// offsets in q, ascending ([`crate::Solver::quaternions`]).
pub fn slot(quaternions: &[usize], k: usize) -> Slot {
    let mut shift = 0;
    for &offset in quaternions {
        // The quaternion's first tangent coordinate.
        let first = offset.saturating_sub(shift);
        if k < first {
            break;
        }
        if k < first + 3 {
            return Slot::Rotation {
                offset,
                axis: k - first,
            };
        }
        shift += 1;
    }
    Slot::Coordinate(k + shift)
}

/// The quaternion [w, x, y, z] at `offset` of q (zeros past its end).
fn quaternion(q: &[f64], offset: usize) -> [f64; 4] {
    let mut e = [0.0; 4];
    for (k, x) in e.iter_mut().enumerate() {
        *x = q.get(offset + k).copied().unwrap_or(0.0);
    }
    e
}

/// ½ e ⊗ (0, ê_axis): the direction of q along the rotation axis `axis`.
fn rotation_direction(e: [f64; 4], axis: usize) -> [f64; 4] {
    let [w, x, y, z] = e;
    let d = match axis {
        0 => [-x, w, z, -y],
        1 => [-y, -z, w, x],
        _ => [-z, y, -x, w],
    };
    d.map(|v| 0.5 * v)
}

/// The direction δq of tangent coordinate `k` at q, into `out` (a unit
/// vector, or the quaternion's ½ e ⊗ (0, ê_axis)).
pub fn direction(q: &[f64], quaternions: &[usize], k: usize, out: &mut [f64]) {
    out.fill(0.0);
    match slot(quaternions, k) {
        Slot::Coordinate(i) => {
            if let Some(x) = out.get_mut(i) {
                *x = 1.0;
            }
        }
        Slot::Rotation { offset, axis } => {
            let d = rotation_direction(quaternion(q, offset), axis);
            for (x, v) in out.iter_mut().skip(offset).zip(d) {
                *x = v;
            }
        }
    }
}

/// The tangent components of an increment δq of q, into `out` (one per
/// speed): a coordinate's own, and for a quaternion 2 vec(e* ⊗ δe)/|e|²,
/// which drops the part of δe along e (no rotation).
pub fn components(q: &[f64], quaternions: &[usize], dq: &[f64], out: &mut [f64]) {
    for (k, c) in out.iter_mut().enumerate() {
        *c = match slot(quaternions, k) {
            Slot::Coordinate(i) => dq.get(i).copied().unwrap_or(0.0),
            Slot::Rotation { offset, axis } => {
                let [w, x, y, z] = quaternion(q, offset);
                let [a, b0, b1, b2] = quaternion(dq, offset);
                let n2 = w * w + x * x + y * y + z * z;
                // w b − a x − x × b.
                let v = match axis {
                    0 => w * b0 - a * x - (y * b2 - z * b1),
                    1 => w * b1 - a * y - (z * b0 - x * b2),
                    _ => w * b2 - a * z - (x * b1 - y * b0),
                };
                if n2 > 0.0 { 2.0 * v / n2 } else { 0.0 }
            }
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each rotation direction has components the unit vector of its axis,
    /// and a quaternion's own direction (its norm changing) none.
    #[test]
    fn components_invert_directions() {
        // A non-unit quaternion at offset 1, between two plain coordinates.
        let q = [0.3, 0.6, -0.2, 0.5, 0.9, -1.1];
        let quaternions = [1];
        assert_eq!(slot(&quaternions, 0), Slot::Coordinate(0));
        assert_eq!(slot(&quaternions, 3), Slot::Rotation { offset: 1, axis: 2 });
        assert_eq!(slot(&quaternions, 4), Slot::Coordinate(5));
        let mut d = [0.0; 6];
        let mut c = [0.0; 5];
        for k in 0..5 {
            direction(&q, &quaternions, k, &mut d);
            components(&q, &quaternions, &d, &mut c);
            for (i, x) in c.iter().enumerate() {
                let want = if i == k { 1.0 } else { 0.0 };
                // A few roundings of products of the entries (≤ 1).
                assert!((x - want).abs() < 1e-15, "tangent {k}: component {i} is {x}");
            }
        }
        let radial = [0.0, 0.6, -0.2, 0.5, 0.9, 0.0];
        components(&q, &quaternions, &radial, &mut c);
        assert!(c.iter().all(|x| x.abs() < 1e-15), "{c:?}");
    }
}
