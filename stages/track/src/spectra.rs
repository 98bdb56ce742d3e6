//! Velocity spectra of rail and slab under a moving harmonic load, as sums of travelling waves
//! (Eqs. 6–8), in the form steps 5 and 6 use (the coefficients μ and λ of Eqs. 25 and 28).
//!
//! For a unit load `e^{iΩt}` on rail 1 moving at speed `c` and at `x0` at t = 0, the spectrum at
//! frequency f is the response to the travelling-wave load of wavenumber
//! `β* = (Ω − 2πf)/c` (Eq. 7), weighted `e^{−iβ* x0}/c`, with velocity = `i2πf` × displacement:
//!
//! - rail 1: `v̂_R(x, f) = Σ_j μ_j e^{iβ_j x} e^{−iβ* x0}`, `μ_j = (i2πf/c) A_j(β*, 2πf)` (one shape
//!   function for the Timoshenko rail);
//! - slab: `v̂_S(x, y, f) = Σ_j Σ_m λ_jm Φ_m(y) e^{iβ_j x} e^{−iβ* x0}` (Eq. 25), with the lateral
//!   shape functions `Φ_m(y) = p̂_m(2y/b_s)` (the orthonormal Legendre polynomials of the slab's
//!   Ritz basis) and `λ_jm = (i2πf/c) (1/L) ∫_slab u_{0,m}(ξ) e^{−iβ_j ξ} dξ`, where
//!   `u_0(ξ, y) = Σ_m u_{0,m}(ξ) Φ_m(y)` is the displacement of the slab of bay 0 (zero in the joint
//!   gap), from the modal amplitudes `q_n = Σ_s ψ_n(s) F_s / (ω_n*² − ω²)` of all Ritz modes.
//!
//! `β_j = β* − 2πj/L`. These need no wavenumber integral: one Floquet solve per (f, β*).

use crate::periodic::{harmonic_phases, Loading, Track};
use crate::slab_modes::SlabModes;
use crate::timoshenko::sign;
use num_complex::Complex64 as C64;
use rnpipe_numerics::oscillatory::spherical_bessel;
use std::f64::consts::PI;

/// Rail and slab velocity harmonics at one spectral frequency.
#[derive(Clone, Debug)]
pub struct VelocityHarmonics {
    /// β* (rad/m).
    pub beta_star: f64,
    /// `μ_j`, `j = −J..=J` (index j + J), (m/s)/Hz per N.
    pub rail: Vec<C64>,
    /// `λ_jm`, `[j + J][m]`, m over the lateral Legendre functions.
    pub slab: Vec<Vec<C64>>,
}

/// The track, its slab seats and slab field, and the loading case.
#[derive(Clone, Copy, Debug)]
pub struct TrackSystem<'a> {
    /// The periodic track.
    pub track: &'a Track,
    /// Slab modes at the seats (slab foundation).
    pub seats: Option<&'a crate::periodic::SeatModes>,
    /// The slab field for the slab velocity (slab foundation).
    pub slab: Option<SlabField<'a>>,
    /// Loading case.
    pub loading: Loading,
}

/// The slab model the spectra need.
#[derive(Clone, Copy, Debug)]
pub struct SlabField<'a> {
    /// All Ritz modes of the slab.
    pub modes: &'a SlabModes,
    /// CA layer stiffness per area (N/m³) and loss factor.
    pub ca_stiffness: f64,
    /// CA layer loss factor.
    pub ca_loss_factor: f64,
    /// Slab concrete loss factor.
    pub slab_loss_factor: f64,
    /// The mode shapes at the seats, if precomputed ([`SeatShapes::new`]; else computed per call).
    pub seat_shapes: Option<&'a SeatShapes>,
}

/// The slab's mode shapes ψ_n at the seats of both rails, `[rail][s][n]`: they do not depend on
/// (β, ω), so callers that evaluate many spectra compute them once.
#[derive(Clone, Debug, PartialEq)]
pub struct SeatShapes(pub [Vec<Vec<f64>>; 2]);

