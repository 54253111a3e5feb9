//! Single-body terms (paper Sec. II) in the body's own speeds (ω, v^O, σ):
//! the velocity-product inertia terms and the applied forces, and the map
//! of a node load into them (Z_Q and Φ_Qᵀ of Eqs. 24–25).

use super::kinematics::{Kinematics, NodeKin, e_inverse, gq_times};
use super::{Ctx, customary, floating};
use crate::ir::{Field, Mat, Test};
use flexloop_model::modal::body_mass_matrix;
use flexloop_model::topology::InputSource;
use flexloop_model::{BodyId, LoadFrame};
use flexloop_runtime::SolverError;
use nalgebra::DMatrix;

/// [Z_Q; Φ_Qᵀ]: a load (T, F) at node Q in body axes → generalized force,
/// [P_Qᵀ T + X_Qᵀ F; F; ψ_Qᵀ T + φ_Qᵀ F] (Eqs. 24–25; X_Qᵀ = r̃_Q on the
/// paper's kinematics), (6 + n) × 6.
pub fn node_map(node: &NodeKin) -> Mat {
    let mut rows = vec![
        vec![node.p.t(), node.lever.t()],
        vec![Mat::zeros(3, 3), Mat::identity(3)],
    ];
    if let (Some(psi), Some(phi)) = (&node.psi, &node.phi) {
        rows.push(vec![psi.t(), phi.t()]);
    }
    let rows: Vec<Vec<&Mat>> = rows.iter().map(|r| r.iter().collect()).collect();
    Mat::grid(&rows)
}

/// A load at a node, in its body's axes.
pub struct NodeLoad {
    pub body: BodyId,
    pub node: usize,
    pub torque: Mat,
    pub force: Mat,
}

/// External node loads (inputs) and point-to-point springs, as loads at nodes.
pub fn node_loads(ctx: &Ctx, kin: &Kinematics) -> Vec<NodeLoad> {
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
                comps[component / 3] = Some(Mat::input(Field::Inputs, input.index, 3));
            }
        }
        let rt = kin.body(b).rotation.t();
        let to_body = |v: Option<Mat>| -> Mat {
            match v {
                None => Mat::zeros(3, 1),
                Some(v) if load.frame == LoadFrame::Ground => &rt * &v,
                Some(v) => v,
            }
        };
        let force = to_body(comps[0].take());
        let torque = to_body(comps[1].take());
        out.push(NodeLoad {
            body: b,
            node: load.node.node,
            torque,
            force,
        });
    }
    for s in &model.springs {
        let (a, b) = (kin.node(s.a), kin.node(s.b));
        let d = (&b.position - &a.position).name(&s.name, "span", "spring");
        let len = d.dot(&d).sqrt().name(&s.name, "length", "spring");
        let inv = len
            .guarded(Test::Above(0.0), SolverError::DegenerateSpring)
            .recip();
        let e = (&d * &inv).name(&s.name, "direction", "spring");
        let rate = e
            .dot(&(&b.velocity - &a.velocity))
            .name(&s.name, "rate", "spring");
        // Tension k(ℓ − ℓ₀) + cℓ̇ pulls b towards a.
        let stretch = &len - &Mat::scalar(s.rest_length);
        let tension = (stretch * Mat::scalar(s.stiffness) + rate * Mat::scalar(s.damping))
            .name(&s.name, "tension", "spring");
        let pull = &e * &tension;
        for (end, sign) in [(s.b, -1.0), (s.a, 1.0)] {
            if let Some(body) = end.body {
                let f = (kin.body(body).rotation.t() * &pull).name(&s.name, "force", "spring");
                out.push(NodeLoad {
                    body,
                    node: end.node,
                    torque: Mat::zeros(3, 1),
                    force: if sign < 0.0 { -f } else { f },
                });
            }
        }
    }
    out
}

