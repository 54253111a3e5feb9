//! The λ pass (paper Eqs. 94–115, A10–A25): the accelerations of the
//! bodies the loops reach as F + H λ, then the acceleration constraints
//! 𝒜 λ = r of Eq. 115, solved for λ.

use super::Ctx;
use super::articulated::{Articulated, BodyArt, loop_bodies};
use super::kinematics::Kinematics;
use super::loops::{Directions, true_omega};
use crate::ir::{Mat, Pass, linalg, region};
use flexloop_model::NodeRef;
use std::collections::BTreeSet;

/// S applied to the rotation rows of a 6-row matrix.
pub fn project(v: &Mat, s_rot: &Mat) -> Mat {
    Mat::vstack(&[&(s_rot * &v.rows_at(0, 3)), &v.rows_at(3, 3)])
}

/// The columns of all constraint rows from per-loop blocks (zero where a
/// loop does not reach).
pub fn all_loops(ctx: &Ctx, rows: usize, g: &[(usize, Mat)]) -> Mat {
    let mut out = Mat::zeros(rows, ctx.plan.layout.constraint_rows);
    for (l, gl) in g {
        out.set_block(0, ctx.plan.layout.constraints[*l].start, gl);
    }
    out
}

/// A node's acceleration along directions gᵀ (ground axes) as an affine
/// map of its body's ẇ: (gᵀ A, gᵀ κ) with a = A ẇ + κ. Translation:
/// a = C([X_Q, 1, φ] ẇ + Ẋ_Q ω + (ω + δ) × v^Q); rotation: α = C([P_Q, 0, ψ] ẇ +
/// ω̇^Q⁰ + (ω + δ) × ω^Q). The rate of C is C (ω + δ)~, the true one, as
/// the rows differentiate it.
fn node_accel(kin: &Kinematics, r: NodeRef, gt: &Mat, linear: bool) -> (Mat, Mat) {
    let b = r.body.expect("loop ends on bodies");
    let (k, node) = (kin.body(b), kin.node(r));
    let gc = gt * &k.rotation;
    let w = true_omega(kin, b);
    let (mut row, rem) = if linear {
        (
            vec![node.lever.clone(), Mat::identity(3)],
            &node.velocity_dot0_b + w.cross(&node.velocity_b),
        )
    } else {
        (
            vec![node.p.clone(), Mat::zeros(3, 3)],
            &node.omega_dot0_b + w.cross(&node.omega_b),
        )
    };
    row.extend(if linear {
        node.phi.clone()
    } else {
        node.psi.clone()
    });
    let map = Mat::hstack(&row.iter().collect::<Vec<_>>());
    (&gc * &map, &gc * &rem)
}

/// ẇ = F + H λ of a body from its parent's, by the final forward pass
/// with λ left symbolic (Eqs. 103–114).
fn accelerations_in_lambda(ctx: &Ctx, a: &BodyArt, parent: Option<&(Mat, Mat)>) -> (Mat, Mat) {
    let m = ctx.plan.layout.constraint_rows;
    let (af, ah) = match (parent, &a.gamma) {
        (Some((fc, hc)), Some(gamma)) => (
            project(&gamma.apply_t(fc), &a.s_rot),
            project(&gamma.apply_t(hc), &a.s_rot),
        ),
        _ => (Mat::zeros(6, 1), Mat::zeros(6, m)),
    };
    let af = af + &a.zeta;
    let (mut vf, mut vh) = (af.clone(), ah.clone());
    if let Some(j) = &a.joint {
        let gp = all_loops(ctx, j.r_free.cols(), &j.g);
        vf = &af + &j.r_free * &j.schur.back(&-&j.x, &af);
        vh = &ah + &j.r_free * &j.schur.back(&gp, &ah);
    }
    match &a.modal {
        Some(md) => {
            let g2 = all_loops(ctx, md.b2.rows(), &md.g2);
            let sf = md.schur.back(&-&md.b2, &vf);
            let sh = md.schur.back(&g2, &vh);
            (Mat::vstack(&[&vf, &sf]), Mat::vstack(&[&vh, &sh]))
        }
        None => (vf, vh),
    }
}

