//! Exact floating-frame kinematics (paper Eq. 1) of a flexible body, in
//! the efficient speeds w = (ω, v^O, σ) of Eq. 7.
//!
//! The paper's Eq. 5 takes the velocity field v^O + ω × r + φσ, which
//! equals Eq. 1 only when ω × φq lies in the span of the modes. Written
//! exactly, v^P = v^O + ω × s + φq̇ with s = r + φq and q̇ = σ − E⁻¹G_q ω,
//! i.e. w' = (ω, v^O, q̇) = T w. In the customary speeds w' the body's
//! mass matrix M'(q) and velocity products g'(w') are those of any
//! floating-frame model; in w they are M = TᵀM'T and Tᵀ(M'Ṫw + g'). The
//! σ rows and columns of M stay the constant ones of Eqs. 12–13
//! (∫s̃φ − G_qᵀ = ∫r̃φ: the projection of Eq. 6 is mass-orthogonal to the
//! modes; with geometric stiffness the v–σ block becomes Φ_eff, below);
//! the rotation–rotation and rotation–translation blocks depend on q,
//! through the deformed moments S(q) = S + Φq and
//! I(q) = I_O + tr(D) 1 − D, D = ∫ssᵀ dm − ∫rrᵀ dm = Σ_k q_k(F⁰_kᵀ + F_k),
//! F_k = ∫φ_k sᵀ dm = ∫φ_k rᵀ dm + Σ_i q_i ∫φ_k φ_iᵀ dm.
//!
//! On beams the deformed position also carries the axial shortening
//! −½ qᵀP(x)q e of bending (model::modal::Shortening), to second order in
//! the kinetic and potential energy: S(q) += −½ Σ_b qᵀU_b q e_b, F_k +=
//! −Σ_b (L_b q)_k e_b e_bᵀ, and the rate map ∂S/∂q = Φ_eff = Φ − Σ_b e_b
//! (U_b q)ᵀ takes Φ's place in the v–σ blocks: the geometric stiffness of
//! centrifugal, gravity and base-acceleration loads along the beams.

use super::Ctx;
use super::kinematics::{Kinematics, Modal, e_inverse, gq_times};
use crate::ir::Mat;
use flexloop_model::BodyId;
use flexloop_model::modal::body_mass_matrix;
use nalgebra::Matrix3;

/// The q-dependent moments of one body on exact kinematics.
pub struct Deformed {
    /// S(q) = S + Φq (− ½ Σ_b qᵀU_b q e_b).
    pub first_moment: Mat,
    /// Φ_eff = ∂S/∂q (3 × n).
    pub phi_eff: Mat,
    /// −Σ_b e_b q̇ᵀU_b q̇: the rate of Φ_eff applied to q̇.
    pub phi_rate: Mat,
    /// F_k = ∫φ_k sᵀ dm.
    pub f: Vec<Mat>,
    /// I(q), about O.
    pub inertia: Mat,
    /// G_q (n × 3) and E⁻¹G_q.
    pub g: Mat,
    pub eg: Mat,
}

