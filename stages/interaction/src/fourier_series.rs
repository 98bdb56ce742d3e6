//! The Fourier-series method for the wheel/rail forces of one or several wheelsets on the
//! periodic track (Section II.C, Eq. 9; Ref. 29).
//!
//! Conventions (the paper's): displacements and loads positive downward, `e^{+iωt}`. Roughness
//! positive when the rail is high (or the wheel large). Wheelset l is at `X_l = x_l + ct`; the
//! roughness it meets is `z(X) = Σ_q z_q e^{i2πqX/(NL)}` (one profile for every wheelset), so
//! component q acts at `Ω_q = 2π q f_sp / N`, `f_sp = c/L`. With the dynamic compressive contact
//! force `F_l = Σ_q F_l[q] e^{iΩ_q t}`:
//!
//! - the wheel moves up by `α_w(Ω) F` (α_w: the rotating wheelset's receptance along the force,
//!   `α11 ± α21` for the symmetric/antisymmetric case), i.e. `w^W = −α_w F` downward;
//! - the rail under wheel l moves down by
//!   `Σ_m Σ_j Q̃_j(x_l − x_m, Ω_{q}) e^{−i2πj x_l/L} F_m[q] e^{i(Ω_q − 2πj f_sp)t}` (Eqs. 1–2),
//!   so force component q feeds rail displacement at `Ω_{q − jN}`, and the static loads P₀
//!   (symmetric case) feed `Σ_m Q̃_j(x_l − x_m, 0) e^{−i2πj x_l/L} P₀` at `Ω_{−jN}` (parametric
//!   excitation);
//! - Eq. 9 at each `Ω_p` then reads, for `p = σN + n`,
//!   `(α_C + α_w(Ω_p)) F_l[p] + Σ_m Σ_j Q̃_j(x_l − x_m, Ω_{p+jN}) e^{−i2πj x_l/L} F_m[p + jN]
//!    = z_p e^{i2πp x_l/(NL)} − S_l[p]`,
//!   one system of `M (2Σ + 1)` unknowns per n = 0..N−1 (σ = −Σ..Σ). The dynamic force at zero
//!   frequency is zero (the static load is in equilibrium with the free wheelset).
//!
//! On a homogeneous track (Q̃_j = 0 for j ≠ 0) this reduces to `F = z / (α_W + α_R + α_C)` at
//! every harmonic: the paper's Eq. 33 with its sign of α_w.
//!
//! The matrix is banded (σ couples to σ + j, |j| ≤ J); it is solved by faer's sparse LU.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuSymbolicParams, NumericLu, SymbolicLu};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{
    SparseColMat, SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef, Triplet,
};
use faer::{Conj, MatMut, Par};
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use thiserror::Error;

/// Track Fourier coefficients `Q̃_j(x', Ω_q)` of one loading case at `Ω_q = 2π q f_sp / N`,
/// q = 0..=q_max; negative q by `Q̃_j(x', −Ω) = conj(Q̃_{−j}(x', Ω))`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TrackCoefficients {
    /// Bay length L (m).
    pub bay_length_m: f64,
    /// Distances x' ahead of the load (m).
    pub x_primes_m: Vec<f64>,
    /// J: j = −J..=J.
    pub j_max: usize,
    /// `data[(q · n_x + k) · (2J + 1) + (j + J)]`.
    pub data: Vec<C64>,
}

impl TrackCoefficients {
    /// Highest stored q.
    pub fn q_max(&self) -> usize {
        self.data.len() / (self.x_primes_m.len() * (2 * self.j_max + 1)) - 1
    }
    /// `Q̃_j(x'_k, Ω_q)`, any sign of q; zero for |j| > J.
    pub fn get(&self, q: i64, k: usize, j: i64) -> C64 {
        let jm = self.j_max as i64;
        if j.abs() > jm {
            return C64::new(0.0, 0.0);
        }
        let nj = (2 * self.j_max + 1) as i64;
        let nx = self.x_primes_m.len() as i64;
        let at = |q: i64, j: i64| self.data[((q * nx + k as i64) * nj + j + jm) as usize];
        if q >= 0 {
            at(q, j)
        } else {
            at(-q, -j).conj()
        }
    }

