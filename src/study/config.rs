//! The study schema of `pipeline.toml`: every field carries its unit in its name, unknown keys
//! are rejected, and [`super::validate`] checks every value against what the physics allows.
//! Each stage's sections live in the stage's folder (`track/config.rs`, ...), their checks next
//! to them (`track/check.rs`); this file assembles them into [`StudyConfig`] with the study-wide
//! sections and checks those.

pub use super::interaction::config::{
    ContactConfig, ForcesConfig, RoughnessConfig, TrainConfig, DEFAULT_ROUGHNESS_WAVELENGTHS_M,
};
pub use super::noise::config::{NoiseConfig, PassbySet, RailSide};
pub use super::receivers::Receiver;
pub use super::track::config::{Foundation, MovingLoadIntegral, TrackConfig, TrackNumerics};
pub use super::track_radiation::config::{RadiationConfig, SlabGround};
pub use super::wheel_radiation::config::{WheelGround, WheelRadiationConfig, WheelRadiationModel};
pub use super::wheelset::config::{OrderSetting, WheelsetConfig};
use crate::config::Validator;
use serde::{Deserialize, Serialize};

/// The whole study.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyConfig {
    /// Frequencies, speeds and the Fourier-series grid.
    pub study: Study,
    /// Track of Table 1.
    pub track: TrackConfig,
    /// Wheelset of Section III.A.
    pub wheelset: WheelsetConfig,
    /// Train of Fig. 14.
    pub train: TrainConfig,
    /// Ground-fixed receivers.
    pub receivers: Vec<Receiver>,
    /// Roughness data.
    pub roughness: RoughnessConfig,
    /// Wheel/rail contact.
    pub contact: ContactConfig,
    /// Force groups.
    pub forces: ForcesConfig,
    /// Air.
    pub air: AirConfig,
    /// Track radiation (stage 5).
    pub radiation: RadiationConfig,
    /// Wheel radiation (stage 4).
    pub wheel_radiation: WheelRadiationConfig,
    /// Rolling noise at the receivers (stage 6).
    pub noise: NoiseConfig,
    /// Where artifacts are shared (not part of any node's key).
    #[serde(default)]
    pub store: StoreConfig,
    /// The studies `rnpipe sweep` builds (not part of any node's key).
    #[serde(default)]
    pub sweep: SweepConfig,
}

/// `[sweep]`: a design sweep over this study, run by `rnpipe sweep` (command-line axes and
/// `--study` lists replace it). The studies are the listed ones (or the study itself when none
/// is listed), each crossed with the cartesian product of the axes.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepConfig {
    /// Cartesian axes: `{ key = "track.pad_stiffness_n_per_m", values = [2.7e7, 5.44e7] }`.
    #[serde(default)]
    pub axes: Vec<SweepAxis>,
    /// Listed studies, each a table of overrides: `{ "roughness.seed" = 2 }`.
    #[serde(default)]
    pub studies: Vec<toml::Table>,
}

/// One axis of `[sweep]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepAxis {
    /// Dotted key of the value swept (`track.pad_stiffness_n_per_m`).
    pub key: String,
    /// Its values, each a TOML value of the key's type.
    pub values: Vec<toml::Value>,
}

/// `[store]`: the team's remote store.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StoreConfig {
    /// URL of a remote store behind the local one (`file:///…`, `s3://bucket/prefix`, …); empty:
    /// none. `--remote` and `RNPIPE_REMOTE` take precedence.
    #[serde(default)]
    pub remote: String,
}

/// `[study]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// A name for reports.
    pub name: String,
    /// Lowest frequency of interest (Hz).
    pub frequency_min_hz: f64,
    /// Highest frequency of interest (Hz): the nominal frequency of the top band.
    pub frequency_max_hz: f64,
    /// Highest source frequency: `"auto"` (each speed's Doppler reach of the top band) or Hz.
    pub source_frequency_max_hz: SourceReach,
    /// Train speeds (km/h).
    pub speeds_kmh: Vec<f64>,
    /// N per speed: the roughness period is N bays (Eq. 10), force harmonics `(σ + n/N) f_sp`.
    pub bays_per_roughness_period: Vec<u32>,
    /// M: the forces' comb is refined M times (roughness period M N bays, harmonics
    /// `f_sp/(M N)` apart) on the track's coefficients computed at N and interpolated between
    /// (`rnpipe_interaction::fourier_series::refine`): the wheel's resonances are narrower than
    /// the paper's 1.8 Hz spacing, the track's response is not.
    #[serde(default = "one")]
    pub comb_refinement: u32,
}

fn one() -> u32 {
    1
}

/// `[air]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirConfig {
    /// Density (kg/m³).
    pub density_kg_per_m3: f64,
    /// Speed of sound (m/s).
    pub sound_speed_m_per_s: f64,
}

/// Most speeds of one study.
pub const MAX_SPEEDS: usize = 1000;

