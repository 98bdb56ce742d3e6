//! Pass-by time histories at a ground-fixed receiver, and the ISO 3095:2013 quantities of a
//! history (L_pAFmax, L_pAeq,Tp, TEL).
//!
//! What is computed is the expected mean-square pressure `⟨p_b²⟩(t)` in each 1/3-octave band b
//! at observer time t, the expectation over the roughness's random phases (the same average
//! under which [`crate::passby`] adds wheelsets and harmonics in energy, Eq. 31). Its time
//! integral is the band energy of the pass-by spectrum.
//!
//! **Wheels: moving monopoles in the time domain (Eqs. 11–19).** Harmonic k of wheelset l is a
//! monopole of volume velocity `Q_lk e^{iΩ_k t}` moving at c along +x. For unit Q its pressure
//! at observer time t, the retarded-time solution `p = (ρ₀/4π) ∂_t[q(τ)/(R(1 − M_R))]` in closed
//! form for uniform motion ([`monopole_amplitude`]), is
//!
//! `p = (ρ₀/4π) e^{iΩτ} [iΩR/R*² + cX/R*³]`, `R* = √(X² + (1 − M²)d²)`, `R = (MX + R*)/(1 − M²)`,
//!
//! with X the receiver's offset from the source's present position along x, d their distance in
//! the cross-section and `τ = t − R/c₀` the emission time. The image under a rigid ground adds
//! coherently. The real signal is `2 Re Σ_k` over k > 0 (the harmonics ±k), so each harmonic adds
//! `2|Q_lk|²|p|²` to the band of its instantaneous frequency `ΩR/2πR*` (stationary phase: a
//! harmonic's Doppler sweep through a band edge lasts a few wavelengths, far shorter than the
//! sweep itself).
//!
//! **Track: a moving vibration pattern on stationary radiators (Eqs. 27–30).** The track's
//! field is stationary in the frame moving with the train. Its band energy `E_b` is the exact
//! one of [`crate::passby`]; its time shape is that of an incoherent line source along the
//! track whose strength per unit length is the vibration energy of each wheelset's decaying
//! waves, `q_b(ξ) = Σ_l w_lb e^{−2α_b|ξ − ξ_l|}` in the moving coordinate ξ = x − ct (α_b the
//! rail's decay rate, Np/m), heard at the receiver through spherical spreading from each element
//! (and from its ground image): `D(x) = 1/(x² + d²) + 1/(x² + d_i²)`. A stationary element at x
//! is heard at t with the vibration it had at `t − R(x)/c₀`, so
//!
//! `⟨p_b²⟩(t) = A_b ∫ q_b(ξ) D(x) dξ / (1 + M x/R)`, where `x + M R(x) = ξ + ct`,
//!
//! and A_b is fixed by `∫⟨p_b²⟩ dt = E_b` over all time (`= A_b ∫q_b dξ ∫D dx / c`, the
//! retarded time changes only when, not how much, is heard). The element's
//! axial directivity is neglected (each radiates as a point into the half-space).

use crate::passby::WheelPole;
use num_complex::Complex64 as C64;
use rnpipe_numerics::bands::Band;
use std::f64::consts::PI;
use wide::f64x4;

/// Time constant of the F (fast) time weighting (s), IEC 61672-1.
pub const TAU_FAST_S: f64 = 0.125;

/// A uniform time axis `t_i = start + i·step`, i < len.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeAxis {
    /// First time (s).
    pub start: f64,
    /// Step (s).
    pub step: f64,
    /// Number of samples.
    pub len: usize,
}

impl TimeAxis {
    /// The axis from `start` to at least `end` (s) with a step of at most `max_step`.
    pub fn covering(start: f64, end: f64, max_step: f64) -> TimeAxis {
        let n = ((end - start) / max_step).ceil().max(1.0) as usize;
        TimeAxis {
            start,
            step: (end - start) / n as f64,
            len: n + 1,
        }
    }

    /// t_i (s).
    pub fn at(&self, i: usize) -> f64 {
        self.start + i as f64 * self.step
    }

    /// Every t_i.
    pub fn times(&self) -> Vec<f64> {
        (0..self.len).map(|i| self.at(i)).collect()
    }
}

/// The motion shared by every source of a pass-by: speed c (m/s) along +x and sound speed c₀.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Train speed c (m/s).
    pub speed: f64,
    /// Sound speed c₀ (m/s).
    pub c0: f64,
    /// Air density ρ₀ (kg/m³).
    pub rho0: f64,
}

impl Motion {
    /// M = c/c₀.
    pub fn mach(&self) -> f64 {
        self.speed / self.c0
    }
}

/// The geometry of a uniformly moving point source at one observer time: the emission distance
/// R, `R* = R(1 − M_R)`, the present axial offset X and the emission time τ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Retarded {
    /// Emission distance R (m).
    pub r: f64,
    /// `R* = √(X² + (1 − M²)d²)` (m).
    pub r_star: f64,
    /// Receiver's offset from the source's present position along x (m).
    pub x: f64,
    /// Emission time τ = t − R/c₀ (s).
    pub tau: f64,
}

impl Retarded {
    /// For a source at x = `x_now` at observer time t, the receiver at x = 0, a distance d
    /// away in the cross-section.
    pub fn at(t: f64, x_now: f64, d: f64, motion: Motion) -> Retarded {
        let m = motion.mach();
        let x = -x_now;
        let r_star = (x * x + (1.0 - m * m) * d * d).sqrt();
        let r = (m * x + r_star) / (1.0 - m * m);
        Retarded {
            r,
            r_star,
            x,
            tau: t - r / motion.c0,
        }
    }

    /// The Doppler factor `R/R* = 1/(1 − M_R)`: instantaneous over source frequency.
    pub fn doppler(&self) -> f64 {
        self.r / self.r_star
    }
}

/// `[iΩR/R*² + cX/R*³] ρ₀/4π` of unit volume velocity, without the phase `e^{iΩτ}`: the
/// retarded-time solution of a uniformly moving monopole in closed form (see the module docs).
pub fn monopole_amplitude(g: &Retarded, omega: f64, motion: Motion) -> C64 {
    let rs2 = g.r_star * g.r_star;
    C64::new(motion.speed * g.x / (rs2 * g.r_star), omega * g.r / rs2) * (motion.rho0 / (4.0 * PI))
}

/// One wheelset's monopoles for the history: its position at t = 0 (m) and `|Q_k|²` of its
/// harmonics k = 1, 2, … at `k f₀` (index k − 1), both loadings added.
#[derive(Clone, Debug, PartialEq)]
pub struct WheelsetSource {
    /// x at t = 0 (m).
    pub x0: f64,
    /// `|Q_k|²` (m⁶/s²), k = 1..=K.
    pub q2: Vec<f64>,
}

