//! The interface between a solver (generated, or the reference through an
//! adapter) and the integrators, projections and driver.

use crate::State;
use crate::jacobian::{Direction, Jacobian, Tangent, assemble};
use crate::lanes::LANES;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Why a solver could not evaluate. Copyable and allocation-free.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverError {
    /// A coordinate, speed or input is NaN or infinite.
    NonFiniteState,
    /// The mass matrix (or articulated inertia) is not positive definite:
    /// a massless body, or beams with geometric stiffness bent beyond the
    /// validity of its second-order theory.
    SingularMassMatrix,
    /// A quaternion is zero and gives no orientation.
    ZeroQuaternion,
    /// A point-to-point spring has zero length.
    DegenerateSpring,
    /// The equations produced a non-finite result.
    NonFiniteResult,
}

impl core::error::Error for SolverError {}

impl core::fmt::Display for SolverError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            SolverError::NonFiniteState => "the state or an input is not finite",
            SolverError::SingularMassMatrix => {
                "the mass matrix is not positive definite (with geometric_stiffness: beam slopes beyond \
                 the second-order theory, near 0.3 rad)"
            }
            SolverError::ZeroQuaternion => "a quaternion is zero",
            SolverError::DegenerateSpring => "a spring has zero length",
            SolverError::NonFiniteResult => "the equations gave a non-finite result",
        })
    }
}

/// Whether every value is finite, branch-free: v·0 is 0 for a finite v and
/// NaN for an infinity or NaN, so the sum of those products is 0 exactly
/// when all are finite. Eight independent sums (no reassociation needed)
/// let the compiler vectorize it into a multiply and an add per vector of
/// values, where an early-exit `all(is_finite)` goes value by value and
/// testing exponent bits needs 64-bit compares SSE2 lacks. Generated
/// solvers check their results with it.
#[inline]
pub fn all_finite(values: &[f64]) -> bool {
    let mut sums = [0.0f64; 8];
    let chunks = values.chunks_exact(8);
    let rest: f64 = chunks.remainder().iter().map(|v| v * 0.0).sum();
    for chunk in chunks {
        for (s, v) in sums.iter_mut().zip(chunk) {
            *s += v * 0.0;
        }
    }
    sums.iter().sum::<f64>() + rest == 0.0
}

/// Inputs of one evaluation: actuator and load values (the mechanism's input
/// order), and the accelerations u̇ of the prescribed speeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs<const NI: usize, const NP: usize> {
    pub loads: SVector<f64, NI>,
    pub prescribed: SVector<f64, NP>,
}

impl<const NI: usize, const NP: usize> Inputs<NI, NP> {
    pub fn zeros() -> Self {
        Inputs {
            loads: SVector::zeros(),
            prescribed: SVector::zeros(),
        }
    }
}

/// One evaluation's outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derivatives<const NQ: usize, const NU: usize, const NC: usize, const NP: usize> {
    /// (q̇, U̇).
    pub rate: State<NQ, NU>,
    /// Loop constraint forces, per loop in its own frame and units.
    pub lambda: SVector<f64, NC>,
    /// Loads that hold the prescribed dofs.
    pub prescribed_loads: SVector<f64, NP>,
    /// The numerical rank of the loop system 𝒜 λ = r (Eq. 115): NC when
    /// the constraint rows are independent, less when some are implied by
    /// the others (their λ is then the minimum-norm one; U̇ is unique).
    pub rank: usize,
}

/// The position constraints p(q) and the velocity-constraint matrix A_c(q).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraints<const NC: usize, const NU: usize> {
    pub residual: SVector<f64, NC>,
    pub jacobian: SMatrix<f64, NC, NU>,
}

/// A node's kinematics in ground axes, elastic deflection included: the
/// velocity field of the body's kinematics (paper Eq. 5, or Eq. 1 on exact
/// kinematics) at the node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeState {
    pub position: Vector3<f64>,
    /// The node frame's axes in ground axes (node → ground).
    pub frame: Matrix3<f64>,
    pub velocity: Vector3<f64>,
}

impl NodeState {
    /// At the origin, aligned with ground, at rest.
    pub const ZERO: NodeState = NodeState {
        position: Vector3::new(0.0, 0.0, 0.0),
        frame: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        velocity: Vector3::new(0.0, 0.0, 0.0),
    };

