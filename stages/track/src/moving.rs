//! Moving harmonic loads: receptances of the periodic track by the wavenumber integral.
//!
//! For a load `p0 e^{iΩt}` on rail 1 moving at speed `c`, at `X = x0 + ct` at time t, the rail
//! displacement at `X + x'` is `Q(x', X, Ω) p0 e^{iΩt}` (Eq. 1) with (Eqs. 2–3)
//!
//! `Q(x', X, Ω) = Σ_j Q̃_j(x', Ω) e^{−i2πj(X + x')/L}`, `Q̃_j(x', Ω) = (1/2π) ∫ Q̂_j(β, Ω) e^{iβx'} dβ`,
//!
//! and `Q̂_j(β, Ω) = A_j(β, Ω − cβ)`: the travelling-wave space harmonics of [`crate::periodic`]
//! evaluated on the line `ω = Ω − cβ` (substitute the spectrum of Eq. 6 into the inverse time
//! transform). Without harmonic truncation, the same integral gives directly
//!
//! `Q(x', X, Ω) = (1/2π) ∫ w(X + x'; β, Ω − cβ) e^{−iβX} dβ`,
//!
//! used here at a few "probe" load positions for exact receptances. `c = 0` is the stationary load.
//!
//! The β integral is done by adaptive Gauss–Kronrod quadrature on `[−B, B]` with narrow panels in
//! the core, where the rail waves propagate with low decay and the integrand has sharp peaks, a
//! breakpoint at `β = Ω/c` (where ω changes sign and the hysteretic damping jumps), geometric
//! panels outside. The slowly decaying, oscillating free-rail part of the `j = 0` terms,
//! `A_0 ~ 1/(K β²)` with `K = κGA* − ρA c²` (for a moving load ω ≈ −cβ at large β), is
//! subtracted as `h(β) = K̄⁻¹ / ((β − b_s)² + a²)`, `b_s = −ρAΩc/K̄`, and added back through its
//! exact transform `(1/2π)∫ h e^{iβx'} dβ = K̄⁻¹ e^{i b_s x'} e^{−a|x'|} / (2a)`. `K̄⁻¹` is the mean
//! of `1/K` on the two sides of `β = Ω/c`; the remainder decays like `η_r/β²` with opposite signs
//! on the two tails (which cancel at x' = 0) and like `1/β⁴` otherwise, so truncating at `|β| = B`
//! costs `O(η_r/B²)` relative.

use crate::periodic::{harmonic_phases, Foundation, Loading, SeatModes, Track};
use num_complex::Complex64 as C64;
use rnpipe_numerics::quadrature::{integrate_adaptive, AdaptiveOptions, QuadratureStats};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Numerical controls of the β integral.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BetaQuadrature {
    /// Relative tolerance of the adaptive quadrature (on the largest component).
    pub rel_tol: f64,
    /// Panel width in the core region (rad/m).
    pub core_panel: f64,
    /// Number of Brillouin zones `2π/L` added to the free-rail wavenumber for the core half-width.
    pub core_zones: f64,
    /// Truncation |β| ≤ B (rad/m) of the integral (tail added analytically).
    pub beta_max: f64,
    /// Panel limit per integral.
    pub max_panels: usize,
}

impl Default for BetaQuadrature {
    fn default() -> Self {
        Self {
            rel_tol: 1e-6,
            core_panel: 0.3,
            core_zones: 5.0,
            beta_max: 300.0,
            max_panels: 40_000,
        }
    }
}

/// What to compute at one load frequency.
#[derive(Clone, Debug)]
pub struct ReceptanceRequest<'a> {
    /// The track.
    pub track: &'a Track,
    /// Slab modes at the seats (slab foundation only).
    pub seats: Option<&'a SeatModes>,
    /// Load speed c (m/s); 0 for a stationary load.
    pub speed: f64,
    /// Loading case.
    pub loading: Loading,
    /// Distances x' ahead of the load (m) at which the Fourier coefficients are wanted.
    pub x_primes: &'a [f64],
    /// Highest space-harmonic order J of `Q̃_j`, `j = −J..=J`.
    pub j_max: usize,
    /// Exact receptances `Q(x', X)` at these (x', X) pairs, without harmonic truncation.
    pub probes: &'a [(f64, f64)],
    /// Quadrature controls.
    pub quadrature: BetaQuadrature,
}