/// Where a wheel's source sits in the cross-section and what it is heard over.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelGeometry {
    /// The source's (y, z) (m), z above the ground.
    pub source: [f64; 2],
    /// The receiver's (y, z) (m).
    pub receiver: [f64; 2],
    /// Rigid ground z = 0 (an image at −z) or free field.
    pub ground: bool,
    /// The monopole (`WheelsetSource::q2` = |Q_k|²) or the axle dipole (|D_k|²).
    pub pole: WheelPole,
}

/// Spacing of the two monopoles `±D/δ` that stand for the axle dipole in the time domain (m):
/// the central difference errs by `(kδ)²/24`, below 4e-4 at 5 kHz.
const DIPOLE_SPACING_M: f64 = 1e-3;

impl WheelGeometry {
    /// The coherent monopoles `(y, z, weight)` of a unit source: the monopole, or the dipole's
    /// pair `±1/δ` along y (the image of a y-dipole is one of the same sign); then, over the
    /// ground, their images.
    pub(crate) fn points(&self) -> Vec<(f64, f64, f64)> {
        let [y, z] = self.source;
        let h = 0.5 * DIPOLE_SPACING_M;
        let mut pts = match self.pole {
            WheelPole::Monopole => vec![(y, z, 1.0)],
            WheelPole::DipoleY => vec![
                (y + h, z, 1.0 / DIPOLE_SPACING_M),
                (y - h, z, -1.0 / DIPOLE_SPACING_M),
            ],
        };
        if self.ground {
            let images: Vec<_> = pts.iter().map(|&(y, z, w)| (y, -z, w)).collect();
            pts.extend(images);
        }
        pts
    }
}

/// `⟨p_b²⟩(t)` (Pa²) of moving wheel sources `[band][time]`: each wheelset's harmonics k f₀ at
/// `geometry` (see the module docs), the coherent points of [`WheelGeometry::points`] summed
/// with their emission-time phases. The bands must be ascending and contiguous.
///
/// With point j's amplitude `w_j (u_j + iΩ v_j)` ([`monopole_amplitude`]) and emission time
/// τ_j, harmonic k's mean square is a quadratic in Ω_k over the diagonal plus, for each pair
/// j < j', `2 Re[w_j w_j' (u_j + iΩv_j)(u_j' − iΩv_j') e^{−iΩ_k(τ_j' − τ_j)}]`. So a band's sum
/// over its harmonics needs only `Σ q_k`, `Σ k² q_k` and, per pair, `Σ k^m q_k e^{−ikφ}`
/// (m = 0, 1, 2), one phasor rotation per harmonic, four harmonics at a time ([`band_sums`]):
/// no division in the loop. The same sums
/// term by term are [`wheel_history_direct`], the reference of the tests.
pub fn wheel_history(
    wheelsets: &[WheelsetSource],
    f0: f64,
    geometry: WheelGeometry,
    motion: Motion,
    bands: &[Band],
    axis: TimeAxis,
) -> Vec<f64> {
    let nb = bands.len();
    let mut out = vec![0.0; nb * axis.len];
    let Some(heard) = HeardPoints::new(geometry, bands) else {
        return out;
    };
    let w0 = 2.0 * PI * f0;
    let np = heard.dist.len();
    let pairs: Vec<(usize, usize)> = (0..np)
        .flat_map(|j| (j + 1..np).map(move |jj| (j, jj)))
        .collect();
    let mut g = Vec::with_capacity(np);
    // Per point (w u, w v); per pair the rotation e^{−iφ}, the running phasor, and the sums
    // Σ k^m q_k e^{−ikφ}.
    let mut uv = vec![(0.0, 0.0); np];
    let mut rot4 = vec![C64::new(0.0, 0.0); pairs.len()];
    let mut phasor = vec![[C64::new(0.0, 0.0); LANES]; pairs.len()];
    let mut sums = vec![[C64::new(0.0, 0.0); 3]; pairs.len()];
    for ws in wheelsets {
        for i in 0..axis.len {
            let t = axis.at(i);
            let Some(range) = heard.at(ws, t, f0, motion, &mut g) else {
                continue;
            };
            let rho = motion.rho0 / (4.0 * PI);
            for (j, gj) in g.iter().enumerate() {
                let rs2 = gj.r_star * gj.r_star;
                let w = heard.dist[j].1 * rho;
                uv[j] = (w * motion.speed * gj.x / (rs2 * gj.r_star), w * gj.r / rs2);
            }
            for (p, &(j, jj)) in pairs.iter().enumerate() {
                let phi = w0 * (g[jj].tau - g[j].tau);
                rot4[p] = C64::from_polar(1.0, -phi * LANES as f64);
                for (l, z) in phasor[p].iter_mut().enumerate() {
                    *z = C64::from_polar(1.0, -phi * (range.k_lo + l) as f64);
                }
            }
            let diag_u: f64 = uv.iter().map(|(u, _)| u * u).sum();
            let diag_v: f64 = uv.iter().map(|(_, v)| v * v).sum();
            let mut b = range.first_band;
            let mut k = range.k_lo;
            while k <= range.k_hi {
                // The harmonics of band b: up to the first at or above its upper edge (the top
                // band keeps the rest), as f = k f_D sweeps up.
                let mut end = k;
                while end <= range.k_hi
                    && !(b + 1 < nb && end as f64 * range.fd >= bands[b].upper_hz)
                {
                    end += 1;
                }
                let (s0, s2) = band_sums(&ws.q2, k..end, &rot4, &mut phasor, &mut sums);
                let mut ms = diag_u * s0 + w0 * w0 * diag_v * s2;
                for (p, &(j, jj)) in pairs.iter().enumerate() {
                    let ((u, v), (uu, vv)) = (uv[j], uv[jj]);
                    // (u + iΩv)(u' − iΩv') = u u' + Ω² v v' + iΩ(v u' − u v').
                    let c = sums[p][0] * (u * uu)
                        + sums[p][2] * (w0 * w0 * v * vv)
                        + sums[p][1] * C64::new(0.0, w0 * (v * uu - u * vv));
                    ms += 2.0 * c.re;
                }
                out[b * axis.len + i] += 2.0 * ms;
                k = end;
                if k <= range.k_hi {
                    b += 1;
                }
            }
        }
    }
    out
}

/// Harmonics summed side by side in [`band_sums`]: four lanes of a SIMD vector, each its own
/// chain of rotations and sums.
const LANES: usize = 4;

