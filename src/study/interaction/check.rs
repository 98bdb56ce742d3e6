//! Stage 3's checks of the configuration: the ranges of its sections' values and what they
//! must agree on with the rest of the study.

use crate::config::Validator;
use crate::study::config::{SourceReach, StudyConfig};
use crate::study::stage::FileFacts;

/// Every check of the stage.
pub fn check(v: &mut Validator<'_>, c: &StudyConfig, facts: &FileFacts) {
    check_train(v, c);
    check_contact(v, c);
    check_roughness_cover(v, c, facts.roughness_range_m);
}

/// `[train]` and `[forces]` (Fig. 14; stage 3).
fn check_train(v: &mut Validator<'_>, c: &StudyConfig) {
    let tr = &c.train;
    v.plausible(
        "train.length_m",
        tr.length_m,
        1.0,
        2000.0,
        "an 8-car train: 209 m",
    );
    v.check(
        !tr.wheelset_positions_m.is_empty(),
        "train.wheelset_positions_m",
        "[]",
        "needs at least one wheelset",
    );
    v.check(
        !tr.group_positions_m.is_empty(),
        "train.group_positions_m",
        "[]",
        "needs at least one wheelset",
    );
    let (axles, wheelsets) = (tr.axles_per_vehicle, tr.wheelset_positions_m.len());
    v.check(
        (1..=16).contains(&axles),
        "train.axles_per_vehicle",
        axles,
        "a vehicle has 1 to 16 axles (CNOSSOS-EU's N_a; 4 for a bogie car)",
    );
    v.warn_unless(
        axles == 0 || wheelsets % axles as usize == 0,
        "train.axles_per_vehicle",
        axles,
        &format!(
            "the train's {wheelsets} wheelsets are not a whole number of such vehicles: \
             the CNOSSOS-EU export counts {wheelsets}/{axles} vehicles"
        ),
    );
    let extra: Vec<(String, &Vec<f64>)> = c
        .forces
        .extra_groups_m
        .iter()
        .enumerate()
        .map(|(i, g)| (format!("forces.extra_groups_m[{i}]"), g))
        .collect();
    for (i, g) in c.forces.extra_groups_m.iter().enumerate() {
        v.check(
            !g.is_empty() && g.len() <= 16,
            &format!("forces.extra_groups_m[{i}]"),
            format!("{} wheelsets", g.len()),
            "a group needs 1 to 16 wheelsets (its system grows with the square of them)",
        );
    }
    v.check(
        c.forces.extra_groups_m.len() <= 16,
        "forces.extra_groups_m",
        format!("{} groups", c.forces.extra_groups_m.len()),
        "at most 16 extra groups",
    );
    v.check(
        c.train.wheelset_positions_m.len() <= 256,
        "train.wheelset_positions_m",
        format!("{} wheelsets", c.train.wheelset_positions_m.len()),
        "at most 256 wheelsets (a 400 m train has 64)",
    );
    let named = [
        (
            "train.wheelset_positions_m".to_string(),
            &tr.wheelset_positions_m,
        ),
        ("train.group_positions_m".to_string(), &tr.group_positions_m),
    ];
    // The wheelsets are on the train: their span is at most its length, which sets the
    // passing time of the whole train (Section III.E.1).
    for (name, list) in &named {
        let span = span_m(list);
        v.check(
            span <= tr.length_m || !tr.length_m.is_finite(),
            name,
            format!("wheelsets spanning {span} m"),
            &format!(
                "the wheelsets must fit on the train: span at most train.length_m = {} m",
                tr.length_m
            ),
        );
    }
    for (name, list) in named.iter().cloned().chain(extra.iter().cloned()) {
        // A wheelset is on the train: no farther from the origin than the train is long (a far
        // position only turns the roughness's phases into rounding noise). The first one off
        // the train is named, with how many more there are.
        let off: Vec<usize> = (0..list.len())
            .filter(|&i| {
                list[i].is_finite() && tr.length_m.is_finite() && list[i].abs() > tr.length_m
            })
            .collect();
        if let Some(&i) = off.first() {
            let more = match off.len() - 1 {
                0 => String::new(),
                n => format!("; {n} more beyond it"),
            };
            v.check(
                false,
                &format!("{name}[{i}]"),
                list[i],
                &format!(
                    "must lie within ±train.length_m = {} m of the origin (a position on the \
                     train){more}",
                    tr.length_m
                ),
            );
        }
    }
    for (name, list) in named.iter().cloned().chain(extra) {
        let name = name.as_str();
        for (i, x) in list.iter().enumerate() {
            v.check(x.is_finite(), &format!("{name}[{i}]"), x, "must be finite");
        }
        // The first wheelset too near one before it is named (a list of 500 equal positions
        // would otherwise give 125 000 errors).
        let near = (0..list.len()).find(|&i| list[..i].iter().any(|y| (list[i] - y).abs() <= 0.1));
        if let Some(i) = near {
            v.check(
                false,
                &format!("{name}[{i}]"),
                list[i],
                "wheelsets must be more than 0.1 m apart",
            );
        }
    }
}