/// The acceleration constraints of every loop as rows 𝒜 x = r, given each
/// body's ẇ as an affine map F + H x of the unknowns x (`cols` of them;
/// `None` for bodies no loop reaches), in `pass`: row by row,
/// gᵀ(a_b − a_a) + ġᵀ(v_b − v_a) = 0 with a = A ẇ + κ (Eq. 115).
pub fn acceleration_constraints(
    ctx: &Ctx,
    kin: &Kinematics,
    directions: &[Directions],
    affine: &[Option<(Mat, Mat)>],
    cols: usize,
    pass: Pass,
) -> (Mat, Mat) {
    let (mut a_rows, mut r_rows) = (Vec::new(), Vec::new());
    for (l, lp) in ctx.model.loops.iter().enumerate() {
        region(pass, &lp.name, "acceleration constraints (Eq. 115)");
        let d = &directions[l];
        let (na, nb) = (kin.node(lp.a), kin.node(lp.b));
        for (g, gd, linear, (xa, xb)) in [
            (&d.trans, &d.trans_rate, true, (&na.velocity, &nb.velocity)),
            (&d.rot, &d.rot_rate, false, (&na.omega, &nb.omega)),
        ] {
            let (Some(g), Some(gd)) = (g, gd) else { continue };
            let gt = g.t();
            let mut rhs = gd.t() * (xb - xa);
            let mut coef = Mat::zeros(g.cols(), cols);
            for (end, sign) in [(lp.b, 1.0), (lp.a, -1.0)] {
                let Some(body) = end.body else { continue };
                let (map, rem) = node_accel(kin, end, &gt, linear);
                let (fb, hb) = affine[body].as_ref().expect("loop ends are reached");
                rhs += (&map * fb + rem) * sign;
                coef += &map * hb * sign;
            }
            a_rows.push(coef);
            r_rows.push(-rhs);
        }
    }
    (
        Mat::vstack(&a_rows.iter().collect::<Vec<_>>()),
        Mat::vstack(&r_rows.iter().collect::<Vec<_>>()),
    )
}

/// The λ pass: λ from 𝒜 λ = r, and 𝒜's numerical rank (1×1).
pub fn loop_forces(ctx: &Ctx, kin: &Kinematics, art: &Articulated) -> (Mat, Mat) {
    let (model, plan) = (ctx.model, ctx.plan);
    let m = plan.layout.constraint_rows;
    let reach: BTreeSet<usize> = (0..model.loops.len())
        .flat_map(|l| loop_bodies(model, plan, l))
        .collect();
    let mut fh: Vec<Option<(Mat, Mat)>> = (0..model.bodies.len()).map(|_| None).collect();
    for &j in plan.order.iter().filter(|j| reach.contains(j)) {
        let p = model.bodies[j].name.as_str();
        region(Pass::LoopForces, p, "accelerations as F + H λ (Eqs. 103–114)");
        let parent = plan.parent[j].map(|c| fh[c].as_ref().expect("parents of reached bodies are reached"));
        let (f, h) = accelerations_in_lambda(ctx, art.body(j), parent);
        fh[j] = Some((
            f.name(p, "accel_free", "Eq. 103"),
            h.name(p, "accel_lambda", "Eq. 103"),
        ));
    }
    let (amat, rvec) = acceleration_constraints(ctx, kin, &art.directions, &fh, m, Pass::LoopForces);
    let amat = amat.name("loops", "constraint_matrix", "Eq. 115");
    let rvec = rvec.name("loops", "constraint_rhs", "Eq. 115");
    // 𝒜 = A_c M⁻¹ A_cᵀ in effect; prescribed motion makes it unsymmetric.
    // Redundant rows (a planar linkage closed by a revolute loop, Bricard's
    // linkage) make it singular: the rank-revealing solve drops the rows
    // implied by the others and returns the minimum-norm λ; U̇ is unique.
    // Held: U̇ is differentiated with respect to λ (M⁻¹A_cᵀ = ∂U̇/∂λ).
    let (lambda, rank) = linalg::solve_rank_revealing(&amat, &rvec);
    (
        lambda.held().name("loops", "lambda", "Eq. 115"),
        rank.name("loops", "rank", "Eq. 115"),
    )
}
