use super::NodeRef;
use nalgebra::{DVector, Rotation3, Vector3};

/// The kind of a tree joint, with its constant geometry. Axes are unit
/// vectors in the parent node frame (the paper's c(j) basis, Sec. III).
#[derive(Debug, Clone, PartialEq)]
pub enum JointKind {
    /// One rotation about `axis`; speed u = ω^j · h (Eq. 30), coordinate: angle.
    Revolute { axis: Vector3<f64> },
    /// Rotation about `axes[0]`, then about `axes[1]` carried by the first
    /// rotation; speeds are components of ω^j along both (Eq. 32).
    Hooke { axes: [Vector3<f64>; 2] },
    /// Speeds ω^j in the child basis (Eq. 33); coordinates: unit quaternion.
    Spherical,
    /// 1–3 orthonormal translation axes of the node frame t(j) (Eqs. 34–35);
    /// speeds are the displacement rates, coordinates the displacements.
    Slider { axes: Vec<Vector3<f64>> },
    /// Floating base (parent is ground): speeds ω^j and v^O in the child
    /// basis (Eqs. 2–3); coordinates: unit quaternion, then position.
    Free,
    /// Rigid connection, no dof.
    Weld,
}

impl JointKind {
    pub fn name(&self) -> &'static str {
        match self {
            JointKind::Revolute { .. } => "revolute",
            JointKind::Hooke { .. } => "hooke",
            JointKind::Spherical => "spherical",
            JointKind::Slider { .. } => "slider",
            JointKind::Free => "free",
            JointKind::Weld => "weld",
        }
    }

    /// Names of the generalized speeds, in order (used by `prescribed` and input names).
    pub fn dof_names(&self) -> &'static [&'static str] {
        const SLIDER: [&str; 3] = ["t1", "t2", "t3"];
        match self {
            JointKind::Revolute { .. } => &["r"],
            JointKind::Hooke { .. } => &["r1", "r2"],
            JointKind::Spherical => &["wx", "wy", "wz"],
            JointKind::Slider { axes } => &SLIDER[..axes.len()],
            JointKind::Free => &["wx", "wy", "wz", "vx", "vy", "vz"],
            JointKind::Weld => &[],
        }
    }

    /// Number of generalized speeds.
    pub fn dofs(&self) -> usize {
        self.dof_names().len()
    }

    /// Number of generalized coordinates (4 per quaternion).
    pub fn coordinates(&self) -> usize {
        match self {
            JointKind::Spherical => 4,
            JointKind::Free => 7,
            other => other.dofs(),
        }
    }

    /// Offset of the unit quaternion `[w, x, y, z]` within the joint's coordinates.
    pub fn quaternion_offset(&self) -> Option<usize> {
        matches!(self, JointKind::Spherical | JointKind::Free).then_some(0)
    }

    /// True when every coordinate is a scalar angle or displacement whose
    /// rate is the matching speed's relative part (springs act on these).
    pub fn has_scalar_coordinates(&self) -> bool {
        matches!(
            self,
            JointKind::Revolute { .. } | JointKind::Hooke { .. } | JointKind::Slider { .. }
        )
    }
}

/// Linear spring-damper on each scalar coordinate θ_i of a joint:
/// generalized potential ½ k_i (θ_i − rest_i)², dissipation ½ c_i θ̇_i² (Eq. 16).
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpring {
    pub stiffness: Vec<f64>,
    pub damping: Vec<f64>,
    pub rest: Vec<f64>,
}

/// A tree joint: from node `parent` (on a body or ground) to the body that owns it.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub parent: NodeRef,
    pub kind: JointKind,
    /// Orientation of the child frame relative to the parent node frame at
    /// zero joint coordinates (identity for spherical and free joints, whose
    /// quaternion is the whole relative orientation).
    pub rotation: Rotation3<f64>,
    pub spring: Option<JointSpring>,
    /// One force/torque input per dof.
    pub actuated: bool,
    /// Indices of prescribed speeds (ascending); their derivatives are inputs
    /// and the solver returns the hinge load that produces them.
    pub prescribed: Vec<usize>,
    /// Coordinates at t = 0 (quaternions `[w, x, y, z]`).
    pub initial_coordinates: DVector<f64>,
    /// Speeds at t = 0.
    pub initial_speeds: DVector<f64>,
}
