//! `K₀(iy)` and `K₁(iy)` for real `y ≥ 2` (the radiating branch of the 2.5D kernels, `z = κr`
//! with `κ = i√(k₀² − β²)`) as a fast oscillating factor times a smooth one:
//!
//! `K_ν(iy) = √(π/2y) e^{−i(y + π/4)} S_ν(1/y)`,
//!
//! where `S_ν(w) ~ Σ_k a_k(ν) (−iw)^k` (Hankel's expansion, A&S 9.7.2) is smooth on
//! `0 ≤ w ≤ 1/2` and tends to 1 as `w → 0`. `S₀` and `S₁` (their real and imaginary parts: four
//! real functions) are tabulated once as Chebyshev series of degree [`DEGREE`] − 1 on
//! [`PANELS`] equal panels of w, from the exact values (`pxfm`'s correctly rounded
//! `J₀, Y₀, J₁, Y₁` up to y = 17,
//! Hankel's expansion to its smallest term beyond, where it errs by less than `e^{−2y} < 2e-15`).
//! One evaluation is then one `sincos`, one square root and four Chebyshev sums side by side,
//! against four libm Bessel calls (each with its own trigonometric range reduction) or a
//! Hankel sum of up to 34 terms per order.
//!
//! Accuracy: the Chebyshev sums reproduce the tabulated functions to rounding (the
//! coefficients reach 1e-16 by the eighth); the result is within 1e-15 of the values from the
//! correctly rounded J and Y at points off the table's nodes (test), against about 5e-16 for
//! libm's J and Y.

use crate::C64;
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};
use std::sync::OnceLock;

/// Panels of equal width in w = 1/y over `[0, W_MAX]`.
pub const PANELS: usize = 32;
/// Chebyshev coefficients per panel and function.
pub const DEGREE: usize = 10;
/// The table's largest w (y = 2).
pub const W_MAX: f64 = 0.5;
/// From this y on, the table's data are Hankel's expansion (below, the correctly rounded J, Y).
const HANKEL_FROM: f64 = 17.0;

/// `coef[panel][k] = [Re S₀ − 1, Im S₀, Re S₁ − 1, Im S₁]`'s k-th Chebyshev coefficient (the
/// constant taken out, so that the transform's rounding scales with the small remainder).
struct Table {
    coef: Vec<[[f64; 4]; DEGREE]>,
}

/// `√(π/2y) e^{−i(y + π/4)}`.
pub(crate) fn front(y: f64) -> C64 {
    let (sin, cos) = y.sin_cos();
    let rot = FRAC_1_SQRT_2 * (PI / (2.0 * y)).sqrt();
    C64::new(rot * (cos - sin), -rot * (cos + sin))
}

/// The exact smooth factors `[S₀(1/y), S₁(1/y)]` for y ≥ 2, from which the table is built.
fn exact(y: f64) -> [C64; 2] {
    if y >= HANKEL_FROM {
        return [0, 1].map(|nu| crate::bessel_k::imaginary_hankel_sum(y, nu));
    }
    // K₀(iy) = −(π/2)(Y₀ + iJ₀), K₁(iy) = −(π/2)(J₁ − iY₁) (A&S 9.6.4).
    let k0 = C64::new(-FRAC_PI_2 * pxfm::f_y0(y), -FRAC_PI_2 * pxfm::f_j0(y));
    let k1 = C64::new(-FRAC_PI_2 * pxfm::f_j1(y), FRAC_PI_2 * pxfm::f_y1(y));
    let f = front(y);
    [k0 / f, k1 / f]
}

