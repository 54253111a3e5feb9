//! Modal preprocessing: from a physical description to the modal data of a
//! flexible body.
//!
//! One discrete [`MassModel`] per body (rigid slices with a translation and
//! a small rotation per mode) yields the rigid mass properties and every
//! modal integral, so they are mutually consistent by construction. The
//! [`BeamSpec`] FE model builds that mass model for a clamped beam, and
//! [`BeamBody`] for several beams and a hub.

mod beam;
mod beam_body;
mod clean;
mod correction;
mod data;
mod eigen;
mod file;
mod mass_model;
mod pinned;
mod section;
mod shortening;

pub use beam::{BeamModes, BeamSpec, BeyondTip, Direction, MassModelKind};
pub use beam_body::BeamBody;
pub use clean::{RELATIVE_ZERO, clean};
pub use data::{ModalData, body_mass_matrix};
pub use eigen::{lowest_modes, symmetric_eigen};
pub use file::to_toml;
pub use mass_model::{MassModel, Slice};
pub use pinned::pinned_frequencies;
pub use section::Section;
pub use shortening::{NodeShortening, Shortening};