/// Result at one load frequency Ω.
#[derive(Clone, Debug, PartialEq)]
pub struct ReceptanceAt {
    /// `Q̃_j(x'_k, Ω)`, indexed `[k][j + J]` (m/N).
    pub q_tilde: Vec<Vec<C64>>,
    /// `Q(x', X, Ω)` at the probe pairs (m/N).
    pub probes: Vec<C64>,
    /// Quadrature statistics.
    pub stats: QuadratureStats,
}

fn free_wavenumber(track: &Track, omega: f64) -> f64 {
    let r = &track.rail;
    (r.mass_per_length() * omega * omega / (r.youngs_modulus * r.second_moment)).powf(0.25)
}

/// Core half-width `b_c` and truncation `B` of the β integral at load frequency Ω and speed c:
/// `b_c` is 1.3 times the free-rail wavenumber at the largest |ω| met on the core, plus
/// `core_zones` Brillouin zones; `B = max(beta_max, 3 b_c)`.
pub fn beta_limits(track: &Track, omega_load: f64, speed: f64, q: &BetaQuadrature) -> (f64, f64) {
    let zone = 2.0 * PI / track.bay_length;
    let mut bc = 1.3 * free_wavenumber(track, omega_load.abs()) + q.core_zones * zone;
    for _ in 0..6 {
        bc = 1.3 * free_wavenumber(track, omega_load.abs() + speed * bc) + q.core_zones * zone;
    }
    (bc, q.beta_max.max(3.0 * bc))
}

/// Breakpoints of the β integral for load frequency Ω and speed c.
pub fn breakpoints(track: &Track, omega_load: f64, speed: f64, q: &BetaQuadrature) -> Vec<f64> {
    let (bc, bmax) = beta_limits(track, omega_load, speed, q);
    let n_core = (2.0 * bc / q.core_panel).ceil() as usize;
    let mut bp: Vec<f64> = (0..=n_core)
        .map(|i| -bc + 2.0 * bc * i as f64 / n_core as f64)
        .collect();
    let mut b = bc;
    while b < bmax {
        b = (b * 1.5).min(bmax);
        bp.push(b);
        bp.insert(0, -b);
    }
    if speed > 0.0 {
        let b0 = omega_load / speed;
        if b0.abs() < bmax {
            bp.push(b0);
        }
    }
    bp.sort_by(f64::total_cmp);
    bp.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    bp
}

/// Spectral frequencies this close to zero are moved off it (rad/s): the free-rail closed forms
/// are singular at ω = 0 (the supported track is not).
const OMEGA_FLOOR: f64 = 1e-3;

/// Stationary receptances `Q(x', X, Ω)` at the probe pairs by folding the wavenumber integral
/// onto one Brillouin zone (a second, independent route to the c = 0 case).
///
/// A point load at X is `δ(x − X) = (L/2π) ∫_{−π/L}^{π/L} Σ_J e^{ibJL} δ(x − X − JL) db`: an array
/// of phased point loads, whose free-rail response is the lattice sum `S(x − X; b)`. With the
/// pad forces from `[I/k_p* + R(b) + H] F = S(x_s − X; b)`, the rail displacement is
/// `w(x) = (L/2π) ∫ [S(x − X; b) − Σ_s F_s S(x − x_s; b)] db`. The integrand is 2π/L-periodic in b
/// and has only the two folded Bloch-wave peaks per zone, so it needs far fewer evaluations than
/// the integral over the whole β line.
pub fn stationary_probes(req: &ReceptanceRequest<'_>, omega: f64) -> (Vec<C64>, QuadratureStats) {
    let track = req.track;
    let l = track.bay_length;
    let zone = PI / l;
    let n_panels = 32;
    let bp: Vec<f64> = (0..=n_panels)
        .map(|i| -zone + 2.0 * zone * i as f64 / n_panels as f64)
        .collect();
    let ys: Vec<f64> = req.probes.iter().map(|(xp, x)| x + xp).collect();
    // Probes grouped by load position X: one factorisation per b, one solve per distinct X.
    let mut loads: Vec<f64> = vec![];
    for (_, x) in req.probes {
        if !loads.iter().any(|v| v == x) {
            loads.push(*x);
        }
    }
    let integrand = |b: f64, out: &mut [C64]| {
        let per_load =
            track.array_load_displacements(b, omega, req.loading, req.seats, &loads, &ys);
        for (p, (_, x)) in req.probes.iter().enumerate() {
            let li = loads.iter().position(|v| v == x).expect("grouped above");
            out[p] = per_load[li][p] * (l / (2.0 * PI));
        }
    };
    let opts = AdaptiveOptions {
        rel_tol: req.quadrature.rel_tol,
        abs_tol: 0.0,
        max_panels: req.quadrature.max_panels,
    };
    let (v, stats) = integrate_adaptive(integrand, &bp, req.probes.len(), opts);
    (v, stats)
}

