//! The kinematics pass (forward, inboard to outboard): each body's frame,
//! velocity (ω, v^O, σ), coordinate rates q̇ = W(q) U (Eq. 15, with Eq. 7
//! for the modes) and the velocity-product accelerations ζ, plus the
//! kinematics of every node that loops, springs and loads use.

use super::joint::{Hinge, NodeMotion, hinge};
use super::{Ctx, rotation};
use crate::ir::{Field, Id, Mat, Pass, region};
use flexloop_model::{BodyId, NodeRef};
use nalgebra::DMatrix;
use std::collections::BTreeMap;

/// One body's kinematics.
pub struct BodyKin {
    /// Body axes → ground.
    pub rotation: Mat,
    pub origin: Mat,
    /// ω^j, v^O (body axes).
    pub omega: Mat,
    pub velocity: Mat,
    pub modal: Option<Modal>,
    pub hinge: Hinge,
    /// Child axes → parent body axes (N_Q R_rel), and N_Q δ (parent axes).
    pub transfer: Mat,
    pub transfer_offset: Mat,
    /// δ = ω_true − ω (body axes), where Ċ = C (ω + δ)~ is the true rate of
    /// the body's rotation: below flexible nodes the efficient-variable ω
    /// (Eq. 22: ω^Q = ω + ψ q̇) is only the first-order rate of the node
    /// frame exp((ψq)~). Zero on rigid chains. Loop rows differentiate C.
    pub omega_error: Mat,
}

/// A flexible body's modal state.
pub struct Modal {
    pub q: Mat,
    /// The body's modal speeds: σ (efficient) or q̇ (customary).
    pub speeds: Mat,
    pub sigma: Mat,
    pub qdot: Mat,
    /// Columns of G_q (Eq. 8): (∫φ×φ)_cᵀ q.
    pub gq: [Mat; 3],
    /// G_q(q̇) ω, the rate of G_q along the motion applied to ω.
    pub g_rate: Mat,
}

/// A node's frame and motion.
pub struct NodeKin {
    /// X_Q of v^Q = v + X_Q ω + φ_Q σ (body axes): −s̃_Q − φ_Q E⁻¹ G_q with
    /// s_Q = r_Q + φ_Q q on exact kinematics (Eq. 1 at Q with Eq. 7), −r̃_Q
    /// on the paper's (Eq. 5); the translation block of Z_Q (Eq. 24) is X_Qᵀ.
    pub lever: Mat,
    /// ψ_Q, φ_Q (3 × n) of flexible bodies.
    pub psi: Option<Mat>,
    pub phi: Option<Mat>,
    /// Node frame → body axes, exp((ψ_Q q)~), and its rate.
    pub local_frame: Mat,
    pub local_frame_rate: Mat,
    /// P_Q = I − ψ_Q E⁻¹ G_q (Eq. 23): ω^Q = P_Q ω + ψ_Q σ.
    pub p: Mat,
    /// ω^Q and v^Q in body axes (Eqs. 22 and 5).
    pub omega_b: Mat,
    pub velocity_b: Mat,
    /// The parts of ω̇^Q and v̇^Q (body axes) free of speed derivatives and
    /// of the body's rotation: Ṗ_Q ω = −ψ_Q E⁻¹ G_q(q̇) ω and Ẋ_Q ω.
    pub omega_dot0_b: Mat,
    pub velocity_dot0_b: Mat,
    /// The true angular velocity of the node frame relative to its body
    /// (node axes) minus the modelled Nᵀ ψ q̇.
    pub frame_error: Mat,
    /// Ground axes: position, node frame → ground, velocity, angular velocity.
    pub position: Mat,
    pub frame: Mat,
    pub velocity: Mat,
    pub omega: Mat,
}

