//! The kinematics pass (forward, inboard to outboard): each body's frame,
//! velocity (ω, v^O, σ), coordinate rates q̇ = W(q) U (Eq. 15, with Eq. 7
//! for the modes) and the velocity-product accelerations ζ, plus the
//! kinematics of every node that loops, springs and loads use.

use super::joint::{Hinge, NodeMotion, hinge};
use super::{Ctx, konst};
use crate::emit::{Emitter, Val};
use flexloop_model::{BodyId, NodeRef};
use nalgebra::{DMatrix, Vector3};
use std::collections::BTreeMap;

/// One body's kinematics.
pub struct BodyKin {
    /// Body axes → ground.
    pub rotation: Val,
    pub origin: Val,
    /// ω^j, v^O (body axes), σ, q, q̇ of the modes.
    pub omega: Val,
    pub velocity: Val,
    pub modal: Option<Modal>,
    pub hinge: Hinge,
    /// Child axes → parent body axes (N_Q R_rel), and N_Q δ (parent axes).
    pub transfer: Val,
    pub transfer_offset: Val,
    /// δ = ω_true − ω (body axes), where Ċ = C (ω + δ)~ is the true rate of
    /// the body's rotation: below flexible nodes the efficient-variable ω
    /// (Eq. 22: ω^Q = ω + ψ q̇) is only the first-order rate of the node
    /// frame exp((ψq)~). Zero on rigid chains. Loop rows differentiate C.
    pub omega_error: Val,
}

/// A flexible body's modal state.
pub struct Modal {
    pub q: Val,
    pub sigma: Val,
    pub qdot: Val,
    /// Columns of G_q (Eq. 8): (∫φ×φ)_cᵀ q.
    pub gq: [Val; 3],
    /// G_q(q̇) ω, the rate of G_q along the motion applied to ω.
    pub g_rate: Val,
}

/// A node's frame and motion.
pub struct NodeKin {
    /// r_Q (body axes).
    pub r: Val,
    /// ψ_Q, φ_Q (3 × n) of flexible bodies.
    pub psi: Option<Val>,
    pub phi: Option<Val>,
    /// Node frame → body axes, exp((ψ_Q q)~), and its rate.
    pub local_frame: Val,
    pub local_frame_rate: Val,
    /// P_Q = I − ψ_Q E⁻¹ G_q (Eq. 23): ω^Q = P_Q ω + ψ_Q σ.
    pub p: Val,
    /// ω^Q and v^Q in body axes (Eqs. 22 and 5).
    pub omega_b: Val,
    pub velocity_b: Val,
    /// The part of ω̇^Q (body axes) free of speed derivatives: −ψ_Q E⁻¹ G_q(q̇) ω.
    pub omega_dot0_b: Val,
    /// The true angular velocity of the node frame relative to its body
    /// (node axes) minus the modelled Nᵀ ψ q̇.
    pub frame_error: Val,
    /// Ground axes: position, node frame → ground, velocity, angular velocity.
    pub position: Val,
    pub frame: Val,
    pub velocity: Val,
    pub omega: Val,
}

pub struct Kinematics {
    pub bodies: Vec<Option<BodyKin>>,
    pub nodes: BTreeMap<(Option<BodyId>, usize), NodeKin>,
}

impl Kinematics {
    pub fn body(&self, b: BodyId) -> &BodyKin {
        self.bodies[b]
            .as_ref()
            .expect("bodies are processed in plan order")
    }
    pub fn node(&self, r: NodeRef) -> &NodeKin {
        &self.nodes[&(r.body, r.node)]
    }
}

fn dm(m: &nalgebra::Matrix3xX<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(3, m.ncols(), |i, j| m[(i, j)])
}

/// ψ_Q E⁻¹ of a node, for P_Q and the velocity-product terms.
fn psi_e_inv(ctx: &Ctx, body: BodyId, node: usize) -> DMatrix<f64> {
    let b = &ctx.model.bodies[body];
    let e_inv = b.modal.modal_mass.clone().cholesky().map_or_else(
        || DMatrix::zeros(b.modal.modes(), b.modal.modes()),
        |c| c.inverse(),
    );
    dm(&b.nodes[node].psi) * e_inv
}

