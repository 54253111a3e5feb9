//! Constant rotations: `{ axis, angle_deg }`, `{ matrix }` or `{ quaternion }`.

use super::check::{AXIS_TOL, Checker, fmt_list};
use crate::schema::RawRotation;
use nalgebra::{Matrix3, Quaternion, Rotation3, Unit, UnitQuaternion};
use toml::Spanned;

/// Converts a rotation given in exactly one form.
pub fn rotation(ck: &mut Checker, r: &Spanned<RawRotation>, what: &str) -> Option<Rotation3<f64>> {
    let raw = r.get_ref();
    let forms = [
        raw.axis.is_some() || raw.angle_deg.is_some(),
        raw.matrix.is_some(),
        raw.quaternion.is_some(),
    ];
    if forms.iter().filter(|&&f| f).count() != 1 {
        ck.error(
            r.span(),
            format!("{what} must be given in exactly one form"),
            "write { axis = [x, y, z], angle_deg = a }, { matrix = [[..], [..], [..]] } or { quaternion = [w, x, y, z] }",
        );
        return None;
    }
    if forms[0] {
        let axis = ck.require(&raw.axis, "axis", what, r.span());
        let angle = ck.require(&raw.angle_deg, "angle_deg", what, r.span());
        let (axis, angle) = (axis?, angle?);
        let axis = ck.unit(axis, "rotation axis")?;
        let angle = ck.finite(angle, "angle_deg")?;
        return Some(Rotation3::from_axis_angle(
            &Unit::new_unchecked(axis),
            angle.to_radians(),
        ));
    }
    if let Some(m) = &raw.matrix {
        let a = ck.matrix(m, "rotation matrix")?;
        let err = (a.transpose() * a - Matrix3::identity()).amax();
        if err > AXIS_TOL {
            ck.error(
                m.span(),
                format!("rotation matrix is not orthonormal (largest |RᵀR − I| entry {err})"),
                "rows must be perpendicular unit vectors",
            );
            return None;
        }
        if a.determinant() < 0.0 {
            ck.error(
                m.span(),
                "rotation matrix is a reflection (determinant −1)",
                "flip the sign of one row",
            );
            return None;
        }
        return Some(Rotation3::from_matrix(&a));
    }
    let q = raw.quaternion.as_ref()?;
    let v = q.get_ref();
    let quat = Quaternion::new(v[0], v[1], v[2], v[3]);
    let norm = quat.norm();
    if !norm.is_finite() || (norm - 1.0).abs() > AXIS_TOL {
        ck.error(
            q.span(),
            format!(
                "quaternion {} is not a unit quaternion (norm {norm})",
                fmt_list(&v.0)
            ),
            "give [w, x, y, z] with w² + x² + y² + z² = 1",
        );
        return None;
    }
    Some(UnitQuaternion::from_quaternion(quat).to_rotation_matrix())
}