pub struct Kinematics {
    pub bodies: Vec<Option<BodyKin>>,
    pub nodes: BTreeMap<(Option<BodyId>, usize), NodeKin>,
    /// q̇ = W(q) U.
    pub qdot: Mat,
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

/// E⁻¹ of a flexible body (constant).
pub fn e_inverse(ctx: &Ctx, body: BodyId) -> DMatrix<f64> {
    let m = &ctx.model.bodies[body].modal;
    let n = m.modes();
    m.modal_mass
        .clone()
        .cholesky()
        .map_or_else(|| DMatrix::zeros(n, n), |c| c.inverse())
}

fn dm(m: &nalgebra::Matrix3xX<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(3, m.ncols(), |i, j| m[(i, j)])
}

fn ground_node(ctx: &Ctx, node: usize) -> NodeKin {
    let position = Mat::konst(&ctx.model.ground[node].position);
    NodeKin {
        lever: -position.skew(),
        psi: None,
        phi: None,
        local_frame: Mat::identity(3),
        local_frame_rate: Mat::zeros(3, 3),
        p: Mat::identity(3),
        omega_b: Mat::zeros(3, 1),
        velocity_b: Mat::zeros(3, 1),
        omega_dot0_b: Mat::zeros(3, 1),
        velocity_dot0_b: Mat::zeros(3, 1),
        frame_error: Mat::zeros(3, 1),
        position,
        frame: Mat::identity(3),
        velocity: Mat::zeros(3, 1),
        omega: Mat::zeros(3, 1),
    }
}

/// Computes (once) and stores the kinematics of node `r`.
pub fn node(ctx: &Ctx, kin: &mut Kinematics, r: NodeRef) {
    if kin.nodes.contains_key(&(r.body, r.node)) {
        return;
    }
    let Some(b) = r.body else {
        kin.nodes.insert((None, r.node), ground_node(ctx, r.node));
        return;
    };
    let body = &ctx.model.bodies[b];
    let nd = &body.nodes[r.node];
    let owner = format!("{}_{}", body.name, nd.name);
    let owner = owner.as_str();
    let k = kin.body(b);
    let rq = Mat::konst(&nd.position);
    let mut omega_b = k.omega.clone();
    let mut velocity_b = &k.velocity + k.omega.cross(&rq);
    let mut position_b = rq.clone();
    let (mut psi_v, mut phi_v) = (None, None);
    let (mut local_frame, mut local_frame_rate, mut p) =
        (Mat::identity(3), Mat::zeros(3, 3), Mat::identity(3));
    let mut lever = -rq.skew();
    let mut omega_dot0_b = Mat::zeros(3, 1);
    let mut velocity_dot0_b = Mat::zeros(3, 1);
    let mut frame_error = Mat::zeros(3, 1);
    if let Some(m) = &k.modal {
        let psi = Mat::konst(&dm(&nd.psi));
        let mut phi = Mat::konst(&dm(&nd.phi));
        // ω^Q = ω + ψ q̇ (Eq. 22).
        omega_b += &psi * &m.qdot;
        position_b = &rq + &phi * &m.q;
        let exact = body.exact_kinematics();
        // On a beam, the axial shortening −½ qᵀP_Q q e (model::modal::
        // Shortening): rate map φ_Q − e (P_Q q)ᵀ, which changes at the rate
        // −e (P_Q q̇)ᵀ.
        let mut shortening_rate = Mat::zeros(3, 1);
        if let (true, Some(sh)) = (body.shortening(), &nd.shortening) {
            let e = Mat::konst(&sh.axis);
            let pm = Mat::konst(&sh.slopes);
            let pq = (&pm * &m.q).name(owner, "slopes", "shortening");
            position_b -= &e * &(pq.dot(&m.q) * 0.5);
            phi = (phi - &e * pq.t()).name(owner, "phi", "shortening");
            shortening_rate = -(&e * &(&pm * &m.qdot).dot(&m.qdot));
        }
        position_b = position_b.name(owner, "position_b", "Eq. 1");
        let customary = ctx.customary();
        let pe = || &phi * &Mat::konst(&e_inverse(ctx, b));
        let g = Mat::hstack(&[&m.gq[0], &m.gq[1], &m.gq[2]]);
        if exact {
            // v^Q = v + ω × s_Q + φ q̇ (Eq. 1 at Q): X_Q = −s̃_Q − (φE⁻¹) G_q,
            // Ẋ_Q ω + φ̇σ = ω × φq̇ − (φE⁻¹) G_q(q̇) ω + φ̇ q̇; in the
            // customary speeds (ω, v, q̇), X_Q = −s̃_Q and the rest ω × φq̇ + φ̇ q̇.
            let pe = (!customary).then(pe);
            lever = match &pe {
                Some(pe) => (-position_b.skew() - pe * &g).name(owner, "lever", "Eqs. 1, 7"),
                None => (-position_b.skew()).name(owner, "lever", "Eq. 1"),
            };
            velocity_b = &k.velocity + k.omega.cross(&position_b) + &phi * &m.qdot;
            let swirl = k.omega.cross(&(&phi * &m.qdot));
            velocity_dot0_b = match &pe {
                Some(pe) => swirl - pe * &m.g_rate + shortening_rate,
                None => swirl + shortening_rate,
            };
        } else {
            // v^Q = v + ω × r + φσ (Eq. 5 at Q); with σ = q̇ + E⁻¹G_q ω
            // (customary speeds) X_Q = −r̃ + φE⁻¹G_q and the rest φE⁻¹G_q(q̇)ω.
            velocity_b += &phi * &m.sigma;
            if customary {
                let pe = pe();
                lever = (lever + &pe * &g).name(owner, "lever", "Eqs. 5, 7");
                velocity_dot0_b = &pe * &m.g_rate;
            }
        }
        if !psi.is_zero() {
            let theta = (&psi * &m.q).name(owner, "tilt", "Eq. 22");
            let theta_dot = &psi * &m.qdot;
            let small = rotation::exp_rotation(&theta, &theta_dot);
            local_frame = small.frame.name(owner, "frame", "Eq. 22");
            local_frame_rate = small.rate.name(owner, "frame_rate", "Eq. 22");
            frame_error = small.body_rate - local_frame.t() * &theta_dot;
            // P_Q = I − (ψ E⁻¹) G_q and −(ψ E⁻¹) G_q(q̇) ω (Eq. 23); in the
            // customary speeds ω^Q = ω + ψq̇: P_Q = I, no rest.
            if !customary {
                let pe = Mat::konst(&(dm(&nd.psi) * e_inverse(ctx, b)));
                p = (Mat::identity(3) - &pe * &g).name(owner, "p", "Eq. 23");
                omega_dot0_b = -(&pe * &m.g_rate);
            }
        }
        psi_v = Some(psi);
        phi_v = Some(phi);
    }
    let omega_b = omega_b.name(owner, "omega_b", "Eq. 22");
    let velocity_b = velocity_b.name(owner, "velocity_b", "Eqs. 1, 5");
    let velocity_dot0_b = velocity_dot0_b.name(owner, "velocity_dot0_b", "Eqs. 1, 7");
    let position = (&k.origin + &k.rotation * &position_b).name(owner, "position", "Eq. 22");
    let frame = (&k.rotation * &local_frame).name(owner, "frame_ground", "Eq. 22");
    let velocity = (&k.rotation * &velocity_b).name(owner, "velocity", "Eq. 5");
    let omega = (&k.rotation * &omega_b).name(owner, "omega", "Eq. 22");
    let nk = NodeKin {
        lever,
        psi: psi_v,
        phi: phi_v,
        local_frame,
        local_frame_rate,
        p,
        omega_b,
        velocity_b,
        omega_dot0_b,
        velocity_dot0_b,
        frame_error,
        position,
        frame,
        velocity,
        omega,
    };
    kin.nodes.insert((r.body, r.node), nk);
}

/// Σ_c g_c ω_c for the three columns g_c of G_q and the 3-vector ω.
pub fn gq_times(g: &[Mat], omega: &Mat) -> Mat {
    let mut acc = Mat::zeros(g[0].rows(), 1);
    for (c, gc) in g.iter().enumerate() {
        acc += gc * &omega.el(c);
    }
    acc
}

/// The modal state of flexible body `j` with angular velocity `omega`.
fn modal(ctx: &Ctx, j: BodyId, omega: &Mat) -> Modal {
    let b = &ctx.model.bodies[j];
    let slots = &ctx.plan.layout.bodies[j];
    let p = b.name.as_str();
    let n = b.modal.modes();
    let q = Mat::input(Field::Q, slots.modal_coordinates.start, n);
    let speeds = Mat::input(Field::U, slots.modal_speeds.start, n);
    let x: Vec<Mat> = (0..3)
        .map(|c| Mat::konst(&b.modal.phi_cross_phi[c].transpose()))
        .collect();
    let gq: Vec<Mat> = x
        .iter()
        .enumerate()
        .map(|(c, xc)| (xc * &q).name(p, &format!("g{c}"), "Eq. 8"))
        .collect();
    // q̇ = σ − E⁻¹ G_q ω (Eq. 7), G_q ω = Σ_c (X_cᵀ q) ω_c: the speeds are
    // σ (efficient) or q̇ (customary).
    let ei = Mat::konst(&e_inverse(ctx, j));
    let (sigma, qdot) = if ctx.customary() {
        let sigma = (&speeds + &ei * &gq_times(&gq, omega)).name(p, "sigma", "Eq. 7");
        (sigma, speeds.clone())
    } else {
        let qdot = (&speeds - &ei * &gq_times(&gq, omega)).name(p, "qdot", "Eq. 7");
        (speeds.clone(), qdot)
    };
    let gd: Vec<Mat> = x.iter().map(|xc| xc * &qdot).collect();
    let g_rate = gq_times(&gd, omega).name(p, "g_rate", "Eq. 8");
    let [g0, g1, g2]: [Mat; 3] = gq.try_into().unwrap_or_else(|_| unreachable!("three columns"));
    Modal {
        q,
        speeds,
        sigma,
        qdot,
        gq: [g0, g1, g2],
        g_rate,
    }
}

/// The kinematics pass; `qdot` is q̇ = W(q) U.
pub fn kinematics(ctx: &Ctx) -> Kinematics {
    let (model, plan) = (ctx.model, ctx.plan);
    let mut qdot = vec![Id::ZERO; plan.layout.coordinates];
    let mut kin = Kinematics {
        bodies: (0..model.bodies.len()).map(|_| None).collect(),
        nodes: BTreeMap::new(),
        qdot: Mat::zeros(0, 1),
    };
    for &j in &plan.order {
        let b = &model.bodies[j];
        let slots = &plan.layout.bodies[j];
        let p = b.name.as_str();
        region(
            Pass::Kinematics,
            p,
            &format!(
                "{} joint `{}` from `{}`{}: frame, velocity, q̇ (Eqs. 7, 15, 22–23, 30–35)",
                b.joint.kind.name(),
                b.joint.name,
                model.node_label(b.joint.parent),
                if b.is_flexible() {
                    format!(", {} modes", b.modal.modes())
                } else {
                    String::new()
                }
            ),
        );
        node(ctx, &mut kin, b.joint.parent);
        let parent = kin.node(b.joint.parent);
        // The parent node's motion in node axes, and its rates with all
        // speed derivatives zero (the velocity-product part).
        let nt = parent.local_frame.t();
        let omega_n = &nt * &parent.omega_b;
        let velocity_n = &nt * &parent.velocity_b;
        let ndt = parent.local_frame_rate.t();
        let omega_dot0 = &nt * &parent.omega_dot0_b + &ndt * &parent.omega_b;
        let velocity_dot0 = &nt * &parent.velocity_dot0_b + &ndt * &parent.velocity_b;
        let (frame, position, local_frame) = (
            parent.frame.clone(),
            parent.position.clone(),
            parent.local_frame.clone(),
        );
        // δ of the node frame (node axes): Nᵀ δ_parent + (ω_N − Nᵀ ψ q̇).
        let parent_error = match b.joint.parent.body {
            Some(c) => kin.body(c).omega_error.clone(),
            None => Mat::zeros(3, 1),
        };
        let node_error = &nt * &parent_error + &parent.frame_error;
        let h = hinge(
            ctx,
            j,
            &NodeMotion {
                omega: &omega_n,
                velocity: &velocity_n,
                omega_dot0: &omega_dot0,
                velocity_dot0: &velocity_dot0,
            },
        );
        let rotation = (&frame * &h.rel).name(p, "rotation", "Eq. 15");
        let origin = (&position + &frame * &h.offset).name(p, "origin", "Eq. 15");
        let transfer = (&local_frame * &h.rel).name(p, "transfer", "Eq. 70");
        let transfer_offset = (&local_frame * &h.offset).name(p, "transfer_offset", "Eq. 70");
        let omega = h.omega.clone().name(p, "omega", "Eqs. 30–33");
        let velocity = h.velocity.clone().name(p, "velocity", "Eqs. 3, 35");
        if let Some(r) = &h.coordinate_rates {
            let r = r.clone().name(p, "joint_rates", "Eq. 15");
            qdot[slots.joint_coordinates.clone()].copy_from_slice(r.ids());
        }
        let modal = b.is_flexible().then(|| modal(ctx, j, &omega));
        if let Some(m) = &modal {
            qdot[slots.modal_coordinates.clone()].copy_from_slice(m.qdot.ids());
        }
        let omega_error = (h.rel.t() * &node_error).name(p, "omega_error", "Eq. 22");
        let h = Hinge {
            zeta: h.zeta.name(p, "zeta", "Eqs. 42–48"),
            ..h
        };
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
        region(
            Pass::Kinematics,
            "nodes",
            "nodes of loops, springs and loads (Eqs. 5, 22)",
        );
    }
    for r in refs {
        node(ctx, &mut kin, r);
    }
    kin.qdot = Mat::from_ids(plan.layout.coordinates, 1, qdot);
    kin
}
