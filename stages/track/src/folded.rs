//! Moving-load receptances on the load-frequency grid of the Fourier-series method, with the
//! wavenumber integral folded onto the first Brillouin zone.
//!
//! The Fourier-series method (Section II.C, Eq. 10) needs `Q̃_j(x', Ω_q)` (Eqs. 2–3, see
//! [`crate::moving`]) on the uniform grid `Ω_q = 2π q Δf`, `Δf = f_sp / N`, `f_sp = c / L`. Write
//! `β = b + 2πm/L` with b in the first zone `[−π/L, π/L)`. On zone m the integration line
//! `ω = Ω_q − cβ` is `ω = Ω_{q−mN} − cb`: the (b, ω) points that load frequency q needs on zone m
//! are those that `q' = q − mN` needs on zone 0. At a point (b, ω) the seat system
//! `[I/k_p* + R(b) + H(ω)]` and its factorisation are the same for every zone
//! ([`crate::periodic::Track::seat_system`]); the zones differ only in the right-hand side and in
//! the harmonics read out. So the integral is split by zones and regrouped by *segments*: the
//! segment q' is the line `ω = Ω_{q'} − cb` across zone 0, and every (q, m) with `q − mN = q'` is
//! a *target* of it. Each segment is integrated once, by adaptive Gauss–Kronrod quadrature whose
//! panels are refined until every one of its targets meets its tolerance, and each factorisation
//! is read out for all of them.
//!
//! Only the *core* zones of each q (those meeting `|β| ≤ b_c`, [`crate::moving::beta_limits`] with
//! at least [`FOLDED_CORE_ZONES`] zones beyond the free-rail wavenumber) are folded: there the
//! integrand has the sharp Bloch-wave peaks and their space harmonics. Beyond them, up to the truncation
//! `B`, the integrand is smooth over many zones and is integrated per q on the whole line as in
//! [`crate::moving::receptance_on_line`] (geometric panels, adaptive). The free-rail asymptote is
//! subtracted and added back exactly as there, so both routes integrate the same function over the
//! same interval `|β| ≤ (M + ½)2π/L`-aligned core plus the far line up to B.
//!
//! Error control: the tolerance of the line integral, `rel_tol · max_component |Q̃(Ω_q)|`, is
//! split in halves between the far line and the core; the core's half is shared equally by the
//! `2M_q + 1` core zones of q. The scale `max_component` is estimated from a first pass (the
//! initial panels only, at x' = 0), whose panels the refinement then reuses; the errors are
//! measured on the harmonic integrals at x' = 0, the initial panels being narrow enough that
//! `e^{ibx'}` turns by at most 3 rad on each. The tests compare the result with line integrals at
//! a 1000 times tighter tolerance. Sums run in a fixed order: results do not depend on threads.

use crate::moving::{
    beta_limits, floored, line_harmonics, Asymptote, BetaQuadrature, ReceptanceAt,
    ReceptanceRequest,
};
use crate::periodic::harmonic_phases;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use nalgebra::DMatrix;
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use rnpipe_numerics::oscillatory::integrate_oscillatory;
use rnpipe_numerics::quadrature::{gauss_kronrod_15, QuadratureStats};
use std::f64::consts::PI;

/// Brillouin zones beyond the free-rail wavenumber that are folded (at least the quadrature's
/// `core_zones`). The space harmonics of the Bloch waves still leave weak peaks a few zones beyond
/// `core_zones = 5`, which the far line, one load frequency at a time, resolves at the cost of a
/// factorisation per node; folded, a factorisation serves every zone of a segment. 12 was the
/// fastest of 5, 8, 12, 16 and 20 on the default grid at 350 km/h (3 958 load frequencies; the
/// full-grid entry of `cargo bench -p rnpipe-track`).
const FOLDED_CORE_ZONES: f64 = 12.0;

/// Ratio of the far line's initial geometric panels: the remainder there decays like `1/β²`, and
/// the adaptive bisection refines where it does not. 2 took a fifth fewer nodes than 1.5 on the
/// default grid.
const FAR_PANEL_RATIO: f64 = 2.0;

/// How the moving-load receptances of a whole load-frequency grid are integrated over β.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MovingLoadIntegral {
    /// Folded onto the first Brillouin zone ([`FoldedGrid`]).
    Folded,
    /// One integral over the β line per load frequency
    /// ([`crate::moving::receptance_on_line`]), the reference.
    Line,
}

/// The load frequencies `Ω_q = 2π q f_sp / N`, `q = 0..count`, of the Fourier-series method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadFrequencyGrid {
    /// N: bays per roughness period.
    pub bays_per_period: u32,
    /// Number of load frequencies (q = 0 included).
    pub count: usize,
}

impl LoadFrequencyGrid {
    /// Grid spacing `2π f_sp / N` (rad/s) at speed `c` on a track of period `L`.
    pub fn spacing(&self, speed: f64, bay_length: f64) -> f64 {
        2.0 * PI * speed / (bay_length * self.bays_per_period as f64)
    }
}

