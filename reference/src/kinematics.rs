//! Positions, orientations and velocities of every body as linear functions
//! of the speeds U, from the hinge definitions of the paper's Secs. II–III.
//!
//! Written once over a generic [`Scalar`]: run on `f64` it gives values;
//! run on dual numbers with q = q + ε q̇ it gives, in the ε parts, the exact
//! time derivatives of the same maps (J̇ U, Ȧ_c U) that the velocity-product
//! terms need. No acceleration-level recursion is hand-derived.

use crate::error::Error;
use crate::prepared::{PBody, Prepared};
use crate::scalar::{Scalar, exp_rotation, quaternion_rate_map, quaternion_rotation};
use flexloop_model::{BodyId, JointKind, Model, NodeRef, Plan};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix3xX, MatrixXx3, Vector3};

/// One body's kinematics. Velocity maps have one column per speed.
pub struct BodyKin<T: Scalar> {
    /// C_j: body axes → ground axes.
    pub rotation: Matrix3<T>,
    /// Position of the body origin O, ground axes.
    pub origin: Vector3<T>,
    /// ω_j = `omega` · U, body axes.
    pub omega: Matrix3xX<T>,
    /// v^O_j = `velocity` · U, body axes.
    pub velocity: Matrix3xX<T>,
    /// Modal coordinate rates q̇ = (σ − E⁻¹G_q ω) = `modal_rate` · U (Eq. 7).
    pub modal_rate: DMatrix<T>,
    /// Joint coordinate rates = `joint_rate` · U (the joint's rows of W).
    pub joint_rate: DMatrix<T>,
    /// Relative rates ρ of the joint's dofs (angle and displacement rates;
    /// child-axis relative angular velocity for spherical joints; ω, v^O for
    /// free joints): actuator and prescribed-dof loads do work τ·ρ.
    pub relative_rate: DMatrix<T>,
    /// Exact floating-frame kinematics (Eq. 1) rather than Eq. 5.
    pub exact: bool,
    /// With the beams' axial shortening (geometric stiffness).
    pub shortening: bool,
}

impl<T: Scalar> BodyKin<T> {
    /// J with w = J U: the body's own speeds as functions of all speeds;
    /// `modal_speeds` is where σ sits in U. w = (ω, v^O, σ) on the paper's
    /// kinematics, w' = (ω, v^O, q̇) on the exact ones.
    pub fn jacobian(&self, modal_speeds: std::ops::Range<usize>) -> DMatrix<T> {
        let (n, modes) = (self.omega.ncols(), modal_speeds.len());
        let mut j = DMatrix::zeros(6 + modes, n);
        j.rows_mut(0, 3).copy_from(&self.omega);
        j.rows_mut(3, 3).copy_from(&self.velocity);
        if self.exact {
            j.rows_mut(6, modes).copy_from(&self.modal_rate);
        } else {
            for i in 0..modes {
                j[(6 + i, modal_speeds.start + i)] = T::one();
            }
        }
        j
    }
}

/// A node's kinematics: its frame, position and velocity maps, ground axes.
pub struct NodeKin<T: Scalar> {
    /// Node frame → ground axes.
    pub rotation: Matrix3<T>,
    pub position: Vector3<T>,
    /// ω^Q = `omega` · U (Eq. 22).
    pub omega: Matrix3xX<T>,
    /// v^Q = `velocity` · U, the velocity field of Eq. 5 at the node.
    pub velocity: Matrix3xX<T>,
}

/// A node in its body's axes.
struct LocalNode<T: Scalar> {
    /// Deformed position r_Q + φ_Q q.
    position: Vector3<T>,
    /// Node frame → body axes: exp((ψ_Q q)~).
    rotation: Matrix3<T>,
    omega: Matrix3xX<T>,
    velocity: Matrix3xX<T>,
}

pub struct Kinematics<T: Scalar> {
    /// Indexed by [`BodyId`].
    pub bodies: Vec<BodyKin<T>>,
}

/// Rows `start..start + len` of the identity, as a `len × n` matrix.
fn selection<T: Scalar>(len: usize, n: usize, start: usize) -> DMatrix<T> {
    DMatrix::from_fn(len, n, |i, j| if j == start + i { T::one() } else { T::zero() })
}

