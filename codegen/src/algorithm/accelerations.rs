//! The final forward pass (inboard to outboard, paper Eqs. 94–114,
//! A10–A25 with λ known): α̂ = S Γᵀ ẇ_parent + ζ', the free speeds
//! u̇_f = ν⁻¹(τ_f − R_fᵀ(M̂ α̂ + x̂ − Ĝλ)) (Eq. 57), ν̇ = α̂ + R_f u̇_f (Eq. 37),
//! σ̇ = 𝕄₂₂⁻¹(𝔾₂λ − b₂ − 𝕄₂₁ν̇) (Eq. 53), and the loads that hold the
//! prescribed dofs, R_pᵀ(M̂ν̇ + x̂ − Ĝλ) less their springs.

use super::Ctx;
use super::articulated::Articulated;
use super::loop_forces::project;
use crate::ir::{Field, Id, Mat, Pass, region};

/// U̇ and the prescribed-dof loads.
pub struct Accelerations {
    pub udot: Mat,
    pub prescribed_loads: Mat,
    /// Each body's ẇ = (ν̇, σ̇) (empty in the standard formulation).
    pub wdot: Vec<Option<Mat>>,
}

/// Σ_l X_l λ_l over the loops of `x` (rows of λ per loop).
fn times_lambda(ctx: &Ctx, x: &[(usize, Mat)], lambda: Option<&Mat>, rows: usize) -> Mat {
    let mut acc = Mat::zeros(rows, 1);
    if let Some(lam) = lambda {
        for (l, xl) in x {
            let r = &ctx.plan.layout.constraints[*l];
            acc += xl * &lam.rows_at(r.start, r.len());
        }
    }
    acc
}

pub fn accelerations(ctx: &Ctx, art: &Articulated, lambda: Option<&Mat>) -> Accelerations {
    let (model, plan) = (ctx.model, ctx.plan);
    let l = &plan.layout;
    let mut udot = vec![Id::ZERO; l.speeds];
    let mut loads = vec![Id::ZERO; l.prescribed.len()];
    let mut wdot: Vec<Option<Mat>> = (0..model.bodies.len()).map(|_| None).collect();
    for &j in &plan.order {
        let a = art.body(j);
        let b = &model.bodies[j];
        let p = b.name.as_str();
        let slots = &l.bodies[j];
        region(
            Pass::Accelerations,
            p,
            "U̇ and prescribed-dof loads (Eqs. 37, 53, 57)",
        );
        let mut alpha = a.zeta.clone();
        if let (Some(c), Some(gamma)) = (plan.parent[j], &a.gamma) {
            alpha += project(&gamma.apply_t(wdot[c].as_ref().expect("parent first")), &a.s_rot);
        }
        let alpha = alpha.name(p, "alpha", "Eq. 37");
        let gl = times_lambda(ctx, &a.g_hat, lambda, 6);
        let mut nu = alpha.clone();
        if let Some(ja) = &a.joint {
            let gp = times_lambda(ctx, &ja.g, lambda, ja.r_free.cols());
            let uf = ja.schur.back(&(gp - &ja.x), &alpha).name(p, "udot", "Eq. 57");
            let free = (0..b.joint.kind.dofs()).filter(|d| !b.joint.prescribed.contains(d));
            for (i, d) in free.enumerate() {
                udot[slots.joint_speeds.start + d] = uf.at(i);
            }
            nu = &alpha + &ja.r_free * &uf;
        }
        for (i, pd) in l.prescribed.iter().enumerate().filter(|(_, x)| x.body == j) {
            udot[pd.speed] = Mat::input(Field::Prescribed, i, 1).s();
        }
        let nu = nu.name(p, "nu_dot", "Eq. 37");
        if let Some(rp) = &a.r_prescribed {
            let force = &a.m_hat * &nu + &a.x_hat - &gl;
            let mut held = rp.t() * force;
            if let Some(s) = &a.tau_prescribed_spring {
                held -= s;
            }
            let held = held.name(p, "prescribed_load", "Fig. 6");
            let first = l
                .prescribed
                .iter()
                .position(|x| x.body == j)
                .expect("prescribed dofs of this body");
            loads[first..first + held.rows()].copy_from_slice(held.ids());
        }
        let w = match &a.modal {
            Some(md) => {
                let g2 = times_lambda(ctx, &md.g2, lambda, md.b2.rows());
                let sd = md.schur.back(&(g2 - &md.b2), &nu).name(p, "sigma_dot", "Eq. 53");
                udot[slots.modal_speeds.clone()].copy_from_slice(sd.ids());
                Mat::vstack(&[&nu, &sd])
            }
            None => nu,
        };
        wdot[j] = Some(w);
    }
    Accelerations {
        udot: Mat::from_ids(l.speeds, 1, udot),
        prescribed_loads: Mat::from_ids(l.prescribed.len(), 1, loads),
        wdot,
    }
}