/// One band's sums over its harmonics `ks`: `(Σ q_k, Σ k² q_k)` and, per pair p,
/// `sums[p] = Σ k^m q_k e^{−ikφ_p}` (m = 0, 1, 2). `phasor[p][l]` holds `e^{−ikφ_p}` of the
/// harmonic `ks.start + l` on entry and of `ks.end + l` on return; `rot4[p] = e^{−iLφ_p}`, L =
/// [`LANES`]. Harmonic k is summed in lane `(k − ks.start) mod L`, the lanes added at the end.
fn band_sums(
    q2: &[f64],
    ks: std::ops::Range<usize>,
    rot4: &[C64],
    phasor: &mut [[C64; LANES]],
    sums: &mut [[C64; 3]],
) -> (f64, f64) {
    let (n, first) = (ks.len(), ks.start);
    let chunks = n / LANES;
    // Harmonics k and strengths q_k, chunk by chunk.
    let lane = f64x4::from([0.0, 1.0, 2.0, 3.0]);
    let chunk = |c: usize| {
        let k0 = first + c * LANES;
        let q: [f64; LANES] = q2[k0 - 1..k0 - 1 + LANES]
            .try_into()
            .expect("four strengths");
        (f64x4::from(q), f64x4::splat(k0 as f64) + lane)
    };
    for ((s, ph), rot) in sums.iter_mut().zip(phasor.iter_mut()).zip(rot4) {
        let mut pr = f64x4::from(ph.map(|z| z.re));
        let mut pi = f64x4::from(ph.map(|z| z.im));
        let (rr, ri) = (f64x4::splat(rot.re), f64x4::splat(rot.im));
        let mut acc = [f64x4::ZERO; 6];
        for c in 0..chunks {
            let (q, kf) = chunk(c);
            let (er, ei) = (pr * q, pi * q);
            let k2 = kf * kf;
            acc[0] += er;
            acc[1] += ei;
            acc[2] += er * kf;
            acc[3] += ei * kf;
            acc[4] += er * k2;
            acc[5] += ei * k2;
            (pr, pi) = (pr * rr - pi * ri, pr * ri + pi * rr);
        }
        let acc = acc.map(|v| v.to_array());
        let mut lanes: [[C64; 3]; LANES] = std::array::from_fn(|l| {
            std::array::from_fn(|m| C64::new(acc[2 * m][l], acc[2 * m + 1][l]))
        });
        let (pr, pi) = (pr.to_array(), pi.to_array());
        for l in 0..LANES {
            ph[l] = C64::new(pr[l], pi[l]);
        }
        for l in 0..n - chunks * LANES {
            let k = first + chunks * LANES + l;
            let (q, kf) = (q2[k - 1], k as f64);
            let e = ph[l] * q;
            lanes[l][0] += e;
            lanes[l][1] += e * kf;
            lanes[l][2] += e * (kf * kf);
            ph[l] *= rot;
        }
        // Lane l was left at the first harmonic of its class at or after ks.end, which is
        // ks.end + ((l − n) mod L): turned so that lane l holds ks.end + l again.
        ph.rotate_left(n % LANES);
        for m in 0..3 {
            s[m] = lanes.iter().map(|lane| lane[m]).sum();
        }
    }
    let (mut s0, mut s2) = (f64x4::ZERO, f64x4::ZERO);
    for c in 0..chunks {
        let (q, kf) = chunk(c);
        s0 += q;
        s2 += q * kf * kf;
    }
    let (mut s0, mut s2) = (
        s0.to_array().iter().sum::<f64>(),
        s2.to_array().iter().sum::<f64>(),
    );
    for k in first + chunks * LANES..ks.end {
        let (q, kf) = (q2[k - 1], k as f64);
        s0 += q;
        s2 += q * kf * kf;
    }
    (s0, s2)
}

/// [`wheel_history`] term by term: every harmonic's amplitude summed over the points and
/// squared. The reference the fast form is tested against.
pub fn wheel_history_direct(
    wheelsets: &[WheelsetSource],
    f0: f64,
    geometry: WheelGeometry,
    motion: Motion,
    bands: &[Band],
    axis: TimeAxis,
) -> Vec<f64> {
    let nb = bands.len();
    let mut out = vec![0.0; nb * axis.len];
    let Some(heard) = HeardPoints::new(geometry, bands) else {
        return out;
    };
    let w0 = 2.0 * PI * f0;
    let mut g = Vec::with_capacity(heard.dist.len());
    for ws in wheelsets {
        for i in 0..axis.len {
            let t = axis.at(i);
            let Some(range) = heard.at(ws, t, f0, motion, &mut g) else {
                continue;
            };
            let mut b = range.first_band;
            for k in range.k_lo..=range.k_hi {
                let f = k as f64 * range.fd;
                while b + 1 < nb && f >= bands[b].upper_hz {
                    b += 1;
                }
                let omega = w0 * k as f64;
                let a: C64 = g
                    .iter()
                    .zip(&heard.dist)
                    .map(|(gj, (_, w))| {
                        monopole_amplitude(gj, omega, motion)
                            * C64::from_polar(*w, omega * (gj.tau - g[0].tau))
                    })
                    .sum();
                out[b * axis.len + i] += 2.0 * ws.q2[k - 1] * a.norm_sqr();
            }
        }
    }
    out
}

/// The coherent points of a wheel source as a receiver hears them: each point's distance in
/// the cross-section and weight, and the frequency range of the bands.
struct HeardPoints<'a> {
    dist: Vec<(f64, f64)>,
    bands: &'a [Band],
    lo: f64,
    hi: f64,
}

/// The harmonics heard in the bands at one observer time: `k_lo..=k_hi`, the Doppler-shifted
/// spacing `f_D` and the band of `k_lo`.
struct HeardRange {
    k_lo: usize,
    k_hi: usize,
    fd: f64,
    first_band: usize,
}

impl<'a> HeardPoints<'a> {
    fn new(geometry: WheelGeometry, bands: &'a [Band]) -> Option<Self> {
        let [yr, zr] = geometry.receiver;
        let dist = geometry
            .points()
            .iter()
            .map(|&(y, z, w)| ((yr - y).hypot(zr - z), w))
            .collect();
        let (lo, hi) = (bands.first()?.lower_hz, bands.last()?.upper_hz);
        Some(HeardPoints {
            dist,
            bands,
            lo,
            hi,
        })
    }

    /// The points' retarded geometry at t (into `g`) and the harmonics heard, if any.
    fn at(
        &self,
        ws: &WheelsetSource,
        t: f64,
        f0: f64,
        motion: Motion,
        g: &mut Vec<Retarded>,
    ) -> Option<HeardRange> {
        let x_now = ws.x0 + motion.speed * t;
        g.clear();
        g.extend(
            self.dist
                .iter()
                .map(|(d, _)| Retarded::at(t, x_now, *d, motion)),
        );
        let fd = f0 * g[0].doppler();
        let k_lo = ((self.lo / fd).ceil() as usize).max(1);
        let k_hi = ((self.hi / fd).floor() as usize).min(ws.q2.len());
        (k_lo <= k_hi).then(|| HeardRange {
            k_lo,
            k_hi,
            fd,
            first_band: self
                .bands
                .partition_point(|x| x.upper_hz <= k_lo as f64 * fd)
                .min(self.bands.len() - 1),
        })
    }
}

