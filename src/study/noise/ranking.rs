//! The paper's words on which source is loudest, as checks on this study's levels: Section
//! III.E.3 on Fig. 18 (the four-wheelset group's band spectra by source at 350 km/h) and
//! Section III.E.2 on Fig. 17 (which source dominates overall, 200-400 km/h).
//!
//! A statement names a receiver, a range of band centres and a relation between the sources'
//! A-weighted levels. Each band gets a margin in dB (e.g. wheel − rail) and passes or fails; the
//! paper's adjectives are read as fixed thresholds ("much higher": at least
//! [`MUCH_HIGHER_DB`]; "similar": within [`SIMILAR_DB`]; "significant": within
//! [`SIGNIFICANT_DB`] of the loudest source), stated with every table.

use crate::study::config::StudyConfig;
use crate::study::noise::fit::{fit_sweep, Sweep};
use crate::study::noise::nodes::ReceiverLevels;
use std::fmt::Write as _;

/// The speed of the paper's Fig. 18 (km/h).
pub const FIG18_SPEED_KMH: f64 = 350.0;
/// "Much higher": at least this many dB above.
pub const MUCH_HIGHER_DB: f64 = 5.0;
/// "Similar": within this many dB of each other.
pub const SIMILAR_DB: f64 = 3.0;
/// A source is "significant" in a band within this many dB of the loudest one.
pub const SIGNIFICANT_DB: f64 = 3.0;

/// What a statement asserts of a band's A-weighted levels: wheels w, rail r, slab s (dB(A)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Relation {
    /// The wheels above the rail by at least this many dB.
    WheelAboveRail(f64),
    /// The wheels and the rail within this many dB of each other.
    Similar(f64),
    /// The rail the loudest of the three.
    RailLoudest,
    /// The wheels the loudest of the three.
    WheelLoudest,
    /// The slab above the rail.
    SlabAboveRail,
    /// The slab more than this many dB below the louder of the wheels and the rail.
    SlabBelow(f64),
}

impl Relation {
    /// The band's margin (dB) and whether the relation holds in it.
    pub fn margin(self, w: f64, r: f64, s: f64) -> (f64, bool) {
        match self {
            Relation::WheelAboveRail(t) => (w - r, w - r >= t),
            Relation::Similar(t) => (w - r, (w - r).abs() <= t),
            Relation::RailLoudest => {
                let d = r - w.max(s);
                (d, d >= 0.0)
            }
            Relation::WheelLoudest => {
                let d = w - r.max(s);
                (d, d >= 0.0)
            }
            Relation::SlabAboveRail => (s - r, s > r),
            Relation::SlabBelow(t) => {
                let d = s - w.max(r);
                (d, d < -t)
            }
        }
    }

    /// The margin's definition and the criterion, for a table's column.
    pub fn criterion(self) -> String {
        match self {
            Relation::WheelAboveRail(t) => format!("wheel − rail ≥ {t}"),
            Relation::Similar(t) => format!("|wheel − rail| ≤ {t}"),
            Relation::RailLoudest => "rail − louder of wheel, slab ≥ 0".into(),
            Relation::WheelLoudest => "wheel − louder of rail, slab ≥ 0".into(),
            Relation::SlabAboveRail => "slab − rail > 0".into(),
            Relation::SlabBelow(t) => format!("slab − louder of wheel, rail < −{t}"),
        }
    }
}

/// One statement of the paper about a receiver's band spectra.
#[derive(Clone, Copy, Debug)]
pub struct Statement {
    /// The receiver's distance from the track centre line (m).
    pub distance_m: f64,
    /// Its height above the rail head (m).
    pub height_above_rail_m: f64,
    /// The band centres it covers, both ends included (Hz).
    pub bands_hz: [f64; 2],
    /// What it asserts in each of those bands.
    pub relation: Relation,
    /// The paper's words.
    pub quote: &'static str,
}

const fn at(d: f64, bands_hz: [f64; 2], relation: Relation, quote: &'static str) -> Statement {
    Statement {
        distance_m: d,
        height_above_rail_m: 3.5,
        bands_hz,
        relation,
        quote,
    }
}

