//! The scalar types the kinematics run on: `f64` for values and
//! [`Dual64`] for exact directional derivatives along (q̇, U̇).

use nalgebra::{Matrix3, RealField, Vector3};
pub use num_dual::Dual64;

/// A real scalar: `f64` or a dual number over it.
pub trait Scalar: RealField + Copy {
    /// The value part.
    fn re(self) -> f64;
    /// The derivative part (zero for `f64`).
    fn eps(self) -> f64;
}

impl Scalar for f64 {
    fn re(self) -> f64 {
        self
    }
    fn eps(self) -> f64 {
        0.0
    }
}

impl Scalar for Dual64 {
    fn re(self) -> f64 {
        self.re
    }
    fn eps(self) -> f64 {
        self.eps
    }
}

/// A constant as a scalar.
pub fn c<T: Scalar>(x: f64) -> T {
    nalgebra::convert(x)
}

/// A dual number x + ε dx.
pub fn dual(x: f64, dx: f64) -> Dual64 {
    Dual64::new(x, dx)
}

/// The rotation matrix exp(θ̃) of a rotation vector, by Rodrigues' formula
/// with Taylor series near zero, so that its derivative stays exact at θ = 0
/// (where |θ| is not differentiable).
pub fn exp_rotation<T: Scalar>(theta: &Vector3<T>) -> Matrix3<T> {
    let t2 = theta.norm_squared();
    let (a, b) = if t2.re() < 1e-8 {
        // sin t / t and (1 − cos t)/t², to O(t⁶) ≈ 1e-24.
        let t4 = t2 * t2;
        (
            T::one() - t2 / c(6.0) + t4 / c(120.0),
            c::<T>(0.5) - t2 / c(24.0) + t4 / c(720.0),
        )
    } else {
        let t = t2.sqrt();
        (t.sin() / t, (T::one() - t.cos()) / t2)
    };
    let k = theta.cross_matrix();
    Matrix3::identity() + k * a + k * k * b
}

/// Rotation matrix of the unit quaternion `e / |e|`, e = [w, x, y, z].
pub fn quaternion_rotation<T: Scalar>(e: [T; 4]) -> Matrix3<T> {
    let n = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3]).sqrt();
    let (w, v) = (e[0] / n, Vector3::new(e[1] / n, e[2] / n, e[3] / n));
    let vx = v.cross_matrix();
    let two: T = c(2.0);
    Matrix3::identity() * (w * w - v.dot(&v)) + v * v.transpose() * two + vx * (w * two)
}

/// Ξ(e) with ė = ½ Ξ(e) ω for the body-axis angular velocity ω (e ⊗ (0, ω)).
pub fn quaternion_rate_map<T: Scalar>(e: [T; 4]) -> nalgebra::Matrix4x3<T> {
    let [w, x, y, z] = e;
    #[rustfmt::skip]
    let m = nalgebra::Matrix4x3::new(
        -x, -y, -z,
        w, -z, y,
        z, w, -x,
        -y, x, w,
    );
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_rotation_matches_rodrigues_and_its_derivative_at_zero() {
        let theta = Vector3::new(0.3, -0.2, 0.5);
        let r = exp_rotation(&theta);
        let expect = nalgebra::Rotation3::new(theta).into_inner();
        assert!((r - expect).amax() < 1e-15);
        // d/dε exp((ε a)~) at ε = 0 is ã.
        let a = Vector3::new(0.7, 0.1, -0.4);
        let d = exp_rotation(&a.map(|x| dual(0.0, x))).map(|x| x.eps);
        assert!((d - a.cross_matrix()).amax() < 1e-15);
    }

    #[test]
    fn quaternion_rotation_and_rate_map() {
        let q = nalgebra::UnitQuaternion::from_euler_angles(0.2, -0.4, 1.1);
        let e = [q.w, q.i, q.j, q.k];
        assert!((quaternion_rotation(e) - q.to_rotation_matrix().into_inner()).amax() < 1e-15);
        // ė = ½ Ξ ω agrees with the quaternion product e ⊗ (0, ω) / 2.
        let w = Vector3::new(0.3, 0.5, -0.2);
        let prod = q.into_inner() * nalgebra::Quaternion::from_imag(w) * 0.5;
        let rate = quaternion_rate_map(e) * w * 0.5;
        assert!((rate - nalgebra::Vector4::new(prod.w, prod.i, prod.j, prod.k)).amax() < 1e-15);
    }
}