impl SeatShapes {
    /// Shapes of `modes` at the track's fasteners on both rails.
    pub fn new(track: &Track, modes: &SlabModes) -> SeatShapes {
        SeatShapes([0, 1].map(|r| {
            track
                .fasteners
                .iter()
                .map(|&x| modes.shapes_at(x, track.rail_y[r]))
                .collect()
        }))
    }
}

/// Modal amplitudes of the slab of bay 0 under seat forces `F_s` (rail 1) and `±F_s` (rail 2).
fn modal_amplitudes(
    track: &Track,
    slab: &SlabField<'_>,
    forces: &[C64],
    omega: f64,
    loading: Loading,
) -> Vec<C64> {
    let m = slab.modes;
    let sg = sign(omega);
    let ca = slab.ca_stiffness / m.mass_per_area;
    let mut q = vec![C64::new(0.0, 0.0); m.len()];
    let computed;
    let shapes = match slab.seat_shapes {
        Some(sh) => sh,
        None => {
            computed = SeatShapes::new(track, m);
            &computed
        }
    };
    for (s, f) in forces.iter().enumerate() {
        let (a, b) = (&shapes.0[0][s], &shapes.0[1][s]);
        for n in 0..m.len() {
            q[n] += (a[n] + loading.sign() * b[n]) * f;
        }
    }
    for n in 0..m.len() {
        let w2 = C64::new(
            m.omega2_free[n],
            m.omega2_free[n] * slab.slab_loss_factor * sg,
        ) + C64::new(ca, ca * slab.ca_loss_factor * sg);
        q[n] /= w2 - omega * omega;
    }
    q
}

/// `∫_slab p̂_i(ξ(x)) e^{−iβx} dx` for every polynomial i, in closed form: with
/// `x = x_c + (l/2) ξ` and `a = β l/2`, `∫_{−1}^{1} p̂_i(ξ) e^{−iaξ} dξ = √((2i+1)/2) · 2 i^i j_i(−a)`
/// (the plane wave's Legendre expansion, A&S 10.1.47), j_i the spherical Bessel functions.
fn legendre_transforms(m: &SlabModes, beta: f64) -> Vec<C64> {
    let half = 0.5 * m.length;
    let j = spherical_bessel(m.order.along.saturating_sub(1), -beta * half);
    let phase = (-C64::i() * beta * m.x_centre).exp() * half;
    let mut ik = phase;
    (0..m.order.along)
        .map(|i| {
            let v = ik * (2.0 * j[i] * ((2 * i + 1) as f64 / 2.0).sqrt());
            ik *= C64::i();
            v
        })
        .collect()
}

/// Velocity harmonics at spectral frequency `f` (Hz) for a unit load of angular frequency
/// `omega_load` moving at `speed` > 0 on rail 1.
pub fn velocity_harmonics(
    sys: &TrackSystem<'_>,
    speed: f64,
    omega_load: f64,
    f: f64,
    j_max: usize,
) -> VelocityHarmonics {
    velocity_harmonics_where(sys, speed, omega_load, f, j_max, &|_| true)
}

/// [`velocity_harmonics`] with the slab coefficients λ_jm computed only for the space harmonics
/// whose wavenumber β_j satisfies `keep` (the others are left empty): the slab's Legendre
/// transforms are the costly part, and only waves that reach a receiver need them.
pub fn velocity_harmonics_where(
    sys: &TrackSystem<'_>,
    speed: f64,
    omega_load: f64,
    f: f64,
    j_max: usize,
    keep: &dyn Fn(f64) -> bool,
) -> VelocityHarmonics {
    velocity_harmonics_batch(sys, speed, &[omega_load], f, j_max, keep)
        .pop()
        .expect("one load frequency in, one out")
}