/// Section III.E.3 on Fig. 18, sentence by sentence. "Below 200 Hz" is the bands up to 160 Hz;
/// at 25 m, 500 Hz belongs to "between 50 Hz and 500 Hz" and 2 kHz to "between 500 Hz and
/// 2000 Hz", as "above 2000 Hz" excludes it. "The slab is only significant below 250 Hz" is
/// said of 25 m ("again") and, in the conclusions, of the track: it is checked at both.
pub const FIG18: [Statement; 9] = [
    at(
        7.5,
        [315.0, 2000.0],
        Relation::RailLoudest,
        "the rail radiates the highest noise levels between 315 Hz and 2000 Hz",
    ),
    at(
        7.5,
        [2500.0, 5000.0],
        Relation::WheelLoudest,
        "the noise levels from the wheelsets are the highest for higher frequencies",
    ),
    at(
        7.5,
        [20.0, 160.0],
        Relation::WheelAboveRail(0.0),
        "for frequencies below 200 Hz, both the wheelsets and the slab radiate more noise than the rail (wheels)",
    ),
    at(
        7.5,
        [20.0, 160.0],
        Relation::SlabAboveRail,
        "for frequencies below 200 Hz, both the wheelsets and the slab radiate more noise than the rail (slab)",
    ),
    at(
        7.5,
        [250.0, 5000.0],
        Relation::SlabBelow(SIGNIFICANT_DB),
        "slab vibration is important only for frequencies lower than about 250 Hz (conclusions)",
    ),
    at(
        25.0,
        [50.0, 500.0],
        Relation::WheelAboveRail(MUCH_HIGHER_DB),
        "the wheels radiate much higher noise than the rail for frequencies between 50 Hz and 500 Hz",
    ),
    at(
        25.0,
        [2500.0, 5000.0],
        Relation::WheelAboveRail(MUCH_HIGHER_DB),
        "... and above 2000 Hz",
    ),
    at(
        25.0,
        [630.0, 2000.0],
        Relation::Similar(SIMILAR_DB),
        "the rail and wheel produce similar noise levels between 500 Hz and 2000 Hz",
    ),
    at(
        25.0,
        [250.0, 5000.0],
        Relation::SlabBelow(SIGNIFICANT_DB),
        "again, the slab is only significant below 250 Hz",
    ),
];

/// Section III.E.2 on Fig. 17: at each receiver, the source that dominates overall, and the
/// paper's words. The slab's "negligible" contribution is a separate check
/// ([`NEGLIGIBLE_DB`]).
pub const FIG17: [(f64, Dominant, &str); 2] = [
    (
        7.5,
        Dominant::Rail,
        "for the first observation point, the contribution from the rail is dominant",
    ),
    (
        25.0,
        Dominant::Wheel,
        "for the second point, the noise level from the four wheels is higher than that from the rail",
    ),
];

/// The slab's contribution to the total is "negligible" when it is at least this far below it
/// (it then adds at most 0.4 dB).
pub const NEGLIGIBLE_DB: f64 = 10.0;

/// The source Fig. 17 has on top.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dominant {
    /// The wheels above the rail.
    Wheel,
    /// The rail above the wheels.
    Rail,
}

impl Dominant {
    /// The overall margin of the named source over the other (dB) and whether it holds.
    pub fn margin(self, l: &ReceiverLevels) -> (f64, bool) {
        let [_, w, r, _] = l.overall_dba;
        let d = match self {
            Dominant::Wheel => w - r,
            Dominant::Rail => r - w,
        };
        (d, d > 0.0)
    }
}

/// A statement checked on one receiver's levels: `(band centre Hz, margin dB, holds)` for each
/// band it covers.
#[derive(Clone, Debug)]
pub struct Check {
    /// The statement.
    pub statement: Statement,
    /// Band by band.
    pub bands: Vec<(f64, f64, bool)>,
}

impl Check {
    /// Whether it holds in every band it covers (and covers at least one).
    pub fn holds(&self) -> bool {
        !self.bands.is_empty() && self.bands.iter().all(|b| b.2)
    }

    /// The bands where it fails (Hz).
    pub fn failing(&self) -> Vec<f64> {
        self.bands.iter().filter(|b| !b.2).map(|b| b.0).collect()
    }

    /// The smallest and largest margin (dB).
    pub fn range(&self) -> (f64, f64) {
        self.bands
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x.1), b.max(x.1))
            })
    }
}

/// The statement `s` checked band by band on the levels `l`.
pub fn check(s: &Statement, l: &ReceiverLevels) -> Check {
    let [lo, hi] = s.bands_hz;
    let [_, w, r, sl] = &l.bands_dba;
    let bands = l
        .bands_hz
        .iter()
        .enumerate()
        .filter(|(_, f)| **f >= lo * (1.0 - 1e-9) && **f <= hi * (1.0 + 1e-9))
        .map(|(b, f)| {
            let (m, ok) = s.relation.margin(w[b], r[b], sl[b]);
            (*f, m, ok)
        })
        .collect();
    Check {
        statement: *s,
        bands,
    }
}

