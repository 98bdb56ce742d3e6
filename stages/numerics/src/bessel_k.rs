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
//! The 2.5D kernels meet only two rays, since κ is real (evanescent) or imaginary (radiating) and
//! r is real: there functions of real argument give them several times faster,
//!
//! - `z = x > 0`: `K₀(x)`, `K₁(x)` by the series above in real arithmetic for x ≤ 2, and beyond
//!   by the trapezoidal rule on `K_ν(x) = ∫₀^∞ e^{−x cosh t} cosh(νt) dt` after the change of
//!   variable `x (cosh t − 1) = u²`, which makes the integrand a Gaussian times a slowly varying
//!   factor (error `~e^{−38}`, see [`real_integral`]);
//! - `z = iy, y > 0` (A&S 9.6.4, `K_ν(z) = (π/2)(−i)^{ν+1} H_ν⁽²⁾(−iz)`):
//!   `K₀(iy) = −(π/2)(Y₀(y) + i J₀(y))`, `K₁(iy) = −(π/2)(J₁(y) − i Y₁(y))` from libm below
//!   y = 2, and beyond as `√(π/2y) e^{−i(y + π/4)}` times a smooth factor tabulated once
//!   ([`crate::hankel_factor`]).
//!
//! About 1e-15 relative to Amos everywhere (the tests of `rnpipe-radiation`). Results in the
//! subnormal range (`Re z ≳ 708`) are returned as 0.

use crate::C64;
use num_complex::ComplexFloat;
use num_traits::NumCast;
use std::sync::OnceLock;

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
    let k = if z.im == 0.0 && z.re > 0.0 {
        real_axis(z.re)
    } else if z.re == 0.0 && z.im > 0.0 {
        imaginary_axis(z.im)
    } else if z.re < 0.0 {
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

/// `K₀(z)` alone: [`k0_k1`]`(z)[0]`, at half the cost on the imaginary axis (the radiating
/// branch of a moving source's field, where K₁ is not needed).
pub fn k0(z: C64) -> C64 {
    if z.re == 0.0 && z.im > 0.0 && z.is_finite() {
        return imaginary_order(z.im, 0);
    }
    k0_k1(z)[0]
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

/// `[K₀(x), K₁(x)]` for real x > 0: Temme's series in real arithmetic for x ≤ 2, the integral
/// representation by the trapezoidal rule beyond.
fn real_axis(x: f64) -> [C64; 2] {
    let [k0, k1] = if x <= 2.0 {
        series(x)
    } else {
        real_integral(x)
    };
    [C64::new(k0, 0.0), C64::new(k1, 0.0)]
}

/// Step in u of the trapezoidal rule of [`real_integral`].
const TRAPEZOID_H: f64 = 0.3;
/// Nodes u_j = jh, j = 0..21: beyond u = 6.3 the weight `e^{−u²}` is below `e^{−39}`.
const TRAPEZOID_NODES: usize = 22;

/// The trapezoidal weights `h e^{−u_j²}` (halved at u = 0) and `u_j²`.
fn trapezoid_nodes() -> &'static [[f64; 2]; TRAPEZOID_NODES] {
    static NODES: OnceLock<[[f64; 2]; TRAPEZOID_NODES]> = OnceLock::new();
    NODES.get_or_init(|| {
        std::array::from_fn(|j| {
            let u = j as f64 * TRAPEZOID_H;
            let w = if j == 0 { 0.5 } else { 1.0 };
            [w * TRAPEZOID_H * (-u * u).exp(), u * u]
        })
    })
}

/// `[K₀(x), K₁(x)]` for x > 2 from `K_ν(x) = ∫₀^∞ e^{−x cosh t} cosh(νt) dt` (A&S 9.6.24) with
/// `x (cosh t − 1) = u²`:
///
/// `e^x K₀(x) = ∫₀^∞ e^{−u²} 2/√(2x + u²) du`, `e^x K₁(x) = ∫₀^∞ e^{−u²} (1 + u²/x) 2/√(2x + u²) du`,
///
/// by the trapezoidal rule with step h = 0.3. The integrands are even and analytic in the strip
/// |Im u| < √(2x), so the error is of order `e^{d² − 2πd/h}` with `d = min(√(2x), π/h)`:
/// `e^{−38}` at x = 2 and smaller beyond.
fn real_integral(x: f64) -> [f64; 2] {
    let (mut s0, mut s1) = (0.0, 0.0);
    let inv_x = 1.0 / x;
    for &[w, u2] in trapezoid_nodes() {
        let g = w * 2.0 / (2.0 * x + u2).sqrt();
        s0 += g;
        s1 += g * (1.0 + u2 * inv_x);
    }
    let e = (-x).exp();
    [s0 * e, s1 * e]
}

/// `[K₀(iy), K₁(iy)]` for real y > 0: from `J₀, Y₀, J₁, Y₁` of real argument (`libm`) below
/// y = 2, from the tabulated smooth factor of [`crate::hankel_factor`] beyond.
fn imaginary_axis(y: f64) -> [C64; 2] {
    if y >= 1.0 / crate::hankel_factor::W_MAX {
        return crate::hankel_factor::k0_k1_imaginary(y);
    }
    [imaginary_order(y, 0), imaginary_order(y, 1)]
}

/// `K_ν(iy)`, ν = 0 or 1, alone: `K₀(iy) = −(π/2)(Y₀ + iJ₀)`, `K₁(iy) = −(π/2)(J₁ − iY₁)` below
/// y = 2, [`imaginary_axis`] beyond.
fn imaginary_order(y: f64, nu: usize) -> C64 {
    if y >= 1.0 / crate::hankel_factor::W_MAX {
        return crate::hankel_factor::k0_k1_imaginary(y)[nu];
    }
    let h = std::f64::consts::FRAC_PI_2;
    if nu == 0 {
        C64::new(-h * libm::y0(y), -h * libm::j0(y))
    } else {
        C64::new(-h * libm::j1(y), h * libm::y1(y))
    }
}

/// `Σ_k a_k(ν) (−i)^k y^{−k}` to its smallest term.
pub(crate) fn imaginary_hankel_sum(y: f64, nu: usize) -> C64 {
    let w = 1.0 / y;
    let a = &hankel_coefficients()[nu];
    let (mut re, mut im) = (1.0f64, 0.0f64);
    let (mut last, mut power) = (1.0f64, w);
    for (k, &ak) in a.iter().enumerate().skip(1) {
        let term = ak * power;
        if term.abs() >= last || term.abs() < EPS * re.abs().max(im.abs()) {
            break;
        }
        match k % 4 {
            1 => im -= term,
            2 => re -= term,
            3 => im += term,
            _ => re += term,
        }
        last = term.abs();
        power *= w;
    }
    C64::new(re, im)
}

/// Terms kept of Hankel's expansion: at |z| = 17 its smallest term is the 34th.
const HANKEL_TERMS: usize = 60;

/// `a_k(ν) = Π_{m≤k} (4ν² − (2m − 1)²) / (8m)` for ν = 0, 1 (A&S 9.7.2), `a_0 = 1`.
fn hankel_coefficients() -> &'static [[f64; HANKEL_TERMS]; 2] {
    static A: OnceLock<[[f64; HANKEL_TERMS]; 2]> = OnceLock::new();
    A.get_or_init(|| {
        std::array::from_fn(|nu| {
            let mu = 4.0 * (nu * nu) as f64;
            let mut a = [1.0; HANKEL_TERMS];
            for k in 1..HANKEL_TERMS {
                let m = (2 * k - 1) as f64;
                a[k] = a[k - 1] * (mu - m * m) / (8.0 * k as f64);
            }
            a
        })
    })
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
    let w = 1.0 / z;
    let a = hankel_coefficients();
    let front = (std::f64::consts::PI / (2.0 * z)).sqrt() * (-z).exp();
    std::array::from_fn(|nu| {
        let mut sum = C64::new(1.0, 0.0);
        let (mut last, mut power) = (1.0, w);
        for &ak in &a[nu][1..] {
            let term = ak * power;
            let size = term.norm_sqr();
            if size >= last || size < sum.norm_sqr() * (EPS * EPS) {
                break;
            }
            sum += term;
            last = size;
            power *= w;
        }
        sum * front
    })
}

