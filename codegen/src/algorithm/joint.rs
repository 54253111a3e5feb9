//! Hinge kinematics in efficient variables (paper Sec. III), per joint kind:
//! the child's velocity from the parent node's, the coordinate rates, the
//! velocity-product part ζ of the child's acceleration (Eqs. 42–44, 48 in
//! our derivation), and the maps R (Eqs. 41, 47, 52) and S used by the
//! passes: ν̇ = S Dᵀ a_Q + ζ + R u̇, where a_Q is the parent node's
//! acceleration and D the transfer of loads from child to node (Eq. 70).

use super::blocks::BMat;
use super::{Ctx, konst};
use crate::emit::{Emitter, Val};
use flexloop_model::JointKind;
use nalgebra::{DMatrix, Matrix3, Vector3};

/// The parent node's motion in node axes.
pub struct NodeMotion<'a> {
    /// ω^Q and v^Q.
    pub omega: &'a Val,
    pub velocity: &'a Val,
    /// Their rates when all speed derivatives vanish.
    pub omega_dot0: &'a Val,
    pub velocity_dot0: &'a Val,
}

/// What a joint gives its child body.
pub struct Hinge {
    /// Child axes → node axes.
    pub rel: Val,
    /// ω^j and v^O in child axes.
    pub omega: Val,
    pub velocity: Val,
    /// Translation δ of O from the node, node axes (sliders, free joints).
    pub offset: Val,
    /// Rates of the joint coordinates (quaternion rates included).
    pub coordinate_rates: Option<Val>,
    /// ζ, rotation and translation parts, child axes.
    pub zeta: [Val; 2],
    /// ∂(ω^j, v^O)/∂u: 2 block rows (rotation, translation) × 1 block column.
    pub r: Option<BMat>,
    /// Projector applied to the rotation part of Dᵀ a_Q: efficient rotation
    /// speeds replace the parent's rotation along their axes.
    pub s_rot: Val,
}

fn m3(m: &Matrix3<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(3, 3, |i, j| m[(i, j)])
}

/// R(h, θ) = I + sin θ h̃ + (1 − cos θ) h̃² for a constant unit axis.
fn axis_rotation(em: &mut Emitter, hint: &str, axis: &Vector3<f64>, angle: &Val) -> Val {
    let s = em.scalar_fn(&format!("{hint}_sin"), "sin", angle, f64::sin);
    let c = em.scalar_fn(&format!("{hint}_cos"), "cos", angle, f64::cos);
    let k = axis.cross_matrix();
    let kc = em.constant("axis_skew", m3(&k));
    let kk = em.constant("axis_skew_sq", m3(&(k * k)));
    let one = em.scalar(1.0);
    let vers = em.sub(&one, &c);
    let a = em.mul(&kc, &s);
    let b = em.mul(&kk, &vers);
    let i = em.identity(3);
    let ab = em.add(&a, &b);
    let r = em.add(&i, &ab);
    em.name(hint, r)
}

/// v − h (h·v) for a unit vector h.
fn reject(em: &mut Emitter, v: &Val, h: &Val) -> Val {
    let d = em.dot(h, v);
    let hd = em.mul(h, &d);
    em.sub(v, &hd)
}

