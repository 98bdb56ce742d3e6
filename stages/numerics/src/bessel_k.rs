//! Modified Bessel functions `K₀(z)` and `K₁(z)` of complex argument in the closed right half
//! plane (`Re z ≥ 0`, z ≠ 0): the kernels of the 2.5D acoustics, `z = κr` on the radiating branch,
//! evaluated millions of times per node. Three regions, each with the fastest exact method:
//!
//! - `|z| ≤ 3`: Temme's series for order 0 (Temme 1975, J. Comput. Phys. 19; Press et al.,
//!   *Numerical Recipes* §6.7), `K₀ = Σ c_k f_k`, `K₁ = (2/z) Σ c_k (p_k − k f_k)` with
//!   `c_k = (z²/4)^k / k!`, `f_0 = −ln(z/2) − γ`, `p_k = q_k = 1/(2 k!)`,
//!   `f_k = (k f_{k−1} + p_{k−1} + q_{k−1}) / k²`; its cancellation costs at most `~e^{2|z|}/|z|`
//!   ulps on the real axis (1e-14 at |z| = 3);
//! - `|z| ≥ 17`: Hankel's asymptotic expansion (Abramowitz & Stegun 9.7.2)
//!   `K_ν(z) ~ sqrt(π/2z) e^{−z} Σ_k a_k(ν) z^{−k}`, `a_k = Π_{m≤k} (4ν² − (2m − 1)²) / (k! 8^k)`,
//!   summed to its smallest term, below `e^{−2|z|} < 2e-15` of the result;
//! - in between, the Amos routines of `complex-bessel` (one sequence call for both orders).
//!
//! About 1e-15 relative to Amos everywhere (the tests of `rnpipe-radiation`). Results in the
//! subnormal range (`Re z ≳ 708`) are returned as 0.

use crate::C64;

const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;
const EPS: f64 = 1e-16;

/// `[K₀(z), K₁(z)]`, z ≠ 0 (NaN at z = 0, where both are infinite, and for non-finite z). The
/// fast expansions serve `Re z ≥ 0`; the left half plane, which the 2.5D kernels do not meet,
/// goes to Amos.
pub fn k0_k1(z: C64) -> [C64; 2] {
    if z == C64::new(0.0, 0.0) || !z.is_finite() {
        return [C64::new(f64::NAN, f64::NAN); 2];
    }
    let r2 = z.norm_sqr();
    let k = if z.re < 0.0 {
        amos(z)
    } else if r2 <= 9.0 {
        series(z)
    } else if r2 >= 17.0 * 17.0 {
        asymptotic(z)
    } else {
        amos(z)
    };
    k.map(flush_subnormal)
}

/// Values below the smallest normal number (`Re z ≳ 708`) become 0: subnormals carry too few
/// digits for any relative tolerance of the integrals they enter (an adaptive quadrature of them
/// cannot converge), and at 1e-308 of the near field they carry nothing physical either.
fn flush_subnormal(v: C64) -> C64 {
    let tiny = |x: f64| x.abs() < f64::MIN_POSITIVE;
    if tiny(v.re) && tiny(v.im) {
        C64::new(0.0, 0.0)
    } else {
        v
    }
}

fn amos(z: C64) -> [C64; 2] {
    let mut out = [C64::new(0.0, 0.0); 2];
    match complex_bessel::besselk_seq_into(0.0, z, complex_bessel::Scaling::Exponential, &mut out) {
        Ok(_) => {
            let e = (-z).exp();
            [out[0] * e, out[1] * e]
        }
        Err(_) => [C64::new(f64::NAN, f64::NAN); 2],
    }
}

