//! Loop closure (paper Secs. IV–V): the constrained directions of each cut
//! joint, the closure residuals p(q) and A_c U, and the pass that carries
//! the λ coefficients forward (Eqs. 94–114, A10–A25) to the acceleration
//! constraints of Eq. 115 and solves them for λ.

use super::Ctx;
use super::articulated::{Articulated, loop_bodies};
use super::blocks::BMat;
use super::kinematics::{Kinematics, NodeKin};
use crate::emit::{Emitter, Failure, Val};
use flexloop_model::{LoopKind, NodeRef};
use nalgebra::DMatrix;
use std::collections::BTreeSet;

/// Constrained directions of one loop in ground axes (columns), and their rates.
pub struct Directions {
    pub trans: Option<Val>,
    pub rot: Option<Val>,
    pub trans_rate: Option<Val>,
    pub rot_rate: Option<Val>,
    pub t: usize,
    pub r: usize,
}

impl Directions {
    /// The load of a unit λ on a body, in its axes: [[0, Cᵀ G_rot], [Cᵀ G_trans, 0]]
    /// (torques from rotation rows, forces from translation rows), times `sign`.
    pub fn body_load(&self, em: &mut Emitter, rotation: &Val, sign: f64) -> BMat {
        let rt = em.transpose(rotation);
        let s = em.scalar(sign);
        let part = |em: &mut Emitter, g: &Option<Val>, n: usize| -> Val {
            match g {
                Some(g) => {
                    let x = em.mul(&rt, g);
                    em.mul(&x, &s)
                }
                None => em.zero(3, n.max(1)),
            }
        };
        let ft = part(em, &self.trans, self.t);
        let tr = part(em, &self.rot, self.r);
        let (top, bottom) = match (self.t, self.r) {
            (0, _) => (tr, em.zero(3, self.r)),
            (_, 0) => (em.zero(3, self.t), ft),
            _ => {
                let z1 = em.zero(3, self.t);
                let z2 = em.zero(3, self.r);
                (
                    em.hstack("load_top", &[z1, tr]),
                    em.hstack("load_bottom", &[ft, z2]),
                )
            }
        };
        BMat::column(vec![top, bottom])
    }
}

/// The true rotation rate of a body (body axes): ω + δ.
fn true_omega(em: &mut Emitter, kin: &Kinematics, b: usize) -> Val {
    let k = kin.body(b);
    em.add(&k.omega, &k.omega_error)
}

/// d/dt of a node frame (ground axes): C ((ω + δ)~ N + Ṅ).
fn frame_rate(em: &mut Emitter, kin: &Kinematics, r: NodeRef, node: &NodeKin) -> Val {
    match r.body {
        None => em.zero(3, 3),
        Some(b) => {
            let k = kin.body(b);
            let w = true_omega(em, kin, b);
            let ws = em.skew(&w);
            let wn = em.mul(&ws, &node.local_frame);
            let s = em.add(&wn, &node.local_frame_rate);
            em.mul(&k.rotation, &s)
        }
    }
}

/// b's rotation-constraint axis as carried by its node frame (Hooke loops).
fn hooke_b_axis(em: &mut Emitter, ctx: &Ctx, l: usize, frame: &Val) -> Val {
    let lp = &ctx.model.loops[l];
    let LoopKind::Hooke { axes } = &lp.kind else {
        unreachable!("only Hooke loops have a b axis")
    };
    let c2 = lp.rotation.matrix().transpose() * axes[1];
    let c2v = super::konst(em, &format!("{}_b_axis", lp.name), &c2);
    em.mul(frame, &c2v)
}

