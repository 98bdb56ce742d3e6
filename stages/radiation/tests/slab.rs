//! Eq. 22 against a direct 3D Rayleigh integral of the same travelling wave, below and above k₀.
//! The air is given a small loss (k₀ with a negative imaginary part, e^{+iωt}) so that the
//! double integral over the strip and the whole x axis converges absolutely; the reduced form
//! uses the same complex k₀.

use num_complex::Complex64 as C64;
use rnpipe_numerics::legendre::orthonormal_with_derivatives;
use rnpipe_numerics::quadrature::{gauss_legendre, integrate_adaptive, AdaptiveOptions};
use rnpipe_radiation::rayleigh::sstf_kappa;
use std::f64::consts::PI;

#[test]
fn reduced_rayleigh_integral_matches_the_direct_3d_integral() {
    let (rho0, c0, b) = (1.21, 343.0, 2.55);
    let f = 400.0;
    let k0 = C64::new(2.0 * PI * f / c0, -0.1 * 2.0 * PI * f / c0);
    let n = 4;
    for beta_ratio in [0.5, 2.0] {
        let beta = beta_ratio * k0.re;
        let kappa = (C64::new(beta * beta, 0.0) - k0 * k0).sqrt();
        let kappa = if kappa.re < 0.0 { -kappa } else { kappa };
        for receiver in [[0.3, 0.6], [3.0, 1.2], [0.9, 0.05]] {
            let reduced = sstf_kappa(f, kappa, rho0, b, n, receiver);
            // Direct: (iωρ₀/2π) ∫∫ Φ_j(y') e^{−iβx'} e^{−ik₀R}/R dx' dy' at x = 0.
            let (gy, wy) = gauss_legendre(32);
            let xmax = 24.0 / (-k0.im);
            let mut direct = vec![C64::new(0.0, 0.0); n];
            // Split the strip at the receiver's y for the near-surface case.
            let h = 0.5 * b;
            let cuts: Vec<f64> = if receiver[0].abs() < h {
                vec![-h, receiver[0], h]
            } else {
                vec![-h, h]
            };
            for w in cuts.windows(2) {
                for (t, wt) in gy.iter().zip(&wy) {
                    let yp = 0.5 * (w[0] + w[1]) + 0.5 * (w[1] - w[0]) * t;
                    let jac = 0.5 * (w[1] - w[0]) * wt;
                    let rho2 = (receiver[0] - yp).powi(2) + receiver[1].powi(2);
                    let (inner, _) = integrate_adaptive(
                        |x, out| {
                            let r = (x * x + rho2).sqrt();
                            out[0] =
                                (C64::new(0.0, -beta * x) - C64::new(0.0, 1.0) * k0 * r).exp() / r;
                        },
                        &[-xmax, -1.0, 0.0, 1.0, xmax],
                        1,
                        AdaptiveOptions {
                            rel_tol: 1e-10,
                            abs_tol: 0.0,
                            max_panels: 200_000,
                        },
                    );
                    let (phi, _, _) = orthonormal_with_derivatives(n, yp / h);
                    for j in 0..n {
                        direct[j] += jac * phi[j] * inner[0];
                    }
                }
            }
            let c = C64::new(0.0, 2.0 * PI * f * rho0 / (2.0 * PI));
            for j in 0..n {
                let d = c * direct[j];
                let e = (reduced[j] - d).norm() / d.norm();
                println!("beta/k0 = {beta_ratio}, receiver {receiver:?}, Φ_{j}: |p| = {:.4e}, relative difference {e:.1e}", d.norm());
                // The direct integral is truncated where the lossy field has decayed by e^{−24}:
                // an absolute floor of 1e-9 Pa (near-field levels are 10² Pa), which only the
                // evanescent field far away (1e-10 Pa) reaches.
                assert!(
                    (reduced[j] - d).norm() < 1e-6 * d.norm() + 1e-9,
                    "{beta_ratio} {receiver:?} {j}: {e}"
                );
            }
        }
    }
}
