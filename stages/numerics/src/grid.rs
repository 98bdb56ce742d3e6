//! Sample grids.

/// `n` frequencies from `f0` to `f1` (both included) in geometric progression,
/// `f_i = f0 (f1/f0)^{i/(n−1)}` (one point, `f0`, for n = 1).
pub fn log_grid(f0: f64, f1: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| f0 * (f1 / f0).powf(i as f64 / (n.max(2) - 1) as f64))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_are_kept_and_ratios_are_constant() {
        let g = log_grid(20.0, 5000.0, 9);
        assert_eq!((g[0], g.len()), (20.0, 9));
        assert!((g[8] / 5000.0 - 1.0).abs() < 1e-15);
        let r = (5000.0f64 / 20.0).powf(1.0 / 8.0);
        assert!(g.windows(2).all(|w| (w[1] / w[0] / r - 1.0).abs() < 1e-14));
        assert_eq!(log_grid(20.0, 5000.0, 1), vec![20.0]);
    }
}
