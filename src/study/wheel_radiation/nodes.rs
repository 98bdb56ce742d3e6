//! Stage 4 nodes: wheel radiation (Section II.D) bound to the runner.
//!
//! - `wheel.radiation` (speed-independent, input `wheelset.model`): the modal radiation matrices
//!   `R_n(f)` of every circumferential order on a log frequency grid, by the axisymmetric BEM on
//!   the wheelset's surface (bore closed), and the modal velocity Gram matrices `S_n` for the
//!   radiation efficiency. The expensive part.
//! - `wheel.power@<v>kmh` (inputs `wheel.radiation`, `wheelset.model`): the sound power of one
//!   wheel per unit contact force, symmetric and antisymmetric, order by order and in total, on
//!   the receptance grid: `W = ½ Σ_n ν_n^H R_|n| ν_n`, ν_n = iω q_n(ω − nΩ) the modal
//!   velocities of order n in the contact-fixed frame (half the wheelset's power: the two wheels
//!   radiate equally by symmetry for both loading cases), with the radiation efficiency; and
//!   the same power by the per-mode efficiency model ([`efficiency_model`]), for comparison or,
//!   with `wheel_radiation.model = "efficiency"`, instead of the BEM.

use crate::runner::{Ctx, StageError, TypedStage};
use crate::store::Payload;
pub use crate::study::config::WheelRadiationModel;
use crate::study::wheelset::nodes::{input_model, MODEL};
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use rnpipe_radiation::modal_power::{gram_form, radiated_form, FormScratch, SplitMatrix};
use rnpipe_radiation::wheel::{chief_rings, modal_radiation, surface, velocity_gram, WheelSurface};
use rnpipe_wheelset::mesh::Mesh;
use rnpipe_wheelset::model::{ModelError, WheelsetModel};
use rnpipe_wheelset::spinning::SpinningWheelset;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Node id of the radiation matrices.
pub const RADIATION: &str = "wheel.radiation";

/// Parameters of `wheel.radiation`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RadiationParams {
    /// BEM frequencies (Hz).
    pub frequencies_hz: Vec<f64>,
    /// Panels per acoustic wavelength.
    pub panels_per_wavelength: f64,
    /// Longest panel (m).
    pub max_panel_m: f64,
    /// Close a hollow axle's bore.
    pub close_bore: bool,
    /// CHIEF rings inside the steel.
    pub chief_points: usize,
    /// Air density (kg/m³).
    pub rho0: f64,
    /// Sound speed (m/s).
    pub c0: f64,
}

/// Parameters of `wheel.power@v`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PowerParams {
    /// Train speed (m/s).
    pub speed_m_per_s: f64,
    /// Running radius (m).
    pub running_radius_m: f64,
    /// The force harmonics' spacing f₀ = c/NL (Hz): the power is computed at exactly the
    /// harmonics `k f₀`, k = 1..=harmonics, where `noise@v` uses it (the wheel's resonances are
    /// narrower than any practical grid, η f ≈ 0.6 Hz at 800 Hz, so a power interpolated from
    /// another grid would misplace their peaks against the forces' dips).
    pub harmonic_spacing_hz: f64,
    /// The number of harmonics (the highest force harmonic of `forces@v`).
    pub harmonics: usize,
    /// Height of the wheel centre above the rigid ground for the monopole-image correction
    /// `1 + sin(2kh)/2kh`, or none (free field, the paper's choice above 150 Hz).
    pub ground_height_m: Option<f64>,
    /// Air density (kg/m³).
    pub rho0: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// `"bem"` (the modal radiation matrices of `wheel.radiation`) or `"efficiency"` (the
    /// per-mode radiation-efficiency model alone; no BEM).
    pub model: WheelRadiationModel,
    /// The acoustic surface's parameters (for the velocity integrals of the efficiency model).
    pub surface: RadiationParams,
}