fn asymptotic(z: C64) -> [C64; 2] {
    let inv8z = 1.0 / (8.0 * z);
    let mut out = [C64::new(0.0, 0.0); 2];
    for (nu, o) in out.iter_mut().enumerate() {
        let mu = 4.0 * (nu * nu) as f64;
        let mut term = C64::new(1.0, 0.0);
        let mut sum = term;
        let mut last = f64::INFINITY;
        for k in 1..60 {
            let m = (2 * k - 1) as f64;
            term *= (mu - m * m) / k as f64 * inv8z;
            let size = term.norm_sqr();
            if size >= last || size < sum.norm_sqr() * (EPS * EPS) {
                break;
            }
            sum += term;
            last = size;
        }
        *o = sum;
    }
    let front = (std::f64::consts::PI / (2.0 * z)).sqrt() * (-z).exp();
    [out[0] * front, out[1] * front]
}

fn series(z: C64) -> [C64; 2] {
    let half = 0.5 * z;
    let d = half * half;
    let mut ff = -(half.ln()) - EULER_GAMMA;
    let (mut p, mut q) = (0.5, 0.5);
    let mut c = C64::new(1.0, 0.0);
    let mut sum = ff;
    let mut sum1 = C64::new(p, 0.0);
    for i in 1..200 {
        let fi = i as f64;
        ff = (fi * ff + p + q) / (fi * fi);
        c *= d / fi;
        p /= fi;
        q /= fi;
        let del = c * ff;
        sum += del;
        sum1 += c * (p - fi * ff);
        if del.norm_sqr() < sum.norm_sqr() * (EPS * EPS) {
            break;
        }
    }
    [sum, 2.0 * sum1 / z]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms_on_the_real_axis() {
        // K₀(1) and K₁(1) (Abramowitz & Stegun Table 9.8), and K₁ ~ 1/z for small z.
        let [k0, k1] = k0_k1(C64::new(1.0, 0.0));
        assert!((k0.re - 0.421_024_438_240_708_3).abs() < 1e-15, "{k0}");
        assert!((k1.re - 0.601_907_230_197_234_6).abs() < 1e-15, "{k1}");
        let z = C64::new(1e-8, 0.0);
        let [k0, k1] = k0_k1(z);
        assert!((k1 * z - 1.0).norm() < 1e-14, "{k1}");
        assert!((k0.re - (-(0.5e-8f64).ln() - EULER_GAMMA)).abs() < 1e-12);
        // Where the regions meet, each expansion agrees with Amos.
        for z in [
            C64::new(2.9, 0.5),
            C64::new(0.2, 2.99),
            C64::new(16.9, 1.0),
            C64::new(0.1, 17.1),
        ] {
            let a = amos(z);
            for (o, r) in [series(z), asymptotic(z)].iter().zip([3.0, 17.0]) {
                if (z.norm() - r).abs() < 0.5 {
                    for n in 0..2 {
                        assert!((o[n] - a[n]).norm() < 2e-14 * a[n].norm(), "K{n}({z})");
                    }
                }
            }
        }
    }

    #[test]
    fn subnormal_results_are_flushed_to_zero() {
        assert_eq!(k0_k1(C64::new(725.0, 0.0)), [C64::new(0.0, 0.0); 2]);
        assert!(k0_k1(C64::new(700.0, 0.0))[0].re > f64::MIN_POSITIVE);
    }

    #[test]
    fn wronskian_with_i0_i1_holds_in_the_right_half_plane() {
        // I₀ K₁ + I₁ K₀ = 1/z (A&S 9.6.15), I_ν from their power series.
        let i01 = |z: C64| {
            let (mut i0, mut i1) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
            let mut t = C64::new(1.0, 0.0);
            for k in 0..200 {
                i0 += t;
                i1 += t * (0.5 * z) / (k as f64 + 1.0);
                t *= (0.25 * z * z) / ((k as f64 + 1.0) * (k as f64 + 1.0));
            }
            (i0, i1)
        };
        for &(re, im) in &[(0.3, 0.0), (0.0, 1.7), (2.5, -3.0), (0.01, 6.0), (5.0, 0.0)] {
            let z = C64::new(re, im);
            let [k0, k1] = k0_k1(z);
            let (i0, i1) = i01(z);
            let w = (i0 * k1 + i1 * k0) * z;
            assert!((w - 1.0).norm() < 1e-12, "z = {z}: {w}");
        }
    }
}
