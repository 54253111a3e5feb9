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

/// The paper's multiloops (not in `every_mechanism!`: their reference is
/// slow in debug builds) at fewer states. Their bar was 2.4e-6 to 4.5e-5
/// from κ(M)/c²; from Skeel's condition it is 2e-9 to 1.2e-8, so an error
/// of 1e-6 relative no longer passes (`check::solution_tolerance`).
mod multiloops {
    fn compare<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
        file: &str,
        solver: &S,
        coordinates: &[&str],
    ) where
        S: flexloop_runtime::Solver<NQ, NU, NC, NI, NP> + Sync,
    {
        let path = crate::common::root().join(file);
        // Unoptimized, multiloop_12's methods need more than a test
        // thread's 2 MB of stack.
        let worst = std::thread::scope(|scope| {
            std::thread::Builder::new()
                .stack_size(64 << 20)
                .spawn_scoped(scope, || {
                    flexloop_testkit::check::compare(&path, solver, coordinates, 10, 0x5eed_0002)
                })
                .expect("a thread")
                .join()
                .expect("no panic")
        })
        .unwrap_or_else(|m| panic!("{m}"));
        eprintln!("{file}: worst relative error {worst:e} over 10 states");
    }

    per_mechanism! { compare;
        multiloop_4: flexloop_generated::multiloop_4, "mechanisms/multiloop_4.toml";
        multiloop_8: flexloop_generated::multiloop_8, "mechanisms/multiloop_8.toml";
        multiloop_12: flexloop_generated::multiloop_12, "mechanisms/multiloop_12.toml";
    }
}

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

/// The bar itself on the flagship mechanism: at random states of
/// multiloop_8 it stays below 1e-7 for U̇ and μ (κ(M)/c² gave up to 4.5e-5),
/// so a relative error of 1e-6 fails the comparison.
#[test]
fn the_multiloop_bar_catches_an_error_of_one_in_a_million() {
    use flexloop_generated::multiloop_8 as m;
    use flexloop_runtime::Solver;
    let fixed = crate::common::reference::<{ m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>(
        "mechanisms/multiloop_8.toml",
    );
    let mut rng = flexloop_testkit::Rng::new(0xba5);
    for _ in 0..5 {
        let (state, inputs) = check::random_state::<{ m::NQ }, { m::NU }, { m::NI }, { m::NP }>(
            &mut rng,
            &m::COORDINATES,
            m::Solver.quaternions(),
        );
        let bar = check::solution_tolerance(fixed.reference(), &state, &inputs).unwrap();
        assert!(bar.udot < 1e-7 && bar.multipliers < 1e-7, "{bar:?}");
    }
}