/// The deformed moments of body `j`, `None` on the paper's kinematics.
pub fn deformed(ctx: &Ctx, j: BodyId, m: &Modal) -> Option<Deformed> {
    let b = &ctx.model.bodies[j];
    let d = &b.modal;
    let pp = d.phi_phi.as_ref().filter(|_| b.exact_kinematics())?;
    let n = d.modes();
    let p = b.name.as_str();
    let mut first_moment = Mat::konst(&b.mass.first_moment()) + Mat::konst(&d.phi) * &m.q;
    let mut phi_eff = Mat::konst(&d.phi);
    let mut phi_rate = Mat::zeros(3, 1);
    let mut lq = Vec::new();
    for sh in d.shortening.iter().filter(|_| b.shortening()) {
        let e = Mat::konst(&sh.axis);
        let uq = Mat::konst(&sh.uniform) * &m.q;
        first_moment -= &e * &(uq.dot(&m.q) * 0.5);
        phi_eff -= &e * uq.t();
        phi_rate -= &e * &(Mat::konst(&sh.uniform) * &m.qdot).dot(&m.qdot);
        lq.push((
            Mat::konst(&(sh.axis * sh.axis.transpose())),
            Mat::konst(&sh.linear) * &m.q,
        ));
    }
    let first_moment = first_moment.name(p, "first_moment", "Eq. 1");
    let phi_eff = phi_eff.name(p, "phi_eff", "shortening");
    let mut dm = Mat::zeros(3, 3);
    let mut f = Vec::with_capacity(n);
    for k in 0..n {
        let f0 = Mat::konst(&d.phi_r[k]);
        let mut fk = f0.clone();
        for (i, c) in pp[k * n..(k + 1) * n].iter().enumerate() {
            if *c != Matrix3::zeros() {
                fk += Mat::konst(c) * &m.q.el(i);
            }
        }
        for (eet, l) in &lq {
            fk -= eet * &l.el(k);
        }
        let fk = fk.name(p, &format!("f{k}"), "Eq. 1");
        dm += (f0.t() + &fk) * &m.q.el(k);
        f.push(fk);
    }
    let dm = dm.upper_mirrored();
    let trace = dm.entry(0, 0) + dm.entry(1, 1) + dm.entry(2, 2);
    let inertia = (Mat::konst(&b.mass.inertia_origin) + Mat::identity(3) * &trace - dm)
        .upper_mirrored()
        .name(p, "inertia", "Eq. 1");
    let g = Mat::hstack(&[&m.gq[0], &m.gq[1], &m.gq[2]]);
    let eg = (Mat::konst(&e_inverse(ctx, j)) * &g).name(p, "eg", "Eq. 7");
    Some(Deformed {
        first_moment,
        phi_eff,
        phi_rate,
        f,
        inertia,
        g,
        eg,
    })
}

/// The body mass matrix in w: constant (Eqs. 12–13) on the paper's
/// kinematics (Tᵀ of it T in the customary speeds, [`super::customary`]),
/// M' in the customary speeds on exact kinematics; on exact ones in w M_ωω = I(q) − AE⁻¹G_q − (AE⁻¹G_q)ᵀ −
/// G_qᵀE⁻¹G_q, M_ωv = S̃(q) − G_qᵀE⁻¹Φ_effᵀ and M_vσ = Φ_eff, A = ∫r̃φ dm.
pub fn mass_matrix(ctx: &Ctx, kin: &Kinematics, j: BodyId) -> Mat {
    let b = &ctx.model.bodies[j];
    let mut mb = Mat::konst(&body_mass_matrix(&b.mass, &b.modal));
    let Some(x) = kin.body(j).modal.as_ref().and_then(|m| deformed(ctx, j, m)) else {
        return match super::customary::shear(ctx, kin, j) {
            Some(t) => t.mass_matrix(&mb),
            None => mb,
        };
    };
    let p = b.name.as_str();
    let a = Mat::konst(&b.modal.r_cross_phi);
    if ctx.customary() {
        // M' of w' = (ω, v^O, q̇): I(q), S̃(q), ∫s̃φ = A + G_qᵀ, Φ_eff, E.
        let rq = (&a + x.g.t()).name(p, "m_rq", "Eq. 1");
        for (r, c, blk) in [
            (0, 0, &x.inertia),
            (0, 3, &x.first_moment.skew()),
            (0, 6, &rq),
            (3, 6, &x.phi_eff),
        ] {
            mb.set_block(r, c, blk);
            mb.set_block(c, r, &blk.t());
        }
        return mb;
    }
    let aeg = &a * &x.eg;
    let rot = (&x.inertia - &aeg - aeg.t() - x.g.t() * &x.eg)
        .upper_mirrored()
        .name(p, "m_rot", "Eqs. 1, 12");
    let rv = (x.first_moment.skew() - x.eg.t() * x.phi_eff.t()).name(p, "m_rv", "Eqs. 1, 12");
    mb.set_block(0, 0, &rot);
    mb.set_block(0, 3, &rv);
    mb.set_block(3, 0, &rv.t());
    mb.set_block(3, 6, &x.phi_eff);
    mb.set_block(6, 3, &x.phi_eff.t());
    mb
}

