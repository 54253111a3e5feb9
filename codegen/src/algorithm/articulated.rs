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
//! Eliminating σ (Eqs. 53, 66, 74) leaves M̂ ν̇ + x̂ = L + Ĝ λ; the free
//! joint speeds then follow from R_fᵀ L = τ_f (Eq. 57), which gives
//! P = M̂ − M̂R_f ν⁻¹R_fᵀM̂, z = x̂ − M̂R_f ν⁻¹(R_fᵀx̂ − τ_f),
//! B = Ĝ − M̂R_f ν⁻¹R_fᵀĜ with ν = R_fᵀM̂R_f (Eqs. 58–64, 80). Both
//! eliminations are Schur complements ([`Schur`]). Prescribed speeds enter
//! ζ' = ζ + R_p u̇_p.

use super::Ctx;
use super::kinematics::Kinematics;
use super::loads::{NodeLoad, bias, node_loads, node_map};
use super::loops::{Directions, directions};
use super::schur::Schur;
use crate::ir::{Field, Id, Mat, Pass, region, with};
use flexloop_model::topology::InputSource;
use flexloop_model::{BodyId, JointKind, Model, Plan};
use nalgebra::DMatrix;
use std::collections::BTreeSet;

/// The modal elimination of a body: σ̇ = 𝕄₂₂⁻¹(𝔾₂λ − b₂ − 𝕄₂₁ν̇).
pub struct ModalArt {
    pub schur: Schur,
    /// b₂ and the modal rows of 𝔾 per loop, prepared for [`Schur::back`].
    pub b2: Mat,
    pub g2: Vec<(usize, Mat)>,
}

/// The elimination of the free joint speeds:
/// u̇_f = ν⁻¹(τ_f − R_fᵀ(M̂α̂ + x̂ − Ĝλ)).
pub struct JointArt {
    /// R_f, 6 × free dofs.
    pub r_free: Mat,
    pub schur: Schur,
    /// R_fᵀx̂ − τ_f and R_fᵀĜ per loop, prepared for [`Schur::back`].
    pub x: Mat,
    pub g: Vec<(usize, Mat)>,
}

/// How a body hangs from its parent: Γ = [Z_Q; Φ_Qᵀ] D, kept as its two
/// factors (the node map is mostly constant).
pub struct Gamma {
    /// [Z_Q; Φ_Qᵀ] of the parent node, (6 + n_parent) × 6.
    pub map: Mat,
    /// D = [[C, Δ̃C], [0, C]] (Eq. 70 without its sign; the reaction is −D L).
    pub d: Mat,
}

impl Gamma {
    /// Γ x.
    pub fn apply(&self, x: &Mat) -> Mat {
        &self.map * &(&self.d * x)
    }

    /// Γᵀ x.
    pub fn apply_t(&self, x: &Mat) -> Mat {
        self.d.t() * (self.map.t() * x)
    }

    /// Γ P Γᵀ, symmetric node for node when P is.
    pub fn congruence(&self, p: &Mat, symmetric: bool) -> Mat {
        if symmetric {
            self.map.congruence(&self.d.congruence(p))
        } else {
            &self.map * &(&self.d * p * self.d.t()) * self.map.t()
        }
    }
}

/// What the forward passes need of one body.
pub struct BodyArt {
    /// `None` for bodies on ground.
    pub gamma: Option<Gamma>,
    pub m_hat: Mat,
    pub x_hat: Mat,
    /// Ĝ per loop (λ rows of that loop).
    pub g_hat: Vec<(usize, Mat)>,
    pub modal: Option<ModalArt>,
    pub joint: Option<JointArt>,
    /// R_p and the spring loads on the prescribed dofs.
    pub r_prescribed: Option<Mat>,
    pub tau_prescribed_spring: Option<Mat>,
    /// ζ' = ζ + R_p u̇_p.
    pub zeta: Mat,
    pub s_rot: Mat,
    /// For the parent: P, z, B.
    pub p: Option<Mat>,
    pub z: Option<Mat>,
    pub b: Vec<(usize, Mat)>,
    /// Whether 𝕄 is symmetric (prescribed rotations below make it not).
    pub symmetric: bool,
}

