//! The backward pass (outboard to inboard, paper Sec. IV and Appendix
//! A1–A9): for each body, the articulated inertia and bias seen through its
//! hinge, with the coefficients of every loop force λ that reaches it.
//!
//! Body j's equations in its own speeds w = (ν, σ), ν = (ω, v^O):
//!   𝕄 ẇ + b = [L; 0] + 𝔾 λ,
//! where L is the hinge load from the parent (at O, body axes). Children k
//! add their reactions −Γ_k L_k with Γ_k = [Z_Q; Φ_Qᵀ] D_k (Eqs. 24–25,
//! 70) and L_k = P_k α̂_k + z_k − B_k λ (Eqs. 60, 79), α̂_k = S_k Γ_kᵀ ẇ + ζ'_k,
//! so 𝕄 += Γ P S Γᵀ, b += Γ(P ζ' + z), 𝔾 += Γ B (Eqs. 69, 72, A6–A9).
//! Eliminating σ (Eqs. 53, 66, 74: K = 𝕄₂₂⁻¹) leaves M̂ ν̇ + x̂ = L + Ĝ λ; the
//! free joint speeds then follow from R_fᵀ L = τ_f (Eq. 57), which gives
//! P = S̄ M̂, z = S̄ x̂ + Y τ_f, B = S̄ Ĝ with Y = M̂ R_f ν⁻¹, S̄ = I − Y R_fᵀ
//! (Eqs. 58–64, 80). Prescribed speeds enter ζ' = ζ + R_p u̇_p.

use super::Ctx;
use super::blocks::BMat;
use super::kinematics::Kinematics;
use super::loads::{NodeLoad, bias, node_loads, node_map, parts};
use super::loops::{Directions, directions};
use crate::emit::{Emitter, Failure, Kind, Val};
use flexloop_model::topology::InputSource;
use flexloop_model::{BodyId, JointKind, Model, Plan};
use nalgebra::DMatrix;
use std::collections::BTreeSet;

/// The modal part of a body's equations after its children are folded in.
pub struct ModalArt {
    /// 𝕄₂₂⁻¹.
    pub k: Val,
    /// 𝕄₂₁ (modes × [rotation, translation]).
    pub m21: BMat,
    /// The modal bias b₂.
    pub b2: Val,
    /// Modal rows of 𝔾 per loop.
    pub g2: Vec<(usize, Val)>,
}

/// What the forward passes need of one body.
pub struct BodyArt {
    /// Γ = [Z_Q; Φ_Qᵀ] D (parent parts × [3, 3]); `None` for bodies on ground.
    pub gamma: Option<BMat>,
    pub m_hat: BMat,
    pub x_hat: BMat,
    /// Ĝ per loop (λ rows of that loop).
    pub g_hat: Vec<(usize, BMat)>,
    pub modal: Option<ModalArt>,
    /// Free joint columns R_f and ν⁻¹ = (R_fᵀ M̂ R_f)⁻¹, and their loads τ_f.
    pub r_free: Option<BMat>,
    pub nu_inv: Option<Val>,
    pub tau_free: Option<Val>,
    /// Prescribed columns R_p, their spring loads, and where they sit.
    pub r_prescribed: Option<BMat>,
    pub tau_prescribed_spring: Option<Val>,
    /// ζ' = ζ + R_p u̇_p.
    pub zeta: BMat,
    pub s_rot: Val,
    /// For the parent: P, z, B.
    pub p: Option<BMat>,
    pub z: Option<BMat>,
    pub b: Vec<(usize, BMat)>,
    /// Whether 𝕄 is symmetric (prescribed rotations below make it not).
    pub symmetric: bool,
}

pub struct Articulated {
    pub bodies: Vec<Option<BodyArt>>,
    /// Constrained directions of each loop (ground axes).
    pub directions: Vec<Directions>,
}

impl Articulated {
    pub fn body(&self, b: BodyId) -> &BodyArt {
        self.bodies[b].as_ref().expect("processed")
    }
}

/// Bodies whose equations a loop's λ enters: its end bodies and all their
/// ancestors (paper: "the path from a cut joint to body 1").
pub fn loop_bodies(model: &Model, plan: &Plan, l: usize) -> BTreeSet<BodyId> {
    let mut set = BTreeSet::new();
    for end in [model.loops[l].a, model.loops[l].b] {
        let mut b = end.body;
        while let Some(x) = b {
            set.insert(x);
            b = plan.parent[x];
        }
    }
    set
}