/// The distance from the first wheelset to the last (m); 0 for none.
fn span_m(positions: &[f64]) -> f64 {
    let lo = positions.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = positions.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if positions.is_empty() {
        0.0
    } else {
        hi - lo
    }
}

/// `[contact]` (Eq. 9).
fn check_contact(v: &mut Validator<'_>, c: &StudyConfig) {
    v.check(
        c.contact.rail_crown_radius_m > 0.0 && c.contact.rail_crown_radius_m.is_finite(),
        "contact.rail_crown_radius_m",
        c.contact.rail_crown_radius_m,
        "must be a finite positive radius in metres (a point contact needs a crowned head)",
    );
    v.check(
        c.contact.wheel_transverse_radius_m > 0.0 && !c.contact.wheel_transverse_radius_m.is_nan(),
        "contact.wheel_transverse_radius_m",
        c.contact.wheel_transverse_radius_m,
        "must be a positive radius in metres (inf for a conical tread)",
    );
    if let Some(hc) = c.contact.hertz_constant_m_per_n23 {
        v.check(
            hc.is_finite() && hc > 0.0,
            "contact.hertz_constant_m_per_n23",
            hc,
            "must be a positive constant C of Eq. 9 (about 4.9e-8 m N^-2/3 for the default wheel and rail), or left out",
        );
    }
}

/// The roughness data cover every wavelength V/f met by the forces at every speed, from
/// `frequency_min_hz` to the speed's source reach ([`crate::study::frequencies::source_max_hz`]).
fn check_roughness_cover(v: &mut Validator<'_>, c: &StudyConfig, roughness_range: (f64, f64)) {
    let s = &c.study;
    let (lmin, lmax) = roughness_range;
    let data = match c.roughness.table.as_str() {
        "default" | "inline" | "named" => "the roughness data".to_string(),
        file => format!("the roughness data of \"{file}\""),
    };
    // Each speed meets the frequency range: the field named is the one the user set (the speed
    // when both are), the message names the other.
    let speeds_set = !v.is_embedded_default("study.speeds_kmh");
    let users = |field: &str| !v.is_embedded_default(field);
    let (max_set, min_set) = (
        users("study.frequency_max_hz") || users("study.source_frequency_max_hz"),
        users("study.frequency_min_hz"),
    );
    for (i, sp) in s.speeds_kmh.iter().enumerate() {
        let v_ms = sp / 3.6;
        let f_top = crate::study::frequencies::source_max_hz(c, *sp);
        let (field, value) = match s.source_frequency_max_hz {
            SourceReach::Auto => ("study.frequency_max_hz", s.frequency_max_hz),
            SourceReach::Fixed(f) => ("study.source_frequency_max_hz", f),
        };
        let speed = format!("study.speeds_kmh[{i}]");
        let blame = |frequency: &'static str, hz: f64, set: bool| {
            if speeds_set || !set {
                (speed.clone(), format!("{sp}"))
            } else {
                (frequency.to_string(), format!("{hz}"))
            }
        };
        if v_ms > 0.0 && f_top > 0.0 {
            let (f, x) = blame(field, value, max_set);
            v.check(
                v_ms / f_top >= lmin * (1.0 - 1e-9),
                &f,
                x,
                &format!("at {sp} km/h with {field} = {value} Hz the forces reach {f_top:.0} Hz (the Doppler reach of the top band, study.source_frequency_max_hz), wavelength {:.4} m, below {data}, which start at {lmin} m (at this speed the source reach must be ≤ {:.0} Hz, or the speed ≥ {:.1} km/h)", v_ms / f_top, v_ms / lmin, lmin * f_top * 3.6),
            );
            let (f, x) = blame("study.frequency_min_hz", s.frequency_min_hz, min_set);
            v.check(
                v_ms / s.frequency_min_hz <= lmax * (1.0 + 1e-9),
                &f,
                x,
                &format!("at {sp} km/h with study.frequency_min_hz = {} Hz needs wavelength {:.2} m, beyond {data}, which end at {lmax} m", s.frequency_min_hz, v_ms / s.frequency_min_hz),
            );
        }
    }
}
