//! Stage 5 nodes: the physics of `rnpipe-radiation` bound to the runner. None depends on the
//! train speed: they are the transfer-function library that every speed reuses.
//!
//! - `track.rail_boundary`: boundary solutions of the two rails over the slab on a κ grid
//!   (the only parameter of the 2.5D problem, `κ² = β² − k₀²`), both parities, and the radiation
//!   ratio of one rail at β = 0. The expensive part; independent of the receivers.
//! - `track.rstf`: the rail sound transfer functions at the receivers, `RSTF = iωρ₀ Z(κ)`,
//!   tabulated on a finer κ grid from the boundary solutions (field evaluation only): a new
//!   receiver costs seconds.
//! - `track.sstf`: the slab sound transfer functions of Eq. 22 at the receivers, per lateral
//!   function `Φ_j`, on the same kind of table.
//! - `track.power_gram`: the power form `M(γ)` of a travelling wave of the rails and the slab
//!   (their far fields integrated over the half circle), on a γ grid: the track's sound power.

use crate::runner::{Ctx, StageError, TypedStage};
use crate::store::{Artifact, Payload};
use crate::study::receivers::ReceiverPoint;
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use rnpipe_radiation::rail::{RailBoundary, RailLibrary, RailPair};
use rnpipe_radiation::rayleigh::{net_strengths, strip_integrals};
use rnpipe_radiation::track_power::{PowerGram, Strip};
use rnpipe_radiation::transfer::{KappaGrid, KappaTable};
use serde::{Deserialize, Serialize};

/// Node id of the rail boundary solutions.
pub const RAIL_BOUNDARY: &str = "track.rail_boundary";
/// Node id of the rail sound transfer functions.
pub const RSTF: &str = "track.rstf";
/// Node id of the slab sound transfer functions.
pub const SSTF: &str = "track.sstf";

/// Parameters of `track.rail_boundary`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RailBoundaryParams {
    /// Right rail's outline in its own frame (counter-clockwise, foot bottom at z = 0), already
    /// subdivided into panels.
    pub outline: Vec<[f64; 2]>,
    /// Lateral position of the right rail (m).
    pub rail_y_m: f64,
    /// Height of the foot above the slab surface (m).
    pub foot_height_m: f64,
    /// Rigid slab surface (image sources) or free field.
    pub ground: bool,
    /// κ grid.
    pub grid: KappaGrid,
}

/// Parameters of `track.rstf`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RstfParams {
    /// Receivers.
    pub receivers: Vec<ReceiverPoint>,
    /// Step of the receiver tables (rad/m).
    pub step_per_m: f64,
}

/// Parameters of `track.sstf`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SstfParams {
    /// Receivers.
    pub receivers: Vec<ReceiverPoint>,
    /// Slab width b_s (m).
    pub slab_width_m: f64,
    /// Number of lateral functions Φ_j (the slab's Ritz order across).
    pub functions: usize,
    /// Table grid.
    pub grid: KappaGrid,
}

/// Read the rail library of a `track.rail_boundary` artifact.
pub fn read_library(a: &Artifact) -> Result<RailLibrary, StageError> {
    let rails: RailPair = a.payload.bincode("rails").map_err(StageError::invalid)?;
    let grid: KappaGrid = a.payload.bincode("grid").map_err(StageError::invalid)?;
    let (shape, even) = a.payload.c128s("even").map_err(StageError::invalid)?;
    let (_, odd) = a.payload.c128s("odd").map_err(StageError::invalid)?;
    let np = rails.panels.len();
    if shape != [grid.len(), np] {
        return Err(StageError::invalid(format!(
            "boundary solutions of shape {shape:?}, expected [{}, {np}]",
            grid.len()
        )));
    }
    let boundaries = (0..grid.len())
        .map(|i| RailBoundary {
            even: even[i * np..(i + 1) * np].to_vec(),
            odd: odd[i * np..(i + 1) * np].to_vec(),
        })
        .collect();
    Ok(RailLibrary {
        rails,
        grid,
        boundaries,
    })
}

/// `track.rail_boundary`.
pub struct RailBoundaryStage;

