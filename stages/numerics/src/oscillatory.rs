//! Integrals `∫ f(β) e^{iβx_k} dβ` of a smooth vector-valued `f` for many x_k at once: a
//! Filon-type rule on the 15 Gauss–Kronrod nodes, adaptive on the smoothness of f alone.
//!
//! On a panel `β = c + h t`, `t ∈ [−1, 1]`, f is replaced by its interpolant of degree 14 at the
//! Kronrod nodes, written in the orthonormal Legendre basis `p̂_k` ([`crate::legendre`]), and
//! integrated exactly against `e^{iat}`, `a = h x`, with the moments
//!
//! `∫_{−1}^{1} p̂_k(t) e^{iat} dt = sqrt((2k + 1)/2) · 2 i^k j_k(a)`
//!
//! (`j_k` the spherical Bessel functions; Abramowitz & Stegun 10.1.14 and 10.1.2). The weights
//! need no oscillation to be resolved: panels only have to follow f. Panels are bisected where
//! the Kronrod and Gauss integrals of f itself (x = 0) differ most, until their summed difference
//! is below the absolute tolerance; the interpolant is then accurate to about the same relative
//! level, which bounds the error for every x since `|e^{iβx}| = 1`.

use crate::legendre::orthonormal_with_derivatives;
use crate::quadrature::{gauss_kronrod_15, QuadratureStats};
use crate::C64;

/// Spherical Bessel functions `j_0(a) .. j_n(a)` of real argument: upward recurrence
/// `j_{k+1} = (2k + 1)/a j_k − j_{k−1}` where it is stable (`|a| > n`), else Miller's downward
/// recurrence normalised by `Σ (2k + 1) j_k² = 1`, and the leading term of the power series for
/// `|a| < 1e-3`. Parity `j_k(−a) = (−1)^k j_k(a)`.
pub fn spherical_bessel(n: usize, a: f64) -> Vec<f64> {
    let x = a.abs();
    let mut j = vec![0.0; n + 1];
    if x < 1e-3 {
        // j_k(x) = x^k / (2k + 1)!! · (1 − x² / (2(2k + 3))) + O(x^{k+4}).
        let mut term = 1.0;
        for (k, v) in j.iter_mut().enumerate() {
            *v = term * (1.0 - x * x / (2.0 * (2 * k + 3) as f64));
            term *= x / (2 * k + 3) as f64;
        }
    } else if x > n as f64 {
        j[0] = x.sin() / x;
        if n >= 1 {
            j[1] = x.sin() / (x * x) - x.cos() / x;
        }
        for k in 1..n {
            j[k + 1] = (2 * k + 1) as f64 / x * j[k] - j[k - 1];
        }
    } else {
        let start = n + 20 + x as usize;
        let (mut next, mut cur) = (0.0, 1e-150);
        let mut norm = 0.0;
        for k in (0..=start).rev() {
            if k <= n {
                j[k] = cur;
            }
            norm += (2 * k + 1) as f64 * cur * cur;
            let prev = (2 * k + 1) as f64 / x * cur - next;
            next = cur;
            cur = prev;
            // Rescale before overflow; the ratios are what matter.
            if cur.abs() > 1e150 {
                cur *= 1e-150;
                next *= 1e-150;
                norm *= 1e-300;
                for v in j.iter_mut() {
                    *v *= 1e-150;
                }
            }
        }
        let mut scale = 1.0 / norm.sqrt();
        // The sign: j_0 = sin x / x when it is not small, else j_1.
        let j0 = x.sin() / x;
        let j1 = x.sin() / (x * x) - x.cos() / x;
        let reference = if j0.abs() > j1.abs() || n == 0 {
            j0 / j[0]
        } else {
            j1 / j[1]
        };
        if reference < 0.0 {
            scale = -scale;
        }
        j.iter_mut().for_each(|v| *v *= scale);
    }
    if a < 0.0 {
        for (k, v) in j.iter_mut().enumerate() {
            if k % 2 == 1 {
                *v = -*v;
            }
        }
    }
    j
}

/// The Filon-type rule on the 15 Gauss–Kronrod nodes of `[−1, 1]`.
#[derive(Clone, Debug)]
pub struct FilonRule {
    /// Nodes (ascending), Kronrod and Gauss weights, as [`gauss_kronrod_15`].
    pub nodes: [(f64, f64, f64); 15],
    /// `ℓ_i(t) = Σ_k lagrange[k][i] p̂_k(t)`: the Lagrange basis of the nodes in Legendre form.
    lagrange: [[f64; 15]; 15],
}

impl Default for FilonRule {
    fn default() -> Self {
        Self::new()
    }
}

impl FilonRule {
    /// Build the rule (inverts the 15 × 15 Legendre–Vandermonde matrix once).
    pub fn new() -> Self {
        let nodes = gauss_kronrod_15();
        let mut v = [[0.0; 15]; 15];
        for (i, (t, _, _)) in nodes.iter().enumerate() {
            let (p, _, _) = orthonormal_with_derivatives(15, *t);
            v[i].copy_from_slice(&p);
        }
        FilonRule {
            nodes,
            lagrange: invert(v),
        }
    }

