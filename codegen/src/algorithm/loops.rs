//! Loop closure (paper Secs. IV–V): the constrained directions of each cut
//! joint and the closure residuals p(q) and A_c U, with the same
//! definitions as the reference (see `flexloop_reference`'s constraints).

use super::Ctx;
use super::kinematics::{Kinematics, NodeKin};
use crate::ir::{Field, Id, Mat, Pass, region};
use flexloop_model::{LoopKind, NodeRef};
use nalgebra::{DMatrix, Vector3};

/// Constrained directions of one loop in ground axes (columns), and their rates.
pub struct Directions {
    pub trans: Option<Mat>,
    pub rot: Option<Mat>,
    pub trans_rate: Option<Mat>,
    pub rot_rate: Option<Mat>,
    pub t: usize,
    pub r: usize,
}

impl Directions {
    /// The load of a unit λ on a body, in its axes: [[0, Cᵀ G_rot], [Cᵀ G_trans, 0]]
    /// (torques from rotation rows, forces from translation rows), times `sign`.
    pub fn body_load(&self, rotation: &Mat, sign: f64) -> Mat {
        let rt = rotation.t();
        let part = |g: &Option<Mat>, n: usize| match g {
            Some(g) => &rt * g * sign,
            None => Mat::zeros(3, n),
        };
        let (ft, tr) = (part(&self.trans, self.t), part(&self.rot, self.r));
        Mat::grid(&[
            vec![&Mat::zeros(3, self.t), &tr],
            vec![&ft, &Mat::zeros(3, self.r)],
        ])
    }
}

/// The true rotation rate of a body (body axes): ω + δ.
pub fn true_omega(kin: &Kinematics, b: usize) -> Mat {
    let k = kin.body(b);
    &k.omega + &k.omega_error
}

/// d/dt of a node frame (ground axes): C ((ω + δ)~ N + Ṅ).
fn frame_rate(kin: &Kinematics, r: NodeRef, node: &NodeKin) -> Mat {
    match r.body {
        None => Mat::zeros(3, 3),
        Some(b) => {
            &kin.body(b).rotation * &(true_omega(kin, b).skew() * &node.local_frame + &node.local_frame_rate)
        }
    }
}

fn columns(v: &[Vector3<f64>]) -> Mat {
    Mat::konst(&DMatrix::from_fn(3, v.len(), |i, k| v[k][i]))
}

