//! Single-body terms (paper Sec. II) in the body's own speeds (ω, v^O, σ):
//! the velocity-product inertia terms and the applied forces, and the map
//! of a node load into them (Z_Q and Φ_Qᵀ of Eqs. 24–25).

use super::blocks::BMat;
use super::kinematics::{Kinematics, NodeKin, gq_times};
use super::{Ctx, konst};
use crate::emit::{Emitter, Failure, Val};
use flexloop_model::topology::InputSource;
use flexloop_model::{BodyId, LoadFrame};
use nalgebra::DMatrix;

/// The block partition of a body's speeds: rotation, translation, modes.
pub fn parts(ctx: &Ctx, b: BodyId) -> Vec<usize> {
    let n = ctx.model.bodies[b].modal.modes();
    if n > 0 { vec![3, 3, n] } else { vec![3, 3] }
}

/// [Z_Q; Φ_Qᵀ]: a load (T, F) at node Q in body axes → generalized force,
/// [P_Qᵀ T + r_Q × F; F; ψ_Qᵀ T + φ_Qᵀ F] (Eqs. 24–25).
pub fn node_map(em: &mut Emitter, node: &NodeKin) -> BMat {
    let pt = em.transpose(&node.p);
    let rs = em.skew(&node.r);
    let (z, i) = (em.zero(3, 3), em.identity(3));
    let mut rows = vec![vec![pt, rs], vec![z, i]];
    if let (Some(psi), Some(phi)) = (&node.psi, &node.phi) {
        let a = em.transpose(psi);
        let b = em.transpose(phi);
        rows.push(vec![a, b]);
    }
    BMat::new(rows)
}

/// A load at a node, in its body's axes.
pub struct NodeLoad {
    pub body: BodyId,
    pub node: usize,
    pub torque: Val,
    pub force: Val,
}

/// External node loads (inputs) and point-to-point springs, as loads at nodes.
pub fn node_loads(em: &mut Emitter, ctx: &Ctx, kin: &Kinematics) -> Vec<NodeLoad> {
    let model = ctx.model;
    let mut out = Vec::new();
    for (l, load) in model.loads.iter().enumerate() {
        let b = load.node.body.expect("loads act on bodies");
        let mut comps = [None, None];
        for input in &ctx.plan.layout.inputs {
            if let InputSource::Load { load: li, component } = input.source
                && li == l
                && component % 3 == 0
            {
                comps[component / 3] = Some(ctx.slice(
                    em,
                    &format!("{}_{}", load.name, if component < 3 { "force" } else { "torque" }),
                    "inputs",
                    input.index,
                    3,
                ));
            }
        }
        let rt = em.transpose(&kin.body(b).rotation);
        let to_body = |em: &mut Emitter, v: Option<Val>| -> Val {
            match v {
                None => em.zero(3, 1),
                Some(v) if load.frame == LoadFrame::Ground => em.mul(&rt, &v),
                Some(v) => v,
            }
        };
        let force = to_body(em, comps[0].take());
        let torque = to_body(em, comps[1].take());
        out.push(NodeLoad {
            body: b,
            node: load.node.node,
            torque,
            force,
        });
    }
    for s in &model.springs {
        em.comment(format!("spring `{}`", s.name));
        let (a, b) = (kin.node(s.a), kin.node(s.b));
        let d = em.sub(&b.position, &a.position);
        let len2 = em.dot(&d, &d);
        let len = em.scalar_fn(&format!("{}_length", s.name), "sqrt", &len2, f64::sqrt);
        let inv = em.reciprocal_positive(
            &format!("{}_inverse_length", s.name),
            &len,
            Failure::DegenerateSpring,
        );
        let e = em.mul(&d, &inv);
        let dv = em.sub(&b.velocity, &a.velocity);
        let rate = em.dot(&e, &dv);
        // Tension k(ℓ − ℓ₀) + cℓ̇ pulls b towards a.
        let l0 = em.scalar(s.rest_length);
        let stretch = em.sub(&len, &l0);
        let k = em.scalar(s.stiffness);
        let c = em.scalar(s.damping);
        let t1 = em.mul(&stretch, &k);
        let t2 = em.mul(&rate, &c);
        let tension = em.add(&t1, &t2);
        let tension = em.name(&format!("{}_tension", s.name), tension);
        let pull = em.mul(&e, &tension);
        for (end, sign) in [(s.b, -1.0), (s.a, 1.0)] {
            if let Some(body) = end.body {
                let rt = em.transpose(&kin.body(body).rotation);
                let f = em.mul(&rt, &pull);
                let f = if sign < 0.0 { em.neg(&f) } else { f };
                out.push(NodeLoad {
                    body,
                    node: end.node,
                    torque: em.zero(3, 1),
                    force: f,
                });
            }
        }
    }
    out
}