    /// The coefficients at `Ω_{q/M}` for q = 0..=M·q_max: the comb refined M times, each
    /// (x', j) series interpolated in Ω by the cubic through its four nearest stored
    /// frequencies (exact at the stored ones). The track's response is smooth on the stored
    /// spacing (its resonances are damped by the pads, η ≈ 0.25, and the pinned-pinned peak is
    /// tens of Hz wide), so the refined comb serves the wheel, whose resonances are not.
    pub fn refine(&self, m: u32) -> TrackCoefficients {
        let m = m.max(1) as usize;
        let (nx, nj) = (self.x_primes_m.len(), 2 * self.j_max + 1);
        let row = nx * nj;
        let q_max = self.q_max();
        let fine = m * q_max;
        let mut data = Vec::with_capacity((fine + 1) * row);
        for qf in 0..=fine {
            let t = qf as f64 / m as f64;
            if qf % m == 0 {
                let q = qf / m;
                data.extend_from_slice(&self.data[q * row..(q + 1) * row]);
                continue;
            }
            // The four stored points around t, kept inside 0..=q_max.
            let i0 = (t.floor() as usize)
                .saturating_sub(1)
                .min(q_max.saturating_sub(3));
            let pts: Vec<usize> = (i0..(i0 + 4).min(q_max + 1)).collect();
            let w: Vec<f64> = pts
                .iter()
                .map(|&a| {
                    pts.iter()
                        .filter(|&&b| b != a)
                        .map(|&b| (t - b as f64) / (a as f64 - b as f64))
                        .product()
                })
                .collect();
            for e in 0..row {
                data.push(
                    pts.iter()
                        .zip(&w)
                        .map(|(&a, wa)| self.data[a * row + e] * wa)
                        .sum(),
                );
            }
        }
        TrackCoefficients {
            data,
            ..self.clone()
        }
    }
}

/// One Fourier-series problem (one loading case, one group of wheelsets).
pub struct Problem<'a> {
    /// Track coefficients of the loading case.
    pub track: &'a TrackCoefficients,
    /// N: the roughness period in bays.
    pub bays_per_period: u32,
    /// Wheelset receptance along the force, `α_w(Ω_q)` for q = 0..=q_max (q = 0 unused);
    /// negative q by conjugation.
    pub wheel: &'a [C64],
    /// Contact receptance `(2/3) C P₀^{-1/3}` (m/N).
    pub contact_receptance: f64,
    /// Wheelset positions x_l at t = 0 (m).
    pub positions_m: &'a [f64],
    /// Roughness harmonics z_q, q = −q_max..=q_max (index q + q_max), m.
    pub roughness: &'a [C64],
    /// Static wheel load P₀ (N) for the parametric excitation (0 to leave it out; symmetric
    /// case only).
    pub static_load_n: f64,
    /// Σ: force components |σ| ≤ Σ.
    pub sigma_max: usize,
}

/// The forces `F_l[q]` for |q| ≤ Σ N (index q + ΣN); the components Σ N < q < (Σ + 1) N that
/// the families also carry are dropped so that the spectrum is conjugate-symmetric.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Forces {
    /// Offset of q = 0 in the rows.
    pub q_offset: usize,
    /// `forces[l][q + q_offset]` (N).
    pub forces: Vec<Vec<C64>>,
}

/// What is wrong with a problem.
#[derive(Debug, Error, PartialEq)]
pub enum FourierError {
    /// A wheelset separation has no track coefficients.
    #[error("the track coefficients hold no x' = {0} m (wheelset separation); rebuild the track receptance with it")]
    Separation(f64),
    /// Too few frequencies.
    #[error("Σ = {sigma} needs track and wheel data up to q = {need}, there are {have}")]
    Range {
        /// Σ.
        sigma: usize,
        /// Needed q_max.
        need: usize,
        /// Stored q_max.
        have: usize,
    },
    /// The solve failed.
    #[error("the Fourier-series system of family n = {0} is singular")]
    Singular(u32),
    /// Wheelsets to repeat but no solved group to repeat.
    #[error("{0} further wheelsets, but no solved lead group to take their forces from")]
    NothingToRepeat(usize),
}

/// Highest Σ the stored data allow: forces up to `Σ N + N − 1 ≤ q_max`.
pub fn sigma_for(q_max: usize, bays_per_period: u32) -> usize {
    let n = bays_per_period as usize;
    (q_max + 1).saturating_sub(n) / n
}

