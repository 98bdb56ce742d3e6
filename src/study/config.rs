//! The study schema of `pipeline.toml`: every field carries its unit in its name, unknown keys
//! are rejected, and [`validate`] checks every value against what the physics allows.

use crate::config::{ConfigErrors, Layered, Validator};
pub use rnpipe_noise::track_field::RailSide;
pub use rnpipe_track::folded::MovingLoadIntegral;
pub use rnpipe_track::periodic::Foundation;
use serde::{Deserialize, Serialize};

/// `radiation.ground`: what lies under the rails for their radiation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SlabGround {
    /// The slab surface as a rigid plane (image sources).
    Rigid,
    /// Free field.
    None,
}

/// `wheel_radiation.model`: how the wheel's sound power is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WheelRadiationModel {
    /// Axisymmetric BEM per circumferential order.
    Bem,
    /// Per-mode radiation efficiencies (fast, no BEM).
    Efficiency,
}

/// `wheel_radiation.ground`: the ground's effect on the wheel's power.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WheelGround {
    /// Free field (the paper's choice).
    None,
    /// The monopole-image correction of the power for the rigid ground.
    Image,
}

/// `noise.passby`: the passing time the levels are averaged over by default.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PassbySet {
    /// The whole train, `train.length_m / V` (Section III.E.1).
    Train,
    /// The four wheelsets of `train.group_positions_m` (Section III.E.2).
    Group,
}

impl PassbySet {
    /// Its name, as in `noise@v`'s `set` axis.
    pub fn name(self) -> &'static str {
        match self {
            PassbySet::Train => "train",
            PassbySet::Group => "group",
        }
    }
}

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
    /// Highest frequency of interest (Hz).
    pub frequency_max_hz: f64,
    /// Train speeds (km/h).
    pub speeds_kmh: Vec<f64>,
    /// N per speed: the roughness period is N bays (Eq. 10), force harmonics `(σ + n/N) f_sp`.
    pub bays_per_roughness_period: Vec<u32>,
}

/// `[track]` (Table 1).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackConfig {
    /// `slab`, `rigid` or `continuous`.
    pub foundation: Foundation,
    /// Rail Young's modulus (Pa).
    pub rail_youngs_modulus_pa: f64,
    /// Rail Poisson's ratio.
    pub rail_poisson_ratio: f64,
    /// Rail density (kg/m³).
    pub rail_density_kg_per_m3: f64,
    /// Rail cross-section area (m²).
    pub rail_area_m2: f64,
    /// Rail second moment of area, vertical bending (m⁴).
    pub rail_second_moment_m4: f64,
    /// Timoshenko shear coefficient.
    pub rail_shear_coefficient: f64,
    /// Rail loss factor (not in Table 1; see the README).
    pub rail_loss_factor: f64,
    /// Distance between the rail foot and the slab surface (m).
    pub rail_height_above_slab_m: f64,
    /// Distance between the two rail centres (m).
    pub rail_centre_distance_m: f64,
    /// Vertical pad stiffness k_p (N/m).
    pub pad_stiffness_n_per_m: f64,
    /// Pad loss factor η_p.
    pub pad_loss_factor: f64,
    /// Fastener spacing d (m).
    pub fastener_spacing_m: f64,
    /// Track period L (m); must hold a whole number of fastener spacings.
    pub bay_length_m: f64,
    /// Position of the first fastener in the bay, from the slab joint (m).
    pub first_fastener_m: f64,
    /// Slab length L_s (m).
    pub slab_length_m: f64,
    /// Slab width b_s (m).
    pub slab_width_m: f64,
    /// Slab thickness h_s (m).
    pub slab_thickness_m: f64,
    /// Slab Young's modulus (Pa).
    pub slab_youngs_modulus_pa: f64,
    /// Slab Poisson's ratio.
    pub slab_poisson_ratio: f64,
    /// Slab density (kg/m³).
    pub slab_density_kg_per_m3: f64,
    /// Slab concrete loss factor.
    pub slab_loss_factor: f64,
    /// CA layer stiffness per unit area (N/m³).
    pub ca_stiffness_n_per_m3: f64,
    /// CA layer loss factor.
    pub ca_loss_factor: f64,
    /// Numerical controls.
    pub numerics: TrackNumerics,
}

