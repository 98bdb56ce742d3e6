//! Rail sound transfer functions (Eqs. 23–24): the sound of a travelling wave of unit vertical
//! velocity of one rail, both rails present, the slab surface a rigid plane (image sources,
//! Fig. 5) or absent (`ground = none`), by the 2.5D BEM.
//!
//! With the Timoshenko rail the section moves rigidly up and down: the normal velocity on its
//! periphery is `v n_z` (one shape function, `Ψ(s) = n_z(s)`). Geometry: the outline of the right
//! rail (rail 0, at y = +g/2) in its own frame, foot bottom at z = 0 and centred on y = 0, is
//! placed with its foot `foot_height` above the slab surface z = 0; the left rail (rail 1) is its
//! mirror image in the track's centre plane y = 0.
//!
//! **Only κ matters.** The boundary problem is `∇²p − κ²p = 0` with `∂p/∂n = −iωρ₀ v n_z`, and
//! κ² = β² − k₀² is the only place where f and β enter. Writing `p = −iωρ₀ v u` with
//! `∂u/∂n = n_z`, the reduced field `u(κ)` depends on κ alone, and
//! `RSTF(f, β) = −iωρ₀ U(κ(f, β))` with U the field of u at the receiver. The library is
//! therefore a one-parameter family of boundary solutions: κ = iγ, γ ∈ [0, k₀,max] (radiating,
//! |β| ≤ k₀) and κ ∈ [0, κ_max] (evanescent).
//!
//! **Symmetry.** The pair is symmetric about y = 0; a wave on rail 0 alone is half the sum of the
//! even (both rails in phase) and odd (rails in antiphase) waves, each solved on rail 0's panels
//! with the mirror image in the kernel ([`crate::bem2p5d::Problem::mirror_y`]).

use crate::bem2p5d::{panels, Panel, Problem};
use crate::transfer::{KappaGrid, KappaTable};
use num_complex::Complex64 as C64;
use rayon::prelude::*;

/// The two rails over the slab (or in free field), described by rail 0's panels.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RailPair {
    /// Panels of rail 0 (the right rail, y > 0).
    pub panels: Vec<Panel>,
    /// CHIEF points inside rail 0.
    pub chief: Vec<[f64; 2]>,
    /// Rigid slab surface at z = 0 (image sources), or free field.
    pub ground: bool,
}

/// Boundary solution `u` on rail 0's panels at one κ, for the even and the odd wave.
#[derive(Clone, Debug, PartialEq)]
pub struct RailBoundary {
    /// Both rails moving in phase.
    pub even: Vec<C64>,
    /// Rails in antiphase (rail 0 up, rail 1 down).
    pub odd: Vec<C64>,
}

/// Interior points of an outline for CHIEF: points inside the polygon, away from its edges, at
/// irregular positions (so that they do not all sit on nodal lines of an interior mode). Picks up
/// to `n` points of a jittered grid over the bounding box, farthest from the boundary first.
pub fn chief_points(outline: &[[f64; 2]], n: usize) -> Vec<[f64; 2]> {
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for p in outline {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let m = 24;
    let mut cands: Vec<([f64; 2], f64)> = vec![];
    for i in 0..m {
        for j in 0..m {
            // Golden-ratio jitter: deterministic, irregular.
            let ji = ((i * 7 + j * 13) as f64 * 0.618_033_988_75).fract() - 0.5;
            let jj = ((i * 11 + j * 5) as f64 * 0.618_033_988_75).fract() - 0.5;
            let x = [
                lo[0] + (hi[0] - lo[0]) * (i as f64 + 0.5 + 0.4 * ji) / m as f64,
                lo[1] + (hi[1] - lo[1]) * (j as f64 + 0.5 + 0.4 * jj) / m as f64,
            ];
            if point_in_polygon(x, outline) {
                cands.push((x, distance_to_polygon(x, outline)));
            }
        }
    }
    cands.sort_by(|a, b| b.1.total_cmp(&a.1));
    // Spread: take the deepest, then points at least a third of the deepest depth apart.
    let mut out: Vec<[f64; 2]> = vec![];
    let sep = cands.first().map(|c| c.1).unwrap_or(0.0) / 3.0;
    for (x, _) in &cands {
        if out.len() == n {
            break;
        }
        if out
            .iter()
            .all(|o| ((o[0] - x[0]).powi(2) + (o[1] - x[1]).powi(2)).sqrt() > sep)
        {
            out.push(*x);
        }
    }
    out
}

/// Even–odd rule.
pub fn point_in_polygon(x: [f64; 2], poly: &[[f64; 2]]) -> bool {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > x[1]) != (b[1] > x[1]) {
            let t = (x[1] - a[1]) / (b[1] - a[1]);
            if x[0] < a[0] + t * (b[0] - a[0]) {
                inside = !inside;
            }
        }
    }
    inside
}

