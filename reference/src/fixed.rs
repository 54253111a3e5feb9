//! The reference behind the runtime's [`Solver`] trait, for integrating it
//! with the same integrators and projections as a generated solver.

use crate::{Error, Reference, State};
use flexloop_runtime::{Constraints, Derivatives, Inputs, LoopLoad, NodeState, Solver, SolverError};
use nalgebra::{DVector, SMatrix, SVector};

/// A [`Reference`] whose sizes are compile-time constants: NQ coordinates,
/// NU speeds, NC constraint rows, NI inputs, NP prescribed speeds.
pub struct FixedSize<const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize> {
    reference: Reference,
    /// `SlotNames::nodes`.
    node_names: Vec<String>,
    /// `SlotNames::constraints`.
    constraint_names: Vec<String>,
    /// `Layout::joint_speed_mask`.
    joint_speeds: Vec<bool>,
    /// `Layout::joint_coordinate_mask`.
    joint_coordinates: Vec<bool>,
}

/// The mechanism's sizes differ from the adapter's constants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SizeMismatch {
    /// (coordinates, speeds, constraint rows, inputs, prescribed) of the mechanism.
    pub mechanism: [usize; 5],
}

impl<const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>
    FixedSize<NQ, NU, NC, NI, NP>
{
    pub fn new(reference: Reference) -> Result<Self, SizeMismatch> {
        let l = &reference.plan().layout;
        let sizes = [
            l.coordinates,
            l.speeds,
            l.constraint_rows,
            l.inputs.len(),
            l.prescribed.len(),
        ];
        if sizes != [NQ, NU, NC, NI, NP] {
            return Err(SizeMismatch { mechanism: sizes });
        }
        let names = flexloop_model::SlotNames::new(reference.model(), reference.plan());
        Ok(FixedSize {
            joint_speeds: l.joint_speed_mask(),
            joint_coordinates: l.joint_coordinate_mask(),
            reference,
            node_names: names.nodes,
            constraint_names: names.constraints,
        })
    }

    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    fn dynamic(state: &flexloop_runtime::State<NQ, NU>) -> State {
        State {
            q: DVector::from_column_slice(state.q.as_slice()),
            u: DVector::from_column_slice(state.u.as_slice()),
        }
    }
}

fn convert(e: Error) -> SolverError {
    match e {
        Error::Length { .. } | Error::NonFinite { .. } => SolverError::NonFiniteState,
        Error::ZeroQuaternion { .. } => SolverError::ZeroQuaternion,
        Error::DegenerateSpring { .. } => SolverError::DegenerateSpring,
        Error::SingularMassMatrix => SolverError::SingularMassMatrix,
        Error::NonFiniteResult => SolverError::NonFiniteResult,
    }
}

impl<const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>
    Solver<NQ, NU, NC, NI, NP> for FixedSize<NQ, NU, NC, NI, NP>
{
    fn quaternions(&self) -> &[usize] {
        &self.reference.plan().layout.quaternions
    }

    fn joint_speeds(&self) -> &[bool] {
        &self.joint_speeds
    }

    fn joint_coordinates(&self) -> &[bool] {
        &self.joint_coordinates
    }

    fn derivatives(
        &self,
        state: &flexloop_runtime::State<NQ, NU>,
        inputs: &Inputs<NI, NP>,
    ) -> Result<Derivatives<NQ, NU, NC, NP>, SolverError> {
        let e = self
            .reference
            .evaluate(
                &Self::dynamic(state),
                inputs.loads.as_slice(),
                inputs.prescribed.as_slice(),
            )
            .map_err(convert)?;
        Ok(Derivatives {
            rate: flexloop_runtime::State {
                q: SVector::from_column_slice(e.qdot.as_slice()),
                u: SVector::from_column_slice(e.udot.as_slice()),
            },
            lambda: SVector::from_column_slice(e.lambda.as_slice()),
            prescribed_loads: SVector::from_column_slice(e.prescribed_loads.as_slice()),
            // The prescribed dofs' selection rows are independent of each
            // other and of the loops' free columns, so the loops' own rank
            // is the rest (the rank of the generated solvers' 𝒜).
            rank: e.constraint_rank.saturating_sub(NP),
        })
    }

    fn rate_matrix(&self, q: &SVector<f64, NQ>) -> Result<SMatrix<f64, NQ, NU>, SolverError> {
        let w = self
            .reference
            .rate_matrix(&DVector::from_column_slice(q.as_slice()))
            .map_err(convert)?;
        Ok(SMatrix::from_column_slice(w.as_slice()))
    }

    fn constraints(&self, q: &SVector<f64, NQ>) -> Result<Constraints<NC, NU>, SolverError> {
        let (a, p) = self
            .reference
            .constraints(&DVector::from_column_slice(q.as_slice()))
            .map_err(convert)?;
        Ok(Constraints {
            residual: SVector::from_column_slice(p.as_slice()),
            jacobian: SMatrix::from_column_slice(a.as_slice()),
        })
    }

    fn constraint_response(&self, q: &SVector<f64, NQ>) -> Result<Option<SMatrix<f64, NU, NC>>, SolverError> {
        let qd = DVector::from_column_slice(q.as_slice());
        let m = self.reference.mass_matrix(&qd).map_err(convert)?;
        let (a, _) = self.reference.constraints(&qd).map_err(convert)?;
        let chol = m.cholesky().ok_or(SolverError::SingularMassMatrix)?;
        Ok(Some(SMatrix::from_column_slice(
            chol.solve(&a.transpose()).as_slice(),
        )))
    }

    fn energy(&self, state: &flexloop_runtime::State<NQ, NU>) -> Result<f64, SolverError> {
        Ok(self
            .reference
            .energy(&Self::dynamic(state))
            .map_err(convert)?
            .total())
    }

    fn node_count(&self) -> usize {
        self.node_names.len()
    }

    fn node_name(&self, i: usize) -> Option<&str> {
        self.node_names.get(i).map(String::as_str)
    }

    fn nodes(
        &self,
        state: &flexloop_runtime::State<NQ, NU>,
        out: &mut [NodeState],
    ) -> Result<(), SolverError> {
        let nodes = self.reference.nodes(&Self::dynamic(state)).map_err(convert)?;
        for (slot, n) in out.iter_mut().zip(nodes) {
            *slot = n;
        }
        Ok(())
    }

    fn loop_count(&self) -> usize {
        self.reference.model().loops.len()
    }

    fn constraint_name(&self, i: usize) -> Option<&str> {
        self.constraint_names.get(i).map(String::as_str)
    }

    fn loop_name(&self, i: usize) -> Option<&str> {
        self.reference.model().loops.get(i).map(|l| l.name.as_str())
    }

    fn loop_loads(
        &self,
        q: &SVector<f64, NQ>,
        lambda: &SVector<f64, NC>,
        out: &mut [LoopLoad],
    ) -> Result<(), SolverError> {
        let (q, lambda) = (
            DVector::from_column_slice(q.as_slice()),
            DVector::from_column_slice(lambda.as_slice()),
        );
        let loads = self.reference.loop_loads(&q, &lambda).map_err(convert)?;
        for (slot, l) in out.iter_mut().zip(loads) {
            *slot = l;
        }
        Ok(())
    }
}
