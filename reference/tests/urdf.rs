//! Robot descriptions nobody here wrote (mechanisms/urdf/: a UR5 and a
//! Franka Panda from example-robot-data), read through the URDF import and
//! solved by the reference, against Pinocchio's `aba` on the same files
//! (mechanisms/urdf/pinocchio_aba.json, written offline by
//! pinocchio_aba.py, which explains the speed conventions).

use flexloop_model::SlotNames;
use flexloop_reference::{Reference, State};
use nalgebra::DVector;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn urdf_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms/urdf")
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Two independent O(n)/dense routes in double precision on arms of
/// 6–9 links with inertias from 1e-5 to 0.2 kg m²: they agree to ~1e-14
/// relative; 1e-10 is the bound the peer comparison promises.
const TOL: f64 = 1e-10;

#[test]
fn imported_robots_accelerate_as_pinocchio_computes() {
    let data: Value =
        serde_json::from_str(&std::fs::read_to_string(urdf_dir().join("pinocchio_aba.json")).unwrap())
            .unwrap();
    for (robot, expect) in data["robots"].as_object().unwrap() {
        let model = flexloop_model::load(urdf_dir().join(format!("{robot}.urdf"))).unwrap();
        let reference = Reference::new(model);
        let l = &reference.plan().layout;
        // One-dof joints only: each coordinate is its speed's angle or slide.
        assert_eq!((l.coordinates, l.quaternions.len()), (l.speeds, 0));
        let names = SlotNames::new(reference.model(), reference.plan());
        // Pinocchio's joint j is flexloop's speed (and input) `name.r` or `name.t1`.
        let slot: Vec<usize> = expect["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| {
                let j = j.as_str().unwrap();
                let at = |list: &[String]| {
                    list.iter()
                        .position(|n| *n == format!("{j}.r") || *n == format!("{j}.t1"))
                };
                let (speed, input) = (at(&names.speeds).unwrap(), at(&names.inputs).unwrap());
                assert_eq!(speed, input, "{j}");
                speed
            })
            .collect();
        assert_eq!(slot.len(), l.speeds, "{robot}: every speed is a Pinocchio joint");
        let mut worst: f64 = 0.0;
        for s in expect["states"].as_array().unwrap() {
            let (q, u, tau, udot) = (
                numbers(&s["q"]),
                numbers(&s["u"]),
                numbers(&s["tau"]),
                numbers(&s["udot"]),
            );
            let mut state = State {
                q: DVector::zeros(l.coordinates),
                u: DVector::zeros(l.speeds),
            };
            let mut inputs = vec![0.0; l.inputs.len()];
            let mut want = DVector::zeros(l.speeds);
            for (j, &i) in slot.iter().enumerate() {
                (state.q[i], state.u[i], inputs[i], want[i]) = (q[j], u[j], tau[j], udot[j]);
            }
            let got = reference.evaluate(&state, &inputs, &[]).unwrap().udot;
            let error = (&got - &want).amax() / want.amax().max(1.0);
            assert!(
                error <= TOL,
                "{robot}: {error:e} relative\n got {got}\nwant {want}"
            );
            worst = worst.max(error);
        }
        eprintln!("{robot}: worst relative difference to Pinocchio {worst:e}");
    }
}