/// Rotation by `angle` about a unit axis: I + sin θ h̃ + (1 − cos θ) h̃².
/// (Not nalgebra's `Rotation3::from_axis_angle`: it returns the identity
/// when the angle compares equal to zero, which drops a dual angle's
/// derivative part at θ = 0 — and with it J̇ at every zero hinge angle.)
fn axis_rotation<T: Scalar>(axis: &Vector3<T>, angle: T) -> Matrix3<T> {
    let k = axis.cross_matrix();
    Matrix3::identity() + k * angle.sin() + k * k * (T::one() - angle.cos())
}

fn quaternion<T: Scalar>(q: &DVector<T>, at: usize, joint: &str) -> Result<[T; 4], Error> {
    let e = [q[at], q[at + 1], q[at + 2], q[at + 3]];
    let n2: f64 = e.iter().map(|x| x.re() * x.re()).sum();
    if n2 > 1e-200 {
        Ok(e)
    } else {
        Err(Error::ZeroQuaternion {
            joint: joint.to_string(),
        })
    }
}

impl<T: Scalar> Kinematics<T> {
    /// Kinematics at coordinates q (of the scalar type: dual to get derivatives).
    pub fn new(model: &Model, plan: &Plan, prep: &Prepared<T>, q: &DVector<T>) -> Result<Self, Error> {
        let n = plan.layout.speeds;
        let mut bodies: Vec<Option<BodyKin<T>>> = (0..model.bodies.len()).map(|_| None).collect();
        for &j in &plan.order {
            let body = &model.bodies[j];
            let pb = &prep.bodies[j];
            let slots = &plan.layout.bodies[j];
            let (jc, ju) = (slots.joint_coordinates.start, slots.joint_speeds.start);
            // The parent node frame: orientation, position, and ω^Q, v^Q in node axes.
            let (c_n, x_q, w_n, v_n) = match body.joint.parent.body {
                None => (
                    Matrix3::identity(),
                    prep.ground[body.joint.parent.node],
                    Matrix3xX::zeros(n),
                    Matrix3xX::zeros(n),
                ),
                Some(p) => {
                    let pk = bodies[p]
                        .as_ref()
                        .expect("parents precede children in plan order");
                    let local = local_node(model, plan, prep, q, pk, p, body.joint.parent.node);
                    let rt = local.rotation.transpose();
                    (
                        pk.rotation * local.rotation,
                        pk.origin + pk.rotation * local.position,
                        rt * local.omega,
                        rt * local.velocity,
                    )
                }
            };
            let sel = |len: usize, at: usize| selection::<T>(len, n, at);
            let c0 = pb.joint_rotation;
            // rel: child axes → node axes; omega, velocity in child axes.
            let (rel, omega, velocity, offset, joint_rate, relative_rate) = match &body.joint.kind {
                JointKind::Revolute { .. } => {
                    let h = pb.axes[0];
                    let rel = axis_rotation(&h, q[jc]) * c0;
                    // ω_j = [I − hhᵀ] ω^Q + u h (Eqs. 30–31), node axes.
                    let mut wn = (Matrix3::identity() - h * h.transpose()) * &w_n;
                    let mut col = wn.column_mut(ju);
                    col += h;
                    let rate = sel(1, ju) - DMatrix::from_row_slice(1, n, (h.transpose() * &w_n).as_slice());
                    let rt = rel.transpose();
                    (rel, rt * wn, rt * &v_n, Vector3::zeros(), rate.clone(), rate)
                }
                JointKind::Hooke { .. } => {
                    let (h1, h2) = (pb.axes[0], pb.axes[1]);
                    let r1 = axis_rotation(&h1, q[jc]);
                    // The second axis as carried by the first rotation.
                    let h2c = r1 * h2;
                    let rel = r1 * axis_rotation(&h2, q[jc + 1]) * c0;
                    // ω_j = [I − h₁h₁ᵀ − h₂h₂ᵀ] ω^Q + u₁h₁ + u₂h₂ (Eq. 32), node axes.
                    let mut wn = (Matrix3::identity() - h1 * h1.transpose() - h2c * h2c.transpose()) * &w_n;
                    for (i, h) in [h1, h2c].iter().enumerate() {
                        let mut col = wn.column_mut(ju + i);
                        col += h;
                    }
                    let mut rate = sel(2, ju);
                    for (row, h) in [h1, h2c].iter().enumerate() {
                        let hw = h.transpose() * &w_n;
                        for col in 0..n {
                            rate[(row, col)] -= hw[col];
                        }
                    }
                    let rt = rel.transpose();
                    (rel, rt * wn, rt * &v_n, Vector3::zeros(), rate.clone(), rate)
                }
                JointKind::Spherical => {
                    let e = quaternion(q, jc, &body.joint.name)?;
                    let rel = quaternion_rotation(e);
                    // ω_j in child axes are the speeds (Eq. 33).
                    let omega =
                        Matrix3xX::from_fn(n, |i, col| if col == ju + i { T::one() } else { T::zero() });
                    let omega_rel = &omega - rel.transpose() * &w_n;
                    let rate = quaternion_rate_map(e) * &omega_rel * crate::scalar::c::<T>(0.5);
                    let rho = DMatrix::from_fn(3, n, |i, col| omega_rel[(i, col)]);
                    let rate = DMatrix::from_fn(4, n, |i, col| rate[(i, col)]);
                    (rel, omega, rel.transpose() * &v_n, Vector3::zeros(), rate, rho)
                }
                JointKind::Slider { .. } => {
                    let mut delta = Vector3::zeros();
                    // v^O = v^Q + ω^Q × δ + δ̇ (Eq. 35), node axes.
                    let mut vn = v_n.clone();
                    for (i, t) in pb.axes.iter().enumerate() {
                        delta += t * q[jc + i];
                        let mut col = vn.column_mut(ju + i);
                        col += t;
                    }
                    vn -= delta.cross_matrix() * &w_n;
                    let rt = c0.transpose();
                    let d = pb.axes.len();
                    (c0, rt * &w_n, rt * vn, delta, sel(d, ju), sel(d, ju))
                }
                JointKind::Free => {
                    let e = quaternion(q, jc, &body.joint.name)?;
                    let rel = quaternion_rotation(e);
                    let pick = |at: usize| {
                        Matrix3xX::from_fn(n, |i, col| if col == at + i { T::one() } else { T::zero() })
                    };
                    let (omega, velocity) = (pick(ju), pick(ju + 3));
                    // ė = ½ Ξ(e) ω, ṗ = C v^O with ω, v^O in body axes (Eqs. 2–3).
                    let qr = quaternion_rate_map(e) * &omega * crate::scalar::c::<T>(0.5);
                    let pr = rel * &velocity;
                    let rate =
                        DMatrix::from_fn(7, n, |i, col| if i < 4 { qr[(i, col)] } else { pr[(i - 4, col)] });
                    let offset = Vector3::new(q[jc + 4], q[jc + 5], q[jc + 6]);
                    (rel, omega, velocity, offset, rate, sel(6, ju))
                }
                JointKind::Weld => {
                    let rt = c0.transpose();
                    (
                        c0,
                        rt * &w_n,
                        rt * &v_n,
                        Vector3::zeros(),
                        DMatrix::zeros(0, n),
                        DMatrix::zeros(0, n),
                    )
                }
            };
            let rotation = c_n * rel;
            let modal_rate = modal_rate(
                pb,
                q,
                slots.modal_coordinates.start,
                slots.modal_speeds.start,
                &omega,
            );
            bodies[j] = Some(BodyKin {
                rotation,
                origin: x_q + c_n * offset,
                omega,
                velocity,
                modal_rate,
                joint_rate,
                relative_rate,
                exact: body.exact_kinematics(),
                shortening: body.shortening(),
            });
        }
        Ok(Kinematics {
            bodies: bodies
                .into_iter()
                .map(|b| b.expect("every body is in plan order"))
                .collect(),
        })
    }