pub struct Articulated {
    pub bodies: Vec<Option<BodyArt>>,
    /// Constrained directions of each loop (ground axes).
    pub directions: Vec<Directions>,
    /// Parents whose children's inertias Γ P S Γᵀ are held for
    /// [`Self::redirect`]: the parent, its held 𝕄-bias b, the inertias.
    held: Vec<(BodyId, Mat, Vec<Mat>)>,
}

impl Articulated {
    pub fn body(&self, b: BodyId) -> &BodyArt {
        self.bodies[b].as_ref().expect("processed")
    }

    /// Moves the tangents of the held child inertias into their parents'
    /// biases, times the parents' accelerations ẇ (`wdot`, by body):
    /// 𝕄ẇ + b = [L; 0] + 𝔾λ (Eqs. 69, 72) is linear in 𝕄 and b together
    /// and the outputs depend on 𝕄 only through its solution, so δ(ΓPSΓᵀ)
    /// may enter as δb = δ(ΓPSΓᵀ) ẇ ([`crate::ir::redirect`]). A joint
    /// coordinate's tangents then reach its ancestors through their biases
    /// alone, not their articulated inertias and eliminations.
    pub fn redirect(&self, wdot: &[Option<Mat>]) {
        for (j, b, inertias) in &self.held {
            let w = wdot[*j].as_ref().expect("every body's acceleration");
            with(|g| {
                for c in inertias {
                    g.redirect(c.ids(), b.ids(), w.ids());
                }
            });
        }
    }
}

/// Whether a body's children's `inertias` are held for
/// [`Articulated::redirect`]: in Jacobian traces, when each entry of the
/// bias `b` is a node that can take a tangent and none is (up to its sign)
/// an entry of an inertia, whose held node would then both drop and take
/// tangents. Loops keep the identity: at fixed λ the tree's accelerations
/// are unique, and λ's tangent (the loop solve's, dλ = 𝒜⁺(dB − d𝒜 λ))
/// reads the tangents only through the constraint accelerations at fixed
/// λ, redundant rows or not.
fn redirects_inertias(ctx: &Ctx, b: &Mat, inertias: &[Mat]) -> bool {
    ctx.jacobian
        && !inertias.is_empty()
        && with(|g| {
            let coefficients: BTreeSet<Id> = inertias
                .iter()
                .flat_map(|c| c.ids().iter().map(|&x| g.unnegated(x)))
                .collect();
            b.ids()
                .iter()
                .all(|&x| !g.op(x).is_constant() && !coefficients.contains(&g.unnegated(x)))
        })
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

fn uses_rotational_speeds(kind: &JointKind) -> bool {
    matches!(
        kind,
        JointKind::Revolute { .. } | JointKind::Hooke { .. } | JointKind::Spherical | JointKind::Free
    )
}

/// Whether a joint prescribes one of its efficient rotation speeds, whose
/// projection S then survives in the parent's articulated inertia
/// (customary relative rates have S = I; a free joint's ω stays absolute).
fn prescribes_rotation(ctx: &Ctx, b: BodyId) -> bool {
    let j = &ctx.model.bodies[b].joint;
    let absolute = !ctx.customary() || matches!(j.kind, JointKind::Free);
    absolute && uses_rotational_speeds(&j.kind) && j.prescribed.iter().any(|&d| d < 3)
}

/// The rows R_f selects when it is a selection (columns of the identity:
/// spherical joints, axis-aligned revolute and slider joints). There
/// R_fᵀP = 0, R_fᵀz = τ_f and R_fᵀB = 0 hold exactly: computed, those rows
/// are cancellation noise of size ε|M̂| that a parent's modal slopes
/// (ψ ~ 10²) amplify level by level; written exactly, they cost nothing.
fn selected_rows(r: &Mat) -> Option<Vec<usize>> {
    (0..r.cols())
        .map(|c| {
            let col: Vec<Id> = (0..r.rows()).map(|i| r.id(i, c)).collect();
            let ones: Vec<usize> = (0..col.len()).filter(|&i| col[i] == Id::ONE).collect();
            (ones.len() == 1 && col.iter().filter(|&&x| x != Id::ZERO).count() == 1).then(|| ones[0])
        })
        .collect()
}

/// The joint's loads: actuator inputs and springs on the free dofs (τ_f),
/// and the springs on the prescribed ones.
pub(super) fn joint_loads(
    ctx: &Ctx,
    kin: &Kinematics,
    j: BodyId,
    free: &[usize],
    presc: &[usize],
) -> (Mat, Option<Mat>) {
    let b = &ctx.model.bodies[j];
    let springs = b.joint.spring.as_ref().map(|s| {
        // −k(θ − θ₀) − cθ̇ per dof.
        let slots = &ctx.plan.layout.bodies[j];
        let d = b.joint.kind.dofs();
        let theta = Mat::input(Field::Q, slots.joint_coordinates.start, d);
        let rates = kin
            .body(j)
            .hinge
            .coordinate_rates
            .clone()
            .expect("scalar-coordinate joints have rates");
        let rest = Mat::konst(&DMatrix::from_column_slice(d, 1, &s.rest));
        let k = Mat::konst(&DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(
            &s.stiffness,
        )));
        let c = Mat::konst(&DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(
            &s.damping,
        )));
        (-(k * (theta - rest) + c * rates)).name(&b.name, "spring_load", "Eq. 16")
    });
    let tau: Vec<Id> = free
        .iter()
        .map(|&d| {
            let input = ctx
                .plan
                .layout
                .inputs
                .iter()
                .find(|i| i.source == InputSource::Actuator { body: j, dof: d });
            let act = match input {
                Some(i) => Mat::input(Field::Inputs, i.index, 1),
                None => Mat::zeros(1, 1),
            };
            match &springs {
                Some(s) => (act + s.el(d)).s(),
                None => act.s(),
            }
        })
        .collect();
    let tau = Mat::from_ids(free.len(), 1, tau).name(&b.name, "tau", "Eq. 57");
    let presc = springs
        .filter(|_| !presc.is_empty())
        .map(|s| s.select_rows(presc));
    (tau, presc)
}