/// Why the folded integral failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FoldError {
    /// The seat system `I/k_p* + R + H` is singular at a quadrature node.
    #[error(
        "the seat system of the periodic track is singular at b = {b} rad/m, ω = {omega} rad/s"
    )]
    Singular {
        /// Wavenumber in the first zone (rad/m).
        b: f64,
        /// Spectral angular frequency (rad/s).
        omega: f64,
    },
}

/// Per load frequency: Ω_q, the number of core zones each side, the truncation, the asymptote.
struct LoadPlan {
    omega: f64,
    core_zones: i64,
    beta_max: f64,
    asymptote: Asymptote,
}

/// A zone m of load frequency q read out on a segment.
#[derive(Clone, Copy, Debug)]
struct Target {
    q: usize,
    m: i64,
}

/// One Gauss–Kronrod panel of a segment: per target the Kronrod integrals of the harmonics
/// (`[t][j + J]`) and of the harmonics times `e^{ibx'}` (`[k][t][j + J]`).
struct Panel {
    a: f64,
    b: f64,
    harmonics: Vec<C64>,
    resolved: Vec<C64>,
    /// Per target, the largest Kronrod − Gauss difference of `Q̃_j` (over j).
    raw_error: Vec<f64>,
}

/// A segment's targets and its initial panels (pass 1).
struct Initial {
    seg: i64,
    targets: Vec<Target>,
    panels: Vec<Panel>,
}

/// The folded computation of `Q̃_j(x', Ω_q)` for one speed and loading on a whole grid.
pub struct FoldedGrid<'a> {
    req: &'a ReceptanceRequest<'a>,
    grid: LoadFrequencyGrid,
    zone: f64,
    d_omega: f64,
    plans: Vec<LoadPlan>,
    /// `e^{i2πj x_s/L}`, `[s][j + J]`.
    phases: Vec<Vec<C64>>,
    /// `e^{i2πm x_s/L}`, `[m + m_max][s]`.
    zone_phases: Vec<Vec<C64>>,
    /// `e^{−i2πk x_s/L}`, `[k + m_max + J][s]`.
    harmonic_rows: Vec<Vec<C64>>,
    m_max: i64,
    segments: Vec<i64>,
    /// The load frequencies computed, ascending.
    wanted: Vec<usize>,
    /// Whether q is among them, for q = 0..count.
    is_wanted: Vec<bool>,
    period: Option<SeatPeriod>,
    /// [`SeatPeriod::split`] of `k = −(m_max + J)..=m_max + J` (empty without a period).
    seat_split: Vec<(usize, C64)>,
}

/// What one segment contributes: per target `(q, m)`, `∫ (A_j − δ_j0 h) e^{ibx'} db` as `[k][j + J]`.
struct SegmentResult {
    targets: Vec<Target>,
    values: Vec<Vec<C64>>,
    nodes: usize,
    panels: usize,
    converged: bool,
}

impl<'a> FoldedGrid<'a> {
    /// Plan the computation of the whole grid. `req` must be a moving load (`speed > 0`) on a
    /// discrete foundation (slab or rigid), without probes.
    pub fn new(req: &'a ReceptanceRequest<'a>, grid: LoadFrequencyGrid) -> Self {
        Self::at(req, grid, &(0..grid.count).collect::<Vec<_>>())
    }

    /// Plan the computation at the load frequencies `qs` of the grid only (ascending, each below
    /// `grid.count`): the segments are those their core zones need, each integrated until its
    /// targets among `qs` meet their tolerances, so the cost falls with the number of q.
    pub fn at(req: &'a ReceptanceRequest<'a>, grid: LoadFrequencyGrid, qs: &[usize]) -> Self {
        assert!(req.speed > 0.0, "the folded integral is for moving loads");
        assert!(
            qs.windows(2).all(|w| w[0] < w[1]) && qs.last().is_none_or(|&q| q < grid.count),
            "the load frequencies must be ascending and on the grid"
        );
        assert!(grid.bays_per_period > 0, "N must be positive");
        let track = req.track;
        let zone = 2.0 * PI / track.bay_length;
        let d_omega = grid.spacing(req.speed, track.bay_length);
        let folding = BetaQuadrature {
            core_zones: req.quadrature.core_zones.max(FOLDED_CORE_ZONES),
            ..req.quadrature
        };
        let plans: Vec<LoadPlan> = (0..grid.count)
            .map(|q| {
                let omega = q as f64 * d_omega;
                let (bc, bmax) = beta_limits(track, omega, req.speed, &folding);
                LoadPlan {
                    omega,
                    core_zones: (bc / zone - 0.5).ceil().max(0.0) as i64,
                    beta_max: bmax,
                    asymptote: Asymptote::new(track, omega, req.speed, bmax),
                }
            })
            .collect();
        let m_max = plans.iter().map(|p| p.core_zones).max().unwrap_or(0);
        let zone_phases = (-m_max..=m_max)
            .map(|m| {
                track
                    .fasteners
                    .iter()
                    .map(|&x| (C64::i() * m as f64 * zone * x).exp())
                    .collect()
            })
            .collect();
        let reach = m_max + req.j_max as i64;
        let harmonic_rows = (-reach..=reach)
            .map(|k| {
                track
                    .fasteners
                    .iter()
                    .map(|&x| (-C64::i() * k as f64 * zone * x).exp())
                    .collect()
            })
            .collect();
        let n = grid.bays_per_period as i64;
        let mut segments: Vec<i64> = qs
            .iter()
            .flat_map(|&q| {
                let zones = plans[q].core_zones;
                (-zones..=zones).map(move |m| q as i64 - m * n)
            })
            .collect();
        let mut is_wanted = vec![false; grid.count];
        for &q in qs {
            is_wanted[q] = true;
        }
        segments.sort_unstable();
        segments.dedup();
        let period = SeatPeriod::of(track);
        FoldedGrid {
            req,
            grid,
            zone,
            d_omega,
            plans,
            phases: harmonic_phases(track, req.j_max),
            zone_phases,
            harmonic_rows,
            m_max,
            segments,
            wanted: qs.to_vec(),
            is_wanted,
            seat_split: period
                .as_ref()
                .map(|p| (-reach..=reach).map(|k| p.split(k)).collect())
                .unwrap_or_default(),
            period,
        }
    }

