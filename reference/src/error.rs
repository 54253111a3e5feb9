use thiserror::Error;

/// Why an evaluation could not be carried out. Nothing is returned half-done:
/// the caller's state is untouched and can be inspected.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    #[error("{what} has {found} entries; the mechanism needs {expected}")]
    Length {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        what: &'static str,
        index: usize,
        value: f64,
    },
    #[error("the quaternion of joint `{joint}` is zero, so it gives no orientation")]
    ZeroQuaternion { joint: String },
    #[error("spring `{spring}` has zero length, so its direction is undefined")]
    DegenerateSpring { spring: String },
    #[error(
        "the mass matrix is not positive definite at this state (a massless or singular configuration, or beams with geometric_stiffness bent beyond its second-order theory, slopes near 0.3 rad)"
    )]
    SingularMassMatrix,
    #[error("the equations gave a non-finite result at this state")]
    NonFiniteResult,
}
