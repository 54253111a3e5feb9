//! Every compiled solver against the dense reference formulation (Kane's
//! equations assembled and solved densely, independent code) at random
//! states: derivatives, λ, prescribed-dof loads, energy, W(q), p(q), A_c(q).

use crate::common::{Rng, random_state, reference};
use flexloop_runtime::{Solver, State};
use nalgebra::SMatrix;

fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    if R * C == 0 {
        return 0.0;
    }
    (a - b).norm() / b.norm().max(1e-12)
}

/// Both solvers evaluate the same equations in double precision along
/// different routes (an O(n) recursion against dense assembly and Gaussian
/// elimination); they agree to ~1e-13 at the states drawn here, and the
/// worst mass-matrix conditioning of these mechanisms (~1e4) leaves three
/// orders of margin at 1e-9.
const TOL: f64 = 1e-9;

const STATES: usize = 60;

fn compare<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    file: &str,
    solver: &S,
    coordinates: &[&str],
) where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let reference = reference::<NQ, NU, NC, NI, NP>(file);
    let mut rng = Rng(0x5eed_0001);
    let mut worst = 0.0f64;
    for i in 0..STATES {
        let (state, inputs) = random_state::<NQ, NU, NI, NP>(&mut rng, coordinates, solver.quaternions());
        let want = reference.derivatives(&state, &inputs).unwrap();
        let got = solver
            .derivatives(&state, &inputs)
            .unwrap_or_else(|e| panic!("{file} state {i}: {e}"));
        let errs = [
            rel(&got.rate.q, &want.rate.q),
            rel(&got.rate.u, &want.rate.u),
            rel(&got.lambda, &want.lambda),
            rel(&got.prescribed_loads, &want.prescribed_loads),
        ];
        assert!(
            errs.iter().all(|e| *e < TOL),
            "{file} state {i}: relative errors of q̇, U̇, λ, loads: {errs:?}\n  got U̇ {}\n want U̇ {}",
            got.rate.u,
            want.rate.u
        );
        let (e, ew) = (solver.energy(&state).unwrap(), reference.energy(&state).unwrap());
        assert!(
            (e - ew).abs() <= TOL * ew.abs().max(1.0),
            "{file} state {i}: energy {e} vs {ew}"
        );
        let (c, cw) = (
            solver.constraints(&state.q).unwrap(),
            reference.constraints(&state.q).unwrap(),
        );
        let closure = [rel(&c.residual, &cw.residual), rel(&c.jacobian, &cw.jacobian)];
        assert!(
            closure.iter().all(|e| *e < TOL),
            "{file} state {i}: p, A_c errors {closure:?}"
        );
        let (w, ww) = (
            solver.rate_matrix(&state.q).unwrap(),
            reference.rate_matrix(&state.q).unwrap(),
        );
        assert!(rel(&w, &ww) < TOL, "{file} state {i}: W error {:e}", rel(&w, &ww));
        worst = errs.into_iter().chain(closure).fold(worst, f64::max);
    }
    eprintln!("{file}: worst relative error {worst:e} over {STATES} states");
}

every_mechanism!(compare);

#[test]
fn the_initial_state_table_is_the_mechanism_files() {
    use flexloop_generated::four_bar as m;
    let model = flexloop_model::load(crate::common::root().join("mechanisms/four_bar.toml")).unwrap();
    let angles: Vec<f64> = model
        .bodies
        .iter()
        .flat_map(|b| b.joint.initial_coordinates.iter().copied())
        .collect();
    let State { q, .. } = m::INITIAL;
    assert_eq!(q.as_slice(), &angles[..]);
}
