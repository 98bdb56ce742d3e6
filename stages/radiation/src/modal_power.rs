//! The quadratic forms of a wheel's sound power and surface velocity in its modal velocities
//! (Section II.D).
//!
//! With ν the modal velocities of order n, `R_n` its modal radiation matrix
//! ([`crate::wheel::modal_radiation`], Hermitian and positive semi-definite) and `S_n` its modal
//! velocity Gram matrix ([`crate::wheel::velocity_gram`], real symmetric), the order radiates
//! `W_n = ½ Re ν^H R_n ν` and carries `∫½|v|² dS = ½ ν^H S_n ν`. The forms are evaluated at every
//! force harmonic of a study (tens of thousands per speed, each order and loading), so they are
//! written as column sweeps over matrices stored by columns with their real and imaginary parts
//! apart (each column times a scalar runs on contiguous `f64`s), in the order of summation of
//! the plain double sums, so that the results equal those to the bit.

use num_complex::Complex64 as C64;

/// A complex m × m matrix by columns, real and imaginary parts apart.
#[derive(Clone, Debug, PartialEq)]
pub struct SplitMatrix {
    /// Order m.
    pub m: usize,
    /// Real parts, column after column.
    pub re: Vec<f64>,
    /// Imaginary parts, column after column.
    pub im: Vec<f64>,
}

impl SplitMatrix {
    /// The zero matrix of order m.
    pub fn zeros(m: usize) -> SplitMatrix {
        SplitMatrix {
            m,
            re: vec![0.0; m * m],
            im: vec![0.0; m * m],
        }
    }

    /// From an m × m matrix stored row after row.
    pub fn from_row_major(m: usize, a: &[C64]) -> SplitMatrix {
        assert_eq!(a.len(), m * m, "an m × m matrix has m² entries");
        let mut out = SplitMatrix::zeros(m);
        for i in 0..m {
            for j in 0..m {
                out.re[j * m + i] = a[i * m + j].re;
                out.im[j * m + i] = a[i * m + j].im;
            }
        }
        out
    }

    /// `self = (1 − t) a + t b`, entry by entry (as `num_complex` computes `a·(1 − t) + b·t`).
    pub fn lerp(&mut self, a: &SplitMatrix, b: &SplitMatrix, t: f64) {
        let s = 1.0 - t;
        for (o, (x, y)) in self.re.iter_mut().zip(a.re.iter().zip(&b.re)) {
            *o = x * s + y * t;
        }
        for (o, (x, y)) in self.im.iter_mut().zip(a.im.iter().zip(&b.im)) {
            *o = x * s + y * t;
        }
    }
}

/// `Re ν^H R ν` and its two diagonal blocks by mode class: `blocks[c] = Re Σ_{a, b ∈ c}
/// conj(ν_a) R_ab ν_b` (the axial-type modes, class 0, and the others, class 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadiatedForm {
    /// `Re ν^H R ν`.
    pub total: f64,
    /// The diagonal blocks of the two classes.
    pub blocks: [f64; 2],
}

/// Work space of [`radiated_form`]: `R ν` split by the class of the column.
#[derive(Clone, Debug, Default)]
pub struct FormScratch {
    y: [[Vec<f64>; 2]; 2],
}

/// [`RadiatedForm`] of R for the modal velocities ν, mode a of class 1 where `class[a]`, else 0.
///
/// `y_c = Σ_{b ∈ c} R[:, b] ν_b` column by column, then `Σ_a conj(ν_a) (y₀ + y₁)_a` and
/// `Σ_a conj(ν_a) (y_{c(a)})_a`.
pub fn radiated_form(
    r: &SplitMatrix,
    class: &[bool],
    nu: &[C64],
    scratch: &mut FormScratch,
) -> RadiatedForm {
    let m = r.m;
    assert!(
        nu.len() == m && class.len() == m,
        "one velocity and class per mode"
    );
    for part in scratch.y.iter_mut().flatten() {
        part.clear();
        part.resize(m, 0.0);
    }
    for (b, (x, c)) in nu.iter().zip(class).enumerate() {
        let [y_re, y_im] = &mut scratch.y[usize::from(*c)];
        let (a_re, a_im) = (&r.re[b * m..(b + 1) * m], &r.im[b * m..(b + 1) * m]);
        for i in 0..m {
            y_re[i] += a_re[i] * x.re - a_im[i] * x.im;
            y_im[i] += a_re[i] * x.im + a_im[i] * x.re;
        }
    }
    let [[y0_re, y0_im], [y1_re, y1_im]] = &scratch.y;
    let mut total = C64::new(0.0, 0.0);
    let mut blocks = [C64::new(0.0, 0.0); 2];
    for (a, (v, c)) in nu.iter().zip(class).enumerate() {
        let u = v.conj();
        let y = [C64::new(y0_re[a], y0_im[a]), C64::new(y1_re[a], y1_im[a])];
        total += u * (y[0] + y[1]);
        let c = usize::from(*c);
        blocks[c] += u * y[c];
    }
    RadiatedForm {
        total: total.re,
        blocks: [blocks[0].re, blocks[1].re],
    }
}