/// Columns `idx` of a [3, 3] × [d] block matrix.
fn columns(em: &mut Emitter, r: &BMat, idx: &[usize], hint: &str) -> Option<BMat> {
    if idx.is_empty() {
        return None;
    }
    let rows = (0..r.rows.len())
        .map(|i| {
            let v = r.get(i, 0);
            let cols: Vec<Val> = idx.iter().map(|&c| em.block(v, 0, c, v.rows, 1)).collect();
            em.hstack(hint, &cols)
        })
        .collect();
    Some(BMat::column(rows))
}

fn uses_rotational_speeds(kind: &JointKind) -> bool {
    matches!(
        kind,
        JointKind::Revolute { .. } | JointKind::Hooke { .. } | JointKind::Spherical | JointKind::Free
    )
}

pub fn articulated(em: &mut Emitter, ctx: &Ctx, kin: &Kinematics) -> Articulated {
    let (model, plan) = (ctx.model, ctx.plan);
    em.begin_pass(
        ("art", "Articulated", "articulated"),
        "The backward pass: articulated inertias, bias loads and loop-load coefficients, tip to base (Eqs. 53–80, A6–A9).",
    );
    let dirs: Vec<Directions> = (0..model.loops.len())
        .map(|l| directions(em, ctx, kin, l))
        .collect();
    em.comment("node loads and springs");
    let loads: Vec<NodeLoad> = node_loads(em, ctx, kin);
    let active: Vec<BTreeSet<BodyId>> = (0..model.loops.len())
        .map(|l| loop_bodies(model, plan, l))
        .collect();
    let mut art: Vec<Option<BodyArt>> = (0..model.bodies.len()).map(|_| None).collect();
    for &j in plan.order.iter().rev() {
        let body = &model.bodies[j];
        let p = body.name.as_str();
        let pt = parts(ctx, j);
        em.comment(format!("body `{p}`"));
        let mut m = mass_blocks(em, ctx, j);
        let mut b = bias(em, ctx, kin, j, &loads);
        // Loop forces on this body (λ acts on end b, −λ on end a).
        let mut g: Vec<(usize, BMat)> = Vec::new();
        for (l, lp) in model.loops.iter().enumerate() {
            if !active[l].contains(&j) {
                continue;
            }
            let mut acc = BMat::zeros(em, &pt, &[plan.layout.constraints[l].len()]);
            for (end, sign) in [(lp.b, 1.0), (lp.a, -1.0)] {
                if end.body == Some(j) {
                    let map = node_map(em, kin.node(end));
                    let load = dirs[l].body_load(em, &kin.body(j).rotation, sign);
                    let gen_load = BMat::mul(em, &map, &load);
                    acc = BMat::add(em, &acc, &gen_load);
                }
            }
            g.push((l, acc));
        }
        // Fold in the children.
        let mut symmetric = true;
        for &c in &plan.children[j] {
            let ca = art[c]
                .as_ref()
                .expect("children precede parents in reverse order");
            let gamma = ca.gamma.as_ref().expect("a child of a body has Γ");
            symmetric &= ca.symmetric && !prescribes_rotation(model, c);
            let (pc, zc) = (ca.p.as_ref().expect("P"), ca.z.as_ref().expect("z"));
            let ps = if prescribes_rotation(model, c) {
                with_projection(em, pc, &ca.s_rot)
            } else {
                pc.clone()
            };
            let gt = BMat::transpose(em, gamma);
            let gp = BMat::mul(em, gamma, &ps);
            let gpg = BMat::mul(em, &gp, &gt);
            m = BMat::add(em, &m, &gpg);
            let pz = BMat::mul(em, pc, &ca.zeta);
            let pzz = BMat::add(em, &pz, zc);
            let gb = BMat::mul(em, gamma, &pzz);
            b = BMat::add(em, &b, &gb);
            for (l, bl) in &ca.b {
                let t = BMat::mul(em, gamma, bl);
                let slot = g
                    .iter_mut()
                    .find(|(x, _)| x == l)
                    .expect("a child's loop is active at its parent");
                slot.1 = BMat::add(em, &slot.1, &t);
            }
        }
        // Eliminate the modes (Eqs. 53–56, 66–74).
        let (m_hat, x_hat, g_hat, modal) = if pt.len() == 3 {
            let m22 = m.get(2, 2).clone();
            let k = em.inverse(&format!("{p}_k"), &m22, symmetric, Failure::SingularMassMatrix);
            let m12 = m.row_blocks(0, 2).col_blocks(2, 3);
            let m21 = m.row_blocks(2, 3).col_blocks(0, 2);
            let kb = BMat::column(vec![k.clone()]);
            let t = BMat::mul(em, &m12, &kb);
            let m11 = m.row_blocks(0, 2).col_blocks(0, 2);
            let tm = BMat::mul(em, &t, &m21);
            let m_hat = BMat::sub(em, &m11, &tm);
            let b1 = b.row_blocks(0, 2);
            let b2 = b.get(2, 0).clone();
            let tb = BMat::mul(em, &t, &BMat::column(vec![b2.clone()]));
            let x_hat = BMat::sub(em, &b1, &tb);
            let mut g_hat = Vec::new();
            let mut g2 = Vec::new();
            for (l, gl) in &g {
                let g1 = gl.row_blocks(0, 2);
                let gm = gl.get(2, 0).clone();
                let tg = BMat::mul(em, &t, &BMat::column(vec![gm.clone()]));
                g_hat.push((*l, BMat::sub(em, &g1, &tg)));
                g2.push((*l, gm));
            }
            (m_hat, x_hat, g_hat, Some(ModalArt { k, m21, b2, g2 }))
        } else {
            (m, b, g, None)
        };
        let m_hat = name_blocks(em, &format!("{p}_m_hat"), m_hat);
        // Joint: working loads, free and prescribed columns.
        let h = &kin.body(j).hinge;
        let presc: Vec<usize> = body.joint.prescribed.clone();
        let dofs = body.joint.kind.dofs();
        let free: Vec<usize> = (0..dofs).filter(|d| !presc.contains(d)).collect();
        let (r_free, r_prescribed) = match &h.r {
            Some(r) => (
                columns(em, r, &free, &format!("{p}_r_free")),
                columns(em, r, &presc, &format!("{p}_r_prescribed")),
            ),
            None => (None, None),
        };
        let springs = joint_spring_loads(em, ctx, kin, j);
        let tau_free = (!free.is_empty()).then(|| joint_loads(em, ctx, j, &free, springs.as_ref()));
        let tau_prescribed_spring = springs.as_ref().and_then(|s| {
            (!presc.is_empty()).then(|| {
                let v: Vec<Val> = presc.iter().map(|&d| em.block(s, d, 0, 1, 1)).collect();
                em.vstack(&format!("{p}_prescribed_spring"), &v)
            })
        });
        let mut zeta = BMat::column(vec![h.zeta[0].clone(), h.zeta[1].clone()]);
        if let Some(rp) = &r_prescribed {
            let accel: Vec<Val> = plan
                .layout
                .prescribed
                .iter()
                .enumerate()
                .filter(|(_, x)| x.body == j)
                .map(|(i, _)| ctx.slice(em, &format!("{p}_prescribed_accel"), "prescribed", i, 1))
                .collect();
            let a = em.vstack(&format!("{p}_prescribed_accels"), &accel);
            let ra = BMat::mul(em, rp, &BMat::column(vec![a]));
            zeta = BMat::add(em, &zeta, &ra);
        }
        let zeta = name_blocks(em, &format!("{p}_zeta"), zeta);
        let on_body = body.joint.parent.body.is_some();
        let (mut nu_inv, mut pm, mut zv, mut bv) = (None, None, None, Vec::new());
        let mut y_opt = None;
        if let Some(rf) = &r_free {
            let rft = BMat::transpose(em, rf);
            let mr = BMat::mul(em, &m_hat, rf);
            let nu = BMat::mul(em, &rft, &mr).flatten(em, &format!("{p}_nu"));
            let ni = em.inverse(
                &format!("{p}_nu_inv"),
                &nu,
                symmetric,
                Failure::SingularMassMatrix,
            );
            let y = BMat::mul(
                em,
                &mr,
                &BMat {
                    rows: vec![ni.rows],
                    cols: vec![ni.cols],
                    b: vec![vec![ni.clone()]],
                },
            );
            let y = name_blocks(em, &format!("{p}_y"), y);
            nu_inv = Some(ni);
            y_opt = Some((y, rft));
        }
        if on_body {
            // P = M̂ − Y R_fᵀ M̂, z = x̂ − Y R_fᵀ x̂ + Y τ_f, B = Ĝ − Y R_fᵀ Ĝ.
            let reduce = |em: &mut Emitter, x: &BMat| -> BMat {
                match &y_opt {
                    Some((y, rft)) => {
                        let rx = BMat::mul(em, rft, x);
                        let yrx = BMat::mul(em, y, &rx);
                        BMat::sub(em, x, &yrx)
                    }
                    None => x.clone(),
                }
            };
            let mut pmat = reduce(em, &m_hat);
            let mut z = reduce(em, &x_hat);
            if let (Some((y, _)), Some(t)) = (&y_opt, &tau_free) {
                let yt = BMat::mul(em, y, &BMat::column(vec![t.clone()]));
                z = BMat::add(em, &z, &yt);
            }
            let selected = r_free.as_ref().and_then(selected_block);
            if let Some(i) = selected {
                // R_f selects block i (spherical, and free rotations or
                // translations): R_fᵀ P = P R_f = 0 and R_fᵀ z = τ_f hold
                // exactly. Computed, those blocks are cancellation noise of
                // size ε|M̂| that the parent's modal slopes (ψ ~ 10²) would
                // amplify level by level; written exactly, they cost nothing.
                for k in 0..pmat.rows.len() {
                    pmat.b[i][k] = em.zero(pmat.rows[i], pmat.cols[k]);
                    pmat.b[k][i] = em.zero(pmat.rows[k], pmat.cols[i]);
                }
                z.b[i][0] = tau_free.clone().expect("a selected block has free loads");
            }
            pm = Some(name_blocks(em, &format!("{p}_p"), pmat));
            zv = Some(name_blocks(em, &format!("{p}_z"), z));
            for (l, gl) in &g_hat {
                let mut bl = reduce(em, gl);
                if let Some(i) = selected {
                    bl.b[i][0] = em.zero(bl.rows[i], bl.cols[0]);
                }
                bv.push((*l, name_blocks(em, &format!("{p}_b"), bl)));
            }
        }
        let gamma = body.joint.parent.body.map(|_| {
            let map = node_map(em, kin.node(body.joint.parent));
            let k = kin.body(j);
            // D = [[C, Δ̃ C], [0, C]] (Eq. 70 without its sign; the reaction is −D L).
            let dc = em.skew(&k.transfer_offset);
            let dcc = em.mul(&dc, &k.transfer);
            let z = em.zero(3, 3);
            let d = BMat::new(vec![vec![k.transfer.clone(), dcc], vec![z, k.transfer.clone()]]);
            let gm = BMat::mul(em, &map, &d);
            name_blocks(em, &format!("{p}_gamma"), gm)
        });
        art[j] = Some(BodyArt {
            gamma,
            m_hat,
            x_hat: name_blocks(em, &format!("{p}_x_hat"), x_hat),
            g_hat,
            modal,
            r_free,
            nu_inv,
            tau_free,
            r_prescribed,
            tau_prescribed_spring,
            zeta,
            s_rot: h.s_rot.clone(),
            p: pm,
            z: zv,
            b: bv,
            symmetric,
        });
    }
    Articulated {
        bodies: art,
        directions: dirs,
    }
}

