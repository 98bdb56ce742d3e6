//! LU factorisation with partial pivoting of a small dense complex matrix, `P A = L U`, and
//! solves with many right-hand sides.
//!
//! Doolittle's elimination, right-looking: at step k the row with the largest `|Re| + |Im|` in
//! column k at or below the diagonal becomes the pivot row (the choice LAPACK's `izamax` and
//! nalgebra make), the multipliers `l_ik = a_ik / a_kk` replace column k below the diagonal and
//! the trailing block is updated column by column, `a_ij −= l_ik a_kj`. The factors are kept in
//! place, column-major, `U` on and above the diagonal and the unit-diagonal `L` below it. A
//! solve permutes the right-hand side, then substitutes forward through `L` and backward
//! through `U`, each as axpys on contiguous columns.
//!
//! The matrices this serves are the seat systems of the periodic track (S × S, S ≈ 10), factorised
//! hundreds of thousands of times per study. At that size the work, `S³/3` multiply-adds, is a few
//! hundred nanoseconds, and the general libraries' per-call overhead (dynamic dimensions, strided
//! views, workspace) is larger than it: `cargo bench -p rnpipe-track` times both.

use crate::C64;
use faer::linalg::triangular_solve::{
    solve_unit_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{MatMut, MatRef, Par};

/// From this many right-hand sides on, the substitutions are faer's blocked triangular solves
/// (SIMD across the right-hand sides); below it, one column at a time here.
const FAER_FROM_COLUMNS: usize = 3;

/// The in-place LU factors of an n × n complex matrix with their row pivots.
#[derive(Clone, Debug)]
pub struct SmallLu {
    n: usize,
    /// `L` (unit diagonal, not stored) below and `U` on and above the diagonal, column-major.
    lu: Vec<C64>,
    /// Step k exchanged rows k and `pivots[k]`.
    pivots: Vec<usize>,
    /// `1 / u_kk`, so that a solve multiplies.
    inv_diagonal: Vec<C64>,
    /// Whether a pivot was exactly zero (the matrix is singular to working precision).
    singular: bool,
}

impl SmallLu {
    /// Factorise the n × n matrix `a` (column-major, `a[i + j n]`). A zero pivot does not stop
    /// the factorisation; it makes every later solve report failure.
    ///
    /// # Panics
    /// If `a.len() != n * n` (a caller's bug, not an input error).
    pub fn new(n: usize, mut a: Vec<C64>) -> Self {
        assert_eq!(a.len(), n * n, "an n × n matrix has n² entries");
        let mut pivots = Vec::with_capacity(n);
        let mut inv_diagonal = Vec::with_capacity(n);
        let mut singular = false;
        for k in 0..n {
            let col = k * n;
            let (mut p, mut best) = (k, -1.0);
            for (i, &v) in a[col + k..col + n].iter().enumerate() {
                let size = norm1(v);
                if size > best {
                    (p, best) = (k + i, size);
                }
            }
            pivots.push(p);
            if p != k {
                for c in a.chunks_exact_mut(n) {
                    c.swap(k, p);
                }
            }
            let pivot = a[col + k];
            if pivot == C64::new(0.0, 0.0) {
                singular = true;
                inv_diagonal.push(pivot);
                continue;
            }
            let inv = pivot.inv();
            inv_diagonal.push(inv);
            for v in &mut a[col + k + 1..col + n] {
                *v *= inv;
            }
            let (head, tail) = a.split_at_mut(col + n);
            let l = &head[col + k + 1..col + n];
            for tc in tail.chunks_exact_mut(n) {
                let akj = tc[k];
                for (t, &lik) in tc[k + 1..].iter_mut().zip(l) {
                    sub_product(t, lik, akj);
                }
            }
        }
        SmallLu {
            n,
            lu: a,
            pivots,
            inv_diagonal,
            singular,
        }
    }

    /// Overwrite the right-hand sides `b` (n × m, column-major, m = `b.len() / n`) with
    /// `A⁻¹ b`; false (and `b` unspecified) if `A` is singular.
    ///
    /// # Panics
    /// If `b.len()` is not a multiple of n.
    pub fn solve_mut(&self, b: &mut [C64]) -> bool {
        let n = self.n;
        if self.singular {
            return false;
        }
        if n == 0 {
            return true;
        }
        assert_eq!(b.len() % n, 0, "right-hand sides of n rows each");
        let m = b.len() / n;
        for x in b.chunks_exact_mut(n) {
            for (k, &p) in self.pivots.iter().enumerate() {
                x.swap(k, p);
            }
        }
        if m >= FAER_FROM_COLUMNS {
            let lu = MatRef::from_column_major_slice(&self.lu, n, n);
            let mut x = MatMut::from_column_major_slice_mut(b, n, m);
            solve_unit_lower_triangular_in_place(lu, x.as_mut(), Par::Seq);
            solve_upper_triangular_in_place(lu, x, Par::Seq);
            return true;
        }
        for x in b.chunks_exact_mut(n) {
            for k in 0..n {
                let xk = x[k];
                let l = &self.lu[k * n + k + 1..(k + 1) * n];
                for (xi, &lik) in x[k + 1..].iter_mut().zip(l) {
                    sub_product(xi, lik, xk);
                }
            }
            for k in (0..n).rev() {
                let xk = x[k] * self.inv_diagonal[k];
                x[k] = xk;
                let u = &self.lu[k * n..k * n + k];
                for (xi, &uik) in x[..k].iter_mut().zip(u) {
                    sub_product(xi, uik, xk);
                }
            }
        }
        true
    }

    /// `A⁻¹ b` for one right-hand side, or `None` if `A` is singular.
    pub fn solve(&self, b: &[C64]) -> Option<Vec<C64>> {
        let mut x = b.to_vec();
        self.solve_mut(&mut x).then_some(x)
    }
}

/// `t −= a b`, written out (the complex product's four real products, no checks for
/// infinities).
#[inline(always)]
fn sub_product(t: &mut C64, a: C64, b: C64) {
    t.re -= a.re * b.re - a.im * b.im;
    t.im -= a.re * b.im + a.im * b.re;
}

fn norm1(z: C64) -> f64 {
    z.re.abs() + z.im.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reproducible, poorly ordered complex test matrix (its largest entries off the
    /// diagonal, so every step pivots).
    fn matrix(n: usize) -> Vec<C64> {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        (0..n * n)
            .map(|idx| {
                let (i, j) = (idx % n, idx / n);
                let big = if (i + 1) % n == j { 4.0 } else { 1.0 };
                C64::new(big * next(), big * next())
            })
            .collect()
    }

    fn apply(a: &[C64], n: usize, x: &[C64]) -> Vec<C64> {
        (0..n)
            .map(|i| (0..n).map(|j| a[i + j * n] * x[j]).sum())
            .collect()
    }

    #[test]
    fn solves_reproduce_their_right_hand_sides() {
        for n in [1, 2, 3, 10, 17] {
            let a = matrix(n);
            let lu = SmallLu::new(n, a.clone());
            // One column at a time and faer's blocked substitutions.
            for m in [1, FAER_FROM_COLUMNS + 1] {
                let b: Vec<C64> = (0..n * m)
                    .map(|k| C64::new((k as f64).sin(), (k as f64 * 0.7).cos()))
                    .collect();
                let mut x = b.clone();
                assert!(lu.solve_mut(&mut x));
                for (xc, bc) in x.chunks(n).zip(b.chunks(n)) {
                    let r = apply(&a, n, xc);
                    let scale = bc.iter().map(|v| v.norm()).fold(0.0, f64::max);
                    for (ri, bi) in r.iter().zip(bc) {
                        assert!((ri - bi).norm() <= 1e-13 * scale, "n = {n}: {ri} vs {bi}");
                    }
                }
            }
        }
    }

    #[test]
    fn agrees_with_nalgebra_to_rounding() {
        let n = 10;
        let a = matrix(n);
        let b: Vec<C64> = (0..n).map(|k| C64::new(1.0 + k as f64, -0.5)).collect();
        let ours = SmallLu::new(n, a.clone()).solve(&b).unwrap();
        let theirs = nalgebra::DMatrix::from_column_slice(n, n, &a)
            .lu()
            .solve(&nalgebra::DVector::from_column_slice(&b))
            .unwrap();
        let scale = theirs.iter().map(|v| v.norm()).fold(0.0, f64::max);
        for (x, y) in ours.iter().zip(theirs.iter()) {
            assert!((x - y).norm() <= 1e-13 * scale, "{x} vs {y}");
        }
    }

    #[test]
    fn a_singular_matrix_fails_its_solves() {
        let n = 3;
        // A zero column: a zero pivot at its step whatever the row exchanges.
        let mut a = matrix(n);
        for i in 0..n {
            a[i + n] = C64::new(0.0, 0.0);
        }
        let lu = SmallLu::new(n, a);
        assert!(lu.solve(&[C64::new(1.0, 0.0); 3]).is_none());
        assert_eq!(SmallLu::new(0, vec![]).solve(&[]), Some(vec![]));
    }
}