/// Solve all N families.
pub fn solve(p: &Problem<'_>) -> Result<Forces, FourierError> {
    let nb = p.bays_per_period as i64;
    let sig = p.sigma_max as i64;
    let m = p.positions_m.len();
    let q_need = (sig * nb + nb - 1) as usize;
    let have = p
        .track
        .q_max()
        .min(p.wheel.len() - 1)
        .min((p.roughness.len() - 1) / 2);
    if q_need > have {
        return Err(FourierError::Range {
            sigma: p.sigma_max,
            need: q_need,
            have,
        });
    }
    let l_bay = p.track.bay_length_m;
    // Separation index of every (l, m).
    let mut sep = vec![vec![0usize; m]; m];
    for l in 0..m {
        for k in 0..m {
            let d = p.positions_m[l] - p.positions_m[k];
            sep[l][k] = p
                .track
                .x_primes_m
                .iter()
                .position(|x| (x - d).abs() < 1e-6)
                .ok_or(FourierError::Separation(d))?;
        }
    }
    let zq = |q: i64| p.roughness[(q + ((p.roughness.len() - 1) / 2) as i64) as usize];
    let wheel = |q: i64| {
        if q >= 0 {
            p.wheel[q as usize]
        } else {
            p.wheel[(-q) as usize].conj()
        }
    };
    let jm = p.track.j_max as i64;
    let q_off = (sig * nb) as usize;
    let mut out = vec![vec![C64::new(0.0, 0.0); 2 * q_off + 1]; m];
    let ns = (2 * sig + 1) as usize;
    let dim = ns * m;
    let idx = |s: i64, l: usize| ((s + sig) as usize) * m + l;
    // e^{−i2πj x_l/L}, [l][j + J].
    let seat_phase: Vec<Vec<C64>> = p
        .positions_m
        .iter()
        .map(|xl| {
            (-jm..=jm)
                .map(|j| C64::from_polar(1.0, -2.0 * PI * j as f64 * xl / l_bay))
                .collect()
        })
        .collect();
    let FamilyPattern {
        pattern,
        slots,
        row_start,
    } = FamilyPattern::new(sig, jm, m)?;
    // Family n: the unknowns F_l[σN + n]; each family is its own system.
    let assemble = |n: i64| -> (Vec<C64>, Vec<C64>) {
        let mut values = vec![C64::new(0.0, 0.0); pattern.row_idx().len()];
        let mut rhs = vec![C64::new(0.0, 0.0); dim];
        for s in -sig..=sig {
            let pq = s * nb + n;
            for l in 0..m {
                let row = idx(s, l);
                let mut next = slots[row_start[row]..].iter();
                let diagonal = *next.next().expect("a slot per entry");
                if pq == 0 {
                    values[diagonal] = C64::new(1.0, 0.0);
                    continue;
                }
                values[diagonal] += C64::new(p.contact_receptance, 0.0) + wheel(pq);
                let xl = p.positions_m[l];
                for j in (-jm..=jm).filter(|j| (s + j).abs() <= sig) {
                    let q2 = pq + j * nb;
                    let ph = seat_phase[l][(j + jm) as usize];
                    for k in 0..m {
                        let at = *next.next().expect("a slot per entry");
                        values[at] += p.track.get(q2, sep[l][k], j) * ph;
                    }
                }
                let mut b =
                    zq(pq) * C64::from_polar(1.0, 2.0 * PI * pq as f64 * xl / (nb as f64 * l_bay));
                if n == 0 && p.static_load_n != 0.0 && (-s).abs() <= jm {
                    let ph = seat_phase[l][(-s + jm) as usize];
                    for k in 0..m {
                        b -= p.track.get(0, sep[l][k], -s) * ph * p.static_load_n;
                    }
                }
                rhs[row] = b;
            }
        }
        (values, rhs)
    };
    let symbolic = band_lu(pattern.as_ref()).map_err(|_| FourierError::Singular(0))?;
    let scratch = symbolic
        .factorize_numeric_lu_scratch::<C64>(Par::Seq, Default::default())
        .or(symbolic.solve_in_place_scratch::<C64>(1, Par::Seq));
    let family = |n: i64| -> Result<Vec<C64>, FourierError> {
        let (values, mut rhs) = assemble(n);
        let a = SparseColMatRef::new(pattern.as_ref(), &values);
        let mut mem = MemBuffer::new(scratch);
        let stack = MemStack::new(&mut mem);
        let mut numeric = NumericLu::new();
        let lu = symbolic
            .factorize_numeric_lu(&mut numeric, a, Par::Seq, stack, Default::default())
            .map_err(|_| FourierError::Singular(n as u32))?;
        lu.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut rhs, dim, 1),
            Par::Seq,
            stack,
        );
        if rhs.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
            return Err(FourierError::Singular(n as u32));
        }
        Ok(rhs)
    };
    let solved: Vec<Vec<C64>> = (0..nb)
        .into_par_iter()
        .map(family)
        .collect::<Result<_, _>>()?;
    for (n, rhs) in solved.iter().enumerate() {
        for s in -sig..=sig {
            let pq = s * nb + n as i64;
            if pq.unsigned_abs() as usize > q_off {
                continue;
            }
            for l in 0..m {
                out[l][(pq + q_off as i64) as usize] = rhs[idx(s, l)];
            }
        }
    }
    Ok(Forces {
        q_offset: q_off,
        forces: out,
    })
}

