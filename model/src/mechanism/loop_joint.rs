use super::NodeRef;
use nalgebra::{Rotation3, Vector3};

/// The kind of a loop (cut) joint. Directions are unit vectors in node a's frame.
#[derive(Debug, Clone, PartialEq)]
pub enum LoopKind {
    /// Positions of a and b coincide: 3 constraints.
    Spherical,
    /// Spherical plus no relative rotation normal to `axis`: 5 constraints.
    Revolute { axis: Vector3<f64> },
    /// Spherical plus a cross-piece: rotation about `axes[0]` (fixed in a) and
    /// about `axes[1]` (fixed in b; given in a's frame at zero relative
    /// rotation) is free, so the rotation constraint acts along
    /// `axes[0] × R axes[1]`, which follows the cross-piece (R: b relative
    /// to a). 4 constraints.
    Hooke { axes: [Vector3<f64>; 2] },
    /// No relative motion: 6 constraints.
    Weld,
    /// Only the listed relative translations and rotations are constrained.
    /// Rotations come two (one free axis, their cross product, as in a
    /// revolute loop) or three at a time: one alone is not integrable.
    Components {
        translations: Vec<Vector3<f64>>,
        rotations: Vec<Vector3<f64>>,
    },
}

impl LoopKind {
    pub fn name(&self) -> &'static str {
        match self {
            LoopKind::Spherical => "spherical",
            LoopKind::Revolute { .. } => "revolute",
            LoopKind::Hooke { .. } => "hooke",
            LoopKind::Weld => "weld",
            LoopKind::Components { .. } => "components",
        }
    }

    /// Constrained relative-translation directions, node-a frame.
    pub fn translation_directions(&self) -> Vec<Vector3<f64>> {
        match self {
            LoopKind::Components { translations, .. } => translations.clone(),
            _ => vec![Vector3::x(), Vector3::y(), Vector3::z()],
        }
    }

    /// Constrained relative-rotation directions, node-a frame, at zero
    /// relative rotation (the Hooke direction turns with the cross-piece).
    pub fn rotation_directions(&self) -> Vec<Vector3<f64>> {
        match self {
            LoopKind::Spherical => vec![],
            LoopKind::Revolute { axis } => {
                let (e1, e2) = normal_pair(axis);
                vec![e1, e2]
            }
            LoopKind::Hooke { axes } => vec![axes[0].cross(&axes[1])],
            LoopKind::Weld => vec![Vector3::x(), Vector3::y(), Vector3::z()],
            LoopKind::Components { rotations, .. } => rotations.clone(),
        }
    }

    /// Number of constraint rows (λ components).
    pub fn constraints(&self) -> usize {
        self.translation_directions().len() + self.rotation_directions().len()
    }
}

/// Two unit vectors completing `axis` to a right-handed orthonormal basis,
/// chosen deterministically from the coordinate axis least aligned with it.
pub fn normal_pair(axis: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let least = axis.iamin();
    let e1 = axis.cross(&Vector3::ith(least, 1.0)).normalize();
    let e2 = axis.cross(&e1);
    (e1, e2)
}

/// A loop joint between nodes `a` and `b`; λ acts on b, −λ on a.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopJoint {
    pub name: String,
    pub a: NodeRef,
    pub b: NodeRef,
    pub kind: LoopKind,
    /// Orientation of b's node frame relative to a's when the joint is closed
    /// at zero relative rotation (weld, revolute and Hooke loops).
    pub rotation: Rotation3<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_pair_is_orthonormal_and_right_handed() {
        for axis in [
            Vector3::z(),
            Vector3::new(0.6, 0.8, 0.0),
            Vector3::new(1.0, 1.0, 1.0).normalize(),
        ] {
            let (e1, e2) = normal_pair(&axis);
            assert!(e1.dot(&axis).abs() < 1e-15 && e2.dot(&axis).abs() < 1e-15);
            assert!((e1.norm() - 1.0).abs() < 1e-15 && (e2.norm() - 1.0).abs() < 1e-15);
            assert!((e1.cross(&e2) - axis).norm() < 1e-15);
        }
    }

    #[test]
    fn constraint_counts_match_joint_kinds() {
        let a = [Vector3::x(), Vector3::y()];
        assert_eq!(LoopKind::Spherical.constraints(), 3);
        assert_eq!(LoopKind::Revolute { axis: Vector3::z() }.constraints(), 5);
        assert_eq!(LoopKind::Hooke { axes: a }.constraints(), 4);
        assert_eq!(LoopKind::Weld.constraints(), 6);
        let planar = LoopKind::Components {
            translations: a.to_vec(),
            rotations: vec![],
        };
        assert_eq!(planar.constraints(), 2);
    }
}
