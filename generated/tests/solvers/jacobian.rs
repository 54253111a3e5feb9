//! The compiled Jacobians (built with `Builder::jacobian`): the unrolled
//! one small solvers get and the one assembled from the directional
//! derivative, against central differences of the reference
//! (`flexloop_testkit::differences`).

use crate::common;
use flexloop_runtime::jacobian::assemble;
use flexloop_runtime::{Jacobian, Solver};
use flexloop_testkit::Rng;
use flexloop_testkit::check::random_state;
use flexloop_testkit::differences::{At, TOLERANCE, errors};
use nalgebra::{DMatrix, DVector};

/// The Jacobian's blocks as one matrix: rows (q̇, U̇, λ), columns (θ, U,
/// inputs), θ the tangent coordinates (one per speed).
fn stacked<const NQ: usize, const NU: usize, const NC: usize, const NI: usize>(
    j: &Jacobian<NQ, NU, NC, NI>,
) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(NQ + NU + NC, NU + NU + NI);
    let mut put = |r: usize, c: usize, b: DMatrix<f64>| m.view_mut((r, c), b.shape()).copy_from(&b);
    put(0, 0, DMatrix::from_column_slice(NQ, NU, j.qdot_q.as_slice()));
    put(0, NU, DMatrix::from_column_slice(NQ, NU, j.qdot_u.as_slice()));
    put(NQ, 0, DMatrix::from_column_slice(NU, NU, j.udot_q.as_slice()));
    put(NQ, NU, DMatrix::from_column_slice(NU, NU, j.udot_u.as_slice()));
    put(
        NQ,
        NU + NU,
        DMatrix::from_column_slice(NU, NI, j.udot_inputs.as_slice()),
    );
    put(
        NQ + NU,
        0,
        DMatrix::from_column_slice(NC, NU, j.lambda_q.as_slice()),
    );
    put(
        NQ + NU,
        NU,
        DMatrix::from_column_slice(NC, NU, j.lambda_u.as_slice()),
    );
    put(
        NQ + NU,
        NU + NU,
        DMatrix::from_column_slice(NC, NI, j.lambda_inputs.as_slice()),
    );
    m
}

/// A Jacobian whose every entry is NaN: the solver must write each one
/// (structural zeros included), and one it missed fails the comparison.
fn poisoned<const NQ: usize, const NU: usize, const NC: usize, const NI: usize>()
-> Box<Jacobian<NQ, NU, NC, NI>> {
    let mut j = Box::new(Jacobian::<NQ, NU, NC, NI>::zeros());
    j.qdot_q.fill(f64::NAN);
    j.qdot_u.fill(f64::NAN);
    j.udot_q.fill(f64::NAN);
    j.udot_u.fill(f64::NAN);
    j.udot_inputs.fill(f64::NAN);
    j.lambda_q.fill(f64::NAN);
    j.lambda_u.fill(f64::NAN);
    j.lambda_inputs.fill(f64::NAN);
    j
}

/// On the test thread's own 2 MB stack, as a user's debug tests call it
/// (this file's solvers' Jacobians and the reference's dual numbers
/// measured to fit in 512 kB, not in 256 kB).
fn check<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    file: &str,
    solver: &S,
    coordinates: &[&str],
) where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let fixed = common::reference::<NQ, NU, NC, NI, NP>(file);
    let reference = fixed.reference();
    let mut rng = Rng::new(23);
    let mut worst = [0.0f64; 3];
    let mut done = 0;
    while done < 3 {
        let (state, inputs) = random_state::<NQ, NU, NI, NP>(&mut rng, coordinates, solver.quaternions());
        let q = DVector::from_column_slice(state.q.as_slice());
        // Away from rank loss of the loops, as in the value comparisons.
        if reference.constraint_conditioning(&q).unwrap() < 1e-3 {
            continue;
        }
        done += 1;
        // The solver's own (unrolled where it is small enough) and the one
        // assembled from its directional derivatives.
        let mut j = poisoned::<NQ, NU, NC, NI>();
        assert!(
            solver.jacobian(&state, &inputs, &mut j).unwrap(),
            "{file}: built with the Jacobian"
        );
        let mut columns = poisoned::<NQ, NU, NC, NI>();
        assert!(assemble(solver, &state, &inputs, &mut columns).unwrap());
        let at = At {
            q,
            u: DVector::from_column_slice(state.u.as_slice()),
            inputs: DVector::from_column_slice(inputs.loads.as_slice()),
            prescribed: DVector::from_column_slice(inputs.prescribed.as_slice()),
        };
        for jacobian in [&j, &columns] {
            let errs = errors(reference, &stacked(jacobian), &at);
            for (b, e) in errs.iter().enumerate() {
                worst[b] = worst[b].max(*e);
                assert!(
                    *e < TOLERANCE,
                    "{file}: block {} off by {e:e}",
                    ["q̇", "U̇", "λ"][b]
                );
            }
        }
        // ∂q̇/∂U is W(q), which the solver also computes by itself.
        let w = solver.rate_matrix(&state.q).unwrap();
        assert!((j.qdot_u - w).norm() <= 1e-14 * w.norm().max(1.0), "{file}: W");
    }
    eprintln!(
        "{file}: compiled Jacobian, worst relative error q̇ {:.1e} U̇ {:.1e} λ {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

per_mechanism! { check;
    // All four are small enough to get the unrolled Jacobian (within
    // `flexloop_codegen::render::UNROLLED_JACOBIAN`); `assemble` checks
    // the one assembled from their directional derivatives.
    four_bar: crate::four_bar_jacobian, "mechanisms/four_bar.toml";
    satellite_boom: crate::satellite_boom_jacobian, "mechanisms/satellite_boom.toml";
    zoo_rigid: crate::zoo_rigid_jacobian, "reference/tests/data/zoo_rigid.toml";
    loop_components_flexible: crate::loop_components_flexible_jacobian,
        "reference/tests/data/loop_components_flexible.toml";
}

#[test]
fn a_solver_built_without_it_has_no_jacobian() {
    use flexloop_generated::pendulum as m;
    let mut j = Jacobian::<{ m::NQ }, { m::NU }, { m::NC }, { m::NI }>::zeros();
    let state = flexloop_runtime::State::zeros();
    let inputs = flexloop_runtime::Inputs::zeros();
    assert!(!m::Solver.jacobian(&state, &inputs, &mut j).unwrap());
    assert_eq!(j, Jacobian::zeros());
}

/// Speeds of 1e200 overflow U̇'s derivatives (they grow as U²): the
/// Jacobian says so, in every seed group's check, and does not hand back
/// infinities.
#[test]
fn an_overflowing_jacobian_is_an_error() {
    use crate::zoo_rigid_jacobian as m;
    let (mut state, inputs) = random_state::<{ m::NQ }, { m::NU }, { m::NI }, { m::NP }>(
        &mut Rng::new(5),
        &m::COORDINATES,
        m::Solver.quaternions(),
    );
    let mut j = Box::new(Jacobian::<{ m::NQ }, { m::NU }, { m::NC }, { m::NI }>::zeros());
    assert!(m::Solver.jacobian(&state, &inputs, &mut j).unwrap());
    state.u *= 1e200;
    assert_eq!(
        m::Solver.jacobian(&state, &inputs, &mut j),
        Err(flexloop_runtime::SolverError::NonFiniteResult)
    );
}