/// `[track.numerics]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackNumerics {
    /// Slab modes up to this free-plate frequency are dynamic, higher ones quasi-static (Hz).
    pub slab_mode_max_hz: f64,
    /// Legendre polynomials along the slab.
    pub ritz_along: usize,
    /// Legendre polynomials across the slab.
    pub ritz_across: usize,
    /// Highest space-harmonic order J of Q̃_j, j = −J..J.
    pub space_harmonics: usize,
    /// Relative tolerance of the β quadrature.
    pub beta_rel_tol: f64,
    /// How `track.receptance` integrates over β: "folded" (onto the first Brillouin zone,
    /// shared between load frequencies) or "line" (one integral per load frequency).
    #[serde(default = "default_moving_load_integral")]
    pub moving_load_integral: MovingLoadIntegral,
    /// Panel width of the β quadrature in the core (rad/m).
    pub beta_core_panel_per_m: f64,
    /// Truncation of the β integral (rad/m).
    pub beta_max_per_m: f64,
    /// Speeds for the exact point-receptance plots (km/h, 0 = stationary).
    pub plot_speeds_kmh: Vec<f64>,
    /// Log-spaced frequencies of those plots.
    pub plot_points: usize,
    /// Frequencies per 1/3-octave band for the decay rate.
    pub decay_points_per_band: usize,
}

fn default_moving_load_integral() -> MovingLoadIntegral {
    MovingLoadIntegral::Folded
}

/// `[wheelset]` (Section III.A).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelsetConfig {
    /// Running radius (m).
    pub running_radius_m: f64,
    /// Lateral distance between the contact points (m).
    pub contact_spacing_m: f64,
    /// Static load per wheel P0 (N).
    pub static_wheel_load_n: f64,
    /// Young's modulus (Pa).
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Density (kg/m³).
    pub density_kg_per_m3: f64,
    /// Loss factor for circumferential order 0.
    pub loss_factor_order0: f64,
    /// Loss factor for orders ±1.
    pub loss_factor_order1: f64,
    /// Loss factor for the other orders.
    pub loss_factor_other: f64,
    /// `default` (the dimensions of `[wheelset.shape]`) or a Gmsh `.msh` v4 ASCII file of the
    /// half cross-section (x = radius, y = axial; physical points `contact_right`, `contact_left`).
    pub mesh: String,
    /// Element size of the default mesh in the wheels (m); the axle uses twice this.
    pub mesh_size_m: f64,
    /// Highest circumferential order: `"auto"` (from f_max and the highest speed) or an integer.
    pub max_order: OrderSetting,
    /// Modes are kept up to this multiple of f_max; the rest enter as residual flexibility.
    pub mode_cutoff_factor: f64,
    /// Centrifugal pre-stress (stress stiffening). The centrifugal softening and the Coriolis
    /// terms are always included.
    pub prestress: bool,
    /// Add the quasi-static residual of the truncated modes at the contacts (mesh-dependent
    /// local compliance of the point force, which the contact spring represents).
    pub residual_flexibility: bool,
    /// Log-spaced frequencies of the `wheelset.receptance` tables and plots.
    pub receptance_points: usize,
    /// Dimensions of the default wheelset (Fig. 6); every field has the documented default.
    #[serde(default)]
    pub shape: rnpipe_wheelset::geometry::Dimensions,
}

/// `wheelset.max_order`: `"auto"` or a fixed highest order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OrderSetting {
    /// A fixed n_max.
    Fixed(u32),
    /// `"auto"`: from f_max and the highest speed.
    Auto,
}

impl Serialize for OrderSetting {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            OrderSetting::Fixed(n) => s.serialize_u32(*n),
            OrderSetting::Auto => s.serialize_str("auto"),
        }
    }
}