/// Radiation efficiency of one mode in the efficiency model (the kind TWINS uses): a mode of
/// order n radiates like a multipole whose low-frequency power rises as `(kR)^p` and tends to 1
/// above the corner `k_c R = n + 1`, R the wheel radius: `σ = 1/(1 + (k_c/k)^p)` with
/// `p = 2n + 4` for axial-type modes (the wheel as an unbaffled disc: a dipole for n = 0) and
/// `p = 2n + 2` for radial and circumferential types (the rim: a monopole-like breathing for
/// n = 0). The type is the larger kinetic-energy fraction. Cross-modal coupling is neglected.
/// This is a fast approximation for sweeps; `wheel_radiation` plots it against the BEM.
pub fn efficiency_model(n: usize, fractions: [f64; 3], k: f64, radius: f64) -> f64 {
    let p = if is_axial(fractions) {
        2 * n + 4
    } else {
        2 * n + 2
    } as i32;
    let kc = (n as f64 + 1.0) / radius;
    1.0 / (1.0 + (kc / k).powi(p))
}

/// Boundary rows (model order), their (r, y), and the mesh's boundary edges in rows.
fn boundary(model: &WheelsetModel, mesh: &Mesh) -> (Vec<[f64; 2]>, Vec<[usize; 3]>) {
    let row: std::collections::HashMap<usize, usize> = model
        .boundary
        .iter()
        .enumerate()
        .map(|(i, b)| (b.node, i))
        .collect();
    let pts = model.boundary.iter().map(|b| [b.r, b.y]).collect();
    let edges = mesh
        .boundary_edges()
        .iter()
        .filter_map(|e| Some([*row.get(&e[0])?, *row.get(&e[1])?, *row.get(&e[2])?]))
        .collect();
    (pts, edges)
}

/// Modal displacement components (u_r, u_y) at the boundary rows per order, row-major
/// `2·rows × M_n`.
pub fn modes(model: &WheelsetModel) -> Vec<(usize, Vec<f64>)> {
    model
        .orders
        .iter()
        .map(|o| {
            let b = &o.boundary_disp;
            let (rows, m) = (b.nrows(), b.ncols());
            let mut v = vec![0.0; rows * m];
            for r in 0..rows {
                for j in 0..m {
                    v[r * m + j] = b[(r, j)];
                }
            }
            (m, v)
        })
        .collect()
}

/// Candidate CHIEF rings: the centroids of the section's elements (inside the steel), off the
/// axis, in the mesh's order.
pub fn chief_candidates(mesh: &Mesh) -> Vec<[f64; 2]> {
    mesh.elements
        .iter()
        .map(|el| {
            let c = el.kind.corners();
            let mut p = [0.0, 0.0];
            for &k in &el.nodes[..c] {
                p[0] += mesh.nodes[k][0] / c as f64;
                p[1] += mesh.nodes[k][1] / c as f64;
            }
            p
        })
        .filter(|p| p[0] > 1e-6)
        .collect()
}

/// The CHIEF rings of the surface `s` at frequency f ([`chief_rings`]): `chief_points` of the
/// candidates at least half the frequency's panel length inside the surface, where the ring
/// integrals' own rule resolves the nearest panel (six pieces of eight Gauss points, each piece
/// three of its lengths or more away).
pub fn chief(
    candidates: &[[f64; 2]],
    s: &WheelSurface,
    p: &RadiationParams,
    f: f64,
) -> Vec<[f64; 2]> {
    chief_rings(
        candidates,
        &s.panels,
        p.chief_points,
        0.5 * panel_length(p, f),
    )
}

/// The acoustic panels' target length at f: `c₀ / (f · panels_per_wavelength)`, at most
/// `max_panel_m`.
fn panel_length(p: &RadiationParams, f: f64) -> f64 {
    (p.c0 / (f * p.panels_per_wavelength)).min(p.max_panel_m)
}

/// The acoustic surface at frequency f.
pub fn surface_at(
    model: &WheelsetModel,
    mesh: &Mesh,
    p: &RadiationParams,
    f: f64,
) -> Result<WheelSurface, StageError> {
    let (pts, edges) = boundary(model, mesh);
    surface(&pts, &edges, panel_length(p, f), p.close_bore).map_err(StageError::invalid)
}

/// `wheel.radiation`.
pub struct RadiationStage;

