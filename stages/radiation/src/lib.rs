//! Acoustic radiation kernels of rnpipe: track radiation (stage 5) and wheel radiation (stage 4).
//!
//! - [`bem_axisym`]: the BEM for bodies of revolution, one problem per circumferential order
//!   (the wheelset);
//! - [`wheel`]: the wheelset's acoustic surface and modal radiation matrices per order;
//! - [`modal_power`]: the power and velocity forms in the modal velocities;
//! - [`moving_source`]: the wheel as a moving monopole over the ground (Eqs. 11–19);
//! - [`bem2p5d`]: the 2.5D (wavenumber-domain) boundary element method for a body uniform along
//!   x, with the kernel `K₀(κr)/2π`, `κ = √(β² − k₀²)`, an optional rigid plane by image
//!   sources and CHIEF points against irregular frequencies;
//! - [`rayleigh`]: the slab sound transfer functions, Eq. 22;
//! - [`rail_section`]: the default 60 kg/m rail outline; [`gmsh_outline`]: a user's from Gmsh;
//! - [`rail`]: rail sound transfer functions of the two rails over the rigid slab;
//! - [`track_power`]: the track's radiated power per unit length per travelling wave, from
//!   the rails' and the slab's far fields;
//! - [`transfer`]: transfer functions tabulated over κ, the one parameter they depend on.

#![allow(clippy::needless_range_loop)]

pub mod bem2p5d;
pub mod bem_axisym;
pub mod gmsh_outline;
pub mod modal_power;
pub mod moving_source;
pub mod rail;
pub mod rail_section;
pub mod rayleigh;
pub mod track_power;
pub mod transfer;
pub mod wheel;
