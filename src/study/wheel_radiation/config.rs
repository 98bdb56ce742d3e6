//! `[wheel_radiation]` of `pipeline.toml` (stage 4, Section II.D): the schema and its checks.

use serde::{Deserialize, Serialize};

/// `wheel_radiation.model`: how the wheel's sound power is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WheelRadiationModel {
    /// Axisymmetric BEM per circumferential order.
    Bem,
    /// Per-mode radiation efficiencies (fast, no BEM).
    Efficiency,
}

/// `wheel_radiation.ground`: the ground's effect on the wheel's power.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WheelGround {
    /// Free field (the paper's choice).
    None,
    /// The monopole-image correction of the power for the rigid ground.
    Image,
}

/// `[wheel_radiation]`: the sound power of the wheel (stage 4, Section II.D).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelRadiationConfig {
    /// `"bem"` (axisymmetric BEM) or `"efficiency"` (the per-mode efficiency model, no BEM).
    pub model: WheelRadiationModel,
    /// BEM frequencies per octave (log grid from frequency_min_hz to the top band's edge).
    pub frequencies_per_octave: usize,
    /// Acoustic panels per wavelength.
    pub panels_per_wavelength: f64,
    /// Longest acoustic panel (m).
    pub max_panel_m: f64,
    /// Close a hollow axle's bore for the acoustics.
    pub close_bore: bool,
    /// CHIEF rings inside the steel.
    pub chief_points: usize,
    /// `"none"` (free field, the paper's choice) or `"image"` (monopole-image correction of the
    /// power for the rigid ground).
    pub ground: WheelGround,
    /// Speeds of the power figures (km/h; those among study.speeds_kmh).
    pub plot_speeds_kmh: Vec<f64>,
}
