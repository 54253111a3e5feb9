//! Derivatives of the dynamics: along one direction (what a generated
//! solver built with `Builder::jacobian` computes, exactly, by forward mode
//! over its graph), and the whole Jacobian assembled from them column by
//! column, into caller-owned storage (it can be large: keep it off small
//! stacks).

use crate::State;
use crate::lanes::LANES;
use crate::solver::{Inputs, Solver, SolverError};
use crate::tangent;
use nalgebra::{SMatrix, SVector};

/// A direction in the state and inputs: (δq, δU, δinputs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Direction<const NQ: usize, const NU: usize, const NI: usize> {
    pub q: SVector<f64, NQ>,
    pub u: SVector<f64, NU>,
    pub inputs: SVector<f64, NI>,
}

impl<const NQ: usize, const NU: usize, const NI: usize> Direction<NQ, NU, NI> {
    pub fn zeros() -> Self {
        Direction {
            q: SVector::zeros(),
            u: SVector::zeros(),
            inputs: SVector::zeros(),
        }
    }
}

/// The derivatives along a direction: (δq̇, δU̇) and δλ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tangent<const NQ: usize, const NU: usize, const NC: usize> {
    pub rate: State<NQ, NU>,
    pub lambda: SVector<f64, NC>,
}

/// ∂(q̇, U̇, λ)/∂(θ, U, inputs) by blocks, with θ the tangent coordinates
/// of q ([`crate::tangent`]): one per speed, a quaternion's three its
/// rotation in its own axes (δe = ½ e ⊗ (0, δθ)), so that every column is
/// a direction a solver's states move in.
#[derive(Debug, Clone, PartialEq)]
pub struct Jacobian<const NQ: usize, const NU: usize, const NC: usize, const NI: usize> {
    pub qdot_q: SMatrix<f64, NQ, NU>,
    /// W(q).
    pub qdot_u: SMatrix<f64, NQ, NU>,
    pub udot_q: SMatrix<f64, NU, NU>,
    pub udot_u: SMatrix<f64, NU, NU>,
    pub udot_inputs: SMatrix<f64, NU, NI>,
    pub lambda_q: SMatrix<f64, NC, NU>,
    pub lambda_u: SMatrix<f64, NC, NU>,
    pub lambda_inputs: SMatrix<f64, NC, NI>,
}

impl<const NQ: usize, const NU: usize, const NC: usize, const NI: usize> Jacobian<NQ, NU, NC, NI> {
    pub fn zeros() -> Self {
        Jacobian {
            qdot_q: SMatrix::zeros(),
            qdot_u: SMatrix::zeros(),
            udot_q: SMatrix::zeros(),
            udot_u: SMatrix::zeros(),
            udot_inputs: SMatrix::zeros(),
            lambda_q: SMatrix::zeros(),
            lambda_u: SMatrix::zeros(),
            lambda_inputs: SMatrix::zeros(),
        }
    }
}

/// Which block of the Jacobian a unit direction fills.
#[derive(Clone, Copy)]
enum Column {
    Q(usize),
    U(usize),
    Input(usize),
}

impl Column {
    /// The direction of this column at q: a tangent coordinate's
    /// ([`tangent::direction`]) or a unit one.
    fn direction<const NQ: usize, const NU: usize, const NI: usize>(
        self,
        q: &SVector<f64, NQ>,
        quaternions: &[usize],
    ) -> Direction<NQ, NU, NI> {
        let mut d = Direction::<NQ, NU, NI>::zeros();
        match self {
            Column::Q(k) => tangent::direction(q.as_slice(), quaternions, k, d.q.as_mut_slice()),
            Column::U(k) => d.u[k] = 1.0,
            Column::Input(k) => d.inputs[k] = 1.0,
        }
        d
    }

    /// Writes the tangent along this column's direction into `out`.
    fn store<const NQ: usize, const NU: usize, const NC: usize, const NI: usize>(
        self,
        t: &Tangent<NQ, NU, NC>,
        out: &mut Jacobian<NQ, NU, NC, NI>,
    ) {
        match self {
            Column::Q(k) => {
                out.qdot_q.set_column(k, &t.rate.q);
                out.udot_q.set_column(k, &t.rate.u);
                out.lambda_q.set_column(k, &t.lambda);
            }
            Column::U(k) => {
                out.qdot_u.set_column(k, &t.rate.q);
                out.udot_u.set_column(k, &t.rate.u);
                out.lambda_u.set_column(k, &t.lambda);
            }
            Column::Input(k) => {
                out.udot_inputs.set_column(k, &t.rate.u);
                out.lambda_inputs.set_column(k, &t.lambda);
            }
        }
    }

    /// Every column, in order: tangent coordinates, speeds, inputs.
    fn all(nu: usize, ni: usize) -> impl Iterator<Item = Column> {
        (0..nu)
            .map(Column::Q)
            .chain((0..nu).map(Column::U))
            .chain((0..ni).map(Column::Input))
    }
}

/// The Jacobian from directional derivatives along its columns' directions,
/// [`LANES`] columns per [`Solver::directional_derivatives`] call (or one
/// per [`Solver::directional_derivative`] call, for a solver with only
/// that), into `out`; `Ok(false)`, `out` untouched, when the solver has
/// neither.
pub fn assemble<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    state: &State<NQ, NU>,
    inputs: &Inputs<NI, NP>,
    out: &mut Jacobian<NQ, NU, NC, NI>,
) -> Result<bool, SolverError>
where
    S: Solver<NQ, NU, NC, NI, NP> + ?Sized,
{
    if by_lanes(solver, state, inputs, out)? {
        return Ok(true);
    }
    for column in Column::all(NU, NI) {
        match solver.directional_derivative(
            state,
            inputs,
            &column.direction(&state.q, solver.quaternions()),
        )? {
            Some(t) => column.store(&t, out),
            None => return Ok(false),
        }
    }
    Ok(true)
}

/// [`assemble`] by [`LANES`] columns per call; `Ok(false)`, `out`
/// untouched, when the solver has no [`Solver::directional_derivatives`].
fn by_lanes<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    state: &State<NQ, NU>,
    inputs: &Inputs<NI, NP>,
    out: &mut Jacobian<NQ, NU, NC, NI>,
) -> Result<bool, SolverError>
where
    S: Solver<NQ, NU, NC, NI, NP> + ?Sized,
{
    let mut columns = Column::all(NU, NI).peekable();
    while columns.peek().is_some() {
        let mut chunk = [None; LANES];
        let mut directions = [Direction::zeros(); LANES];
        for (slot, d) in chunk.iter_mut().zip(directions.iter_mut()) {
            if let Some(c) = columns.next() {
                *slot = Some(c);
                *d = c.direction(&state.q, solver.quaternions());
            }
        }
        let Some(tangents) = solver.directional_derivatives(state, inputs, &directions)? else {
            return Ok(false);
        };
        for (c, t) in chunk.iter().zip(&tangents) {
            if let Some(c) = c {
                c.store(t, out);
            }
        }
    }
    Ok(true)
}