impl TypedStage for RadiationStage {
    type Params = RadiationParams;
    fn name(&self) -> &str {
        RADIATION
    }
    fn version(&self) -> u32 {
        // 2: cos φ of the ring integrals from sin(φ/2) (rounding-level change);
        // 3: eight φ points at once, SIMD sines (rounding-level change);
        // 4: φ pieces by the phase of e^{−ikR} cos Nφ, the trapezoidal rule where it is cheaper,
        // the far-field kernels by Bessel functions (the high orders' kernels to 3e-10);
        // 5: the kernels' sums over φ in SIMD lanes, added across the lanes once per ring
        // integral, sin(φ/2) of the trapezoidal rule from a table (rounding-level change);
        // 6: panels mirrored in y = 0 and the BEM solved as its even and odd halves, the CHIEF
        // rings with their images;
        // 7: the CHIEF rings at least half a panel inside the surface.
        7
    }
    fn run(&self, ctx: &Ctx<'_>, p: RadiationParams) -> Result<Payload, StageError> {
        let input = ctx.input(MODEL)?;
        let model = input_model(ctx)?;
        let mesh: Mesh = input.payload.bincode("mesh").map_err(StageError::invalid)?;
        let md = modes(&model);
        let candidates = chief_candidates(&mesh);
        let nf = p.frequencies_hz.len();
        ctx.progress.set_total(nf as u64);
        // The frequencies are independent problems: solved side by side (the highest first,
        // the longest), each's own loops sharing the workers; results in frequency order.
        let mut order: Vec<usize> = (0..nf).collect();
        order.sort_by(|a, b| p.frequencies_hz[*b].total_cmp(&p.frequencies_hz[*a]));
        let mut solved: Vec<(usize, usize, Vec<Vec<C64>>)> = order
            .par_iter()
            .map(|&i| {
                let f = p.frequencies_hz[i];
                let s = surface_at(&model, &mesh, &p, f)?;
                let k = 2.0 * PI * f / p.c0;
                let ch = chief(&candidates, &s, &p, f);
                let rf = modal_radiation(&s, &md, k, p.rho0, p.c0, &ch);
                ctx.progress.inc(1);
                Ok((i, s.panels.len(), rf))
            })
            .collect::<Result<_, StageError>>()?;
        solved.sort_by_key(|x| x.0);
        let mut r: Vec<Vec<Vec<C64>>> = vec![vec![]; md.len()];
        let mut panel_counts = vec![];
        for (_, panels, rf) in solved {
            panel_counts.push(panels as f64);
            for (n, m) in rf.into_iter().enumerate() {
                r[n].push(m);
            }
        }
        let top = p.frequencies_hz.iter().copied().fold(0.0, f64::max);
        let s_top = surface_at(&model, &mesh, &p, top)?;
        let gram = velocity_gram(&s_top, &md);
        let mut out = Payload::new();
        out.push_f64(
            "frequency_hz",
            &["frequency"],
            &[nf],
            "Hz",
            &p.frequencies_hz,
        );
        out.push_f64("panels", &["frequency"], &[nf], "1", &panel_counts);
        for (n, (m, _)) in md.iter().enumerate() {
            let flat: Vec<C64> = r[n].iter().flatten().copied().collect();
            out.push_c128(
                &format!("r{n}"),
                &["frequency", "mode", "mode"],
                &[nf, *m, *m],
                "W s2/m2",
                &flat,
            );
            out.push_f64(
                &format!("s{n}"),
                &["mode", "mode"],
                &[*m, *m],
                "m2",
                &gram[n],
            );
        }
        out.push_bincode("surface_top", &s_top);
        Ok(out)
    }
}

/// The radiation matrices read back.
pub struct Radiation {
    /// Frequencies (Hz), ascending.
    pub f: Vec<f64>,
    /// Velocity Gram matrices per order.
    pub s: Vec<Vec<f64>>,
    /// `R_n(f_i)` as `r[n][i]`, by columns with real and imaginary parts apart (for
    /// [`radiated_form`]).
    r: Vec<Vec<SplitMatrix>>,
}

