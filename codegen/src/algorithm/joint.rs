//! Hinge kinematics in efficient variables (paper Sec. III), per joint kind
//! (or in customary ones, relative rates, for [`Ctx::customary`]):
//! the child's velocity from the parent node's, the coordinate rates, the
//! velocity-product part ζ of the child's acceleration (Eqs. 42–44, 48 in
//! our derivation), and the maps R (Eqs. 41, 47, 52) and S used by the
//! passes: ν̇ = S Dᵀ a_Q + ζ + R u̇, where a_Q is the parent node's
//! acceleration and D the transfer of loads from child to node (Eq. 70).

use super::{Ctx, rotation};
use crate::ir::{Field, Mat};
use flexloop_model::JointKind;
use nalgebra::{DMatrix, Matrix3};

/// The parent node's motion in node axes.
pub struct NodeMotion<'a> {
    /// ω^Q and v^Q.
    pub omega: &'a Mat,
    pub velocity: &'a Mat,
    /// Their rates when all speed derivatives vanish.
    pub omega_dot0: &'a Mat,
    pub velocity_dot0: &'a Mat,
}

/// What a joint gives its child body.
pub struct Hinge {
    /// Child axes → node axes.
    pub rel: Mat,
    /// ω^j and v^O in child axes.
    pub omega: Mat,
    pub velocity: Mat,
    /// Translation δ of O from the node, node axes (sliders, free joints).
    pub offset: Mat,
    /// Rates of the joint coordinates (quaternion rates included).
    pub coordinate_rates: Option<Mat>,
    /// Relative rates ρ of the joint's dofs, on which its actuators, springs
    /// and prescribed-dof loads do work τ·ρ: angle and displacement rates,
    /// the child-axis relative angular velocity of a spherical joint, ω and
    /// v^O of a free one.
    pub relative_rates: Option<Mat>,
    /// ζ: rotation rows then translation rows, child axes.
    pub zeta: Mat,
    /// R = ∂(ω^j, v^O)/∂u, 6 × dofs.
    pub r: Option<Mat>,
    /// Projector applied to the rotation part of Dᵀ a_Q: efficient rotation
    /// speeds replace the parent's rotation along their axes.
    pub s_rot: Mat,
}

/// v − h (h·v) for a unit vector h.
fn reject(v: &Mat, h: &Mat) -> Mat {
    v - h * &h.dot(v)
}