/// An incoherent line source along the track (the rail, or the slab) as heard from a receiver:
/// its distance d from the receiver in the cross-section and that of its ground image (equal
/// for a source on the ground).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineGeometry {
    /// d (m).
    pub distance: f64,
    /// d of the image (m).
    pub image_distance: f64,
}

impl LineGeometry {
    /// `D(x) = 1/(x² + d²) + 1/(x² + d_i²)`.
    pub fn spreading(&self, x: f64) -> f64 {
        1.0 / (x * x + self.distance * self.distance)
            + 1.0 / (x * x + self.image_distance * self.image_distance)
    }

    /// What the receiver hears at the time when the pattern coordinate plus ct is `a`: the
    /// element x with `x + M R(x) = a` (its emission reaches the receiver now), `D(x)/(1 + M x/R)`.
    pub fn heard_kernel(&self, a: f64, m: f64) -> f64 {
        let d = self.distance;
        let x = (a - m * (a * a + (1.0 - m * m) * d * d).sqrt()) / (1.0 - m * m);
        let r = x.hypot(d);
        self.spreading(x) / (1.0 + m * x / r)
    }

    /// `∫ D dx` over the line: `π/d + π/d_i`.
    pub fn spreading_integral(&self) -> f64 {
        PI / self.distance + PI / self.image_distance
    }
}

/// The moving vibration pattern of one band: each wheelset's position at t = 0 and weight
/// `w_lb`, and the energy decay rate 2α_b (1/m) of its waves.
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    /// (x_l at t = 0 (m), w_lb ≥ 0).
    pub wheelsets: Vec<(f64, f64)>,
    /// 2α_b (1/m), > 0.
    pub energy_decay_per_m: f64,
}

impl Pattern {
    /// `q_b(ξ)`.
    pub fn strength(&self, xi: f64) -> f64 {
        self.wheelsets
            .iter()
            .map(|(x, w)| w * (-self.energy_decay_per_m * (xi - x).abs()).exp())
            .sum()
    }
}

/// `⟨p_b²⟩(t)` (Pa²) of the track in one band on `axis`, normalised to the band energy
/// `energy` (Pa² s) over all time (see the module docs). The pattern is integrated over ξ
/// from 40 dB below each end wheelset's peak (at most `max_reach` m beyond it) by the
/// trapezoidal rule with a step h resolving both the decay and the spreading; the
/// normalisation uses the pattern so cut.
///
/// h divides the distance the train moves in one time step, `c Δt = m h`, so the element
/// heard at `t_i` with pattern sample j sits at `a = ξ₀ + c t₀ + (j + m i) h`: the kernel
/// `D(x)/(1 + M x/R)` is evaluated once on that grid and each sample of the history is a dot
/// product of the pattern with a window of it (a discrete correlation). The same integral
/// with the kernel evaluated pair by pair is [`track_history_direct`].
pub fn track_history(
    pattern: &Pattern,
    line: LineGeometry,
    motion: Motion,
    energy: f64,
    axis: TimeAxis,
    max_reach: f64,
) -> Vec<f64> {
    let shift = motion.speed * axis.step;
    let step = |h: f64| {
        if shift > 0.0 {
            let m = (shift / h).ceil().max(1.0);
            (shift / m, m as usize)
        } else {
            (h, 0)
        }
    };
    let mut out = vec![0.0; axis.len];
    let Some(((h, m), q, scale)) =
        PatternSamples::new(pattern, line, motion, energy, max_reach, step)
    else {
        return out;
    };
    let n = q.len();
    let a0 = q.xi0 + motion.speed * axis.start;
    let kernel: Vec<f64> = (0..n + m * axis.len.saturating_sub(1))
        .map(|j| line.heard_kernel(a0 + j as f64 * h, motion.mach()))
        .collect();
    for (i, o) in out.iter_mut().enumerate() {
        *o = scale * dot(&q.weighted, &kernel[m * i..m * i + n]) * h;
    }
    out
}

/// [`track_history`] with the kernel evaluated for every (sample, element) pair on the step
/// that resolves the pattern: the reference of the tests.
pub fn track_history_direct(
    pattern: &Pattern,
    line: LineGeometry,
    motion: Motion,
    energy: f64,
    axis: TimeAxis,
    max_reach: f64,
) -> Vec<f64> {
    let mut out = vec![0.0; axis.len];
    let Some(((h, _), q, scale)) =
        PatternSamples::new(pattern, line, motion, energy, max_reach, |h| (h, 0))
    else {
        return out;
    };
    for (i, o) in out.iter_mut().enumerate() {
        let ct = motion.speed * axis.at(i);
        let s: f64 = (0..q.len())
            .map(|j| q.weighted[j] * line.heard_kernel(q.xi0 + j as f64 * h + ct, motion.mach()))
            .sum();
        *o = scale * s * h;
    }
    out
}

/// The pattern `q_b(ξ_j)` on `ξ_j = ξ₀ + j h`, with the trapezoidal weights folded in.
struct PatternSamples {
    xi0: f64,
    weighted: Vec<f64>,
}

impl PatternSamples {
    /// The samples on the step `step(h₀)` returns (with its multiple m), h₀ the largest step
    /// that resolves the decay and the spreading, and the scale that gives the history the
    /// energy E; none if nothing is heard.
    #[allow(clippy::type_complexity)]
    fn new(
        pattern: &Pattern,
        line: LineGeometry,
        motion: Motion,
        energy: f64,
        max_reach: f64,
        step: impl Fn(f64) -> (f64, usize),
    ) -> Option<((f64, usize), PatternSamples, f64)> {
        if energy <= 0.0 || pattern.wheelsets.is_empty() {
            return None;
        }
        let a2 = pattern.energy_decay_per_m;
        let reach = (40.0 * 10f64.ln() / 10.0 / a2).min(max_reach);
        let (lo, hi) = pattern
            .wheelsets
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), w| (a.min(w.0), b.max(w.0)));
        let d_min = line.distance.min(line.image_distance);
        let (h, m) = step((0.25 / a2).min(d_min / 8.0).min(0.25));
        let n = (((hi - lo) + 2.0 * reach) / h).ceil() as usize + 1;
        let xi0 = lo - reach;
        let weighted: Vec<f64> = (0..n)
            .map(|j| {
                let w = if j == 0 || j + 1 == n { 0.5 } else { 1.0 };
                w * pattern.strength(xi0 + j as f64 * h)
            })
            .collect();
        // The pattern as integrated (cut at its reach), so that the energy is E whatever the cut.
        let q_integral = h * weighted.iter().sum::<f64>();
        let total = q_integral * line.spreading_integral() / motion.speed;
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        Some(((h, m), PatternSamples { xi0, weighted }, energy / total))
    }

    fn len(&self) -> usize {
        self.weighted.len()
    }
}

