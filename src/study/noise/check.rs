//! Stage 6's checks of the configuration: the ranges of its sections' values and what they
//! must agree on with the rest of the study.

use crate::config::{ConfigError, ConfigErrors, Layered, Validator};
use crate::study::config::StudyConfig;
use crate::study::stage::FileFacts;

/// The longest receiver name: node ids such as `noise.wheel_transfer@327.5kmh/<name>` become
/// file names, which most file systems bound at 255 bytes.
const MAX_RECEIVER_NAME: usize = 64;
/// Most receivers of one study.
const MAX_RECEIVERS: usize = 1000;

/// Every check of the stage.
pub fn check(v: &mut Validator<'_>, c: &StudyConfig, _facts: &FileFacts) {
    check_receivers(v, c);
    check_noise(v, c);
}

/// `[noise]` (stage 6).
fn check_noise(v: &mut Validator<'_>, c: &StudyConfig) {
    let n = &c.noise;
    v.check(
        (1..=64).contains(&n.frequencies_per_band),
        "noise.frequencies_per_band",
        n.frequencies_per_band,
        "must be an integer in [1, 64]",
    );
    v.check(
        n.beta_step_per_m.is_finite() && n.beta_step_per_m >= 0.002 && n.beta_step_per_m <= 0.1,
        "noise.beta_step_per_m",
        n.beta_step_per_m,
        "must lie in [0.002, 0.1] rad/m (the rail's resonances in beta are about 0.1 rad/m wide; 0.02 already changes no band by 0.002 dB)",
    );
    v.check(
        n.beta_min_per_m.is_finite() && n.beta_min_per_m >= 2.0 && n.beta_min_per_m <= 200.0,
        "noise.beta_min_per_m",
        n.beta_min_per_m,
        "must lie in [2, 200] rad/m",
    );
    v.check(
        n.beta_bending_factor.is_finite() && (1.0..=20.0).contains(&n.beta_bending_factor),
        "noise.beta_bending_factor",
        n.beta_bending_factor,
        "must lie in [1, 20]",
    );
    let [lo, hi] = n.fit_range_kmh;
    v.check(
        lo.is_finite() && hi.is_finite() && lo < hi,
        "noise.fit_range_kmh",
        format!("{:?}", n.fit_range_kmh),
        "must be [lo, hi] km/h with lo < hi",
    );
    // The figures draw the listed speeds that are study speeds; a list of the user's that
    // names some but none of them draws nothing and is a mistake. The embedded default's list
    // is not the user's: with other study speeds its figures are skipped, saying so.
    let embedded = v.is_embedded_default("noise.plot_speeds_kmh");
    v.check(
        embedded ||
        n.plot_speeds_kmh.is_empty()
            || n
                .plot_speeds_kmh
                .iter()
                .any(|sp| c.study.speeds_kmh.iter().any(|s| (s - sp).abs() < 1e-9)),
        "noise.plot_speeds_kmh",
        format!("{:?}", n.plot_speeds_kmh),
        &format!(
            "names none of the study speeds {:?} (the noise is computed there only; [] draws no per-speed figure)",
            c.study.speeds_kmh
        ),
    );
    v.check(
        n.history_train_lengths.is_finite() && (0.5..=10.0).contains(&n.history_train_lengths),
        "noise.history_train_lengths",
        n.history_train_lengths,
        "must lie in [0.5, 10] train lengths (before the front and after the end)",
    );
    v.check(
        n.history_step_s.is_finite() && (0.001..=0.01).contains(&n.history_step_s),
        "noise.history_step_s",
        n.history_step_s,
        "must lie in [0.001, 0.01] s (the F time weighting's 125 ms needs at most 10 ms)",
    );
    v.check(
        n.harmonic_tolerance >= 0.0 && n.harmonic_tolerance < 0.1,
        "noise.harmonic_tolerance",
        n.harmonic_tolerance,
        "must lie in [0, 0.1) (0 integrates every harmonic)",
    );
    v.check(
        c.train.group_positions_m.len() >= 2,
        "train.group_positions_m",
        format!("{:?}", c.train.group_positions_m),
        "needs at least two wheelsets (the group's extent sets its passing time)",
    );
}

