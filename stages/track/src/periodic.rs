//! The infinitely long periodic track under a travelling-wave load: Floquet solution per (β, ω).
//!
//! A load `e^{i(ωt + βx)}` on rail 1 (the paper's convention; see `shared/notes/track-periodic.md`).
//! Floquet: the pad force of fastener `s` in bay `J` is `F_s e^{iβJL}` (pad compressed positive).
//! Compatibility at the S seats of bay 0, `F_s = k_p* (w_rail(x_s) − u_slab(s))`, gives
//!
//! `[I/k_p* + R(β, ω) + H(ω)] F = e^{iβ x_s} / D(β, ω)`,
//!
//! with the lattice sum of the free rail Green's function `g` (see [`crate::timoshenko`])
//!
//! `R_ss' = S(x_s − x_s')`, `S(y) = Σ_J e^{iβJL} g(y − JL) = (1/L) Σ_j e^{iβ_j y} / D(β_j)`,
//!
//! summed in closed form as two geometric series per free wave (`y ∈ [0, L)`):
//!
//! `S(y) = Σ_n c_n [ e^{i p_n y} / (1 − e^{i(p_n − β)L}) + e^{−i p_n y} e^{i(β + p_n)L} / (1 − e^{i(β + p_n)L}) ]`,
//!
//! and `S(y + mL) = e^{iβmL} S(y)`. `H` is the receptance of the slab of bay 0 between the seats
//! of rail 1, including the forces at the rail-2 seats (`±F`, symmetric/antisymmetric loading):
//!
//! `H_ss' = Σ_m φ_m(s, 1) [φ_m(s', 1) ± φ_m(s', 2)] / (ω_m*² − ω²)` (mass-normalised modes).
//!
//! The rail response is `w(x) = e^{iβx}/D(β) − Σ_s F_s S(x − x_s) = Σ_j A_j e^{iβ_j x}` with the
//! space harmonics `A_j = δ_j0 / D(β) − (1 / (L D(β_j))) Σ_s F_s e^{−iβ_j x_s}`, `β_j = β − 2πj/L`.

use crate::slab_modes::SlabModes;
use crate::timoshenko::{sign, FreeWaves, Rail, RailAt};
use nalgebra::DMatrix;
use num_complex::Complex64 as C64;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The LU factorisation of a seat system ([`Track::seat_system`]).
pub type SeatLu = rnpipe_numerics::small_lu::SmallLu;

/// How the fasteners are supported.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Foundation {
    /// Fasteners on finite slabs on the CA layer (the default).
    Slab,
    /// Fasteners on a rigid base.
    Rigid,
    /// Pads smeared into a continuous elastic support `k_p / d` on a rigid base.
    Continuous,
}

/// The loading of the two rails.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Loading {
    /// Both rails loaded in phase (`0.5 (z_R + z_L)` roughness).
    Symmetric,
    /// Rails loaded in anti-phase (`0.5 (z_R − z_L)` roughness).
    Antisymmetric,
}

impl Loading {
    /// Sign of the rail-2 load relative to rail 1.
    pub fn sign(self) -> f64 {
        match self {
            Loading::Symmetric => 1.0,
            Loading::Antisymmetric => -1.0,
        }
    }
    /// Short name used in artifacts and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Loading::Symmetric => "sym",
            Loading::Antisymmetric => "anti",
        }
    }
}

/// The periodic track (one rail is described; the other is its mirror image).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Track {
    /// The rail.
    pub rail: Rail,
    /// Vertical pad stiffness k_p (N/m).
    pub pad_stiffness: f64,
    /// Pad loss factor η_p.
    pub pad_loss_factor: f64,
    /// Track period L (m).
    pub bay_length: f64,
    /// Fastener positions x_s in bay 0, `0 ≤ x_s < L` (m), ascending.
    pub fasteners: Vec<f64>,
    /// Lateral positions of rail 1 and rail 2 on the slab (m from the slab centre line).
    pub rail_y: [f64; 2],
    /// Support model.
    pub foundation: Foundation,
}

impl Track {
    /// Mean fastener spacing d = L / S (m).
    pub fn fastener_spacing(&self) -> f64 {
        self.bay_length / self.fasteners.len() as f64
    }

    /// Complex pad stiffness `k_p (1 + iη_p sgn ω)`.
    pub fn pad(&self, omega: f64) -> C64 {
        C64::new(
            self.pad_stiffness,
            self.pad_stiffness * self.pad_loss_factor * sign(omega),
        )
    }
}

