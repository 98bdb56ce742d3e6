//! Published roughness spectra by name, and how a named rail and a named wheel spectrum are
//! combined with the long-wavelength part of the default synthesis.
//!
//! Sources (levels in dB re 1 µm per 1/3-octave wavelength band):
//! - the ISO 3095:2013 rail roughness limit (Figure 2 of the standard, 40 cm to 3.15 mm):
//!   [`ISO3095_LIMIT`];
//! - CNOSSOS-EU, Directive (EU) 2015/996, Annex II, Appendix G, as amended by Directive (EU)
//!   2021/1226: the rail roughness classes of Table G-2, "EN ISO 3095:2013 (good)" (class E) and
//!   "average network (normally maintained smooth)" (class M), and the wheel roughness of
//!   Table G-1 for cast-iron tread brakes, composite brake blocks and disc brakes (not tread
//!   braked), on the 35 bands from 2000 mm to 0.8 mm ([`CNOSSOS_WAVELENGTHS_MM`]). The values are
//!   those that NoiseModelling (Université Gustave Eiffel, `RailwayEmissionCnossos.json`)
//!   distributes for these tables, to 0.01 dB.
//!
//! Combination ([`NamedRoughness::combined`]): rail and wheel are summed energetically band by
//! band, `L = 10 lg(10^{L_rail/10} + 10^{L_wheel/10})`, on the rail table's bands (the wheel
//! interpolated linearly in lg λ between its band centres, held flat beyond its ends, as for user
//! tables). With [`LongWavelength::Synthesis`] this sum replaces the short-wave part of the
//! default synthesis: it is used up to 0.5 m, the ERRI B176 low level from 2 m, and the
//! synthesis' join ([`Join`]) in between; with [`LongWavelength::None`] the table stands alone
//! over its own bands.

use crate::roughness::{exact, interp, joined_to_long_waves, BandSpectrum, Join, ISO3095_LIMIT};
use serde::{Deserialize, Serialize};

/// CNOSSOS-EU nominal band-centre wavelengths (mm) of Tables G-1 and G-2, longest first.
pub const CNOSSOS_WAVELENGTHS_MM: [f64; 35] = [
    2000.0, 1600.0, 1250.0, 1000.0, 800.0, 630.0, 500.0, 400.0, 315.0, 250.0, 200.0, 160.0, 125.0,
    100.0, 80.0, 63.0, 50.0, 40.0, 31.5, 25.0, 20.0, 16.0, 12.5, 10.0, 8.0, 6.3, 5.0, 4.0, 3.15,
    2.5, 2.0, 1.6, 1.25, 1.0, 0.8,
];

/// CNOSSOS-EU Table G-2, class E: "EN ISO 3095:2013 (good)", the ISO limit held at 17.1 dB
/// beyond 40 cm and extended below 3.15 mm.
pub const CNOSSOS_RAIL_E: [f64; 35] = [
    17.1, 17.1, 17.1, 17.1, 17.1, 17.1, 17.1, 17.1, 15.0, 13.0, 11.0, 9.0, 7.0, 4.9, 2.9, 0.9,
    -1.1, -3.2, -5.0, -5.6, -6.2, -6.8, -7.4, -8.0, -8.6, -9.2, -9.8, -10.4, -11.0, -11.6, -12.2,
    -12.8, -13.4, -14.0, -14.0,
];

/// CNOSSOS-EU Table G-2, class M: "average network (normally maintained smooth)".
pub const CNOSSOS_RAIL_M: [f64; 35] = [
    35.0, 31.0, 28.0, 25.0, 23.0, 20.0, 17.0, 13.5, 10.5, 9.0, 6.5, 5.5, 5.0, 3.5, 2.0, 0.1, -0.2,
    -0.3, -0.8, -3.0, -5.0, -7.0, -8.0, -9.0, -10.0, -12.0, -13.0, -14.0, -15.0, -16.0, -17.0,
    -18.0, -19.0, -19.0, -19.0,
];

/// CNOSSOS-EU Table G-1, cast-iron tread brakes.
pub const CNOSSOS_WHEEL_CAST_IRON: [f64; 35] = [
    2.17, 2.17, 2.17, 2.17, 2.17, 2.17, 2.17, 2.17, 2.17, 2.17, 2.17, 2.37, 0.61, 2.61, 5.76, 8.78,
    11.11, 10.96, 9.79, 7.49, 5.15, 3.02, 1.29, 0.17, -0.70, -1.17, -1.02, 0.27, 0.24, 1.32, 3.10,
    3.10, 3.10, 3.10, 3.10,
];

