//! Stage 2 of rnpipe: vertical dynamics of the infinitely long periodic slab track under moving
//! harmonic loads (paper Section II.B, Eqs. 1–8; derivation in `shared/notes/track-periodic.md`).
//!
//! Modules, in the order of the physics:
//! - [`timoshenko`]: the free rail, its dynamic stiffness and Green's function;
//! - [`slab_modes`]: free-plate modes of a slab by Rayleigh–Ritz, on the CA layer;
//! - [`periodic`]: the Floquet problem per (β, ω) with discrete fasteners and the lattice sum;
//! - [`moving`]: receptances under moving (and stationary) harmonic loads, Eqs. 1–3;
//! - [`folded`]: those of a whole load-frequency grid, the β integrals folded onto one zone;
//! - [`sampled`]: the grid integrated only where interpolation in Ω would not do;
//! - [`spectra`]: rail and slab velocity spectra as travelling waves (Eqs. 8, 25, 28);
//! - [`decay`]: track decay rates the EN 15461 way;
//! - [`validation`]: independent solutions used by the tests (closed-form beam on an elastic
//!   foundation; a long finite row of fasteners).
//!
//! Everything here is pure: plain functions on typed inputs, no I/O.

// Index loops mirror the equations (sums over i, j, k); iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

pub mod decay;
pub mod folded;
pub mod moving;
pub mod periodic;
pub mod sampled;
pub mod slab_modes;
pub mod spectra;
pub mod timoshenko;
pub mod validation;

#[doc(hidden)]
pub mod fixtures;