/// Slab modal data reduced to what the seats see.
#[derive(Clone, Debug)]
pub struct SeatModes {
    /// Free-plate ω_m² of the retained modes.
    pub omega2_free: Vec<f64>,
    /// Foundation term `k_c / (ρ_s h_s)` (rad²/s²) and the loss factors of CA layer and slab.
    pub ca_omega2: f64,
    /// CA layer loss factor η_c.
    pub ca_loss_factor: f64,
    /// Slab material loss factor.
    pub slab_loss_factor: f64,
    /// Per case, the loaded dynamic modes and their outer products `φ_m(a, 1) ψ_m(b)` with
    /// `ψ_m = φ_m(·, 1) ± φ_m(·, 2)` (column-major S × S), the terms of `H` in
    /// [`SeatModes::seat_receptance`]. Modes antisymmetric across the track carry no force under
    /// symmetric loading (and vice versa) and are left out.
    pub outer: [Vec<(usize, Vec<f64>)>; 2],
    /// Quasi-static (residual) receptance of the modes above the cut-off, `[case][ω > 0, ω < 0]`:
    /// `Σ_{m > M} φ_m(s, 1) ψ_m(s') / ω_m*²` (mode-acceleration correction; the dynamic term of
    /// those modes, `ω²/ω_m*²` smaller, is neglected).
    pub residual: [[DMatrix<C64>; 2]; 2],
    /// When every outer product is symmetric (to 1e-8 of its largest entry: a slab and rails
    /// symmetric about the track's centre line, whose modes are even or odd across it, to the
    /// eigensolver's 1e-10), the seat pairs (a, b), a ≤ b, and the symmetric parts of the outer
    /// products of `outer` on them: `H` is summed on the triangle, half the work.
    triangle: Option<Triangle>,
}

/// The upper triangle of the seat matrices: its `(a, b)` pairs and, per case, each retained
/// mode's outer product on them.
#[derive(Clone, Debug)]
struct Triangle {
    pairs: Vec<(usize, usize)>,
    packed: [Vec<Vec<f64>>; 2],
}

impl Triangle {
    /// The triangle of the symmetric parts of `outer` (S × S, column-major) if every matrix is
    /// symmetric to 1e-8 of its largest entry (the rest is the eigensolver's noise).
    fn of(outer: &[Vec<(usize, Vec<f64>)>; 2], s: usize) -> Option<Triangle> {
        let pairs: Vec<(usize, usize)> =
            (0..s).flat_map(|b| (0..=b).map(move |a| (a, b))).collect();
        let symmetric = outer.iter().flatten().all(|(_, o)| {
            let scale = o.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            pairs
                .iter()
                .all(|&(a, b)| (o[a + b * s] - o[b + a * s]).abs() <= 1e-8 * scale)
        });
        symmetric.then(|| Triangle {
            packed: std::array::from_fn(|case| {
                outer[case]
                    .iter()
                    .map(|(_, o)| {
                        pairs
                            .iter()
                            .map(|&(a, b)| 0.5 * (o[a + b * s] + o[b + a * s]))
                            .collect()
                    })
                    .collect()
            }),
            pairs,
        })
    }
}

impl SeatModes {
    /// Evaluate the free-plate modes at the seats; modes above `dynamic_max_hz` (free-plate
    /// frequency) enter only through the quasi-static residual.
    pub fn new(
        track: &Track,
        modes: &SlabModes,
        ca_stiffness: f64,
        ca_loss: f64,
        slab_loss: f64,
        dynamic_max_hz: f64,
    ) -> Self {
        let n = modes.len();
        let mut phi1 = vec![vec![0.0; track.fasteners.len()]; n];
        let mut phi2 = phi1.clone();
        for (s, &x) in track.fasteners.iter().enumerate() {
            let a = modes.shapes_at(x, track.rail_y[0]);
            let b = modes.shapes_at(x, track.rail_y[1]);
            for m in 0..n {
                phi1[m][s] = a[m];
                phi2[m][s] = b[m];
            }
        }
        let combine = |sgn: f64| -> Vec<Vec<f64>> {
            (0..n)
                .map(|m| {
                    phi1[m]
                        .iter()
                        .zip(&phi2[m])
                        .map(|(a, b)| a + sgn * b)
                        .collect()
                })
                .collect()
        };
        let coupled = [combine(1.0), combine(-1.0)];
        let ca_omega2 = ca_stiffness / modes.mass_per_area;
        let w2_cut = (2.0 * PI * dynamic_max_hz).powi(2);
        let keep = modes
            .omega2_free
            .iter()
            .take_while(|&&w2| w2 <= w2_cut)
            .count();
        let s = track.fasteners.len();
        let residual = [0usize, 1].map(|case| {
            [1.0, -1.0].map(|sg: f64| {
                let mut r = DMatrix::<C64>::zeros(s, s);
                for m in keep..n {
                    let w2 = C64::new(modes.omega2_free[m], modes.omega2_free[m] * slab_loss * sg)
                        + C64::new(ca_omega2, ca_omega2 * ca_loss * sg);
                    for a in 0..s {
                        for b in 0..s {
                            r[(a, b)] += phi1[m][a] * coupled[case][m][b] / w2;
                        }
                    }
                }
                r
            })
        });
        let outer = [0usize, 1].map(|case| {
            (0..keep)
                .filter(|&m| {
                    let scale = phi1[m].iter().map(|v| v.abs()).fold(0.0, f64::max);
                    coupled[case][m].iter().any(|v| v.abs() > 1e-9 * scale)
                })
                .map(|m| {
                    let mut o = vec![0.0; s * s];
                    for b in 0..s {
                        for a in 0..s {
                            o[a + b * s] = phi1[m][a] * coupled[case][m][b];
                        }
                    }
                    (m, o)
                })
                .collect()
        });
        SeatModes {
            triangle: Triangle::of(&outer, s),
            outer,
            omega2_free: modes.omega2_free[..keep].to_vec(),
            ca_omega2,
            ca_loss_factor: ca_loss,
            slab_loss_factor: slab_loss,
            residual,
        }
    }