impl Radiation {
    /// The matrices `r[n][i]` (row-major M_n × M_n at `f[i]`) and Gram matrices `s[n]`.
    pub fn new(f: Vec<f64>, r: Vec<Vec<Vec<C64>>>, s: Vec<Vec<f64>>) -> Radiation {
        let r = r
            .iter()
            .map(|by_f| {
                by_f.iter()
                    .map(|a| SplitMatrix::from_row_major(a.len().isqrt(), a))
                    .collect()
            })
            .collect();
        Radiation { f, s, r }
    }

    /// Read from `wheel.radiation`.
    pub fn read(a: &crate::store::Artifact, orders: usize) -> Result<Radiation, StageError> {
        let (_, f) = a
            .payload
            .f64s("frequency_hz")
            .map_err(StageError::invalid)?;
        let mut r: Vec<Vec<Vec<C64>>> = vec![];
        let mut s = vec![];
        for n in 0..orders {
            let (shape, v) = a
                .payload
                .c128s(&format!("r{n}"))
                .map_err(StageError::invalid)?;
            let mm = shape[1] * shape[2];
            r.push(
                (0..shape[0])
                    .map(|i| v[i * mm..(i + 1) * mm].to_vec())
                    .collect(),
            );
            s.push(
                a.payload
                    .f64s(&format!("s{n}"))
                    .map_err(StageError::invalid)?
                    .1,
            );
        }
        Ok(Radiation::new(f, r, s))
    }

    /// `R_n(f)` by linear interpolation in log f (a convex combination: Hermitian and positive
    /// semi-definite like the samples); constant beyond the grid.
    pub fn at(&self, n: usize, f: f64) -> SplitMatrix {
        let (fs, r) = (&self.f, &self.r[n]);
        let last = fs.len() - 1;
        if f <= fs[0] {
            return r[0].clone();
        }
        if f >= fs[last] {
            return r[last].clone();
        }
        let i = fs.partition_point(|x| *x <= f) - 1;
        let t = (f / fs[i]).ln() / (fs[i + 1] / fs[i]).ln();
        let mut out = SplitMatrix::zeros(r[i].m);
        out.lerp(&r[i], &r[i + 1], t);
        out
    }
}

/// One wheel's power per unit force at each frequency: `(total, per signed order, ∫½|v|²dS)`
/// for contact force weights `w` ([1, 1] symmetric, [1, −1] antisymmetric).
pub fn wheel_power(
    model: &WheelsetModel,
    rad: &Radiation,
    f: f64,
    spin: f64,
    w: &[f64],
) -> Result<(f64, Vec<f64>, f64), ModelError> {
    let wheelset = SpinningWheelset::factorising(model, spin);
    let p = powers(&wheelset, Some(rad), &rad.s, f, w, None)?;
    Ok((p.bem.iter().sum(), p.bem, p.v2))
}

/// Powers of one wheel at one frequency.
pub struct Powers {
    /// BEM power per signed order (empty without `rad`).
    pub bem: Vec<f64>,
    /// Efficiency-model power per signed order.
    pub model: Vec<f64>,
    /// `∫ ½|v|² dS` of one wheel.
    pub v2: f64,
    /// The total split by mode type (axial, radial and circumferential), for the monopole +
    /// dipole option of stage 6: each type's own block `ν_T^H R_TT ν_T`, scaled so that the two
    /// parts add up to the total (the cross terms are shared in proportion).
    pub by_type: [f64; 2],
}

fn is_axial(fr: [f64; 3]) -> bool {
    fr[1] >= fr[0] && fr[1] >= fr[2]
}

/// Powers by the BEM matrices (if given) and by the efficiency model (if `air` = (ρ₀, c₀,
/// wheel radius) is given).
pub fn powers(
    wheelset: &SpinningWheelset<'_>,
    rad: Option<&Radiation>,
    gram: &[Vec<f64>],
    f: f64,
    w: &[f64],
    air: Option<(f64, f64, f64)>,
) -> Result<Powers, ModelError> {
    let mut p = powers_of(wheelset, rad, gram, f, &[w], air)?;
    Ok(p.pop().expect("one load case in, one out"))
}

