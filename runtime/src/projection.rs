//! Loop closure: Newton projection of positions onto p(q) = 0, projection
//! of speeds onto A_c(q) U = 0, and assembly of consistent initial states.

use crate::State;
use crate::linalg::solve_semidefinite;
use crate::solver::{Solver, SolverError};
use nalgebra::{SMatrix, SVector};

/// Pivots below this fraction of the largest are dependent constraints.
const RANK_TOL: f64 = 1e-12;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOptions {
    /// Converged when max |p_i| ≤ `tolerance` (m, rad), or when it is
    /// below the rounding floor of p at q ([`rounding_floor`]), which is
    /// larger where coordinates are large (unwrapped joint angles of
    /// thousands of radians, far positions).
    pub tolerance: f64,
    pub max_iterations: u32,
}

impl NewtonOptions {
    /// Why these options cannot converge, if they cannot: the tolerance
    /// must be positive and finite.
    pub fn check(&self) -> Result<(), &'static str> {
        if self.tolerance > 0.0 && self.tolerance.is_finite() {
            Ok(())
        } else {
            Err("the Newton tolerance must be a positive number")
        }
    }
}

/// The residual p(q) cannot be computed more accurately than the rounding of
/// q itself carries through: a coordinate of magnitude |q| is known to
/// ε|q|, which moves p by up to ε|q| times a row sum of A_c (p's rate along
/// the speeds; the joint coordinates' rates are the speeds). Measured on
/// the four-bar with crank and coupler angles unwrapped to ±4 000 rad
/// (±40 000 rad), Newton stagnates at |p| = 1.2e-12 (7.7e-12), where this
/// floor is 5.7e-12 (5.5e-11); at ordinary angles it is ~1e-15, far below
/// any tolerance.
pub fn rounding_floor<const NQ: usize, const NC: usize, const NU: usize>(
    q: &SVector<f64, NQ>,
    jacobian: &SMatrix<f64, NC, NU>,
) -> f64 {
    floor_at(q, max_row_sum(jacobian))
}

/// max_i Σ_j |A_ij|, the scale of [`rounding_floor`].
pub(crate) fn max_row_sum<const NC: usize, const NU: usize>(a: &SMatrix<f64, NC, NU>) -> f64 {
    a.row_iter().map(|r| r.abs().sum()).fold(0.0, f64::max)
}

/// [`rounding_floor`] from the row sum of A_c.
pub(crate) fn floor_at<const NQ: usize>(q: &SVector<f64, NQ>, row_sum: f64) -> f64 {
    f64::EPSILON * q.amax().max(1.0) * row_sum
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            tolerance: 1e-12,
            max_iterations: 10,
        }
    }
}

/// The outcome of a position projection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonReport {
    pub iterations: u32,
    /// max |p_i| at the end.
    pub residual: f64,
    pub converged: bool,
    /// Rank of the constraint rows at the last iterate.
    pub rank: usize,
}

/// How speeds are projected onto A_c U = 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weighting {
    /// The smallest change |ΔU|.
    Euclidean,
    /// The smallest change in kinetic energy ΔUᵀ M ΔU, using the solver's
    /// M⁻¹A_cᵀ; falls back to `Euclidean` when the solver has none.
    Mass,
}

/// The mask of `joint_speeds` ([`Solver::joint_speeds`]) as a vector:
/// `true` for a joint speed (every speed when the slice is empty).
pub fn joint_mask<const NU: usize>(joint_speeds: &[bool]) -> SVector<bool, NU> {
    SVector::from_fn(|i, _| joint_speeds.get(i).copied().unwrap_or(true))
}

/// `free`, unless holding the other speeds loses rank in A_c (a loop the
/// free speeds cannot close, e.g. one whose path has no joint): then every
/// speed.
pub fn closing_mask<const NC: usize, const NU: usize>(
    a: &SMatrix<f64, NC, NU>,
    free: &SVector<bool, NU>,
) -> SVector<bool, NU> {
    let zero = SVector::<f64, NC>::zeros();
    let m = masked(a, free);
    let (_, held) = solve_semidefinite(&(m * m.transpose()), &zero, RANK_TOL);
    let (_, all) = solve_semidefinite(&(a * a.transpose()), &zero, RANK_TOL);
    if held < all { SVector::repeat(true) } else { *free }
}

/// A_c with the columns of held speeds zeroed: those speeds get no correction.
pub(crate) fn masked<const NC: usize, const NU: usize>(
    a: &SMatrix<f64, NC, NU>,
    free: &SVector<bool, NU>,
) -> SMatrix<f64, NC, NU> {
    let mut m = *a;
    for (j, f) in free.iter().enumerate() {
        if !f {
            m.column_mut(j).fill(0.0);
        }
    }
    m
}

