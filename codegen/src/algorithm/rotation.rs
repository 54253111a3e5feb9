//! Rotations as node formulas: about a constant axis (joint angles), from
//! quaternions (spherical and free joints), and exp(θ̃) of a small elastic
//! rotation vector θ = ψ_Q q (Eq. 22's node frames) with its rates.

use crate::ir::graph::Func;
use crate::ir::{Mat, Test, with};
use flexloop_runtime::SolverError;
use nalgebra::Vector3;

/// (sin θ, cos θ) of a 1×1 angle, one runtime call.
fn sin_cos(angle: &Mat) -> (Mat, Mat) {
    let sc = with(|g| g.call(Func::SinCos, &[angle.s()]));
    (Mat::from_ids(1, 1, vec![sc[0]]), Mat::from_ids(1, 1, vec![sc[1]]))
}

/// R(h, θ) = cos θ I + sin θ h̃ + (1 − cos θ) hhᵀ for a constant unit axis
/// h; the entry along a coordinate axis h = ±e_k is exactly 1.
pub fn about_axis(axis: &Vector3<f64>, angle: &Mat) -> Mat {
    let (s, c) = sin_cos(angle);
    let vers = Mat::number(1.0) - &c;
    let k = Mat::konst(&axis.cross_matrix());
    let outer = axis * axis.transpose();
    let mut r = Mat::identity(3) * &c + &k * &s + Mat::konst(&outer) * &vers;
    for i in 0..3 {
        if outer[(i, i)] == 1.0 {
            r.set_block(i, i, &Mat::identity(1));
        }
    }
    r
}

/// The rotation of the unit quaternion e/|e|, e = [w, x, y, z]:
/// ((w² − v·v) I + 2vvᵀ + 2w ṽ)/|e|². The solver fails with
/// `ZeroQuaternion` when |e|² ≤ 1e-200.
pub fn quaternion(e: &Mat) -> Mat {
    let n2 = e.dot(e).guarded(Test::Above(1e-200), SolverError::ZeroQuaternion);
    let inv = n2.recip();
    let (w, v) = (e.rows_at(0, 1), e.rows_at(1, 3));
    let diag = &w * &w - v.dot(&v);
    let r = Mat::identity(3) * &diag + (&v * &v.t()) * 2.0 + v.skew() * (&w * 2.0);
    r * &inv
}

/// ė = ½ e ⊗ (0, ω) for the body-axis angular velocity ω.
pub fn quaternion_rate(e: &Mat, omega: &Mat) -> Mat {
    let (w, v) = (e.rows_at(0, 1), e.rows_at(1, 3));
    let im = omega * &w + v.cross(omega);
    Mat::vstack(&[&-v.dot(omega), &im]) * 0.5
}

/// exp(θ̃) of a rotation vector and its rates along θ̇: the frame, its
/// derivative and its angular velocity in its own axes.
pub struct SmallRotation {
    pub frame: Mat,
    pub rate: Mat,
    pub body_rate: Mat,
}

/// exp(θ̃) = I + a θ̃ + b θ̃²; d/dt = θ̃ a' ṡ + θ̃̇ a + θ̃² b' ṡ + (θ̃̇θ̃ + θ̃θ̃̇) b
/// (ṡ = 2θ·θ̇, ' = d/ds); body rate J_r θ̇ = θ̇ − b θ × θ̇ + c θ × (θ × θ̇).
pub fn exp_rotation(theta: &Mat, theta_dot: &Mat) -> SmallRotation {
    let s = theta.dot(theta);
    let co = with(|g| g.call(Func::Rodrigues, &[s.s()]));
    let [a, b, da, db, c] = [0, 1, 2, 3, 4].map(|i| Mat::from_ids(1, 1, vec![co[i]]));
    let (k, kd) = (theta.skew(), theta_dot.skew());
    let kk = &k * &k;
    let frame = Mat::identity(3) + &k * &a + &kk * &b;
    let sd = theta.dot(theta_dot) * 2.0;
    let rate = &k * &(&da * &sd) + &kd * &a + &kk * &(&db * &sd) + (&kd * &k + &k * &kd) * &b;
    let txd = theta.cross(theta_dot);
    let body_rate = theta_dot - &txd * &b + theta.cross(&txd) * &c;
    SmallRotation {
        frame,
        rate,
        body_rate,
    }
}
