//! Every generated mechanism is a valid mechanism file, and the generator
//! covers what it promises over the seeds the property tests use.

use flexloop_model::{BodySource, Plan, load_str};
use flexloop_testkit::random_mechanism;
use std::collections::BTreeSet;

#[test]
fn generated_mechanisms_are_valid_and_cover_every_kind() {
    let (mut joints, mut loops) = (BTreeSet::new(), BTreeSet::new());
    let (mut max_modes, mut max_loops, mut max_bodies, mut prescribed) = (0, 0, 0, 0);
    for seed in 0..300 {
        let text = random_mechanism(seed);
        assert_eq!(text, random_mechanism(seed), "seed {seed} is not deterministic");
        let model = load_str(&text, format!("random_{seed}.toml"))
            .unwrap_or_else(|e| panic!("seed {seed}:\n{e}\n{text}"));
        let plan = Plan::new(&model);
        for b in &model.bodies {
            joints.insert(b.joint.kind.name());
            if matches!(b.source, BodySource::Beam { .. }) {
                max_modes = max_modes.max(b.modal.modes());
            }
        }
        for l in &model.loops {
            loops.insert(l.kind.name());
        }
        max_loops = max_loops.max(model.loops.len());
        max_bodies = max_bodies.max(model.bodies.len());
        prescribed += plan.layout.prescribed.len();
    }
    assert_eq!(joints.len(), 6, "{joints:?}");
    assert_eq!(loops.len(), 5, "{loops:?}");
    assert_eq!((max_modes, max_loops, max_bodies), (6, 3, 10));
    assert!(prescribed > 20, "{prescribed} prescribed dofs");
}
