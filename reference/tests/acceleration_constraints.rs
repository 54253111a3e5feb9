//! The solved accelerations satisfy the loop constraints at acceleration
//! level: A_c U̇ + (dA_c/dt) U = 0, with dA_c/dt by central differences of
//! A_c along q̇ (an independent check of the dual-number Ȧ_c U).

mod common;

use common::{MODAL, Rng, random_state};
use flexloop_model::load;
use flexloop_reference::Reference;
use std::path::Path;

#[test]
fn every_loop_kind_holds_at_acceleration_level() {
    for (i, name) in [
        "loop_spherical",
        "loop_revolute",
        "loop_hooke",
        "loop_weld",
        "loop_components",
        "zoo_rigid",
        "loop_weld_flexible",
    ]
    .iter()
    .enumerate()
    {
        let r = Reference::new(
            load(Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/{name}.toml"))).unwrap(),
        );
        let l = &r.plan().layout;
        let mut rng = Rng(900 + i as u64);
        for k in 0..50 {
            let s = random_state(&r, &mut rng, MODAL, 1.0);
            let out = r
                .evaluate(&s, &vec![0.0; l.inputs.len()], &vec![0.0; l.prescribed.len()])
                .unwrap();
            let (a, _) = r.constraints(&s.q).unwrap();
            // Central differences with h = 1e-6: truncation O(h²) ≈ 1e-12 of
            // the O(1) second derivatives, round-off ≈ ε/h ≈ 1e-10.
            let h = 1e-6;
            let (ap, _) = r.constraints(&(&s.q + &out.qdot * h)).unwrap();
            let (am, _) = r.constraints(&(&s.q - &out.qdot * h)).unwrap();
            let adot_u = (ap - am) / (2.0 * h) * &s.u;
            let res = (&a * &out.udot + &adot_u).amax();
            assert!(res < 1e-7 * (1.0 + adot_u.amax()), "{name} state {k}: {res:e}");
        }
    }
}
