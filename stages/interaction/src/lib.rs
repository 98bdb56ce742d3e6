//! Stage 3 of rnpipe: wheel/rail forces by the Fourier-series method (paper Section II.C and
//! III.D; derivation in `shared/notes/track-periodic.md`).
//!
//! - [`hertz`]: the Hertzian contact of wheel and rail, its linearisation (Eq. 9) and the
//!   contact-patch half-length;
//! - [`roughness`]: 1/3-octave wavelength spectra, the default synthesis, the contact filter
//!   (Eq. 32) and the periodic narrow-band roughness `z_q` with seeded random phases;
//! - [`roughness_classes`]: published spectra by name (the ISO 3095:2013 limit, the CNOSSOS-EU
//!   rail and wheel classes) and their combination with the synthesis' long-wave part;
//! - [`fourier_series`]: the linear systems of the Fourier-series method for one or several
//!   wheelsets interacting through the rail, with parametric excitation.
//!
//! Pure: plain functions on typed inputs, no I/O.

#![allow(clippy::needless_range_loop)]

pub mod fourier_series;
pub mod hertz;
pub mod roughness;
pub mod roughness_classes;
