//! `[track]` and `[track.numerics]` of `pipeline.toml` (stage 2, Table 1): the schema and its checks.

pub use rnpipe_track::folded::MovingLoadIntegral;
pub use rnpipe_track::periodic::Foundation;
use serde::{Deserialize, Serialize};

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
    /// `track.receptance` integrates a load frequency where sixth-order interpolation in Ω from
    /// its neighbours would miss this, relative to the largest coefficient, and interpolates
    /// it elsewhere; 0 integrates every one.
    #[serde(default = "default_load_frequency_tolerance")]
    pub load_frequency_tolerance: f64,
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

fn default_load_frequency_tolerance() -> f64 {
    1e-4
}

/// The plausible ranges of `[track]`'s physical parameters, with Table 1's values as typical.
#[rustfmt::skip]
pub(super) fn physical_ranges(t: &TrackConfig) -> [crate::config::PhysicalRange; 15] {
    [
        ("track.rail_youngs_modulus_pa", t.rail_youngs_modulus_pa, 1e10, 1e12, "steel: 2.1e11 Pa"),
        ("track.rail_density_kg_per_m3", t.rail_density_kg_per_m3, 1e3, 2e4, "steel: 7850 kg/m³"),
        ("track.rail_area_m2", t.rail_area_m2, 1e-4, 0.05, "60 kg/m rail: 7.69e-3 m²"),
        ("track.rail_second_moment_m4", t.rail_second_moment_m4, 1e-7, 1e-3, "60 kg/m rail: 3.06e-5 m⁴"),
        ("track.rail_shear_coefficient", t.rail_shear_coefficient, 0.05, 1.0, "about 0.4 for a rail"),
        ("track.rail_centre_distance_m", t.rail_centre_distance_m, 0.5, 3.0, "standard gauge: 1.5 m"),
        ("track.pad_stiffness_n_per_m", t.pad_stiffness_n_per_m, 1e5, 1e11, "1e7 to 1e9 N/m"),
        ("track.fastener_spacing_m", t.fastener_spacing_m, 0.1, 3.0, "0.6 to 0.65 m"),
        ("track.bay_length_m", t.bay_length_m, 0.1, 100.0, "one slab: 6.5 m"),
        ("track.slab_length_m", t.slab_length_m, 0.1, 100.0, "CRTS II: 6.45 m"),
        ("track.slab_width_m", t.slab_width_m, 0.1, 10.0, "CRTS II: 2.55 m"),
        ("track.slab_thickness_m", t.slab_thickness_m, 0.01, 2.0, "CRTS II: 0.2 m"),
        ("track.slab_youngs_modulus_pa", t.slab_youngs_modulus_pa, 1e8, 1e12, "concrete: 3.45e10 Pa"),
        ("track.slab_density_kg_per_m3", t.slab_density_kg_per_m3, 500.0, 1e4, "concrete: 2500 kg/m³"),
        ("track.ca_stiffness_n_per_m3", t.ca_stiffness_n_per_m3, 1e5, 1e13, "CA mortar: 6.67e9 N/m³"),
    ]
}
