//! `[wheelset]` of `pipeline.toml` (stage 1, Section III.A): the schema and its checks.

use crate::config::Validator;
use crate::study::config::StudyConfig;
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
fn physical_ranges(w: &WheelsetConfig) -> [crate::config::PhysicalRange; 5] {
    [
        ("wheelset.running_radius_m", w.running_radius_m, 0.1, 1.0, "0.43 m for a high-speed wheel"),
        ("wheelset.contact_spacing_m", w.contact_spacing_m, 0.5, 3.0, "standard gauge: 1.5 m"),
        ("wheelset.static_wheel_load_n", w.static_wheel_load_n, 1e3, 1e6, "a 16 t axle: 78.4 kN per wheel"),
        ("wheelset.youngs_modulus_pa", w.youngs_modulus_pa, 1e10, 1e12, "steel: 2.1e11 Pa"),
        ("wheelset.density_kg_per_m3", w.density_kg_per_m3, 1e3, 2e4, "steel: 7850 kg/m³"),
    ]
}

/// `[wheelset]` (Section III.A; stage 1).
pub(crate) fn check_wheelset(v: &mut Validator<'_>, c: &StudyConfig) {
    let w = &c.wheelset;
    for (f, x, lo, hi, typical) in physical_ranges(w) {
        v.plausible(f, x, lo, hi, typical);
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
