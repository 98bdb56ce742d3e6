//! Stage 1's checks of the configuration: the ranges of its sections' values and what they
//! must agree on with the rest of the study.

use super::config::{physical_ranges, OrderSetting};
use crate::config::Validator;
use crate::study::config::StudyConfig;
use crate::study::stage::FileFacts;

/// Every check of the stage.
pub fn check(v: &mut Validator<'_>, c: &StudyConfig, _facts: &FileFacts) {
    check_wheelset(v, c);
}

/// `[wheelset]` (Section III.A; stage 1).
fn check_wheelset(v: &mut Validator<'_>, c: &StudyConfig) {
    let w = &c.wheelset;
    for (f, x, lo, hi, typical) in physical_ranges(w) {
        v.plausible(f, x, lo, hi, typical);
    }
    // A test ring with both contacts on its tread, a rig's single wheel or a narrow gauge is
    // unusual, not wrong: only a non-positive or absurd spacing is refused.
    v.check(
        w.contact_spacing_m.is_finite() && w.contact_spacing_m > 0.0 && w.contact_spacing_m <= 10.0,
        "wheelset.contact_spacing_m",
        w.contact_spacing_m,
        "must be a distance in (0, 10] m (standard gauge: 1.5 m)",
    );
    v.usual(
        "wheelset.contact_spacing_m",
        w.contact_spacing_m,
        1.0,
        1.8,
        "metre to broad gauge; standard gauge: 1.5 m",
    );
    v.within("wheelset.poisson_ratio", w.poisson_ratio, 0.0, 0.499);
    for (f, x) in [
        ("wheelset.loss_factor_order0", w.loss_factor_order0),
        ("wheelset.loss_factor_order1", w.loss_factor_order1),
        ("wheelset.loss_factor_other", w.loss_factor_other),
    ] {
        v.within(f, x, 0.0, 1.0);
    }
    v.check(
        w.mesh_size_m.is_finite() && w.mesh_size_m >= 0.002 && w.mesh_size_m <= 0.1,
        "wheelset.mesh_size_m",
        w.mesh_size_m,
        "must lie in [0.002, 0.1] m (10 mm gives the natural frequencies to 5 kHz within 0.32 %; 2 mm is about a million unknowns per order)",
    );
    if let OrderSetting::Fixed(n) = &w.max_order {
        v.check(*n <= 64, "wheelset.max_order", n, "must be ≤ 64");
    }
    v.check(
        w.mode_cutoff_factor.is_finite()
            && w.mode_cutoff_factor >= 1.0
            && w.mode_cutoff_factor <= 10.0,
        "wheelset.mode_cutoff_factor",
        w.mode_cutoff_factor,
        "must lie in [1, 10] (modes up to this multiple of study.frequency_max_hz are kept)",
    );
    v.check(
        w.receptance_points >= 2 && w.receptance_points <= 200_000,
        "wheelset.receptance_points",
        w.receptance_points,
        "must lie in [2, 200000]",
    );
    if w.mesh == "default" {
        let shape = rnpipe_wheelset::geometry::WheelsetShape {
            running_radius_m: w.running_radius_m,
            contact_spacing_m: w.contact_spacing_m,
            dims: w.shape.clone(),
        };
        if let Err(e) = shape.check() {
            let field = match e.field {
                "running_radius_m" | "contact_spacing_m" => format!("wheelset.{}", e.field),
                other => format!("wheelset.shape.{other}"),
            };
            v.check(false, &field, e.value, &e.message);
        }
    }
}