    /// Units of work [`FoldedGrid::run`] reports through its `tick`: two per segment (coarse
    /// and adaptive pass) and one per load frequency (far line).
    pub fn work(&self) -> u64 {
        (2 * self.segments.len() + self.wanted.len()) as u64
    }

    /// `Q̃_j(x', Ω_q)` for every planned q, in the order of the plan's load frequencies,
    /// `tick` called once per unit of work.
    pub fn run(&self, tick: &(dyn Fn() + Sync)) -> Result<Vec<ReceptanceAt>, FoldError> {
        let nj = 2 * self.req.j_max + 1;
        let nx = self.req.x_primes.len();
        let mut core = vec![vec![C64::new(0.0, 0.0); nx * nj]; self.grid.count];
        let mut stats = vec![
            QuadratureStats {
                converged: true,
                ..Default::default()
            };
            self.grid.count
        ];
        // Pass 1 (initial panels) runs ahead of pass 2 (refinement) by the segments that can
        // still add to the scale of a target: q = q' + mN, whose scale is final once the segments
        // up to q + M_q N are in, at most q' + 2 M N. Memory stays bounded by that window.
        let mut at_zero = vec![vec![C64::new(0.0, 0.0); nj]; self.grid.count];
        let lag = 2 * self.m_max * self.grid.bays_per_period as i64;
        let mut pending: std::collections::VecDeque<Vec<Initial>> = Default::default();
        let chunks: Vec<&[i64]> = self.segments.chunks(64).collect();
        for (ci, chunk) in chunks.iter().enumerate() {
            let initial: Vec<Initial> = chunk
                .par_iter()
                .map(|&seg| {
                    let r = self.initial_panels(seg);
                    tick();
                    r
                })
                .collect::<Result<_, _>>()?;
            for init in &initial {
                for (t, target) in init.targets.iter().enumerate() {
                    for p in &init.panels {
                        for (acc, v) in at_zero[target.q]
                            .iter_mut()
                            .zip(&p.harmonics[t * nj..(t + 1) * nj])
                        {
                            *acc += v;
                        }
                    }
                }
            }
            pending.push_back(initial);
            let reached = *chunk.last().expect("chunks are not empty");
            let last = ci + 1 == chunks.len();
            while let Some(front) = pending.front() {
                let front_max = front.last().map_or(i64::MIN, |i| i.seg);
                if !last && front_max + lag > reached {
                    break;
                }
                let ready = pending.pop_front().expect("front exists");
                let results: Vec<SegmentResult> = ready
                    .into_par_iter()
                    .map(|init| {
                        let r = self.refine(init, &|q| self.tolerance(q, &at_zero[q]));
                        tick();
                        r
                    })
                    .collect::<Result<_, _>>()?;
                for r in &results {
                    for (t, v) in r.targets.iter().zip(&r.values) {
                        let st = &mut stats[t.q];
                        st.evaluations += r.nodes;
                        st.panels += r.panels;
                        st.converged &= r.converged;
                        for (k, &xp) in self.req.x_primes.iter().enumerate() {
                            let e = (C64::i() * t.m as f64 * self.zone * xp).exp() / (2.0 * PI);
                            for jj in 0..nj {
                                core[t.q][k * nj + jj] += v[k * nj + jj] * e;
                            }
                        }
                    }
                }
            }
        }
        // The far line per q, and the asymptote's transform.
        let far: Vec<(Vec<C64>, QuadratureStats)> = self
            .wanted
            .par_iter()
            .map(|&q| {
                let r = self.far_line(q, 0.5 * self.tolerance(q, &at_zero[q]));
                tick();
                r
            })
            .collect();
        Ok(self
            .wanted
            .iter()
            .zip(&far)
            .map(|(&q, (far_v, far_st))| {
                let plan = &self.plans[q];
                let q_tilde = (0..nx)
                    .map(|k| {
                        (0..nj)
                            .map(|jj| {
                                let mut v = core[q][k * nj + jj] + far_v[k * nj + jj];
                                if jj == self.req.j_max {
                                    v += plan.asymptote.transform(self.req.x_primes[k]);
                                }
                                v
                            })
                            .collect()
                    })
                    .collect();
                let st = stats[q];
                ReceptanceAt {
                    q_tilde,
                    probes: vec![],
                    stats: QuadratureStats {
                        evaluations: st.evaluations + far_st.evaluations,
                        panels: st.panels + far_st.panels,
                        error_estimate: far_st.error_estimate,
                        converged: st.converged && far_st.converged,
                    },
                }
            })
            .collect())
    }

