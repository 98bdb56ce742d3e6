//! `[train]`, `[forces]`, `[roughness]` and `[contact]` of `pipeline.toml` (stage 3, Fig. 14, Eq. 9): the schema and its checks.

use rnpipe_interaction::roughness_classes::{LongWavelength, RailSpectrum, WheelSpectrum};
use serde::{Deserialize, Serialize};

/// `[train]` (Fig. 14).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// Train length for the pass-by time (m).
    pub length_m: f64,
    /// Wheelset positions along the train at t = 0 (m, front positive).
    pub wheelset_positions_m: Vec<f64>,
    /// The four-wheelset group of two adjacent bogies (m).
    pub group_positions_m: Vec<f64>,
    /// Axles of one vehicle, N_a of CNOSSOS-EU's source powers (`rnpipe export cnossos`): the
    /// vehicle is the directive's unit. 4: the paper's EMU (8 cars, 32 wheelsets).
    #[serde(default = "default_axles_per_vehicle")]
    pub axles_per_vehicle: u32,
}

fn default_axles_per_vehicle() -> u32 {
    4
}

/// `[roughness]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoughnessConfig {
    /// `default`, `named` (the published spectra `rail` and `wheel` below), `inline` (the three
    /// lists below) or a CSV file `wavelength_m,rail_db,wheel_db` (path relative to the config).
    pub table: String,
    /// `named`: the rail spectrum (`iso3095_limit`, `cnossos_e`, `cnossos_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rail: Option<RailSpectrum>,
    /// `named`: the wheel spectrum (`cnossos_disc`, `cnossos_cast_iron`, `cnossos_composite`,
    /// `none`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel: Option<WheelSpectrum>,
    /// `named`: `synthesis` (the named sum up to 0.5 m, the synthesis' long-wave part from 2 m;
    /// the default) or `none` (the table alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub long_wavelength: Option<LongWavelength>,
    /// `inline`: 1/3-octave centre wavelengths (m).
    #[serde(default)]
    pub wavelengths_m: Vec<f64>,
    /// `inline`: rail roughness levels (dB re 1 µm).
    #[serde(default)]
    pub rail_db: Vec<f64>,
    /// `inline`: wheel roughness levels (dB re 1 µm).
    #[serde(default)]
    pub wheel_db: Vec<f64>,
    /// Seed of the random phases of the narrow-band roughness (right rail; left: seed + 1).
    pub seed: u64,
    /// `eq32` (the filter of Eq. 32 with the Hertz half-length) or a CSV file
    /// `wavelength_m,filter_db` (attenuation in dB, interpolated in log wavelength).
    pub contact_filter: String,
    /// The join between 0.5 m and 2 m of the default synthesis (and of a named spectrum with
    /// the synthesis' long-wave part).
    #[serde(default)]
    pub join: RoughnessJoin,
}

/// `roughness.join`: how the default synthesis joins its measured-type part (up to 0.5 m) to
/// the ERRI B176 spectrum (from 2 m).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RoughnessJoin {
    /// The level in dB linear in the wavelength (Section III.A: "linearly dependent on
    /// wavelength").
    #[default]
    Wavelength,
    /// The level in dB linear in lg λ.
    LogWavelength,
}

/// `[forces]`: groups of wheelsets solved together besides the defaults.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForcesConfig {
    /// Extra groups (positions at t = 0, m), exported as `--group extra1`, `extra2`, …
    pub extra_groups_m: Vec<Vec<f64>>,
}

/// `[contact]`: the Hertzian wheel/rail contact (Eq. 9).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    /// Rail head crown radius (m).
    pub rail_crown_radius_m: f64,
    /// Wheel transverse tread radius (m); `inf` for a conical tread.
    pub wheel_transverse_radius_m: f64,
    /// The constant C of Eq. 9 (m N^-2/3), if given; otherwise from Hertz theory and the radii.
    #[serde(default)]
    pub hertz_constant_m_per_n23: Option<f64>,
}

/// Wavelength range (m) covered by the default roughness synthesis (1/3-octave centre
/// wavelengths 3.15 mm to 10 m).
pub const DEFAULT_ROUGHNESS_WAVELENGTHS_M: (f64, f64) = (0.00315, 10.0);
