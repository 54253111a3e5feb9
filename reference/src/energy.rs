//! Total energy: kinetic, elastic, joint springs, gravity, point springs.

use crate::kinematics::Kinematics;
use crate::prepared::Prepared;
use crate::scalar::{Scalar, c};
use flexloop_model::{Model, Plan};
use nalgebra::DVector;

/// The parts of the mechanism's energy (J).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy<T> {
    /// ½ Uᵀ M U, from the velocity field of Eq. 1 (Eq. 5 on the paper's kinematics).
    pub kinetic: T,
    /// ½ qᵀ K q of every flexible body.
    pub elastic: T,
    /// ½ k (θ − θ₀)² of every joint spring.
    pub joint_springs: T,
    /// −g · (m p_O + C (S + Φ q)) of every body: deformed positions.
    pub gravity: T,
    /// ½ k (ℓ − ℓ₀)² of every point-to-point spring.
    pub point_springs: T,
}

impl<T: Scalar> Energy<T> {
    pub fn total(&self) -> T {
        self.kinetic + self.elastic + self.joint_springs + self.gravity + self.point_springs
    }
}

pub fn energy<T: Scalar>(
    model: &Model,
    plan: &Plan,
    prep: &Prepared<T>,
    kin: &Kinematics<T>,
    q: &DVector<T>,
    u: &DVector<T>,
) -> Energy<T> {
    let half = c::<T>(0.5);
    let mut e = Energy {
        kinetic: T::zero(),
        elastic: T::zero(),
        joint_springs: T::zero(),
        gravity: T::zero(),
        point_springs: T::zero(),
    };
    for ((body, (k, pb)), slots) in model
        .bodies
        .iter()
        .zip(kin.bodies.iter().zip(&prep.bodies))
        .zip(&plan.layout.bodies)
    {
        let w = k.jacobian(slots.modal_speeds.clone()) * u;
        let qm = q.rows(slots.modal_coordinates.start, slots.modal_coordinates.len());
        let moments = crate::body::Moments::new(body, qm.as_slice());
        e.kinetic += w.dot(&(moments.mass_matrix(body) * &w)) * half;
        e.elastic += qm.dot(&(&pb.stiffness * qm)) * half;
        // The deformed first moment S(q) (with the beams' shortening on exact
        // kinematics with geometric stiffness). The paper's kinematics take
        // the constant S in their velocity field, but the potential is that
        // of the deformed positions, S + Φq.
        let com = if body.exact_kinematics() {
            moments.first_moment
        } else {
            body.mass.first_moment().map(c::<T>) + body.modal.phi.map(c::<T>) * qm
        };
        e.gravity -= prep.gravity.dot(&(k.origin * pb.mass + k.rotation * com));
        if let Some(s) = &body.joint.spring {
            for i in 0..s.stiffness.len() {
                let d = q[slots.joint_coordinates.start + i] - c(s.rest[i]);
                e.joint_springs += d * d * c(s.stiffness[i]) * half;
            }
        }
    }
    for s in &model.springs {
        let a = kin.node(model, plan, prep, q, s.a);
        let b = kin.node(model, plan, prep, q, s.b);
        let stretch = (b.position - a.position).norm() - c(s.rest_length);
        e.point_springs += stretch * stretch * c(s.stiffness) * half;
    }
    e
}