    /// The core targets of segment q': every zone m with `q = q' + mN` on the grid and
    /// `|m| ≤ M_q`.
    fn targets(&self, seg: i64) -> Vec<Target> {
        let n = self.grid.bays_per_period as i64;
        (-self.m_max..=self.m_max)
            .filter_map(|m| {
                let q = seg + m * n;
                if q < 0 || q as usize >= self.grid.count {
                    return None;
                }
                let q = q as usize;
                (self.is_wanted[q] && m.abs() <= self.plans[q].core_zones)
                    .then_some(Target { q, m })
            })
            .collect()
    }

    /// Initial panels of a segment: uniform, at most `core_panel` wide and narrow enough that
    /// `e^{ibx'}` turns by at most 3 rad on each; a breakpoint where ω changes sign (the
    /// hysteretic damping jumps there).
    fn initial_breakpoints(&self, seg: i64) -> Vec<f64> {
        let half = 0.5 * self.zone;
        let x_max = self
            .req
            .x_primes
            .iter()
            .map(|x| x.abs())
            .fold(0.0, f64::max);
        let mut width = self.req.quadrature.core_panel;
        if x_max > 0.0 {
            width = width.min(3.0 / x_max);
        }
        let n = (self.zone / width).ceil().max(1.0) as usize;
        let mut bp: Vec<f64> = (0..=n)
            .map(|i| -half + self.zone * i as f64 / n as f64)
            .collect();
        let b0 = seg as f64 * self.d_omega / self.req.speed;
        if b0.abs() < half {
            bp.push(b0);
            bp.sort_by(f64::total_cmp);
            bp.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        }
        bp
    }

    /// `rel_tol · max_j |Q̃_j(0, Ω_q)|` with the core's part of `Q̃_j(0)` from the initial panels
    /// (`at_zero`, before the 1/2π) and the asymptote's transform: the tolerance of q.
    fn tolerance(&self, q: usize, at_zero: &[C64]) -> f64 {
        let plan = &self.plans[q];
        let scale = at_zero
            .iter()
            .enumerate()
            .map(|(jj, x)| {
                let mut v = x / (2.0 * PI);
                if jj == self.req.j_max {
                    v += plan.asymptote.transform(0.0);
                }
                v.norm()
            })
            .fold(0.0, f64::max);
        self.req.quadrature.rel_tol * scale.max(f64::MIN_POSITIVE)
    }

    /// Pass 1 of a segment: its targets and initial panels.
    fn initial_panels(&self, seg: i64) -> Result<Initial, FoldError> {
        let targets = self.targets(seg);
        let mut scratch = NodeScratch::default();
        let panels = if targets.is_empty() {
            vec![]
        } else {
            self.initial_breakpoints(seg)
                .windows(2)
                .map(|w| self.panel(seg, &targets, (w[0], w[1]), &mut scratch))
                .collect::<Result<_, _>>()?
        };
        Ok(Initial {
            seg,
            targets,
            panels,
        })
    }

