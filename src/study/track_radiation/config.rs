//! `[radiation]` of `pipeline.toml` (stage 5, Section II.E): the schema and its checks.

use crate::config::Validator;
use crate::study::config::StudyConfig;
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

/// `[radiation]` (stage 5).
pub(crate) fn check_radiation(v: &mut Validator<'_>, c: &StudyConfig) {
    let r = &c.radiation;
    v.check(
        r.panel_size_m.is_finite() && r.panel_size_m >= 5e-4 && r.panel_size_m <= 0.02,
        "radiation.panel_size_m",
        r.panel_size_m,
        "must lie in [0.0005, 0.02] m (4 mm gives 0.06 dB at 2 kHz; keep below a tenth of the shortest wavelength)",
    );
    if c.air.sound_speed_m_per_s > 0.0 && r.panel_size_m > 0.0 {
        let lambda = c.air.sound_speed_m_per_s / crate::study::frequencies::band_top_edge_hz(c);
        v.check(
            r.panel_size_m <= lambda / 6.0,
            "radiation.panel_size_m",
            r.panel_size_m,
            &format!("is too coarse for study.frequency_max_hz: the shortest wavelength is {lambda:.4} m, panels must be at most a sixth of it"),
        );
    }
    v.check(
        r.boundary_step_per_m.is_finite()
            && r.boundary_step_per_m > 0.0
            && r.boundary_step_per_m <= 1.0,
        "radiation.boundary_step_per_m",
        r.boundary_step_per_m,
        "must lie in (0, 1] rad/m (the boundary solutions vary on a scale of 1/(rail spacing))",
    );
    v.check(
        r.receiver_step_per_m.is_finite()
            && r.receiver_step_per_m >= 1e-3
            && r.receiver_step_per_m <= r.boundary_step_per_m,
        "radiation.receiver_step_per_m",
        r.receiver_step_per_m,
        "must be at least 0.001 rad/m and at most radiation.boundary_step_per_m",
    );
    let far_receiver = c
        .receivers
        .iter()
        .map(|x| x.distance_m.hypot(x.height_above_rail_m))
        .fold(0.0, f64::max);
    if far_receiver > 0.0 && r.receiver_step_per_m > 0.0 {
        v.check(
            r.receiver_step_per_m * far_receiver <= 2.5,
            "radiation.receiver_step_per_m",
            r.receiver_step_per_m,
            &format!("must be at most 2.5/R for the farthest receiver (R = {far_receiver:.1} m: ≤ {:.3} rad/m)", 2.5 / far_receiver),
        );
    }
    v.check(
        (8..=2000).contains(&r.map_points),
        "radiation.map_points",
        r.map_points,
        "must be an integer in [8, 2000]",
    );
}