pub fn directions(em: &mut Emitter, ctx: &Ctx, kin: &Kinematics, l: usize) -> Directions {
    let lp = &ctx.model.loops[l];
    em.comment(format!("loop `{}` directions", lp.name));
    let a = kin.node(lp.a);
    let fa = a.frame.clone();
    let ra = frame_rate(em, kin, lp.a, a);
    let t_dirs = lp.kind.translation_directions();
    let r_dirs = lp.kind.rotation_directions();
    let cols = |v: &[nalgebra::Vector3<f64>]| DMatrix::from_fn(3, v.len(), |i, k| v[k][i]);
    let (mut trans, mut trans_rate, mut rot, mut rot_rate) = (None, None, None, None);
    if !t_dirs.is_empty() {
        let d = em.constant(&format!("{}_translations", lp.name), cols(&t_dirs));
        let g = em.mul(&fa, &d);
        trans = Some(em.name(&format!("{}_g_trans", lp.name), g));
        trans_rate = Some(em.mul(&ra, &d));
    }
    if let LoopKind::Hooke { axes } = &lp.kind {
        // n = (C_a h₁) × (C_b C₀ᵀ h₂) follows the cross-piece; so does its rate.
        let b = kin.node(lp.b);
        let fb = b.frame.clone();
        let rb = frame_rate(em, kin, lp.b, b);
        let h1 = super::konst(em, &format!("{}_a_axis", lp.name), &axes[0]);
        let ah = em.mul(&fa, &h1);
        let bh = hooke_b_axis(em, ctx, l, &fb);
        let n = em.cross(&ah, &bh);
        rot = Some(em.name(&format!("{}_g_rot", lp.name), n));
        let ahd = em.mul(&ra, &h1);
        let c2 = lp.rotation.matrix().transpose() * axes[1];
        let c2v = super::konst(em, &format!("{}_b_axis", lp.name), &c2);
        let bhd = em.mul(&rb, &c2v);
        let n1 = em.cross(&ahd, &bh);
        let n2 = em.cross(&ah, &bhd);
        rot_rate = Some(em.add(&n1, &n2));
    } else if !r_dirs.is_empty() {
        let d = em.constant(&format!("{}_rotations", lp.name), cols(&r_dirs));
        let g = em.mul(&fa, &d);
        rot = Some(em.name(&format!("{}_g_rot", lp.name), g));
        rot_rate = Some(em.mul(&ra, &d));
    }
    Directions {
        trans,
        rot,
        trans_rate,
        rot_rate,
        t: t_dirs.len(),
        r: r_dirs.len(),
    }
}

fn vee(em: &mut Emitter, m: &Val) -> Val {
    let parts: Vec<Val> = [(2, 1), (0, 2), (1, 0)]
        .iter()
        .map(|&(i, j)| em.block(m, i, j, 1, 1))
        .collect();
    em.vstack("vee", &parts)
}

/// The closure pass: p(q) (`residual`) and A_c U (`velocity`), with the same
/// definitions as the reference (see `flexloop_reference`'s constraints).
pub fn closure(em: &mut Emitter, ctx: &Ctx, kin: &Kinematics) {
    let m = ctx.plan.layout.constraint_rows;
    if m == 0 {
        return;
    }
    em.begin_pass(
        ("clo", "Closure", "closure"),
        "Loop closure: the position residual p(q) and velocity residual A_c U of every loop.",
    );
    em.output("residual", m);
    em.output("velocity", m);
    for (l, lp) in ctx.model.loops.iter().enumerate() {
        let d = directions(em, ctx, kin, l);
        let (a, b) = (kin.node(lp.a), kin.node(lp.b));
        let mut row = ctx.plan.layout.constraints[l].start;
        if let Some(g) = &d.trans {
            let gt = em.transpose(g);
            let dx = em.sub(&b.position, &a.position);
            let dv = em.sub(&b.velocity, &a.velocity);
            let p = em.mul(&gt, &dx);
            let v = em.mul(&gt, &dv);
            em.write("residual", row, &p);
            em.write("velocity", row, &v);
            row += d.t;
        }
        if let Some(g) = &d.rot {
            let gt = em.transpose(g);
            let dw = em.sub(&b.omega, &a.omega);
            let v = em.mul(&gt, &dw);
            em.write("velocity", row, &v);
            // R = C_aᵀ C_b C₀ᵀ (identity when closed at zero relative rotation).
            let fat = em.transpose(&a.frame);
            let c0t = super::konst(
                em,
                &format!("{}_closure_rotation_t", lp.name),
                &lp.rotation.matrix().transpose(),
            );
            let ab = em.mul(&fat, &b.frame);
            let r = em.mul(&ab, &c0t);
            let r = em.name(&format!("{}_relative", lp.name), r);
            let dirs = lp.kind.rotation_directions();
            let p = match (&lp.kind, dirs.len()) {
                (LoopKind::Hooke { axes }, _) => {
                    let h1 = super::konst(em, "hooke_h1", &axes[0]);
                    let h2 = super::konst(em, "hooke_h2", &axes[1]);
                    let rh = em.mul(&r, &h2);
                    let x = em.dot(&h1, &rh);
                    em.neg(&x)
                }
                (_, 2) => {
                    let r1 = super::konst(em, "free_r1", &dirs[0]);
                    let r2 = super::konst(em, "free_r2", &dirs[1]);
                    let h = super::konst(em, "free_axis", &dirs[0].cross(&dirs[1]));
                    let rh = em.mul(&r, &h);
                    let x = em.dot(&r2, &rh);
                    let y = em.dot(&r1, &rh);
                    let x = em.neg(&x);
                    em.vstack("rotation_residual", &[x, y])
                }
                _ => {
                    let rt = em.transpose(&r);
                    let skew = em.sub(&r, &rt);
                    let v = vee(em, &skew);
                    let half = em.scalar(0.5);
                    let v = em.mul(&v, &half);
                    let dm = DMatrix::from_fn(dirs.len(), 3, |k, i| dirs[k][i]);
                    let dc = em.constant(&format!("{}_rotations_t", lp.name), dm);
                    em.mul(&dc, &v)
                }
            };
            em.write("residual", row, &p);
        }
    }
}

