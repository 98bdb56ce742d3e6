//! Quadrature: Gauss–Legendre rules and adaptive Gauss–Kronrod integration.
//!
//! [`integrate_adaptive`] integrates a complex vector-valued function over `[a, b]`, starting from
//! caller-supplied breakpoints (where the integrand is known to have kinks or narrow peaks) and
//! bisecting the panel with the largest Kronrod error estimate until the summed estimate is below
//! `max(abs_tol, rel_tol · max_k |I_k|)`. The 7-point Gauss / 15-point Kronrod pair is exact for
//! polynomials of degree 13 (Gauss) and 22 (Kronrod); the node and weight constants are the
//! standard ones (Kronrod 1965, as tabulated by Piessens et al., QUADPACK 1983) and are checked by
//! the unit tests below.

use crate::C64;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Gauss–Legendre nodes and weights on [-1, 1] (Newton iteration on `P_n`, nodes ascending).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        // Tricomi's initial guess.
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            if n == 1 {
                p1 = z;
                p0 = 1.0;
            }
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pn1 = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (z * pn - pn1) / (z * z - 1.0);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    (x, w)
}

const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// The 15-point Gauss–Kronrod rule on `[−1, 1]`, nodes ascending: `(x, Kronrod weight, weight of
/// the embedded 7-point Gauss rule)`, the Gauss weight 0 at the 8 Kronrod-only nodes. For callers
/// that run their own adaptive loop on the same rule as [`integrate_adaptive`].
pub fn gauss_kronrod_15() -> [(f64, f64, f64); 15] {
    let mut rule = [(0.0, 0.0, 0.0); 15];
    for (i, (&x, &wk)) in XGK.iter().zip(&WGK).enumerate() {
        let wg = if i % 2 == 1 { WG[i / 2] } else { 0.0 };
        rule[i] = (-x, wk, wg);
        rule[14 - i] = (x, wk, wg);
    }
    rule
}

/// Tolerances and limits for [`integrate_adaptive`].
#[derive(Clone, Copy, Debug)]
pub struct AdaptiveOptions {
    /// Relative tolerance on the largest component of the integral.
    pub rel_tol: f64,
    /// Absolute tolerance (same units as the integral).
    pub abs_tol: f64,
    /// Upper limit on the number of panels (15 evaluations each).
    pub max_panels: usize,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        Self {
            rel_tol: 1e-7,
            abs_tol: 0.0,
            max_panels: 20_000,
        }
    }
}

/// What [`integrate_adaptive`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QuadratureStats {
    /// Integrand evaluations.
    pub evaluations: usize,
    /// Final number of panels.
    pub panels: usize,
    /// Summed Kronrod error estimate (max over components).
    pub error_estimate: f64,
    /// Whether the tolerance was met before `max_panels`.
    pub converged: bool,
}