    /// A node's frame, position and velocity maps, ground axes.
    pub fn node(
        &self,
        model: &Model,
        plan: &Plan,
        prep: &Prepared<T>,
        q: &DVector<T>,
        r: NodeRef,
    ) -> NodeKin<T> {
        let n = plan.layout.speeds;
        match r.body {
            None => NodeKin {
                rotation: Matrix3::identity(),
                position: prep.ground[r.node],
                omega: Matrix3xX::zeros(n),
                velocity: Matrix3xX::zeros(n),
            },
            Some(b) => {
                let k = &self.bodies[b];
                let local = local_node(model, plan, prep, q, k, b, r.node);
                NodeKin {
                    rotation: k.rotation * local.rotation,
                    position: k.origin + k.rotation * local.position,
                    omega: k.rotation * local.omega,
                    velocity: k.rotation * local.velocity,
                }
            }
        }
    }

    /// C(q) of the customary speeds U_c = C U: each body's rows the
    /// joint's relative rates and its modal rates, in U's slots.
    pub fn customary_map(&self, plan: &Plan) -> DMatrix<T> {
        let l = &plan.layout;
        let mut c = DMatrix::zeros(l.speeds, l.speeds);
        for (k, s) in self.bodies.iter().zip(&l.bodies) {
            c.rows_mut(s.joint_speeds.start, s.joint_speeds.len())
                .copy_from(&k.relative_rate);
            c.rows_mut(s.modal_speeds.start, s.modal_speeds.len())
                .copy_from(&k.modal_rate);
        }
        c
    }