    /// The seat receptance matrix `H(ω)` (m/N), S × S column-major, into `h` (overwritten):
    /// the residual plus `Σ_m outer_m / (ω_m*² − ω²)`, real and imaginary parts summed apart
    /// (real axpys, which vectorise), on the triangle when there is one.
    pub fn seat_receptance(&self, omega: f64, loading: Loading, h: &mut [C64]) {
        let case = if loading == Loading::Symmetric { 0 } else { 1 };
        let sg = sign(omega);
        let residual = &self.residual[case][if sg < 0.0 { 1 } else { 0 }];
        h.copy_from_slice(residual.as_slice());
        let s = residual.nrows();
        let foundation = C64::new(self.ca_omega2, self.ca_omega2 * self.ca_loss_factor * sg);
        let poles: Vec<C64> = self.outer[case]
            .iter()
            .map(|(m, _)| {
                let w2 = C64::new(
                    self.omega2_free[*m],
                    self.omega2_free[*m] * self.slab_loss_factor * sg,
                );
                (w2 + foundation - omega * omega).inv()
            })
            .collect();
        match &self.triangle {
            Some(tri) => {
                let terms = tri.packed[case].iter().map(Vec::as_slice);
                let sums = weighted_sum(&poles, terms, tri.pairs.len());
                for (&(a, b), v) in tri.pairs.iter().zip(sums) {
                    h[a + b * s] += v;
                    if a != b {
                        h[b + a * s] += v;
                    }
                }
            }
            None => {
                let terms = self.outer[case].iter().map(|(_, o)| o.as_slice());
                for (hk, v) in h.iter_mut().zip(weighted_sum(&poles, terms, s * s)) {
                    *hk += v;
                }
            }
        }
    }
}

/// `Σ_m w_m t_m` of real vectors `t_m` (length n) with complex weights, the real and imaginary
/// parts summed apart: real axpys, which vectorise.
fn weighted_sum<'a>(
    weights: &[C64],
    terms: impl Iterator<Item = &'a [f64]>,
    n: usize,
) -> impl Iterator<Item = C64> {
    let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
    for (w, t) in weights.iter().zip(terms) {
        for ((r, i), t) in re.iter_mut().zip(im.iter_mut()).zip(t) {
            *r += w.re * t;
            *i += w.im * t;
        }
    }
    re.into_iter().zip(im).map(|(r, i)| C64::new(r, i))
}

/// The closed-form lattice sum `S(y) = Σ_J e^{iβJL} g(y − JL)` for one (β, ω).
#[derive(Clone, Copy, Debug)]
pub struct LatticeSum {
    waves: FreeWaves,
    alpha: [C64; 2],
    gamma: [C64; 2],
    period: f64,
    /// `e^{iβL}`, for the Floquet shift of `y` outside `[0, L)`.
    shift: C64,
}

impl LatticeSum {
    /// Prepare the geometric-series factors.
    pub fn new(waves: FreeWaves, beta: f64, period: f64) -> Self {
        let i = C64::i();
        let mut alpha = [C64::new(0.0, 0.0); 2];
        let mut gamma = [C64::new(0.0, 0.0); 2];
        for n in 0..2 {
            let p = waves.p[n];
            alpha[n] = waves.c[n] / (1.0 - (i * (p - beta) * period).exp());
            let e = (i * (p + beta) * period).exp();
            gamma[n] = waves.c[n] * e / (1.0 - e);
        }
        let shift = (i * beta * period).exp();
        LatticeSum {
            waves,
            alpha,
            gamma,
            period,
            shift,
        }
    }