/// The paper's three ranges for the wheel/rail ranking (Section III.E.3): up to 500 Hz, 630 Hz
/// to 2 kHz, and above 2 kHz (band centres, Hz).
pub const RANGES_HZ: [[f64; 2]; 3] = [[0.0, 500.0], [630.0, 2000.0], [2500.0, f64::INFINITY]];

/// The wheels' and the rail's energy in each of `ranges` (band centres, both ends included),
/// as levels `(wheel dB(A), rail dB(A))`: where the overall ranking is decided. The ranges'
/// energies add up to the overall level when they cover every band.
pub fn energy_by_range(l: &ReceiverLevels, ranges: &[[f64; 2]]) -> Vec<(f64, f64)> {
    let [_, w, r, _] = &l.bands_dba;
    ranges
        .iter()
        .map(|[lo, hi]| {
            let pick = |x: &[f64]| -> f64 {
                let e: f64 = l
                    .bands_hz
                    .iter()
                    .zip(x)
                    .filter(|(f, _)| **f >= *lo && **f <= *hi)
                    .map(|(_, x)| 10f64.powf(x / 10.0))
                    .sum();
                10.0 * e.log10()
            };
            (pick(w), pick(r))
        })
        .collect()
}

/// The curves of the ranking figure for one receiver: wheel − rail and slab − the louder of
/// the wheels and the rail, band by band (dB).
pub fn margin_curves(l: &ReceiverLevels) -> [Vec<(f64, f64)>; 2] {
    let [_, w, r, s] = &l.bands_dba;
    let pts = |g: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
        (0..l.bands_hz.len())
            .map(|b| (l.bands_hz[b], g(b)))
            .collect()
    };
    [pts(&|b| w[b] - r[b]), pts(&|b| s[b] - w[b].max(r[b]))]
}

/// The receivers of this study at a statement's place: their indices.
fn receivers_at(c: &StudyConfig, distance_m: f64, height_m: f64) -> Vec<usize> {
    c.receivers
        .iter()
        .enumerate()
        .filter(|(_, r)| {
            (r.distance_m - distance_m).abs() < 1e-6
                && (r.height_above_rail_m - height_m).abs() < 1e-6
        })
        .map(|(i, _)| i)
        .collect()
}

fn join_hz(f: &[f64]) -> String {
    f.iter()
        .map(|x| format!("{x}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The report's subsection: every statement of [`FIG18`] checked on the group's bands at
/// [`FIG18_SPEED_KMH`], [`FIG17`] at every fit speed, and the wheels' and the rail's energy in
/// [`RANGES_HZ`], with a sentence for each overall ranking that fails.
pub fn section(c: &StudyConfig, group: &Sweep) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "\n### The source ranking (Figs. 17 and 18)\n");
    let Some((_, at350)) = group.iter().find(|s| s.0 == FIG18_SPEED_KMH) else {
        let _ = writeln!(
            md,
            "Not available: the group's levels at {FIG18_SPEED_KMH} km/h (Fig. 18) are not built."
        );
        return md;
    };
    let _ = writeln!(
        md,
        "The paper's words on which source is loudest, checked band by band on the group's levels at {FIG18_SPEED_KMH} km/h (figure noise_source_ranking). Read as: \"much higher\" at least {MUCH_HIGHER_DB} dB, \"similar\" within {SIMILAR_DB} dB, \"significant\" within {SIGNIFICANT_DB} dB of the loudest source.\n"
    );
    let _ = writeln!(
        md,
        "| receiver | bands (Hz) | the paper (Section III.E.3) | criterion (dB) | margin, least … most | holds | fails at (Hz) |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|");
    for st in &FIG18 {
        for r in receivers_at(c, st.distance_m, st.height_above_rail_m) {
            let k = check(st, &at350[r]);
            if k.bands.is_empty() {
                let _ = writeln!(
                    md,
                    "| {} | {}-{} | {} | {} | - | not covered | no band of this study |",
                    c.receivers[r].name,
                    st.bands_hz[0],
                    st.bands_hz[1],
                    st.quote,
                    st.relation.criterion()
                );
                continue;
            }
            let (lo, hi) = k.range();
            let _ = writeln!(
                md,
                "| {} | {}-{} | {} | {} | {lo:.1} … {hi:.1} | {} | {} |",
                c.receivers[r].name,
                st.bands_hz[0],
                st.bands_hz[1],
                st.quote,
                st.relation.criterion(),
                if k.holds() { "yes" } else { "no" },
                join_hz(&k.failing())
            );
        }
    }
    if let Some(fit) = fit_sweep(c, group) {
        md.push_str(&overall(c, &fit));
    }
    md.push_str(&decided(c, at350));
    md
}

/// [`FIG17`] at every fit speed (Fig. 17 has 200-400 km/h): the dominant source's overall
/// margin, and the slab below the total.
fn overall(c: &StudyConfig, group: &Sweep) -> String {
    let mut md = String::new();
    let speeds: Vec<String> = group.iter().map(|s| format!("{} km/h", s.0)).collect();
    let _ = writeln!(
        md,
        "\nOverall (Section III.E.2, Fig. 17): the named source's lead over the other (dB), and the slab below the total (\"negligible\": at least {NEGLIGIBLE_DB} dB).\n"
    );
    let _ = writeln!(md, "| receiver | the paper | {} |", speeds.join(" | "));
    let _ = writeln!(md, "|---|---|{}", "---|".repeat(speeds.len()));
    for (d, dom, quote) in &FIG17 {
        for r in receivers_at(c, *d, 3.5) {
            let cells: Vec<String> = group
                .iter()
                .map(|s| {
                    let (m, ok) = dom.margin(&s.1[r]);
                    format!("{m:+.1}{}", if ok { "" } else { " (no)" })
                })
                .collect();
            let _ = writeln!(
                md,
                "| {} | {quote} | {} |",
                c.receivers[r].name,
                cells.join(" | ")
            );
            let slab: Vec<String> = group
                .iter()
                .map(|s| {
                    let o = s.1[r].overall_dba;
                    let m = o[3] - o[0];
                    format!("{m:+.1}{}", if m <= -NEGLIGIBLE_DB { "" } else { " (no)" })
                })
                .collect();
            let _ = writeln!(
                md,
                "| {} | the contribution from the slab to the total level is negligible | {} |",
                c.receivers[r].name,
                slab.join(" | ")
            );
        }
    }
    md
}

/// A level in a table cell (0.1 dB), or "not covered" for a range without bands in the study
/// (a smoke profile's grid ends at 2 kHz: no energy is -inf dB, not a level).
fn level_cell(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.1}")
    } else {
        "not covered".into()
    }
}

