//! Stage 2's checks of the configuration: the ranges of its sections' values and what they
//! must agree on with the rest of the study.

use super::config::physical_ranges;
use crate::config::Validator;
use crate::study::config::StudyConfig;
use crate::study::stage::FileFacts;

/// Every check of the stage.
pub fn check(v: &mut Validator<'_>, c: &StudyConfig, _facts: &FileFacts) {
    check_track(v, c);
}

/// `[track]` and `[track.numerics]` (Table 1; stage 2).
fn check_track(v: &mut Validator<'_>, c: &StudyConfig) {
    let t = &c.track;
    for (f, x, lo, hi, typical) in physical_ranges(t) {
        v.plausible(f, x, lo, hi, typical);
    }
    v.usual(
        "track.pad_stiffness_n_per_m",
        t.pad_stiffness_n_per_m,
        1e7,
        1e9,
        "rail pads from soft (slab track) to stiff; Table 1: 5.44e7 N/m",
    );
    v.plausible(
        "track.rail_height_above_slab_m",
        t.rail_height_above_slab_m,
        0.0,
        2.0,
        "0.1 m to the rail foot",
    );
    for (f, x) in [
        ("track.rail_loss_factor", t.rail_loss_factor),
        ("track.pad_loss_factor", t.pad_loss_factor),
        ("track.slab_loss_factor", t.slab_loss_factor),
        ("track.ca_loss_factor", t.ca_loss_factor),
    ] {
        v.within(f, x, 0.0, 1.0);
    }
    v.within("track.rail_poisson_ratio", t.rail_poisson_ratio, 0.0, 0.499);
    v.within("track.slab_poisson_ratio", t.slab_poisson_ratio, 0.0, 0.499);
    if t.fastener_spacing_m > 0.0 && t.bay_length_m > 0.0 {
        let s_count = t.bay_length_m / t.fastener_spacing_m;
        v.check(
            (s_count - s_count.round()).abs() < 1e-9 * s_count && s_count.round() >= 1.0,
            "track.bay_length_m",
            t.bay_length_m,
            &format!(
                "must be a whole number of fastener spacings ({} m)",
                t.fastener_spacing_m
            ),
        );
        v.check(
            t.first_fastener_m >= 0.0 && t.first_fastener_m < t.fastener_spacing_m,
            "track.first_fastener_m",
            t.first_fastener_m,
            "must lie in [0, fastener_spacing_m)",
        );
        v.check(
            t.slab_length_m <= t.bay_length_m,
            "track.slab_length_m",
            t.slab_length_m,
            "must not exceed track.bay_length_m",
        );
        let gap = 0.5 * (t.bay_length_m - t.slab_length_m);
        let last = t.first_fastener_m + (s_count.round() - 1.0) * t.fastener_spacing_m;
        v.check(
            t.first_fastener_m > gap && last < t.bay_length_m - gap,
            "track.first_fastener_m",
            t.first_fastener_m,
            "every fastener must sit on the slab (not in the joint gap)",
        );
    }
    // The slab is a thin (Kirchhoff) plate: one as thick as half its width is a block, which
    // the plate model cannot represent.
    // (A NaN on either side is the plausible ranges' error above, not this one.)
    let half = 0.5 * t.slab_width_m.min(t.slab_length_m);
    v.check(
        half.is_nan() || t.slab_thickness_m.is_nan() || t.slab_thickness_m < half,
        "track.slab_thickness_m",
        t.slab_thickness_m,
        "must be below half the slab's width and length (a thin plate; Table 1: 0.2 m of 2.55 m)",
    );
    v.check(
        t.rail_centre_distance_m < t.slab_width_m,
        "track.rail_centre_distance_m",
        t.rail_centre_distance_m,
        "rails must sit on the slab (less than track.slab_width_m)",
    );
    let n = &t.numerics;
    v.positive("track.numerics.slab_mode_max_hz", n.slab_mode_max_hz);
    v.check(
        (2..=60).contains(&n.ritz_along),
        "track.numerics.ritz_along",
        n.ritz_along,
        "must be an integer in [2, 60]",
    );
    v.check(
        (2..=40).contains(&n.ritz_across),
        "track.numerics.ritz_across",
        n.ritz_across,
        "must be an integer in [2, 40]",
    );
    v.check(
        n.space_harmonics <= 200,
        "track.numerics.space_harmonics",
        n.space_harmonics,
        "must be ≤ 200",
    );
    // Bounds on work and memory: beyond them a build runs for hours or allocates gigabytes
    // without a physical gain.
    v.check(
        n.beta_rel_tol >= 1e-10 && n.beta_rel_tol < 0.1,
        "track.numerics.beta_rel_tol",
        n.beta_rel_tol,
        "must lie in [1e-10, 0.1) (double precision ends near 1e-12)",
    );
    v.check(
        n.load_frequency_tolerance >= 0.0 && n.load_frequency_tolerance < 0.1,
        "track.numerics.load_frequency_tolerance",
        n.load_frequency_tolerance,
        "must lie in [0, 0.1) (0 integrates every load frequency)",
    );
    v.check(
        n.beta_core_panel_per_m.is_finite() && (0.01..=10.0).contains(&n.beta_core_panel_per_m),
        "track.numerics.beta_core_panel_per_m",
        n.beta_core_panel_per_m,
        "must lie in [0.01, 10] rad/m",
    );
    v.check(
        n.beta_max_per_m.is_finite() && (10.0..=3000.0).contains(&n.beta_max_per_m),
        "track.numerics.beta_max_per_m",
        n.beta_max_per_m,
        "must lie in [10, 3000] rad/m (the free-rail asymptote is added analytically beyond)",
    );
    for (i, sp) in n.plot_speeds_kmh.iter().enumerate() {
        v.check(
            sp.is_finite() && *sp >= 0.0 && *sp <= 600.0,
            &format!("track.numerics.plot_speeds_kmh[{i}]"),
            sp,
            "must be in [0, 600] km/h",
        );
    }
    v.check(
        (2..=20_000).contains(&n.plot_points),
        "track.numerics.plot_points",
        n.plot_points,
        "must be an integer in [2, 20000] (the grid is refined near peaks anyway)",
    );
    v.check(
        (1..=200).contains(&n.decay_points_per_band),
        "track.numerics.decay_points_per_band",
        n.decay_points_per_band,
        "must be an integer in [1, 200]",
    );
}
