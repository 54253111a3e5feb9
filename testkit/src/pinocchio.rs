//! Pinocchio's forward dynamics of the URDF robots in mechanisms/urdf/
//! (`pinocchio_aba.json`, written offline by `pinocchio_aba.py`, which
//! explains the speed conventions), laid out in a solver's state and input
//! vectors.

use flexloop_runtime::{Inputs, State};
use nalgebra::SVector;
use serde_json::Value;
use std::path::Path;

/// One state of a robot: flexloop's state, inputs and the U̇ Pinocchio's
/// `aba` gives there, and Pinocchio's own (q, v, τ) for timing it.
pub struct Sample<const NQ: usize, const NU: usize, const NI: usize> {
    pub state: State<NQ, NU>,
    pub inputs: Inputs<NI, 0>,
    pub udot: SVector<f64, NU>,
    pub pinocchio: [Vec<f64>; 3],
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default()
}

/// Every state of `robot`, placed by the solver's speed and input names
/// (`joint.r` or `joint.t1` for Pinocchio's joint `joint`). One-dof joints
/// only (NQ = NU, the coordinates in the speeds' order), as in these robots.
pub fn samples<const NQ: usize, const NU: usize, const NI: usize>(
    robot: &str,
    speeds: &[&str],
    inputs: &[&str],
) -> Vec<Sample<NQ, NU, NI>> {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms/urdf/pinocchio_aba.json");
    let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let data: Value = serde_json::from_str(&text).unwrap();
    let expect = &data["robots"][robot];
    assert_eq!(NQ, NU, "{robot}: one-dof joints only");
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
            let speed = at(speeds).unwrap_or_else(|| panic!("{robot}: no speed for joint {j}"));
            assert_eq!(Some(speed), at(inputs), "{robot}: joint {j}");
            speed
        })
        .collect();
    assert_eq!(slot.len(), NU, "{robot}: every speed is a Pinocchio joint");
    expect["states"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let (q, u, tau, udot) = (
                numbers(&s["q"]),
                numbers(&s["u"]),
                numbers(&s["tau"]),
                numbers(&s["udot"]),
            );
            let mut sample = Sample {
                state: State::zeros(),
                inputs: Inputs::zeros(),
                udot: SVector::zeros(),
                pinocchio: [q.clone(), numbers(&s["v"]), tau.clone()],
            };
            for (j, &i) in slot.iter().enumerate() {
                sample.state.q[i] = q[j];
                sample.state.u[i] = u[j];
                sample.inputs.loads[i] = tau[j];
                sample.udot[i] = udot[j];
            }
            sample
        })
        .collect()
}
