//! Test fixtures: the track of Table 1.

use crate::periodic::{Foundation, SeatModes, Track};
use crate::slab_modes::free_plate_modes;
use crate::slab_modes::{RitzOrder, Slab};
use crate::timoshenko::Rail;

/// The rail of Table 1 with the default rail loss factor 0.02.
pub fn table1_rail() -> Rail {
    Rail {
        youngs_modulus: 2.1e11,
        poisson_ratio: 0.3,
        density: 7850.0,
        area: 7.69e-3,
        second_moment: 30.55e-6,
        shear_coefficient: 0.4,
        loss_factor: 0.02,
    }
}

/// The track of Table 1: 10 fasteners 0.65 m apart in a 6.5 m bay, the joint at x = 0 midway
/// between two fasteners.
pub fn table1_track(foundation: Foundation) -> Track {
    Track {
        rail: table1_rail(),
        pad_stiffness: 5.44e7,
        pad_loss_factor: 0.2,
        bay_length: 6.5,
        fasteners: (0..10).map(|s| 0.325 + 0.65 * s as f64).collect(),
        rail_y: [0.75, -0.75],
        foundation,
    }
}

/// The slab and CA layer of Table 1.
pub fn table1_slab() -> Slab {
    Slab {
        length: 6.45,
        width: 2.55,
        thickness: 0.2,
        youngs_modulus: 3.45e10,
        poisson_ratio: 0.2,
        density: 2500.0,
        loss_factor: 0.0,
        ca_stiffness: 6.67e9,
        ca_loss_factor: 0.1,
    }
}

/// A Ritz order that resolves the slab modes to a few kHz.
pub fn table1_ritz() -> RitzOrder {
    RitzOrder {
        along: 24,
        across: 12,
    }
}

/// The Table 1 slab's modes (Ritz 24 × 12, centred in the 6.5 m bay) at the seats of `track`,
/// dynamic up to `dynamic_max_hz`.
pub fn table1_seats(track: &Track, dynamic_max_hz: f64) -> SeatModes {
    let slab = table1_slab();
    let modes = free_plate_modes(&slab, table1_ritz(), 3.25);
    SeatModes::new(
        track,
        &modes,
        slab.ca_stiffness,
        slab.ca_loss_factor,
        slab.loss_factor,
        dynamic_max_hz,
    )
}