    /// W(q) of q̇ = W U (Eq. 15), coordinates × speeds.
    pub fn rate_matrix(&self, plan: &Plan) -> DMatrix<T> {
        let l = &plan.layout;
        let mut w = DMatrix::zeros(l.coordinates, l.speeds);
        for (k, s) in self.bodies.iter().zip(&l.bodies) {
            w.rows_mut(s.joint_coordinates.start, s.joint_coordinates.len())
                .copy_from(&k.joint_rate);
            w.rows_mut(s.modal_coordinates.start, s.modal_coordinates.len())
                .copy_from(&k.modal_rate);
        }
        w
    }
}

/// q̇ = σ − E⁻¹ G_q ω (Eq. 7), with column c of G_q = (∫φ×φ)_cᵀ q (Eq. 8).
fn modal_rate<T: Scalar>(
    pb: &PBody<T>,
    q: &DVector<T>,
    qm: usize,
    um: usize,
    omega: &Matrix3xX<T>,
) -> DMatrix<T> {
    let modes = pb.e_inv.nrows();
    let qj = q.rows(qm, modes);
    let mut g = MatrixXx3::<T>::zeros(modes);
    for (col, x) in pb.cross.iter().enumerate() {
        g.set_column(col, &(x.transpose() * qj));
    }
    let mut rate = (&pb.e_inv * g * omega) * -T::one();
    for i in 0..modes {
        rate[(i, um + i)] += T::one();
    }
    rate
}

fn local_node<T: Scalar>(
    model: &Model,
    plan: &Plan,
    prep: &Prepared<T>,
    q: &DVector<T>,
    k: &BodyKin<T>,
    body: BodyId,
    node: usize,
) -> LocalNode<T> {
    let slots = &plan.layout.bodies[body];
    let nd = &prep.bodies[body].nodes[node];
    let modes = model.bodies[body].modal.modes();
    let qj = q.rows(slots.modal_coordinates.start, modes);
    // ω^Q = ω + ψ_Q q̇ (Eq. 22); v^Q = v^O + ω × (r_Q + φ_Q q) + φ_Q q̇
    // (Eq. 1 at Q), or v^O + ω × r_Q + φ_Q σ on the paper's Eq. 5.
    // On a beam, exact kinematics shorten the beam axially by −½ qᵀP_Q q e
    // (model::modal::Shortening): rate map φ_Q − e (P_Q q)ᵀ.
    let omega = &k.omega + &nd.psi * &k.modal_rate;
    let mut position = nd.r + &nd.phi * qj;
    let mut phi = nd.phi.clone();
    if let (true, Some((e, p))) = (k.shortening, &nd.shortening) {
        let pq = p * qj;
        position -= e * (pq.dot(&qj) * crate::scalar::c::<T>(0.5));
        phi -= e * pq.transpose();
    }
    let velocity = if k.exact {
        &k.velocity - position.cross_matrix() * &k.omega + &phi * &k.modal_rate
    } else {
        let mut velocity = &k.velocity - nd.r.cross_matrix() * &k.omega;
        let mut cols = velocity.columns_mut(slots.modal_speeds.start, modes);
        cols += &nd.phi;
        velocity
    };
    LocalNode {
        position,
        rotation: exp_rotation(&(&nd.psi * qj)),
        omega,
        velocity,
    }
}