/// A node's acceleration (translational and angular, ground axes) as
/// affine maps of its body's ẇ: (linear map, remainder) each.
struct NodeAccel {
    lin: Option<(BMat, Val)>,
    ang: Option<(BMat, Val)>,
}

fn node_accel(em: &mut Emitter, kin: &Kinematics, r: NodeRef, want_lin: bool, want_ang: bool) -> NodeAccel {
    let Some(b) = r.body else {
        return NodeAccel { lin: None, ang: None };
    };
    let (k, node) = (kin.body(b), kin.node(r));
    let c = &k.rotation;
    let mut out = NodeAccel { lin: None, ang: None };
    // The rate of C is C (ω + δ)~: the true one, as the rows differentiate it.
    let w = true_omega(em, kin, b);
    if want_lin {
        // a = C([−r̃, 1, φ] ẇ + (ω + δ) × v^Q).
        let rs = em.skew(&node.r);
        let nr = em.neg(&rs);
        let crs = em.mul(c, &nr);
        let mut row = vec![crs, c.clone()];
        if let Some(phi) = &node.phi {
            row.push(em.mul(c, phi));
        }
        let wv = em.cross(&w, &node.velocity_b);
        let rem = em.mul(c, &wv);
        out.lin = Some((BMat::new(vec![row]), rem));
    }
    if want_ang {
        // α = C([P_Q, 0, ψ] ẇ + ω̇^Q⁰ + (ω + δ) × ω^Q).
        let cp = em.mul(c, &node.p);
        let mut row = vec![cp, em.zero(3, 3)];
        if let Some(psi) = &node.psi {
            row.push(em.mul(c, psi));
        }
        let ww = em.cross(&w, &node.omega_b);
        let s = em.add(&node.omega_dot0_b, &ww);
        let rem = em.mul(c, &s);
        out.ang = Some((BMat::new(vec![row]), rem));
    }
    out
}