/// The block row that free columns R_f select, when R_f is the identity
/// there and zero elsewhere (spherical joints, free rotations).
fn selected_block(r: &BMat) -> Option<usize> {
    if r.cols.len() != 1 {
        return None;
    }
    let kinds: Vec<&Kind> = r.b.iter().map(|row| &row[0].kind).collect();
    let i = kinds.iter().position(|k| **k == Kind::Identity)?;
    kinds
        .iter()
        .enumerate()
        .all(|(k, kind)| k == i || **kind == Kind::Zero)
        .then_some(i)
}

/// Whether a joint prescribes one of its efficient rotation speeds, whose
/// projection S then survives in the parent's articulated inertia.
fn prescribes_rotation(model: &Model, b: BodyId) -> bool {
    let j = &model.bodies[b].joint;
    uses_rotational_speeds(&j.kind) && j.prescribed.iter().any(|&d| d < 3)
}

/// P S with S = diag(s_rot, I).
fn with_projection(em: &mut Emitter, p: &BMat, s_rot: &Val) -> BMat {
    let (z, i) = (em.zero(3, 3), em.identity(3));
    let s = BMat::new(vec![vec![s_rot.clone(), z.clone()], vec![z, i]]);
    BMat::mul(em, p, &s)
}

/// Names every variable block of a block matrix (for readable output and
/// for reading them in later passes).
fn name_blocks(em: &mut Emitter, hint: &str, m: BMat) -> BMat {
    let b =
        m.b.into_iter()
            .map(|row| row.into_iter().map(|v| em.name(hint, v)).collect())
            .collect();
    BMat {
        rows: m.rows,
        cols: m.cols,
        b,
    }
}

