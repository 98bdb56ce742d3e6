//! Stage 1 nodes: the physics of `rnpipe-wheelset` bound to the runner.
//!
//! - `wheelset.model` (speed-independent): the mesh and the modally reduced FE model of every
//!   circumferential order (non-rotating modes, projected Coriolis, centrifugal and pre-stress
//!   matrices, residual flexibility, boundary mode shapes). Everything that depends on the speed
//!   is a cheap function of it, so this is what a new speed reuses.
//! - `wheelset.receptance@<v>kmh`: `α11`, `α21` (m/N) at the contacts in the contact-fixed
//!   frame on a log frequency grid, the wheelset spinning at `Ω = V/R` (0 km/h: not rotating).

use crate::runner::{Ctx, StageError, TypedStage};
use crate::store::Payload;
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use rnpipe_numerics::grid::log_grid;
use rnpipe_wheelset::axisym::Material;
use rnpipe_wheelset::geometry::WheelsetShape;
use rnpipe_wheelset::mesh::Mesh;
use rnpipe_wheelset::model::{build_with_progress, Body, Reduction, WheelsetModel};
use rnpipe_wheelset::spinning::SpinningWheelset;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Node id of the reduced model.
pub const MODEL: &str = "wheelset.model";

/// Where the cross-section comes from.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Section {
    /// The default wheelset, meshed with this element size (m).
    Default {
        /// Dimensions.
        shape: WheelsetShape,
        /// Element size (m).
        size_m: f64,
    },
    /// A user's mesh (already validated at load), contacts named by node groups.
    Mesh(Mesh),
}

/// Parameters of `wheelset.model`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ModelParams {
    /// Cross-section.
    pub section: Section,
    /// Material.
    pub material: Material,
    /// Modal reduction.
    pub reduction: Reduction,
}

/// Parameters of `wheelset.receptance@v`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ReceptanceParams {
    /// Train speed (m/s).
    pub speed_m_per_s: f64,
    /// Running radius R (m): Ω = V/R.
    pub running_radius_m: f64,
    /// Frequency range (Hz).
    pub f_min_hz: f64,
    /// Upper frequency (Hz).
    pub f_max_hz: f64,
    /// Number of log-spaced points.
    pub points: usize,
}

/// The body of the FE model: mesh and contact nodes (`contact_right`, then `contact_left` if
/// present).
pub fn body(section: &Section, material: Material) -> Result<Body, String> {
    let mesh = match section {
        Section::Default { shape, size_m } => shape.mesh(*size_m).map_err(|e| e.to_string())?,
        Section::Mesh(m) => m.clone(),
    };
    let mut contacts = vec![];
    for name in ["contact_right", "contact_left"] {
        if let Some(g) = mesh.groups.get(name) {
            if g.len() != 1 {
                return Err(format!(
                    "node group {name} must hold exactly one node, it has {}",
                    g.len()
                ));
            }
            contacts.push(g[0]);
        } else if name == "contact_right" {
            return Err("the mesh has no node group contact_right".into());
        }
    }
    Ok(Body {
        mesh,
        material,
        contacts,
        clamped: vec![],
    })
}

/// `wheelset.model`.
pub struct ModelStage;
impl TypedStage for ModelStage {
    type Params = ModelParams;
    fn name(&self) -> &str {
        MODEL
    }
    fn version(&self) -> u32 {
        2
    }
    fn run(&self, ctx: &Ctx<'_>, p: ModelParams) -> Result<Payload, StageError> {
        let b = body(&p.section, p.material).map_err(StageError::Invalid)?;
        // The order count is known only at the end with max_order = auto: count orders.
        let guess = match p.reduction.max_order {
            rnpipe_wheelset::model::MaxOrder::Fixed(n) => n as u64 + 1,
            rnpipe_wheelset::model::MaxOrder::Auto { .. } => 12,
        };
        ctx.progress.set_total(guess);
        let model = build_with_progress(&b, &p.reduction, &|| ctx.progress.inc(1))
            .map_err(|e| StageError::Invalid(e.to_string()))?;
        let mut out = Payload::new();
        let mut orders = vec![];
        let mut freqs = vec![];
        for o in &model.orders {
            for l in &o.lambda {
                orders.push(o.order as f64);
                freqs.push(l.sqrt() / (2.0 * PI));
            }
        }
        out.push_f64("mode_order", &["mode"], &[orders.len()], "1", &orders);
        out.push_f64(
            "natural_frequency_hz",
            &["mode"],
            &[freqs.len()],
            "Hz",
            &freqs,
        );
        out.push_f64("mass_kg", &["scalar"], &[1], "kg", &[model.mass]);
        out.push_bincode("mesh", &b.mesh);
        out.push_bincode("model", &model);
        Ok(out)
    }
}

/// The reduced model from the `wheelset.model` input of a node.
pub fn input_model(ctx: &Ctx<'_>) -> Result<WheelsetModel, StageError> {
    ctx.input(MODEL)?
        .payload
        .bincode("model")
        .map_err(|e| StageError::Invalid(e.to_string()))
}

/// `α11, α21` at each frequency (Hz) of the wheelset at its spin; `α21 = 0` for a single
/// contact.
pub fn receptances(
    wheelset: &SpinningWheelset<'_>,
    freqs: &[f64],
) -> Result<Vec<(C64, C64)>, StageError> {
    freqs
        .par_iter()
        .map(|f| {
            let a = wheelset
                .receptance(2.0 * PI * f)
                .map_err(|e| StageError::Failed(format!("{e} at {f} Hz")))?;
            let a21 = if a.nrows() > 1 {
                a[(1, 0)]
            } else {
                C64::new(0.0, 0.0)
            };
            Ok((a[(0, 0)], a21))
        })
        .collect()
}

/// `wheelset.receptance@v`.
pub struct ReceptanceStage;
impl TypedStage for ReceptanceStage {
    type Params = ReceptanceParams;
    fn name(&self) -> &str {
        "wheelset.receptance"
    }
    fn version(&self) -> u32 {
        // 2: each order solved from its eigenvectors or Schur form at the spin (within 1e-9).
        2
    }
    fn run(&self, ctx: &Ctx<'_>, p: ReceptanceParams) -> Result<Payload, StageError> {
        let model = input_model(ctx)?;
        let freqs = log_grid(p.f_min_hz, p.f_max_hz, p.points);
        let spin = p.speed_m_per_s / p.running_radius_m;
        ctx.progress.set_total(freqs.len() as u64);
        let wheelset = SpinningWheelset::new(&model, spin);
        let chunks: Vec<Vec<(C64, C64)>> = freqs
            .chunks(64)
            .map(|c| {
                let r = receptances(&wheelset, c);
                ctx.progress.inc(c.len() as u64);
                r
            })
            .collect::<Result<_, _>>()?;
        let all: Vec<(C64, C64)> = chunks.into_iter().flatten().collect();
        let mut out = Payload::new();
        out.push_f64("frequency_hz", &["frequency"], &[freqs.len()], "Hz", &freqs);
        let a11: Vec<C64> = all.iter().map(|x| x.0).collect();
        let a21: Vec<C64> = all.iter().map(|x| x.1).collect();
        out.push_c128("a11", &["frequency"], &[freqs.len()], "m/N", &a11);
        out.push_c128("a21", &["frequency"], &[freqs.len()], "m/N", &a21);
        Ok(out)
    }
}