    /// `S(jΔ)`, j = 0..n, on `[0, L)` (nΔ ≤ L): the exponentials `e^{±ip jΔ}` as powers of
    /// `e^{±ipΔ}`, two exponentials for all n points instead of two per point (within a few
    /// ulps of [`Self::eval`] each, tested).
    pub fn eval_steps(&self, step: f64, n: usize) -> Vec<C64> {
        let i = C64::i();
        let mut out = vec![C64::new(0.0, 0.0); n];
        for k in 0..2 {
            let z = (i * self.waves.p[k] * step).exp();
            let w = (-i * self.waves.p[k] * step).exp();
            let (mut zj, mut wj) = (C64::new(1.0, 0.0), C64::new(1.0, 0.0));
            for o in out.iter_mut() {
                *o += self.alpha[k] * zj + self.gamma[k] * wj;
                zj *= z;
                wj *= w;
            }
        }
        out
    }

    /// `S(y)` for any real y.
    pub fn eval(&self, y: f64) -> C64 {
        let m = (y / self.period).floor();
        let y0 = y - m * self.period;
        let i = C64::i();
        let mut s = C64::new(0.0, 0.0);
        for n in 0..2 {
            let e = (i * self.waves.p[n] * y0).exp();
            s += self.alpha[n] * e + self.gamma[n] / e;
        }
        match m as i64 {
            0 => s,
            -1 => s / self.shift,
            1 => s * self.shift,
            k => s * self.shift.powi(k as i32),
        }
    }
}

/// The Floquet solution at one (β, ω).
#[derive(Clone, Debug)]
pub struct FloquetSolution {
    /// Wavenumber β of the load (rad/m).
    pub beta: f64,
    /// Spectral angular frequency ω (rad/s).
    pub omega: f64,
    /// `1 / D(β, ω)` (m²/N... per unit distributed load), the free-rail response to the load.
    pub inv_d0: C64,
    /// Pad forces `F_s` of bay 0 (empty for the continuous foundation).
    pub forces: Vec<C64>,
    /// The seats' phases `e^{iβx_s}` (empty for the continuous foundation).
    phases: Vec<C64>,
    rail: RailAt,
    lattice: Option<LatticeSum>,
}

impl Track {
    /// Solve the periodic problem for the travelling-wave load `e^{i(ωt + βx)}` on rail 1.
    /// `seats` is required for the slab foundation.
    pub fn solve(
        &self,
        beta: f64,
        omega: f64,
        loading: Loading,
        seats: Option<&SeatModes>,
    ) -> FloquetSolution {
        let rail = self.rail.at(omega);
        let d0 = rail.dynamic_stiffness(beta);
        if self.foundation == Foundation::Continuous {
            let kf = self.pad(omega) / self.fastener_spacing();
            return FloquetSolution {
                beta,
                omega,
                inv_d0: 1.0 / (d0 + kf),
                forces: vec![],
                phases: vec![],
                rail,
                lattice: None,
            };
        }
        let lattice = LatticeSum::new(rail.free_waves(), beta, self.bay_length);
        let lu = self.factorised_system(&lattice, omega, loading, seats);
        let s = self.fasteners.len();
        let inv_d0 = 1.0 / d0;
        let phases = self.seat_phases(C64::new(beta, 0.0));
        let mut forces: Vec<C64> = phases.iter().map(|e| e * inv_d0).collect();
        if !lu.solve_mut(&mut forces) {
            forces = vec![C64::new(f64::NAN, 0.0); s];
        }
        FloquetSolution {
            beta,
            omega,
            inv_d0,
            forces,
            phases,
            rail,
            lattice: Some(lattice),
        }
    }

    /// Rail displacement at `ys` under phased arrays of unit point loads at `X + JL` with weights
    /// `e^{ibJL}`, one array per entry of `loads` (the Brillouin-zone form of a point load, used by
    /// [`crate::moving::stationary_probes`]): `w(y) = S(y − X; b) − Σ_s F_s S(y − x_s; b)` with
    /// `[I/k_p* + R(b) + H] F = S(x_s − X; b)`. Discrete foundations only.
    pub fn array_load_displacements(
        &self,
        b: f64,
        omega: f64,
        loading: Loading,
        seats: Option<&SeatModes>,
        loads: &[f64],
        ys: &[f64],
    ) -> Vec<Vec<C64>> {
        let rail = self.rail.at(omega);
        let lattice = LatticeSum::new(rail.free_waves(), b, self.bay_length);
        let lu = self.factorised_system(&lattice, omega, loading, seats);
        let s = self.fasteners.len();
        let phases = self.seat_phases(C64::new(b, 0.0));
        loads
            .iter()
            .map(|&x_load| {
                let rhs: Vec<C64> = self
                    .fasteners
                    .iter()
                    .map(|&x| lattice.eval(x - x_load))
                    .collect();
                let forces = lu
                    .solve(&rhs)
                    .unwrap_or_else(|| vec![C64::new(f64::NAN, 0.0); s]);
                let sol = FloquetSolution {
                    beta: b,
                    omega,
                    inv_d0: C64::new(0.0, 0.0),
                    forces,
                    phases: phases.clone(),
                    rail,
                    lattice: Some(lattice),
                };
                let pads = sol.rail_displacements(self, ys);
                ys.iter()
                    .zip(pads)
                    .map(|(y, w)| lattice.eval(y - x_load) + w)
                    .collect()
            })
            .collect()
    }