/// Γ of body j: the parent node's map and D.
pub(super) fn gamma(kin: &Kinematics, ctx: &Ctx, j: BodyId) -> Option<Gamma> {
    let body = &ctx.model.bodies[j];
    body.joint.parent.body?;
    let p = body.name.as_str();
    let map = node_map(kin.node(body.joint.parent));
    let k = kin.body(j);
    let dcc = k.transfer_offset.skew() * &k.transfer;
    let d =
        Mat::grid(&[vec![&k.transfer, &dcc], vec![&Mat::zeros(3, 3), &k.transfer]]).name(p, "d", "Eq. 70");
    Some(Gamma { map, d })
}

pub fn articulated(ctx: &Ctx, kin: &Kinematics) -> Articulated {
    let (model, plan) = (ctx.model, ctx.plan);
    region(
        Pass::Articulated,
        "loads",
        "loop directions, node loads and springs (Eqs. 24–25)",
    );
    let dirs: Vec<Directions> = (0..model.loops.len()).map(|l| directions(ctx, kin, l)).collect();
    let loads: Vec<NodeLoad> = node_loads(ctx, kin);
    let active: Vec<BTreeSet<BodyId>> = (0..model.loops.len())
        .map(|l| loop_bodies(model, plan, l))
        .collect();
    let mut art: Vec<Option<BodyArt>> = (0..model.bodies.len()).map(|_| None).collect();
    let mut held = Vec::new();
    for &j in plan.order.iter().rev() {
        let body = &model.bodies[j];
        let p = body.name.as_str();
        let n = body.modal.modes();
        region(
            Pass::Articulated,
            p,
            "articulated inertia, bias and loop coefficients (Eqs. 53–80, A6–A9)",
        );
        let mut m = super::floating::mass_matrix(ctx, kin, j);
        let mut b = bias(ctx, kin, j, &loads);
        // Loop forces on this body (λ acts on end b, −λ on end a).
        let mut g: Vec<(usize, Mat)> = Vec::new();
        for (l, lp) in model.loops.iter().enumerate() {
            if !active[l].contains(&j) {
                continue;
            }
            let mut acc = Mat::zeros(6 + n, plan.layout.constraints[l].len());
            for (end, sign) in [(lp.b, 1.0), (lp.a, -1.0)] {
                if end.body == Some(j) {
                    acc += node_map(kin.node(end)) * dirs[l].body_load(&kin.body(j).rotation, sign);
                }
            }
            g.push((l, acc));
        }
        // Fold in the children: biases and loop coefficients, then inertias.
        let mut symmetric = true;
        for &c in &plan.children[j] {
            let ca = art[c]
                .as_ref()
                .expect("children precede parents in reverse order");
            let gamma = ca.gamma.as_ref().expect("a child of a body has Γ");
            symmetric &= ca.symmetric && !prescribes_rotation(ctx, c);
            let (pc, zc) = (ca.p.as_ref().expect("P"), ca.z.as_ref().expect("z"));
            b += gamma.apply(&(pc * &ca.zeta + zc));
            for (l, bl) in &ca.b {
                let slot = g
                    .iter_mut()
                    .find(|(x, _)| x == l)
                    .expect("a child's loop is active at its parent");
                slot.1 += gamma.apply(bl);
            }
        }
        let inertias: Vec<Mat> = plan.children[j]
            .iter()
            .map(|&c| {
                let ca = art[c].as_ref().expect("folded above");
                let gamma = ca.gamma.as_ref().expect("a child of a body has Γ");
                let projected = prescribes_rotation(ctx, c);
                let pc = ca.p.as_ref().expect("P");
                let ps = if projected {
                    // P S with S = diag(s_rot, I).
                    pc * &Mat::grid(&[
                        vec![&ca.s_rot, &Mat::zeros(3, 3)],
                        vec![&Mat::zeros(3, 3), &Mat::identity(3)],
                    ])
                } else {
                    pc.clone()
                };
                gamma.congruence(&ps, ca.symmetric && !projected)
            })
            .collect();
        let redirect = redirects_inertias(ctx, &b, &inertias);
        let inertias: Vec<Mat> = if redirect {
            inertias
                .iter()
                .map(|c| c.map(|g, x| g.hold_below_sign(x)))
                .collect()
        } else {
            inertias
        };
        for c in &inertias {
            m += c;
        }
        if redirect {
            b = b.map(|g, x| g.hold_below_sign(x));
            held.push((j, b.clone(), inertias));
        }
        debug_assert!(
            !symmetric || m.is_symmetric(),
            "𝕄 of `{p}` is symmetric node for node"
        );
        // Eliminate the modes (Eqs. 53–56, 66–74).
        let (m_hat, x_hat, g_hat, modal) = if n > 0 {
            let schur = Schur::new(
                &m.block(6, 6, n, n),
                &m.block(0, 6, 6, n),
                &m.block(6, 0, n, 6),
                symmetric,
                (p, "modal", "Eqs. 53–56"),
            );
            let m_hat = schur.complement(&m.block(0, 0, 6, 6));
            let b2 = schur.prepare(&b.rows_at(6, n)).name(p, "modal_bias", "Eq. 56");
            let x_hat = schur.reduce(&b.rows_at(0, 6), &b2);
            let mut g_hat = Vec::new();
            let mut g2 = Vec::new();
            // Every loop's columns at once: one elimination of all of them.
            if !g.is_empty() {
                let all = Mat::hstack(&g.iter().map(|(_, gl)| gl).collect::<Vec<_>>());
                let gm = schur.prepare(&all.rows_at(6, n)).name(p, "modal_loop", "Eq. A8");
                let gh = schur.reduce(&all.rows_at(0, 6), &gm);
                let mut c0 = 0;
                for (l, gl) in &g {
                    let w = gl.cols();
                    g_hat.push((*l, gh.cols_at(c0, w)));
                    g2.push((*l, gm.cols_at(c0, w)));
                    c0 += w;
                }
            }
            (m_hat, x_hat, g_hat, Some(ModalArt { schur, b2, g2 }))
        } else {
            (m, b, g, None)
        };
        let m_hat = m_hat.name(p, "m_hat", "Eq. 56");
        let x_hat = x_hat.name(p, "x_hat", "Eq. 56");
        let g_hat: Vec<(usize, Mat)> = g_hat
            .into_iter()
            .map(|(l, x)| (l, x.name(p, "g_hat", "Eq. A8")))
            .collect();
        // Joint: working loads, free and prescribed columns.
        let h = &kin.body(j).hinge;
        let presc: Vec<usize> = body.joint.prescribed.clone();
        let free: Vec<usize> = (0..body.joint.kind.dofs())
            .filter(|d| !presc.contains(d))
            .collect();
        let r_free =
            h.r.as_ref()
                .filter(|_| !free.is_empty())
                .map(|r| r.select_cols(&free));
        let r_prescribed =
            h.r.as_ref()
                .filter(|_| !presc.is_empty())
                .map(|r| r.select_cols(&presc));
        let (tau, tau_prescribed_spring) = joint_loads(ctx, kin, j, &free, &presc);
        let mut zeta = h.zeta.clone();
        if let Some(rp) = &r_prescribed {
            let accel: Vec<Id> = plan
                .layout
                .prescribed
                .iter()
                .enumerate()
                .filter(|(_, x)| x.body == j)
                .map(|(i, _)| Mat::input(Field::Prescribed, i, 1).s())
                .collect();
            zeta += rp * &Mat::from_ids(accel.len(), 1, accel);
        }
        // A body on ground: the ground's acceleration −g in its joint's
        // axes, S Dᵀ(0, −g) = (0, −Tᵀg) ([`Ctx::ground_falls`]).
        let g = Mat::konst(&model.gravity);
        if ctx.ground_falls() && plan.parent[j].is_none() && !g.is_zero() {
            let fall = -(kin.body(j).transfer.t() * &g);
            zeta += Mat::vstack(&[&Mat::zeros(3, 1), &fall]);
        }
        let zeta = zeta.name(p, "zeta_prescribed", "Eqs. 42–48");
        let joint = r_free.map(|rf| {
            let rft = rf.t();
            let mr = &m_hat * &rf;
            let nu = if symmetric {
                rft.congruence(&m_hat)
            } else {
                &rft * &mr
            };
            let schur = Schur::new(
                &nu.name(p, "nu", "Eq. 57"),
                &mr,
                &(&rft * &m_hat),
                symmetric,
                (p, "nu", "Eq. 57"),
            );
            let x = schur
                .prepare(&(&rft * &x_hat - &tau))
                .name(p, "joint_bias", "Eq. 57");
            let g = g_hat
                .iter()
                .map(|(l, gl)| (*l, schur.prepare(&(&rft * gl)).name(p, "joint_loop", "Eq. A9")))
                .collect();
            JointArt {
                r_free: rf,
                schur,
                x,
                g,
            }
        });
        let (mut pm, mut zv, mut bv) = (None, None, Vec::new());
        if body.joint.parent.body.is_some() {
            let (mut pmat, mut z) = match &joint {
                Some(ja) => (ja.schur.complement(&m_hat), ja.schur.reduce(&x_hat, &ja.x)),
                None => (m_hat.clone(), x_hat.clone()),
            };
            let mut bl: Vec<(usize, Mat)> = match &joint {
                Some(ja) => g_hat
                    .iter()
                    .zip(&ja.g)
                    .map(|((l, gl), (_, jg))| (*l, ja.schur.reduce(gl, jg)))
                    .collect(),
                None => g_hat.clone(),
            };
            if let Some(rows) = joint.as_ref().and_then(|ja| selected_rows(&ja.r_free)) {
                for (k, &i) in rows.iter().enumerate() {
                    pmat.set_block(i, 0, &Mat::zeros(1, 6));
                    pmat.set_block(0, i, &Mat::zeros(6, 1));
                    z.set_block(i, 0, &tau.el(k));
                    for (_, x) in bl.iter_mut() {
                        x.set_block(i, 0, &Mat::zeros(1, x.cols()));
                    }
                }
            }
            pm = Some(pmat.name(p, "p", "Eq. 60"));
            zv = Some(z.name(p, "z", "Eq. 60"));
            bv = bl
                .into_iter()
                .map(|(l, x)| (l, x.name(p, "b", "Eq. 79")))
                .collect();
        }
        art[j] = Some(BodyArt {
            gamma: gamma(kin, ctx, j),
            m_hat,
            x_hat,
            g_hat,
            modal,
            joint,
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
        held,
    }
}