/// Gauss–Newton on p(q) = 0 with minimum-norm corrections in speed space:
/// δU = −Y(AY)⁻¹p with A = A_c (the rate of p along U at closure) and Y = Aᵀ
/// (Euclidean) or M⁻¹Aᵀ (mass metric: the correction of least kinetic
/// energy), applied as q ← q + W(q) δU, then unit quaternions renormalized,
/// so corrections move along the configuration manifold. Speeds with
/// `free[i] = false` are held (e.g. the modal speeds, to close a loop with
/// the joints alone). Bounded by `max_iterations`; never panics; a
/// configuration without solution ends with `converged = false`.
pub fn project_positions<
    S,
    const NQ: usize,
    const NU: usize,
    const NC: usize,
    const NI: usize,
    const NP: usize,
>(
    solver: &S,
    q: &mut SVector<f64, NQ>,
    free: &SVector<bool, NU>,
    weighting: Weighting,
    options: &NewtonOptions,
) -> Result<NewtonReport, SolverError>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let mut report = NewtonReport {
        iterations: 0,
        residual: 0.0,
        converged: false,
        rank: 0,
    };
    loop {
        // p(q) first: A_c (a pass per speed) only when a step is due.
        let residual = solver.residual(q)?;
        report.residual = residual.amax();
        if !report.residual.is_finite() {
            return Err(SolverError::NonFiniteResult);
        }
        if report.residual <= options.tolerance {
            report.converged = true;
            return Ok(report);
        }
        let c = solver.constraints(q)?;
        if report.residual <= rounding_floor(q, &c.jacobian) {
            report.converged = true;
            return Ok(report);
        }
        if report.iterations >= options.max_iterations {
            return Ok(report);
        }
        let a = masked(&c.jacobian, free);
        let y = metric(solver, q, &a, free, weighting)?;
        let (mu, rank) = solve_semidefinite(&(a * y), &c.residual, RANK_TOL);
        report.rank = rank;
        let du = -(y * mu);
        let step = solver.coordinate_rates(q, &du)?;
        let candidate = *q + step;
        if !candidate.iter().all(|x| x.is_finite()) {
            return Ok(report);
        }
        *q = candidate;
        let mut s = State {
            q: *q,
            u: SVector::<f64, NU>::zeros(),
        };
        s.normalize_quaternions(solver.quaternions());
        *q = s.q;
        report.iterations += 1;
    }
}

/// Y of the chosen metric: M⁻¹Aᵀ when asked for and available (and no speed
/// is held), else the (masked) Aᵀ.
fn metric<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    q: &SVector<f64, NQ>,
    a: &SMatrix<f64, NC, NU>,
    free: &SVector<bool, NU>,
    weighting: Weighting,
) -> Result<SMatrix<f64, NU, NC>, SolverError>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let response = match weighting {
        Weighting::Mass if free.iter().all(|f| *f) => solver.constraint_response(q)?,
        _ => None,
    };
    Ok(response.unwrap_or_else(|| a.transpose()))
}

/// Projects U onto A_c(q) U = 0 (minimum change in the chosen metric, held
/// speeds unchanged); returns max |A_c U| afterwards.
pub fn project_velocities<
    S,
    const NQ: usize,
    const NU: usize,
    const NC: usize,
    const NI: usize,
    const NP: usize,
>(
    solver: &S,
    state: &mut State<NQ, NU>,
    free: &SVector<bool, NU>,
    weighting: Weighting,
) -> Result<f64, SolverError>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let c = solver.constraints(&state.q)?;
    let a = masked(&c.jacobian, free);
    // ΔU = −Y (A Y)⁻¹ A U with Y = M⁻¹Aᵀ (mass metric) or Aᵀ.
    let y = metric(solver, &state.q, &a, free, weighting)?;
    // The held speeds still contribute to A_c U; only the free ones change.
    let (mu, _) = solve_semidefinite(&(a * y), &(c.jacobian * state.u), RANK_TOL);
    state.u -= y * mu;
    Ok((c.jacobian * state.u).amax())
}

/// Consistent initial conditions from an approximate state: positions by
/// [`project_positions`], then speeds by [`project_velocities`], in the
/// given metric, holding the speeds (and the coordinates they drive) marked
/// `false` in `free`, e.g. a crank angle the user set.
pub fn assemble<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    state: &mut State<NQ, NU>,
    free: &SVector<bool, NU>,
    weighting: Weighting,
    options: &NewtonOptions,
) -> Result<(NewtonReport, f64), SolverError>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let report = project_positions(solver, &mut state.q, free, weighting, options)?;
    let velocity = project_velocities(solver, state, free, weighting)?;
    Ok((report, velocity))
}