fn distance_to_polygon(x: [f64; 2], poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let l2 = d[0] * d[0] + d[1] * d[1];
            let t = (((x[0] - a[0]) * d[0] + (x[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0);
            ((x[0] - a[0] - t * d[0]).powi(2) + (x[1] - a[1] - t * d[1]).powi(2)).sqrt()
        })
        .fold(f64::MAX, f64::min)
}

/// The mirror image of a panel in y = 0 (ends swapped so that the normal stays outward).
pub fn mirror_panel(p: &Panel) -> Panel {
    Panel {
        a: [-p.b[0], p.b[1]],
        b: [-p.a[0], p.a[1]],
        mid: [-p.mid[0], p.mid[1]],
        normal: [-p.normal[0], p.normal[1]],
        len: p.len,
    }
}

impl RailPair {
    /// Place rail 0's outline (counter-clockwise, foot bottom at z = 0, centred on y = 0) at
    /// `y = rail_y > 0` with its foot `foot_height` above the slab surface.
    pub fn new(outline: &[[f64; 2]], rail_y: f64, foot_height: f64, ground: bool) -> RailPair {
        let placed: Vec<[f64; 2]> = outline
            .iter()
            .map(|p| [p[0] + rail_y, p[1] + foot_height])
            .collect();
        RailPair {
            chief: chief_points(&placed, 6),
            panels: panels(&[placed]),
            ground,
        }
    }

    /// Both rails' panels, rail 0 then rail 1 (panel j of rail 1 is the mirror of panel j of
    /// rail 0): for checks against the unreduced problem.
    pub fn full_panels(&self) -> Vec<Panel> {
        let mut v = self.panels.clone();
        v.extend(self.panels.iter().map(mirror_panel));
        v
    }

    /// The reduced problem at κ for the even (`parity = 1`) or odd (`−1`) wave.
    pub fn problem(&self, kappa: C64, parity: f64) -> Problem<'_> {
        Problem {
            panels: &self.panels,
            kappa,
            ground_z: self.ground.then_some(0.0),
            mirror_y: Some(parity),
            chief: &self.chief,
        }
    }

    /// The Neumann datum `∂u/∂n = n_z` on rail 0.
    pub fn datum(&self) -> Vec<C64> {
        self.panels
            .iter()
            .map(|p| C64::new(p.normal[1], 0.0))
            .collect()
    }

    /// Boundary solution at κ (both parities).
    pub fn boundary(&self, kappa: C64) -> RailBoundary {
        let [even, odd] = self.problem(kappa, 1.0).solve_parities(&self.datum());
        RailBoundary { even, odd }
    }

    /// Boundary solutions at many κ (in parallel).
    pub fn boundaries(&self, kappas: &[C64]) -> Vec<RailBoundary> {
        kappas.par_iter().map(|k| self.boundary(*k)).collect()
    }

    /// `U(x)` for rail 0 alone and rail 1 alone moving with `∂u/∂n = n_z` (the other rail still,
    /// present as a scatterer): `RSTF_k = −iωρ₀ U_k`.
    pub fn field(&self, kappa: C64, b: &RailBoundary, x: [f64; 2]) -> [C64; 2] {
        let [ue, uo] = self
            .problem(kappa, 1.0)
            .field_parities(x, [&b.even, &b.odd], &self.datum());
        [0.5 * (ue + uo), 0.5 * (ue - uo)]
    }

    /// Far-field directivities `D̂(θ)` ([`Problem::far_field_parities`]) of rail 0 alone and of
    /// rail 1 alone moving with `∂u/∂n = n_z` (the other rail still), in the direction θ of the
    /// (y, z) plane.
    pub fn far_field(&self, kappa: C64, b: &RailBoundary, theta: f64) -> [C64; 2] {
        let [de, dd] =
            self.problem(kappa, 1.0)
                .far_field_parities(theta, [&b.even, &b.odd], &self.datum());
        [0.5 * (de + dd), 0.5 * (de - dd)]
    }

    /// Surface u on both rails' panels ([`RailPair::full_panels`] order) when rail `k` alone
    /// moves.
    pub fn full_surface(&self, b: &RailBoundary, k: usize) -> Vec<C64> {
        // Rail k alone = ½(even ± odd); on rail 1 the odd wave has the opposite sign.
        let s = if k == 0 { 1.0 } else { -1.0 };
        let on = |sign: f64| -> Vec<C64> {
            b.even
                .iter()
                .zip(&b.odd)
                .map(|(e, o)| 0.5 * (e + sign * o))
                .collect()
        };
        [on(s), on(-s)].concat()
    }

    /// Radiation ratio of rail 0 for a vertical velocity wave at κ = iγ with γ = k₀ (β = 0) or
    /// any radiating κ: `σ = W / (ρ₀ c₀ ½ ∫ |v_n|² ds)` with `W = ½ Re ∫ p v_n* ds` per unit
    /// length; with `p = −iωρ₀ v u` this is `σ = k₀ Im ∫ u n_z ds / ∫ n_z² ds`, where `k₀ = ω/c₀`.
    pub fn radiation_ratio(&self, k0: f64, b: &RailBoundary) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for (i, p) in self.panels.iter().enumerate() {
            let u = 0.5 * (b.even[i] + b.odd[i]);
            num += (u * p.normal[1]).im * p.len;
            den += p.normal[1].powi(2) * p.len;
        }
        k0 * num / den
    }
}

