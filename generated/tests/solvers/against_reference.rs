//! Every compiled solver against the dense reference formulation (Kane's
//! equations assembled and solved densely, independent code) at random
//! states: derivatives, λ, prescribed-dof loads, energy, W(q), p(q), A_c(q).

use flexloop_runtime::{Solver, State};
use flexloop_testkit::check;

const STATES: usize = 60;

fn compare<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    file: &str,
    solver: &S,
    coordinates: &[&str],
) where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let path = crate::common::root().join(file);
    let worst =
        check::compare(&path, solver, coordinates, STATES, 0x5eed_0001).unwrap_or_else(|m| panic!("{m}"));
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