/// Where the overall wheel/rail ranking is decided at 350 km/h: the two sources' energy in the
/// paper's three ranges, and a sentence for each receiver whose ranking differs from Fig. 17's.
fn decided(c: &StudyConfig, at350: &[ReceiverLevels]) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "\nWhere the overall ranking is decided, {FIG18_SPEED_KMH} km/h: the wheels' and the rail's energy in the paper's ranges (dB(A)).\n"
    );
    let _ = writeln!(
        md,
        "| receiver | wheel ≤ 500 Hz | rail ≤ 500 Hz | wheel 630-2000 Hz | rail 630-2000 Hz | wheel ≥ 2.5 kHz | rail ≥ 2.5 kHz | wheel overall | rail overall |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    let mut notes = vec![];
    for (d, dom, _) in &FIG17 {
        for r in receivers_at(c, *d, 3.5) {
            let l = &at350[r];
            let e = energy_by_range(l, &RANGES_HZ);
            let o = l.overall_dba;
            let cells: Vec<String> = [e[0].0, e[0].1, e[1].0, e[1].1, e[2].0, e[2].1, o[1], o[2]]
                .into_iter()
                .map(level_cell)
                .collect();
            let _ = writeln!(md, "| {} | {} |", c.receivers[r].name, cells.join(" | "));
            if dom.margin(l).1 {
                continue;
            }
            let sign = if *dom == Dominant::Wheel { 1.0 } else { -1.0 };
            let lead = |(w, r): (f64, f64)| sign * (w - r);
            let energy =
                |a: f64, b: f64| 10.0 * (10f64.powf(a / 10.0) + 10f64.powf(b / 10.0)).log10();
            let out = lead((energy(e[0].0, e[2].0), energy(e[0].1, e[2].1)));
            let inside = lead(e[1]);
            let mid = check(&at(*d, RANGES_HZ[1], Relation::Similar(SIMILAR_DB), ""), l);
            let widest = mid
                .bands
                .iter()
                .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                .map(|b| format!("wheel − rail {:+.1} dB at {} Hz", b.1, b.0))
                .unwrap_or_default();
            let name = if *dom == Dominant::Wheel {
                "wheels"
            } else {
                "rail"
            };
            let verdict = if out > 0.0 && inside < 0.0 {
                "the ranking is decided in 630-2000 Hz"
            } else {
                "it trails outside 630-2000 Hz as well"
            };
            notes.push(format!(
                "- {}: the paper has the {name} on top; here they trail by {:.1} dB overall. They lead by {out:+.1} dB outside 630-2000 Hz and by {inside:+.1} dB inside it (widest band: {widest}): {verdict}.",
                c.receivers[r].name,
                -dom.margin(l).0,
            ));
        }
    }
    if !notes.is_empty() {
        let _ = writeln!(md);
        for n in notes {
            let _ = writeln!(md, "{n}");
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::noise::nodes::ReceiverLevels;

    fn levels(w: &[f64], r: &[f64], s: &[f64]) -> ReceiverLevels {
        let bands_hz = vec![250.0, 315.0, 400.0, 500.0, 630.0, 800.0];
        let sum = |x: &[f64]| 10.0 * x.iter().map(|v| 10f64.powf(v / 10.0)).sum::<f64>().log10();
        let t: Vec<f64> = (0..6).map(|b| sum(&[w[b], r[b], s[b]])).collect();
        ReceiverLevels {
            receiver: crate::study::receivers::ReceiverPoint {
                name: "r".into(),
                y_m: 25.0,
                z_m: 3.6,
            },
            bands_hz,
            overall_dba: [sum(&t), sum(w), sum(r), sum(s)],
            bands_dba: [t, w.to_vec(), r.to_vec(), s.to_vec()],
        }
    }

    #[test]
    fn a_statement_covers_its_bands_and_fails_where_the_margin_does() {
        let l = levels(
            &[70.0, 72.0, 74.0, 70.0, 60.0, 80.0],
            &[60.0, 66.0, 71.0, 72.0, 70.0, 79.0],
            &[50.0; 6],
        );
        let s = at(25.0, [315.0, 630.0], Relation::WheelAboveRail(5.0), "test");
        let c = check(&s, &l);
        let bands: Vec<f64> = c.bands.iter().map(|b| b.0).collect();
        assert_eq!(bands, [315.0, 400.0, 500.0, 630.0]);
        assert_eq!(c.failing(), [400.0, 500.0, 630.0]);
        assert!(!c.holds());
        assert_eq!(c.range(), (-10.0, 6.0));
        let similar = check(&at(25.0, [800.0, 800.0], Relation::Similar(3.0), ""), &l);
        assert!(similar.holds());
        let none = check(&at(25.0, [20.0, 100.0], Relation::RailLoudest, ""), &l);
        assert!(!none.holds(), "a statement on no band cannot hold");
    }

    #[test]
    fn loudest_and_slab_relations_compare_with_the_louder_other_source() {
        assert_eq!(Relation::RailLoudest.margin(70.0, 75.0, 72.0), (3.0, true));
        assert_eq!(
            Relation::WheelLoudest.margin(70.0, 75.0, 72.0),
            (-5.0, false)
        );
        assert_eq!(
            Relation::SlabBelow(3.0).margin(70.0, 75.0, 72.0),
            (-3.0, false)
        );
        assert_eq!(
            Relation::SlabBelow(3.0).margin(70.0, 75.0, 71.0),
            (-4.0, true)
        );
        assert_eq!(
            Relation::SlabAboveRail.margin(70.0, 75.0, 75.0),
            (0.0, false)
        );
    }

    #[test]
    fn the_ranges_energies_add_up_to_the_overall_level() {
        let l = levels(
            &[70.0, 72.0, 74.0, 70.0, 60.0, 80.0],
            &[60.0, 66.0, 71.0, 72.0, 70.0, 79.0],
            &[50.0; 6],
        );
        let parts = energy_by_range(&l, &[[0.0, 315.0], [400.0, 500.0], [630.0, 1e9]]);
        let sum = |f: &dyn Fn(&(f64, f64)) -> f64| {
            10.0 * parts
                .iter()
                .map(|p| 10f64.powf(f(p) / 10.0))
                .sum::<f64>()
                .log10()
        };
        assert!((sum(&|p| p.0) - l.overall_dba[1]).abs() < 1e-9);
        assert!((sum(&|p| p.1) - l.overall_dba[2]).abs() < 1e-9);
        // 630 and 800 Hz: 10 lg(10^6 + 10^8) for the wheels.
        assert!((parts[2].0 - 10.0 * (1e6f64 + 1e8).log10()).abs() < 1e-9);
        let (d, ok) = Dominant::Wheel.margin(&l);
        assert!((d - (l.overall_dba[1] - l.overall_dba[2])).abs() < 1e-12);
        assert_eq!(ok, d > 0.0);
    }
}