/// [`powers`] for several load cases at one frequency, each order's response factorised once.
pub fn powers_of(
    wheelset: &SpinningWheelset<'_>,
    rad: Option<&Radiation>,
    gram: &[Vec<f64>],
    f: f64,
    loads: &[&[f64]],
    air: Option<(f64, f64, f64)>,
) -> Result<Vec<Powers>, ModelError> {
    let (model, spin) = (wheelset.model(), wheelset.spin());
    let omega = 2.0 * PI * f;
    let nmax = model.max_order() as i32;
    let mut all: Vec<(Powers, [f64; 2])> = loads
        .iter()
        .map(|_| {
            let p = Powers {
                bem: vec![],
                model: vec![],
                v2: 0.0,
                by_type: [0.0; 2],
            };
            (p, [0.0f64; 2])
        })
        .collect();
    let (mut scratch, mut sv) = (FormScratch::default(), Default::default());
    // R_|n|(f), interpolated once for ±n.
    let mut r_of: Vec<Option<SplitMatrix>> = vec![None; nmax as usize + 1];
    for n in -nmax..=nmax {
        let o = n.unsigned_abs() as usize;
        let resps = wheelset.order_responses(n, omega - n as f64 * spin, loads)?;
        let r_bem = rad.map(|rad| &*r_of[o].get_or_insert_with(|| rad.at(o, f)));
        let fr = &model.orders[o].energy_fractions;
        // Class 1: radial and circumferential types; 0: axial.
        let radial: Vec<bool> = fr.iter().map(|f| !is_axial(*f)).collect();
        for (resp, (out, raw)) in resps.iter().zip(all.iter_mut()) {
            let nu: Vec<C64> = resp.q.iter().map(|q| C64::new(0.0, omega) * q).collect();
            let m = nu.len();
            // Half the wheelset: one wheel.
            out.v2 += 0.25 * gram_form(&gram[o], &nu, &mut sv);
            if let Some(r) = &r_bem {
                let form = radiated_form(r, &radial, &nu, &mut scratch);
                out.bem.push(0.5 * form.total);
                raw[0] += 0.5 * form.blocks[0];
                raw[1] += 0.5 * form.blocks[1];
            }
            if let Some((rho0, c0, radius)) = air {
                let k = omega / c0;
                let mode = |a: usize| {
                    efficiency_model(o, fr[a], k, radius)
                        * rho0
                        * c0
                        * 0.25
                        * nu[a].norm_sqr()
                        * gram[o][a * m + a]
                };
                out.model.push((0..m).map(mode).sum());
                if rad.is_none() {
                    for a in 0..m {
                        raw[usize::from(radial[a])] += mode(a);
                    }
                }
            }
        }
    }
    Ok(all
        .into_iter()
        .map(|(mut out, raw)| {
            let total: f64 = if rad.is_some() {
                out.bem.iter().sum()
            } else {
                out.model.iter().sum()
            };
            let sum = raw[0] + raw[1];
            out.by_type = if sum > 0.0 {
                [total * raw[0] / sum, total * raw[1] / sum]
            } else {
                [0.0, total]
            };
            out
        })
        .collect())
}

/// One frequency and loading: total, per signed order, `∫½|v|²dS`, efficiency-model total,
/// (axial, radial) split.
type Row = (f64, Vec<f64>, f64, f64, [f64; 2]);

/// `wheel.power@v`.
pub struct PowerStage;