/// `Σ a_j b_j` in four interleaved partial sums (a fixed order: the same result on any thread).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// F time weighting (τ = 125 ms) of mean-square samples on `axis`:
/// `y(t) = (1/τ) ∫_{−∞}^t ms(s) e^{−(t−s)/τ} ds`, exact for ms linear between samples and
/// constant before the first (a meter settled on the level the window starts with).
pub fn f_weighted(ms: &[f64], axis: TimeAxis) -> Vec<f64> {
    exponential_weighted(ms, axis.step, TAU_FAST_S)
}

/// [`f_weighted`] with any time constant τ (s).
pub fn exponential_weighted(ms: &[f64], step: f64, tau: f64) -> Vec<f64> {
    let a = (-step / tau).exp();
    let r = tau / step * (1.0 - a);
    let (c0, c1) = (r - a, 1.0 - r);
    let first = ms.first().copied().unwrap_or(0.0);
    let (mut y, mut prev) = (first, first);
    ms.iter()
        .map(|&m| {
            y = a * y + c0 * prev + c1 * m;
            prev = m;
            y
        })
        .collect()
}

/// The ISO 3095:2013 quantities of one A-weighted history (dB re 20 µPa).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassbyQuantities {
    /// L_pAFmax: the maximum of the F-weighted level.
    pub lpafmax: f64,
    /// L_pAeq,Tp: the equivalent level over the pass-by time Tp (the front to the end passing
    /// the receiver).
    pub lpaeq_tp: f64,
    /// TEL: the energy over the whole history over Tp, `10 lg(∫_T p_A² dt / (Tp p₀²))`.
    pub tel: f64,
    /// L_AE (SEL): the same energy over 1 s, `TEL + 10 lg(Tp / 1 s)`.
    pub sel: f64,
}

/// ISO 3095 quantities of the A-weighted mean square `ms_a` (Pa²) on `axis`, the front passing
/// at `t_front` and Tp = `tp` (s).
pub fn passby_quantities(ms_a: &[f64], axis: TimeAxis, t_front: f64, tp: f64) -> PassbyQuantities {
    let p2 = crate::levels::P_REF * crate::levels::P_REF;
    let db = |x: f64| 10.0 * (x.max(1e-300) / p2).log10();
    let fast = f_weighted(ms_a, axis);
    let lpafmax = db(fast.iter().copied().fold(0.0, f64::max));
    let all = integral(ms_a, axis, axis.start, axis.at(axis.len - 1));
    let inside = integral(ms_a, axis, t_front, t_front + tp);
    PassbyQuantities {
        lpafmax,
        lpaeq_tp: db(inside / tp),
        tel: db(all / tp),
        sel: db(all),
    }
}

