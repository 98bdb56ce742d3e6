//! The pass-by's results as typed tables, and the levels they give (Eqs. 29–31).
//!
//! - [`BandEnergies`]: `∫ p² dt` (Pa² s) per pass-by set, loading, receiver, [`Source`] and
//!   1/3-octave band, the sum of Eq. 29's terms over a band;
//! - [`StaticShares`]: the part of the track's energies that the static line (k = 0) carries;
//! - [`BandHistories`]: the mean square p²(t) (Pa²) per set, source, band and time step.
//!
//! Each is stored row-major in the order its name lists (the last index fastest), which is the
//! order of the artifact arrays that hold them. The levels (Eqs. 30–31): the two loadings
//! (symmetric, antisymmetric) and the wheel against the track add in energy; the rail and the
//! slab radiate coherently, so the track's energy is its own [`Source::Track`] entry, not the
//! sum of theirs.

use crate::levels::{leq_db, sum_db};
use crate::weighting::a_weighting_db;

/// A source of the tables, in their order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// The wheels (both wheels of every wheelset, with the ground image).
    Wheel,
    /// The rails alone.
    Rail,
    /// The slab alone.
    Slab,
    /// Rail and slab together (coherently).
    Track,
}

impl Source {
    /// Every source, in the tables' order.
    pub const ALL: [Source; 4] = [Source::Wheel, Source::Rail, Source::Slab, Source::Track];
    /// The track's three entries, in the tables' order.
    pub const TRACK: [Source; 3] = [Source::Rail, Source::Slab, Source::Track];

    /// Position in [`Source::ALL`].
    pub const fn index(self) -> usize {
        self as usize
    }
}

/// A table's values do not fit its dimensions.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{table}: {got} values for dimensions {dims:?}")]
pub struct ShapeError {
    /// Which table.
    pub table: &'static str,
    /// Its dimensions.
    pub dims: Vec<usize>,
    /// The number of values given.
    pub got: usize,
}

fn checked(table: &'static str, dims: &[usize], values: Vec<f64>) -> Result<Vec<f64>, ShapeError> {
    if values.len() == dims.iter().product::<usize>() {
        Ok(values)
    } else {
        Err(ShapeError {
            table,
            dims: dims.to_vec(),
            got: values.len(),
        })
    }
}

/// Pass-by sets of the tables: 0 the whole train, 1 the four-wheelset group.
pub const SETS: usize = 2;
/// Loadings: 0 symmetric, 1 antisymmetric.
pub const LOADINGS: usize = 2;

/// Band energies `∫ p² dt` (Pa² s), `[set][loading][receiver][source][band]`.
#[derive(Clone, Debug, PartialEq)]
pub struct BandEnergies {
    receivers: usize,
    bands: usize,
    values: Vec<f64>,
}

/// The A-weighted band levels L_Aeq,T and their overall levels of one receiver and set
/// (dB(A)), for total, wheel, rail and slab.
#[derive(Clone, Debug, PartialEq)]
pub struct BandLevels {
    /// `[total, wheel, rail, slab][band]`.
    pub bands_dba: [Vec<f64>; 4],
    /// Overall levels: total, wheel, rail, slab.
    pub overall_dba: [f64; 4],
}

impl BandEnergies {
    /// All zero.
    pub fn zeros(receivers: usize, bands: usize) -> Self {
        BandEnergies {
            receivers,
            bands,
            values: vec![0.0; SETS * LOADINGS * receivers * 4 * bands],
        }
    }

    /// From values in the table's order.
    pub fn from_values(
        receivers: usize,
        bands: usize,
        values: Vec<f64>,
    ) -> Result<Self, ShapeError> {
        let dims = [SETS, LOADINGS, receivers, 4, bands];
        Ok(BandEnergies {
            receivers,
            bands,
            values: checked("band energies", &dims, values)?,
        })
    }

    /// `[set, loading, receiver, source, band]`.
    pub fn dims(&self) -> [usize; 5] {
        [SETS, LOADINGS, self.receivers, 4, self.bands]
    }

