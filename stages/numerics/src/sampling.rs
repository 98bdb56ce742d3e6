//! Adaptive sampling of a smooth vector-valued function on a uniform grid.
//!
//! A function `f: {0, …, n−1} → ℝ^d or ℂ^d` that is expensive per point and smooth on the grid's
//! spacing is evaluated on a coarse sub-grid of stride `s` (a power of two, the last point
//! included), and then, level by level, at the midpoints `q ≡ h (mod 2h)` for `h = s/2, s/4, …, 1`
//! where interpolation would not do. At a midpoint q the interpolation error is estimated from the
//! points already known as
//!
//! `e(q) = error(P₆(q), P₄(q))`,
//!
//! `P_k` the Lagrange polynomial through the k known points nearest q (centred: k/2 on each side
//! where there are) and `error` a relative distance ([`relative_to_largest`],
//! [`relative_per_component`]), and the point is evaluated when `e(q) > rel_tol`. The points never evaluated
//! are given `P₆` through the final set. `e` is the error of the lower-order interpolant; the
//! sixth-order one returned is the more accurate where the function is smooth on its stencil, so
//! `rel_tol` bounds the error up to a small factor (the tests measure it). Every point is checked
//! at its level, whether or not its neighbours at the level above were evaluated, so a feature
//! narrower than the coarse stride is found as soon as it shows in any estimate; and once the
//! levels are done, every point left is checked again against the final set (its stencil may
//! now reach across a kink the finer levels found), until no point is wanted.
//!
//! Deterministic: the points of each level are evaluated in one batch, in ascending order.

use crate::C64;
use std::ops::{Add, Mul, Sub};

/// A value of the sampled function's components: real or complex.
pub trait GridValue:
    Copy + Default + Add<Output = Self> + Sub<Output = Self> + Mul<f64, Output = Self>
{
    /// |v|.
    fn magnitude(self) -> f64;
}

impl GridValue for f64 {
    fn magnitude(self) -> f64 {
        self.abs()
    }
}

impl GridValue for C64 {
    fn magnitude(self) -> f64 {
        self.norm()
    }
}

/// `max_i |a_i − b_i| / max_i |a_i|`: every component against the largest.
pub fn relative_to_largest<T: GridValue>(a: &[T], b: &[T]) -> f64 {
    let scale = a.iter().map(|x| x.magnitude()).fold(0.0, f64::max);
    a.iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).magnitude())
        .fold(0.0, f64::max)
        / scale.max(f64::MIN_POSITIVE)
}

/// `max_i |a_i − b_i| / max(|a_i|, floor · max_i |a_i|)`: every component against itself, those
/// below `floor` of the largest against that floor.
pub fn relative_per_component<T: GridValue>(floor: f64) -> impl Fn(&[T], &[T]) -> f64 {
    move |a, b| {
        let least =
            (floor * a.iter().map(|x| x.magnitude()).fold(0.0, f64::max)).max(f64::MIN_POSITIVE);
        a.iter()
            .zip(b)
            .map(|(x, y)| (*x - *y).magnitude() / x.magnitude().max(least))
            .fold(0.0, f64::max)
    }
}

/// Points of the interpolant returned at points not evaluated.
const ORDER: usize = 6;
/// Points of the lower-order interpolant against which the error is estimated.
const ORDER_LOW: usize = 4;

/// Controls of [`sample_uniform_grid`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampling {
    /// Stride of the first sub-grid (a power of two; 1 evaluates every point).
    pub coarse_stride: usize,
    /// Relative tolerance of the interpolation error estimate (0 evaluates every point).
    pub rel_tol: f64,
}

/// The function on the whole grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Sampled<T> {
    /// `f(q)`, evaluated or interpolated, for q = 0..n.
    pub values: Vec<Vec<T>>,
    /// Whether `f(q)` was evaluated.
    pub evaluated: Vec<bool>,
}