/// g(w) − f: the velocity-product inertia terms of Eq. 9 minus gravity,
/// elastic and damping forces (Eqs. 16–20) and node loads, as a column
/// [rotation; translation; modes] in the body's speeds.
pub fn bias(ctx: &Ctx, kin: &Kinematics, j: BodyId, loads: &[NodeLoad]) -> Mat {
    // Gravity in body axes, g_b = Cᵀ g (unless it is the ground's
    // acceleration, [`Ctx::ground_falls`]).
    let g = Mat::konst(&ctx.model.gravity);
    let gb = (!g.is_zero() && !ctx.ground_falls()).then(|| kin.body(j).rotation.t() * &g);
    let mut out = floating::bias(ctx, kin, j, gb.as_ref()).unwrap_or_else(|| {
        let b = paper_bias(ctx, kin, j, gb.as_ref());
        match customary::shear(ctx, kin, j) {
            Some(t) => {
                let body = &ctx.model.bodies[j];
                t.bias(&b, &Mat::konst(&body_mass_matrix(&body.mass, &body.modal)))
            }
            None => b,
        }
    });
    for l in loads.iter().filter(|l| l.body == j) {
        let map = node_map(kin.node(flexloop_model::NodeRef {
            body: Some(j),
            node: l.node,
        }));
        out -= map * Mat::vstack(&[&l.torque, &l.force]);
    }
    out
}

/// [`bias`] before node loads on the paper's velocity field (Eq. 5), which
/// rigid bodies share.
fn paper_bias(ctx: &Ctx, kin: &Kinematics, j: BodyId, gb: Option<&Mat>) -> Mat {
    let body = &ctx.model.bodies[j];
    let k = kin.body(j);
    let p = body.name.as_str();
    let mp = &body.mass;
    let s = Mat::konst(&mp.first_moment());
    let io = Mat::konst(&mp.inertia_origin);
    let mass = Mat::scalar(mp.mass);
    let (w, v) = (&k.omega, &k.velocity);
    // Rotation: ω(S·v) − v(S·ω) + ω × I_O ω (+ modal terms below).
    let mut rot = w * &s.dot(v) - v * &s.dot(w) + w.cross(&(&io * w));
    // Translation: ω × (m v + ω × S + Φσ).
    let mut lin = v * &mass + w.cross(&s);
    let mut modal = None;
    if let Some(m) = &k.modal {
        let d = &body.modal;
        let n = d.modes();
        let phi = Mat::konst(&d.phi);
        lin += &phi * &m.sigma;
        // Modes, term by term: Φ_k·(ω × v) + ωᵀ(∫φ_k rᵀ)ω − |ω|² ∫r·φ_k + ω·Σ_i σ_i ∫φ_i × φ_k,
        // and on the rotation: Σ_k σ_k [ω ∫r·φ_k − (∫φ_k rᵀ) ω].
        let rphi = Mat::konst(&DMatrix::from_fn(n, 1, |c, _| d.r_dot_phi(c)));
        let mut e = phi.t() * w.cross(v) - &rphi * &w.dot(w);
        rot += w * &rphi.dot(&m.sigma);
        let mut quad = Vec::with_capacity(n);
        for c in 0..n {
            let akw = Mat::konst(&d.phi_r[c]) * w;
            quad.push(w.dot(&akw));
            rot -= &akw * &m.sigma.el(c);
        }
        e += Mat::vstack(&quad.iter().collect::<Vec<_>>());
        let xs: Vec<Mat> = (0..3)
            .map(|c| Mat::konst(&d.phi_cross_phi[c].transpose()) * &m.sigma)
            .collect();
        e += gq_times(&xs, w);
        // Elasticity and damping: generalized force [Gᵀ E⁻¹ y; 0; −y], y = Kq + Cq̇.
        let y =
            (Mat::konst(&d.stiffness) * &m.q + Mat::konst(&d.damping) * &m.qdot).name(p, "elastic", "Eq. 16");
        let ey = Mat::konst(&e_inverse(ctx, j)) * &y;
        let gty: Vec<Mat> = m.gq.iter().map(|g| g.dot(&ey)).collect();
        rot -= Mat::vstack(&gty.iter().collect::<Vec<_>>());
        e += &y;
        modal = Some(e);
    }
    let mut lin = w.cross(&lin);
    // Gravity: ∫Bᵀg dm = (S × g_b, m g_b, Φᵀ g_b).
    if let Some(gb) = gb {
        rot -= s.cross(gb);
        lin -= gb * &mass;
        if let Some(e) = modal.take() {
            modal = Some(e - Mat::konst(&body.modal.phi).t() * gb);
        }
    }
    match &modal {
        Some(e) => Mat::vstack(&[&rot, &lin, e]),
        None => Mat::vstack(&[&rot, &lin]),
    }
}
