//! Stage 4's checks of the configuration: the ranges of its sections' values and what they
//! must agree on with the rest of the study.

use crate::config::Validator;
use crate::study::config::StudyConfig;
use crate::study::stage::FileFacts;

/// Every check of the stage.
pub fn check(v: &mut Validator<'_>, c: &StudyConfig, _facts: &FileFacts) {
    check_wheel_radiation(v, c);
}

/// `[wheel_radiation]` (stage 4).
fn check_wheel_radiation(v: &mut Validator<'_>, c: &StudyConfig) {
    let w = &c.wheel_radiation;
    // The figures draw the listed speeds that are study speeds; a list of the user's that
    // names some but none of them draws nothing and is a mistake. The embedded default's list
    // is not the user's: with other study speeds its figures are skipped, saying so.
    let embedded = v.is_embedded_default("wheel_radiation.plot_speeds_kmh");
    v.check(
        embedded ||
        w.plot_speeds_kmh.is_empty()
            || w
                .plot_speeds_kmh
                .iter()
                .any(|sp| c.study.speeds_kmh.iter().any(|s| (s - sp).abs() < 1e-9)),
        "wheel_radiation.plot_speeds_kmh",
        format!("{:?}", w.plot_speeds_kmh),
        &format!(
            "names none of the study speeds {:?} (the wheel's power is computed there only; [] draws no per-speed figure)",
            c.study.speeds_kmh
        ),
    );
    v.check(
        (1..=48).contains(&w.frequencies_per_octave),
        "wheel_radiation.frequencies_per_octave",
        w.frequencies_per_octave,
        "must be an integer in [1, 48]",
    );
    v.check(
        w.panels_per_wavelength.is_finite() && (4.0..=20.0).contains(&w.panels_per_wavelength),
        "wheel_radiation.panels_per_wavelength",
        w.panels_per_wavelength,
        "must lie in [4, 20] (8 is 0.1 dB; below 4 the BEM cannot resolve the wave)",
    );
    v.check(
        w.max_panel_m.is_finite() && w.max_panel_m >= 0.002 && w.max_panel_m <= 0.2,
        "wheel_radiation.max_panel_m",
        w.max_panel_m,
        "must lie in [0.002, 0.2] m (panels_per_wavelength sets the panels at high frequency)",
    );
    v.check(
        (1..=100).contains(&w.chief_points),
        "wheel_radiation.chief_points",
        w.chief_points,
        "must be an integer in [1, 100]",
    );
}
