//! Stage 5's checks of the configuration: the ranges of its sections' values and what they
//! must agree on with the rest of the study.

use crate::config::Validator;
use crate::study::config::StudyConfig;
use crate::study::stage::FileFacts;

/// Every check of the stage.
pub fn check(v: &mut Validator<'_>, c: &StudyConfig, _facts: &FileFacts) {
    check_radiation(v, c);
}

/// `[radiation]` (stage 5).
fn check_radiation(v: &mut Validator<'_>, c: &StudyConfig) {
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