/// CNOSSOS-EU Table G-1, composite brake blocks.
pub const CNOSSOS_WHEEL_COMPOSITE: [f64; 35] = [
    -3.95, -3.95, -3.95, -3.95, -3.95, -3.95, -3.95, -3.95, -3.95, -3.95, -3.95, -3.95, -3.95,
    -3.95, -4.34, -4.62, -4.90, -5.22, -6.31, -6.80, -7.24, -7.27, -7.27, -7.14, -6.94, -6.68,
    -5.99, -3.75, -2.38, -2.59, -2.46, -2.46, -2.46, -2.46, -2.46,
];

/// CNOSSOS-EU Table G-1, disc brakes (not tread braked).
pub const CNOSSOS_WHEEL_DISC: [f64; 35] = [
    -5.93, -5.93, -5.93, -5.93, -5.93, -5.93, -5.93, -5.93, -5.93, 2.32, 2.82, 2.56, 1.22, 2.06,
    0.92, -0.25, -1.57, -2.85, -4.94, -7.00, -8.58, -9.32, -9.51, -10.12, -10.25, -10.33, -10.81,
    -10.91, -9.52, -9.52, -9.52, -9.52, -9.52, -9.52, -9.52,
];

/// `roughness.rail`: a published rail roughness spectrum.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RailSpectrum {
    /// The ISO 3095:2013 limit (40 cm to 3.15 mm), as published.
    Iso3095Limit,
    /// CNOSSOS-EU Table G-2, class E (EN ISO 3095:2013, 2 m to 0.8 mm).
    CnossosE,
    /// CNOSSOS-EU Table G-2, class M (average network, normally maintained smooth).
    CnossosM,
}

/// `roughness.wheel`: a published wheel roughness spectrum, or none.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WheelSpectrum {
    /// CNOSSOS-EU Table G-1, disc brakes (the brakes of high-speed trains).
    CnossosDisc,
    /// CNOSSOS-EU Table G-1, cast-iron tread brakes.
    CnossosCastIron,
    /// CNOSSOS-EU Table G-1, composite brake blocks.
    CnossosComposite,
    /// No wheel roughness: the rail's alone.
    None,
}

/// `roughness.long_wavelength`: what a named spectrum is joined to at long wavelengths.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LongWavelength {
    /// The default synthesis' long-wave part: the named sum up to 0.5 m, the ERRI B176 low
    /// level from 2 m, joined by `roughness.join` in between.
    #[default]
    Synthesis,
    /// The named table alone, over its own bands.
    None,
}

/// A named rail and wheel spectrum and their long-wavelength join.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct NamedRoughness {
    /// The rail.
    pub rail: RailSpectrum,
    /// The wheel.
    pub wheel: WheelSpectrum,
    /// Long wavelengths.
    pub long_wavelength: LongWavelength,
    /// The join between 0.5 m and 2 m (with [`LongWavelength::Synthesis`]).
    pub join: Join,
}

fn cnossos(levels: &[f64; 35]) -> BandSpectrum {
    BandSpectrum {
        wavelengths_m: CNOSSOS_WAVELENGTHS_MM
            .iter()
            .map(|mm| exact(mm / 1e3))
            .collect(),
        levels_db: levels.to_vec(),
    }
}

impl RailSpectrum {
    /// The published table on exact band centres `10^{k/10}` m.
    pub fn spectrum(self) -> BandSpectrum {
        match self {
            RailSpectrum::Iso3095Limit => BandSpectrum {
                wavelengths_m: ISO3095_LIMIT
                    .iter()
                    .map(|(cm, _)| exact(cm / 1e2))
                    .collect(),
                levels_db: ISO3095_LIMIT.iter().map(|(_, l)| *l).collect(),
            },
            RailSpectrum::CnossosE => cnossos(&CNOSSOS_RAIL_E),
            RailSpectrum::CnossosM => cnossos(&CNOSSOS_RAIL_M),
        }
    }
}

impl WheelSpectrum {
    /// The published table on exact band centres, or none.
    pub fn spectrum(self) -> Option<BandSpectrum> {
        match self {
            WheelSpectrum::CnossosDisc => Some(cnossos(&CNOSSOS_WHEEL_DISC)),
            WheelSpectrum::CnossosCastIron => Some(cnossos(&CNOSSOS_WHEEL_CAST_IRON)),
            WheelSpectrum::CnossosComposite => Some(cnossos(&CNOSSOS_WHEEL_COMPOSITE)),
            WheelSpectrum::None => None,
        }
    }
}

