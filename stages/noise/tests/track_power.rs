//! The track's power under a moving load (`rnpipe_noise::track_power`) against the far field of
//! its waves summed directly: for each wave, the rails' and the slab's directivities at every
//! direction (no table, no split into blocks), `ωρ₀ (π/2) ∫ |a_j · D(θ; γ_j)|² dθ`, for the
//! slab track of Table 1 under both loadings.

use num_complex::Complex64 as C64;
use rnpipe_noise::track_field::Air;
use rnpipe_noise::track_power::power_batch;
use rnpipe_numerics::quadrature::gauss_legendre;
use rnpipe_radiation::rail::{RailLibrary, RailPair};
use rnpipe_radiation::rail_section::chn60_outline;
use rnpipe_radiation::track_power::{PowerGram, Strip};
use rnpipe_radiation::transfer::KappaGrid;
use rnpipe_track::fixtures::{table1_slab, table1_track};
use rnpipe_track::periodic::{Foundation, Loading, SeatModes};
use rnpipe_track::slab_modes::{free_plate_modes, RitzOrder};
use rnpipe_track::spectra::{velocity_harmonics_batch, SlabField, TrackSystem};
use std::f64::consts::PI;

const AIR: Air = Air {
    rho0: 1.21,
    c0: 343.0,
};

#[test]
fn track_power_is_the_far_field_of_its_waves() {
    let track = table1_track(Foundation::Slab);
    let s = table1_slab();
    let order = RitzOrder {
        along: 12,
        across: 4,
    };
    let modes = free_plate_modes(&s, order, 3.25);
    let seats = SeatModes::new(&track, &modes, s.ca_stiffness, s.ca_loss_factor, 0.0, 1e9);
    let (f, j_max) = (400.0, 6);
    let k0 = 2.0 * PI * f / AIR.c0;
    let rails = RailPair::new(&chn60_outline(0.008), 0.75, 0.03, true);
    let lib = RailLibrary::solve(rails, KappaGrid::new(0.25, k0 + 1.0, 1.0), || {});
    let strip = Strip {
        width: s.width,
        functions: order.across,
    };
    let gram = PowerGram::new(&lib, &strip, 0.05, k0 + 0.2);
    let betas = [-3.1, -0.4, 0.0, 1.7, 5.2];
    for loading in [Loading::Symmetric, Loading::Antisymmetric] {
        let sys = TrackSystem {
            track: &track,
            seats: Some(&seats),
            slab: Some(SlabField {
                modes: &modes,
                ca_stiffness: s.ca_stiffness,
                ca_loss_factor: s.ca_loss_factor,
                slab_loss_factor: 0.01,
                seat_shapes: None,
            }),
            loading,
        };
        let got = power_batch(&sys, f, &betas, j_max, &gram, AIR).unwrap();
        let omega = 2.0 * PI * f;
        let loads: Vec<f64> = betas.iter().map(|b| omega + b).collect();
        let waves = velocity_harmonics_batch(&sys, 1.0, &loads, f, j_max, &|_| true);
        let (x, w) = gauss_legendre(200);
        for ((h, beta), q) in waves.iter().zip(betas).zip(&got) {
            let mut direct = [0.0; 3];
            for (jj, mu) in h.rail.iter().enumerate() {
                let bj = beta - 2.0 * PI * (jj as f64 - j_max as f64) / track.bay_length;
                if bj.abs() >= k0 {
                    continue;
                }
                let gamma = (k0 * k0 - bj * bj).sqrt();
                let kappa = C64::new(0.0, gamma);
                let b = lib.boundary_at(kappa).unwrap();
                let mut slab = vec![C64::new(0.0, 0.0); order.across];
                for (xi, wi) in x.iter().zip(&w) {
                    let theta = 0.5 * PI * (xi + 1.0);
                    let d = lib.rails.far_field(kappa, &b, theta);
                    strip.far_field(gamma, theta, &mut slab);
                    let rail = mu * (d[0] + loading.sign() * d[1]);
                    let sl: C64 = h.slab[jj].iter().zip(&slab).map(|(l, d)| l * d).sum();
                    let weight = omega * AIR.rho0 * 0.5 * PI * 0.5 * PI * wi;
                    direct[0] += weight * rail.norm_sqr();
                    direct[1] += weight * sl.norm_sqr();
                    direct[2] += weight * (rail + sl).norm_sqr();
                }
            }
            for (name, g, d) in [
                ("rail", q.rail, direct[0]),
                ("slab", q.slab, direct[1]),
                ("track", q.track, direct[2]),
            ] {
                assert!(
                    (g / d - 1.0).abs() < 1e-3,
                    "{loading:?} β* {beta}: {name} {g:e} vs {d:e}"
                );
            }
            assert!(q.rail > 0.0 && q.slab > 0.0);
        }
    }
}