    /// From 15 numbers: position, the frame's rows, velocity (the layout of
    /// generated solvers' node outputs); `None` from any other length.
    pub fn from_slice(v: &[f64]) -> Option<NodeState> {
        let [p0, p1, p2, f0, f1, f2, f3, f4, f5, f6, f7, f8, v0, v1, v2] = *v else {
            return None;
        };
        Some(NodeState {
            position: Vector3::new(p0, p1, p2),
            frame: Matrix3::new(f0, f1, f2, f3, f4, f5, f6, f7, f8),
            velocity: Vector3::new(v0, v1, v2),
        })
    }
}

/// The load a loop's λ puts on its node b, in ground axes (node a bears the
/// opposite): the force of its translation rows and the moment of its
/// rotation rows, zero where the loop constrains none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopLoad {
    /// N.
    pub force: Vector3<f64>,
    /// N·m.
    pub moment: Vector3<f64>,
}

impl LoopLoad {
    pub const ZERO: LoopLoad = LoopLoad {
        force: Vector3::new(0.0, 0.0, 0.0),
        moment: Vector3::new(0.0, 0.0, 0.0),
    };

    /// From 6 numbers, force then moment (the layout of generated solvers'
    /// loop-load outputs); `None` from any other length.
    pub fn from_slice(v: &[f64]) -> Option<LoopLoad> {
        let [f0, f1, f2, m0, m1, m2] = *v else {
            return None;
        };
        Some(LoopLoad {
            force: Vector3::new(f0, f1, f2),
            moment: Vector3::new(m0, m1, m2),
        })
    }
}

/// A forward-dynamics solver of one mechanism with NQ coordinates, NU
/// speeds, NC constraint rows, NI inputs and NP prescribed speeds.
///
/// All sizes are compile-time constants, so integrators and projections on
/// top of it allocate nothing.
pub trait Solver<const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize> {
    /// Offsets in q of the unit quaternions `[w, x, y, z]`.
    fn quaternions(&self) -> &[usize];

    /// `true` for the joint speeds, `false` for the modal ones, indexed like
    /// U (a generated solver's `JOINT_SPEEDS`); empty when every speed is a
    /// joint speed. Projections during a run correct the joints alone by
    /// default (`driver::Corrected`).
    fn joint_speeds(&self) -> &[bool] {
        &[]
    }

    /// `true` for the joint coordinates, `false` for the modal ones, indexed
    /// like q (a generated solver's `JOINT_COORDINATES`); empty when every
    /// coordinate is a joint one. The k-th modal coordinate is that of the
    /// k-th modal speed.
    fn joint_coordinates(&self) -> &[bool] {
        &[]
    }

    /// q̇ = W(q) U and U̇, λ and the prescribed-dof loads.
    fn derivatives(
        &self,
        state: &State<NQ, NU>,
        inputs: &Inputs<NI, NP>,
    ) -> Result<Derivatives<NQ, NU, NC, NP>, SolverError>;

    /// W(q), the map from speeds to coordinate rates (q̇ = W U).
    fn rate_matrix(&self, q: &SVector<f64, NQ>) -> Result<SMatrix<f64, NQ, NU>, SolverError>;

    /// q̇ = W(q) u for one u: one kinematics pass where `rate_matrix` takes
    /// one per speed.
    fn coordinate_rates(
        &self,
        q: &SVector<f64, NQ>,
        u: &SVector<f64, NU>,
    ) -> Result<SVector<f64, NQ>, SolverError> {
        Ok(self.rate_matrix(q)? * u)
    }

    /// p(q) and A_c(q).
    fn constraints(&self, q: &SVector<f64, NQ>) -> Result<Constraints<NC, NU>, SolverError>;

    /// p(q) alone: one closure pass where `constraints` takes one per speed
    /// for A_c.
    fn residual(&self, q: &SVector<f64, NQ>) -> Result<SVector<f64, NC>, SolverError> {
        Ok(self.constraints(q)?.residual)
    }

    /// A_c(q) U alone, in one pass.
    fn velocity_residual(
        &self,
        q: &SVector<f64, NQ>,
        u: &SVector<f64, NU>,
    ) -> Result<SVector<f64, NC>, SolverError> {
        Ok(self.constraints(q)?.jacobian * u)
    }

    /// M(q)⁻¹ A_c(q)ᵀ, the response of U̇ to unit constraint forces, when the
    /// solver has it (the recursive algorithm gets it from its λ
    /// coefficients); it enables the mass-weighted velocity projection.
    fn constraint_response(&self, q: &SVector<f64, NQ>) -> Result<Option<SMatrix<f64, NU, NC>>, SolverError> {
        let _ = q;
        Ok(None)
    }