    /// Weights `w_i(a) = ∫_{−1}^{1} ℓ_i(t) e^{iat} dt`, so that `Σ_i w_i f(t_i)` integrates the
    /// interpolant of f times `e^{iat}` exactly.
    pub fn weights(&self, a: f64) -> [C64; 15] {
        let jk = spherical_bessel(14, a);
        let mut ik = C64::new(1.0, 0.0);
        let mut mu = [C64::new(0.0, 0.0); 15];
        for k in 0..15 {
            mu[k] = ik * (2.0 * jk[k] * ((2 * k + 1) as f64 / 2.0).sqrt());
            ik *= C64::i();
        }
        let mut w = [C64::new(0.0, 0.0); 15];
        for (i, wi) in w.iter_mut().enumerate() {
            for k in 0..15 {
                *wi += mu[k] * self.lagrange[k][i];
            }
        }
        w
    }
}

/// Gauss–Jordan inverse with partial pivoting of a small, well-conditioned matrix.
fn invert(mut a: [[f64; 15]; 15]) -> [[f64; 15]; 15] {
    let n = 15;
    let mut inv = [[0.0; 15]; 15];
    for i in 0..n {
        inv[i][i] = 1.0;
    }
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&r, &s| a[r][col].abs().total_cmp(&a[s][col].abs()))
            .expect("non-empty");
        a.swap(col, piv);
        inv.swap(col, piv);
        let d = a[col][col];
        for k in 0..n {
            a[col][k] /= d;
            inv[col][k] /= d;
        }
        for r in 0..n {
            if r != col {
                let f = a[r][col];
                if f != 0.0 {
                    for k in 0..n {
                        a[r][k] -= f * a[col][k];
                        inv[r][k] -= f * inv[col][k];
                    }
                }
            }
        }
    }
    inv
}

struct Panel {
    a: f64,
    b: f64,
    /// `[k][d]`: the panel's integral for x_k, component d.
    value: Vec<C64>,
    error: f64,
}