/// g(w) − f: the velocity-product inertia terms of Eq. 9 minus gravity,
/// elastic and damping forces (Eqs. 16–20) and node loads, as a block
/// column [rotation; translation; modes] in the body's speeds.
pub fn bias(em: &mut Emitter, ctx: &Ctx, kin: &Kinematics, j: BodyId, loads: &[NodeLoad]) -> BMat {
    let body = &ctx.model.bodies[j];
    let k = kin.body(j);
    let p = body.name.as_str();
    let mp = &body.mass;
    let s = konst(em, &format!("{p}_first_moment"), &mp.first_moment());
    let io = konst(em, &format!("{p}_inertia_origin"), &mp.inertia_origin);
    let mass = em.scalar(mp.mass);
    let (w, v) = (&k.omega, &k.velocity);
    // Rotation: ω(S·v) − v(S·ω) + ω × I_O ω (+ modal terms below).
    let sv = em.dot(&s, v);
    let sw = em.dot(&s, w);
    let a = em.mul(w, &sv);
    let b = em.mul(v, &sw);
    let iw = em.mul(&io, w);
    let gyro = em.cross(w, &iw);
    let rot = em.sub(&a, &b);
    let mut rot = em.add(&rot, &gyro);
    // Translation: ω × (m v + ω × S + Φσ).
    let mv = em.mul(v, &mass);
    let ws = em.cross(w, &s);
    let mut lin = em.add(&mv, &ws);
    let mut modal = None;
    if let Some(m) = &k.modal {
        let d = &body.modal;
        let n = d.modes();
        let phi = em.constant(
            &format!("{p}_phi_dm"),
            DMatrix::from_fn(3, n, |i, c| d.phi[(i, c)]),
        );
        let ps = em.mul(&phi, &m.sigma);
        lin = em.add(&lin, &ps);
        // Modes, term by term: Φ_k·(ω × v) + ωᵀ(∫φ_k rᵀ)ω − |ω|² ∫r·φ_k + ω·Σ_i σ_i ∫φ_i × φ_k,
        // and on the rotation: Σ_k σ_k [ω ∫r·φ_k − (∫φ_k rᵀ) ω].
        let wxv = em.cross(w, v);
        let phit = em.transpose(&phi);
        let mut e = em.mul(&phit, &wxv);
        let rphi = em.constant(
            &format!("{p}_r_dot_phi"),
            DMatrix::from_fn(n, 1, |c, _| d.r_dot_phi(c)),
        );
        let ww = em.dot(w, w);
        let t = em.mul(&rphi, &ww);
        e = em.sub(&e, &t);
        let rs = em.dot(&rphi, &m.sigma);
        let t = em.mul(w, &rs);
        rot = em.add(&rot, &t);
        let mut quad = Vec::with_capacity(n);
        for c in 0..n {
            let ak = konst(em, &format!("{p}_phi_r_{c}"), &d.phi_r[c]);
            let akw = em.mul(&ak, w);
            quad.push(em.dot(w, &akw));
            let sk = em.block(&m.sigma, c, 0, 1, 1);
            let t = em.mul(&akw, &sk);
            rot = em.sub(&rot, &t);
        }
        let quad = em.vstack(&format!("{p}_quadratic"), &quad);
        e = em.add(&e, &quad);
        let xs: Vec<Val> = (0..3)
            .map(|c| {
                let x = em.constant(&format!("{p}_cross_{c}"), d.phi_cross_phi[c].transpose());
                em.mul(&x, &m.sigma)
            })
            .collect();
        let t = gq_times(em, &xs, w);
        e = em.add(&e, &t);
        // Elasticity and damping: generalized force [Gᵀ E⁻¹ y; 0; −y], y = Kq + Cq̇.
        let kk = em.constant(&format!("{p}_stiffness"), d.stiffness.clone());
        let cc = em.constant(&format!("{p}_damping"), d.damping.clone());
        let kq = em.mul(&kk, &m.q);
        let cq = em.mul(&cc, &m.qdot);
        let y = em.add(&kq, &cq);
        let y = em.name(&format!("{p}_elastic"), y);
        let e_inv = d
            .modal_mass
            .clone()
            .cholesky()
            .map_or_else(|| DMatrix::zeros(n, n), |c| c.inverse());
        let ei = em.constant(&format!("{p}_e_inv"), e_inv);
        let ey = em.mul(&ei, &y);
        let gty: Vec<Val> = m.gq.iter().map(|g| em.dot(g, &ey)).collect();
        let gty = em.vstack(&format!("{p}_elastic_moment"), &gty);
        rot = em.sub(&rot, &gty);
        e = em.add(&e, &y);
        modal = Some(e);
    }
    let mut lin = em.cross(w, &lin);
    // Gravity: ∫Bᵀg dm = (S × g_b, m g_b, Φᵀ g_b), g_b = Cᵀ g.
    let g = konst(em, "gravity", &ctx.model.gravity);
    if !g.is_zero() {
        let rt = em.transpose(&k.rotation);
        let gb = em.mul(&rt, &g);
        let sg = em.cross(&s, &gb);
        rot = em.sub(&rot, &sg);
        let mg = em.mul(&gb, &mass);
        lin = em.sub(&lin, &mg);
        if let Some(e) = modal.take() {
            let d = &body.modal;
            let phit = em.constant(
                &format!("{p}_phi_dm_t"),
                DMatrix::from_fn(d.modes(), 3, |c, i| d.phi[(i, c)]),
            );
            let pg = em.mul(&phit, &gb);
            modal = Some(em.sub(&e, &pg));
        }
    }
    let mut col = vec![rot, lin];
    col.extend(modal);
    let mut out = BMat::column(col);
    for l in loads.iter().filter(|l| l.body == j) {
        let map = node_map(
            em,
            kin.node(flexloop_model::NodeRef {
                body: Some(j),
                node: l.node,
            }),
        );
        let tf = BMat::column(vec![l.torque.clone(), l.force.clone()]);
        let generalized = BMat::mul(em, &map, &tf);
        out = BMat::sub(em, &out, &generalized);
    }
    out
}
