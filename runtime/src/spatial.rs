//! Small spatial helpers that generated solvers call: rotations from
//! rotation vectors, axes and quaternions, and their rates. Pure, `no_std`.

use crate::solver::SolverError;
use nalgebra::{Matrix3, Vector3, Vector4};

/// sin, cos and sqrt for `no_std` callers.
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// Below this t² the Rodrigues coefficients use their Taylor series (the
/// closed forms lose digits to cancellation near zero).
const SERIES: f64 = 1e-2;

/// a = sin t / t, b = (1 − cos t)/t² and their derivatives in s = t².
fn rodrigues(s: f64) -> (f64, f64, f64, f64) {
    if s < SERIES {
        // Series to O(s⁵): truncation below 1e-14 relative for s < 1e-2.
        let a = 1.0 - s / 6.0 * (1.0 - s / 20.0 * (1.0 - s / 42.0 * (1.0 - s / 72.0)));
        let b = 0.5 - s / 24.0 * (1.0 - s / 30.0 * (1.0 - s / 56.0 * (1.0 - s / 90.0)));
        let da = -1.0 / 6.0 + s / 60.0 - s * s / 1680.0 + s * s * s / 90720.0;
        let db = -1.0 / 24.0 + s / 360.0 - s * s / 13440.0 + s * s * s / 907200.0;
        (a, b, da, db)
    } else {
        let t = libm::sqrt(s);
        let (st, ct) = (libm::sin(t), libm::cos(t));
        let a = st / t;
        let b = (1.0 - ct) / s;
        let da = (t * ct - st) / (2.0 * s * t);
        let db = (t * st - 2.0 * (1.0 - ct)) / (2.0 * s * s);
        (a, b, da, db)
    }
}

/// exp(θ̃): the rotation by the rotation vector θ (Rodrigues).
pub fn exp_rotation(theta: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b, _, _) = rodrigues(theta.norm_squared());
    let k = theta.cross_matrix();
    Matrix3::identity() + k * a + k * k * b
}

/// d/dt exp(θ̃) for θ changing at θ̇: exact, series near θ = 0.
pub fn exp_rotation_rate(theta: &Vector3<f64>, theta_dot: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b, da, db) = rodrigues(theta.norm_squared());
    let ds = 2.0 * theta.dot(theta_dot);
    let (k, kd) = (theta.cross_matrix(), theta_dot.cross_matrix());
    k * (da * ds) + kd * a + k * k * (db * ds) + (kd * k + k * kd) * b
}

/// The angular velocity of exp(θ̃) in its own axes for θ changing at θ̇:
/// J_r(θ) θ̇ with the right Jacobian J_r = I − b θ̃ + c θ̃², b = (1 − cos t)/t²,
/// c = (t − sin t)/t³ (series near θ = 0).
pub fn exp_rotation_body_rate(theta: &Vector3<f64>, theta_dot: &Vector3<f64>) -> Vector3<f64> {
    let s = theta.norm_squared();
    let (a, b, _, _) = rodrigues(s);
    let c = if s < SERIES {
        1.0 / 6.0 - s / 120.0 * (1.0 - s / 42.0 * (1.0 - s / 72.0 * (1.0 - s / 110.0)))
    } else {
        (1.0 - a) / s
    };
    let tx = theta.cross(theta_dot);
    theta_dot - tx * b + theta.cross(&tx) * c
}

/// The rotation matrix of the unit quaternion e/|e|, e = [w, x, y, z].
pub fn quaternion_rotation(e: &Vector4<f64>) -> Result<Matrix3<f64>, SolverError> {
    let n2 = e.norm_squared();
    if n2.is_nan() || n2 <= 1e-200 {
        return Err(if n2.is_finite() {
            SolverError::ZeroQuaternion
        } else {
            SolverError::NonFiniteState
        });
    }
    let n = libm::sqrt(n2);
    let (w, v) = (e[0] / n, Vector3::new(e[1] / n, e[2] / n, e[3] / n));
    Ok(Matrix3::identity() * (w * w - v.dot(&v)) + v * v.transpose() * 2.0 + v.cross_matrix() * (2.0 * w))
}

/// ė = ½ e ⊗ (0, ω) for the body-axis angular velocity ω.
pub fn quaternion_rate(e: &Vector4<f64>, w: &Vector3<f64>) -> Vector4<f64> {
    let v = Vector3::new(e[1], e[2], e[3]);
    let im = w * e[0] + v.cross(w);
    Vector4::new(-v.dot(w), im.x, im.y, im.z) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_rate_matches_finite_differences_on_both_sides_of_the_series_switch() {
        for scale in [1e-6, 0.05, 0.099, 0.101, 0.7, 2.5] {
            let theta = Vector3::new(0.3, -0.5, 0.8).normalize() * scale;
            let rate = Vector3::new(-0.2, 0.9, 0.4);
            let h = 1e-6;
            let fd = (exp_rotation(&(theta + rate * h)) - exp_rotation(&(theta - rate * h))) / (2.0 * h);
            let exact = exp_rotation_rate(&theta, &rate);
            assert!(
                (fd - exact).amax() < 1e-8,
                "scale {scale}: {}",
                (fd - exact).amax()
            );
            let r = exp_rotation(&theta);
            assert!((r.transpose() * r - Matrix3::identity()).amax() < 1e-15);
        }
    }

    #[test]
    fn body_rate_is_the_vee_of_r_transpose_r_dot() {
        for scale in [1e-5, 0.09, 0.11, 1.3] {
            let theta = Vector3::new(-0.4, 0.2, 0.9).normalize() * scale;
            let rate = Vector3::new(0.7, -0.1, 0.3);
            let m = exp_rotation(&theta).transpose() * exp_rotation_rate(&theta, &rate);
            let w = Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)]);
            assert!(
                (w - exp_rotation_body_rate(&theta, &rate)).amax() < 1e-14,
                "scale {scale}"
            );
        }
    }

    #[test]
    fn quaternion_helpers() {
        let e = Vector4::new(0.9, 0.1, -0.3, 0.2).normalize();
        let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(e[0], e[1], e[2], e[3]));
        assert!((quaternion_rotation(&e).unwrap() - q.to_rotation_matrix().into_inner()).amax() < 1e-15);
        assert!(quaternion_rotation(&Vector4::zeros()).is_err());
        let w = Vector3::new(0.4, -1.0, 0.3);
        let p = q.into_inner() * nalgebra::Quaternion::from_imag(w) * 0.5;
        assert!((quaternion_rate(&e, &w) - Vector4::new(p.w, p.i, p.j, p.k)).amax() < 1e-15);
    }
}
