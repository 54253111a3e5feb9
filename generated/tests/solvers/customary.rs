//! The compiled solvers of the recursive algorithm in customary speeds
//! (built with `Builder::formulation(RecursiveCustomary)`: relative rates,
//! modal q̇) against the dense reference, its states and results mapped
//! into those speeds, with the same checks and bar as the other solvers
//! (`flexloop_testkit::check::compare_in`).

use crate::common::compare_labelled;
use flexloop_testkit::check::Speeds;

per_mechanism! { compare_labelled, ("customary", 0x5eed_0004, Speeds::Customary);
    satellite_boom: crate::satellite_boom_customary, "mechanisms/satellite_boom.toml";
    spin_up_beam: crate::spin_up_beam_customary, "mechanisms/spin_up_beam.toml";
    zoo_rigid: crate::zoo_rigid_customary, "reference/tests/data/zoo_rigid.toml";
    loop_components_flexible: crate::loop_components_flexible_customary,
        "reference/tests/data/loop_components_flexible.toml";
}
