//! Total energy: kinetic ½ wᵀ M_b w per body, elastic ½ qᵀKq, joint
//! springs, gravity −g·(m p_O + C(S + Φq)) and point springs ½k(ℓ − ℓ₀)².

use super::kinematics::Kinematics;
use super::{Ctx, konst};
use crate::emit::{Emitter, Val};
use nalgebra::DMatrix;

pub fn energy(em: &mut Emitter, ctx: &Ctx, kin: &Kinematics) -> Val {
    let model = ctx.model;
    em.begin_pass(
        ("en", "Energy", "energy"),
        "Total energy: kinetic, elastic, joint and point springs, gravity.",
    );
    let half = em.scalar(0.5);
    let mut total = em.scalar(0.0);
    let g = konst(em, "gravity", &model.gravity);
    for (j, b) in model.bodies.iter().enumerate() {
        let k = kin.body(j);
        let p = b.name.as_str();
        let mut parts = vec![k.omega.clone(), k.velocity.clone()];
        if let Some(m) = &k.modal {
            parts.push(m.sigma.clone());
        }
        let w = em.vstack(&format!("{p}_speeds"), &parts);
        let mb = em.constant(
            &format!("{p}_mass_matrix"),
            flexloop_model::modal::body_mass_matrix(&b.mass, &b.modal),
        );
        let mw = em.mul(&mb, &w);
        let ke = em.dot(&w, &mw);
        let ke = em.mul(&ke, &half);
        total = em.add(&total, &ke);
        let mut com = konst(em, &format!("{p}_first_moment"), &b.mass.first_moment());
        if let Some(m) = &k.modal {
            let kk = em.constant(&format!("{p}_stiffness"), b.modal.stiffness.clone());
            let kq = em.mul(&kk, &m.q);
            let el = em.dot(&m.q, &kq);
            let el = em.mul(&el, &half);
            total = em.add(&total, &el);
            let phi = em.constant(
                &format!("{p}_phi_dm"),
                DMatrix::from_fn(3, b.modal.modes(), |i, c| b.modal.phi[(i, c)]),
            );
            let pq = em.mul(&phi, &m.q);
            com = em.add(&com, &pq);
        }
        if !g.is_zero() {
            let mass = em.scalar(b.mass.mass);
            let mp = em.mul(&k.origin, &mass);
            let cc = em.mul(&k.rotation, &com);
            let x = em.add(&mp, &cc);
            let ge = em.dot(&g, &x);
            total = em.sub(&total, &ge);
        }
        if let Some(s) = &b.joint.spring {
            let slots = &ctx.plan.layout.bodies[j];
            let d = b.joint.kind.dofs();
            let theta = ctx.slice(
                em,
                &format!("{p}_coordinates"),
                "q",
                slots.joint_coordinates.start,
                d,
            );
            let rest = em.constant(
                &format!("{p}_spring_rest"),
                DMatrix::from_column_slice(d, 1, &s.rest),
            );
            let kd = em.constant(
                &format!("{p}_spring_stiffness"),
                DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&s.stiffness)),
            );
            let dt = em.sub(&theta, &rest);
            let kdt = em.mul(&kd, &dt);
            let e = em.dot(&dt, &kdt);
            let e = em.mul(&e, &half);
            total = em.add(&total, &e);
        }
    }
    for s in &model.springs {
        let (a, b) = (kin.node(s.a), kin.node(s.b));
        let d = em.sub(&b.position, &a.position);
        let l2 = em.dot(&d, &d);
        let len = em.scalar_fn(&format!("{}_length", s.name), "sqrt", &l2, f64::sqrt);
        let l0 = em.scalar(s.rest_length);
        let x = em.sub(&len, &l0);
        let xx = em.mul(&x, &x);
        let k = em.scalar(0.5 * s.stiffness);
        let e = em.mul(&xx, &k);
        total = em.add(&total, &e);
    }
    em.name("total", total)
}