    /// Pass 2 of a segment: adaptive bisection until the summed panel errors of every target are
    /// within its share of the tolerance of its q (`tol(q)`).
    fn refine(
        &self,
        init: Initial,
        tol: &(dyn Fn(usize) -> f64 + Sync),
    ) -> Result<SegmentResult, FoldError> {
        let Initial {
            seg,
            targets,
            mut panels,
        } = init;
        let nj = 2 * self.req.j_max + 1;
        let nx = self.req.x_primes.len();
        if targets.is_empty() {
            return Ok(SegmentResult {
                targets,
                values: vec![],
                nodes: 0,
                panels: 0,
                converged: true,
            });
        }
        let inv_tol: Vec<f64> = targets
            .iter()
            .map(|t| (2 * self.plans[t.q].core_zones + 1) as f64 / (0.5 * tol(t.q)))
            .collect();
        let error = |p: &Panel| -> f64 {
            p.raw_error
                .iter()
                .zip(&inv_tol)
                .map(|(e, w)| e * w)
                .fold(0.0, f64::max)
        };
        let mut scratch = NodeScratch::default();
        let mut nodes = 15 * panels.len();
        let max_panels = self.req.quadrature.max_panels.max(panels.len());
        let converged = loop {
            let total: f64 = panels.iter().map(error).sum();
            if total <= 1.0 {
                break true;
            }
            if panels.len() >= max_panels {
                break false;
            }
            panels.sort_by(|a, b| error(b).total_cmp(&error(a)));
            let batch = (panels.len() / 8).max(1);
            let threshold = 1.0 / (panels.len() + 1) as f64;
            let mut split = vec![];
            while split.len() < batch && !panels.is_empty() {
                if error(&panels[0]) <= threshold && !split.is_empty() {
                    break;
                }
                split.push(panels.remove(0));
            }
            for p in split {
                let mid = 0.5 * (p.a + p.b);
                panels.push(self.panel(seg, &targets, (p.a, mid), &mut scratch)?);
                panels.push(self.panel(seg, &targets, (mid, p.b), &mut scratch)?);
                nodes += 30;
            }
        };
        // Sum in the order of b, so the result does not depend on the refinement history.
        panels.sort_by(|a, b| a.a.total_cmp(&b.a));
        let ntj = targets.len() * nj;
        let mut sums = vec![C64::new(0.0, 0.0); nx * ntj];
        for p in &panels {
            for (acc, x) in sums.iter_mut().zip(&p.resolved) {
                *acc += x;
            }
        }
        let values = (0..targets.len())
            .map(|t| {
                (0..nx)
                    .flat_map(|k| {
                        sums[k * ntj + t * nj..k * ntj + (t + 1) * nj]
                            .iter()
                            .copied()
                    })
                    .collect()
            })
            .collect();
        Ok(SegmentResult {
            targets,
            values,
            nodes,
            panels: panels.len(),
            converged,
        })
    }

    /// One Gauss–Kronrod panel `[a, b]` of segment q' for all its targets: the harmonics of
    /// every target at the 15 nodes ([`FoldedGrid::node_harmonics`]), then their Kronrod and
    /// Gauss sums and, per x', the Kronrod sums of the harmonics times `e^{ibx'}`.
    fn panel(
        &self,
        seg: i64,
        targets: &[Target],
        (a, b): (f64, f64),
        scratch: &mut NodeScratch,
    ) -> Result<Panel, FoldError> {
        let nj = 2 * self.req.j_max + 1;
        let nx = self.req.x_primes.len();
        let nt = targets.len();
        let ntj = nt * nj;
        let rule = gauss_kronrod_15();
        let (centre, h) = (0.5 * (a + b), 0.5 * (b - a));
        let nw = nx + 2;
        let mut nodes = vec![C64::new(0.0, 0.0); rule.len() * ntj];
        // Per node n: the weights `w_n h e^{ib_n x'_k}` (k < nx), then Kronrod and Gauss `w_n h`.
        let mut weights = vec![C64::new(0.0, 0.0); rule.len() * nw];
        for (n, (x, wk, wg)) in rule.iter().enumerate() {
            let bn = centre + h * x;
            self.node_harmonics(
                seg,
                targets,
                bn,
                scratch,
                &mut nodes[n * ntj..(n + 1) * ntj],
            )?;
            let row = &mut weights[n * nw..(n + 1) * nw];
            for (e, &xp) in row.iter_mut().zip(self.req.x_primes) {
                *e = (C64::i() * bn * xp).exp() * (wk * h);
            }
            row[nx] = C64::new(wk * h, 0.0);
            row[nx + 1] = C64::new(wg * h, 0.0);
        }
        // [k][t·(2J + 1) + j + J] for k < nx, then the Kronrod and Gauss sums.
        let mut sums = vec![C64::new(0.0, 0.0); nw * ntj];
        matmul(
            MatMut::from_column_major_slice_mut(&mut sums, ntj, nw),
            Accum::Replace,
            MatRef::from_column_major_slice(&nodes, ntj, rule.len()),
            MatRef::from_row_major_slice(&weights, rule.len(), nw),
            C64::new(1.0, 0.0),
            Par::Seq,
        );
        let gauss = sums.split_off((nx + 1) * ntj);
        let kron = sums.split_off(nx * ntj);
        let resolved = sums;
        let raw_error = (0..nt)
            .map(|t| {
                // The largest |Kronrod − Gauss| from the largest square (one root, no hypot).
                let worst = (t * nj..(t + 1) * nj)
                    .map(|i| (kron[i] - gauss[i]).norm_sqr())
                    .fold(0.0, f64::max);
                worst.sqrt() / (2.0 * PI)
            })
            .collect();
        Ok(Panel {
            a,
            b,
            harmonics: kron,
            resolved,
            raw_error,
        })
    }