/// `Q̃_j(x', Ω)` and probe receptances at one load frequency `omega_load` (rad/s).
pub fn receptance_at(req: &ReceptanceRequest<'_>, omega_load: f64) -> ReceptanceAt {
    let track = req.track;
    if req.speed == 0.0 && req.x_primes.is_empty() && track.foundation != Foundation::Continuous {
        let (probes, stats) = stationary_probes(req, omega_load);
        return ReceptanceAt {
            q_tilde: vec![],
            probes,
            stats,
        };
    }
    receptance_on_line(req, omega_load)
}

/// [`receptance_at`] by the integral over the whole β line (any speed; no zone folding).
pub fn receptance_on_line(req: &ReceptanceRequest<'_>, omega_load: f64) -> ReceptanceAt {
    let track = req.track;
    let nj = 2 * req.j_max + 1;
    let nx = req.x_primes.len();
    let dim = nx * nj + req.probes.len();
    let phases = harmonic_phases(track, req.j_max);
    let bp = breakpoints(track, omega_load, req.speed, &req.quadrature);
    let (_, bmax) = beta_limits(track, omega_load, req.speed, &req.quadrature);
    let sub = Asymptote::new(track, omega_load, req.speed, bmax);
    let integrand = line_integrand(req, omega_load, &sub, &phases);
    let opts = AdaptiveOptions {
        rel_tol: req.quadrature.rel_tol,
        abs_tol: 0.0,
        max_panels: req.quadrature.max_panels,
    };
    let (mut v, stats) = integrate_adaptive(integrand, &bp, dim, opts);
    for (k, &xp) in req.x_primes.iter().enumerate() {
        v[k * nj + req.j_max] += sub.transform(xp);
    }
    for (p, &(xp, _)) in req.probes.iter().enumerate() {
        v[nx * nj + p] += sub.transform(xp);
    }
    let q_tilde = (0..nx).map(|k| v[k * nj..(k + 1) * nj].to_vec()).collect();
    ReceptanceAt {
        q_tilde,
        probes: v[nx * nj..].to_vec(),
        stats,
    }
}

/// The integrand of [`receptance_on_line`] at β: `(1/2π) [A_j(β, Ω − cβ) − δ_j0 h(β)] e^{iβx'}` for
/// every x' and j (`[k][j + J]` flattened), then the probes' `(1/2π) [w e^{−iβX} − h e^{iβx'}]`.
pub(crate) fn line_integrand<'a>(
    req: &'a ReceptanceRequest<'a>,
    omega_load: f64,
    sub: &'a Asymptote,
    phases: &'a [Vec<C64>],
) -> impl FnMut(f64, &mut [C64]) + 'a {
    let track = req.track;
    let nj = 2 * req.j_max + 1;
    let nx = req.x_primes.len();
    let inv2pi = 1.0 / (2.0 * PI);
    let mut a = vec![C64::new(0.0, 0.0); nj];
    let probe_y: Vec<f64> = req.probes.iter().map(|(xp, x)| x + xp).collect();
    move |beta: f64, out: &mut [C64]| {
        let sol = line_harmonics(req, omega_load, sub, phases, beta, &mut a);
        let h = sub.h(beta);
        for (k, &xp) in req.x_primes.iter().enumerate() {
            let e = (C64::i() * beta * xp).exp() * inv2pi;
            for jj in 0..nj {
                out[k * nj + jj] = a[jj] * e;
            }
        }
        if !req.probes.is_empty() {
            let ws = sol.rail_displacements(track, &probe_y);
            for (p, &(xp, x_load)) in req.probes.iter().enumerate() {
                let w = ws[p] * (-C64::i() * beta * x_load).exp();
                out[nx * nj + p] = (w - h * (C64::i() * beta * xp).exp()) * inv2pi;
            }
        }
    }
}