/// `f` on the grid `0..n`, evaluated where interpolation would miss `rel_tol` (see the module).
/// `eval` gets the points of one level, ascending, and returns `f` at each (all of the same
/// length); `error(high, low)` is the relative distance of the two interpolants. An error of
/// `eval` stops the sampling and is returned.
///
/// Panics if `coarse_stride` is not a power of two or `eval` returns the wrong number of values.
pub fn sample_uniform_grid<T: GridValue, E>(
    n: usize,
    sampling: Sampling,
    error: impl Fn(&[T], &[T]) -> f64,
    mut eval: impl FnMut(&[usize]) -> Result<Vec<Vec<T>>, E>,
) -> Result<Sampled<T>, E> {
    assert!(
        sampling.coarse_stride.is_power_of_two(),
        "the coarse stride must be a power of two"
    );
    let mut stride = if sampling.rel_tol > 0.0 {
        sampling.coarse_stride
    } else {
        1
    };
    let mut values: Vec<Option<Vec<T>>> = vec![None; n];
    let mut first: Vec<usize> = (0..n).step_by(stride).collect();
    if n > 0 && first.last() != Some(&(n - 1)) {
        first.push(n - 1);
    }
    store(&mut values, &first, eval(&first)?);
    while stride > 1 {
        let half = stride / 2;
        let known = known_points(&values);
        let wanted: Vec<usize> = (half..n)
            .step_by(stride)
            .filter(|&q| values[q].is_none())
            .filter(|&q| {
                known.len() < ORDER || estimate(&known, &values, q, &error) > sampling.rel_tol
            })
            .collect();
        if !wanted.is_empty() {
            store(&mut values, &wanted, eval(&wanted)?);
        }
        stride = half;
    }
    // A point passed over at its level may have its final stencil across a feature that the
    // finer levels found: check every point left against the final set, until none is wanted.
    loop {
        let known = known_points(&values);
        let wanted: Vec<usize> = (0..n)
            .filter(|&q| values[q].is_none())
            .filter(|&q| estimate(&known, &values, q, &error) > sampling.rel_tol)
            .collect();
        if wanted.is_empty() {
            break;
        }
        store(&mut values, &wanted, eval(&wanted)?);
    }
    let known = known_points(&values);
    let evaluated: Vec<bool> = values.iter().map(Option::is_some).collect();
    let values = (0..n)
        .map(|q| match &values[q] {
            Some(v) => v.clone(),
            None => interpolate(&known, &values, q, ORDER),
        })
        .collect();
    Ok(Sampled { values, evaluated })
}

fn store<T>(values: &mut [Option<Vec<T>>], at: &[usize], got: Vec<Vec<T>>) {
    assert_eq!(got.len(), at.len(), "eval must return one value per point");
    for (&q, v) in at.iter().zip(got) {
        values[q] = Some(v);
    }
}

fn known_points<T>(values: &[Option<Vec<T>>]) -> Vec<usize> {
    (0..values.len()).filter(|&q| values[q].is_some()).collect()
}

/// `error(P₆(q), P₄(q))`.
fn estimate<T: GridValue>(
    known: &[usize],
    values: &[Option<Vec<T>>],
    q: usize,
    error: &impl Fn(&[T], &[T]) -> f64,
) -> f64 {
    let high = interpolate(known, values, q, ORDER);
    let low = interpolate(known, values, q, ORDER_LOW);
    error(&high, &low)
}

/// The Lagrange polynomial through the `order` known points nearest q, at q.
fn interpolate<T: GridValue>(
    known: &[usize],
    values: &[Option<Vec<T>>],
    q: usize,
    order: usize,
) -> Vec<T> {
    let order = order.min(known.len());
    let right = known.partition_point(|&k| k < q);
    let lo = right.saturating_sub(order / 2).min(known.len() - order);
    let nodes = &known[lo..lo + order];
    let weights = lagrange_weights(nodes, q as f64);
    let dim = values[nodes[0]].as_ref().map_or(0, Vec::len);
    let mut out = vec![T::default(); dim];
    for (&k, &w) in nodes.iter().zip(&weights) {
        let v = values[k].as_ref().expect("a known point");
        for (o, &x) in out.iter_mut().zip(v) {
            *o = *o + x * w;
        }
    }
    out
}

