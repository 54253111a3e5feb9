//! The mass-weighted velocity projection on compiled solvers: the
//! generated `constraint_response` (M⁻¹A_cᵀ, the derivative of U̇ with
//! respect to λ taken from the generator's graph) against the reference's
//! (its dense M factored, A_cᵀ solved), and `project_velocities` with
//! `Weighting::Mass` giving the same speeds on both, on A_c U = 0.

use crate::common::reference;
use flexloop_runtime::{Solver, Weighting, project_velocities};
use flexloop_testkit::Rng;
use flexloop_testkit::check::{CONDITIONING, random_state, tolerance};
use nalgebra::{DVector, SVector};

const STATES: usize = 20;

fn mass_projection<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    file: &str,
    solver: &S,
    coordinates: &[&str],
) where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    if NC == 0 {
        return;
    }
    let fixed = reference::<NQ, NU, NC, NI, NP>(file);
    let r = fixed.reference();
    let mut rng = Rng::new(0x3a55);
    let (mut i, mut worst) = (0, 0.0f64);
    while i < STATES {
        let (state, _) = random_state::<NQ, NU, NI, NP>(&mut rng, coordinates, solver.quaternions());
        let q = DVector::from_column_slice(state.q.as_slice());
        if r.constraint_conditioning(&q).unwrap() < CONDITIONING {
            continue;
        }
        i += 1;
        let Some(got) = solver.constraint_response(&state.q).unwrap() else {
            // ∂U̇/∂λ is M⁻¹A_cᵀ only without prescribed motion.
            assert!(NP > 0, "{file}: no constraint_response without prescribed dofs");
            return;
        };
        let want = fixed
            .constraint_response(&state.q)
            .unwrap()
            .expect("the reference has it");
        // M⁻¹A_cᵀ is as well conditioned as U̇ (the same factorization of
        // M solved for other right-hand sides): `check::tolerance`.
        let tol = tolerance(r, &q).unwrap();
        let err = (got - want).norm() / want.norm();
        worst = worst.max(err);
        assert!(
            err <= tol,
            "{file} state {i}: M⁻¹A_cᵀ relative error {err:e} > {tol:e}"
        );
        // The projections of one state in the mass metric.
        let (mut a, mut b) = (state, state);
        let free = SVector::from_element(true);
        let ra = project_velocities(solver, &mut a, &free, Weighting::Mass).unwrap();
        let rb = project_velocities(&fixed, &mut b, &free, Weighting::Mass).unwrap();
        let scale = state.u.amax().max(1e-300);
        // A_c U = 0 to round-off of the products A_c U (entries O(1) here).
        assert!(
            ra <= 1e-10 * scale && rb <= 1e-10 * scale,
            "{file} state {i}: |A_c U| {ra:e}, {rb:e}"
        );
        assert!(
            (a.u - b.u).amax() <= tol * scale,
            "{file} state {i}: mass projections differ by {:e}",
            (a.u - b.u).amax()
        );
    }
    eprintln!("{file}: worst M⁻¹A_cᵀ relative error {worst:e} over {STATES} states");
}

every_mechanism!(mass_projection);