    /// The seat system `I/k_p* + R(b, ω) + H(ω)` at one point, LU-factorised, and the rail at ω
    /// (discrete foundations). `R` is 2π/L-periodic in the wavenumber, so this one factorisation
    /// serves the travelling-wave loads of every `β = b + 2πm/L` at the same ω: they differ only
    /// in the right-hand side `e^{iβx_s}/D(β, ω)` (see [`crate::folded`]). The right-hand sides
    /// are solved for, not multiplied by an inverse: near b = ω = 0 the free-rail term of R is
    /// large and the pad forces are a small difference that only the solve keeps accurate.
    pub fn seat_system(
        &self,
        b: f64,
        omega: f64,
        loading: Loading,
        seats: Option<&SeatModes>,
    ) -> (SeatLu, RailAt) {
        let rail = self.rail.at(omega);
        let lattice = LatticeSum::new(rail.free_waves(), b, self.bay_length);
        (
            self.factorised_system(&lattice, omega, loading, seats),
            rail,
        )
    }

    /// `R(β, ω)`, the rail's lattice sums between seats, added to `m` (S × S, column-major):
    /// each distinct difference `x_s − x_s'` evaluated once.
    fn add_lattice(&self, lattice: &LatticeSum, m: &mut [C64]) {
        let s = self.fasteners.len();
        let mut uniq: Vec<(f64, C64)> = Vec::with_capacity(2 * s);
        for a in 0..s {
            for b in 0..s {
                let d = self.fasteners[a] - self.fasteners[b];
                let v = match uniq.iter().find(|(u, _)| (u - d).abs() < 1e-12) {
                    Some(&(_, v)) => v,
                    None => {
                        let v = lattice.eval(d);
                        uniq.push((d, v));
                        v
                    }
                };
                m[a + b * s] += v;
            }
        }
    }

    /// [`Self::add_lattice`] for seats Δ apart around the bay (L = SΔ): `x_a − x_b` is
    /// `(a − b)Δ`, folded into `[0, L)` as `(a − b)Δ` or `(S + a − b)Δ` one period back, and
    /// the S values come from [`LatticeSum::eval_steps`].
    fn add_lattice_uniform(&self, lattice: &LatticeSum, step: f64, m: &mut [C64]) {
        let s = self.fasteners.len();
        let v = lattice.eval_steps(step, s);
        let back: Vec<C64> = v.iter().map(|x| x / lattice.shift).collect();
        for (b, col) in m.chunks_exact_mut(s).enumerate() {
            for (a, e) in col.iter_mut().enumerate() {
                *e += if a >= b { v[a - b] } else { back[s + a - b] };
            }
        }
    }

    /// `e^{ip x_s}` at every seat: for seats Δ apart ([`Self::uniform_step`]) as
    /// `e^{ip x_0}` times powers of `e^{ipΔ}`, two exponentials for all S (within a few ulps
    /// per seat of the direct ones, tested), else one per seat.
    pub fn seat_phases(&self, p: C64) -> Vec<C64> {
        let i = C64::i();
        let Some(step) = self.uniform_step() else {
            return self.fasteners.iter().map(|&x| (i * p * x).exp()).collect();
        };
        let z = (i * p * step).exp();
        let mut e = (i * p * self.fasteners[0]).exp();
        (0..self.fasteners.len())
            .map(|_| {
                let out = e;
                e *= z;
                out
            })
            .collect()
    }

    /// Δ when the seats lie Δ = L/S apart (`x_s = x_0 + sΔ`, the default track), for
    /// [`LatticeSum::eval_steps`]; `None` for any other layout.
    fn uniform_step(&self) -> Option<f64> {
        let s = self.fasteners.len();
        let step = self.bay_length / s as f64;
        let x0 = *self.fasteners.first()?;
        let uniform = (0..s)
            .all(|k| (self.fasteners[k] - (x0 + k as f64 * step)).abs() <= 1e-12 * self.bay_length);
        (s >= 2 && uniform).then_some(step)
    }