/// `A_j(β, Ω − cβ) − δ_j0 h(β)` into `a` (`j + J`), and the Floquet solution at β: the part of
/// the line integrand before the factor `e^{iβx'}`.
pub(crate) fn line_harmonics(
    req: &ReceptanceRequest<'_>,
    omega_load: f64,
    sub: &Asymptote,
    phases: &[Vec<C64>],
    beta: f64,
    a: &mut [C64],
) -> crate::periodic::FloquetSolution {
    let track = req.track;
    let omega = floored(omega_load - req.speed * beta);
    let sol = track.solve(beta, omega, req.loading, req.seats);
    sol.harmonics(track, req.j_max, phases, a);
    a[req.j_max] -= sub.h(beta);
    sol
}

/// ω moved off zero by [`OMEGA_FLOOR`], keeping its sign.
pub(crate) fn floored(omega: f64) -> f64 {
    if omega.abs() < OMEGA_FLOOR {
        if omega < 0.0 {
            -OMEGA_FLOOR
        } else {
            OMEGA_FLOOR
        }
    } else {
        omega
    }
}

/// The subtracted free-rail asymptote `h(β) = K̄⁻¹ / ((β − b_s)² + a²)` (see the module docs).
pub(crate) struct Asymptote {
    inv_k: C64,
    shift: f64,
    a: f64,
}

impl Asymptote {
    /// The asymptote at load frequency Ω and speed c for the integral truncated at |β| ≤ `bmax`.
    pub(crate) fn new(track: &Track, omega_load: f64, speed: f64, bmax: f64) -> Self {
        let r = &track.rail;
        let ra_c2 = r.mass_per_length() * speed * speed;
        let k = |sg: f64| r.at(sg).kga - ra_c2;
        let inv_k = if speed == 0.0 {
            1.0 / k(omega_load)
        } else {
            0.5 * (1.0 / k(1.0) + 1.0 / k(-1.0))
        };
        let shift = -r.mass_per_length() * omega_load * speed / inv_k.inv().re;
        // Width of the order of the core region: h is smooth on the panels.
        let a = bmax.sqrt().max(5.0);
        Asymptote { inv_k, shift, a }
    }
    pub(crate) fn h(&self, beta: f64) -> C64 {
        self.inv_k / ((beta - self.shift).powi(2) + self.a * self.a)
    }
    pub(crate) fn transform(&self, xp: f64) -> C64 {
        self.inv_k * (C64::i() * self.shift * xp).exp() * (-self.a * xp.abs()).exp()
            / (2.0 * self.a)
    }
}

/// `Q(x', X, Ω) = Σ_j Q̃_j(x', Ω) e^{−i2πj(X + x')/L}` from the coefficients of one x' (Eq. 2).
pub fn receptance_from_coefficients(
    q_tilde: &[C64],
    x_prime: f64,
    x_load: f64,
    bay_length: f64,
) -> C64 {
    let j_max = (q_tilde.len() - 1) / 2;
    q_tilde
        .iter()
        .enumerate()
        .map(|(jj, q)| {
            let j = jj as f64 - j_max as f64;
            q * (-C64::i() * 2.0 * PI * j * (x_load + x_prime) / bay_length).exp()
        })
        .sum()
}