impl<'de> Deserialize<'de> for OrderSetting {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = OrderSetting;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("\"auto\" or a whole number of circumferential orders (0–64)")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<OrderSetting, E> {
                match v {
                    "auto" => Ok(OrderSetting::Auto),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<OrderSetting, E> {
                u32::try_from(v)
                    .map(OrderSetting::Fixed)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Signed(v), &self))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<OrderSetting, E> {
                u32::try_from(v)
                    .map(OrderSetting::Fixed)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Unsigned(v), &self))
            }
        }
        d.deserialize_any(Visitor)
    }
}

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
}

/// `[[receivers]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Receiver {
    /// Name used in tables and in the receiver's node ids (`noise@350kmh/<name>`): ASCII
    /// letters, digits and `. _ + -`.
    pub name: String,
    /// Horizontal distance from the track centre line (m).
    pub distance_m: f64,
    /// Height above the rail top (m).
    pub height_above_rail_m: f64,
}

/// `[roughness]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoughnessConfig {
    /// `default`, `inline` (the three lists below) or a CSV file `wavelength_m,rail_db,wheel_db`
    /// (path relative to the config).
    pub table: String,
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

/// `[radiation]`: the rail and slab sound transfer functions (stage 5, Section II.E).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadiationConfig {
    /// `"default"` (60 kg/m rail) or a CSV file `y_m,z_m` of the right rail's outline.
    pub rail_outline: String,
    /// Largest boundary element (m).
    pub panel_size_m: f64,
    /// `"rigid"` (slab surface as a rigid plane, image sources) or `"none"` (free field).
    pub ground: SlabGround,
    /// Step in γ and κ of the stored boundary solutions (rad/m).
    pub boundary_step_per_m: f64,
    /// Step of the receiver tables (rad/m).
    pub receiver_step_per_m: f64,
    /// Evanescent waves with κ above this carry no sound to the receivers (rad/m).
    pub evanescent_kappa_max_per_m: f64,
    /// Points per axis of the |RSTF| and |SSTF| maps.
    pub map_points: usize,
}

/// `[wheel_radiation]`: the sound power of the wheel (stage 4, Section II.D).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelRadiationConfig {
    /// `"bem"` (axisymmetric BEM) or `"efficiency"` (the per-mode efficiency model, no BEM).
    pub model: WheelRadiationModel,
    /// BEM frequencies per octave (log grid from frequency_min_hz to the top band's edge).
    pub frequencies_per_octave: usize,
    /// Acoustic panels per wavelength.
    pub panels_per_wavelength: f64,
    /// Longest acoustic panel (m).
    pub max_panel_m: f64,
    /// Close a hollow axle's bore for the acoustics.
    pub close_bore: bool,
    /// CHIEF rings inside the steel.
    pub chief_points: usize,
    /// `"none"` (free field, the paper's choice) or `"image"` (monopole-image correction of the
    /// power for the rigid ground).
    pub ground: WheelGround,
    /// Speeds of the power figures (km/h; those among study.speeds_kmh).
    pub plot_speeds_kmh: Vec<f64>,
}

/// `[noise]`: the pass-by levels (stage 6, Section II.F).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseConfig {
    /// Levels over the passing time of `"train"` (train.length_m / V, Section III.E.1) or
    /// `"group"` (the four wheelsets of train.group_positions_m, Section III.E.2): what
    /// `noise.bands`, `noise.overall` and `noise.fit` report by default (both are computed).
    pub passby: PassbySet,
    /// `"right"`: the right-hand (near) wheels and rail radiate, as the paper; `"both"`: the
    /// left-hand ones too (the left rail coherently with the right, its velocity ± the right's;
    /// the left wheels in energy). The whole slab radiates in either case.
    pub sides: RailSide,
    /// Gauss–Legendre frequencies per 1/3-octave band of the track's transfer table.
    pub frequencies_per_band: usize,
    /// Step of the load wavenumber β* in the track's transfer table (rad/m): below the rail's
    /// smallest decay rate (≈ 0.06 rad/m) the trapezoidal rule converges geometrically.
    pub beta_step_per_m: f64,
    /// The table covers |β*| ≤ max(beta_min_per_m, beta_bending_factor · k_b(f)), k_b the rail's
    /// free bending wavenumber.
    pub beta_min_per_m: f64,
    /// See `beta_min_per_m`.
    pub beta_bending_factor: f64,
    /// Speeds of the per-speed figures (km/h; those among study.speeds_kmh).
    pub plot_speeds_kmh: Vec<f64>,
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

