//! Projection during a run with a reused constraint matrix (a chord
//! method): A_c changes little from one step to the next, so corrections
//! computed with the last one still contract the residuals p(q) and A_c U,
//! which are evaluated exactly each time (one pass each). A_c itself (a
//! pass per speed for a generated solver) is rebuilt only when an iteration
//! contracts a residual less than tenfold.
//!
//! Corrections are those of [`project_positions`](crate::project_positions)
//! and [`project_velocities`](crate::project_velocities) in the Euclidean
//! metric, δU = −Aᵀ(AAᵀ)⁻¹r, with the stored A and its columns of held
//! speeds zeroed ([`Chord::holding`]).

use crate::State;
use crate::linalg::solve_semidefinite;
use crate::projection::{NewtonOptions, closing_mask, floor_at, masked, max_row_sum};
use crate::solver::{Solver, SolverError};
use nalgebra::{SMatrix, SVector};

/// Pivots below this fraction of the largest are dependent constraints.
const RANK_TOL: f64 = 1e-12;

/// A residual must shrink at least this much per iteration on a stored A_c.
const CONTRACTION: f64 = 0.1;

/// What one projection did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChordReport {
    /// Whether q or U changed.
    pub changed: bool,
    /// max |p(q)| at the end, and whether it is within the tolerance.
    pub residual: f64,
    pub converged: bool,
    pub iterations: u32,
}

/// The stored A_c and where it was built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chord<const NC: usize, const NU: usize> {
    /// A_c with the columns of held speeds zeroed.
    a: SMatrix<f64, NC, NU>,
    /// max row sum of the whole A_c: the scale of p's rounding floor.
    row_sum: f64,
    /// The speeds corrections may change, and the coordinates they drive.
    free: SVector<bool, NU>,
    /// A_c holds at all (false before the first build).
    valid: bool,
    /// A_c was built at the current q.
    fresh: bool,
    /// Builds of A_c so far.
    pub builds: u64,
}

impl<const NC: usize, const NU: usize> Default for Chord<NC, NU> {
    /// Corrections through every speed.
    fn default() -> Self {
        Chord::holding(SVector::repeat(true))
    }
}

impl<const NC: usize, const NU: usize> Chord<NC, NU> {
    /// Corrections through the speeds marked `true` in `free` alone (and the
    /// coordinates they drive), e.g. the joint speeds, so a projection
    /// leaves the modal coordinates and speeds as integrated; through every
    /// speed where those cannot close the loops ([`closing_mask`], checked
    /// at each build of A_c).
    pub fn holding(free: SVector<bool, NU>) -> Self {
        Chord {
            a: SMatrix::zeros(),
            row_sum: 0.0,
            free,
            valid: false,
            fresh: false,
            builds: 0,
        }
    }

    /// Brings q onto p(q) = 0 (to `options.tolerance`, or the rounding
    /// floor of p where coordinates are large) and U onto
    /// A_c U = 0 (to the same number), each in at most
    /// `options.max_iterations` iterations.
    pub fn project<S, const NQ: usize, const NI: usize, const NP: usize>(
        &mut self,
        solver: &S,
        state: &mut State<NQ, NU>,
        options: &NewtonOptions,
    ) -> Result<ChordReport, SolverError>
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        let tol = options.tolerance;
        let mut report = ChordReport {
            changed: false,
            residual: 0.0,
            converged: false,
            iterations: 0,
        };
        let mut p = solver.residual(&state.q)?;
        while p.amax() > self.tolerance(tol, &state.q) {
            if !p.amax().is_finite() {
                return Err(SolverError::NonFiniteResult);
            }
            if report.iterations >= options.max_iterations {
                report.residual = p.amax();
                return Ok(report);
            }
            let du = self.correction(solver, &state.q, &p)?;
            state.q += solver.coordinate_rates(&state.q, &du)?;
            state.normalize_quaternions(solver.quaternions());
            self.fresh = false;
            let next = solver.residual(&state.q)?;
            // A poor contraction asks for A_c at the new q: a Newton step.
            self.valid &= next.amax() <= CONTRACTION * p.amax();
            p = next;
            report.iterations += 1;
            report.changed = true;
        }
        report.residual = p.amax();
        report.converged = true;
        let mut v = solver.velocity_residual(&state.q, &state.u)?;
        for _ in 0..options.max_iterations {
            if v.amax() <= tol {
                break;
            }
            state.u += self.correction(solver, &state.q, &v)?;
            let next = solver.velocity_residual(&state.q, &state.u)?;
            // On A_c of this q the correction is exact (the constraint is
            // linear in U); a stale one that contracts poorly is rebuilt.
            self.valid &= self.fresh || next.amax() <= CONTRACTION * v.amax();
            v = next;
            report.changed = true;
        }
        Ok(report)
    }

    /// The tolerance, or where larger the rounding floor of p at q on the
    /// last A_c built (stale or not, it gives the scale; before the first
    /// build, the tolerance).
    fn tolerance<const NQ: usize>(&self, tol: f64, q: &SVector<f64, NQ>) -> f64 {
        if self.builds > 0 {
            tol.max(floor_at(q, self.row_sum))
        } else {
            tol
        }
    }

    /// −Aᵀ(AAᵀ)⁻¹r with the stored A, built first at q if it is not valid.
    fn correction<S, const NQ: usize, const NI: usize, const NP: usize>(
        &mut self,
        solver: &S,
        q: &SVector<f64, NQ>,
        r: &SVector<f64, NC>,
    ) -> Result<SVector<f64, NU>, SolverError>
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        if !self.valid {
            let a = solver.constraints(q)?.jacobian;
            self.row_sum = max_row_sum(&a);
            self.a = masked(&a, &closing_mask(&a, &self.free));
            self.valid = true;
            self.fresh = true;
            self.builds += 1;
        }
        let (mu, _) = solve_semidefinite(&(self.a * self.a.transpose()), r, RANK_TOL);
        Ok(-(self.a.transpose() * mu))
    }
}