/// g_w − f_w of an exact body, the bias of the articulated pass before node
/// loads: Tᵀ(M'Ṫw + g'(w') − f') (g'(w') − f' in the customary speeds), with f' = (S(q) × g_b, m g_b, Φ_effᵀg_b − y)
/// gravity, elasticity and damping (y = Kq + Cq̇, Eq. 16) and
/// - g'_rot = S × (ω × v) + ω × Iω + 2Σ_k q̇_k [ω tr F_k − F_k ω],
/// - g'_lin = ω × (m v + ω × S + 2Φ_eff q̇) − Σ_b e_b q̇ᵀU_b q̇,
/// - g'_k = Φ_eff,k·(ω × v) + ωᵀF_kω − |ω|² tr F_k + 2ω·Σ_i q̇_i ∫φ_i × φ_k dm,
///
/// (d/dt of s in the body adds one ω × ṡ to the acceleration),
/// M'Ṫw = ((A + G_qᵀ)δ, Φ_eff δ, −G_q(q̇)ω) with δ = −E⁻¹G_q(q̇)ω, and
/// Tᵀ(x_r, x_l, x_σ) = (x_r − G_qᵀE⁻¹x_σ, x_l, x_σ).
pub fn bias(ctx: &Ctx, kin: &Kinematics, j: BodyId, gravity: Option<&Mat>) -> Option<Mat> {
    let b = &ctx.model.bodies[j];
    let k = kin.body(j);
    let m = k.modal.as_ref()?;
    let x = deformed(ctx, j, m)?;
    let d = &b.modal;
    let n = d.modes();
    let p = b.name.as_str();
    let (w, v) = (&k.omega, &k.velocity);
    let nu = &m.qdot;
    let two = Mat::scalar(2.0);
    let s = &x.first_moment;
    let phi = &x.phi_eff;
    let mass = Mat::scalar(b.mass.mass);
    let ei = Mat::konst(&e_inverse(ctx, j));
    // M'Ṫw and Tᵀ belong to the efficient speeds only.
    let efficient = !ctx.customary();
    let delta = efficient.then(|| -(&ei * &m.g_rate));
    let wv = w.cross(v);
    let traces: Vec<Mat> =
        x.f.iter()
            .map(|f| f.entry(0, 0) + f.entry(1, 1) + f.entry(2, 2))
            .collect();
    let mut swirl = Mat::zeros(3, 1);
    let mut quad = Vec::with_capacity(n);
    let w2 = w.dot(w);
    for (c, f) in x.f.iter().enumerate() {
        let fw = f * w;
        swirl += (w * &traces[c] - &fw) * &nu.el(c);
        quad.push(w.dot(&fw) - &w2 * &traces[c]);
    }
    let mut rot = s.cross(&wv) + w.cross(&(&x.inertia * w)) + swirl * &two;
    let mut lin = w.cross(&(v * &mass + w.cross(s) + phi * nu * &two));
    if let Some(delta) = &delta {
        rot += (Mat::konst(&d.r_cross_phi) + x.g.t()) * delta;
        lin += phi * delta;
    }
    lin += &x.phi_rate;
    let xs: Vec<Mat> = (0..3)
        .map(|c| Mat::konst(&d.phi_cross_phi[c].transpose()) * nu)
        .collect();
    let y = (Mat::konst(&d.stiffness) * &m.q + Mat::konst(&d.damping) * nu).name(p, "elastic", "Eq. 16");
    let mut modal = phi.t() * &wv + Mat::vstack(&quad.iter().collect::<Vec<_>>()) + gq_times(&xs, w) * &two;
    if efficient {
        modal -= &m.g_rate;
    }
    modal += &y;
    if let Some(gb) = gravity {
        rot -= s.cross(gb);
        lin -= gb * &mass;
        modal -= phi.t() * gb;
    }
    let modal = modal.name(p, "bias_modes", "Eqs. 1, 9");
    if efficient {
        let em = &ei * &modal;
        let gt: Vec<Mat> = m.gq.iter().map(|g| g.dot(&em)).collect();
        rot -= Mat::vstack(&gt.iter().collect::<Vec<_>>());
    }
    Some(Mat::vstack(&[&rot, &lin, &modal]))
}
