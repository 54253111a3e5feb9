//! Robot descriptions nobody here wrote (mechanisms/urdf/: a UR5 and a
//! Franka Panda from example-robot-data), read through the URDF import:
//! the generated solvers and the reference against Pinocchio's `aba` on
//! the same files (mechanisms/urdf/pinocchio_aba.json, written offline by
//! pinocchio_aba.py, which explains the speed conventions: Pinocchio's
//! joint rates become flexloop's absolute hinge speeds ω_child · axis).

use flexloop_runtime::{Inputs, Solver, State};
use flexloop_testkit::check::reference;
use serde_json::Value;
use std::path::Path;

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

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
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms/urdf");
    let data: Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("pinocchio_aba.json")).unwrap()).unwrap();
    let expect = &data["robots"][robot];
    // One-dof joints only: each coordinate is its speed's angle or slide,
    // and Pinocchio's joint j is flexloop's speed and input `name.r` or `name.t1`.
    assert_eq!((NQ, solver.quaternions().len()), (NU, 0));
    let slot: Vec<usize> = expect["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| {
            let j = j.as_str().unwrap();
            let at = |list: &[&str]| {
                list.iter()
                    .position(|n| *n == format!("{j}.r") || *n == format!("{j}.t1"))
            };
            let speed = at(speeds).unwrap();
            assert_eq!(Some(speed), at(inputs), "{j}");
            speed
        })
        .collect();
    assert_eq!(slot.len(), NU, "{robot}: every speed is a Pinocchio joint");
    let mut worst: f64 = 0.0;
    for s in expect["states"].as_array().unwrap() {
        let (q, u, tau, udot) = (
            numbers(&s["q"]),
            numbers(&s["u"]),
            numbers(&s["tau"]),
            numbers(&s["udot"]),
        );
        let mut state = State::<NQ, NU>::zeros();
        let mut loads = Inputs::<NI, 0>::zeros();
        let mut want = nalgebra::SVector::<f64, NU>::zeros();
        for (j, &i) in slot.iter().enumerate() {
            (state.q[i], state.u[i], loads.loads[i], want[i]) = (q[j], u[j], tau[j], udot[j]);
        }
        let got = solver.derivatives(&state, &loads).unwrap().rate.u;
        worst = worst.max((got - want).amax() / want.amax().max(1.0));
    }
    worst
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