/// Temme's series (module docs), for complex z and, in real arithmetic, on the real axis.
fn series<T: ComplexFloat<Real = f64>>(z: T) -> [T; 2] {
    let r = |x: f64| <T as NumCast>::from(x).expect("a real is a value of T");
    let half = z * r(0.5);
    let d = half * half;
    let mut ff = -half.ln() - r(EULER_GAMMA);
    let (mut p, mut q) = (0.5, 0.5);
    let mut c = r(1.0);
    let (mut sum, mut sum1) = (ff, r(p));
    for i in 1..200 {
        let fi = i as f64;
        ff = (ff * r(fi) + r(p) + r(q)) / r(fi * fi);
        c = c * (d / r(fi));
        p /= fi;
        q /= fi;
        let del = c * ff;
        sum = sum + del;
        sum1 = sum1 + c * (r(p) - ff * r(fi));
        if del.abs() < sum.abs() * EPS {
            break;
        }
    }
    [sum, r(2.0) * sum1 / z]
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
    fn the_two_rays_match_correctly_rounded_real_functions() {
        // Real axis against pxfm's correctly rounded K₀, K₁; imaginary axis against Amos (the
        // J/Y of libm are checked through it), relative to |K_ν| from 1e-6 to 700.
        let mut worst = [0.0f64; 2];
        for i in 0..=2000 {
            let r = 1e-6 * (7e8f64).powf(i as f64 / 2000.0);
            let real = k0_k1(C64::new(r, 0.0));
            let exact = [pxfm::f_k0(r), pxfm::f_k1(r)];
            let imag = k0_k1(C64::new(0.0, r));
            let amos = amos(C64::new(0.0, r));
            for n in 0..2 {
                if exact[n] > f64::MIN_POSITIVE * 1e10 {
                    let e = (real[n].re - exact[n]).abs() / exact[n];
                    worst[0] = worst[0].max(e);
                    assert!(
                        e < 1e-12 && real[n].im == 0.0,
                        "K{n}({r}): {} vs {}",
                        real[n],
                        exact[n]
                    );
                }
                let e = (imag[n] - amos[n]).norm() / amos[n].norm();
                worst[1] = worst[1].max(e);
                assert!(e < 1e-12, "K{n}({r}i): {} vs {}", imag[n], amos[n]);
            }
        }
        println!(
            "largest relative error: real axis {:e}, imaginary axis {:e}",
            worst[0], worst[1]
        );
    }

    #[test]
    fn k0_alone_is_the_first_of_the_pair() {
        for i in 0..=300 {
            let r = 1e-6 * (7e8f64).powf(i as f64 / 300.0);
            for z in [C64::new(r, 0.0), C64::new(0.0, r), C64::from_polar(r, 0.4)] {
                assert_eq!(k0(z), k0_k1(z)[0], "{z}");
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