/// [`velocity_harmonics_where`] for many load frequencies at one spectral frequency f. Each
/// load frequency needs its own Floquet solve, but the slab's modal sums
/// `c_ik = Σ_n q_n a_{n,ik}` (Ritz coefficients a of every mode n, the bulk of the arithmetic)
/// of all of them are one real matrix product `[c_re c_im] = Aᵀ [q_re q_im]`.
pub fn velocity_harmonics_batch(
    sys: &TrackSystem<'_>,
    speed: f64,
    omega_loads: &[f64],
    f: f64,
    j_max: usize,
    keep: &dyn Fn(f64) -> bool,
) -> Vec<VelocityHarmonics> {
    let omega = 2.0 * PI * f;
    let (track, loading) = (sys.track, sys.loading);
    let phases = harmonic_phases(track, j_max);
    let factor = C64::i() * omega / speed;
    let mut out = Vec::with_capacity(omega_loads.len());
    // (index into out, q) of the load frequencies whose solution has seat forces.
    let mut amplitudes: Vec<(usize, Vec<C64>)> = vec![];
    for &omega_load in omega_loads {
        let beta_star = (omega_load - omega) / speed;
        let sol = track.solve(beta_star, omega, loading, sys.seats);
        let mut a = vec![C64::new(0.0, 0.0); 2 * j_max + 1];
        sol.harmonics(track, j_max, &phases, &mut a);
        if let Some(sf) = &sys.slab {
            if !sol.forces.is_empty() {
                let q = modal_amplitudes(track, sf, &sol.forces, omega, loading);
                amplitudes.push((out.len(), q));
            }
        }
        out.push(VelocityHarmonics {
            beta_star,
            rail: a.iter().map(|v| v * factor).collect(),
            slab: vec![],
        });
    }
    if let (Some(sf), false) = (&sys.slab, amplitudes.is_empty()) {
        let c = modal_sums(sf.modes, &amplitudes);
        for (col, (k, _)) in amplitudes.iter().enumerate() {
            let h = &mut out[*k];
            h.slab = slab_harmonics(sf.modes, track, h.beta_star, j_max, keep, factor, |ik| {
                C64::new(c[(ik, col)], c[(ik, amplitudes.len() + col)])
            });
        }
    }
    out
}

/// `[c_re c_im] = Aᵀ [q_re q_im]`: column b (and B + b) holds the real (imaginary) part of
/// `c_ik = Σ_n q_n a_{n,ik}` of the b-th amplitude vector, row ik = i · across + k.
fn modal_sums(m: &SlabModes, amplitudes: &[(usize, Vec<C64>)]) -> nalgebra::DMatrix<f64> {
    let (n, b) = (m.len(), amplitudes.len());
    let rows = m.order.along * m.order.across;
    if b < 8 {
        // Too few columns to pay for copying Aᵀ: accumulate mode by mode.
        let mut c = nalgebra::DMatrix::zeros(rows, 2 * b);
        for (col, (_, q)) in amplitudes.iter().enumerate() {
            let (mut re, mut im) = (vec![0.0; rows], vec![0.0; rows]);
            for (qn, an) in q.iter().zip(&m.coeffs) {
                for ((r, i), a) in re.iter_mut().zip(im.iter_mut()).zip(an) {
                    *r += qn.re * a;
                    *i += qn.im * a;
                }
            }
            c.column_mut(col).copy_from_slice(&re);
            c.column_mut(b + col).copy_from_slice(&im);
        }
        return c;
    }
    let at = nalgebra::DMatrix::from_iterator(rows, n, m.coeffs.iter().flatten().copied());
    let q = nalgebra::DMatrix::from_fn(n, 2 * b, |j, col| {
        let v = amplitudes[col % b].1[j];
        if col < b {
            v.re
        } else {
            v.im
        }
    });
    at * q
}