    /// Total energy (J), for drift monitoring.
    fn energy(&self, state: &State<NQ, NU>) -> Result<f64, SolverError>;

    /// The derivatives of q̇, U̇ and λ along [`LANES`] directions at once
    /// (δq, δU, δinputs each), exact, when the solver has them (generated
    /// with `Builder::jacobian`: the state's part evaluated once, the
    /// tangents as lane values, [`crate::lanes`]); the prescribed
    /// accelerations are held.
    fn directional_derivatives(
        &self,
        state: &State<NQ, NU>,
        inputs: &Inputs<NI, NP>,
        directions: &[Direction<NQ, NU, NI>; LANES],
    ) -> Result<Option<[Tangent<NQ, NU, NC>; LANES]>, SolverError> {
        let _ = (state, inputs, directions);
        Ok(None)
    }

    /// The derivative of q̇, U̇ and λ along one `direction`: by default the
    /// first lane of [`Solver::directional_derivatives`], the others zero.
    fn directional_derivative(
        &self,
        state: &State<NQ, NU>,
        inputs: &Inputs<NI, NP>,
        direction: &Direction<NQ, NU, NI>,
    ) -> Result<Option<Tangent<NQ, NU, NC>>, SolverError> {
        let mut directions = [Direction::zeros(); LANES];
        directions[0] = *direction;
        Ok(self
            .directional_derivatives(state, inputs, &directions)?
            .map(|t| t[0]))
    }

    /// The Jacobian of q̇, U̇ and λ in the tangent coordinates of q
    /// ([`crate::tangent`]), U and the inputs, into `out`.
    /// `Ok(false)`, `out` untouched, when the solver has none. By default
    /// [`assemble`]d from directional derivatives; a generated solver small
    /// enough has it unrolled instead.
    fn jacobian(
        &self,
        state: &State<NQ, NU>,
        inputs: &Inputs<NI, NP>,
        out: &mut Jacobian<NQ, NU, NC, NI>,
    ) -> Result<bool, SolverError> {
        assemble(self, state, inputs, out)
    }

    /// How many nodes [`Solver::nodes`] reports (every node of every body);
    /// none unless the solver has them.
    fn node_count(&self) -> usize {
        0
    }

    /// The name of node `i`, `body.node` (each body's `origin` first).
    fn node_name(&self, i: usize) -> Option<&str> {
        let _ = i;
        None
    }

    /// Where the nodes are and how they move at `state`: `out[i]` for node
    /// i, for as many as `out` holds.
    fn nodes(&self, state: &State<NQ, NU>, out: &mut [NodeState]) -> Result<(), SolverError> {
        let _ = (state, out);
        Ok(())
    }

    /// The name of constraint row `i` (of p, A_c and λ: `loop.force1`…,
    /// `loop.moment1`…), for messages that must say which loop did not
    /// close; none unless the solver has them.
    fn constraint_name(&self, i: usize) -> Option<&str> {
        let _ = i;
        None
    }

    /// How many loops [`Solver::loop_loads`] reports; none unless the
    /// solver has them.
    fn loop_count(&self) -> usize {
        0
    }

    /// The name of loop `i`.
    fn loop_name(&self, i: usize) -> Option<&str> {
        let _ = i;
        None
    }

    /// The loads of the constraint forces `lambda` (of
    /// [`Derivatives::lambda`]) at q in ground axes: `out[l]` for loop l, for
    /// as many as `out` holds.
    fn loop_loads(
        &self,
        q: &SVector<f64, NQ>,
        lambda: &SVector<f64, NC>,
        out: &mut [LoopLoad],
    ) -> Result<(), SolverError> {
        let _ = (q, lambda, out);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::all_finite;

    /// Against `f64::is_finite` value by value: every non-finite kind at
    /// every position of a slice long enough to have both whole chunks of
    /// eight and a remainder, among extreme finite values (whose products
    /// with zero are zeros of either sign).
    #[test]
    fn all_finite_agrees_with_is_finite() {
        let finite = [
            0.0,
            -0.0,
            1.0,
            -f64::MAX,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            -3.5,
        ];
        let mut values: [f64; 21] = core::array::from_fn(|i| finite[i % finite.len()]);
        assert!(all_finite(&values));
        assert!(all_finite(&[]));
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN] {
            for i in 0..values.len() {
                let kept = values[i];
                values[i] = bad;
                assert_eq!(
                    all_finite(&values),
                    values.iter().all(|v| v.is_finite()),
                    "{bad} at {i}"
                );
                assert!(!all_finite(&values));
                values[i] = kept;
            }
        }
    }
}
