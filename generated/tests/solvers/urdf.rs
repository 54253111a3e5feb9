//! Robot descriptions nobody here wrote (mechanisms/urdf/: a UR5 and a
//! Franka Panda from example-robot-data), read through the URDF import:
//! the generated solvers and the reference against Pinocchio's `aba` on
//! the same files (`flexloop_testkit::pinocchio`; pinocchio_aba.py there
//! explains the speed conventions: Pinocchio's joint rates become
//! flexloop's absolute hinge speeds ω_child · axis).

use flexloop_runtime::Solver;
use flexloop_testkit::check::reference;
use flexloop_testkit::pinocchio::samples;
use std::path::Path;

/// Three routes (Pinocchio's ABA, the generated recursion, the dense
/// reference) in double precision on arms of 6–9 links: they agree to
/// ~1e-15 relative; 1e-10 is the bound the peer comparison promises.
const TOL: f64 = 1e-10;

/// Max over Pinocchio's states of |U̇ − U̇_pinocchio|∞ / max(1, |U̇_pinocchio|∞).
fn worst_difference<S: Solver<NQ, NU, 0, NI, 0>, const NQ: usize, const NU: usize, const NI: usize>(
    robot: &str,
    solver: &S,
    speeds: &[&str],
    inputs: &[&str],
) -> f64 {
    assert!(solver.quaternions().is_empty());
    samples::<NQ, NU, NI>(robot, speeds, inputs)
        .iter()
        .map(|s| {
            let got = solver.derivatives(&s.state, &s.inputs).unwrap().rate.u;
            (got - s.udot).amax() / s.udot.amax().max(1.0)
        })
        .fold(0.0, f64::max)
}

macro_rules! against_pinocchio {
    ($($name:ident: $m:ident;)*) => {$(
        #[test]
        fn $name() {
            use crate::$m as m;
            let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../mechanisms/urdf/", stringify!($m), ".urdf");
            let dense = reference::<{ m::NQ }, { m::NU }, 0, { m::NI }, 0>(Path::new(file));
            let generated = worst_difference(stringify!($m), &m::Solver, &m::SPEEDS, &m::INPUTS);
            let by_reference = worst_difference(stringify!($m), &dense, &m::SPEEDS, &m::INPUTS);
            eprintln!("{}: generated {generated:e}, reference {by_reference:e}", stringify!($m));
            assert!(generated <= TOL && by_reference <= TOL, "{generated:e} {by_reference:e}");
        }
    )*};
}

against_pinocchio! {
    ur5_accelerates_as_pinocchio_computes: ur5;
    panda_accelerates_as_pinocchio_computes: panda;
}