/// `ℓ_k(t) = Π_{m≠k} (t − x_m)/(x_k − x_m)` for the integer nodes x.
pub fn lagrange_weights(nodes: &[usize], t: f64) -> Vec<f64> {
    nodes
        .iter()
        .map(|&a| {
            nodes
                .iter()
                .filter(|&&b| b != a)
                .map(|&b| (t - b as f64) / (a as f64 - b as f64))
                .product()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    fn max_rel(a: &[C64], b: &[C64]) -> f64 {
        let s = b.iter().map(|x| x.norm()).fold(0.0, f64::max);
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).norm())
            .fold(0.0, f64::max)
            / s
    }

    /// Two damped resonances, one sharp (η = 0.002 at q = 700, a half-power width of 1.4 grid
    /// steps), one broad, and a slow phase: a receptance-like curve.
    fn curve(q: usize) -> Vec<C64> {
        let w = q as f64;
        let res = |w0: f64, eta: f64| 1.0 / C64::new(w0 * w0 - w * w, eta * w0 * w0);
        let phase = C64::from_polar(1.0, 0.01 * w);
        vec![
            res(700.0, 0.002) * 1e6 + res(200.0, 0.25) * 4e4,
            res(200.0, 0.25) * 4e4 * phase,
        ]
    }

    #[test]
    fn the_sampled_grid_meets_its_tolerance_and_skips_the_smooth_parts() {
        let n = 2001;
        let exact: Vec<Vec<C64>> = (0..n).map(curve).collect();
        let calls = Cell::new(0usize);
        let s = sample_uniform_grid(
            n,
            Sampling {
                coarse_stride: 8,
                rel_tol: 1e-5,
            },
            relative_to_largest,
            |qs: &[usize]| -> Result<_, ()> {
                assert!(qs.windows(2).all(|w| w[0] < w[1]), "a batch is ascending");
                calls.set(calls.get() + qs.len());
                Ok(qs.iter().map(|&q| curve(q)).collect())
            },
        )
        .unwrap();
        let worst = (0..n)
            .map(|q| max_rel(&s.values[q], &exact[q]))
            .fold(0.0, f64::max);
        let evaluated = s.evaluated.iter().filter(|&&e| e).count();
        assert_eq!(evaluated, calls.get());
        assert!(worst < 5e-5, "worst relative error {worst:e}");
        // The sharp peak is evaluated point by point; most of the rest is interpolated.
        assert!((690..=710).all(|q| s.evaluated[q]), "the sharp peak");
        assert!(evaluated < n / 3, "{evaluated} of {n} evaluated");
        for q in 0..n {
            if s.evaluated[q] {
                assert_eq!(s.values[q], exact[q]);
            }
        }
    }

    #[test]
    fn cubics_need_only_the_coarse_grid_and_zero_tolerance_evaluates_all() {
        // P₄ and P₆ both reproduce a cubic: the estimate vanishes, nothing is added.
        let cubic = |q: usize| {
            let t = q as f64 / 100.0;
            vec![
                C64::new(1.0 + t - 2.0 * t.powi(3), t * t),
                C64::new(3.0, -t),
            ]
        };
        let n = 301;
        let sampled = |rel_tol| {
            sample_uniform_grid(
                n,
                Sampling {
                    coarse_stride: 16,
                    rel_tol,
                },
                relative_to_largest,
                |qs: &[usize]| -> Result<_, ()> { Ok(qs.iter().map(|&q| cubic(q)).collect()) },
            )
            .unwrap()
        };
        let s = sampled(1e-9);
        for q in 0..n {
            assert!(max_rel(&s.values[q], &cubic(q)) < 1e-12, "q = {q}");
        }
        let coarse = s.evaluated.iter().filter(|&&e| e).count();
        assert_eq!(
            coarse,
            n.div_ceil(16) + 1,
            "the coarse grid and the last point"
        );
        assert!(sampled(0.0).evaluated.iter().all(|&e| e));
    }

    #[test]
    fn per_component_errors_hold_a_weak_component_to_its_own_tolerance() {
        // A strong smooth component and one 1e-4 as strong with a kink-free narrow bump: against
        // the largest the bump would pass unseen; against itself it is sampled.
        let f = |q: usize| {
            let t = q as f64;
            vec![
                1.0 + 0.1 * (t / 300.0).sin(),
                1e-4 * (1.0 + 1.0 / (1.0 + ((t - 500.0) / 6.0).powi(2))),
            ]
        };
        let n = 1001;
        let run = |error: &dyn Fn(&[f64], &[f64]) -> f64| {
            sample_uniform_grid(
                n,
                Sampling {
                    coarse_stride: 16,
                    rel_tol: 1e-5,
                },
                error,
                |qs: &[usize]| -> Result<_, ()> { Ok(qs.iter().map(|&q| f(q)).collect()) },
            )
            .unwrap()
        };
        let own = run(&relative_per_component(1e-8));
        let worst = (0..n)
            .map(|q| ((own.values[q][1] - f(q)[1]) / f(q)[1]).abs())
            .fold(0.0, f64::max);
        assert!(worst < 5e-5, "weak component off by {worst:e} of itself");
        let largest = run(&relative_to_largest);
        let count = |s: &Sampled<f64>| s.evaluated.iter().filter(|&&e| e).count();
        assert!(
            count(&largest) < count(&own),
            "the bump drives the sampling only against itself"
        );
    }

    #[test]
    fn six_point_weights_reproduce_a_quintic_on_uneven_nodes() {
        let quintic = |x: f64| 2.0 - x + 0.5 * x.powi(3) - 0.01 * x.powi(5);
        let nodes = [0, 2, 3, 7, 8, 16];
        for t in [1.0, 4.5, 12.0] {
            let w = lagrange_weights(&nodes, t);
            let got: f64 = nodes
                .iter()
                .zip(&w)
                .map(|(&x, w)| quintic(x as f64) * w)
                .sum();
            assert!(
                (got - quintic(t)).abs() < 1e-9 * quintic(t).abs().max(1.0),
                "t = {t}"
            );
        }
    }

    #[test]
    fn an_error_of_the_function_stops_the_sampling() {
        let r = sample_uniform_grid(
            100,
            Sampling {
                coarse_stride: 4,
                rel_tol: 1e-6,
            },
            relative_to_largest,
            |qs: &[usize]| {
                if qs.contains(&52) {
                    Err(52)
                } else {
                    Ok(qs.iter().map(|&q| vec![C64::new(q as f64, 0.0)]).collect())
                }
            },
        );
        assert_eq!(r, Err(52), "52 is on the coarse grid");
        // Short grids: fewer points than the stencil are all evaluated.
        let s = sample_uniform_grid(
            3,
            Sampling {
                coarse_stride: 8,
                rel_tol: 1e-3,
            },
            relative_to_largest,
            |qs: &[usize]| -> Result<_, ()> {
                Ok(qs.iter().map(|&q| vec![C64::new(q as f64, 1.0)]).collect())
            },
        )
        .unwrap();
        assert_eq!(s.evaluated, vec![true; 3]);
    }
}