/// `∫_{t0}^{t1} ms dt` for ms linear between the samples of `axis` (clipped to the axis).
pub fn integral(ms: &[f64], axis: TimeAxis, t0: f64, t1: f64) -> f64 {
    let value = |t: f64| {
        let s = ((t - axis.start) / axis.step).clamp(0.0, (axis.len - 1) as f64);
        let i = (s.floor() as usize).min(axis.len.saturating_sub(2));
        let u = s - i as f64;
        ms[i] * (1.0 - u) + ms.get(i + 1).copied().unwrap_or(ms[i]) * u
    };
    let end = axis.at(axis.len - 1);
    let (t0, t1) = (t0.clamp(axis.start, end), t1.clamp(axis.start, end));
    if t1 <= t0 {
        return 0.0;
    }
    // Whole steps inside, trapezoids; the partial steps at both ends from the interpolant.
    let i0 = ((t0 - axis.start) / axis.step).ceil() as usize;
    let i1 = ((t1 - axis.start) / axis.step).floor() as usize;
    if i0 > i1 {
        return 0.5 * (value(t0) + value(t1)) * (t1 - t0);
    }
    let mut s = 0.5 * (value(t0) + ms[i0]) * (axis.at(i0) - t0);
    for i in i0..i1 {
        s += 0.5 * (ms[i] + ms[i + 1]) * axis.step;
    }
    s + 0.5 * (ms[i1] + value(t1)) * (t1 - axis.at(i1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::passby::pole_band_integrals;
    use crate::weighting::a_weighting_db;
    use rnpipe_numerics::bands::bands_between;
    use rnpipe_radiation::moving_source::MovingSource;

    const AIR: Motion = Motion {
        speed: 350.0 / 3.6,
        c0: 343.0,
        rho0: 1.21,
    };

    /// The right wheel's monopole (y = 0.75 m, z = 0.9 m) over a rigid ground, at x₀ at t = 0.
    fn wheel_source(x0: f64) -> MovingSource {
        MovingSource {
            speed: AIR.speed,
            start: [x0, 0.75, 0.9],
            ground: true,
            rho0: AIR.rho0,
            c0: AIR.c0,
        }
    }

    /// The same monopole as heard at `receiver` (y, z).
    fn wheel_at(receiver: [f64; 2]) -> WheelGeometry {
        WheelGeometry {
            source: [0.75, 0.9],
            receiver,
            ground: true,
            pole: WheelPole::Monopole,
        }
    }

    #[test]
    fn closed_form_is_the_retarded_time_solution() {
        // The closed form against Newton on τ + R(τ)/c₀ = t with the derivative taken on
        // (MovingSource::time_signal), source and image, over ±3 s.
        let src = wheel_source(-40.0);
        let rec = [0.0, 7.5, 4.4];
        let omega = 2.0 * PI * 800.0;
        let (d, di) = (
            (rec[1] - 0.75f64).hypot(rec[2] - 0.9),
            (rec[1] - 0.75f64).hypot(rec[2] + 0.9),
        );
        for i in 0..=60 {
            let t = -3.0 + 0.1 * i as f64;
            let x_now = -40.0 + AIR.speed * t;
            let mine: C64 = [d, di]
                .iter()
                .map(|dd| {
                    let g = Retarded::at(t, x_now, *dd, AIR);
                    monopole_amplitude(&g, omega, AIR) * C64::from_polar(1.0, omega * g.tau)
                })
                .sum();
            let theirs = src.time_signal(t, omega, rec);
            assert!(
                (mine - theirs).norm() < 1e-9 * theirs.norm().max(1e-30),
                "t {t}: {mine} vs {theirs}"
            );
        }
    }

    /// A comb of harmonics on one wheelset, flat in power from 80 Hz to 6 kHz.
    fn flat_comb(f0: f64) -> WheelsetSource {
        let k_max = (6000.0 / f0) as usize;
        let q2 = (1..=k_max)
            .map(|k| {
                let f = k as f64 * f0;
                if f < 80.0 {
                    0.0
                } else {
                    // Unit power per harmonic: |Q|² = 8πc₀W/(ρ₀Ω²).
                    8.0 * PI * AIR.c0 / (AIR.rho0 * (2.0 * PI * f).powi(2))
                }
            })
            .collect();
        WheelsetSource { x0: 0.0, q2 }
    }

    #[test]
    fn wheel_history_carries_the_spectral_band_energies() {
        for (y, z, window) in [(7.5, 4.4, 12.0), (25.0, 4.4, 60.0), (25.0, 2.1, 60.0)] {
            wheel_energies_at(WheelPole::Monopole, y, z, window);
        }
    }

    /// The axle dipole's history (two close monopoles, with their images) against its spectral
    /// band energies (Eq. 19 differentiated along y): the same identity.
    #[test]
    fn dipole_history_carries_the_spectral_band_energies() {
        for (y, z, window) in [(7.5, 4.4, 12.0), (25.0, 2.1, 60.0)] {
            wheel_energies_at(WheelPole::DipoleY, y, z, window);
        }
    }

    fn wheel_energies_at(pole: WheelPole, y: f64, z: f64, window: f64) {
        // ∫⟨p_b²⟩dt against Eq. 19's band energies (wheel_band_integrals): the same harmonics,
        // frequency against time domain.
        let f0 = 7.3;
        let ws = flat_comb(f0);
        let bands = bands_between(100.0, 5000.0);
        let geometry = WheelGeometry {
            pole,
            ..wheel_at([y, z])
        };
        let axis = TimeAxis::covering(-window, window, 0.002);
        let h = wheel_history(std::slice::from_ref(&ws), f0, geometry, AIR, &bands, axis);
        let source = wheel_source(0.0);
        let mut spectral = vec![0.0; bands.len()];
        for (k, q2) in ws.q2.iter().enumerate() {
            let omega = 2.0 * PI * f0 * (k + 1) as f64;
            let dist = (y - 0.75f64).hypot(z - 0.9);
            for (b, e) in
                pole_band_integrals(pole, &source, [0.0, y, z], omega, &bands, 12.0 / dist)
            {
                spectral[b] += q2 * e;
            }
        }
        let (mut ta, mut sa) = (0.0, 0.0);
        for (b, band) in bands.iter().enumerate() {
            let e = integral(&h[b * axis.len..(b + 1) * axis.len], axis, -window, window);
            let ratio = 10.0 * (e / spectral[b]).log10();
            assert!(
                ratio.abs() < 0.3,
                "({y}, {z}) {} Hz: {ratio:.3} dB",
                band.nominal_hz
            );
            let a = 10f64.powf(a_weighting_db(band.exact_hz) / 10.0);
            ta += a * e;
            sa += a * spectral[b];
        }
        // The window holds all but the far tails (d/πX ≈ 0.2 % each side).
        let total = 10.0 * (ta / sa).log10();
        assert!(
            total.abs() < 0.05,
            "({y}, {z}) A-weighted total {total:.3} dB"
        );
    }

    #[test]
    fn monopole_history_is_the_retarded_time_solution() {
        // L_pA(t) of the banded history against the retarded-time solution (Newton on the
        // emission time, derivative taken numerically: MovingSource::time_signal) of every
        // harmonic, A-weighted at its exact instantaneous frequency, over ±3 s from the closest
        // approach; L_pAFmax against the F weighting of that reference on a 1 ms step.
        let f0 = 3.1;
        let ws = flat_comb(f0);
        let bands = bands_between(50.0, 5000.0);
        let geometry = wheel_at([7.5, 4.4]);
        let axis = TimeAxis::covering(-4.0, 4.0, 0.01);
        let h = wheel_history(std::slice::from_ref(&ws), f0, geometry, AIR, &bands, axis);
        let a: Vec<f64> = bands
            .iter()
            .map(|b| 10f64.powf(a_weighting_db(b.exact_hz) / 10.0))
            .collect();
        let banded: Vec<f64> = (0..axis.len)
            .map(|i| (0..bands.len()).map(|b| a[b] * h[b * axis.len + i]).sum())
            .collect();
        let source = wheel_source(0.0);
        let (lo, hi) = (bands[0].lower_hz, bands.last().unwrap().upper_hz);
        let rec = [0.0, 7.5, 4.4];
        let d = 6.75f64.hypot(3.5);
        let reference = |t: f64| -> f64 {
            let dt = 1e-6;
            ws.q2
                .iter()
                .enumerate()
                .map(|(k, q2)| {
                    let omega = 2.0 * PI * f0 * (k + 1) as f64;
                    let p = source.time_signal(t, omega, rec);
                    // Instantaneous frequency from the phase of the direct wave's emission time.
                    let g1 = Retarded::at(t - dt, AIR.speed * (t - dt), d, AIR);
                    let g2 = Retarded::at(t + dt, AIR.speed * (t + dt), d, AIR);
                    let f = omega * (g2.tau - g1.tau) / (2.0 * dt) / (2.0 * PI);
                    if f < lo || f >= hi {
                        return 0.0;
                    }
                    2.0 * q2 * p.norm_sqr() * 10f64.powf(a_weighting_db(f) / 10.0)
                })
                .sum()
        };
        let db = |x: f64| 10.0 * x.log10();
        for i in (0..axis.len).step_by(10) {
            let t = axis.at(i);
            if t.abs() > 3.0 {
                continue;
            }
            let diff = db(banded[i]) - db(reference(t));
            assert!(diff.abs() < 0.2, "t {t:.2} s: {diff:.3} dB");
        }
        // F weighting: the history's 10 ms samples against the reference on 1 ms.
        let fine = TimeAxis::covering(-4.0, 4.0, 0.001);
        let ms: Vec<f64> = fine.times().iter().map(|t| reference(*t)).collect();
        let lmax = |v: Vec<f64>| db(v.into_iter().fold(0.0, f64::max));
        let want = lmax(f_weighted(&ms, fine));
        let got = lmax(f_weighted(&banded, axis));
        assert!((got - want).abs() < 0.1, "L_AFmax {got:.3} vs {want:.3}");
    }

    #[test]
    fn exponential_weighting_of_a_step_and_of_a_constant() {
        // A ramp from 0 to 1 over the first step, then 1: after the ramp,
        // y = y₁ e^{−(t−h)/τ} + 1 − e^{−(t−h)/τ}, y₁ = 1 − (τ/h)(1 − e^{−h/τ}).
        let axis = TimeAxis::covering(0.0, 2.0, 0.01);
        let ms: Vec<f64> = (0..axis.len)
            .map(|i| if i == 0 { 0.0 } else { 1.0 })
            .collect();
        let y = f_weighted(&ms, axis);
        let h = axis.step;
        let y1 = 1.0 - TAU_FAST_S / h * (1.0 - (-h / TAU_FAST_S).exp());
        for (i, v) in y.iter().enumerate().skip(1) {
            let e = (-(axis.at(i) - h) / TAU_FAST_S).exp();
            let exact = y1 * e + 1.0 - e;
            assert!(
                (v - exact).abs() < 1e-12,
                "t {}: {v} vs {exact}",
                axis.at(i)
            );
        }
        // A pulse's area survives the weighting (its tail decays inside the axis).
        let pulse: Vec<f64> = (0..axis.len)
            .map(|i| if (10..20).contains(&i) { 1.0 } else { 0.0 })
            .collect();
        let w = f_weighted(&pulse, axis);
        let (a, b) = (
            integral(&pulse, axis, 0.0, 2.0),
            integral(&w, axis, 0.0, 2.0),
        );
        assert!((a - b).abs() < 1e-5 * a, "{a} vs {b}");
    }

    #[test]
    fn the_iso_3095_quantities_obey_their_identities() {
        // A level that is constant over Tp and zero outside: L_pAeq,Tp = TEL = L, L_AFmax → L
        // (the F weighting has settled), SEL = TEL + 10 lg(Tp/1 s); TEL = L_pAeq,T + 10 lg(T/Tp).
        let axis = TimeAxis::covering(-2.0, 6.0, 0.005);
        let (tf, tp) = (0.0, 2.0);
        let ms: Vec<f64> = axis
            .times()
            .iter()
            .map(|t| {
                if (tf..=tf + tp).contains(t) {
                    4e-4
                } else {
                    0.0
                }
            })
            .collect();
        let q = passby_quantities(&ms, axis, tf, tp);
        let l = 10.0 * (4e-4 / 4e-10f64).log10();
        assert!((q.lpaeq_tp - l).abs() < 0.01, "{q:?}");
        assert!((q.tel - l).abs() < 0.02, "{q:?}");
        assert!((q.lpafmax - l).abs() < 0.01, "{q:?}");
        assert!((q.sel - q.tel - 10.0 * tp.log10()).abs() < 1e-9);
        let whole = axis.at(axis.len - 1) - axis.start;
        let leq_t = 10.0 * (integral(&ms, axis, -2.0, 6.0) / whole / 4e-10).log10();
        assert!((q.tel - leq_t - 10.0 * (whole / tp).log10()).abs() < 1e-9);
    }

    #[test]
    fn track_history_integrates_to_its_energy_and_peaks_with_the_train() {
        let motion = AIR;
        let pattern = Pattern {
            wheelsets: vec![(-1.25, 1.0), (1.25, 1.0)],
            energy_decay_per_m: 0.2,
        };
        let line = LineGeometry {
            distance: 7.2,
            image_distance: 7.5,
        };
        let axis = TimeAxis::covering(-30.0, 30.0, 0.01);
        let h = track_history(&pattern, line, motion, 1e-3, axis, 500.0);
        let e = integral(&h, axis, -30.0, 30.0);
        // All but the tails beyond ±30 s (d/π X per side for X = c·30 s).
        let tail = 2.0 * 7.35 / (PI * motion.speed * 30.0);
        assert!((e / 1e-3 - (1.0 - tail)).abs() < 2e-3, "{e}");
        // The maximum is heard a little after the pattern passes (retardation: d/c₀ ≈ 21 ms).
        let i = (0..axis.len)
            .max_by(|a, b| h[*a].total_cmp(&h[*b]))
            .unwrap();
        assert!(axis.at(i) > 0.0 && axis.at(i) < 0.05, "{}", axis.at(i));
        // A compact pattern heard from elements ±40 m away: the approach is louder than the
        // recession by the Jacobian (1 + M x/R)/(1 − M x/R) (its energy arrives compressed in
        // time).
        let narrow = Pattern {
            wheelsets: vec![(0.0, 1.0)],
            energy_decay_per_m: 8.0,
        };
        let h = track_history(&narrow, line, motion, 1e-3, axis, 500.0);
        let m = motion.mach();
        let r = 40f64.hypot(7.2);
        let t_of = |x: f64| (x + m * r) / motion.speed;
        let want = (1.0 + m * 40.0 / r) / (1.0 - m * 40.0 / r);
        let at = |t: f64| {
            let s = (t - axis.start) / axis.step;
            let (i, u) = (s.floor() as usize, s - s.floor());
            h[i] * (1.0 - u) + h[i + 1] * u
        };
        let got = at(t_of(-40.0)) / at(t_of(40.0));
        assert!((got / want - 1.0).abs() < 0.01, "{got} vs {want}");
    }

    /// The largest difference in dB between two histories where the reference is within
    /// `floor_db` of its maximum.
    fn worst_db(fast: &[f64], direct: &[f64], floor_db: f64) -> f64 {
        let top = direct.iter().copied().fold(0.0, f64::max);
        fast.iter()
            .zip(direct)
            .filter(|(_, d)| **d > top * 10f64.powf(-floor_db / 10.0))
            .map(|(f, d)| (10.0 * (f / d).log10()).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn track_history_by_correlation_is_the_direct_integral() {
        // A train's pattern (two bogies 17.5 m apart) at the rail's slowest and fastest decay,
        // near and far, at two speeds: the kernel tabulated once on the step that divides c Δt
        // against the kernel at every (sample, element) pair on the unaligned step.
        let wheelsets = vec![(0.0, 1.0), (-2.5, 0.8), (-17.5, 1.3), (-20.0, 0.5)];
        for speed in [160.0 / 3.6, 350.0 / 3.6] {
            let motion = Motion { speed, ..AIR };
            for decay in [0.05, 0.5, 3.0] {
                for (d, di) in [(7.0, 7.4), (25.1, 25.3)] {
                    let pattern = Pattern {
                        wheelsets: wheelsets.clone(),
                        energy_decay_per_m: decay,
                    };
                    let line = LineGeometry {
                        distance: d,
                        image_distance: di,
                    };
                    let axis = TimeAxis::covering(-6.0, 8.0, 0.01);
                    let fast = track_history(&pattern, line, motion, 1e-3, axis, 1000.0);
                    let direct = track_history_direct(&pattern, line, motion, 1e-3, axis, 1000.0);
                    // The two steps differ (h against c Δt / ⌈c Δt / h⌉): what remains is the
                    // trapezoidal rule's error at the pattern's kinks, below 0.005 dB.
                    let worst = worst_db(&fast, &direct, 40.0);
                    assert!(worst < 5e-3, "c {speed}, 2α {decay}, d {d}: {worst} dB");
                }
            }
        }
    }

    /// Consecutive bands of every length from 0 to 9 harmonics: each band's sums in lanes equal
    /// the sums harmonic by harmonic, and the phasors carried from band to band stay those of
    /// the next harmonic.
    #[test]
    fn band_sums_in_lanes_are_the_sums_harmonic_by_harmonic() {
        let q2: Vec<f64> = (1..=100)
            .map(|k| 1.0 + (k as f64 * 0.61).sin().powi(2))
            .collect();
        let phis = [0.37, -1.9];
        let rot4: Vec<C64> = phis
            .iter()
            .map(|p| C64::from_polar(1.0, -4.0 * p))
            .collect();
        let mut phasor: Vec<[C64; LANES]> = phis
            .iter()
            .map(|p| std::array::from_fn(|l| C64::from_polar(1.0, -p * (1 + l) as f64)))
            .collect();
        let mut sums = vec![[C64::new(0.0, 0.0); 3]; 2];
        let mut k = 1;
        for len in (0..10).chain((0..10).rev()) {
            let ks = k..k + len;
            let (s0, s2) = band_sums(&q2, ks.clone(), &rot4, &mut phasor, &mut sums);
            let e0: f64 = ks.clone().map(|k| q2[k - 1]).sum();
            let e2: f64 = ks.clone().map(|k| q2[k - 1] * (k * k) as f64).sum();
            assert!(
                (s0 - e0).abs() <= 1e-13 * e0.max(1.0) && (s2 - e2).abs() <= 1e-13 * e2.max(1.0)
            );
            for (p, phi) in phis.iter().enumerate() {
                for (m, got) in sums[p].iter().enumerate() {
                    let want: C64 = ks
                        .clone()
                        .map(|k| {
                            q2[k - 1]
                                * (k as f64).powi(m as i32)
                                * C64::from_polar(1.0, -phi * k as f64)
                        })
                        .sum();
                    let err = (got - want).norm();
                    assert!(
                        err <= 1e-12 * (1.0 + want.norm()),
                        "len {len}, pair {p}, m {m}: {err}"
                    );
                }
                for (l, got) in phasor[p].iter().enumerate() {
                    let want = C64::from_polar(1.0, -phi * (ks.end + l) as f64);
                    assert!((got - want).norm() < 1e-12, "len {len}, lane {l}");
                }
            }
            k = ks.end;
        }
    }

    #[test]
    fn wheel_history_by_pair_sums_is_the_direct_sum() {
        // Monopole and dipole, over the ground and in free field, two wheelsets with a comb
        // that varies over decades: the band sums by pairs against the harmonics one by one.
        let f0 = 2.1;
        let mut a = flat_comb(f0);
        for (k, q) in a.q2.iter_mut().enumerate() {
            *q *= 1.0 + 30.0 * ((k as f64) * 0.37).sin().powi(2);
        }
        let b = WheelsetSource {
            x0: -2.5,
            q2: a.q2.iter().rev().copied().collect(),
        };
        let wheelsets = [a, b];
        let bands = bands_between(100.0, 5000.0);
        let axis = TimeAxis::covering(-1.0, 1.0, 0.01);
        for pole in [WheelPole::Monopole, WheelPole::DipoleY] {
            for ground in [true, false] {
                let geometry = WheelGeometry {
                    pole,
                    ground,
                    ..wheel_at([7.5, 4.4])
                };
                let fast = wheel_history(&wheelsets, f0, geometry, AIR, &bands, axis);
                let direct = wheel_history_direct(&wheelsets, f0, geometry, AIR, &bands, axis);
                let worst = fast
                    .iter()
                    .zip(&direct)
                    .map(|(f, d)| (f - d).abs() / d.abs().max(1e-300))
                    .filter(|r| r.is_finite())
                    .fold(0.0, f64::max);
                // The dipole is two monopoles ±1/δ a millimetre apart: squared before they are
                // summed, their cancellation costs digits ((kδ)² of them), so 1e-5 there.
                let tol = match pole {
                    WheelPole::Monopole => 1e-10,
                    WheelPole::DipoleY => 1e-5,
                };
                assert!(worst < tol, "{pole:?}, ground {ground}: {worst}");
            }
        }
    }

    #[test]
    fn bogies_modulate_the_level_near_the_track_and_less_far_away() {
        // Twelve identical bogies 17.5 m apart (wheelbase 2.5 m): the F-weighted level in the
        // middle of the pass-by oscillates at V / 17.5 m, deeply at 2.5 m from the wheels,
        // little at 25 m.
        let f0 = 40.0;
        let ws = flat_comb(f0);
        let spacing = 17.5;
        let wheelsets: Vec<WheelsetSource> = (0..12)
            .flat_map(|j| [0.0, 2.5].map(|o| -(j as f64 * spacing + o)))
            .map(|x0| WheelsetSource { x0, ..ws.clone() })
            .collect();
        let bands = bands_between(100.0, 5000.0);
        let axis = TimeAxis::covering(0.0, 12.0 * spacing / AIR.speed, 0.005);
        let depth_and_period = |y: f64| -> (f64, f64) {
            let geometry = WheelGeometry {
                source: [0.75, 0.9],
                receiver: [0.75 + y, 0.9],
                ground: false,
                pole: WheelPole::Monopole,
            };
            let h = wheel_history(&wheelsets, f0, geometry, AIR, &bands, axis);
            let ms: Vec<f64> = (0..axis.len)
                .map(|i| (0..bands.len()).map(|b| h[b * axis.len + i]).sum())
                .collect();
            let l: Vec<f64> = f_weighted(&ms, axis)
                .iter()
                .map(|x| 10.0 * x.log10())
                .collect();
            // The middle third, away from the train's ends.
            let mid = &l[axis.len / 3..2 * axis.len / 3];
            let (lo, hi) = mid
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
            // The period: mean spacing of the local maxima.
            let peaks: Vec<usize> = (1..mid.len() - 1)
                .filter(|i| mid[*i] > mid[i - 1] && mid[*i] >= mid[i + 1])
                .collect();
            let period =
                (peaks[peaks.len() - 1] - peaks[0]) as f64 * axis.step / (peaks.len() - 1) as f64;
            (hi - lo, period)
        };
        let want = spacing / AIR.speed;
        let (near, p_near) = depth_and_period(2.5);
        let (mid, p_mid) = depth_and_period(7.5);
        let (far, _) = depth_and_period(25.0);
        assert!((p_near / want - 1.0).abs() < 0.02, "{p_near} vs {want}");
        assert!((p_mid / want - 1.0).abs() < 0.02, "{p_mid} vs {want}");
        assert!(
            near > 1.0 && near > 3.0 * mid && mid > 1.5 * far,
            "{near} {mid} {far}"
        );
    }
}
