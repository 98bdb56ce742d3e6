//! Stage 1 of rnpipe: vibration of a rotating, free wheelset under harmonic forces fixed in space
//! at the wheel/rail contact points (paper Section II.A, III.A–B).
//!
//! Modules, in the order of the physics:
//! - [`element`], [`shape`], [`mesh`]: quadratic elements, their shape functions, meshes of the
//!   half cross-section and their multi-block generation;
//! - [`geometry`]: the default high-speed wheelset, described by dimensions;
//! - [`gmsh`]: import (and export) of a user's cross-section in Gmsh `.msh` v4 ASCII;
//! - [`axisym`]: axisymmetric elements per circumferential order, with the rotation terms;
//! - [`eigen`]: shift-invert Lanczos for the non-rotating modes of each order;
//! - [`model`]: the modally reduced rotating wheelset, receptances in the contact-fixed frame,
//!   rotating-frame natural frequencies, surface normal velocity per order;
//! - [`spinning`]: the same receptances at one spin from each order's eigenvectors, for many
//!   frequencies at once;
//! - [`branches`]: each mode's rotating-frame frequency followed in spin (the Campbell branches);
//! - [`closed_form`]: independent solutions used by the tests (Kirchhoff annular plate,
//!   free-free Timoshenko beam, Bryan's ring factor).
//!
//! Everything here is pure: plain functions on typed inputs, no I/O (the Gmsh reader parses a
//! string).

#![allow(clippy::needless_range_loop)]

pub mod axisym;
pub mod branches;
pub mod closed_form;
pub mod eigen;
pub mod element;
pub mod geometry;
pub mod gmsh;
pub mod mesh;
pub mod model;
pub mod shape;
pub mod spinning;