/// The body mass matrix (Eqs. 12–13) as constant blocks.
fn mass_blocks(em: &mut Emitter, ctx: &Ctx, j: BodyId) -> BMat {
    let b = &ctx.model.bodies[j];
    let p = b.name.as_str();
    let full = flexloop_model::modal::body_mass_matrix(&b.mass, &b.modal);
    let pt = parts(ctx, j);
    let mut rows = Vec::new();
    let mut r0 = 0;
    for (ri, r) in pt.iter().enumerate() {
        let mut row = Vec::new();
        let mut c0 = 0;
        for (ci, c) in pt.iter().enumerate() {
            let blk = full.view((r0, c0), (*r, *c)).into_owned();
            row.push(em.constant(&format!("{p}_mass_{ri}{ci}"), blk));
            c0 += c;
        }
        rows.push(row);
        r0 += r;
    }
    BMat::new(rows)
}

/// Joint springs and dampers on scalar coordinates: −k(θ − θ₀) − cθ̇ per dof.
fn joint_spring_loads(em: &mut Emitter, ctx: &Ctx, kin: &Kinematics, j: BodyId) -> Option<Val> {
    let b = &ctx.model.bodies[j];
    let s = b.joint.spring.as_ref()?;
    let slots = &ctx.plan.layout.bodies[j];
    let d = b.joint.kind.dofs();
    let theta = ctx.slice(
        em,
        &format!("{}_coordinates", b.name),
        "q",
        slots.joint_coordinates.start,
        d,
    );
    let rates = kin
        .body(j)
        .hinge
        .coordinate_rates
        .clone()
        .expect("scalar-coordinate joints have rates");
    let rest = em.constant(
        &format!("{}_spring_rest", b.name),
        DMatrix::from_column_slice(d, 1, &s.rest),
    );
    let k = em.constant(
        &format!("{}_spring_stiffness", b.name),
        DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&s.stiffness)),
    );
    let c = em.constant(
        &format!("{}_spring_damping", b.name),
        DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&s.damping)),
    );
    let dt = em.sub(&theta, &rest);
    let kd = em.mul(&k, &dt);
    let cr = em.mul(&c, &rates);
    let sum = em.add(&kd, &cr);
    let load = em.neg(&sum);
    Some(em.name(&format!("{}_spring_load", b.name), load))
}

/// τ_f: actuator inputs and spring loads on the free dofs.
fn joint_loads(em: &mut Emitter, ctx: &Ctx, j: BodyId, free: &[usize], springs: Option<&Val>) -> Val {
    let b = &ctx.model.bodies[j];
    let parts: Vec<Val> = free
        .iter()
        .map(|&d| {
            let input = ctx
                .plan
                .layout
                .inputs
                .iter()
                .find(|i| i.source == InputSource::Actuator { body: j, dof: d });
            let act = match input {
                Some(i) => ctx.slice(em, &format!("{}_actuator", b.name), "inputs", i.index, 1),
                None => em.scalar(0.0),
            };
            match springs {
                Some(s) => {
                    let sd = em.block(s, d, 0, 1, 1);
                    em.add(&act, &sd)
                }
                None => act,
            }
        })
        .collect();
    let t = em.vstack(&format!("{}_tau", b.name), &parts);
    em.name(&format!("{}_tau", b.name), t)
}