/// The λ pass: F and H with ẇ = F + H λ for the bodies the loops reach,
/// then the acceleration constraints (Eq. 115) 𝒜 λ = r, solved for λ.
pub fn loop_forces(em: &mut Emitter, ctx: &Ctx, kin: &Kinematics, art: &Articulated) -> Val {
    let (model, plan) = (ctx.model, ctx.plan);
    let m = plan.layout.constraint_rows;
    em.begin_pass(
        ("lam", "LoopForces", "loop_forces"),
        "Loop forces: accelerations as F + H λ for the bodies the loops reach (Eqs. 103–114), then 𝒜 λ = r (Eq. 115).",
    );
    let reach: BTreeSet<usize> = (0..model.loops.len())
        .flat_map(|l| loop_bodies(model, plan, l))
        .collect();
    let mut fh: Vec<Option<(BMat, BMat)>> = (0..model.bodies.len()).map(|_| None).collect();
    for &j in plan.order.iter().filter(|j| reach.contains(j)) {
        let a = art.body(j);
        let p = model.bodies[j].name.as_str();
        em.comment(format!("body `{p}`: accelerations as F + H λ (Eqs. 103–114)"));
        let (af, ah) = match (plan.parent[j], &a.gamma) {
            (Some(c), Some(gamma)) => {
                let (fc, hc) = fh[c].as_ref().expect("parents of reached bodies are reached");
                let gt = BMat::transpose(em, gamma);
                let nf = BMat::mul(em, &gt, fc);
                let nh = BMat::mul(em, &gt, hc);
                (project(em, &nf, &a.s_rot), project(em, &nh, &a.s_rot))
            }
            _ => (BMat::zeros(em, &[3, 3], &[1]), BMat::zeros(em, &[3, 3], &[m])),
        };
        let af = BMat::add(em, &af, &a.zeta);
        let g_all = all_loops(em, ctx, &a.g_hat, &[3, 3]);
        let (mut vf, mut vh) = (af.clone(), ah.clone());
        if let (Some(rf), Some(ni)) = (&a.r_free, &a.nu_inv) {
            let rft = BMat::transpose(em, rf);
            let maf = BMat::mul(em, &a.m_hat, &af);
            let s = BMat::add(em, &maf, &a.x_hat);
            let rs = BMat::mul(em, &rft, &s).flatten(em, "t");
            let rhs = match &a.tau_free {
                Some(t) => em.sub(t, &rs),
                None => em.neg(&rs),
            };
            let uf = em.mul(ni, &rhs);
            let mah = BMat::mul(em, &a.m_hat, &ah);
            let gm = BMat::sub(em, &g_all, &mah);
            let rg = BMat::mul(em, &rft, &gm).flatten(em, "t");
            let uh = em.mul(ni, &rg);
            let ruf = BMat::mul(em, rf, &BMat::column(vec![uf]));
            let ruh = BMat::mul(em, rf, &BMat::column(vec![uh]));
            vf = BMat::add(em, &af, &ruf);
            vh = BMat::add(em, &ah, &ruh);
        }
        let mut fcol = vf.b.into_iter().map(|r| r[0].clone()).collect::<Vec<_>>();
        let mut hcol = vh.b.into_iter().map(|r| r[0].clone()).collect::<Vec<_>>();
        if let Some(md) = &a.modal {
            let nvf = BMat::column(fcol.clone());
            let nvh = BMat::column(hcol.clone());
            let mf = BMat::mul(em, &md.m21, &nvf).flatten(em, "t");
            let mh = BMat::mul(em, &md.m21, &nvh).flatten(em, "t");
            let bf = em.add(&md.b2, &mf);
            let bfn = em.neg(&bf);
            let sf = em.mul(&md.k, &bfn);
            let g2 = all_loops_modal(em, ctx, &md.g2, md.k.rows);
            let gh = em.sub(&g2, &mh);
            let sh = em.mul(&md.k, &gh);
            fcol.push(sf);
            hcol.push(sh);
        }
        let fcol: Vec<Val> = fcol
            .into_iter()
            .map(|v| em.name(&format!("{p}_accel_free"), v))
            .collect();
        let hcol: Vec<Val> = hcol
            .into_iter()
            .map(|v| em.name(&format!("{p}_accel_lambda"), v))
            .collect();
        fh[j] = Some((BMat::column(fcol), BMat::column(hcol)));
    }
    // Acceleration constraints, row by row.
    em.comment("acceleration constraints (Eq. 115)");
    let mut a_rows: Vec<Val> = Vec::new();
    let mut r_rows: Vec<Val> = Vec::new();
    for (l, lp) in model.loops.iter().enumerate() {
        let d = &art.directions[l];
        let (na, nb) = (kin.node(lp.a), kin.node(lp.b));
        let aa = node_accel(em, kin, lp.a, d.t > 0, d.r > 0);
        let ab = node_accel(em, kin, lp.b, d.t > 0, d.r > 0);
        for (g, gd, lin, (xa, xb)) in [
            (&d.trans, &d.trans_rate, true, (&na.velocity, &nb.velocity)),
            (&d.rot, &d.rot_rate, false, (&na.omega, &nb.omega)),
        ] {
            let (Some(g), Some(gd)) = (g, gd) else { continue };
            let gt = em.transpose(g);
            // gᵀ(a_b − a_a) + ġᵀ(v_b − v_a) = 0 with a = A ẇ + κ, ẇ = F + H λ.
            let dv = em.sub(xb, xa);
            let gdt = em.transpose(gd);
            let mut rhs = em.mul(&gdt, &dv);
            let mut coef = em.zero(g.cols, m);
            for (end, acc, sign) in [(lp.b, &ab, 1.0), (lp.a, &aa, -1.0)] {
                let Some(body) = end.body else { continue };
                let (map, rem) = if lin { acc.lin.as_ref() } else { acc.ang.as_ref() }.expect("requested");
                let (fb, hb) = fh[body].as_ref().expect("loop ends are reached");
                let gm = BMat::mul(em, &BMat::new(vec![vec![gt.clone()]]), map);
                let gf = BMat::mul(em, &gm, fb).flatten(em, "t");
                let gh = BMat::mul(em, &gm, hb).flatten(em, "t");
                let gr = em.mul(&gt, rem);
                let known = em.add(&gf, &gr);
                let s = em.scalar(sign);
                let known = em.mul(&known, &s);
                let gh = em.mul(&gh, &s);
                rhs = em.add(&rhs, &known);
                coef = em.add(&coef, &gh);
            }
            a_rows.push(coef);
            r_rows.push(em.neg(&rhs));
        }
    }
    let amat = em.vstack("constraint_matrix", &a_rows);
    let rvec = em.vstack("constraint_rhs", &r_rows);
    // 𝒜 = A_c M⁻¹ A_cᵀ in effect; prescribed motion makes it unsymmetric,
    // so a fixed-size LU factorization solves it.
    em.solve("lambda", &amat, &rvec, Failure::SingularConstraints)
}