impl TypedStage for RailBoundaryStage {
    type Params = RailBoundaryParams;
    fn name(&self) -> &str {
        RAIL_BOUNDARY
    }
    fn version(&self) -> u32 {
        // 2: K₀, K₁ from rnpipe_numerics::bessel_k (within 1e-14 of the Amos values);
        // 3: K₀, K₁ on the real and imaginary axes by real-argument methods (1e-15);
        // 4: K₀, K₁ on the radiating branch (y ≥ 2) from a tabulated smooth factor times e^{−iy} (1e-15).
        4
    }
    fn run(&self, ctx: &Ctx<'_>, p: RailBoundaryParams) -> Result<Payload, StageError> {
        let rails = RailPair::new(&p.outline, p.rail_y_m, p.foot_height_m, p.ground);
        let kappas = p.grid.kappas();
        ctx.progress.set_total(kappas.len() as u64);
        // One κ at a time (each solve is parallel inside), in grid order: deterministic.
        let lib = RailLibrary::solve(rails, p.grid, || ctx.progress.inc(1));
        let (rails, boundaries) = (&lib.rails, &lib.boundaries);
        let np = rails.panels.len();
        let flat = |f: fn(&RailBoundary) -> &Vec<C64>| -> Vec<C64> {
            boundaries
                .iter()
                .flat_map(|b| f(b).iter().copied())
                .collect()
        };
        let mut out = Payload::new();
        out.push_bincode("rails", rails);
        out.push_bincode("grid", &p.grid);
        out.push_c128("kappa_per_m", &["kappa"], &[kappas.len()], "rad/m", &kappas);
        let axes = ["kappa", "panel"];
        let shape = [kappas.len(), np];
        out.push_c128("even", &axes, &shape, "m", &flat(|b| &b.even));
        out.push_c128("odd", &axes, &shape, "m", &flat(|b| &b.odd));
        // Radiation ratio of rail 0 at β = 0 (κ = ik₀) on the radiating branch.
        let gammas: Vec<f64> = kappas[1..=p.grid.radiating].iter().map(|k| k.im).collect();
        let sigma: Vec<f64> = gammas
            .iter()
            .zip(&boundaries[1..=p.grid.radiating])
            .map(|(g, b)| rails.radiation_ratio(*g, b))
            .collect();
        out.push_f64("k0_per_m", &["k0"], &[gammas.len()], "rad/m", &gammas);
        out.push_f64("radiation_ratio", &["k0"], &[sigma.len()], "1", &sigma);
        Ok(out)
    }
}

/// Tables of one node: `[receiver][function]` over one grid.
pub struct Tables {
    /// Receivers.
    pub receivers: Vec<ReceiverPoint>,
    /// `tables[r][j]`.
    pub tables: Vec<Vec<KappaTable>>,
}

impl Tables {
    /// Read `track.rstf` or `track.sstf`.
    pub fn read(a: &Artifact) -> Result<Tables, StageError> {
        let receivers: Vec<ReceiverPoint> = a
            .payload
            .bincode("receivers")
            .map_err(StageError::invalid)?;
        let grid: KappaGrid = a.payload.bincode("grid").map_err(StageError::invalid)?;
        let (_, monopole) = a.payload.f64s("monopole").map_err(StageError::invalid)?;
        let (shape, values) = a.payload.c128s("values").map_err(StageError::invalid)?;
        if shape.len() != 3 || shape[0] != receivers.len() || shape[2] != grid.len() {
            return Err(StageError::invalid(format!("tables of shape {shape:?}")));
        }
        let nf = shape[1];
        let n = grid.len();
        let tables = receivers
            .iter()
            .enumerate()
            .map(|(r, rec)| {
                (0..nf)
                    .map(|j| KappaTable {
                        grid,
                        r_ref: rec.r_ref(),
                        monopole: monopole[j],
                        values: values[(r * nf + j) * n..(r * nf + j + 1) * n].to_vec(),
                    })
                    .collect()
            })
            .collect();
        Ok(Tables { receivers, tables })
    }

    fn write(&self, grid: &KappaGrid, monopole: &[f64]) -> Result<Payload, StageError> {
        let mut out = Payload::new();
        out.push_bincode("receivers", &self.receivers);
        out.push_bincode("grid", grid);
        let nf = monopole.len();
        out.push_f64("monopole", &["function"], &[nf], "m", monopole);
        let values: Vec<C64> = self
            .tables
            .iter()
            .flat_map(|r| r.iter().flat_map(|t| t.values.iter().copied()))
            .collect();
        out.push_c128(
            "values",
            &["receiver", "function", "kappa"],
            &[self.receivers.len(), nf, grid.len()],
            "m",
            &values,
        );
        Ok(out)
    }
}

/// `track.rstf`.
pub struct RstfStage;

impl TypedStage for RstfStage {
    type Params = RstfParams;
    fn name(&self) -> &str {
        RSTF
    }
    fn version(&self) -> u32 {
        // 2: K₀, K₁ from rnpipe_numerics::bessel_k (within 1e-14 of the Amos values);
        // 3: K₀, K₁ on the real and imaginary axes by real-argument methods (1e-15);
        // 4: K₀, K₁ on the radiating branch (y ≥ 2) from a tabulated smooth factor times e^{−iy} (1e-15).
        4
    }
    fn run(&self, ctx: &Ctx<'_>, p: RstfParams) -> Result<Payload, StageError> {
        let lib = read_library(ctx.input(RAIL_BOUNDARY)?)?;
        let grid = lib.receiver_grid(p.step_per_m);
        ctx.progress.set_total(grid.len() as u64);
        let points: Vec<[f64; 2]> = p.receivers.iter().map(|r| [r.y_m, r.z_m]).collect();
        let tables = lib
            .receiver_tables(&points, p.step_per_m, || ctx.progress.inc(1))
            .into_iter()
            .map(|t| t.to_vec())
            .collect();
        Tables {
            receivers: p.receivers.clone(),
            tables,
        }
        .write(&grid, &[0.0, 0.0])
    }
}