pub fn directions(ctx: &Ctx, kin: &Kinematics, l: usize) -> Directions {
    let lp = &ctx.model.loops[l];
    let a = kin.node(lp.a);
    let ra = frame_rate(kin, lp.a, a);
    let (t_dirs, r_dirs) = (lp.kind.translation_directions(), lp.kind.rotation_directions());
    let (mut trans, mut trans_rate, mut rot, mut rot_rate) = (None, None, None, None);
    if !t_dirs.is_empty() {
        let d = columns(&t_dirs);
        trans = Some((&a.frame * &d).name(&lp.name, "g_trans", "Eq. 115"));
        trans_rate = Some(&ra * &d);
    }
    if let LoopKind::Hooke { axes } = &lp.kind {
        // n = (C_a h₁) × (C_b C₀ᵀ h₂) follows the cross-piece; so does its rate.
        let b = kin.node(lp.b);
        let rb = frame_rate(kin, lp.b, b);
        let h1 = Mat::konst(&axes[0]);
        let c2 = Mat::konst(&(lp.rotation.matrix().transpose() * axes[1]));
        let (ah, bh) = (&a.frame * &h1, &b.frame * &c2);
        rot = Some(ah.cross(&bh).name(&lp.name, "g_rot", "Eq. 115"));
        rot_rate = Some((&ra * &h1).cross(&bh) + ah.cross(&(&rb * &c2)));
    } else if !r_dirs.is_empty() {
        let d = columns(&r_dirs);
        rot = Some((&a.frame * &d).name(&lp.name, "g_rot", "Eq. 115"));
        rot_rate = Some(&ra * &d);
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

/// The loads of λ on each loop's node b in ground axes, 6 rows per loop:
/// force Σ g_trans,i λ_i (N), then moment Σ g_rot,i λ_i (N·m); node a bears
/// the opposite. λ enters M U̇ = F + A_cᵀλ with the rows gᵀ(v_b − v_a) and
/// gᵀ(ω_b − ω_a), so by virtual power this is the load λ puts on b.
pub fn loop_loads(ctx: &Ctx, kin: &Kinematics) -> Mat {
    region(Pass::Kinematics, "loops", "loop loads in ground axes");
    let lambda = Mat::input(Field::Lambda, 0, ctx.plan.layout.constraint_rows);
    let mut ids = Vec::new();
    for (l, range) in ctx.plan.layout.constraints.iter().enumerate() {
        let d = directions(ctx, kin, l);
        let part = |g: &Option<Mat>, start: usize, n: usize| match g {
            Some(g) => g * &lambda.rows_at(start, n),
            None => Mat::zeros(3, 1),
        };
        ids.extend_from_slice(part(&d.trans, range.start, d.t).ids());
        ids.extend_from_slice(part(&d.rot, range.start + d.t, d.r).ids());
    }
    Mat::from_ids(ids.len(), 1, ids).name("loops", "loads", "loop loads")
}

/// The skew part of a 3×3 matrix as a vector: (m₂₁, m₀₂, m₁₀).
fn vee(m: &Mat) -> Mat {
    Mat::from_ids(3, 1, vec![m.id(2, 1), m.id(0, 2), m.id(1, 0)])
}

/// p(q) and A_c U of every loop.
pub struct Closure {
    pub residual: Mat,
    pub velocity: Mat,
}

/// The closure pass: p(q) and A_c U.
pub fn closure(ctx: &Ctx, kin: &Kinematics) -> Closure {
    let m = ctx.plan.layout.constraint_rows;
    let (mut residual, mut velocity) = (vec![Id::ZERO; m], vec![Id::ZERO; m]);
    for (l, lp) in ctx.model.loops.iter().enumerate() {
        region(Pass::Closure, &lp.name, "loop closure p(q) and A_c U");
        let d = directions(ctx, kin, l);
        let (a, b) = (kin.node(lp.a), kin.node(lp.b));
        let mut row = ctx.plan.layout.constraints[l].start;
        let put = |out: &mut Vec<Id>, row: usize, v: &Mat| out[row..row + v.rows()].copy_from_slice(v.ids());
        if let Some(g) = &d.trans {
            let gt = g.t();
            put(&mut residual, row, &(&gt * &(&b.position - &a.position)));
            put(&mut velocity, row, &(&gt * &(&b.velocity - &a.velocity)));
            row += d.t;
        }
        if let Some(g) = &d.rot {
            put(&mut velocity, row, &(g.t() * (&b.omega - &a.omega)));
            // R = C_aᵀ C_b C₀ᵀ (identity when closed at zero relative rotation).
            let c0t = Mat::konst(&lp.rotation.matrix().transpose());
            let r = (a.frame.t() * &b.frame * c0t).name(&lp.name, "relative", "loop closure");
            let dirs = lp.kind.rotation_directions();
            let p = match (&lp.kind, dirs.len()) {
                (LoopKind::Hooke { axes }, _) => -Mat::konst(&axes[0]).dot(&(&r * &Mat::konst(&axes[1]))),
                (_, 2) => {
                    let rh = &r * &Mat::konst(&dirs[0].cross(&dirs[1]));
                    let x = -Mat::konst(&dirs[1]).dot(&rh);
                    let y = Mat::konst(&dirs[0]).dot(&rh);
                    Mat::vstack(&[&x, &y])
                }
                _ => {
                    let v = vee(&(&r - r.t())) * 0.5;
                    Mat::konst(&DMatrix::from_fn(dirs.len(), 3, |k, i| dirs[k][i])) * v
                }
            };
            put(&mut residual, row, &p);
        }
    }
    Closure {
        residual: Mat::from_ids(m, 1, residual).name("loops", "residual", "loop closure"),
        velocity: Mat::from_ids(m, 1, velocity).name("loops", "velocity", "loop closure"),
    }
}