    /// The values in the table's order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    fn offset(
        &self,
        set: usize,
        loading: usize,
        receiver: usize,
        source: Source,
        band: usize,
    ) -> usize {
        debug_assert!(
            set < SETS && loading < LOADINGS && receiver < self.receivers && band < self.bands
        );
        (((set * LOADINGS + loading) * self.receivers + receiver) * 4 + source.index()) * self.bands
            + band
    }

    /// One energy.
    pub fn get(
        &self,
        set: usize,
        loading: usize,
        receiver: usize,
        source: Source,
        band: usize,
    ) -> f64 {
        self.values[self.offset(set, loading, receiver, source, band)]
    }

    /// Adds `e` to one energy.
    pub fn add(
        &mut self,
        set: usize,
        loading: usize,
        receiver: usize,
        source: Source,
        band: usize,
        e: f64,
    ) {
        let i = self.offset(set, loading, receiver, source, band);
        self.values[i] += e;
    }

    /// Both loadings' energy (they add: Eq. 30).
    pub fn both_loadings(&self, set: usize, receiver: usize, source: Source, band: usize) -> f64 {
        self.get(set, 0, receiver, source, band) + self.get(set, 1, receiver, source, band)
    }

    /// Whether every energy is finite.
    pub fn is_finite(&self) -> bool {
        self.values.iter().all(|e| e.is_finite())
    }

    /// Eqs. 30–31 at one receiver for set `set`: each source's band level L_Aeq,T over the
    /// passing time `t` (s), A-weighted at the bands' exact centres `exact_hz`; the total is
    /// the wheel and the track in energy; the overall levels are the bands' energetic sums.
    pub fn levels(&self, set: usize, receiver: usize, exact_hz: &[f64], t: f64) -> BandLevels {
        let band = |q: Source| -> Vec<f64> {
            (0..self.bands)
                .map(|b| {
                    let en = self.both_loadings(set, receiver, q, b);
                    leq_db(en.max(1e-300), t) + a_weighting_db(exact_hz[b])
                })
                .collect()
        };
        let [wheel, rail, slab, track] = Source::ALL.map(band);
        let total: Vec<f64> = wheel
            .iter()
            .zip(&track)
            .map(|(w, t)| sum_db(&[*w, *t]))
            .collect();
        let bands_dba = [total, wheel, rail, slab];
        let overall_dba = [0, 1, 2, 3].map(|q| sum_db(&bands_dba[q]));
        BandLevels {
            bands_dba,
            overall_dba,
        }
    }
}

/// The static line's share of the track's energies (Pa² s), `[set][receiver][rail, slab,
/// track][band]`: symmetric loading only (a static load has no antisymmetric part).
#[derive(Clone, Debug, PartialEq)]
pub struct StaticShares {
    receivers: usize,
    bands: usize,
    values: Vec<f64>,
}

impl StaticShares {
    /// All zero.
    pub fn zeros(receivers: usize, bands: usize) -> Self {
        StaticShares {
            receivers,
            bands,
            values: vec![0.0; SETS * receivers * 3 * bands],
        }
    }

    /// From values in the table's order.
    pub fn from_values(
        receivers: usize,
        bands: usize,
        values: Vec<f64>,
    ) -> Result<Self, ShapeError> {
        let dims = [SETS, receivers, 3, bands];
        Ok(StaticShares {
            receivers,
            bands,
            values: checked("static shares", &dims, values)?,
        })
    }

    /// `[set, receiver, part, band]`.
    pub fn dims(&self) -> [usize; 4] {
        [SETS, self.receivers, 3, self.bands]
    }

    /// The values in the table's order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    fn offset(&self, set: usize, receiver: usize, part: Source, band: usize) -> usize {
        let q = part
            .index()
            .checked_sub(1)
            .expect("the static line is the track's: rail, slab or track");
        ((set * self.receivers + receiver) * 3 + q) * self.bands + band
    }

    /// One share.
    pub fn get(&self, set: usize, receiver: usize, part: Source, band: usize) -> f64 {
        self.values[self.offset(set, receiver, part, band)]
    }

    /// Sets one share.
    pub fn set(&mut self, set: usize, receiver: usize, part: Source, band: usize, e: f64) {
        let i = self.offset(set, receiver, part, band);
        self.values[i] = e;
    }
}

/// Mean squares p²(t) (Pa²) of one receiver, `[set][source][band][time]`.
#[derive(Clone, Debug, PartialEq)]
pub struct BandHistories {
    bands: usize,
    times: usize,
    values: Vec<f64>,
}

impl BandHistories {
    /// All zero.
    pub fn zeros(bands: usize, times: usize) -> Self {
        BandHistories {
            bands,
            times,
            values: vec![0.0; SETS * 4 * bands * times],
        }
    }

    /// From values in the table's order.
    pub fn from_values(bands: usize, times: usize, values: Vec<f64>) -> Result<Self, ShapeError> {
        let dims = [SETS, 4, bands, times];
        Ok(BandHistories {
            bands,
            times,
            values: checked("band histories", &dims, values)?,
        })
    }

    /// `[set, source, band, time]`.
    pub fn dims(&self) -> [usize; 4] {
        [SETS, 4, self.bands, self.times]
    }