/// The rail library: boundary solutions on a κ grid, from which any receiver's transfer
/// functions follow by field evaluation alone.
#[derive(Clone, Debug)]
pub struct RailLibrary {
    /// The rails.
    pub rails: RailPair,
    /// The grid.
    pub grid: KappaGrid,
    /// Boundary solutions at [`KappaGrid::kappas`].
    pub boundaries: Vec<RailBoundary>,
}

impl RailLibrary {
    /// Solve at every κ of the grid, in grid order, calling `tick` after each.
    pub fn solve(rails: RailPair, grid: KappaGrid, tick: impl Fn()) -> RailLibrary {
        let boundaries = grid
            .kappas()
            .iter()
            .map(|k| {
                let b = rails.boundary(*k);
                tick();
                b
            })
            .collect();
        RailLibrary {
            rails,
            grid,
            boundaries,
        }
    }

    /// Boundary solution at any κ in the grid's range by cubic interpolation on its branch;
    /// `None` beyond κ_max or above γ_max.
    pub fn boundary_at(&self, kappa: C64) -> Option<RailBoundary> {
        let st = self.grid.stencil(kappa).ok()??;
        let np = self.rails.panels.len();
        let mut b = RailBoundary {
            even: vec![C64::new(0.0, 0.0); np],
            odd: vec![C64::new(0.0, 0.0); np],
        };
        for (i, w) in st {
            let s = &self.boundaries[i];
            for j in 0..np {
                b.even[j] += s.even[j] * w;
                b.odd[j] += s.odd[j] * w;
            }
        }
        Some(b)
    }

    /// The grid of receiver tables with step `step`: the largest inside this library's range
    /// (every point within reach of the boundary interpolation).
    pub fn receiver_grid(&self, step: f64) -> KappaGrid {
        let within = |reach: f64| (reach / step * (1.0 + 1e-12)).floor() as usize;
        KappaGrid {
            step,
            radiating: within(self.grid.gamma_max()),
            evanescent: within(self.grid.kappa_max()).max(3),
        }
    }

    /// `RSTF = iωρ₀ Z` tables (`Z = −U`) at each receiver (y, z), for rail 0 and rail 1
    /// vibrating, on [`RailLibrary::receiver_grid`]; `tick` after each κ.
    pub fn receiver_tables(
        &self,
        receivers: &[[f64; 2]],
        step: f64,
        tick: impl Fn() + Sync,
    ) -> Vec<[KappaTable; 2]> {
        let grid = self.receiver_grid(step);
        let kappas = grid.kappas();
        let z: Vec<Vec<[C64; 2]>> = kappas
            .par_iter()
            .map(|k| {
                let b = self
                    .boundary_at(*k)
                    .expect("the receiver grid lies inside the boundary grid");
                let row = receivers
                    .iter()
                    .map(|x| self.rails.field(*k, &b, *x).map(|u| -u))
                    .collect();
                tick();
                row
            })
            .collect();
        receivers
            .iter()
            .enumerate()
            .map(|(ri, x)| {
                let r_ref = x[0].hypot(x[1]);
                [0, 1].map(|rail| {
                    let s: Vec<C64> = z.iter().map(|row| row[ri][rail]).collect();
                    KappaTable::from_samples(grid, r_ref, 0.0, &s)
                })
            })
            .collect()
    }
}