    /// `A_j(β, Ω_{q'} − cb) − δ_j0 h_q(β)` at one node b of segment q' for every target
    /// `(q, m)`, `β = b + 2πm/L`, into `out[t·(2J + 1) + j + J]`.
    ///
    /// The seat system `S = I/k_p* + R(b) + H(ω)` is factorised once. With the seat phases
    /// `u_k(s) = e^{−i2πk x_s/L}` and `e_s = e^{ibx_s}`, the form of
    /// [`crate::periodic::FloquetSolution::harmonics`] is
    /// `A_j = δ_j0/D(β) − W(m − j, m) / (L D(β) D(β_j))`, `β_j = b + 2π(m − j)/L`,
    /// `W(k, m) = (u_k ∘ ē)ᵀ S⁻¹ (e ∘ ū_m)`. When the seats repeat with a period
    /// ([`SeatPeriod`]), `W` takes P × P values, from one solve with P right-hand sides;
    /// otherwise each target solves its own right-hand side.
    fn node_harmonics(
        &self,
        seg: i64,
        targets: &[Target],
        bn: f64,
        scratch: &mut NodeScratch,
        out: &mut [C64],
    ) -> Result<(), FoldError> {
        let req = self.req;
        let track = req.track;
        let (j_max, nj) = (req.j_max, 2 * req.j_max + 1);
        let ns = track.fasteners.len();
        let nt = targets.len();
        let m_lo = targets[0].m;
        let k_lo = m_lo - j_max as i64;
        let inv_l = 1.0 / track.bay_length;
        let omega = floored(seg as f64 * self.d_omega - req.speed * bn);
        let (lu, rail) = track.seat_system(bn, omega, req.loading, req.seats);
        let eb = &mut scratch.eb;
        eb.clear();
        eb.extend(track.seat_phases(C64::new(bn, 0.0)));
        let eb = &*eb;
        let span = (targets[nt - 1].m - m_lo) as usize + nj;
        scratch.inv_d.resize(span, C64::new(0.0, 0.0));
        for (i, d) in scratch.inv_d.iter_mut().enumerate() {
            *d = 1.0 / rail.dynamic_stiffness(bn + (k_lo + i as i64) as f64 * self.zone);
        }
        let inv_d = &scratch.inv_d;
        let periodic = self.period.as_ref().filter(|p| p.cheaper_than(nt, ns, nj));
        if let Some(period) = periodic {
            let work = (&mut scratch.solved, &mut scratch.left);
            if !period.table(&lu, eb, work, &mut scratch.table) {
                return Err(FoldError::Singular { b: bn, omega });
            }
            let p = period.p as usize;
            for (t, target) in targets.iter().enumerate() {
                let off = (target.m - m_lo) as usize;
                let (rm, gm) = self.seat_split[self.split_index(target.m)];
                let d0 = -inv_d[off + j_max] * inv_l * gm.conj();
                let row = &mut out[t * nj..(t + 1) * nj];
                for (jj, slot) in row.iter_mut().enumerate() {
                    // k = m − j.
                    let k = target.m + j_max as i64 - jj as i64;
                    let (rk, gk) = self.seat_split[self.split_index(k)];
                    *slot = scratch.table[rk * p + rm] * gk * d0 * inv_d[off + 2 * j_max - jj];
                }
            }
        } else {
            let rhs = &mut scratch.rhs;
            if rhs.shape() != (ns, nt) {
                *rhs = DMatrix::<C64>::zeros(ns, nt);
            }
            for (t, target) in targets.iter().enumerate() {
                let d0 = inv_d[(target.m - m_lo) as usize + j_max];
                let zp = self.zone_phase_row(target.m);
                for s in 0..ns {
                    rhs[(s, t)] = eb[s] * zp[s] * d0;
                }
            }
            if !lu.solve_mut(rhs.as_mut_slice()) {
                return Err(FoldError::Singular { b: bn, omega });
            }
            for (t, target) in targets.iter().enumerate() {
                let off = (target.m - m_lo) as usize;
                let fb = &mut scratch.fb;
                fb.clear();
                fb.extend((0..ns).map(|s| rhs[(s, t)] * eb[s].conj()));
                for (jj, slot) in out[t * nj..(t + 1) * nj].iter_mut().enumerate() {
                    // k = m − j.
                    let e = self.harmonic_phase_row(target.m + j_max as i64 - jj as i64);
                    let sum: C64 = e.iter().zip(fb.iter()).map(|(e, f)| e * f).sum();
                    *slot = -sum * inv_l * inv_d[off + 2 * j_max - jj];
                }
            }
        }
        for (t, target) in targets.iter().enumerate() {
            let off = (target.m - m_lo) as usize;
            let beta = bn + target.m as f64 * self.zone;
            out[t * nj + j_max] += inv_d[off + j_max] - self.plans[target.q].asymptote.h(beta);
        }
        Ok(())
    }