/// `[[receivers]]`: names and positions.
fn check_receivers(v: &mut Validator<'_>, c: &StudyConfig) {
    let t = &c.track;
    v.check(
        !c.receivers.is_empty(),
        "receivers",
        "[]",
        "needs at least one receiver",
    );
    let why = "each builds its own nodes";
    if !v.count_at_most(
        "receivers",
        c.receivers.len(),
        MAX_RECEIVERS,
        "receivers",
        why,
    ) {
        return;
    }
    let half_slab = 0.5 * t.slab_width_m;
    for (i, r) in c.receivers.iter().enumerate() {
        v.check(
            !r.name.is_empty()
                && !r.name.starts_with('.')
                && r
                    .name
                    .chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || "._+-".contains(ch)),
            &format!("receivers[{i}].name"),
            format!("\"{}\"", r.name),
            "must be non-empty ASCII letters, digits and . _ + -, not beginning with a dot (it names the receiver's nodes, e.g. noise@350kmh/<name>, and their files: `..` would be a folder's parent)",
        );
        v.check(
            c.receivers[..i].iter().all(|o| o.name != r.name),
            &format!("receivers[{i}].name"),
            format!("\"{}\"", r.name),
            "receiver names must be unique",
        );
        // The name is part of node ids and of the store's file names for them.
        let file = crate::store::ref_name(&r.name);
        if let Some(j) = c.receivers[..i]
            .iter()
            .position(|o| o.name != r.name && crate::store::ref_name(&o.name) == file)
        {
            v.check(
                false,
                &format!("receivers[{i}].name"),
                format!("\"{}\"", r.name),
                &format!("has the store's file name of receivers[{j}].name \"{}\" (both are {file}: `+` is written `_`); rename one", c.receivers[j].name),
            );
        }
        v.check(
            r.name.len() <= MAX_RECEIVER_NAME,
            &format!("receivers[{i}].name"),
            format!("{} characters", r.name.len()),
            &format!("must be at most {MAX_RECEIVER_NAME} characters (it is part of node ids and file names)"),
        );
        v.check(
            r.distance_m.is_finite() && r.distance_m > half_slab,
            &format!("receivers[{i}].distance_m"),
            r.distance_m,
            &format!("receiver is inside the track: the distance from the centre line must exceed half the slab width ({half_slab} m)"),
        );
        v.check(
            r.height_above_rail_m.is_finite(),
            &format!("receivers[{i}].height_above_rail_m"),
            r.height_above_rail_m,
            "must be a finite number",
        );
    }
}

/// The checks that need the rail's height `rail_height_m` (of `[radiation] rail_outline`, known
/// once the outline is read, so after [`crate::study::validate`]): every receiver above the ground, and the
/// evanescent range enough for the nearest one.
pub fn validate_receivers(
    c: &StudyConfig,
    layered: &Layered,
    rail_height_m: f64,
) -> Result<Vec<ConfigError>, ConfigErrors> {
    let mut v = Validator::new(layered);
    let (t, r) = (&c.track, &c.radiation);
    let top = rail_height_m + t.rail_height_above_slab_m;
    for (i, x) in c.receivers.iter().enumerate() {
        v.check(
            x.height_above_rail_m + top > 0.0,
            &format!("receivers[{i}].height_above_rail_m"),
            x.height_above_rail_m,
            &format!(
                "receiver is below the ground (the slab surface, {top:.3} m below the rail top)"
            ),
        );
    }
    let nearest = c
        .receivers
        .iter()
        .map(|x| {
            (x.distance_m - 0.5 * t.rail_centre_distance_m)
                .hypot(x.height_above_rail_m + rail_height_m)
        })
        .fold(f64::MAX, f64::min);
    v.check(
        r.evanescent_kappa_max_per_m.is_finite()
            && r.evanescent_kappa_max_per_m * nearest >= 20.0
            && r.evanescent_kappa_max_per_m <= 100.0,
        "radiation.evanescent_kappa_max_per_m",
        r.evanescent_kappa_max_per_m,
        &format!("must lie between 20/r for the nearest receiver (r = {nearest:.2} m from the rail: {:.2} rad/m), so that the waves left out decay below e^-20, and 100 rad/m", 20.0 / nearest),
    );
    v.finish()
}