impl TypedStage for PowerStage {
    type Params = PowerParams;
    fn name(&self) -> &str {
        "wheel.power"
    }
    fn version(&self) -> u32 {
        // 3: at the force harmonics instead of a log grid;
        // 4: each order solved from its eigenvectors or Schur form at the spin (within 1e-9);
        // 5: the Hermitian forms row by row (rounding-level change).
        5
    }
    fn run(&self, ctx: &Ctx<'_>, p: PowerParams) -> Result<Payload, StageError> {
        let model = input_model(ctx)?;
        let no = model.orders.len();
        let rad = if p.model == WheelRadiationModel::Bem {
            Some(Radiation::read(ctx.input(RADIATION)?, no)?)
        } else {
            None
        };
        let gram = match &rad {
            Some(r) => r.s.clone(),
            None => {
                let mesh: Mesh = ctx
                    .input(MODEL)?
                    .payload
                    .bincode("mesh")
                    .map_err(StageError::invalid)?;
                let top = p.surface.frequencies_hz.iter().copied().fold(0.0, f64::max);
                let s = surface_at(&model, &mesh, &p.surface, top)?;
                velocity_gram(&s, &modes(&model))
            }
        };
        let freqs: Vec<f64> = (1..=p.harmonics)
            .map(|k| k as f64 * p.harmonic_spacing_hz)
            .collect();
        let spin = p.speed_m_per_s / p.running_radius_m;
        let weights: [&[f64]; 2] = if model.contacts.len() > 1 {
            [&[1.0, 1.0], &[1.0, -1.0]]
        } else {
            [&[1.0], &[1.0]]
        };
        ctx.progress.set_total(freqs.len() as u64);
        let air = Some((p.rho0, p.c0, p.running_radius_m));
        let wheelset = SpinningWheelset::new(&model, spin);
        // Per frequency and loading: (total, per order, ∫½|v|², efficiency-model total).
        let rows: Vec<[Row; 2]> = freqs
            .par_iter()
            .map(|f| -> Result<[Row; 2], StageError> {
                let g = match p.ground_height_m {
                    Some(h) => {
                        rnpipe_radiation::moving_source::image_power_factor(2.0 * PI * f / p.c0, h)
                    }
                    None => 1.0,
                };
                let both = powers_of(&wheelset, rad.as_ref(), &gram, *f, &weights, air)
                    .map_err(|e| StageError::Failed(format!("{e} at {f} Hz")))?;
                let [sym, anti] = [0, 1].map(|li| -> Result<Row, StageError> {
                    let pw = &both[li];
                    let per = if rad.is_some() { &pw.bem } else { &pw.model };
                    let per: Vec<f64> = per.iter().map(|x| g * x).collect();
                    let mt = g * pw.model.iter().sum::<f64>();
                    let split = [g * pw.by_type[0], g * pw.by_type[1]];
                    Ok((per.iter().sum(), per, pw.v2, mt, split))
                });
                ctx.progress.inc(1);
                Ok([sym?, anti?])
            })
            .collect::<Result<_, _>>()?;
        let nf = freqs.len();
        let nord = 2 * model.max_order() as usize + 1;
        let mut total = vec![0.0; 2 * nf];
        let mut per = vec![0.0; 2 * nord * nf];
        let mut sigma = vec![0.0; 2 * nf];
        let mut v2 = vec![0.0; 2 * nf];
        let mut eff = vec![0.0; 2 * nf];
        let mut split = vec![0.0; 4 * nf];
        for (i, r) in rows.iter().enumerate() {
            for c in 0..2 {
                total[c * nf + i] = r[c].0;
                eff[c * nf + i] = r[c].3;
                split[(c * 2) * nf + i] = r[c].4[0];
                split[(c * 2 + 1) * nf + i] = r[c].4[1];
                for (k, x) in r[c].1.iter().enumerate() {
                    per[(c * nord + k) * nf + i] = *x;
                }
                v2[c * nf + i] = r[c].2;
                sigma[c * nf + i] = if r[c].2 > 0.0 {
                    r[c].0 / (p.rho0 * p.c0 * r[c].2)
                } else {
                    0.0
                };
            }
        }
        let mut out = Payload::new();
        out.push_f64("frequency_hz", &["frequency"], &[nf], "Hz", &freqs);
        out.push_f64(
            "power_w",
            &["loading", "frequency"],
            &[2, nf],
            "W/N2",
            &total,
        );
        out.push_f64(
            "power_order_w",
            &["loading", "order", "frequency"],
            &[2, nord, nf],
            "W/N2",
            &per,
        );
        out.push_f64(
            "radiation_efficiency",
            &["loading", "frequency"],
            &[2, nf],
            "1",
            &sigma,
        );
        out.push_f64(
            "power_efficiency_model_w",
            &["loading", "frequency"],
            &[2, nf],
            "W/N2",
            &eff,
        );
        out.push_f64(
            "power_by_type_w",
            &["loading", "type", "frequency"],
            &[2, 2, nf],
            "W/N2",
            &split,
        );
        out.push_f64(
            "velocity_integral",
            &["loading", "frequency"],
            &[2, nf],
            "m4/s2/N2",
            &v2,
        );
        Ok(out)
    }
}
