//! A quasi-static start for flexible bodies: the modal coordinates deflected
//! and the modal speeds set so that, under the state's rigid-body motion,
//! the modes neither move nor accelerate (q̇_m = 0, U̇_m = 0), with the loops
//! closed.
//!
//! Why: a flexible body released undeformed into a whirl, a spin or under
//! gravity rings at its modal frequencies. Undamped, the ringing never
//! ends and shows in the joint coordinates, so an integrator that is to be
//! accurate there has to resolve it, an L-stable one included (it would
//! damp the ringing, at an error of its amplitude). From the relaxed start
//! the modes follow the slow motion quasi-statically, and the stiff
//! integrator ([`crate::rosenbrock`]) takes steps set by that motion.
//! For a relative equilibrium (a steady whirl or spin) the relaxed state is
//! exact: the deflection rides along unchanged.
//!
//! Method: Newton on the modal coordinates x with r(x) = U̇_m(q(x), U(x)),
//! where U_m(x) makes q̇_m = 0: each modal coordinate's row of q̇ = W U
//! solved for its own modal speed (σ in efficient speeds, q̇ in customary
//! ones), the other speeds as they are. ∂r/∂x is taken
//! by forward differences (one evaluation per mode). After each solve the
//! loops are closed through the joints alone, and the two alternate until
//! a Newton step after the closure is within the tolerance.
//!
//! Stack: an NU × NU matrix and its factors (115 kB each at NU = 120).

use crate::State;
use crate::linalg::Lu;
use crate::projection::{NewtonOptions, NewtonReport, Weighting, assemble, joint_mask};
use crate::solver::{Inputs, Solver, SolverError};
use nalgebra::{SMatrix, SVector};

/// What [`relax`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Relaxed {
    /// Newton steps on the modal coordinates, over all closures.
    pub iterations: u32,
    /// Loop closures.
    pub closures: u32,
    pub evaluations: u64,
    /// max |U̇_m| at the relaxed state (the modal speeds' units per s).
    pub residual: f64,
    /// max |Δx| of the last Newton step.
    pub step: f64,
}

/// Why [`relax`] could not relax the modes; the state is left as it was.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RelaxError {
    Solver(SolverError),
    /// The solver's modal speeds and coordinates do not pair up
    /// ([`Solver::joint_coordinates`]): modal speed `speed` (NU: a
    /// coordinate) is left over.
    Unpaired {
        speed: usize,
    },
    /// ∂U̇_m/∂q_m is singular: a mode without stiffness holds no deflection.
    Singular,
    /// The loops do not close through the joints at a deflected state.
    Loops(NewtonReport),
    /// The modal coordinates still moved by `step` after `iterations`.
    NotConverged {
        iterations: u32,
        step: f64,
    },
}

impl core::fmt::Display for RelaxError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RelaxError::Solver(e) => write!(f, "{e}"),
            RelaxError::Unpaired { speed } => {
                write!(
                    f,
                    "the solver's modal speeds and coordinates do not pair up (at speed {speed})"
                )
            }
            RelaxError::Singular => write!(f, "the modal stiffness is singular: a mode holds no deflection"),
            RelaxError::Loops(r) => write!(
                f,
                "the loops do not close through the joints at the deflected state (residual {:e} after {} iterations)",
                r.residual, r.iterations
            ),
            RelaxError::NotConverged { iterations, step } => write!(
                f,
                "the modal coordinates still moved by {step:e} after {iterations} Newton steps"
            ),
        }
    }
}

impl From<SolverError> for RelaxError {
    fn from(e: SolverError) -> Self {
        RelaxError::Solver(e)
    }
}

