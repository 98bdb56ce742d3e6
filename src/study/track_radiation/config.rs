//! `[radiation]` of `pipeline.toml` (stage 5, Section II.E): the schema and its checks.

use serde::{Deserialize, Serialize};

/// `radiation.ground`: what lies under the rails for their radiation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SlabGround {
    /// The slab surface as a rigid plane (image sources).
    Rigid,
    /// Free field.
    None,
}

/// `[radiation]`: the rail and slab sound transfer functions (stage 5, Section II.E).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadiationConfig {
    /// `"default"` (60 kg/m rail) or a CSV file `y_m,z_m` of the right rail's outline.
    pub rail_outline: String,
    /// Largest boundary element (m).
    pub panel_size_m: f64,
    /// `"rigid"` (slab surface as a rigid plane, image sources) or `"none"` (free field).
    pub ground: SlabGround,
    /// Step in γ and κ of the stored boundary solutions (rad/m).
    pub boundary_step_per_m: f64,
    /// Step of the receiver tables (rad/m).
    pub receiver_step_per_m: f64,
    /// Evanescent waves with κ above this carry no sound to the receivers (rad/m).
    pub evanescent_kappa_max_per_m: f64,
    /// Points per axis of the |RSTF| and |SSTF| maps.
    pub map_points: usize,
}