    /// `e^{−i2πk x_s/L}` for every seat.
    fn harmonic_phase_row(&self, k: i64) -> &[C64] {
        &self.harmonic_rows[(k + self.m_max + self.req.j_max as i64) as usize]
    }

    /// Index of k in [`FoldedGrid::seat_split`].
    fn split_index(&self, k: i64) -> usize {
        (k + self.m_max + self.req.j_max as i64) as usize
    }

    fn zone_phase_row(&self, m: i64) -> &[C64] {
        &self.zone_phases[(m + self.m_max) as usize]
    }

    /// The far line of q: `(M_q + ½)2π/L ≤ |β| ≤ B` on geometric panels, the integrand of
    /// [`crate::moving::receptance_on_line`] with `e^{iβx'}` integrated exactly
    /// ([`integrate_oscillatory`]): the panels follow `A_j`, which is smooth there.
    fn far_line(&self, q: usize, abs_tol: f64) -> (Vec<C64>, QuadratureStats) {
        let req = self.req;
        let nj = 2 * req.j_max + 1;
        let plan = &self.plans[q];
        let inner = (plan.core_zones as f64 + 0.5) * self.zone;
        let mut edges = vec![inner];
        let mut b = inner;
        while b < plan.beta_max {
            b = (b * FAR_PANEL_RATIO).min(plan.beta_max);
            edges.push(b);
        }
        let b0 = plan.omega / req.speed;
        let mut panels: Vec<(f64, f64)> = vec![];
        for w in edges.windows(2) {
            for (lo, hi) in [(w[0], w[1]), (-w[1], -w[0])] {
                if b0 > lo && b0 < hi {
                    panels.push((lo, b0));
                    panels.push((b0, hi));
                } else {
                    panels.push((lo, hi));
                }
            }
        }
        let mut a = vec![C64::new(0.0, 0.0); nj];
        let inv2pi = 1.0 / (2.0 * PI);
        let f = |beta: f64, out: &mut [C64]| {
            line_harmonics(req, plan.omega, &plan.asymptote, &self.phases, beta, &mut a);
            for (o, v) in out.iter_mut().zip(&a) {
                *o = v * inv2pi;
            }
        };
        integrate_oscillatory(
            f,
            &panels,
            req.x_primes,
            nj,
            abs_tol,
            req.quadrature.max_panels,
        )
    }
}

/// Scratch buffers of [`FoldedGrid::node_harmonics`], reused across the nodes of a segment.
#[derive(Default)]
struct NodeScratch {
    inv_d: Vec<C64>,
    rhs: DMatrix<C64>,
    table: Vec<C64>,
    /// The P right-hand sides of [`SeatPeriod::table`] and their solutions, S × P.
    solved: Vec<C64>,
    /// `u_r ∘ ē` of [`SeatPeriod::table`], S × P.
    left: Vec<C64>,
    fb: Vec<C64>,
    eb: Vec<C64>,
}

/// Seats that repeat with a period: when `P (x_s − x_0)/L` is an integer for every seat (P
/// equally spaced seats in a bay, for instance), the seat phases `u_k(s) = e^{−i2πk x_s/L}`
/// satisfy `u_{r + nP} = γⁿ u_r`, `γ = e^{−i2πP x_0/L}`, and the table
/// `W(k, m) = (u_k ∘ ē)ᵀ S⁻¹ (e ∘ ū_m)` of [`FoldedGrid::node_harmonics`] is
/// `γ^{n_k − n_m} W(r_k, r_m)` with `k = n_k P + r_k`, `0 ≤ r_k < P`.
struct SeatPeriod {
    p: i64,
    gamma: C64,
    /// `u_r(s)`, `[r][s]`, `r = 0..P`.
    rows: Vec<Vec<C64>>,
}

impl SeatPeriod {
    /// The smallest such P up to four times the number of seats, if any.
    fn of(track: &crate::periodic::Track) -> Option<Self> {
        let xs = &track.fasteners;
        let x0 = *xs.first()?;
        let l = track.bay_length;
        let limit = 4 * xs.len() as i64;
        let p = (1..=limit).find(|&p| {
            xs.iter().all(|&x| {
                let v = p as f64 * (x - x0) / l;
                (v - v.round()).abs() < 1e-9
            })
        })?;
        let rows = (0..p)
            .map(|r| {
                xs.iter()
                    .map(|&x| (-C64::i() * 2.0 * PI * r as f64 * x / l).exp())
                    .collect()
            })
            .collect();
        Some(SeatPeriod {
            p,
            gamma: (-C64::i() * 2.0 * PI * p as f64 * x0 / l).exp(),
            rows,
        })
    }

    /// Whether one solve with P right-hand sides and the P × P table cost less than a solve
    /// and `2J + 1` seat sums per target (complex multiplications).
    fn cheaper_than(&self, targets: usize, seats: usize, harmonics: usize) -> bool {
        let p = self.p as usize;
        p * seats * (seats + p) < targets * seats * (seats + harmonics)
    }