/// S applied to the rotation part of a [3, 3] block column.
fn project(em: &mut Emitter, v: &BMat, s_rot: &Val) -> BMat {
    let cols = v.cols.clone();
    let top: Vec<Val> = (0..cols.len()).map(|c| em.mul(s_rot, v.get(0, c))).collect();
    BMat {
        rows: v.rows.clone(),
        cols,
        b: vec![top, v.b[1].clone()],
    }
}

/// Ĝ for all constraint rows (zero columns for loops not reaching the body).
fn all_loops(em: &mut Emitter, ctx: &Ctx, g: &[(usize, BMat)], rows: &[usize]) -> BMat {
    let m = ctx.plan.layout.constraint_rows;
    let mut out = BMat::zeros(em, rows, &[m]);
    for (l, gl) in g {
        let range = ctx.plan.layout.constraints[*l].clone();
        for (i, row) in out.b.iter_mut().enumerate() {
            let mut parts = Vec::new();
            if range.start > 0 {
                parts.push(em.zero(rows[i], range.start));
            }
            parts.push(gl.get(i, 0).clone());
            if range.end < m {
                parts.push(em.zero(rows[i], m - range.end));
            }
            let spread = em.hstack("g_all", &parts);
            row[0] = em.add(&row[0], &spread);
        }
    }
    out
}

fn all_loops_modal(em: &mut Emitter, ctx: &Ctx, g: &[(usize, Val)], n: usize) -> Val {
    let col: Vec<(usize, BMat)> = g
        .iter()
        .map(|(l, v)| (*l, BMat::column(vec![v.clone()])))
        .collect();
    let b = all_loops(em, ctx, &col, &[n]);
    b.get(0, 0).clone()
}