struct Panel {
    a: f64,
    b: f64,
    value: Vec<C64>,
    error: f64,
}
impl PartialEq for Panel {
    fn eq(&self, o: &Self) -> bool {
        self.error == o.error
    }
}
impl Eq for Panel {}
impl PartialOrd for Panel {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Panel {
    fn cmp(&self, o: &Self) -> Ordering {
        self.error.total_cmp(&o.error)
    }
}

fn gk15<F: FnMut(f64, &mut [C64])>(
    f: &mut F,
    a: f64,
    b: f64,
    buf: &mut [C64],
    dim: usize,
) -> Panel {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let mut k = vec![C64::new(0.0, 0.0); dim];
    let mut g = vec![C64::new(0.0, 0.0); dim];
    for (i, &x) in XGK.iter().enumerate() {
        let nodes: &[f64] = if i == 7 { &[0.0] } else { &[-1.0, 1.0] };
        for s in nodes {
            f(c + s * h * x, buf);
            for d in 0..dim {
                k[d] += buf[d] * WGK[i];
                if i % 2 == 1 {
                    g[d] += buf[d] * WG[i / 2];
                }
            }
        }
    }
    let mut err: f64 = 0.0;
    for d in 0..dim {
        k[d] *= h;
        g[d] *= h;
        err = err.max((k[d] - g[d]).norm());
    }
    Panel {
        a,
        b,
        value: k,
        error: err,
    }
}

/// Adaptive Gauss–Kronrod integration of `f: R → C^dim` over the panels between consecutive
/// `breakpoints` (ascending, at least two). `f(x, out)` writes the integrand at `x` into `out`.
pub fn integrate_adaptive<F>(
    mut f: F,
    breakpoints: &[f64],
    dim: usize,
    opts: AdaptiveOptions,
) -> (Vec<C64>, QuadratureStats)
where
    F: FnMut(f64, &mut [C64]),
{
    assert!(breakpoints.len() >= 2, "need at least one panel");
    let mut buf = vec![C64::new(0.0, 0.0); dim];
    let mut heap = BinaryHeap::new();
    let mut evals = 0;
    for w in breakpoints.windows(2) {
        if w[1] > w[0] {
            heap.push(gk15(&mut f, w[0], w[1], &mut buf, dim));
            evals += 15;
        }
    }
    loop {
        let mut total = vec![C64::new(0.0, 0.0); dim];
        let mut err = 0.0;
        for p in heap.iter() {
            for d in 0..dim {
                total[d] += p.value[d];
            }
            err += p.error;
        }
        let scale = total.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let target = opts.abs_tol.max(opts.rel_tol * scale);
        let converged = err <= target;
        if converged || heap.len() >= opts.max_panels {
            let stats = QuadratureStats {
                evaluations: evals,
                panels: heap.len(),
                error_estimate: err,
                converged,
            };
            return (total, stats);
        }
        // Bisect the worst panels (a batch keeps the O(n) summation above cheap).
        let batch = (heap.len() / 8).max(1);
        for _ in 0..batch {
            let Some(worst) = heap.pop() else { break };
            if worst.error <= target / (heap.len() + 1) as f64 {
                heap.push(worst);
                break;
            }
            let m = 0.5 * (worst.a + worst.b);
            heap.push(gk15(&mut f, worst.a, m, &mut buf, dim));
            heap.push(gk15(&mut f, m, worst.b, &mut buf, dim));
            evals += 30;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_exact_to_degree_2n_minus_1() {
        for n in [1usize, 2, 5, 12, 40] {
            let (x, w) = gauss_legendre(n);
            for deg in 0..(2 * n) {
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(deg as i32)).sum();
                let exact = if deg % 2 == 1 {
                    0.0
                } else {
                    2.0 / (deg as f64 + 1.0)
                };
                assert!((q - exact).abs() < 1e-13, "n={n} deg={deg}: {q} vs {exact}");
            }
        }
    }

    #[test]
    fn gauss_kronrod_15_matches_the_adaptive_rule_on_one_panel() {
        let rule = gauss_kronrod_15();
        assert!(rule.windows(2).all(|w| w[0].0 < w[1].0));
        for deg in 0..=22 {
            let exact = if deg % 2 == 1 {
                0.0
            } else {
                2.0 / (deg as f64 + 1.0)
            };
            let k: f64 = rule.iter().map(|(x, wk, _)| wk * x.powi(deg)).sum();
            assert!((k - exact).abs() < 1e-14, "Kronrod degree {deg}");
            if deg <= 13 {
                let g: f64 = rule.iter().map(|(x, _, wg)| wg * x.powi(deg)).sum();
                assert!((g - exact).abs() < 1e-14, "Gauss degree {deg}");
            }
        }
        assert_eq!(rule.iter().filter(|r| r.2 != 0.0).count(), 7);
    }

    #[test]
    fn kronrod_constants_are_exact_to_degree_22_and_gauss_to_13() {
        for deg in 0..=22 {
            let exact = if deg % 2 == 1 {
                0.0
            } else {
                2.0 / (deg as f64 + 1.0)
            };
            let mut k = WGK[7] * if deg == 0 { 1.0 } else { 0.0 };
            let mut g = WG[3] * if deg == 0 { 1.0 } else { 0.0 };
            for i in 0..7 {
                let v = XGK[i].powi(deg) * (1.0 + (-1f64).powi(deg));
                k += WGK[i] * v;
                if i % 2 == 1 {
                    g += WG[i / 2] * v;
                }
            }
            assert!((k - exact).abs() < 1e-15, "Kronrod degree {deg}");
            if deg <= 13 {
                assert!((g - exact).abs() < 1e-15, "Gauss degree {deg}");
            }
        }
    }

    #[test]
    fn adaptive_resolves_a_narrow_lorentzian_peak() {
        // ∫_{-50}^{50} 1/((x-x0)^2 + ε^2) dx = (atan((50-x0)/ε) + atan((50+x0)/ε))/ε.
        let (x0, eps) = (3.3, 1e-3);
        let bp: Vec<f64> = (0..=200).map(|i| -50.0 + 0.5 * i as f64).collect();
        let (v, st) = integrate_adaptive(
            |x, out| {
                out[0] = C64::new(1.0 / ((x - x0).powi(2) + eps * eps), 0.0);
                out[1] = C64::new(0.0, x.cos());
            },
            &bp,
            2,
            AdaptiveOptions {
                rel_tol: 1e-10,
                ..Default::default()
            },
        );
        let exact = ((50.0 - x0) / eps).atan() / eps + ((50.0 + x0) / eps).atan() / eps;
        assert!(st.converged);
        assert!(
            (v[0].re - exact).abs() / exact < 1e-9,
            "{} vs {}",
            v[0].re,
            exact
        );
        assert!((v[1].im - 2.0 * 50f64.sin()).abs() < 1e-8);
    }
}