/// Computes (once) and stores the kinematics of node `r`.
pub fn node(em: &mut Emitter, ctx: &Ctx, kin: &mut Kinematics, r: NodeRef) {
    if kin.nodes.contains_key(&(r.body, r.node)) {
        return;
    }
    let nk = match r.body {
        None => {
            let g = &ctx.model.ground[r.node];
            let position = konst(em, &format!("ground_{}", g.name), &g.position);
            NodeKin {
                r: position.clone(),
                psi: None,
                phi: None,
                local_frame: em.identity(3),
                local_frame_rate: em.zero(3, 3),
                p: em.identity(3),
                omega_b: em.zero(3, 1),
                velocity_b: em.zero(3, 1),
                omega_dot0_b: em.zero(3, 1),
                frame_error: em.zero(3, 1),
                position,
                frame: em.identity(3),
                velocity: em.zero(3, 1),
                omega: em.zero(3, 1),
            }
        }
        Some(b) => {
            let body = &ctx.model.bodies[b];
            let nd = &body.nodes[r.node];
            let hint = format!("{}_{}", body.name, nd.name);
            let k = kin.body(b);
            let rq = konst(em, &format!("{hint}_r"), &nd.position);
            let mut omega_b = k.omega.clone();
            let wxr = em.cross(&k.omega, &rq);
            let mut velocity_b = em.add(&k.velocity, &wxr);
            let mut position_b = rq.clone();
            let (mut psi_v, mut phi_v) = (None, None);
            let (mut local_frame, mut local_frame_rate, mut p) =
                (em.identity(3), em.zero(3, 3), em.identity(3));
            let mut omega_dot0_b = em.zero(3, 1);
            let mut frame_error = em.zero(3, 1);
            if let Some(m) = &k.modal {
                let psi = em.constant(&format!("{hint}_psi"), dm(&nd.psi));
                let phi = em.constant(&format!("{hint}_phi"), dm(&nd.phi));
                // ω^Q = ω + ψ q̇ (Eq. 22); v^Q = v + ω × r + φσ (Eq. 5 at Q).
                let pq = em.mul(&psi, &m.qdot);
                omega_b = em.add(&omega_b, &pq);
                let ps = em.mul(&phi, &m.sigma);
                velocity_b = em.add(&velocity_b, &ps);
                let fq = em.mul(&phi, &m.q);
                position_b = em.add(&rq, &fq);
                if !psi.is_zero() {
                    let theta = em.mul(&psi, &m.q);
                    let theta = em.name(&format!("{hint}_tilt"), theta);
                    let f_num = flexloop_runtime::spatial::exp_rotation(&Vector3::from_column_slice(
                        theta.num.as_slice(),
                    ));
                    local_frame = em.call(
                        &format!("{hint}_frame"),
                        "exp_rotation",
                        &[&theta],
                        3,
                        3,
                        DMatrix::from_fn(3, 3, |i, j| f_num[(i, j)]),
                        45,
                        false,
                    );
                    let theta_dot = em.mul(&psi, &m.qdot);
                    let r_num = flexloop_runtime::spatial::exp_rotation_rate(
                        &Vector3::from_column_slice(theta.num.as_slice()),
                        &Vector3::from_column_slice(theta_dot.num.as_slice()),
                    );
                    local_frame_rate = em.call(
                        &format!("{hint}_frame_rate"),
                        "exp_rotation_rate",
                        &[&theta, &theta_dot],
                        3,
                        3,
                        DMatrix::from_fn(3, 3, |i, j| r_num[(i, j)]),
                        110,
                        false,
                    );
                    let w_num = flexloop_runtime::spatial::exp_rotation_body_rate(
                        &Vector3::from_column_slice(theta.num.as_slice()),
                        &Vector3::from_column_slice(theta_dot.num.as_slice()),
                    );
                    let w_true = em.call(
                        &format!("{hint}_frame_omega"),
                        "exp_rotation_body_rate",
                        &[&theta, &theta_dot],
                        3,
                        1,
                        DMatrix::from_column_slice(3, 1, w_num.as_slice()),
                        40,
                        false,
                    );
                    let nt = em.transpose(&local_frame);
                    let w_model = em.mul(&nt, &theta_dot);
                    frame_error = em.sub(&w_true, &w_model);
                    // P_Q = I − (ψ E⁻¹) G_q and −(ψ E⁻¹) G_q(q̇) ω.
                    let pe = em.constant(&format!("{hint}_psi_e_inv"), psi_e_inv(ctx, b, r.node));
                    let g = em.hstack(&format!("{hint}_gq"), &m.gq);
                    let peg = em.mul(&pe, &g);
                    let i3 = em.identity(3);
                    p = em.sub(&i3, &peg);
                    p = em.name(&format!("{hint}_p"), p);
                    let w0 = em.mul(&pe, &m.g_rate);
                    omega_dot0_b = em.neg(&w0);
                }
                psi_v = Some(psi);
                phi_v = Some(phi);
            }
            let omega_b = em.name(&format!("{hint}_omega_b"), omega_b);
            let velocity_b = em.name(&format!("{hint}_velocity_b"), velocity_b);
            let cp = em.mul(&k.rotation, &position_b);
            let position = em.add(&k.origin, &cp);
            let position = em.name(&format!("{hint}_position"), position);
            let frame = em.mul(&k.rotation, &local_frame);
            let velocity = em.mul(&k.rotation, &velocity_b);
            let omega = em.mul(&k.rotation, &omega_b);
            NodeKin {
                r: rq,
                psi: psi_v,
                phi: phi_v,
                local_frame,
                local_frame_rate,
                p,
                omega_b,
                velocity_b,
                omega_dot0_b,
                frame_error,
                position,
                frame,
                velocity,
                omega,
            }
        }
    };
    kin.nodes.insert((r.body, r.node), nk);
}

