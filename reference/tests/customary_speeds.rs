//! The customary speeds U_c = C(q) U (`Reference::customary_speeds`, the
//! oracle of the generator's customary formulation) against what they
//! mean: for angle, displacement and modal coordinates they are the
//! coordinate rates q̇; for a spherical joint the relative angular velocity
//! whose quaternion rate is ė = ½ e ⊗ ω_rel; and U̇_c = C U̇ + Ċ U is the
//! rate of U_c along the motion, by central differences.

mod common;

use common::{MODAL, Rng, random_state};
use flexloop_model::{JointKind, load};
use flexloop_reference::{Reference, State};
use nalgebra::{DVector, Quaternion};
use std::path::Path;

#[test]
fn customary_speeds_are_relative_rates_and_their_rates_are_exact() {
    for (i, name) in ["zoo_rigid", "zoo_flexible", "loop_components_flexible"]
        .iter()
        .enumerate()
    {
        let r = Reference::new(
            load(Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/{name}.toml"))).unwrap(),
        );
        let (model, l) = (r.model(), &r.plan().layout);
        let mut rng = Rng(700 + i as u64);
        for _ in 0..20 {
            let s = random_state(&r, &mut rng, MODAL, 1.0);
            let out = r
                .evaluate(&s, &vec![0.0; l.inputs.len()], &vec![0.0; l.prescribed.len()])
                .unwrap();
            let cs = r.customary_speeds(&s, &out.udot).unwrap();
            let (uc, ucdot) = (cs.u, cs.udot);
            // U_c and q̇ are sums of a few O(1) products along different
            // rows (relative rates against W; the quaternion product against
            // the rate map): they agree to a few ulps, 1e-14 absolute.
            for (b, slots) in model.bodies.iter().zip(&l.bodies) {
                let (jc, ju) = (&slots.joint_coordinates, &slots.joint_speeds);
                match b.joint.kind {
                    JointKind::Revolute { .. } | JointKind::Hooke { .. } | JointKind::Slider { .. } => {
                        for (c, u) in jc.clone().zip(ju.clone()) {
                            assert!((uc[u] - out.qdot[c]).abs() < 1e-14, "{name}: {}", b.joint.name);
                        }
                    }
                    JointKind::Spherical => {
                        // ė = ½ e ⊗ (0, ω_rel).
                        let e = Quaternion::new(
                            s.q[jc.start],
                            s.q[jc.start + 1],
                            s.q[jc.start + 2],
                            s.q[jc.start + 3],
                        );
                        let w = Quaternion::new(0.0, uc[ju.start], uc[ju.start + 1], uc[ju.start + 2]);
                        let edot = (e * w) * 0.5;
                        for (k, x) in [edot.w, edot.i, edot.j, edot.k].into_iter().enumerate() {
                            assert!(
                                (x - out.qdot[jc.start + k]).abs() < 1e-14,
                                "{name}: {}",
                                b.joint.name
                            );
                        }
                    }
                    _ => {}
                }
                for (c, u) in slots.modal_coordinates.clone().zip(slots.modal_speeds.clone()) {
                    assert!((uc[u] - out.qdot[c]).abs() < 1e-14, "{name}: {} modes", b.name);
                }
            }
            // U_c along (q̇, U̇), central differences with h = 1e-6:
            // truncation O(h²) ≈ 1e-12, round-off ≈ ε/h ≈ 1e-10.
            let h = 1e-6;
            let at = |t: f64| {
                let st = State {
                    q: &s.q + &out.qdot * t,
                    u: &s.u + &out.udot * t,
                };
                r.customary_speeds(&st, &DVector::zeros(l.speeds)).unwrap().u
            };
            let fd = (at(h) - at(-h)) / (2.0 * h);
            let err = (&fd - &ucdot).norm() / ucdot.norm().max(1.0);
            assert!(err < 1e-8, "{name}: U̇_c against differences {err:e}");
        }
    }
}
