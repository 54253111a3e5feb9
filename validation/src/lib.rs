//! Cross-checks of flexloop's flexible-body model against models built
//! along other paths: the beam of [`beam`] as a flexible body and as
//! chains of rigid slices ([`cases`] runs them, [`compare`] compares).

pub mod beam;
pub mod cases;
pub mod compare;
pub mod run;

/// The generated solvers of the cross-check mechanisms (build.rs).
pub mod solvers {
    include!(concat!(env!("OUT_DIR"), "/mechanisms.rs"));
}