/// Relaxes the modes of `state` under `inputs` (module docs). Converged when
/// a Newton step moves no modal coordinate by more than
/// `options.tolerance` · max(1, max |x|), in at most `options.max_iterations`
/// steps per closure and as many closures; the loops are closed with the
/// same options. A mechanism without modes is returned as it is.
pub fn relax<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    state: &mut State<NQ, NU>,
    inputs: &Inputs<NI, NP>,
    options: &NewtonOptions,
) -> Result<Relaxed, RelaxError>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let joints = joint_mask::<NU>(solver.joint_speeds());
    let coordinate = pairing(solver, &joints)?;
    let mut x = *state;
    let mut done = Relaxed {
        iterations: 0,
        closures: 0,
        evaluations: 0,
        residual: 0.0,
        step: 0.0,
    };
    if joints.iter().all(|&j| j) {
        return Ok(done);
    }
    let modal = |k: usize| coordinate[k] < NQ;
    for _ in 0..options.max_iterations.max(1) {
        let mut first = None;
        for _ in 0..options.max_iterations.max(1) {
            let (r, jacobian) = linearized(solver, &x, inputs, &joints, &coordinate, &mut done)?;
            let lu = Lu::factor(&jacobian).ok_or(RelaxError::Singular)?;
            let dx = lu.solve(&r);
            let (mut step, mut size) = (0.0_f64, 1.0_f64);
            for k in (0..NU).filter(|&k| modal(k)) {
                let i = coordinate[k];
                x.q[i] -= dx[k];
                step = step.max(libm::fabs(dx[k]));
                size = size.max(libm::fabs(x.q[i]));
            }
            done.iterations += 1;
            done.step = step;
            first.get_or_insert(step / size);
            if !step.is_finite() {
                return Err(RelaxError::Singular);
            }
            if step <= options.tolerance * size {
                break;
            }
        }
        at_rest(solver, &mut x, &joints, &coordinate)?;
        if NC > 0 {
            done.closures += 1;
            let (report, _) = assemble(solver, &mut x, &joints, Weighting::Euclidean, options)?;
            if !report.converged {
                return Err(RelaxError::Loops(report));
            }
            at_rest(solver, &mut x, &joints, &coordinate)?;
        }
        if NC == 0 || first.is_some_and(|s| s <= options.tolerance) {
            let d = solver.derivatives(&x, inputs)?;
            done.evaluations += 1;
            done.residual = (0..NU)
                .filter(|&k| modal(k))
                .map(|k| libm::fabs(d.rate.u[k]))
                .fold(0.0, f64::max);
            *state = x;
            return Ok(done);
        }
    }
    Err(RelaxError::NotConverged {
        iterations: done.iterations,
        step: done.step,
    })
}

/// For each speed, its modal coordinate (NQ for a joint speed): the k-th
/// modal speed's is the k-th modal coordinate ([`Solver::joint_coordinates`]).
fn pairing<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    joints: &SVector<bool, NU>,
) -> Result<[usize; NU], RelaxError>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let marks = solver.joint_coordinates();
    let mut modal = (0..NQ).filter(|&i| !marks.get(i).copied().unwrap_or(true));
    let mut coordinate = [NQ; NU];
    for (k, slot) in coordinate.iter_mut().enumerate().filter(|(k, _)| !joints[*k]) {
        *slot = modal.next().ok_or(RelaxError::Unpaired { speed: k })?;
    }
    match modal.next() {
        Some(_) => Err(RelaxError::Unpaired { speed: NU }),
        None => Ok(coordinate),
    }
}

/// Sets each modal speed so that its coordinate does not move: the modal
/// row of q̇ = W U solved for its own speed, the others as they are.
fn at_rest<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    x: &mut State<NQ, NU>,
    joints: &SVector<bool, NU>,
    coordinate: &[usize; NU],
) -> Result<(), SolverError>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let w = solver.rate_matrix(&x.q)?;
    for k in (0..NU).filter(|&k| !joints[k]) {
        let i = coordinate[k];
        let rest: f64 = (0..NU).filter(|&c| c != k).map(|c| w[(i, c)] * x.u[c]).sum();
        x.u[k] = -rest / w[(i, k)];
    }
    Ok(())
}

/// r = U̇ with the joint rows zeroed, and ∂r/∂x in the modal rows and
/// columns (forward differences, steps √ε · max(1, |x_i|)) with the identity
/// in the joint ones, at `x` with its modal speeds at rest.
#[allow(clippy::type_complexity)]
fn linearized<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    x: &State<NQ, NU>,
    inputs: &Inputs<NI, NP>,
    joints: &SVector<bool, NU>,
    coordinate: &[usize; NU],
    done: &mut Relaxed,
) -> Result<(SVector<f64, NU>, SMatrix<f64, NU, NU>), SolverError>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let residual = |at: &State<NQ, NU>, done: &mut Relaxed| -> Result<SVector<f64, NU>, SolverError> {
        let mut y = *at;
        at_rest(solver, &mut y, joints, coordinate)?;
        done.evaluations += 1;
        let udot = solver.derivatives(&y, inputs)?.rate.u;
        Ok(SVector::from_fn(|k, _| if joints[k] { 0.0 } else { udot[k] }))
    };
    let r = residual(x, done)?;
    let mut jacobian = SMatrix::<f64, NU, NU>::identity();
    for c in (0..NU).filter(|&c| !joints[c]) {
        let mut y = *x;
        let i = coordinate[c];
        let h = libm::sqrt(f64::EPSILON) * libm::fmax(1.0, libm::fabs(y.q[i]));
        y.q[i] += h;
        jacobian.set_column(c, &((residual(&y, done)? - r) / h));
    }
    Ok((r, jacobian))
}
