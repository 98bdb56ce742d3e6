//! `[noise]` and `[[receivers]]` of `pipeline.toml` (stage 6, Section II.F): the schema and its checks.

pub use rnpipe_noise::track_field::RailSide;
use serde::{Deserialize, Serialize};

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
    /// `noise.fit` and the report's Table 2 fit `L = a lg V + b` over the study speeds in this
    /// range (km/h): the paper's Table 2 and Fig. 17 use 200–400 km/h (Section III.E.2).
    #[serde(default = "default_fit_range")]
    pub fit_range_kmh: [f64; 2],
    /// The time histories (`noise.history@v`) run from the train's front this many train lengths
    /// before the receiver to its end as many lengths past.
    #[serde(default = "default_history_lengths")]
    pub history_train_lengths: f64,
    /// Largest time step of the histories (s): at most 10 ms, for the F time weighting (125 ms).
    #[serde(default = "default_history_step")]
    pub history_step_s: f64,
    /// The point source each wheel is heard as (Section II.D).
    #[serde(default)]
    pub wheel_source: WheelSource,
    /// `noise.wheel_transfer` integrates a force harmonic's band energies where sixth-order
    /// interpolation from the neighbouring harmonics would miss this in some band (relative to
    /// that band's energy), and interpolates them elsewhere; 0 integrates every harmonic.
    #[serde(default = "default_harmonic_tolerance")]
    pub harmonic_tolerance: f64,
}

/// `noise.wheel_source`: the point source a wheel is heard as.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WheelSource {
    /// A monopole at the wheel centre radiating the wheel's whole power (the paper's choice,
    /// Eqs. 11 and 19).
    #[default]
    Monopole,
    /// TWINS's split: the power of the axial-type modes (`wheel.power`'s `power_by_type_w`)
    /// from a dipole along the axle, the rest from the monopole, added in energy. The paper
    /// names it and keeps the monopole "for simplicity".
    MonopoleDipole,
}

impl WheelSource {
    /// The paper's monopole (node parameters leave it out, so their keys stay).
    pub fn is_monopole(&self) -> bool {
        *self == WheelSource::Monopole
    }

    /// The wheel's power `total` split as this source radiates it: (monopole, axle dipole),
    /// `axial` giving the axial-type modes' part (read only for the dipole, clamped to the
    /// total).
    pub fn split(self, total: f64, axial: impl FnOnce() -> f64) -> (f64, f64) {
        match self {
            WheelSource::Monopole => (total, 0.0),
            WheelSource::MonopoleDipole => {
                let a = axial().clamp(0.0, total.max(0.0));
                (total - a, a)
            }
        }
    }
}

fn default_history_lengths() -> f64 {
    3.0
}

fn default_history_step() -> f64 {
    0.01
}

fn default_harmonic_tolerance() -> f64 {
    1e-4
}

fn default_fit_range() -> [f64; 2] {
    [200.0, 400.0]
}