    /// `I/k_p* + R(β, ω) + H(ω)` for the discrete foundations, factorised.
    fn factorised_system(
        &self,
        lattice: &LatticeSum,
        omega: f64,
        loading: Loading,
        seats: Option<&SeatModes>,
    ) -> SeatLu {
        let s = self.fasteners.len();
        let mut m = vec![C64::new(0.0, 0.0); s * s];
        if let (Foundation::Slab, Some(seats)) = (self.foundation, seats) {
            seats.seat_receptance(omega, loading, &mut m);
        }
        let kp_inv = 1.0 / self.pad(omega);
        match self.uniform_step() {
            Some(step) => self.add_lattice_uniform(lattice, step, &mut m),
            None => self.add_lattice(lattice, &mut m),
        }
        for a in 0..s {
            m[a + a * s] += kp_inv;
        }
        SeatLu::new(s, m)
    }
}

impl FloquetSolution {
    /// Rail displacement `w(x)` of rail 1 (closed form, no harmonic truncation).
    pub fn rail_displacement(&self, track: &Track, x: f64) -> C64 {
        let mut w = (C64::i() * self.beta * x).exp() * self.inv_d0;
        if let Some(lat) = &self.lattice {
            for (f, xs) in self.forces.iter().zip(&track.fasteners) {
                w -= f * lat.eval(x - xs);
            }
        }
        w
    }

    /// Rail displacements `w(y)` at many points at once, `O(S + n)` exponentials instead of
    /// `O(S n)`: with `y = y0 + mL`, `y0 ∈ [0, L)`, the lattice sums of all seats combine as
    /// `Σ_n α_n e^{ip_n y0} (P_n^≤ + e^{i(p_n − β)L} P_n^>) + γ_n e^{−ip_n y0} (M_n^≤ + e^{−i(p_n + β)L} M_n^>)`
    /// with `P_n = Σ F_s e^{−ip_n x_s}`, `M_n = Σ F_s e^{ip_n x_s}` over the seats at or before
    /// (≤) and after (>) `y0`.
    pub fn rail_displacements(&self, track: &Track, ys: &[f64]) -> Vec<C64> {
        let i = C64::i();
        let Some(lat) = &self.lattice else {
            return ys
                .iter()
                .map(|&y| (i * self.beta * y).exp() * self.inv_d0)
                .collect();
        };
        let l = track.bay_length;
        let s = self.forces.len();
        // Prefix sums over seats (fasteners ascending).
        let mut pm = [
            vec![C64::new(0.0, 0.0); s + 1],
            vec![C64::new(0.0, 0.0); s + 1],
        ];
        let mut mm = [
            vec![C64::new(0.0, 0.0); s + 1],
            vec![C64::new(0.0, 0.0); s + 1],
        ];
        for n in 0..2 {
            let p = lat.waves.p[n];
            let (minus, plus) = (track.seat_phases(-p), track.seat_phases(p));
            for (k, f) in self.forces.iter().enumerate() {
                pm[n][k + 1] = pm[n][k] + f * minus[k];
                mm[n][k + 1] = mm[n][k] + f * plus[k];
            }
        }
        let shift_p: Vec<C64> = (0..2)
            .map(|n| (i * (lat.waves.p[n] - self.beta) * l).exp())
            .collect();
        let shift_m: Vec<C64> = (0..2)
            .map(|n| (-i * (lat.waves.p[n] + self.beta) * l).exp())
            .collect();
        ys.iter()
            .map(|&y| {
                let m = (y / l).floor();
                let y0 = y - m * l;
                let k = track.fasteners.partition_point(|&x| x <= y0);
                let mut sum = C64::new(0.0, 0.0);
                for n in 0..2 {
                    let e = (i * lat.waves.p[n] * y0).exp();
                    let p_le = pm[n][k];
                    let p_gt = pm[n][s] - pm[n][k];
                    let m_le = mm[n][k];
                    let m_gt = mm[n][s] - mm[n][k];
                    sum += lat.alpha[n] * e * (p_le + shift_p[n] * p_gt)
                        + lat.gamma[n] / e * (m_le + shift_m[n] * m_gt);
                }
                if m != 0.0 {
                    sum *= (i * self.beta * m * l).exp();
                }
                (i * self.beta * y).exp() * self.inv_d0 - sum
            })
            .collect()
    }

