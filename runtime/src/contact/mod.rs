//! Wheel/rail contact mechanics: profiles, contact geometry tables, Hertz, Kalker's linear theory,
//! creep-force saturation laws, contact work and wear indices, and the wheel/rail external block.
//!
//! See each submodule for its conventions and references.

pub mod block;
pub mod creep;
pub mod exact;
pub mod geometry;
pub mod hertz;
pub mod kalker;
pub mod profile;