/// Wavelength range (m) covered by the default roughness synthesis (1/3-octave centre
/// wavelengths 3.15 mm to 10 m).
pub const DEFAULT_ROUGHNESS_WAVELENGTHS_M: (f64, f64) = (0.00315, 10.0);

/// Validate every value; `roughness_range` is the wavelength range of the roughness data.
pub fn validate(
    c: &StudyConfig,
    layered: &Layered,
    roughness_range: (f64, f64),
) -> Result<(), ConfigErrors> {
    let mut v = Validator::new(layered);
    check_study(&mut v, c);
    check_track(&mut v, c);
    check_wheelset(&mut v, c);
    check_train(&mut v, c);
    check_receivers(&mut v, c);
    check_contact(&mut v, c);
    check_radiation(&mut v, c);
    check_wheel_radiation(&mut v, c);
    check_noise(&mut v, c);
    check_roughness_cover(&mut v, c, roughness_range);
    v.finish()
}

/// `[study]`: the frequency range and the speeds.
fn check_study(v: &mut Validator<'_>, c: &StudyConfig) {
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
    for (i, sp) in s.speeds_kmh.iter().enumerate() {
        v.check(
            sp.is_finite() && *sp > 0.0 && *sp <= 600.0,
            &format!("study.speeds_kmh[{i}]"),
            sp,
            "must be in (0, 600] km/h",
        );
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
}

/// `[track]` and `[track.numerics]` (Table 1; stage 2).
fn check_track(v: &mut Validator<'_>, c: &StudyConfig) {
    let t = &c.track;
    for (f, x) in [
        ("track.rail_youngs_modulus_pa", t.rail_youngs_modulus_pa),
        ("track.rail_density_kg_per_m3", t.rail_density_kg_per_m3),
        ("track.rail_area_m2", t.rail_area_m2),
        ("track.rail_second_moment_m4", t.rail_second_moment_m4),
        ("track.rail_shear_coefficient", t.rail_shear_coefficient),
        ("track.rail_centre_distance_m", t.rail_centre_distance_m),
        ("track.pad_stiffness_n_per_m", t.pad_stiffness_n_per_m),
        ("track.fastener_spacing_m", t.fastener_spacing_m),
        ("track.bay_length_m", t.bay_length_m),
        ("track.slab_length_m", t.slab_length_m),
        ("track.slab_width_m", t.slab_width_m),
        ("track.slab_thickness_m", t.slab_thickness_m),
        ("track.slab_youngs_modulus_pa", t.slab_youngs_modulus_pa),
        ("track.slab_density_kg_per_m3", t.slab_density_kg_per_m3),
        ("track.ca_stiffness_n_per_m3", t.ca_stiffness_n_per_m3),
    ] {
        v.positive(f, x);
    }
    v.non_negative("track.rail_height_above_slab_m", t.rail_height_above_slab_m);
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
    v.check(
        n.beta_rel_tol > 0.0 && n.beta_rel_tol < 0.1,
        "track.numerics.beta_rel_tol",
        n.beta_rel_tol,
        "must lie in (0, 0.1)",
    );
    v.positive(
        "track.numerics.beta_core_panel_per_m",
        n.beta_core_panel_per_m,
    );
    v.positive("track.numerics.beta_max_per_m", n.beta_max_per_m);
    for (i, sp) in n.plot_speeds_kmh.iter().enumerate() {
        v.check(
            sp.is_finite() && *sp >= 0.0 && *sp <= 600.0,
            &format!("track.numerics.plot_speeds_kmh[{i}]"),
            sp,
            "must be in [0, 600] km/h",
        );
    }
    v.check(
        n.plot_points >= 2,
        "track.numerics.plot_points",
        n.plot_points,
        "must be ≥ 2",
    );
    v.check(
        n.decay_points_per_band >= 1,
        "track.numerics.decay_points_per_band",
        n.decay_points_per_band,
        "must be ≥ 1",
    );
}

/// `[wheelset]` (Section III.A; stage 1).
fn check_wheelset(v: &mut Validator<'_>, c: &StudyConfig) {
    let w = &c.wheelset;
    for (f, x) in [
        ("wheelset.running_radius_m", w.running_radius_m),
        ("wheelset.contact_spacing_m", w.contact_spacing_m),
        ("wheelset.static_wheel_load_n", w.static_wheel_load_n),
        ("wheelset.youngs_modulus_pa", w.youngs_modulus_pa),
        ("wheelset.density_kg_per_m3", w.density_kg_per_m3),
    ] {
        v.positive(f, x);
    }
    v.within("wheelset.poisson_ratio", w.poisson_ratio, 0.0, 0.499);
    for (f, x) in [
        ("wheelset.loss_factor_order0", w.loss_factor_order0),
        ("wheelset.loss_factor_order1", w.loss_factor_order1),
        ("wheelset.loss_factor_other", w.loss_factor_other),
    ] {
        v.within(f, x, 0.0, 1.0);
    }
    v.check(
        w.mesh_size_m.is_finite() && w.mesh_size_m > 0.0 && w.mesh_size_m <= 0.1,
        "wheelset.mesh_size_m",
        w.mesh_size_m,
        "must lie in (0, 0.1] m",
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

/// `[train]` and `[forces]` (Fig. 14; stage 3).
fn check_train(v: &mut Validator<'_>, c: &StudyConfig) {
    let tr = &c.train;
    v.positive("train.length_m", tr.length_m);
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
    let extra: Vec<(String, &Vec<f64>)> = c
        .forces
        .extra_groups_m
        .iter()
        .enumerate()
        .map(|(i, g)| (format!("forces.extra_groups_m[{i}]"), g))
        .collect();
    for (i, g) in c.forces.extra_groups_m.iter().enumerate() {
        v.check(
            !g.is_empty(),
            &format!("forces.extra_groups_m[{i}]"),
            "[]",
            "a group needs at least one wheelset",
        );
    }
    let named = [
        (
            "train.wheelset_positions_m".to_string(),
            &tr.wheelset_positions_m,
        ),
        ("train.group_positions_m".to_string(), &tr.group_positions_m),
    ];
    for (name, list) in named.iter().cloned().chain(extra) {
        let name = name.as_str();
        for (i, x) in list.iter().enumerate() {
            v.check(x.is_finite(), &format!("{name}[{i}]"), x, "must be finite");
            for y in &list[..i] {
                v.check(
                    (x - y).abs() > 0.1,
                    &format!("{name}[{i}]"),
                    x,
                    "wheelsets must be more than 0.1 m apart",
                );
            }
        }
    }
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
    let half_slab = 0.5 * t.slab_width_m;
    for (i, r) in c.receivers.iter().enumerate() {
        v.check(
            !r.name.is_empty()
                && r
                    .name
                    .chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || "._+-".contains(ch)),
            &format!("receivers[{i}].name"),
            format!("\"{}\"", r.name),
            "must be non-empty ASCII letters, digits and . _ + - (it names the receiver's nodes, e.g. noise@350kmh/<name>)",
        );
        v.check(
            c.receivers[..i].iter().all(|o| o.name != r.name),
            &format!("receivers[{i}].name"),
            format!("\"{}\"", r.name),
            "receiver names must be unique",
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

/// `[contact]` (Eq. 9) and `[air]`.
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
    v.positive("air.density_kg_per_m3", c.air.density_kg_per_m3);
    v.positive("air.sound_speed_m_per_s", c.air.sound_speed_m_per_s);
}

/// `[radiation]` (stage 5).
fn check_radiation(v: &mut Validator<'_>, c: &StudyConfig) {
    let s = &c.study;
    let r = &c.radiation;
    v.check(
        r.panel_size_m.is_finite() && r.panel_size_m >= 5e-4 && r.panel_size_m <= 0.02,
        "radiation.panel_size_m",
        r.panel_size_m,
        "must lie in [0.0005, 0.02] m (4 mm gives 0.06 dB at 2 kHz; keep below a tenth of the shortest wavelength)",
    );
    if c.air.sound_speed_m_per_s > 0.0 && r.panel_size_m > 0.0 {
        let lambda = c.air.sound_speed_m_per_s
            / rnpipe_numerics::bands::upper_edge_base2(s.frequency_max_hz);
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
            && r.receiver_step_per_m > 0.0
            && r.receiver_step_per_m <= r.boundary_step_per_m,
        "radiation.receiver_step_per_m",
        r.receiver_step_per_m,
        "must be positive and at most radiation.boundary_step_per_m",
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

/// `[wheel_radiation]` (stage 4).
fn check_wheel_radiation(v: &mut Validator<'_>, c: &StudyConfig) {
    let w = &c.wheel_radiation;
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
        w.max_panel_m.is_finite() && w.max_panel_m > 0.0 && w.max_panel_m <= 0.2,
        "wheel_radiation.max_panel_m",
        w.max_panel_m,
        "must lie in (0, 0.2] m",
    );
    v.check(
        (1..=100).contains(&w.chief_points),
        "wheel_radiation.chief_points",
        w.chief_points,
        "must be an integer in [1, 100]",
    );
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
        n.beta_step_per_m.is_finite() && n.beta_step_per_m > 0.0 && n.beta_step_per_m <= 0.1,
        "noise.beta_step_per_m",
        n.beta_step_per_m,
        "must lie in (0, 0.1] rad/m (the rail's resonances in beta are about 0.1 rad/m wide)",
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
    v.check(
        c.train.group_positions_m.len() >= 2,
        "train.group_positions_m",
        format!("{:?}", c.train.group_positions_m),
        "needs at least two wheelsets (the group's extent sets its passing time)",
    );
}

/// The roughness data cover every wavelength V/f met in [f_min, f_max] at every speed.
fn check_roughness_cover(v: &mut Validator<'_>, c: &StudyConfig, roughness_range: (f64, f64)) {
    let s = &c.study;
    let (lmin, lmax) = roughness_range;
    for sp in &s.speeds_kmh {
        let v_ms = sp / 3.6;
        if v_ms > 0.0 && s.frequency_max_hz > 0.0 {
            v.check(
                v_ms / s.frequency_max_hz >= lmin * (1.0 - 1e-9),
                "study.frequency_max_hz",
                s.frequency_max_hz,
                &format!("is above the roughness data at {sp} km/h: needs wavelength {:.4} m, the data start at {lmin} m (allowed f_max ≤ {:.0} Hz)", v_ms / s.frequency_max_hz, v_ms / lmin),
            );
            v.check(
                v_ms / s.frequency_min_hz <= lmax * (1.0 + 1e-9),
                "study.frequency_min_hz",
                s.frequency_min_hz,
                &format!("is below the roughness data at {sp} km/h: needs wavelength {:.2} m, the data end at {lmax} m", v_ms / s.frequency_min_hz),
            );
        }
    }
}
/// The checks that need the rail's height `rail_height_m` (of `[radiation] rail_outline`, known
/// once the outline is read, so after [`validate`]): every receiver above the ground, and the
/// evanescent range enough for the nearest one.
pub fn validate_receivers(
    c: &StudyConfig,
    layered: &Layered,
    rail_height_m: f64,
) -> Result<(), ConfigErrors> {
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
            && r.evanescent_kappa_max_per_m * nearest >= 20.0,
        "radiation.evanescent_kappa_max_per_m",
        r.evanescent_kappa_max_per_m,
        &format!("must be at least 20/r for the nearest receiver (r = {nearest:.2} m from the rail: ≥ {:.2} rad/m), so that the waves left out decay below e^-20", 20.0 / nearest),
    );
    v.finish()
}
