//! Bessel functions `J_0(x) .. J_N(x)` of real argument, all orders at once.
//!
//! Miller's backward recurrence `J_{k−1} = (2k/x) J_k − J_{k+1}`, started far enough above both
//! N and |x| that the minimal solution dominates, normalised by `J_0 + 2 Σ_{k≥1} J_{2k} = 1`
//! (Abramowitz & Stegun 9.1.27 and 9.1.46; Numerical Recipes §6.5). One pass costs
//! `O(N + |x|)`; [`libm::jn`] costs that per order.

/// `J_0(x) .. J_{n_max}(x)`; parity `J_k(−x) = (−1)^k J_k(x)`.
pub fn bessel_j_orders(n_max: usize, x: f64) -> Vec<f64> {
    let mut j = vec![0.0; n_max + 1];
    let ax = x.abs();
    if ax < 1e-300 {
        j[0] = 1.0;
        return j;
    }
    let top = (n_max as f64).max(ax);
    // Start (even) well above max(N, |x|): the error decays like (|x|/2k)^k beyond |x|.
    let mut start = (top + 30.0 + (40.0 * top).sqrt()).ceil() as usize;
    start += start % 2;
    let (mut next, mut cur) = (0.0, 1e-30);
    let mut norm = 0.0;
    for k in (1..=start).rev() {
        if k <= n_max {
            j[k] = cur;
        }
        if k % 2 == 0 {
            norm += 2.0 * cur;
        }
        let prev = 2.0 * k as f64 / ax * cur - next;
        next = cur;
        cur = prev;
        if cur.abs() > 1e250 {
            cur *= 1e-250;
            next *= 1e-250;
            norm *= 1e-250;
            for v in j.iter_mut() {
                *v *= 1e-250;
            }
        }
    }
    j[0] = cur;
    norm += cur;
    for (k, v) in j.iter_mut().enumerate() {
        *v /= norm;
        if x < 0.0 && k % 2 == 1 {
            *v = -*v;
        }
    }
    j
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_orders_match_libm_jn_one_order_at_a_time() {
        for &x in &[1e-4, 0.3, 1.0, 4.7, 19.9, 40.0, 63.2, 137.0, -8.5] {
            let j = bessel_j_orders(45, x);
            for (n, v) in j.iter().enumerate() {
                let reference = libm::jn(n as i32, x);
                assert!(
                    (v - reference).abs() <= 1e-13 * (1.0 + reference.abs()),
                    "J_{n}({x}) = {v:e}, libm {reference:e}"
                );
            }
        }
    }

    #[test]
    fn the_sum_rule_and_the_small_argument_limit_hold() {
        // Σ J_k² with J_{−k} = (−1)^k J_k: J_0² + 2 Σ_{k≥1} J_k² = 1 (A&S 9.1.76).
        for &x in &[0.5, 12.0, 80.0] {
            let j = bessel_j_orders(200, x);
            let s: f64 = j[0] * j[0] + 2.0 * j[1..].iter().map(|v| v * v).sum::<f64>();
            assert!((s - 1.0).abs() < 1e-13, "x = {x}: {s}");
        }
        // J_n(x) → (x/2)^n / n! as x → 0.
        let j = bessel_j_orders(5, 1e-3);
        assert!((j[3] / ((5e-4f64).powi(3) / 6.0) - 1.0).abs() < 1e-6);
        assert_eq!(bessel_j_orders(3, 0.0), vec![1.0, 0.0, 0.0, 0.0]);
    }
}