fn table() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(|| {
        let width = W_MAX / PANELS as f64;
        let nodes: [f64; DEGREE] =
            std::array::from_fn(|j| (PI * (j as f64 + 0.5) / DEGREE as f64).cos());
        let coef = (0..PANELS)
            .map(|p| {
                let mid = (p as f64 + 0.5) * width;
                let values: [[f64; 4]; DEGREE] = std::array::from_fn(|j| {
                    let w = mid + 0.5 * width * nodes[j];
                    let [s0, s1] = exact(1.0 / w);
                    [s0.re - 1.0, s0.im, s1.re - 1.0, s1.im]
                });
                // c_k = (2/n) Σ_j f(t_j) T_k(t_j), halved for k = 0.
                std::array::from_fn(|k| {
                    let scale = if k == 0 { 1.0 } else { 2.0 } / DEGREE as f64;
                    std::array::from_fn(|f| {
                        scale
                            * (0..DEGREE)
                                .map(|j| {
                                    let tk =
                                        (PI * k as f64 * (j as f64 + 0.5) / DEGREE as f64).cos();
                                    values[j][f] * tk
                                })
                                .sum::<f64>()
                    })
                })
            })
            .collect();
        Table { coef }
    })
}

/// `[S₀(w), S₁(w)]` for `0 ≤ w ≤ 1/2` from the table (Clenshaw's recurrence, the four
/// functions side by side).
fn smooth(w: f64) -> [C64; 2] {
    let t = table();
    let x = w * (PANELS as f64 / W_MAX);
    let p = (x as usize).min(PANELS - 1);
    let u = 2.0 * (x - p as f64) - 1.0;
    let c = &t.coef[p];
    let (mut b1, mut b2) = ([0.0; 4], [0.0; 4]);
    for k in (1..DEGREE).rev() {
        let b0: [f64; 4] = std::array::from_fn(|f| 2.0 * u * b1[f] - b2[f] + c[k][f]);
        b2 = b1;
        b1 = b0;
    }
    let s: [f64; 4] = std::array::from_fn(|f| u * b1[f] - b2[f] + c[0][f]);
    [C64::new(1.0 + s[0], s[1]), C64::new(1.0 + s[2], s[3])]
}

/// `[K₀(iy), K₁(iy)]` for y ≥ 2 (module docs).
pub(crate) fn k0_k1_imaginary(y: f64) -> [C64; 2] {
    debug_assert!(y >= 1.0 / W_MAX);
    let f = front(y);
    smooth(1.0 / y).map(|s| f * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Correctly rounded references (pxfm): `[K₀(iy), K₁(iy)]`.
    fn reference(y: f64) -> [C64; 2] {
        [
            C64::new(-FRAC_PI_2 * pxfm::f_y0(y), -FRAC_PI_2 * pxfm::f_j0(y)),
            C64::new(-FRAC_PI_2 * pxfm::f_j1(y), FRAC_PI_2 * pxfm::f_y1(y)),
        ]
    }

    #[test]
    fn the_table_matches_correctly_rounded_bessel_functions() {
        // 40 000 points, log-spaced from y = 2 to 1e5 and shifted off any node.
        let mut worst: f64 = 0.0;
        for i in 0..40_000 {
            let y = 2.0 * 5e4f64.powf((i as f64 + 0.37) / 40_000.0);
            let ours = k0_k1_imaginary(y);
            for (n, (a, b)) in ours.iter().zip(reference(y)).enumerate() {
                let e = (a - b).norm() / b.norm();
                worst = worst.max(e);
                assert!(e < 2e-15, "K{n}({y}i): {a} vs {b} ({e:e})");
            }
        }
        println!("largest relative error of K_nu(iy), y >= 2: {worst:e}");
    }

    #[test]
    fn the_chebyshev_series_have_converged_on_every_panel() {
        // The last coefficient, against the size of the functions (about 1): the truncation
        // error of each series is of its order (the coefficients reach rounding, ~1e-16, by the
        // eighth).
        let t = table();
        let last = t
            .coef
            .iter()
            .flat_map(|c| c[DEGREE - 1])
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(last < 3e-16, "last Chebyshev coefficient {last:e}");
    }

    #[test]
    fn the_factor_tends_to_one_with_hankel_s_first_term() {
        // S_ν(w) = 1 − i a₁(ν) w + O(w²), a₁(0) = −1/8, a₁(1) = 3/8.
        let w = 1e-6;
        let [s0, s1] = smooth(w);
        assert!((s0 - C64::new(1.0, w / 8.0)).norm() < 1e-11, "{s0}");
        assert!((s1 - C64::new(1.0, -3.0 * w / 8.0)).norm() < 1e-11, "{s1}");
    }
}