/// `ν^H S ν = Σ_a Σ_b Re(conj(ν_a) ν_b) S_ab` for a real S (m × m, row after row), summed
/// in that order, a then b, so that it equals the plain double sum to the bit; the terms of a
/// row are formed side by side in `terms` first.
pub fn gram_form(s: &[f64], nu: &[C64], terms: &mut Vec<f64>) -> f64 {
    let m = nu.len();
    assert_eq!(s.len(), m * m, "an m × m matrix has m² entries");
    terms.clear();
    terms.resize(m, 0.0);
    let mut e = 0.0;
    for (a, u) in nu.iter().enumerate() {
        let row = &s[a * m..(a + 1) * m];
        for ((t, v), g) in terms.iter_mut().zip(nu).zip(row) {
            *t = (u.re * v.re + u.im * v.im) * g;
        }
        for t in terms.iter() {
            e += t;
        }
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A Hermitian positive semi-definite test matrix `B^H B` and velocities, from a fixed
    /// sequence.
    fn case(m: usize) -> (Vec<C64>, Vec<f64>, Vec<C64>, Vec<bool>) {
        let v = |i: usize| ((i as f64 * 0.7548776662).fract() - 0.5) * 2.0;
        let b: Vec<C64> = (0..m * m)
            .map(|i| C64::new(v(2 * i), v(2 * i + 1)))
            .collect();
        let mut r = vec![C64::new(0.0, 0.0); m * m];
        for i in 0..m {
            for j in 0..m {
                r[i * m + j] = (0..m).map(|k| b[k * m + i].conj() * b[k * m + j]).sum();
            }
        }
        let s: Vec<f64> = (0..m * m)
            .map(|i| {
                let (a, b) = (i / m, i % m);
                v(a.min(b) * 31 + a.max(b) + 7)
            })
            .collect();
        let nu = (0..m)
            .map(|i| C64::new(v(3 * i + 5), v(5 * i + 11)))
            .collect();
        let class = (0..m).map(|i| i % 3 == 0).collect();
        (r, s, nu, class)
    }

    /// The radiated form row by row, `y_c = Σ_{b ∈ c} R_ab ν_b` for each row a: the same sums
    /// in the same order as the column sweep.
    fn radiated_by_rows(r: &[C64], class: &[bool], nu: &[C64]) -> RadiatedForm {
        let m = nu.len();
        let mut total = C64::new(0.0, 0.0);
        let mut blocks = [C64::new(0.0, 0.0); 2];
        for a in 0..m {
            let mut y = [C64::new(0.0, 0.0); 2];
            for b in 0..m {
                y[usize::from(class[b])] += r[a * m + b] * nu[b];
            }
            let u = nu[a].conj();
            total += u * (y[0] + y[1]);
            blocks[usize::from(class[a])] += u * y[usize::from(class[a])];
        }
        RadiatedForm {
            total: total.re,
            blocks: [blocks[0].re, blocks[1].re],
        }
    }

    /// Both forms equal to the bit the row-by-row sums, and agree with the entry-by-entry
    /// triple products `Re conj(ν_a) R_ab ν_b` (another association) to rounding.
    #[test]
    fn forms_match_the_double_sums() {
        for m in [1, 4, 7, 23] {
            let (r, s, nu, class) = case(m);
            let split = SplitMatrix::from_row_major(m, &r);
            let got = radiated_form(&split, &class, &nu, &mut FormScratch::default());
            let rows = radiated_by_rows(&r, &class, &nu);
            assert_eq!(got.total.to_bits(), rows.total.to_bits(), "{m}");
            assert_eq!(got.blocks.map(f64::to_bits), rows.blocks.map(f64::to_bits));
            let mut total = 0.0;
            let mut blocks = [0.0; 2];
            let mut gram = 0.0;
            for a in 0..m {
                for b in 0..m {
                    let e = (nu[a].conj() * r[a * m + b] * nu[b]).re;
                    total += e;
                    if class[a] == class[b] {
                        blocks[usize::from(class[a])] += e;
                    }
                    gram += (nu[a].conj() * nu[b]).re * s[a * m + b];
                }
            }
            let scale = total.abs().max(1e-300);
            assert!(
                (got.total - total).abs() <= 1e-13 * scale,
                "{m}: {got:?} {total}"
            );
            for c in 0..2 {
                assert!(
                    (got.blocks[c] - blocks[c]).abs() <= 1e-13 * scale,
                    "{m}: {c}"
                );
            }
            assert!(total > 0.0, "B^H B is positive definite");
            let g = gram_form(&s, &nu, &mut vec![]);
            assert_eq!(g.to_bits(), gram.to_bits(), "{m}: {g} {gram}");
        }
    }

    /// The interpolated matrix is the entry-by-entry convex combination.
    #[test]
    fn lerp_is_entrywise() {
        let (r, _, _, _) = case(5);
        let a = SplitMatrix::from_row_major(5, &r);
        let b = SplitMatrix::from_row_major(5, &r.iter().map(|z| z * 3.0).collect::<Vec<_>>());
        let mut out = SplitMatrix::zeros(5);
        out.lerp(&a, &b, 0.25);
        for i in 0..25 {
            assert!((out.re[i] - 1.5 * a.re[i]).abs() <= 1e-15 * a.re[i].abs().max(1.0));
            assert!((out.im[i] - 1.5 * a.im[i]).abs() <= 1e-15 * a.im[i].abs().max(1.0));
        }
    }
}