pub fn hinge(ctx: &Ctx, body: usize, node: &NodeMotion) -> Hinge {
    let b = &ctx.model.bodies[body];
    let slots = &ctx.plan.layout.bodies[body];
    let (jc, ju) = (slots.joint_coordinates.start, slots.joint_speeds.start);
    let p = ctx.prefix(body);
    let c0 = b.joint.rotation.into_inner();
    let c0v = Mat::konst(&c0);
    let c0t = c0v.t();
    let zero3 = || Mat::zeros(3, 1);
    let customary = ctx.customary();
    match &b.joint.kind {
        JointKind::Revolute { axis } => {
            let h = Mat::konst(axis);
            let theta = Mat::input(Field::Q, jc, 1);
            let u = Mat::input(Field::U, ju, 1);
            let rel = (rotation::about_axis(axis, &theta) * &c0v).name(p, "rel", "Eq. 30");
            let relt = rel.t();
            let ch = c0.transpose() * axis;
            // Efficient: ω^j = Rᵀ[(I − hhᵀ) ω^Q + u h] (Eqs. 30–31) with
            // θ̇ = u − h·ω^Q and S = I − C₀ᵀh (C₀ᵀh)ᵀ; customary: u = θ̇,
            // ω^j = Rᵀ[ω^Q + θ̇ h], S = I.
            let project = |x: &Mat| if customary { x.clone() } else { reject(x, &h) };
            let omega = &relt * &(project(node.omega) + &h * &u);
            let velocity = &relt * node.velocity;
            let rate = if customary {
                u.clone()
            } else {
                &u - h.dot(node.omega)
            };
            let rate = rate.name(p, "angle_rate", "Eq. 31");
            // ζ: d/dt Rᵀ = −θ̇ Rᵀ h̃, so ω̇ gains −θ̇ h × ω^Q and v̇ gains −θ̇ h × v^Q.
            let zr = &relt * &(project(node.omega_dot0) - h.cross(node.omega) * &rate);
            let zt = &relt * &(node.velocity_dot0 - h.cross(node.velocity) * &rate);
            // R = [C₀ᵀh; 0] is constant: rotation about h leaves h fixed.
            let s = if customary {
                Matrix3::identity()
            } else {
                Matrix3::identity() - ch * ch.transpose()
            };
            Hinge {
                rel,
                omega,
                velocity,
                offset: zero3(),
                relative_rates: Some(rate.clone()),
                coordinate_rates: Some(rate),
                zeta: Mat::vstack(&[&zr, &zt]),
                r: Some(Mat::vstack(&[&Mat::konst(&ch), &Mat::zeros(3, 1)])),
                s_rot: Mat::konst(&s),
            }
        }
        JointKind::Hooke { axes } => {
            let (h1, h2) = (Mat::konst(&axes[0]), Mat::konst(&axes[1]));
            let t = Mat::input(Field::Q, jc, 2);
            let u = Mat::input(Field::U, ju, 2);
            let (u1, u2) = (u.el(0), u.el(1));
            let r1 = rotation::about_axis(&axes[0], &t.el(0));
            let r2 = rotation::about_axis(&axes[1], &t.el(1));
            // The second axis as carried by the first rotation.
            let h2c = (&r1 * &h2).name(p, "axis2_now", "Eq. 32");
            let rel = (&r1 * &r2 * &c0v).name(p, "rel", "Eq. 32");
            let relt = rel.t();
            // Efficient: ω^j = Rᵀ[(I − h₁h₁ᵀ − h₂h₂ᵀ) ω^Q + u₁h₁ + u₂h₂]
            // (Eq. 32), θ̇ᵢ = uᵢ − hᵢ·ω^Q; customary: uᵢ = θ̇ᵢ,
            // ω^j = Rᵀ[ω^Q + θ̇₁h₁ + θ̇₂h₂].
            let wq = if customary {
                node.omega.clone()
            } else {
                reject(&reject(node.omega, &h1), &h2c)
            };
            let wn = (wq + &h1 * &u1 + &h2c * &u2).name(p, "omega_node", "Eq. 32");
            let omega = &relt * &wn;
            let velocity = &relt * node.velocity;
            let (rate1, rate2) = if customary {
                (u1.clone(), u2.clone())
            } else {
                (&u1 - h1.dot(node.omega), &u2 - h2c.dot(node.omega))
            };
            let rates = Mat::vstack(&[&rate1, &rate2]).name(p, "angle_rates", "Eq. 32");
            // ζ: relative angular velocity ω_r = θ̇₁h₁ + θ̇₂h₂ (node axes),
            // ḣ₂ = θ̇₁ h₁ × h₂, d/dt Rᵀ = −Rᵀ ω̃_r; the efficient projection
            // of ω^Q turns with ḣ₂ too.
            let wr = &h1 * &rate1 + &h2c * &rate2;
            let h2dot = h1.cross(&h2c) * &rate1;
            let wq_dot0 = if customary {
                node.omega_dot0.clone()
            } else {
                reject(&reject(node.omega_dot0, &h1), &h2c)
                    - &h2dot * &h2c.dot(node.omega)
                    - &h2c * &h2dot.dot(node.omega)
            };
            let z = wq_dot0 + &h2dot * &u2 - wr.cross(&wn);
            let zr = &relt * &z;
            let zt = &relt * &(node.velocity_dot0 - wr.cross(node.velocity));
            // R = [Rᵀh₁, Rᵀh₂; 0] (Eq. 47); Rᵀh₂ = C₀ᵀh₂ is constant.
            let c1 = &relt * &h1;
            let c2 = Mat::konst(&(c0.transpose() * axes[1]));
            let r_rot = Mat::hstack(&[&c1, &c2]);
            // S = I − c₁c₁ᵀ − c₂c₂ᵀ (efficient), I (customary).
            let s_rot = if customary {
                Mat::identity(3)
            } else {
                Mat::identity(3) - &c1 * &c1.t() - &c2 * &c2.t()
            };
            Hinge {
                rel,
                omega,
                velocity,
                offset: zero3(),
                relative_rates: Some(rates.clone()),
                coordinate_rates: Some(rates),
                zeta: Mat::vstack(&[&zr, &zt]),
                r: Some(Mat::vstack(&[&r_rot, &Mat::zeros(3, 2)])),
                s_rot,
            }
        }
        JointKind::Spherical => {
            let e = Mat::input(Field::Q, jc, 4);
            let u = Mat::input(Field::U, ju, 3);
            let rel = rotation::quaternion(&e).name(p, "rel", "Eq. 33");
            let relt = rel.t();
            let wq = &relt * node.omega;
            // Efficient: the speeds are ω^j (Eq. 33), so ω̇ = u̇ exactly and
            // S = 0; customary: the speeds are ω_rel, ω^j = Rᵀω^Q + ω_rel
            // and ω̇ = Rᵀω̇^Q + u̇ − ω_rel × Rᵀω^Q (Ṙ = R ω̃_rel), S = I.
            let (omega, wrel) = if customary {
                (&wq + &u, u)
            } else {
                let wrel = (&u - &wq).name(p, "omega_rel", "Eq. 33");
                (u, wrel)
            };
            // ė = ½ e ⊗ ω_rel; v̇ = Rᵀ v̇^Q − ω_rel × v.
            let rate = rotation::quaternion_rate(&e, &wrel);
            let velocity = (&relt * node.velocity).name(p, "velocity", "Eq. 3");
            let zt = &relt * node.velocity_dot0 - wrel.cross(&velocity);
            let (zr, s_rot) = if customary {
                (&relt * node.omega_dot0 - wrel.cross(&wq), Mat::identity(3))
            } else {
                (zero3(), Mat::zeros(3, 3))
            };
            Hinge {
                rel,
                omega,
                velocity,
                offset: zero3(),
                coordinate_rates: Some(rate),
                relative_rates: Some(wrel),
                zeta: Mat::vstack(&[&zr, &zt]),
                r: Some(Mat::vstack(&[&Mat::identity(3), &Mat::zeros(3, 3)])),
                s_rot,
            }
        }
        JointKind::Slider { axes } => {
            let d = axes.len();
            let t = DMatrix::from_fn(3, d, |i, k| axes[k][i]);
            let tv = Mat::konst(&t);
            let disp = Mat::input(Field::Q, jc, d);
            let u = Mat::input(Field::U, ju, d);
            let delta = (&tv * &disp).name(p, "offset", "Eq. 34");
            let delta_dot = &tv * &u;
            // v^O = v^Q + ω^Q × δ + δ̇ (Eq. 35), node axes.
            let vo = node.velocity + node.omega.cross(&delta) + &delta_dot;
            let omega = &c0t * node.omega;
            let velocity = &c0t * &vo;
            // ζ: ω̇^Q⁰ × δ + ω^Q × δ̇ on top of v̇^Q⁰.
            let zr = &c0t * node.omega_dot0;
            let zt =
                &c0t * &(node.velocity_dot0 + node.omega_dot0.cross(&delta) + node.omega.cross(&delta_dot));
            let r_tr = Mat::konst(&(DMatrix::from_fn(3, 3, |i, j| c0[(j, i)]) * t));
            Hinge {
                rel: c0v,
                omega,
                velocity,
                offset: delta,
                relative_rates: Some(u.clone()),
                coordinate_rates: Some(u),
                zeta: Mat::vstack(&[&zr, &zt]),
                r: Some(Mat::vstack(&[&Mat::zeros(3, d), &r_tr])),
                s_rot: Mat::identity(3),
            }
        }
        JointKind::Free => {
            let e = Mat::input(Field::Q, jc, 4);
            let pos = Mat::input(Field::Q, jc + 4, 3);
            let omega = Mat::input(Field::U, ju, 3);
            let velocity = Mat::input(Field::U, ju + 3, 3);
            let rel = rotation::quaternion(&e).name(p, "rel", "Eq. 2");
            let qrate = rotation::quaternion_rate(&e, &omega);
            // ṗ = C v^O (Eq. 3 speeds are in body axes).
            let prate = &rel * &velocity;
            Hinge {
                relative_rates: Some(Mat::vstack(&[&omega, &velocity])),
                rel,
                omega,
                velocity,
                offset: pos,
                coordinate_rates: Some(Mat::vstack(&[&qrate, &prate])),
                zeta: Mat::zeros(6, 1),
                r: Some(Mat::identity(6)),
                s_rot: Mat::zeros(3, 3),
            }
        }
        JointKind::Weld => Hinge {
            omega: &c0t * node.omega,
            velocity: &c0t * node.velocity,
            zeta: Mat::vstack(&[&(&c0t * node.omega_dot0), &(&c0t * node.velocity_dot0)]),
            rel: c0v,
            offset: zero3(),
            coordinate_rates: None,
            relative_rates: None,
            r: None,
            s_rot: Mat::identity(3),
        },
    }
}