/// The energetic sum of two levels (dB).
fn energetic_sum(a: f64, b: f64) -> f64 {
    10.0 * (10f64.powf(a / 10.0) + 10f64.powf(b / 10.0)).log10()
}

impl NamedRoughness {
    /// The wavelength range (m) of [`Self::combined`]'s bands.
    pub fn wavelength_range_m(&self) -> (f64, f64) {
        let s = self.combined();
        let lo = s.wavelengths_m.iter().copied().fold(f64::MAX, f64::min);
        let hi = s.wavelengths_m.iter().copied().fold(0.0, f64::max);
        (lo, hi)
    }

    /// The combined spectrum (module docs), bands in ascending wavelength.
    pub fn combined(&self) -> BandSpectrum {
        let rail = self.rail.spectrum().log_table();
        let wheel = self.wheel.spectrum().map(|w| w.log_table());
        let with_wheel = |lam: f64, r: f64| match &wheel {
            Some(w) => energetic_sum(r, interp(w, lam.log10())),
            None => r,
        };
        match self.long_wavelength {
            LongWavelength::None => BandSpectrum {
                wavelengths_m: rail.iter().map(|&(lg, _)| 10f64.powf(lg)).collect(),
                levels_db: rail
                    .iter()
                    .map(|&(lg, r)| with_wheel(10f64.powf(lg), r))
                    .collect(),
            },
            LongWavelength::Synthesis => {
                let short = |lam: f64| with_wheel(lam, interp(&rail, lam.log10()));
                let k0 = (10.0 * rail[0].0).round() as i32;
                joined_to_long_waves(short, k0, self.join)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::roughness::{erri_low_level_db, synthesis, CNOSSOS_DISC_WHEEL};

    fn nominal_mm(lam_m: f64) -> f64 {
        lam_m * 1e3
    }

    /// The CNOSSOS-EU bands are the exact 1/3-octave centres `10^{k/10}` m, k = 3 (2 m) down to
    /// −31 (0.8 mm), each within 1 % of its nominal label.
    #[test]
    fn cnossos_bands_are_exact_third_octave_centres() {
        let s = RailSpectrum::CnossosM.spectrum();
        for (i, (lam, nominal)) in s
            .wavelengths_m
            .iter()
            .zip(CNOSSOS_WAVELENGTHS_MM)
            .enumerate()
        {
            let k = 3 - i as i32;
            assert!((lam - 10f64.powf(k as f64 / 10.0)).abs() < 1e-12 * lam);
            assert!(
                (nominal_mm(*lam) / nominal - 1.0).abs() < 0.01,
                "{nominal} mm"
            );
        }
    }

    /// Class E of Table G-2 is the ISO 3095:2013 limit where the standard defines it: the two
    /// tables, typed from their two sources, agree band by band from 40 cm to 3.15 mm.
    #[test]
    fn class_e_is_the_iso_limit_where_the_standard_defines_it() {
        let e = RailSpectrum::CnossosE.spectrum();
        let iso = RailSpectrum::Iso3095Limit.spectrum();
        for (lam, level) in iso.wavelengths_m.iter().zip(&iso.levels_db) {
            let i = e
                .wavelengths_m
                .iter()
                .position(|l| (l / lam - 1.0).abs() < 1e-9)
                .expect("an ISO band among the CNOSSOS bands");
            assert_eq!(e.levels_db[i], *level, "{lam} m");
        }
        // Held at 17.1 dB beyond 40 cm.
        assert!(e.wavelengths_m[..8]
            .iter()
            .zip(&e.levels_db)
            .all(|(l, v)| *l >= 0.39 && *v == 17.1));
    }

    /// The disc-brake row of Table G-1 to 0.01 dB is the 0.1-dB table of the default synthesis
    /// (typed separately) within its rounding, from 500 mm to 2.5 mm.
    #[test]
    fn disc_wheel_matches_the_synthesis_table_within_its_rounding() {
        let d = WheelSpectrum::CnossosDisc.spectrum().expect("a table");
        for (mm, level) in CNOSSOS_DISC_WHEEL {
            let lam = exact(mm / 1e3);
            let i = d
                .wavelengths_m
                .iter()
                .position(|l| (l / lam - 1.0).abs() < 1e-9)
                .expect("a synthesis band among the CNOSSOS bands");
            assert!(
                (d.levels_db[i] - level).abs() <= 0.05 + 1e-12,
                "{mm} mm: {} against {level}",
                d.levels_db[i]
            );
        }
    }

    /// Rail and wheel are summed energetically on the rail's bands: equal levels give +3.01 dB,
    /// a wheel 10 dB below adds 0.41 dB; no wheel leaves the rail as published.
    #[test]
    fn rail_and_wheel_sum_energetically_band_by_band() {
        let alone = NamedRoughness {
            rail: RailSpectrum::CnossosM,
            wheel: WheelSpectrum::None,
            long_wavelength: LongWavelength::None,
            join: Join::Wavelength,
        };
        assert_eq!(
            alone.combined().levels_db,
            CNOSSOS_RAIL_M.iter().rev().copied().collect::<Vec<_>>()
        );
        let both = NamedRoughness {
            wheel: WheelSpectrum::CnossosDisc,
            ..alone
        };
        let s = both.combined();
        let n = CNOSSOS_RAIL_M.len();
        for i in 0..n {
            let (r, w) = (CNOSSOS_RAIL_M[n - 1 - i], CNOSSOS_WHEEL_DISC[n - 1 - i]);
            let expect = 10.0 * (10f64.powf(r / 10.0) + 10f64.powf(w / 10.0)).log10();
            assert!((s.levels_db[i] - expect).abs() < 1e-12);
            assert!(s.levels_db[i] >= r.max(w) && s.levels_db[i] <= r.max(w) + 3.0103);
        }
        assert!((energetic_sum(1.0, 1.0) - 4.0103).abs() < 1e-4);
        assert!((energetic_sum(0.0, -10.0) - 0.4139).abs() < 1e-4);
    }

    /// The ISO limit with the disc wheel, joined as the synthesis joins, is the default
    /// synthesis within the rounding of its wheel table (0.05 dB), on every band from 3.15 mm to
    /// 10 m: the same recipe, built through the named route.
    #[test]
    fn iso_limit_and_disc_wheel_rebuild_the_default_synthesis() {
        for join in [Join::Wavelength, Join::LogWavelength] {
            let named = NamedRoughness {
                rail: RailSpectrum::Iso3095Limit,
                wheel: WheelSpectrum::CnossosDisc,
                long_wavelength: LongWavelength::Synthesis,
                join,
            }
            .combined();
            let default = synthesis(join);
            assert_eq!(named.wavelengths_m.len(), default.wavelengths_m.len());
            for ((l1, a), (l2, b)) in named
                .wavelengths_m
                .iter()
                .zip(&named.levels_db)
                .zip(default.wavelengths_m.iter().zip(&default.levels_db))
            {
                assert!((l1 / l2 - 1.0).abs() < 1e-12);
                assert!((a - b).abs() <= 0.05, "{l1} m: {a} against {b}");
            }
        }
    }

    /// With the synthesis' long-wave part, class M runs from 0.8 mm to 10 m, follows its table
    /// to 0.5 m and the ERRI B176 low level from 2 m; alone it ends at 2 m.
    #[test]
    fn class_m_joins_the_long_wave_part() {
        let m = NamedRoughness {
            rail: RailSpectrum::CnossosM,
            wheel: WheelSpectrum::None,
            long_wavelength: LongWavelength::Synthesis,
            join: Join::Wavelength,
        };
        let (lo, hi) = m.wavelength_range_m();
        assert!((lo - 10f64.powf(-3.1)).abs() < 1e-15 && (hi - 10.0).abs() < 1e-12);
        let s = m.combined();
        let at = |lam: f64| {
            let i = s
                .wavelengths_m
                .iter()
                .position(|l| (l / lam - 1.0).abs() < 0.01)
                .expect("band");
            s.levels_db[i]
        };
        assert!((at(0.5) - 17.0).abs() < 1e-12);
        assert!((at(0.0315) + 0.8).abs() < 1e-12);
        assert!((at(4.0) - erri_low_level_db(exact(4.0))).abs() < 1e-12);
        let alone = NamedRoughness {
            long_wavelength: LongWavelength::None,
            ..m
        };
        let (_, hi) = alone.wavelength_range_m();
        assert!((hi - exact(2.0)).abs() < 1e-12);
    }
}