/// `I[k][d] = ∫ f_d(β) e^{iβ x_k} dβ` over the union of `panels` (each `(a, b)`, a < b, where f
/// may be discontinuous at the ends), adaptive until the summed Kronrod − Gauss differences of
/// `∫ f_d` (max over d) are at most `abs_tol` or there are `max_panels` panels. `f(β, out)`
/// writes the `dim` components. Returns `I` flattened `[k * dim + d]` and the statistics.
pub fn integrate_oscillatory<F>(
    mut f: F,
    panels: &[(f64, f64)],
    x: &[f64],
    dim: usize,
    abs_tol: f64,
    max_panels: usize,
) -> (Vec<C64>, QuadratureStats)
where
    F: FnMut(f64, &mut [C64]),
{
    static RULE: std::sync::OnceLock<FilonRule> = std::sync::OnceLock::new();
    let rule = RULE.get_or_init(FilonRule::new);
    let mut buf = vec![C64::new(0.0, 0.0); dim];
    let mut fv = vec![C64::new(0.0, 0.0); 15 * dim];
    let mut eval = |a: f64, b: f64| -> Panel {
        let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
        let mut kron = vec![C64::new(0.0, 0.0); dim];
        let mut gauss = vec![C64::new(0.0, 0.0); dim];
        for (i, (t, wk, wg)) in rule.nodes.iter().enumerate() {
            f(c + h * t, &mut buf);
            fv[i * dim..(i + 1) * dim].copy_from_slice(&buf);
            for d in 0..dim {
                kron[d] += buf[d] * *wk;
                gauss[d] += buf[d] * *wg;
            }
        }
        let error = (0..dim)
            .map(|d| ((kron[d] - gauss[d]) * h).norm())
            .fold(0.0, f64::max);
        let mut value = vec![C64::new(0.0, 0.0); x.len() * dim];
        for (k, &xk) in x.iter().enumerate() {
            let w = rule.weights(h * xk);
            let phase = (C64::i() * c * xk).exp() * h;
            let row = &mut value[k * dim..(k + 1) * dim];
            for (i, wi) in w.iter().enumerate() {
                let wp = wi * phase;
                for (r, v) in row.iter_mut().zip(&fv[i * dim..(i + 1) * dim]) {
                    *r += v * wp;
                }
            }
        }
        Panel { a, b, value, error }
    };
    let mut list: Vec<Panel> = panels
        .iter()
        .filter(|(a, b)| b > a)
        .map(|&(a, b)| eval(a, b))
        .collect();
    let mut evaluations = 15 * list.len();
    let converged = loop {
        let total: f64 = list.iter().map(|p| p.error).sum();
        if total <= abs_tol {
            break true;
        }
        if list.len() >= max_panels {
            break false;
        }
        list.sort_by(|p, q| q.error.total_cmp(&p.error));
        let batch = (list.len() / 8).max(1);
        let threshold = abs_tol / (list.len() + 1) as f64;
        let mut split = vec![];
        while split.len() < batch && !list.is_empty() {
            if list[0].error <= threshold && !split.is_empty() {
                break;
            }
            split.push(list.remove(0));
        }
        for p in split {
            let m = 0.5 * (p.a + p.b);
            list.push(eval(p.a, m));
            list.push(eval(m, p.b));
            evaluations += 30;
        }
    };
    list.sort_by(|p, q| p.a.total_cmp(&q.a));
    let mut total = vec![C64::new(0.0, 0.0); x.len() * dim];
    for p in &list {
        for (t, v) in total.iter_mut().zip(&p.value) {
            *t += v;
        }
    }
    let stats = QuadratureStats {
        evaluations,
        panels: list.len(),
        error_estimate: list.iter().map(|p| p.error).sum(),
        converged,
    };
    (total, stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature::gauss_legendre;

    #[test]
    fn spherical_bessel_matches_closed_forms_and_both_recurrences_agree() {
        for &a in &[1e-5, 0.3, 2.0, 7.5, 13.9, 14.1, 40.0, -3.3] {
            let j = spherical_bessel(14, a);
            let (s, c) = (a.sin(), a.cos());
            let j0 = if a.abs() < 1e-3 {
                1.0 - a * a / 6.0
            } else {
                s / a
            };
            assert!((j[0] - j0).abs() < 1e-12, "j0({a})");
            if a.abs() > 1e-3 {
                let j1 = s / (a * a) - c / a;
                let j2 = (3.0 / (a * a) - 1.0) * s / a - 3.0 * c / (a * a);
                assert!((j[1] - j1).abs() < 1e-12, "j1({a}): {} vs {j1}", j[1]);
                assert!((j[2] - j2).abs() < 1e-12, "j2({a})");
            }
            // The normalisation identity holds for the whole (infinite) sequence; check that the
            // computed j_k satisfy the three-term recurrence wherever both sides are representable.
            for k in 1..14 {
                let lhs = j[k + 1] + j[k - 1];
                let rhs = (2 * k + 1) as f64 / a * j[k];
                assert!(
                    (lhs - rhs).abs() < 1e-10 * (1.0 + rhs.abs()),
                    "recurrence k={k}, a={a}"
                );
            }
        }
    }

    #[test]
    fn moments_match_a_fine_gauss_legendre_integral() {
        let rule = FilonRule::new();
        let (t, w) = gauss_legendre(200);
        for &a in &[0.0, 0.7, 5.0, 30.0, -12.0] {
            // f(t) = 1 / (1.5 − t): smooth, not a polynomial.
            let wts = rule.weights(a);
            let filon: C64 = rule
                .nodes
                .iter()
                .zip(&wts)
                .map(|((x, _, _), wi)| wi * (1.0 / (1.5 - x)))
                .sum();
            let exact: C64 = t
                .iter()
                .zip(&w)
                .map(|(x, wi)| (C64::i() * a * x).exp() * (wi / (1.5 - x)))
                .sum();
            // The interpolation error bounds the error for every a: |f − p| ≲ 1e-7 here, against
            // ∫|f| = ln 5.
            assert!((filon - exact).norm() < 1e-6, "a={a}: {filon} vs {exact}");
        }
    }

    #[test]
    fn oscillatory_integral_of_a_squared_lorentzian_matches_its_closed_form() {
        // ∫ e^{iβx} / (β² + 1)² dβ over the line = (π/2)(1 + |x|) e^{−|x|}; panels out to ±2000
        // (the tails beyond are below 1e-10).
        let xs = [0.0, 0.5, 3.0, 9.5, -7.0];
        let mut edges = vec![0.0f64];
        let mut b = 1.0;
        while b < 2000.0 {
            edges.push(b);
            b *= 2.0;
        }
        edges.push(2000.0);
        let mut panels = vec![];
        for w in edges.windows(2) {
            panels.push((w[0], w[1]));
            panels.push((-w[1], -w[0]));
        }
        let (v, st) = integrate_oscillatory(
            |beta, out: &mut [C64]| out[0] = C64::new(1.0 / (beta * beta + 1.0).powi(2), 0.0),
            &panels,
            &xs,
            1,
            1e-9,
            2000,
        );
        assert!(st.converged);
        for (k, &x) in xs.iter().enumerate() {
            let exact = 0.5 * std::f64::consts::PI * (1.0 + x.abs()) * (-x.abs()).exp();
            assert!((v[k] - exact).norm() < 1e-8, "x={x}: {} vs {exact}", v[k]);
        }
        // Far fewer evaluations than a rule that resolves e^{i 9.5 β} out to 2000 (~ 10^4).
        assert!(st.evaluations < 1500, "{} evaluations", st.evaluations);
    }
}
