//! The final forward pass (inboard to outboard, paper Eqs. 94–114,
//! A10–A25 with λ known): α̂ = S Γᵀ ẇ_parent + ζ', the free speeds
//! u̇_f = ν⁻¹(τ_f − R_fᵀ(M̂ α̂ + x̂ − Ĝλ)) (Eq. 57), ν̇ = α̂ + R_f u̇_f (Eq. 37),
//! σ̇ = 𝕄₂₂⁻¹(𝔾₂λ − b₂ − 𝕄₂₁ν̇) (Eq. 53), and the loads that hold the
//! prescribed dofs, R_pᵀ(M̂ν̇ + x̂ − Ĝλ) less their springs.

use super::Ctx;
use super::articulated::Articulated;
use super::blocks::BMat;
use crate::emit::{Emitter, Val};

pub fn accelerations(em: &mut Emitter, ctx: &Ctx, art: &Articulated, lambda: Option<&Val>) {
    let (model, plan) = (ctx.model, ctx.plan);
    let l = &plan.layout;
    em.begin_pass(
        ("acc", "Accelerations", "accelerations"),
        "The final forward pass: U̇ from the articulated quantities and λ (Eqs. 37, 53, 57), and the loads that hold prescribed dofs.",
    );
    em.output("udot", l.speeds);
    em.output("prescribed_loads", l.prescribed.len());
    let mut wdot: Vec<Option<BMat>> = (0..model.bodies.len()).map(|_| None).collect();
    for &j in &plan.order {
        let a = art.body(j);
        let b = &model.bodies[j];
        let p = b.name.as_str();
        let slots = &l.bodies[j];
        em.comment(format!("body `{p}`"));
        let mut alpha = a.zeta.clone();
        if let (Some(c), Some(gamma)) = (plan.parent[j], &a.gamma) {
            let gt = BMat::transpose(em, gamma);
            let acc = BMat::mul(em, &gt, wdot[c].as_ref().expect("parent first"));
            let rot = em.mul(&a.s_rot, acc.get(0, 0));
            let projected = BMat::column(vec![rot, acc.get(1, 0).clone()]);
            alpha = BMat::add(em, &alpha, &projected);
        }
        // Ĝλ and 𝔾₂λ.
        let mut gl = BMat::zeros(em, &[3, 3], &[1]);
        let mut g2l = a.modal.as_ref().map(|m| em.zero(m.k.rows, 1));
        if let Some(lam) = lambda {
            for (li, g) in &a.g_hat {
                let r = &l.constraints[*li];
                let ll = em.block(lam, r.start, 0, r.len(), 1);
                let t = BMat::mul(em, g, &BMat::column(vec![ll.clone()]));
                gl = BMat::add(em, &gl, &t);
                if let (Some(m), Some(acc)) = (&a.modal, g2l.as_mut())
                    && let Some((_, g2)) = m.g2.iter().find(|(x, _)| x == li)
                {
                    let t = em.mul(g2, &ll);
                    *acc = em.add(acc, &t);
                }
            }
        }
        let mut nu = alpha.clone();
        let force = |em: &mut Emitter, nu: &BMat| -> BMat {
            let mn = BMat::mul(em, &a.m_hat, nu);
            let s = BMat::add(em, &mn, &a.x_hat);
            BMat::sub(em, &s, &gl)
        };
        if let (Some(rf), Some(ni)) = (&a.r_free, &a.nu_inv) {
            let rft = BMat::transpose(em, rf);
            let f = force(em, &alpha);
            let rf_f = BMat::mul(em, &rft, &f).flatten(em, "t");
            let rhs = match &a.tau_free {
                Some(t) => em.sub(t, &rf_f),
                None => em.neg(&rf_f),
            };
            let uf = em.mul(ni, &rhs);
            let uf = em.name(&format!("{p}_udot"), uf);
            let free: Vec<usize> = (0..b.joint.kind.dofs())
                .filter(|d| !b.joint.prescribed.contains(d))
                .collect();
            for (i, &d) in free.iter().enumerate() {
                let v = em.block(&uf, i, 0, 1, 1);
                em.write("udot", slots.joint_speeds.start + d, &v);
            }
            let ru = BMat::mul(em, rf, &BMat::column(vec![uf]));
            nu = BMat::add(em, &alpha, &ru);
        }
        for (i, pd) in l.prescribed.iter().enumerate().filter(|(_, x)| x.body == j) {
            let v = ctx.slice(em, &format!("{p}_prescribed_accel"), "prescribed", i, 1);
            em.write("udot", pd.speed, &v);
        }
        let nu = BMat::column(
            nu.b.into_iter()
                .map(|r| em.name(&format!("{p}_nu_dot"), r[0].clone()))
                .collect(),
        );
        if let Some(rp) = &a.r_prescribed {
            let rpt = BMat::transpose(em, rp);
            let f = force(em, &nu);
            let mut loads = BMat::mul(em, &rpt, &f).flatten(em, "t");
            if let Some(s) = &a.tau_prescribed_spring {
                loads = em.sub(&loads, s);
            }
            let first = l
                .prescribed
                .iter()
                .position(|x| x.body == j)
                .expect("prescribed dofs of this body");
            em.write("prescribed_loads", first, &loads);
        }
        let mut col: Vec<Val> = nu.b.iter().map(|r| r[0].clone()).collect();
        if let Some(m) = &a.modal {
            let mn = BMat::mul(em, &m.m21, &nu).flatten(em, "t");
            let s = em.add(&m.b2, &mn);
            let rhs = match &g2l {
                Some(g) => em.sub(g, &s),
                None => em.neg(&s),
            };
            let sd = em.mul(&m.k, &rhs);
            let sd = em.name(&format!("{p}_sigma_dot"), sd);
            em.write("udot", slots.modal_speeds.start, &sd);
            col.push(sd);
        }
        wdot[j] = Some(BMat::column(col));
    }
}
