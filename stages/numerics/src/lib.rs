//! Numerical kernels shared by the rnpipe stages.
//!
//! Each module is small, documented with the formula it implements and unit-tested against a
//! closed form:
//! - [`quadrature`]: Gauss–Legendre rules and adaptive Gauss–Kronrod (7/15) integration of
//!   complex vector-valued integrands over finite panels.
//! - [`bessel_j`]: `J_0(x) .. J_N(x)` of real argument in one backward recurrence (the
//!   far-field ring integrals of the axisymmetric BEM).
//! - [`bessel_k`]: `K₀(z)`, `K₁(z)` in the right half plane (Temme's series and continued
//!   fraction), the 2.5D acoustic kernels.
//! - [`hankel_factor`]: `K₀(iy)`, `K₁(iy)` for y ≥ 2 as `e^{−iy}` times a tabulated smooth factor
//!   (the radiating branch of those kernels).
//! - [`legendre`]: orthonormal Legendre polynomials with first and second derivatives, the Ritz
//!   basis of the slab plate model.
//! - [`oscillatory`]: `∫ f(β) e^{iβx} dβ` for many x by a Filon-type rule on the Kronrod nodes,
//!   adaptive on f alone (spherical-Bessel moments of the Legendre basis).
//! - [`polyroots`]: roots of complex polynomials (Aberth–Ehrlich iteration with Newton polishing).
//! - [`small_lu`]: LU with partial pivoting of small dense complex matrices (the seat systems
//!   of the periodic track), solved for many right-hand sides.
//! - [`bands`]: IEC 61260-1 one-third-octave bands.
//! - [`sampling`]: a smooth function on a uniform grid, evaluated only where sixth-order
//!   Lagrange interpolation would miss a tolerance.

// Index loops mirror the equations (sums over i, j, k); iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

pub mod bands;
pub mod bessel_j;
pub mod bessel_k;
pub mod grid;
pub mod hankel_factor;
pub mod legendre;
pub mod oscillatory;
pub mod polyroots;
pub mod quadrature;
pub mod sampling;
pub mod small_lu;

pub use num_complex::Complex64 as C64;