/// The sparsity pattern every family shares. Row (σ, l), at `(σ + Σ) M + l`, holds the diagonal
/// and (σ + j, k) for |j| ≤ J, |σ + j| ≤ Σ, k = 0..M (a σ = 0 row of family 0, the identity,
/// leaves its off-diagonal entries zero): one pattern, one symbolic factorisation, and each
/// family's values written in place.
struct FamilyPattern {
    pattern: SymbolicSparseColMat<usize>,
    /// The position in the values of each entry, row by row in the order above.
    slots: Vec<usize>,
    /// Where row r's entries start in `slots`.
    row_start: Vec<usize>,
}

impl FamilyPattern {
    fn new(sig: i64, jm: i64, m: usize) -> Result<Self, FourierError> {
        let dim = (2 * sig + 1) as usize * m;
        let idx = |s: i64, l: usize| ((s + sig) as usize) * m + l;
        let one = C64::new(1.0, 0.0);
        let mut entries: Vec<Triplet<usize, usize, C64>> = vec![];
        let mut row_start = vec![0; dim];
        for s in -sig..=sig {
            for l in 0..m {
                let row = idx(s, l);
                row_start[row] = entries.len();
                entries.push(Triplet::new(row, row, one));
                for j in (-jm..=jm).filter(|j| (s + j).abs() <= sig) {
                    entries.extend((0..m).map(|k| Triplet::new(row, idx(s + j, k), one)));
                }
            }
        }
        let pattern = SparseColMat::<usize, C64>::try_new_from_triplets(dim, dim, &entries)
            .map_err(|_| FourierError::Singular(0))?
            .symbolic()
            .to_owned()
            .map_err(|_| FourierError::Singular(0))?;
        let slot = |row: usize, col: usize| -> usize {
            let (lo, hi) = (pattern.col_ptr()[col], pattern.col_ptr()[col + 1]);
            lo + pattern.row_idx()[lo..hi]
                .binary_search(&row)
                .expect("every entry is in the pattern")
        };
        let slots = entries.iter().map(|t| slot(t.row, t.col)).collect();
        Ok(FamilyPattern {
            pattern,
            slots,
            row_start,
        })
    }
}

/// The symbolic LU of a family's pattern, supernodal: the σ-coupling fills a band of
/// `(2J + 1) M` columns, dense enough that blocked kernels beat the column-by-column
/// (simplicial) factorisation that faer's heuristic picks for it.
fn band_lu(
    pattern: SymbolicSparseColMatRef<'_, usize>,
) -> Result<SymbolicLu<usize>, faer::sparse::FaerError> {
    factorize_symbolic_lu(
        pattern,
        LuSymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        },
    )
}