    /// Space-harmonic amplitudes `A_j` for `j = −J..=J` (index `j + J`); `phase[s][j + J]` must hold
    /// `e^{i 2π j x_s / L}` (see [`harmonic_phases`]).
    pub fn harmonics(&self, track: &Track, j_max: usize, phase: &[Vec<C64>], out: &mut [C64]) {
        let nj = 2 * j_max + 1;
        for v in out.iter_mut().take(nj) {
            *v = C64::new(0.0, 0.0);
        }
        out[j_max] = self.inv_d0;
        if self.lattice.is_none() {
            return;
        }
        let l = track.bay_length;
        // Σ_s F_s e^{−iβ_j x_s} = Σ_s F_s e^{−iβ x_s} e^{i2πj x_s/L}.
        let fb: Vec<C64> = self
            .forces
            .iter()
            .zip(&self.phases)
            .map(|(f, e)| f * e.conj())
            .collect();
        for (jj, slot) in out.iter_mut().enumerate().take(nj) {
            let j = jj as f64 - j_max as f64;
            let bj = self.beta - 2.0 * PI * j / l;
            let mut sum = C64::new(0.0, 0.0);
            for (s, f) in fb.iter().enumerate() {
                sum += f * phase[s][jj];
            }
            *slot -= sum / (l * self.rail.dynamic_stiffness(bj));
        }
    }
}

