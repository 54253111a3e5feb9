//! Total energy: kinetic ½ wᵀ M_b(q) w per body (Eqs. 1, 12), elastic ½ qᵀKq, joint
//! springs, gravity −g·(m p_O + C(S + Φq)) and point springs ½k(ℓ − ℓ₀)².

use super::Ctx;
use super::kinematics::Kinematics;
use crate::ir::{Field, Mat, Pass, region};
use nalgebra::DMatrix;

pub fn energy(ctx: &Ctx, kin: &Kinematics) -> Mat {
    let model = ctx.model;
    let g = Mat::konst(&model.gravity);
    let mut parts = Vec::new();
    for (j, b) in model.bodies.iter().enumerate() {
        let k = kin.body(j);
        let p = b.name.as_str();
        region(Pass::Energy, p, "kinetic, elastic, spring and gravity energy");
        let mut total = Mat::zeros(1, 1);
        let w = match &k.modal {
            Some(m) => Mat::vstack(&[&k.omega, &k.velocity, &m.speeds]),
            None => Mat::vstack(&[&k.omega, &k.velocity]),
        };
        let mb = super::floating::mass_matrix(ctx, kin, j);
        total += w.t().congruence(&mb) * 0.5;
        let mut com = Mat::konst(&b.mass.first_moment());
        if let Some(m) = &k.modal {
            total += m.q.t().congruence(&Mat::konst(&b.modal.stiffness)) * 0.5;
            com = match super::floating::deformed(ctx, j, m) {
                Some(x) => x.first_moment,
                None => com + Mat::konst(&b.modal.phi) * &m.q,
            };
        }
        if !g.is_zero() {
            total -= g.dot(&(&k.origin * &Mat::scalar(b.mass.mass) + &k.rotation * &com));
        }
        if let Some(s) = &b.joint.spring {
            let slots = &ctx.plan.layout.bodies[j];
            let d = b.joint.kind.dofs();
            let theta = Mat::input(Field::Q, slots.joint_coordinates.start, d);
            let dt = theta - Mat::konst(&DMatrix::from_column_slice(d, 1, &s.rest));
            let k = Mat::konst(&DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(
                &s.stiffness,
            )));
            total += dt.t().congruence(&k) * 0.5;
        }
        parts.push(total.name(p, "energy", "energy"));
    }
    for s in &model.springs {
        region(Pass::Energy, &s.name, "point-spring energy");
        let (a, b) = (kin.node(s.a), kin.node(s.b));
        let d = &b.position - &a.position;
        let x = d.dot(&d).sqrt() - Mat::scalar(s.rest_length);
        parts.push((&x * &x * Mat::scalar(0.5 * s.stiffness)).name(&s.name, "energy", "spring energy"));
    }
    region(Pass::Energy, "total", "the sum");
    let total = parts.iter().fold(Mat::zeros(1, 1), |acc, e| acc + e);
    total.name("mechanism", "energy", "energy")
}