    /// `W(r, r')` for `r, r' = 0..P` into `table[r·P + r']`, at one node (`e_s = e^{ibx_s}`):
    /// the P solves `X = S⁻¹ (e ∘ ū_r')`, then `W = Aᵀ X` with the columns `u_r ∘ ē` of A as one
    /// matrix product; false if the seat system is singular.
    fn table(
        &self,
        lu: &crate::periodic::SeatLu,
        eb: &[C64],
        (x, a): (&mut Vec<C64>, &mut Vec<C64>),
        table: &mut Vec<C64>,
    ) -> bool {
        let ns = eb.len();
        let p = self.p as usize;
        x.clear();
        a.clear();
        for u in &self.rows {
            x.extend(u.iter().zip(eb).map(|(u, e)| e * u.conj()));
        }
        // `u ∘ ē` is the conjugate of `e ∘ ū`, exactly.
        a.extend(x.iter().map(|v| v.conj()));
        if !lu.solve_mut(x) {
            return false;
        }
        table.resize(p * p, C64::new(0.0, 0.0));
        // table[r·P + r'] = Σ_s A[s, r] X[s, r'], the column-major P × P matrix Xᵀ A.
        matmul(
            MatMut::from_column_major_slice_mut(table, p, p),
            Accum::Replace,
            MatRef::from_column_major_slice(x, ns, p).transpose(),
            MatRef::from_column_major_slice(a, ns, p),
            C64::new(1.0, 0.0),
            Par::Seq,
        );
        true
    }

    /// `(r_k, γ^{n_k})` of `k = n_k P + r_k`.
    fn split(&self, k: i64) -> (usize, C64) {
        (
            k.rem_euclid(self.p) as usize,
            self.gamma.powi(k.div_euclid(self.p) as i32),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{table1_seats, table1_track};
    use crate::periodic::{Foundation, Loading};

    #[test]
    fn the_seat_period_of_table_1_is_its_ten_fasteners_and_uneven_seats_have_none() {
        let track = table1_track(Foundation::Slab);
        let period = SeatPeriod::of(&track).expect("uniform seats repeat");
        assert_eq!(period.p, 10);
        for k in [-37i64, -10, -1, 0, 3, 10, 24] {
            let (r, g) = period.split(k);
            for (s, &x) in track.fasteners.iter().enumerate() {
                let direct = (-C64::i() * 2.0 * PI * k as f64 * x / track.bay_length).exp();
                assert!(
                    (period.rows[r][s] * g - direct).norm() < 1e-12,
                    "k = {k}, s = {s}"
                );
            }
        }
        let mut uneven = track.clone();
        uneven.fasteners = vec![0.2, 0.9, 1.5, 2.3, 2.9, 3.6, 4.1, 4.9, 5.5, 6.2];
        assert!(SeatPeriod::of(&uneven).is_none());
    }

    /// The P × P table and the per-target solves are two evaluations of the same harmonics.
    #[test]
    fn the_periodic_table_gives_the_harmonics_of_the_per_target_solves() {
        let track = table1_track(Foundation::Slab);
        let seats = table1_seats(&track, 1000.0);
        let xp = [0.0, 4.5];
        for loading in [Loading::Symmetric, Loading::Antisymmetric] {
            let req = ReceptanceRequest {
                track: &track,
                seats: Some(&seats),
                speed: 350.0 / 3.6,
                loading,
                x_primes: &xp,
                j_max: 6,
                probes: &[],
                quadrature: BetaQuadrature::default(),
            };
            let grid = LoadFrequencyGrid {
                bays_per_period: 8,
                count: 400,
            };
            let periodic = FoldedGrid::new(&req, grid);
            let mut general = FoldedGrid::new(&req, grid);
            general.period = None;
            let nj = 2 * req.j_max + 1;
            for seg in [-30i64, 0, 17, 250, 399] {
                let targets = periodic.targets(seg);
                let period = periodic.period.as_ref().expect("uniform seats");
                assert!(
                    period.cheaper_than(targets.len(), track.fasteners.len(), nj),
                    "segment {seg}: {} targets take the per-target solves",
                    targets.len()
                );
                let mut scratch = NodeScratch::default();
                for bn in [-0.41, -0.05, 0.2, 0.48] {
                    let mut a = vec![C64::new(0.0, 0.0); targets.len() * nj];
                    let mut b = a.clone();
                    periodic
                        .node_harmonics(seg, &targets, bn, &mut scratch, &mut a)
                        .unwrap();
                    general
                        .node_harmonics(seg, &targets, bn, &mut scratch, &mut b)
                        .unwrap();
                    let scale = b.iter().map(|v| v.norm()).fold(0.0, f64::max);
                    let err = a
                        .iter()
                        .zip(&b)
                        .map(|(x, y)| (x - y).norm())
                        .fold(0.0, f64::max);
                    assert!(
                        err <= 1e-10 * scale,
                        "segment {seg}, b = {bn}: {err:e} of {scale:e}"
                    );
                }
            }
        }
    }
}
