//! flexloop mechanism model: the schema of mechanism files, their
//! validation into a checked [`Model`], the [`topology`] plan the solvers are
//! laid out by, and the [`modal`] preprocessing of flexible bodies.
//!
//! # Conventions
//!
//! These follow the seed paper (Secs. II–V); every back end relies on them.
//!
//! - **Units**: SI throughout (m, kg, s, N, rad); angles in files are radians
//!   except `angle_deg` and `frequencies_hz`, whose names say so.
//! - **Frames**: ground is inertial. Body j's frame has its origin O at the
//!   inboard hinge point; its modes are clamped there (φ = ψ = 0 at O). A
//!   node Q of body j sits at r_Q (body axes) and moves elastically by φ_Q q
//!   and rotates by the small angle ψ_Q q (Eqs. 22–23). Its node frame is the
//!   body frame carried by that small rotation.
//! - **Joints** connect a parent node to the child's origin. Axes are given in
//!   the parent node frame. At zero coordinates the child frame is the parent
//!   node frame turned by the joint's constant `rotation`; a revolute joint
//!   then turns it about the axis, a Hooke joint about the first axis and then
//!   about the second axis as carried by the first rotation, a slider
//!   displaces O along its axes.
//! - **Speeds** (efficient variables, Sec. III): revolute and Hooke speeds are
//!   components of the child's absolute angular velocity along the axes
//!   (Eqs. 30–32); spherical speeds are ω^j in the child basis (Eq. 33);
//!   slider speeds are the displacement rates in the node frame (Eq. 34); a
//!   free joint's speeds are ω^j and v^O in the child basis (Eqs. 2–3); modal
//!   speeds are the elastic quasi-speeds σ of Eq. 4, with q̇ = σ − E⁻¹G_q ω
//!   (Eq. 7).
//! - **Coordinates**: joint angles (rad), displacements (m), unit quaternions
//!   `[w, x, y, z]` for spherical and free joints (child relative to parent
//!   node), a free joint's position of O in the parent node frame, then modal
//!   coordinates q.
//! - **Loops**: λ acts on end b and −λ on end a, its components along the
//!   constrained directions of node a's frame ([`LoopKind`]): translations
//!   first (N), then rotations (N·m).
//!
//! # Example
//!
//! ```
//! let model = flexloop_model::load_str(r#"
//!     [[body]]
//!     name = "bob"
//!     mass = 1.0
//!     center_of_mass = [0.0, 0.0, -1.0]
//!     principal_inertia = [1e-3, 1e-3, 1e-3]
//!
//!     [[joint]]
//!     name = "pivot"
//!     kind = "revolute"
//!     parent = "ground"
//!     child = "bob"
//!     axis = [0.0, 1.0, 0.0]
//! "#, "pendulum.toml").unwrap();
//! let plan = flexloop_model::Plan::new(&model);
//! assert_eq!(plan.layout.speeds, 1);
//! ```

pub mod diagnostic;
pub mod mechanism;
pub mod modal;
pub mod schema;
pub mod slots;
pub mod topology;
pub mod urdf;
mod validate;

pub use diagnostic::{Diagnostic, Diagnostics, Location, Source};
pub use mechanism::{
    Body, BodyId, BodySource, GroundNode, Joint, JointKind, JointSpring, Kinematics, LoadFrame, LoopJoint,
    LoopKind, MassProperties, Model, Node, NodeLoad, NodeRef, PointSpring,
};
pub use slots::SlotNames;
pub use topology::Plan;
pub use validate::{AXIS_TOL, is_identifier, is_keyword, load, load_str, load_urdf};
