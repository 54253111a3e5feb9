//! Generalized applied forces (Kane's F_r) other than gravity and inertia,
//! with the power they deliver.

use crate::error::Error;
use crate::kinematics::Kinematics;
use crate::prepared::Prepared;
use flexloop_model::topology::InputSource;
use flexloop_model::{LoadFrame, Model, Plan};
use nalgebra::{DVector, Vector3};

/// Generalized forces and their power at the current state.
pub struct Applied {
    pub force: DVector<f64>,
    /// Power of actuators and external node loads (W).
    pub input_power: f64,
    /// Power dissipated by modal, joint and spring dampers (W, ≥ 0).
    pub dissipation: f64,
}

/// Elasticity and damping of the modes and joint springs (Eq. 16:
/// F = −Wᵀ(∂P/∂q + ∂D/∂q̇), which gives Eqs. 19–20 for the modes),
/// actuators (τ·ρ), node loads and point-to-point springs.
#[allow(clippy::too_many_arguments)]
pub fn applied(
    model: &Model,
    plan: &Plan,
    prep: &Prepared<f64>,
    kin: &Kinematics<f64>,
    q: &DVector<f64>,
    u: &DVector<f64>,
    qdot: &DVector<f64>,
    inputs: &[f64],
) -> Result<Applied, Error> {
    let mut f = DVector::zeros(plan.layout.speeds);
    let (mut input_power, mut dissipation) = (0.0, 0.0);
    for ((body, k), slots) in model.bodies.iter().zip(&kin.bodies).zip(&plan.layout.bodies) {
        let (mq, n) = (slots.modal_coordinates.start, slots.modal_coordinates.len());
        let (qm, qdm) = (q.rows(mq, n), qdot.rows(mq, n));
        let d = &body.modal;
        f -= k.modal_rate.transpose() * (&d.stiffness * qm + &d.damping * qdm);
        dissipation += qdm.dot(&(&d.damping * qdm));
        if let Some(s) = &body.joint.spring {
            let jc = slots.joint_coordinates.start;
            for i in 0..s.stiffness.len() {
                let rate = qdot[jc + i];
                let load = s.stiffness[i] * (q[jc + i] - s.rest[i]) + s.damping[i] * rate;
                f -= k.joint_rate.row(i).transpose() * load;
                dissipation += s.damping[i] * rate * rate;
            }
        }
    }
    for input in &plan.layout.inputs {
        let value = inputs[input.index];
        match input.source {
            InputSource::Actuator { body, dof } => {
                let rho = kin.bodies[body].relative_rate.row(dof);
                f += rho.transpose() * value;
                input_power += value * (rho * u)[0];
            }
            InputSource::Load { load, component } => {
                let l = &model.loads[load];
                let node = kin.node(model, plan, prep, q, l.node);
                let mut axis = Vector3::zeros();
                axis[component % 3] = 1.0;
                if l.frame == LoadFrame::Body {
                    axis = kin.bodies[l.node.body.expect("loads act on bodies")].rotation * axis;
                }
                let jac = if component < 3 {
                    &node.velocity
                } else {
                    &node.omega
                };
                let g = jac.transpose() * axis;
                f += &g * value;
                input_power += value * g.dot(u);
            }
        }
    }
    for s in &model.springs {
        let a = kin.node(model, plan, prep, q, s.a);
        let b = kin.node(model, plan, prep, q, s.b);
        let d = b.position - a.position;
        let len = d.norm();
        if len <= 1e-12 * (1.0 + s.rest_length) {
            return Err(Error::DegenerateSpring {
                spring: s.name.clone(),
            });
        }
        // ℓ̇ = e·(v_b − v_a); tension k(ℓ − ℓ₀) + cℓ̇ pulls the ends together.
        let dl = (&b.velocity - &a.velocity).transpose() * (d / len);
        let rate = dl.dot(u);
        f -= dl * (s.stiffness * (len - s.rest_length) + s.damping * rate);
        dissipation += s.damping * rate * rate;
    }
    Ok(Applied {
        force: f,
        input_power,
        dissipation,
    })
}