/// `e^{i 2π j x_s / L}` for every fastener and `j = −J..=J`.
pub fn harmonic_phases(track: &Track, j_max: usize) -> Vec<Vec<C64>> {
    track
        .fasteners
        .iter()
        .map(|&x| {
            (0..=2 * j_max)
                .map(|jj| {
                    let j = jj as f64 - j_max as f64;
                    (C64::i() * 2.0 * PI * j * x / track.bay_length).exp()
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{table1_rail, table1_track};

    #[test]
    fn lattice_sum_closed_form_matches_direct_image_sum() {
        // Heavily damped rail so that the direct sum over images converges quickly.
        let mut rail = table1_rail();
        rail.loss_factor = 0.3;
        let at = rail.at(2.0 * PI * 700.0);
        let waves = at.free_waves();
        let beta = 1.7;
        let l = 6.5;
        let lat = LatticeSum::new(waves, beta, l);
        for &y in &[0.0, 0.3, 3.9, -2.1, 8.0] {
            let direct: C64 = (-400..=400)
                .map(|j: i32| {
                    (C64::i() * beta * j as f64 * l).exp() * waves.green(y - j as f64 * l)
                })
                .sum();
            let cf = lat.eval(y);
            assert!(
                (cf - direct).norm() < 1e-10 * direct.norm(),
                "y={y}: {cf} vs {direct}"
            );
        }
    }

    /// The lattice sums of seats Δ apart by powers of `e^{±ipΔ}` equal the sums evaluated one
    /// by one, to rounding, from 20 Hz to 8 kHz and across the Brillouin zone (propagating and
    /// strongly evanescent free waves alike); so does the seat matrix built from them.
    /// Table 1's slab under symmetric rails: every outer product is symmetric (to the
    /// eigensolver's 1e-10), and `H` summed on the triangle equals the whole sum within 1e-9,
    /// both loadings, both signs of ω, 20 Hz to
    /// 8 kHz and near a slab resonance; rails off the centre line take the whole sum.
    #[test]
    fn the_seat_receptance_on_its_triangle_is_the_whole_sum() {
        let track = table1_track(Foundation::Slab);
        let seats = crate::fixtures::table1_seats(&track, 2000.0);
        assert!(
            seats.triangle.is_some(),
            "Table 1 is symmetric about its centre line"
        );
        let whole = SeatModes {
            triangle: None,
            ..seats.clone()
        };
        let resonance = seats.omega2_free[seats.omega2_free.len() / 2].sqrt();
        for omega in [
            2.0 * PI * 20.0,
            resonance,
            2.0 * PI * 900.0,
            -2.0 * PI * 300.0,
            2.0 * PI * 8000.0,
        ] {
            for loading in [Loading::Symmetric, Loading::Antisymmetric] {
                let n = track.fasteners.len();
                let (mut a, mut b) = (vec![C64::default(); n * n], vec![C64::default(); n * n]);
                seats.seat_receptance(omega, loading, &mut a);
                whole.seat_receptance(omega, loading, &mut b);
                let norm = |v: &[C64]| v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
                let diff: Vec<C64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
                assert!(norm(&diff) <= 1e-9 * norm(&b), "ω = {omega}, {loading:?}");
            }
        }
        let mut lopsided = track.clone();
        lopsided.rail_y[1] += 0.05;
        let off = crate::fixtures::table1_seats(&lopsided, 2000.0);
        assert!(off.triangle.is_none());
    }

    #[test]
    fn lattice_sums_by_powers_equal_the_direct_sums() {
        let track = table1_track(Foundation::Rigid);
        let step = track.uniform_step().expect("Table 1's seats are uniform");
        let s = track.fasteners.len();
        for f in [20.0, 180.0, 1000.0, 3000.0, 8000.0] {
            let omega = 2.0 * PI * f;
            for beta in [-3.0, -0.4, 0.0, 0.2, 0.48] {
                let lat =
                    LatticeSum::new(track.rail.at(omega).free_waves(), beta, track.bay_length);
                let powers = lat.eval_steps(step, s);
                let scale = powers.iter().map(|v| v.norm()).fold(0.0, f64::max);
                for (j, v) in powers.iter().enumerate() {
                    let direct = lat.eval(j as f64 * step);
                    assert!(
                        (v - direct).norm() <= 1e-13 * scale,
                        "{f} Hz, β = {beta}, j = {j}: {v} vs {direct}"
                    );
                }
                let (mut a, mut b) = (DMatrix::zeros(s, s), DMatrix::zeros(s, s));
                track.add_lattice_uniform(&lat, step, a.as_mut_slice());
                track.add_lattice(&lat, b.as_mut_slice());
                assert!((&a - &b).norm() <= 1e-13 * b.norm(), "{f} Hz, β = {beta}");
            }
        }
        // The seats' phases by powers, for the wavenumbers of the free waves at 20 Hz to 8 kHz
        // and real ones.
        for f in [20.0, 1000.0, 8000.0] {
            let waves = track.rail.at(2.0 * PI * f).free_waves();
            for p in waves
                .p
                .iter()
                .flat_map(|p| [*p, -*p])
                .chain([C64::new(0.48, 0.0)])
            {
                let powers = track.seat_phases(p);
                for (x, e) in track.fasteners.iter().zip(&powers) {
                    let direct = (C64::i() * p * x).exp();
                    assert!(
                        (e - direct).norm() <= 1e-13 * direct.norm(),
                        "{f} Hz, p = {p}"
                    );
                }
            }
        }
        // Seats not Δ apart take the direct sums.
        let mut uneven = track.clone();
        uneven.fasteners[3] += 0.01;
        assert!(uneven.uniform_step().is_none());
    }

    #[test]
    fn harmonics_reproduce_the_closed_form_rail_displacement() {
        let track = table1_track(Foundation::Rigid);
        let (beta, omega) = (0.9, 2.0 * PI * 400.0);
        let sol = track.solve(beta, omega, Loading::Symmetric, None);
        let j_max = 400;
        let ph = harmonic_phases(&track, j_max);
        let mut a = vec![C64::new(0.0, 0.0); 2 * j_max + 1];
        sol.harmonics(&track, j_max, &ph, &mut a);
        for &x in &[0.0, 1.0, 2.6] {
            let series: C64 = a
                .iter()
                .enumerate()
                .map(|(jj, aj)| {
                    let bj = beta - 2.0 * PI * (jj as f64 - j_max as f64) / track.bay_length;
                    aj * (C64::i() * bj * x).exp()
                })
                .sum();
            let exact = sol.rail_displacement(&track, x);
            // The harmonic series converges like 1/J (the rail has kinks at the pads).
            assert!(
                (series - exact).norm() < 2e-3 * exact.norm(),
                "x={x}: {series} vs {exact}"
            );
        }
    }

    #[test]
    fn batched_displacements_match_seat_by_seat_sums() {
        let track = table1_track(Foundation::Rigid);
        for &(beta, f) in &[(0.9, 400.0), (-3.7, 2500.0), (12.0, 60.0)] {
            let sol = track.solve(beta, 2.0 * PI * f, Loading::Symmetric, None);
            let ys = [-7.0, -0.1, 0.0, 0.325, 0.4, 3.0, 6.175, 6.4999, 9.5, 14.2];
            let fast = sol.rail_displacements(&track, &ys);
            for (y, v) in ys.iter().zip(&fast) {
                let slow = sol.rail_displacement(&track, *y);
                assert!(
                    (v - slow).norm() < 1e-6 * slow.norm(),
                    "y={y}: {v} vs {slow}"
                );
            }
        }
    }

    #[test]
    fn pad_forces_balance_a_static_uniform_load() {
        // β → 0, ω → 0 on a rigid base: the pads carry the whole load, Σ F_s = L (unit load per metre).
        let track = table1_track(Foundation::Rigid);
        let sol = track.solve(1e-7, 1e-3, Loading::Symmetric, None);
        let total: C64 = sol.forces.iter().sum();
        assert!(
            (total - track.bay_length).norm() < 1e-4 * track.bay_length,
            "{total}"
        );
    }
}