/// `track.sstf`.
pub struct SstfStage;

impl TypedStage for SstfStage {
    type Params = SstfParams;
    fn name(&self) -> &str {
        SSTF
    }
    fn version(&self) -> u32 {
        // 2: K₀, K₁ from rnpipe_numerics::bessel_k (within 1e-14 of the Amos values);
        // 3: K₀, K₁ on the real and imaginary axes by real-argument methods (1e-15);
        // 4: K₀, K₁ on the radiating branch (y ≥ 2) from a tabulated smooth factor times e^{−iy} (1e-15).
        4
    }
    fn run(&self, ctx: &Ctx<'_>, p: SstfParams) -> Result<Payload, StageError> {
        let kappas = p.grid.kappas();
        ctx.progress.set_total(kappas.len() as u64);
        let z: Vec<Vec<Vec<C64>>> = kappas
            .par_iter()
            .map(|k| {
                let row = p
                    .receivers
                    .iter()
                    .map(|r| {
                        strip_integrals(*k, p.slab_width_m, p.functions, [r.y_m, r.z_m])
                            .into_iter()
                            .map(|v| v / std::f64::consts::PI)
                            .collect()
                    })
                    .collect();
                ctx.progress.inc(1);
                row
            })
            .collect();
        let monopole = net_strengths(p.slab_width_m, p.functions);
        let tables = p
            .receivers
            .iter()
            .enumerate()
            .map(|(ri, rec)| {
                (0..p.functions)
                    .map(|j| {
                        let s: Vec<C64> = z.iter().map(|row| row[ri][j]).collect();
                        KappaTable::from_samples(p.grid, rec.r_ref(), monopole[j], &s)
                    })
                    .collect()
            })
            .collect();
        Tables {
            receivers: p.receivers.clone(),
            tables,
        }
        .write(&p.grid, &monopole)
    }
}

/// Node id of the track's power form per travelling wave.
pub const POWER_GRAM: &str = "track.power_gram";

/// Parameters of `track.power_gram`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PowerGramParams {
    /// Slab width b_s (m).
    pub slab_width_m: f64,
    /// Number of lateral functions Φ_j (the slab's Ritz order across).
    pub functions: usize,
    /// Step of the γ grid (rad/m).
    pub step_per_m: f64,
    /// The largest γ = √(k₀² − β²) needed: k₀ at the top band's upper edge (rad/m).
    pub gamma_max_per_m: f64,
}

/// Read the power form of a `track.power_gram` artifact.
pub fn read_gram(a: &Artifact) -> Result<PowerGram, StageError> {
    let (_, step) = a.payload.f64s("step_per_m").map_err(StageError::invalid)?;
    let (shape, values) = a.payload.c128s("gram").map_err(StageError::invalid)?;
    let [len, sources, s2] = shape[..] else {
        return Err(StageError::invalid(format!("gram of shape {shape:?}")));
    };
    if sources != s2 || sources < 2 || step.len() != 1 {
        return Err(StageError::invalid(format!("gram of shape {shape:?}")));
    }
    Ok(PowerGram {
        step: step[0],
        len,
        sources,
        values,
    })
}

/// `track.power_gram`: `M(γ)` of `rnpipe_radiation::track_power` on a γ grid, from the rails'
/// boundary solutions and the slab's lateral functions: every wave's radiated power per unit
/// length (the rails', the slab's and their cross terms).
pub struct PowerGramStage;

impl TypedStage for PowerGramStage {
    type Params = PowerGramParams;
    fn name(&self) -> &str {
        POWER_GRAM
    }
    fn version(&self) -> u32 {
        1
    }
    fn run(&self, ctx: &Ctx<'_>, p: PowerGramParams) -> Result<Payload, StageError> {
        let lib = read_library(ctx.input(RAIL_BOUNDARY)?)?;
        if p.gamma_max_per_m + 2.0 * p.step_per_m > lib.grid.gamma_max() * (1.0 + 1e-12) {
            return Err(StageError::invalid(format!(
                "track.rail_boundary reaches γ = {} rad/m, the power form needs {}",
                lib.grid.gamma_max(),
                p.gamma_max_per_m + 2.0 * p.step_per_m
            )));
        }
        let strip = Strip {
            width: p.slab_width_m,
            functions: p.functions,
        };
        ctx.progress.set_total(1);
        let gram = PowerGram::new(&lib, &strip, p.step_per_m, p.gamma_max_per_m);
        ctx.progress.inc(1);
        if gram.values.iter().any(|v| !v.is_finite()) {
            return Err(StageError::invalid("the power form is not finite"));
        }
        let mut out = Payload::new();
        out.push_f64("step_per_m", &["scalar"], &[1], "rad/m", &[gram.step]);
        out.push_c128(
            "gram",
            &["gamma", "source", "source"],
            &[gram.len, gram.sources, gram.sources],
            "1",
            &gram.values,
        );
        Ok(out)
    }
}
