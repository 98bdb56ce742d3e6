//! Slab sound transfer functions by the Rayleigh integral reduced to 2.5D (Eq. 22).
//!
//! The slab is a baffled strip of width b_s, infinitely long along x, whose velocity is the
//! travelling wave `Φ_j(y) e^{i(2πft − βx)}` (Eq. 20; the sign of β does not matter here). The
//! Rayleigh integral `p = (iωρ₀/2π) ∫∫ v e^{−ik₀R}/R dS` (e^{+iωt}) integrated over x with
//! `∫ e^{−iβx'} e^{−ik₀R}/R dx' = 2 K₀(κr)` gives Eq. 22:
//! `p̃_j(β, y, z) = 2 i f ρ₀ ∫_{−b/2}^{b/2} Φ_j(y') K₀(κ r) dy'`, `r = √((y − y')² + z²)`,
//! κ on the radiating branch (see [`crate::bem2p5d::kappa`]). The lateral functions are those of
//! stage 2: `Φ_j(y) = p̂_j(2y/b_s)`, the orthonormal Legendre polynomials of the slab's Ritz
//! basis. The integrand is logarithmically singular at y' = y when the receiver is on the
//! surface (z → 0); the integral is split there and integrated adaptively (Gauss–Kronrod), which
//! copes with the end-point logarithm.

use crate::bem2p5d::k0;
use num_complex::Complex64 as C64;
use rnpipe_numerics::legendre::orthonormal_with_derivatives;
use rnpipe_numerics::quadrature::{integrate_adaptive, AdaptiveOptions};

/// `SSTF_j(f, β)` for j = 0..n at the receiver (y, z) (z ≥ 0 above the slab surface), for a
/// given κ (Pa per m/s of slab velocity amplitude): `2ifρ₀ ∫ Φ_j K₀(κr) dy'`.
pub fn sstf_kappa(
    f_hz: f64,
    kappa: C64,
    rho0: f64,
    width: f64,
    n: usize,
    receiver: [f64; 2],
) -> Vec<C64> {
    let c = C64::new(0.0, 2.0 * f_hz * rho0);
    strip_integrals(kappa, width, n, receiver)
        .into_iter()
        .map(|x| c * x)
        .collect()
}

/// The net source strengths `(1/π) ∫ Φ_j dy'` (m): `b/(π√2)` for the uniform function
/// `Φ_0 = p̂_0 = 1/√2`, zero for the others (orthogonal to it).
pub fn net_strengths(width: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|j| {
            if j == 0 {
                width / (std::f64::consts::PI * std::f64::consts::SQRT_2)
            } else {
                0.0
            }
        })
        .collect()
}

/// `∫_{−b/2}^{b/2} Φ_j(y') K₀(κ r) dy'` for j = 0..n at the receiver (y, z).
pub fn strip_integrals(kappa: C64, width: f64, n: usize, receiver: [f64; 2]) -> Vec<C64> {
    let (y, z) = (receiver[0], receiver[1].abs());
    let h = 0.5 * width;
    let mut bps = vec![-h, h];
    if y > -h && y < h {
        bps.insert(1, y);
    }
    let (v, _) = integrate_adaptive(
        |yp, out| {
            let r = ((y - yp).powi(2) + z * z).sqrt().max(1e-300);
            let k0v = k0(kappa * r);
            let (phi, _, _) = orthonormal_with_derivatives(n, yp / h);
            for j in 0..n {
                out[j] = k0v * phi[j];
            }
        },
        &bps,
        n,
        AdaptiveOptions {
            rel_tol: 1e-9,
            abs_tol: 0.0,
            max_panels: 20_000,
        },
    );
    v
}