    /// The values in the table's order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    fn range(&self, set: usize, source: Source, band: usize) -> std::ops::Range<usize> {
        let start = ((set * 4 + source.index()) * self.bands + band) * self.times;
        start..start + self.times
    }

    /// One band's history.
    pub fn band(&self, set: usize, source: Source, band: usize) -> &[f64] {
        &self.values[self.range(set, source, band)]
    }

    /// One band's history, to fill.
    pub fn band_mut(&mut self, set: usize, source: Source, band: usize) -> &mut [f64] {
        let r = self.range(set, source, band);
        &mut self.values[r]
    }

    /// Whether every value is a finite mean square (finite and not negative).
    pub fn is_mean_square(&self) -> bool {
        self.values.iter().all(|v| v.is_finite() && *v >= 0.0)
    }

    /// Σ_b w_b p²_b(t) of one source: the bands weighted (by the A weighting's power ratios).
    pub fn weighted(&self, set: usize, source: Source, weights: &[f64]) -> Vec<f64> {
        let mut v = vec![0.0; self.times];
        for (b, w) in weights.iter().enumerate() {
            for (o, x) in v.iter_mut().zip(self.band(set, source, b)) {
                *o += w * x;
            }
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eqs. 30–31: the loadings add in energy, the wheel adds to the track (rail and slab
    /// coherently) in energy, A-weighting per band, L_eq over the set's time.
    #[test]
    fn loadings_and_sources_add_in_energy() {
        let mut e = BandEnergies::zeros(1, 2);
        for s in 0..2 {
            e.add(s, 0, 0, Source::Wheel, 0, 4e-8); // 1 kHz
            e.add(s, 1, 0, Source::Wheel, 0, 4e-8); // antisymmetric, equal: +3 dB
            e.add(s, 0, 0, Source::Rail, 0, 8e-8);
            e.add(s, 0, 0, Source::Track, 0, 8e-8); // track = rail (no slab)
            e.add(s, 0, 0, Source::Wheel, 1, 1e-9); // 100 Hz
            e.add(s, 0, 0, Source::Track, 1, 1e-9);
        }
        let exact = [1000.0, 100.0];
        let t = 0.1;
        let l = e.levels(1, 0, &exact, t);
        let wheel = 10.0 * (8e-8 / (t * 4e-10)).log10();
        assert!((l.bands_dba[1][0] - wheel).abs() < 1e-9);
        // Track 8e-8 and wheel 8e-8: the total is 3.01 dB above either.
        assert!((l.bands_dba[0][0] - wheel - 10.0 * 2f64.log10()).abs() < 1e-9);
        // 100 Hz band: A-weighting −19.1 dB (IEC 61672-1 Table 3).
        let a100 = l.bands_dba[1][1] - 10.0 * (1e-9 / (t * 4e-10)).log10();
        assert!((a100 + 19.1).abs() < 0.05, "{a100}");
        // The same energy over 2 s: 13.01 dB lower.
        let lt = e.levels(0, 0, &exact, 2.0);
        assert!((l.overall_dba[0] - lt.overall_dba[0] - 10.0 * 20f64.log10()).abs() < 1e-9);
    }

    /// The tables are laid out in the order their names list, the last index fastest: the
    /// order of the artifact arrays `energy_pa2s`, `static_line_pa2s` and `mean_square_pa2`.
    #[test]
    fn layouts_are_row_major_in_the_named_order() {
        let n = 2 * 2 * 3 * 4 * 5;
        let e = BandEnergies::from_values(3, 5, (0..n).map(f64::from).collect()).unwrap();
        let (set, loading, r, q, b): (u32, u32, u32, u32, u32) = (1, 1, 2, 2, 4);
        assert_eq!(
            e.get(
                set as usize,
                loading as usize,
                r as usize,
                Source::Slab,
                b as usize
            ),
            f64::from((((set * 2 + loading) * 3 + r) * 4 + q) * 5 + b)
        );
        let s =
            StaticShares::from_values(3, 5, (0..2 * 3 * 3 * 5).map(f64::from).collect()).unwrap();
        assert_eq!(
            s.get(1, 2, Source::Track, 3),
            f64::from(((3 + 2) * 3 + 2) * 5 + 3)
        );
        let h =
            BandHistories::from_values(5, 7, (0..2 * 4 * 5 * 7).map(f64::from).collect()).unwrap();
        assert_eq!(
            h.band(1, Source::Rail, 2)[6],
            f64::from(((4 + 1) * 5 + 2) * 7 + 6)
        );
        assert_eq!(
            h.weighted(0, Source::Wheel, &[1.0, 0.0, 0.0, 0.0, 2.0])[0],
            2.0 * 28.0
        );
    }

    #[test]
    fn a_table_of_the_wrong_size_is_refused() {
        let err = BandEnergies::from_values(1, 3, vec![0.0; 47]).unwrap_err();
        assert_eq!(err.got, 47);
        assert_eq!(err.dims, vec![2, 2, 1, 4, 3]);
        assert!(StaticShares::from_values(1, 3, vec![0.0; 17]).is_err());
        assert!(BandHistories::from_values(3, 2, vec![0.0; 49]).is_err());
    }

    #[test]
    #[should_panic(expected = "the static line is the track's")]
    fn the_static_line_has_no_wheel_share() {
        StaticShares::zeros(1, 1).get(0, 0, Source::Wheel, 0);
    }
}