/// The kinematics pass; its output vector `qdot` is q̇ = W(q) U.
pub fn kinematics(em: &mut Emitter, ctx: &Ctx) -> Kinematics {
    let (model, plan) = (ctx.model, ctx.plan);
    em.begin_pass(
        ("kin", "Kinematics", "kinematics"),
        "The forward kinematics pass: orientations, velocities, coordinate rates q̇ = W U (Eq. 7) and velocity-product accelerations ζ (Eqs. 7, 15, 22–23, 30–35).",
    );
    em.output("qdot", plan.layout.coordinates);
    let mut kin = Kinematics {
        bodies: (0..model.bodies.len()).map(|_| None).collect(),
        nodes: BTreeMap::new(),
    };
    for &j in &plan.order {
        let b = &model.bodies[j];
        let slots = &plan.layout.bodies[j];
        let p = b.name.clone();
        em.comment(format!(
            "body `{}`: {} joint `{}` from `{}`{}",
            b.name,
            b.joint.kind.name(),
            b.joint.name,
            model.node_label(b.joint.parent),
            if b.is_flexible() {
                format!(", {} modes", b.modal.modes())
            } else {
                String::new()
            }
        ));
        node(em, ctx, &mut kin, b.joint.parent);
        let parent = kin.node(b.joint.parent);
        // The parent node's motion in node axes, and its rates with all
        // speed derivatives zero (the velocity-product part).
        let nt = em.transpose(&parent.local_frame);
        let omega_n = em.mul(&nt, &parent.omega_b);
        let velocity_n = em.mul(&nt, &parent.velocity_b);
        let ndt = em.transpose(&parent.local_frame_rate);
        let a = em.mul(&nt, &parent.omega_dot0_b);
        let bb = em.mul(&ndt, &parent.omega_b);
        let omega_dot0 = em.add(&a, &bb);
        let velocity_dot0 = em.mul(&ndt, &parent.velocity_b);
        let (frame, position, local_frame) = (
            parent.frame.clone(),
            parent.position.clone(),
            parent.local_frame.clone(),
        );
        // δ of the node frame (node axes): Nᵀ δ_parent + (ω_N − Nᵀ ψ q̇).
        let parent_error = match b.joint.parent.body {
            Some(c) => kin.body(c).omega_error.clone(),
            None => em.zero(3, 1),
        };
        let ne = em.mul(&nt, &parent_error);
        let node_error = em.add(&ne, &parent.frame_error);
        let h = hinge(
            em,
            ctx,
            j,
            &NodeMotion {
                omega: &omega_n,
                velocity: &velocity_n,
                omega_dot0: &omega_dot0,
                velocity_dot0: &velocity_dot0,
            },
        );
        let rotation = em.mul(&frame, &h.rel);
        let rotation = em.name(&format!("{p}_rotation"), rotation);
        let off = em.mul(&frame, &h.offset);
        let origin = em.add(&position, &off);
        let origin = em.name(&format!("{p}_origin"), origin);
        let transfer = em.mul(&local_frame, &h.rel);
        let transfer_offset = em.mul(&local_frame, &h.offset);
        let omega = em.name(&format!("{p}_omega"), h.omega.clone());
        let velocity = em.name(&format!("{p}_velocity"), h.velocity.clone());
        if let Some(r) = &h.coordinate_rates {
            em.write("qdot", slots.joint_coordinates.start, r);
        }
        let modal = (b.modal.modes() > 0).then(|| {
            let n = b.modal.modes();
            let q = ctx.slice(em, &format!("{p}_q"), "q", slots.modal_coordinates.start, n);
            let sigma = ctx.slice(em, &format!("{p}_sigma"), "u", slots.modal_speeds.start, n);
            let x: Vec<Val> = (0..3)
                .map(|c| em.constant(&format!("{p}_cross_{c}"), b.modal.phi_cross_phi[c].transpose()))
                .collect();
            let gq: Vec<Val> = x.iter().map(|xc| em.mul(xc, &q)).collect();
            // q̇ = σ − E⁻¹ G_q ω (Eq. 7), G_q ω = Σ_c (X_cᵀ q) ω_c.
            let gw = gq_times(em, &gq, &omega);
            let e_inv = b
                .modal
                .modal_mass
                .clone()
                .cholesky()
                .map_or_else(|| DMatrix::zeros(n, n), |c| c.inverse());
            let ei = em.constant(&format!("{p}_e_inv"), e_inv);
            let corr = em.mul(&ei, &gw);
            let qdot = em.sub(&sigma, &corr);
            let qdot = em.name(&format!("{p}_qdot"), qdot);
            em.write("qdot", slots.modal_coordinates.start, &qdot);
            let gd: Vec<Val> = x.iter().map(|xc| em.mul(xc, &qdot)).collect();
            let g_rate = gq_times(em, &gd, &omega);
            let g_rate = em.name(&format!("{p}_g_rate"), g_rate);
            let gq: [Val; 3] = [gq[0].clone(), gq[1].clone(), gq[2].clone()];
            Modal {
                q,
                sigma,
                qdot,
                gq,
                g_rate,
            }
        });
        let relt = em.transpose(&h.rel);
        let omega_error = em.mul(&relt, &node_error);
        let omega_error = em.name(&format!("{p}_omega_error"), omega_error);
        kin.bodies[j] = Some(BodyKin {
            rotation,
            origin,
            omega,
            velocity,
            modal,
            hinge: h,
            transfer,
            transfer_offset,
            omega_error,
        });
    }
    // Nodes used by loops, springs and loads.
    let refs: Vec<NodeRef> = model
        .loops
        .iter()
        .flat_map(|l| [l.a, l.b])
        .chain(model.springs.iter().flat_map(|s| [s.a, s.b]))
        .chain(model.loads.iter().map(|l| l.node))
        .collect();
    if !refs.is_empty() {
        em.comment("nodes of loops, springs and loads");
    }
    for r in refs {
        node(em, ctx, &mut kin, r);
    }
    kin
}

/// Σ_c g_c ω_c for the three columns g_c of G_q and the 3-vector ω.
pub fn gq_times(em: &mut Emitter, g: &[Val], omega: &Val) -> Val {
    let mut acc = em.zero(g[0].rows, 1);
    for (c, gc) in g.iter().enumerate() {
        let w = em.block(omega, c, 0, 1, 1);
        let t = em.mul(gc, &w);
        acc = em.add(&acc, &t);
    }
    acc
}