/// `[study]`: the frequency range and the speeds.
pub(crate) fn check_study(v: &mut Validator<'_>, c: &StudyConfig) {
    let s = &c.study;
    v.positive("study.frequency_min_hz", s.frequency_min_hz);
    v.positive("study.frequency_max_hz", s.frequency_max_hz);
    v.check(
        s.frequency_max_hz > s.frequency_min_hz,
        "study.frequency_max_hz",
        s.frequency_max_hz,
        "must exceed study.frequency_min_hz",
    );
    v.check(
        s.frequency_max_hz <= 20_000.0,
        "study.frequency_max_hz",
        s.frequency_max_hz,
        "must be ≤ 20000 Hz",
    );
    v.check(
        !s.speeds_kmh.is_empty(),
        "study.speeds_kmh",
        "[]",
        "needs at least one speed",
    );
    let why = "each builds its own nodes; for more, `rnpipe sweep` over studies";
    if !v.count_at_most(
        "study.speeds_kmh",
        s.speeds_kmh.len(),
        MAX_SPEEDS,
        "speeds",
        why,
    ) {
        return;
    }
    let c0 = c.air.sound_speed_m_per_s;
    let mut labels: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    for (i, sp) in s.speeds_kmh.iter().enumerate() {
        let field = format!("study.speeds_kmh[{i}]");
        v.check(
            sp.is_finite() && *sp > 0.0 && *sp <= 600.0,
            &field,
            sp,
            "must be in (0, 600] km/h",
        );
        // The moving sources (Doppler factors 1/(1 − M cos θ), the retarded time) need M < 1.
        let mach = sp / 3.6 / c0;
        v.check(
            c0.is_nan() || c0 <= 0.0 || mach < 1.0,
            &field,
            sp,
            &format!("is Mach {mach:.2} in air of air.sound_speed_m_per_s = {c0} m/s: the moving sources of the model need a subsonic train (M < 1)"),
        );
        // Node ids carry the speed's label: two speeds with one label would be one node.
        let label = super::ids::speed_label(*sp);
        if let Some(&j) = labels.get(&label) {
            v.check(
                false,
                &field,
                sp,
                &format!(
                    "is study.speeds_kmh[{j}] again (both are {label}): the speeds must differ"
                ),
            );
        } else {
            labels.insert(label, i);
        }
    }
    v.check(
        s.bays_per_roughness_period.len() == s.speeds_kmh.len(),
        "study.bays_per_roughness_period",
        format!("{:?}", s.bays_per_roughness_period),
        &format!("needs one N per speed ({} speeds)", s.speeds_kmh.len()),
    );
    for (i, n) in s.bays_per_roughness_period.iter().enumerate() {
        v.check(
            (1..=64).contains(n),
            &format!("study.bays_per_roughness_period[{i}]"),
            n,
            "must be an integer in [1, 64]",
        );
    }
    v.check(
        (1..=16).contains(&s.comb_refinement),
        "study.comb_refinement",
        s.comb_refinement,
        "must be an integer in [1, 16] (the forces, the wheel's power and its harmonics cost M times as much)",
    );
}

/// `[air]`.
pub(crate) fn check_air(v: &mut Validator<'_>, c: &StudyConfig) {
    v.plausible(
        "air.density_kg_per_m3",
        c.air.density_kg_per_m3,
        0.1,
        10.0,
        "air at sea level: 1.2 kg/m³",
    );
    v.plausible(
        "air.sound_speed_m_per_s",
        c.air.sound_speed_m_per_s,
        100.0,
        1000.0,
        "air at 20 °C: 343 m/s",
    );
    v.usual(
        "air.density_kg_per_m3",
        c.air.density_kg_per_m3,
        0.9,
        1.4,
        "air from -20 to 40 °C, sea level to 2500 m",
    );
    v.usual(
        "air.sound_speed_m_per_s",
        c.air.sound_speed_m_per_s,
        315.0,
        360.0,
        "air from -25 to 50 °C",
    );
}

/// `study.source_frequency_max_hz`: `"auto"` (the source ceiling of each speed, every band
/// complete) or a fixed highest force frequency in Hz (cheaper; the top bands then lack the
/// harmonics the Doppler shift brings down into them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SourceReach {
    /// The ceiling of each speed.
    Auto,
    /// A fixed highest source frequency (Hz).
    Fixed(f64),
}

impl Serialize for SourceReach {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            SourceReach::Fixed(f) => s.serialize_f64(*f),
            SourceReach::Auto => s.serialize_str("auto"),
        }
    }
}

impl<'de> Deserialize<'de> for SourceReach {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = SourceReach;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("\"auto\" or a frequency in Hz")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<SourceReach, E> {
                match v {
                    "auto" => Ok(SourceReach::Auto),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<SourceReach, E> {
                Ok(SourceReach::Fixed(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<SourceReach, E> {
                Ok(SourceReach::Fixed(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<SourceReach, E> {
                Ok(SourceReach::Fixed(v as f64))
            }
        }
        d.deserialize_any(Visitor)
    }
}