/// `λ_jk = (iω/c)(1/L) Σ_i c_ik T_i(β_j)` for the kept space harmonics (Eq. 28), T the
/// [`legendre_transforms`]; `c(ik)` gives the modal sums.
fn slab_harmonics(
    m: &SlabModes,
    track: &Track,
    beta_star: f64,
    j_max: usize,
    keep: &dyn Fn(f64) -> bool,
    factor: C64,
    c: impl Fn(usize) -> C64,
) -> Vec<Vec<C64>> {
    let (pa, pc) = (m.order.along, m.order.across);
    let c: Vec<C64> = (0..pa * pc).map(c).collect();
    (0..=2 * j_max)
        .map(|jj| {
            let bj = beta_star - 2.0 * PI * (jj as f64 - j_max as f64) / track.bay_length;
            if !keep(bj) {
                return vec![];
            }
            let t = legendre_transforms(m, bj);
            (0..pc)
                .map(|k| {
                    (0..pa).map(|i| c[i * pc + k] * t[i]).sum::<C64>() * factor / track.bay_length
                })
                .collect()
        })
        .collect()
}

/// The slab displacement of bay 0 at (x, y) under the same travelling-wave load, by the modal sum
/// (for checks and plots).
pub fn slab_displacement(
    sys: &TrackSystem<'_>,
    slab: &SlabField<'_>,
    beta: f64,
    omega: f64,
    (x, y): (f64, f64),
) -> C64 {
    let sol = sys.track.solve(beta, omega, sys.loading, sys.seats);
    let q = modal_amplitudes(sys.track, slab, &sol.forces, omega, sys.loading);
    slab.modes
        .shapes_at(x, y)
        .iter()
        .zip(&q)
        .map(|(p, qn)| qn * *p)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{table1_slab, table1_track};
    use crate::periodic::{Foundation, SeatModes};
    use crate::slab_modes::{free_plate_modes, RitzOrder};
    use rnpipe_numerics::legendre::orthonormal_with_derivatives;
    use rnpipe_numerics::quadrature::gauss_legendre;

    #[test]
    fn a_batch_equals_its_load_frequencies_one_by_one() {
        let track = table1_track(Foundation::Slab);
        let s = table1_slab();
        let order = RitzOrder {
            along: 12,
            across: 6,
        };
        let modes = free_plate_modes(&s, order, 3.25);
        let seats = SeatModes::new(&track, &modes, s.ca_stiffness, s.ca_loss_factor, 0.0, 1e9);
        let sys = TrackSystem {
            track: &track,
            seats: Some(&seats),
            slab: Some(SlabField {
                modes: &modes,
                ca_stiffness: s.ca_stiffness,
                ca_loss_factor: s.ca_loss_factor,
                slab_loss_factor: 0.01,
                seat_shapes: None,
            }),
            loading: Loading::Antisymmetric,
        };
        let (speed, f, j_max) = (250.0 / 3.6, 180.0, 8);
        let keep = |b: f64| b.abs() < 10.0;
        // More load frequencies than the direct path takes, so the matrix product is checked.
        let loads: Vec<f64> = (0..12)
            .map(|i| 2.0 * PI * (40.0 + 30.0 * i as f64))
            .collect();
        let batch = velocity_harmonics_batch(&sys, speed, &loads, f, j_max, &keep);
        assert_eq!(batch.len(), loads.len());
        let mut kept = vec![];
        for (b, &w) in batch.iter().zip(&loads) {
            let one = velocity_harmonics_where(&sys, speed, w, f, j_max, &keep);
            assert_eq!(b.beta_star, one.beta_star);
            assert_eq!(b.rail, one.rail);
            assert_eq!(b.slab.len(), one.slab.len());
            kept.extend(one.slab.iter().map(|r| !r.is_empty()));
            for (rb, ro) in b.slab.iter().zip(&one.slab) {
                assert_eq!(rb.len(), ro.len());
                for (x, y) in rb.iter().zip(ro) {
                    assert!((x - y).norm() <= 1e-12 * y.norm().max(1e-300), "{x} vs {y}");
                }
            }
        }
        // Both kept and dropped harmonics occur.
        assert!(kept.contains(&true) && kept.contains(&false));
    }

    #[test]
    fn legendre_transforms_match_a_fine_gauss_rule() {
        let s = table1_slab();
        let order = RitzOrder {
            along: 14,
            across: 6,
        };
        let modes = free_plate_modes(&s, order, 3.25);
        let half = 0.5 * modes.length;
        for beta in [0.0f64, 1e-4, 0.8, -3.1, 9.7, 40.0, -180.0] {
            let (x, w) = gauss_legendre(60 + (2.0 * beta.abs() * half) as usize);
            let closed = legendre_transforms(&modes, beta);
            let mut gauss = vec![C64::new(0.0, 0.0); order.along];
            for (xi, wi) in x.iter().zip(&w) {
                let p = orthonormal_with_derivatives(order.along, *xi).0;
                let e = (-C64::i() * beta * (modes.x_centre + half * xi)).exp() * (wi * half);
                for (g, pi) in gauss.iter_mut().zip(&p) {
                    *g += e * *pi;
                }
            }
            // The Gauss sum cancels down from ∫|p̂| ~ l/2: its rounding is relative to that.
            let scale = gauss.iter().map(|v| v.norm()).fold(half, f64::max);
            for (i, (c, g)) in closed.iter().zip(&gauss).enumerate() {
                assert!(
                    (c - g).norm() < 1e-13 * scale,
                    "β = {beta}, i = {i}: {c} vs {g}"
                );
            }
        }
    }

    #[test]
    fn slab_harmonics_resynthesise_the_modal_displacement() {
        let track = table1_track(Foundation::Slab);
        let s = table1_slab();
        let modes = free_plate_modes(
            &s,
            RitzOrder {
                along: 14,
                across: 6,
            },
            3.25,
        );
        let seats = SeatModes::new(&track, &modes, s.ca_stiffness, s.ca_loss_factor, 0.0, 1e9);
        let field = SlabField {
            modes: &modes,
            ca_stiffness: s.ca_stiffness,
            ca_loss_factor: s.ca_loss_factor,
            slab_loss_factor: 0.0,
            seat_shapes: None,
        };
        let (speed, omega_load, f) = (300.0 / 3.6, 2.0 * PI * 90.0, 70.0);
        let j_max = 300;
        let sys = TrackSystem {
            track: &track,
            seats: Some(&seats),
            slab: Some(field),
            loading: Loading::Symmetric,
        };
        let h = velocity_harmonics(&sys, speed, omega_load, f, j_max);
        let factor = C64::i() * 2.0 * PI * f / speed;
        for &(x, y) in &[(3.25, 0.75), (1.3, -0.2), (5.0, 1.0)] {
            let eta = 2.0 * y / s.width;
            let (p, _, _) = orthonormal_with_derivatives(6, eta);
            let series: C64 = h
                .slab
                .iter()
                .enumerate()
                .map(|(jj, row)| {
                    let bj = h.beta_star - 2.0 * PI * (jj as f64 - j_max as f64) / track.bay_length;
                    row.iter().zip(&p).map(|(l, pk)| l * *pk).sum::<C64>()
                        * (C64::i() * bj * x).exp()
                })
                .sum::<C64>()
                / factor;
            let direct = slab_displacement(&sys, &field, h.beta_star, 2.0 * PI * f, (x, y));
            assert!(
                (series - direct).norm() < 1e-2 * direct.norm(),
                "({x}, {y}): {series} vs {direct}"
            );
        }
        // Rail: μ_j reproduces i2πf/c times the closed-form rail displacement.
        let sol = track.solve(h.beta_star, 2.0 * PI * f, Loading::Symmetric, Some(&seats));
        let x = 1.0;
        let series: C64 = h
            .rail
            .iter()
            .enumerate()
            .map(|(jj, m)| {
                m * (C64::i()
                    * (h.beta_star - 2.0 * PI * (jj as f64 - j_max as f64) / track.bay_length)
                    * x)
                    .exp()
            })
            .sum();
        let direct = sol.rail_displacement(&track, x) * factor;
        assert!(
            (series - direct).norm() < 2e-3 * direct.norm(),
            "{series} vs {direct}"
        );
    }
}
