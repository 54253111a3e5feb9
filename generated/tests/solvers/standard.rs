//! The compiled solvers of the standard formulation (paper Eq. 117, built
//! with `Builder::formulation(Standard)`: dense M, LDLᵀ, multipliers)
//! against the dense reference, with the same checks and bar as the
//! recursive solvers (`flexloop_testkit::check::compare_in`).

use crate::common::compare_labelled;
use flexloop_testkit::check::Speeds;

per_mechanism! { compare_labelled, ("standard", 0x5eed_0003, Speeds::Efficient);
    four_bar: crate::four_bar_standard, "mechanisms/four_bar.toml";
    satellite_boom: crate::satellite_boom_standard, "mechanisms/satellite_boom.toml";
    satellite_boom_compact: crate::satellite_boom_standard_compact, "mechanisms/satellite_boom.toml";
    spin_up_beam: crate::spin_up_beam_standard, "mechanisms/spin_up_beam.toml";
    zoo_rigid: crate::zoo_rigid_standard, "reference/tests/data/zoo_rigid.toml";
    loop_components_flexible: crate::loop_components_flexible_standard,
        "reference/tests/data/loop_components_flexible.toml";
}
