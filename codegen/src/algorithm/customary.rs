//! The customary modal speeds q̇ of a flexible body on the paper's
//! kinematics (Eq. 5), for [`crate::ir::Formulation::RecursiveCustomary`].
//!
//! The efficient body speeds w = (ω, v^O, σ) are w = T w_c of the customary
//! ones w_c = (ω, v^O, q̇): σ = q̇ + E⁻¹G_q ω (Eq. 7), T = [[1, 0, 0],
//! [0, 1, 0], [E⁻¹G_q, 0, 1]]. The body's equations 𝕄 ẇ + b = [L; 0] + 𝔾λ,
//! premultiplied by Tᵀ (which leaves [L; 0] as it is), become
//! Tᵀ𝕄T ẇ_c + Tᵀ(b + 𝕄 Ṫ w_c) = [L; 0] + Tᵀ𝔾λ with Ṫ w_c = (0, 0,
//! E⁻¹G_q(q̇) ω). Node maps get their Tᵀ in the kinematics (X_Q, P_Q of
//! [`super::kinematics::NodeKin`]); on exact kinematics
//! [`super::floating`] writes the customary terms directly.

use super::Ctx;
use super::kinematics::{Kinematics, e_inverse};
use crate::ir::eval::evaluate;
use crate::ir::{Formulation, Id, Mat, Settings, trace};
use flexloop_model::{BodyId, Model, Plan};
use nalgebra::DVector;

/// T of one body, by its block E⁻¹G_q, and Ṫ's product with w_c.
pub struct Shear {
    /// E⁻¹G_q, n × 3.
    eg: Mat,
    /// E⁻¹G_q(q̇) ω.
    rate: Mat,
}

/// T of body `j` where the customary speeds change its terms: flexible
/// bodies on the paper's kinematics in the customary formulation.
pub fn shear(ctx: &Ctx, kin: &Kinematics, j: BodyId) -> Option<Shear> {
    let b = &ctx.model.bodies[j];
    let m = kin.body(j).modal.as_ref()?;
    if !ctx.customary() || b.exact_kinematics() {
        return None;
    }
    let ei = Mat::konst(&e_inverse(ctx, j));
    let g = Mat::hstack(&[&m.gq[0], &m.gq[1], &m.gq[2]]);
    Some(Shear {
        eg: (&ei * &g).name(&b.name, "eg", "Eq. 7"),
        rate: (&ei * &m.g_rate).name(&b.name, "sigma_rate", "Eq. 7"),
    })
}

impl Shear {
    fn t(&self) -> Mat {
        let n = self.eg.rows();
        Mat::grid(&[
            vec![&Mat::identity(3), &Mat::zeros(3, 3), &Mat::zeros(3, n)],
            vec![&Mat::zeros(3, 3), &Mat::identity(3), &Mat::zeros(3, n)],
            vec![&self.eg, &Mat::zeros(n, 3), &Mat::identity(n)],
        ])
    }

    /// Tᵀ𝕄T.
    pub fn mass_matrix(&self, m: &Mat) -> Mat {
        self.t().t().congruence(m)
    }

    /// Tᵀ(b + 𝕄 Ṫ w_c) of the efficient body's bias b and mass matrix 𝕄.
    pub fn bias(&self, b: &Mat, m: &Mat) -> Mat {
        let n = self.eg.rows();
        let x = b + m.cols_at(6, n) * &self.rate;
        let rot = x.rows_at(0, 3) + self.eg.t() * x.rows_at(6, n);
        Mat::vstack(&[&rot, &x.rows_at(3, 3 + n)])
    }
}

/// The customary speeds of an efficient-variable state (q, U): each joint's
/// relative rates ρ and each flexible body's q̇, in U's slots. Traces the
/// kinematics pass alone and evaluates it (generation time: the initial
/// state of a customary solver, the benchmarks' common start).
pub fn speeds_of(model: &Model, plan: &Plan, point: &crate::eval::Point) -> DVector<f64> {
    let ctx = Ctx {
        model,
        plan,
        formulation: Formulation::Recursive,
        jacobian: false,
    };
    let (graph, ids) = trace(Settings::default(), || {
        let kin = super::kinematics::kinematics(&ctx);
        let mut ids = vec![Id::ZERO; plan.layout.speeds];
        for (j, slots) in plan.layout.bodies.iter().enumerate() {
            let k = kin.body(j);
            if let Some(r) = &k.hinge.relative_rates {
                ids[slots.joint_speeds.clone()].copy_from_slice(r.ids());
            }
            if let Some(m) = &k.modal {
                ids[slots.modal_speeds.clone()].copy_from_slice(m.qdot.ids());
            }
        }
        ids
    });
    let values = evaluate(&graph, &point.view());
    DVector::from_iterator(ids.len(), ids.iter().map(|&i| values.get(i)))
}