pub fn hinge(em: &mut Emitter, ctx: &Ctx, body: usize, node: &NodeMotion) -> Hinge {
    let b = &ctx.model.bodies[body];
    let slots = &ctx.plan.layout.bodies[body];
    let (jc, ju) = (slots.joint_coordinates.start, slots.joint_speeds.start);
    let p = ctx.prefix(body).to_string();
    let c0 = b.joint.rotation.into_inner();
    let c0v = em.constant(&format!("{p}_joint_rotation"), m3(&c0));
    let c0t = em.transpose(&c0v);
    match &b.joint.kind {
        JointKind::Revolute { axis } => {
            let h = konst(em, &format!("{p}_axis"), axis);
            let theta = ctx.slice(em, &format!("{p}_angle"), "q", jc, 1);
            let u = ctx.slice(em, &format!("{p}_u"), "u", ju, 1);
            let rot = axis_rotation(em, &format!("{p}_turn"), axis, &theta);
            let rel = em.mul(&rot, &c0v);
            let rel = em.name(&format!("{p}_rel"), rel);
            let relt = em.transpose(&rel);
            // ω^j = Rᵀ[(I − hhᵀ) ω^Q + u h] (Eqs. 30–31); θ̇ = u − h·ω^Q.
            let proj = reject(em, node.omega, &h);
            let hu = em.mul(&h, &u);
            let wn = em.add(&proj, &hu);
            let omega = em.mul(&relt, &wn);
            let velocity = em.mul(&relt, node.velocity);
            let hw = em.dot(&h, node.omega);
            let rate = em.sub(&u, &hw);
            let rate = em.name(&format!("{p}_angle_rate"), rate);
            // ζ: d/dt Rᵀ = −θ̇ Rᵀ h̃, so ω̇ gains −θ̇ h × ω^Q and v̇ gains −θ̇ h × v^Q.
            let p0 = reject(em, node.omega_dot0, &h);
            let hxw = em.cross(&h, node.omega);
            let tw = em.mul(&hxw, &rate);
            let zr = em.sub(&p0, &tw);
            let zr = em.mul(&relt, &zr);
            let hxv = em.cross(&h, node.velocity);
            let tv = em.mul(&hxv, &rate);
            let zt = em.sub(node.velocity_dot0, &tv);
            let zt = em.mul(&relt, &zt);
            // R = [C₀ᵀh; 0] is constant: rotation about h leaves h fixed.
            let r_rot = konst(em, &format!("{p}_r_rot"), &(c0.transpose() * axis));
            let z31 = em.zero(3, 1);
            let s = Matrix3::identity() - (c0.transpose() * axis) * (c0.transpose() * axis).transpose();
            let s_rot = em.constant(&format!("{p}_s_rot"), m3(&s));
            Hinge {
                rel,
                omega,
                velocity,
                offset: em.zero(3, 1),
                coordinate_rates: Some(rate),
                zeta: [zr, zt],
                r: Some(BMat::column(vec![r_rot, z31])),
                s_rot,
            }
        }
        JointKind::Hooke { axes } => {
            let h1 = konst(em, &format!("{p}_axis1"), &axes[0]);
            let h2 = konst(em, &format!("{p}_axis2"), &axes[1]);
            let t1 = ctx.slice(em, &format!("{p}_angle1"), "q", jc, 1);
            let t2 = ctx.slice(em, &format!("{p}_angle2"), "q", jc + 1, 1);
            let u1 = ctx.slice(em, &format!("{p}_u1"), "u", ju, 1);
            let u2 = ctx.slice(em, &format!("{p}_u2"), "u", ju + 1, 1);
            let r1 = axis_rotation(em, &format!("{p}_turn1"), &axes[0], &t1);
            let r2 = axis_rotation(em, &format!("{p}_turn2"), &axes[1], &t2);
            // The second axis as carried by the first rotation.
            let h2c = em.mul(&r1, &h2);
            let h2c = em.name(&format!("{p}_axis2_now"), h2c);
            let r12 = em.mul(&r1, &r2);
            let rel = em.mul(&r12, &c0v);
            let rel = em.name(&format!("{p}_rel"), rel);
            let relt = em.transpose(&rel);
            // ω^j = Rᵀ[(I − h₁h₁ᵀ − h₂h₂ᵀ) ω^Q + u₁h₁ + u₂h₂] (Eq. 32).
            let pw = reject(em, node.omega, &h1);
            let pw = reject(em, &pw, &h2c);
            let a1 = em.mul(&h1, &u1);
            let a2 = em.mul(&h2c, &u2);
            let a12 = em.add(&a1, &a2);
            let wn = em.add(&pw, &a12);
            let wn = em.name(&format!("{p}_omega_node"), wn);
            let omega = em.mul(&relt, &wn);
            let velocity = em.mul(&relt, node.velocity);
            let d1 = em.dot(&h1, node.omega);
            let d2 = em.dot(&h2c, node.omega);
            let rate1 = em.sub(&u1, &d1);
            let rate2 = em.sub(&u2, &d2);
            let rates = em.vstack(&format!("{p}_angle_rates"), &[rate1.clone(), rate2.clone()]);
            // ζ: relative angular velocity ω_r = θ̇₁h₁ + θ̇₂h₂ (node axes),
            // ḣ₂ = θ̇₁ h₁ × h₂, d/dt Rᵀ = −Rᵀ ω̃_r.
            let wr1 = em.mul(&h1, &rate1);
            let wr2 = em.mul(&h2c, &rate2);
            let wr = em.add(&wr1, &wr2);
            let h1xh2 = em.cross(&h1, &h2c);
            let h2dot = em.mul(&h1xh2, &rate1);
            let p0 = reject(em, node.omega_dot0, &h1);
            let p0 = reject(em, &p0, &h2c);
            let dw = em.dot(&h2c, node.omega);
            let e1 = em.mul(&h2dot, &dw);
            let dd = em.dot(&h2dot, node.omega);
            let e2 = em.mul(&h2c, &dd);
            let e3 = em.mul(&h2dot, &u2);
            let e4 = em.cross(&wr, &wn);
            let z = em.sub(&p0, &e1);
            let z = em.sub(&z, &e2);
            let z = em.add(&z, &e3);
            let z = em.sub(&z, &e4);
            let zr = em.mul(&relt, &z);
            let wxv = em.cross(&wr, node.velocity);
            let zt = em.sub(node.velocity_dot0, &wxv);
            let zt = em.mul(&relt, &zt);
            // R = [Rᵀh₁, Rᵀh₂; 0] (Eq. 47); Rᵀh₂ = C₀ᵀh₂ is constant.
            let c1 = em.mul(&relt, &h1);
            let c2 = konst(em, &format!("{p}_r_rot2"), &(c0.transpose() * axes[1]));
            let r_rot = em.hstack(&format!("{p}_r_rot"), &[c1.clone(), c2.clone()]);
            let z32 = em.zero(3, 2);
            // S = I − c₁c₁ᵀ − c₂c₂ᵀ.
            let c1t = em.transpose(&c1);
            let c2t = em.transpose(&c2);
            let o1 = em.mul(&c1, &c1t);
            let o2 = em.mul(&c2, &c2t);
            let i = em.identity(3);
            let s = em.sub(&i, &o1);
            let s = em.sub(&s, &o2);
            Hinge {
                rel,
                omega,
                velocity,
                offset: em.zero(3, 1),
                coordinate_rates: Some(rates),
                zeta: [zr, zt],
                r: Some(BMat::column(vec![r_rot, z32])),
                s_rot: s,
            }
        }
        JointKind::Spherical => {
            let e = ctx.slice(em, &format!("{p}_quaternion"), "q", jc, 4);
            let omega = ctx.slice(em, &format!("{p}_omega"), "u", ju, 3);
            let rel_num = flexloop_runtime::spatial::quaternion_rotation(
                &nalgebra::Vector4::from_column_slice(e.num.as_slice()),
            );
            let rel_num = rel_num.map(|m| m3(&m)).unwrap_or_else(|_| {
                em.record_failure(crate::emit::Failure::NonFiniteResult);
                DMatrix::from_element(3, 3, f64::NAN)
            });
            let rel = em.call(
                &format!("{p}_rel"),
                "quaternion_rotation",
                &[&e],
                3,
                3,
                rel_num,
                40,
                true,
            );
            let relt = em.transpose(&rel);
            // ω^j are the speeds (Eq. 33); ė = ½ e ⊗ ω_rel.
            let wq = em.mul(&relt, node.omega);
            let wrel = em.sub(&omega, &wq);
            let wrel = em.name(&format!("{p}_omega_rel"), wrel);
            let rate_num = flexloop_runtime::spatial::quaternion_rate(
                &nalgebra::Vector4::from_column_slice(e.num.as_slice()),
                &Vector3::from_column_slice(wrel.num.as_slice()),
            );
            let rate = em.call(
                &format!("{p}_quaternion_rate"),
                "quaternion_rate",
                &[&e, &wrel],
                4,
                1,
                DMatrix::from_column_slice(4, 1, rate_num.as_slice()),
                16,
                false,
            );
            let velocity = em.mul(&relt, node.velocity);
            let velocity = em.name(&format!("{p}_velocity"), velocity);
            // ζ: ω̇ = u̇ exactly; v̇ = Rᵀ v̇^Q − ω_rel × v.
            let vd = em.mul(&relt, node.velocity_dot0);
            let wxv = em.cross(&wrel, &velocity);
            let zt = em.sub(&vd, &wxv);
            let i = em.identity(3);
            let z3 = em.zero(3, 3);
            Hinge {
                rel,
                omega,
                velocity,
                offset: em.zero(3, 1),
                coordinate_rates: Some(rate),
                zeta: [em.zero(3, 1), zt],
                r: Some(BMat::column(vec![i, z3])),
                s_rot: em.zero(3, 3),
            }
        }
        JointKind::Slider { axes } => {
            let d = axes.len();
            let t = DMatrix::from_fn(3, d, |i, k| axes[k][i]);
            let tv = em.constant(&format!("{p}_axes"), t.clone());
            let disp = ctx.slice(em, &format!("{p}_displacement"), "q", jc, d);
            let u = ctx.slice(em, &format!("{p}_u"), "u", ju, d);
            let delta = em.mul(&tv, &disp);
            let delta = em.name(&format!("{p}_offset"), delta);
            let delta_dot = em.mul(&tv, &u);
            // v^O = v^Q + ω^Q × δ + δ̇ (Eq. 35), node axes.
            let wxd = em.cross(node.omega, &delta);
            let vo = em.add(node.velocity, &wxd);
            let vo = em.add(&vo, &delta_dot);
            let omega = em.mul(&c0t, node.omega);
            let velocity = em.mul(&c0t, &vo);
            // ζ: ω̇^Q⁰ × δ + ω^Q × δ̇ on top of v̇^Q⁰.
            let zr = em.mul(&c0t, node.omega_dot0);
            let a = em.cross(node.omega_dot0, &delta);
            let b2 = em.cross(node.omega, &delta_dot);
            let zt = em.add(node.velocity_dot0, &a);
            let zt = em.add(&zt, &b2);
            let zt = em.mul(&c0t, &zt);
            let r_tr = em.constant(&format!("{p}_r_trans"), m3(&c0.transpose()) * t);
            let z = em.zero(3, d);
            Hinge {
                rel: c0v,
                omega,
                velocity,
                offset: delta,
                coordinate_rates: Some(u),
                zeta: [zr, zt],
                r: Some(BMat::column(vec![z, r_tr])),
                s_rot: em.identity(3),
            }
        }
        JointKind::Free => {
            let e = ctx.slice(em, &format!("{p}_quaternion"), "q", jc, 4);
            let pos = ctx.slice(em, &format!("{p}_position"), "q", jc + 4, 3);
            let omega = ctx.slice(em, &format!("{p}_omega"), "u", ju, 3);
            let velocity = ctx.slice(em, &format!("{p}_velocity"), "u", ju + 3, 3);
            let e4 = nalgebra::Vector4::from_column_slice(e.num.as_slice());
            let rel_num = flexloop_runtime::spatial::quaternion_rotation(&e4)
                .map(|m| m3(&m))
                .unwrap_or_else(|_| {
                    em.record_failure(crate::emit::Failure::NonFiniteResult);
                    DMatrix::from_element(3, 3, f64::NAN)
                });
            let rel = em.call(
                &format!("{p}_rel"),
                "quaternion_rotation",
                &[&e],
                3,
                3,
                rel_num,
                40,
                true,
            );
            let qr_num = flexloop_runtime::spatial::quaternion_rate(
                &e4,
                &Vector3::from_column_slice(omega.num.as_slice()),
            );
            let qrate = em.call(
                &format!("{p}_quaternion_rate"),
                "quaternion_rate",
                &[&e, &omega],
                4,
                1,
                DMatrix::from_column_slice(4, 1, qr_num.as_slice()),
                16,
                false,
            );
            // ṗ = C v^O (Eq. 3 speeds are in body axes).
            let prate = em.mul(&rel, &velocity);
            let rates = em.vstack(&format!("{p}_rates"), &[qrate, prate]);
            // R = 1₆: rows (rotation, translation) of one 6-column block.
            let top = em.constant("free_r_rot", DMatrix::identity(3, 6));
            let bottom = em.constant(
                "free_r_trans",
                DMatrix::from_fn(3, 6, |i, j| if j == i + 3 { 1.0 } else { 0.0 }),
            );
            Hinge {
                rel,
                omega,
                velocity,
                offset: pos,
                coordinate_rates: Some(rates),
                zeta: [em.zero(3, 1), em.zero(3, 1)],
                r: Some(BMat::column(vec![top, bottom])),
                s_rot: em.zero(3, 3),
            }
        }
        JointKind::Weld => {
            let omega = em.mul(&c0t, node.omega);
            let velocity = em.mul(&c0t, node.velocity);
            let zr = em.mul(&c0t, node.omega_dot0);
            let zt = em.mul(&c0t, node.velocity_dot0);
            Hinge {
                rel: c0v,
                omega,
                velocity,
                offset: em.zero(3, 1),
                coordinate_rates: None,
                zeta: [zr, zt],
                r: None,
                s_rot: em.identity(3),
            }
        }
    }
}