/// The forces of a whole train from two solved groups (the paper's strategy for many
/// wheelsets): the lead group, the block behind it and the rest of the train. The k-th further
/// wheelset, at `x`, takes the forces of the block's (or, without a block, the lead's) wheelset
/// `i = k mod n` (n wheelsets in the block), shifted by `Δx = x − x_i`: the
/// roughness is periodic over `period = N L`, so its harmonic q, and with it the force at `Ω_q`,
/// gains the phase `e^{i2πqΔx/period}`. `lead` and `block` are (positions, forces per wheelset
/// over q = 0, 1, …); the rows come back in the order lead, block, rest.
pub fn train_forces(
    lead: (&[f64], &[Vec<C64>]),
    block: (&[f64], &[Vec<C64>]),
    rest: &[f64],
    period: f64,
) -> Result<Vec<Vec<C64>>, FourierError> {
    let (from_x, from_f) = if block.0.is_empty() { lead } else { block };
    if from_x.is_empty() && !rest.is_empty() {
        return Err(FourierError::NothingToRepeat(rest.len()));
    }
    let mut rows: Vec<Vec<C64>> = lead.1.iter().chain(block.1).cloned().collect();
    for (k, x) in rest.iter().enumerate() {
        let i = k % from_x.len();
        let dx = x - from_x[i];
        rows.push(
            from_f[i]
                .iter()
                .enumerate()
                .map(|(q, f)| f * C64::from_polar(1.0, 2.0 * PI * q as f64 * dx / period))
                .collect(),
        );
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refined_comb_keeps_the_stored_coefficients_and_interpolates_cubics_exactly() {
        // Two x', J = 1: every series a complex cubic in q; refined four times, the stored
        // frequencies are unchanged and the ones between equal the cubic.
        let (nx, nj, q_max) = (2, 3, 9);
        let cubic = |q: f64, e: usize| {
            let a = e as f64;
            C64::new(
                1.0 + a * q - 0.3 * q * q + 0.01 * a * q * q * q,
                a - 0.5 * q * q,
            )
        };
        let mut data = vec![];
        for q in 0..=q_max {
            for e in 0..nx * nj {
                data.push(cubic(q as f64, e));
            }
        }
        let t = TrackCoefficients {
            bay_length_m: 0.65,
            x_primes_m: vec![0.0, 2.5],
            j_max: 1,
            data,
        };
        let r = t.refine(4);
        assert_eq!(r.q_max(), 4 * q_max);
        for qf in 0..=4 * q_max {
            for k in 0..nx {
                for j in -1..=1 {
                    let e = k * nj + (j + 1) as usize;
                    let want = cubic(qf as f64 / 4.0, e);
                    let got = r.get(qf as i64, k, j);
                    assert!(
                        (got - want).norm() < 1e-12 * want.norm().max(1.0),
                        "{qf} {e}"
                    );
                    if qf % 4 == 0 {
                        assert_eq!(got, t.get(qf as i64 / 4, k, j));
                    }
                }
            }
        }
        assert_eq!(t.refine(1).data, t.data);
    }

    #[test]
    fn a_train_repeats_its_groups_with_the_roughness_phase() {
        let period = 4.0;
        let f = |a: f64| vec![C64::new(a, 0.0), C64::new(0.0, a), C64::new(a, a)];
        let (lf, bf) = ([f(1.0), f(2.0)], [f(3.0), f(4.0)]);
        let lead = ([1.0, -1.0].as_slice(), lf.as_slice());
        let block = ([-3.0, -5.0].as_slice(), bf.as_slice());
        // A whole period behind the block's wheelsets: their forces; half a period: (−1)^q.
        let rest = [-3.0 - period, -5.0 - period, -3.0 - 0.5 * period];
        let rows = train_forces(lead, block, &rest, period).unwrap();
        assert_eq!(rows.len(), 7);
        assert_eq!(rows[..4], [f(1.0), f(2.0), f(3.0), f(4.0)]);
        fn close(a: &[C64], b: &[C64], sign: impl Fn(usize) -> f64) -> bool {
            a.iter()
                .zip(b)
                .enumerate()
                .all(|(q, (x, y))| (x - sign(q) * y).norm() < 1e-14)
        }
        assert!(close(&rows[4], &f(3.0), |_| 1.0));
        assert!(close(&rows[5], &f(4.0), |_| 1.0));
        let alternating = |q: usize| if q.is_multiple_of(2) { 1.0 } else { -1.0 };
        assert!(close(&rows[6], &f(3.0), alternating));
        // Without a block the lead is repeated; with neither, further wheelsets are an error.
        let rows = train_forces(lead, (&[], &[]), &[1.0 - period], period).unwrap();
        assert!(close(&rows[2], &f(1.0), |_| 1.0));
        assert!(train_forces((&[], &[]), (&[], &[]), &[0.0], period).is_err());
    }
}
