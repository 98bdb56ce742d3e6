//! Rolling noise at ground-fixed receivers (stage 6, Section II.F): the track's pressure per
//! unit moving force, the pass-by spectrum from the force harmonics, and the numbers the paper
//! reports.
//!
//! - [`track_field`]: `H(β*, ω)` of Eqs. 27–28, speed-independent (rail and slab parts);
//! - [`track_power`]: the track's radiated power per unit moving force, the power counterpart
//!   of H (the source power of noise mapping);
//! - [`passby`]: Eqs. 29–31 band by band: the force comb, its density limit for the track, the
//!   exact comb of moving monopoles for the wheel, the static line;
//! - [`history`]: the pass-by time history by band (moving monopoles in the time domain, the
//!   track's moving pattern on stationary radiators) and the ISO 3095 quantities of a history;
//! - [`history_sources`]: what the history's kernels are fed with: the wheels' harmonics binned
//!   to the frequencies they are heard at, the track's moving pattern of each band;
//! - [`audio`]: the pass-by's pressure signal for listening: the wheels' combs as moving
//!   monopoles sample by sample, the track as band noise, both held to the history's levels;
//! - [`cnossos`]: CNOSSOS-EU's rolling-noise source terms (the transfer functions L_H per axle
//!   and unit roughness) from a study's powers and roughness;
//! - [`weighting`]: the A frequency weighting of IEC 61672-1;
//! - [`levels`]: band energies of a pressure spectrum, equivalent levels over the passing time
//!   (Parseval), incoherent sums (Eqs. 30–31), and the speed fit `L = a log10 V + b` (Table 2);
//! - [`tables`]: the pass-by's band energies, static shares and band histories as typed tables
//!   (set, loading, receiver, source, band, time), and their levels (Eqs. 30–31).

pub mod audio;
pub mod cnossos;
pub mod history;
pub mod history_sources;
pub mod levels;
pub mod passby;
pub mod tables;
pub mod track_field;
pub mod track_power;
pub mod weighting;
