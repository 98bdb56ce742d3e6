//! Rolling-noise levels (stage 6, Section II.F; in progress): the acoustics that turn pressure
//! spectra at a receiver into the numbers the paper reports.
//!
//! - [`weighting`]: the A frequency weighting of IEC 61672-1;
//! - [`levels`]: band energies of a pressure spectrum, equivalent levels over the passing time
//!   (Parseval), incoherent sums (Eqs. 30–31), and the speed fit `L = a log10 V + b` (Table 2).

pub mod levels;
pub mod weighting;
