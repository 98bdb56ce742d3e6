//! `[wheelset]` of `pipeline.toml` (stage 1, Section III.A): the schema and its checks.

use serde::{Deserialize, Serialize};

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

/// The plausible ranges of `[wheelset]`'s physical parameters, with Section III.A's as typical.
#[rustfmt::skip]
pub(super) fn physical_ranges(w: &WheelsetConfig) -> [crate::config::PhysicalRange; 4] {
    [
        ("wheelset.running_radius_m", w.running_radius_m, 0.1, 1.0, "0.43 m for a high-speed wheel"),
        ("wheelset.static_wheel_load_n", w.static_wheel_load_n, 1e3, 1e6, "a 16 t axle: 78.4 kN per wheel"),
        ("wheelset.youngs_modulus_pa", w.youngs_modulus_pa, 1e10, 1e12, "steel: 2.1e11 Pa"),
        ("wheelset.density_kg_per_m3", w.density_kg_per_m3, 1e3, 2e4, "steel: 7850 kg/m³"),
    ]
}
