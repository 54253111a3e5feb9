//! The instantaneous power balance of the reference tests, on the compiled
//! solvers' accelerations: dE/dt along (q̇, U̇) of the compiled solver, taken
//! exactly by the reference's dual-number energy, equals the power of the
//! inputs and prescribed-dof loads minus what the dampers dissipate, at
//! random states whose speeds satisfy A_c U = 0 (so λ does no work).

use crate::common::reference;
use flexloop_runtime::{Solver, Weighting, project_velocities};
use flexloop_testkit::Rng;
use flexloop_testkit::check::{random_state, tolerance};
use nalgebra::{DVector, SVector};

/// dE/dt and the power terms are sums of O(10²) products of the state;
/// they balance to the accuracy of U̇: `check::tolerance` of each state
/// (1e-9, or 100 κ(M) ε for ill-conditioned mass matrices).
const STATES: usize = 50;

fn balance<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    file: &str,
    solver: &S,
    coordinates: &[&str],
) where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let fixed = reference::<NQ, NU, NC, NI, NP>(file);
    let r = fixed.reference();
    let mut rng = Rng::new(0x90e7);
    let mut worst = 0.0f64;
    for i in 0..STATES {
        let (mut state, inputs) = random_state::<NQ, NU, NI, NP>(&mut rng, coordinates, solver.quaternions());
        let given = DVector::from_column_slice(state.u.as_slice());
        let all = SVector::from_element(true);
        project_velocities(solver, &mut state, &all, Weighting::Euclidean).unwrap();
        if state.u.amax() < 1e-6 * given.amax() {
            // Locked here: a linkage that moves only on its closed
            // configurations (Bricard's: rank 5 of 5 at a random q, 4 on
            // the loop). At the file's closed state its speeds move.
            state.q = SVector::from_column_slice(r.initial_state().q.as_slice());
            state.u.copy_from_slice(given.as_slice());
            project_velocities(solver, &mut state, &all, Weighting::Euclidean).unwrap();
        }
        let got = solver.derivatives(&state, &inputs).unwrap();
        let dynamic = flexloop_reference::State {
            q: DVector::from_column_slice(state.q.as_slice()),
            u: DVector::from_column_slice(state.u.as_slice()),
        };
        let (qdot, udot) = (
            DVector::from_column_slice(got.rate.q.as_slice()),
            DVector::from_column_slice(got.rate.u.as_slice()),
        );
        let rates = r.energy_rate(&dynamic, &qdot, &udot).unwrap();
        let power = r
            .evaluate(&dynamic, inputs.loads.as_slice(), inputs.prescribed.as_slice())
            .unwrap();
        let rhs = power.input_power - power.dissipation;
        // The size of the products summed in dE/dt = Uᵀ M U̇ + …: a
        // force-free system has every rate zero, and its error is measured
        // against this.
        let m = r.mass_matrix(&dynamic.q).unwrap();
        let products = dynamic.u.abs().dot(&(m.abs() * udot.abs()));
        let scale = products
            + rates.kinetic.abs()
            + rates.elastic.abs()
            + rates.joint_springs.abs()
            + rates.gravity.abs()
            + rates.point_springs.abs()
            + power.input_power.abs()
            + power.dissipation;
        let err = (rates.total() - rhs).abs() / scale.max(1e-300);
        worst = worst.max(err);
        let tol = tolerance(r, &dynamic.q).unwrap();
        assert!(
            err <= tol,
            "{file} state {i}: dE/dt = {}, power = {rhs}, relative error {err:e}",
            rates.total()
        );
    }
    eprintln!("{file}: worst relative power error {worst:e} over {STATES} states");
}

every_mechanism!(balance);
