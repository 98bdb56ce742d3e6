//! `rnpipe export cnossos`: the study's track and vehicle as CNOSSOS-EU rolling-noise sources
//! (Directive (EU) 2015/996, Annex II, Section 2.3.2, as amended by (EU) 2021/1226), per study
//! speed and 1/3-octave band, with the check that the directive's formula gives the study's
//! sound powers back ([`rnpipe_noise::cnossos`] has the definitions).
//!
//! - The track's power `L_W,TR` is `track.power@v` (both rails and the slab, the dynamic
//!   harmonics and the static load's line), the vehicle's `L_W,VEH` the wheels' power of
//!   `wheel.power@v` times the force combs of `forces@v` (both wheels of every wheelset, the
//!   harmonics into bands by their hat functions as the track's pass-by integrals take them);
//!   both per vehicle of `train.axles_per_vehicle` axles, from the whole train.
//! - `L_R,TOT` is the total effective roughness that drove them: the contact-filtered
//!   harmonics of `forces@v` in the band, the same way; `L_H = L_W − L_R,TOT − 10 lg N_a`, and
//!   `recombined_*_db` is the directive's formula `L_R,TOT + L_H + 10 lg N_a` again.
//! - `L_R,spectrum` is what a mapping tool computes from the spectra: the study's combined
//!   roughness spectrum and contact filter read at `λ = v/f_i` (linear in lg λ between their
//!   bands); `spectrum_error_db = L_R,spectrum − L_R,TOT` is what that route adds to both
//!   sources' levels (the comb's sampling of the spectrum in the band).
//! - The means of L_H over the study speeds are the speed-independent transfer functions a map
//!   takes; `mean_*_error_db` is what they miss at each speed.

use crate::runner::Graph;
use crate::store::{Artifact, Store};
use crate::study::ids::PerSpeed;
use crate::study::loaded::LoadedStudy;
use crate::study::noise::nodes::{combs, WheelPower};
use crate::study::table::{artifact, st, ExportError, ExportOptions, Table};
use rnpipe_interaction::roughness::BandSpectrum;
use rnpipe_noise::cnossos::{
    band_sum, level_db, recombine_db, transfer_db, POWER_REFERENCE_W, ROUGHNESS_REFERENCE_M2,
};
use rnpipe_numerics::bands::{bands_between, Band};

/// The columns of `cnossos`, in order.
pub const COLUMNS: [&str; 17] = [
    "speed_kmh",
    "band_hz",
    "wavelength_m",
    "l_r_tot_db",
    "l_r_spectrum_db",
    "l_w_tr_db",
    "l_w_veh_db",
    "l_h_tr_db",
    "l_h_veh_db",
    "l_h_tr_mean_db",
    "l_h_veh_mean_db",
    "recombined_tr_db",
    "recombined_veh_db",
    "spectrum_error_db",
    "mean_tr_error_db",
    "mean_veh_error_db",
    "track_static_share",
];

/// One speed's terms per band.
struct SpeedTerms {
    speed_kmh: f64,
    wavelength_m: Vec<f64>,
    l_r_tot: Vec<f64>,
    l_r_spectrum: Vec<f64>,
    l_w: [Vec<f64>; 2],
    l_h: [Vec<f64>; 2],
    static_share: Vec<f64>,
}

fn f64s(a: &Artifact, name: &str) -> Result<(Vec<usize>, Vec<f64>), ExportError> {
    a.payload.f64s(name).map_err(st)
}

/// The roughness of `forces@v`: the contact-filtered harmonics' mean squares `2|z_q|²` (index
/// q, m²) with their spacing (Hz) at speed c, and the directive's `L_R,TOT(λ)` (dB re 1 µm).
struct Roughness {
    f0: f64,
    mean_squares: Vec<f64>,
    spectrum: BandSpectrum,
    filter: BandSpectrum,
}

impl Roughness {
    fn read(forces: &Artifact, c: f64) -> Result<Roughness, ExportError> {
        let (_, wl) = f64s(forces, "roughness_wavelength_m")?;
        let (_, z) = f64s(forces, "roughness_filtered_m")?;
        let (_, band_wl) = f64s(forces, "roughness_band_wavelength_m")?;
        let (_, band_db) = f64s(forces, "roughness_band_db")?;
        let (_, filter_db) = f64s(forces, "contact_filter_db")?;
        let period = *wl
            .first()
            .ok_or_else(|| st("forces@v: no roughness harmonics"))?;
        let mut mean_squares = vec![0.0];
        mean_squares.extend(z.iter().map(|a| 2.0 * a * a));
        Ok(Roughness {
            f0: c / period,
            mean_squares,
            spectrum: BandSpectrum {
                wavelengths_m: band_wl.clone(),
                levels_db: band_db,
            },
            filter: BandSpectrum {
                wavelengths_m: band_wl,
                levels_db: filter_db,
            },
        })
    }

    /// The directive's `L_R,TOT` at λ from the spectra: the combined spectrum minus the
    /// contact filter's attenuation.
    fn spectrum_db(&self, lambda: f64) -> f64 {
        self.spectrum.level_db(lambda) - self.filter.level_db(lambda)
    }
}

/// The terms of one speed.
fn speed_terms(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    kmh: f64,
    bands: &[Band],
) -> Result<SpeedTerms, ExportError> {
    let c = kmh / 3.6;
    let n_a = study.config.train.axles_per_vehicle as f64;
    let power = artifact(graph, store, &PerSpeed::TrackPower.at(kmh))?;
    let forces = artifact(graph, store, &PerSpeed::Forces.at(kmh))?;
    let wheel =
        WheelPower::read(&artifact(graph, store, &PerSpeed::WheelPower.at(kmh))?).map_err(st)?;
    let nb = bands.len();
    let (shape, w_tr) = f64s(&power, "power_w")?;
    let (_, w_static) = f64s(&power, "static_power_w")?;
    let (_, wheelsets) = f64s(&power, "wheelsets")?;
    if shape != [2, 2, 3, nb] {
        return Err(st(format!("track.power@v: power_w of shape {shape:?}")));
    }
    let (f0, comb, _) = combs(&forces).map_err(st)?;
    let rough = Roughness::read(&forces, c)?;
    if (rough.f0 / f0 - 1.0).abs() > 1e-9 {
        return Err(st(format!(
            "forces@v: roughness harmonics every {} Hz, forces every {f0} Hz",
            rough.f0
        )));
    }
    // Whole train → one vehicle of N_a axles.
    let per_vehicle = n_a / wheelsets[0];
    // The wheels' power of harmonic k: both wheels, both loadings, S_k W(k f₀).
    let kmax = comb[0][0].power.len().max(comb[0][1].power.len());
    let wheel_k: Vec<f64> = (0..kmax)
        .map(|k| {
            let f = k as f64 * f0;
            (0..2)
                .map(|li| {
                    let s = comb[0][li].power.get(k).copied().unwrap_or(0.0);
                    2.0 * s * wheel.at(li, f)
                })
                .sum()
        })
        .collect();
    let at = |part: usize, li: usize, b: usize| w_tr[((li * 3) + part) * nb + b];
    let mut t = SpeedTerms {
        speed_kmh: kmh,
        wavelength_m: vec![],
        l_r_tot: vec![],
        l_r_spectrum: vec![],
        l_w: [vec![], vec![]],
        l_h: [vec![], vec![]],
        static_share: vec![],
    };
    for (b, band) in bands.iter().enumerate() {
        let lambda = c / band.exact_hz;
        let track = at(2, 0, b) + at(2, 1, b);
        let vehicle = band_sum(&wheel_k, f0, band);
        let l_r_tot = level_db(
            band_sum(&rough.mean_squares, f0, band),
            ROUGHNESS_REFERENCE_M2,
        );
        t.wavelength_m.push(lambda);
        t.l_r_tot.push(l_r_tot);
        t.l_r_spectrum.push(rough.spectrum_db(lambda));
        for (s, w) in [track, vehicle].into_iter().enumerate() {
            let l_w = level_db(w * per_vehicle, POWER_REFERENCE_W);
            t.l_w[s].push(l_w);
            t.l_h[s].push(transfer_db(l_w, l_r_tot, n_a));
        }
        t.static_share.push(w_static[2 * nb + b] / track);
    }
    Ok(t)
}

/// `cnossos`: per study speed and band, the columns of [`COLUMNS`].
pub(crate) fn cnossos_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    _name: &str,
    _opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let c = &study.config;
    let n_a = c.train.axles_per_vehicle as f64;
    let bands = bands_between(c.study.frequency_min_hz, c.study.frequency_max_hz);
    let terms: Vec<SpeedTerms> = c
        .study
        .speeds_kmh
        .iter()
        .map(|v| speed_terms(study, graph, store, *v, &bands))
        .collect::<Result<_, _>>()?;
    let n = terms.len() as f64;
    let mean = |s: usize, b: usize| terms.iter().map(|t| t.l_h[s][b]).sum::<f64>() / n;
    let mut rows = vec![];
    for t in &terms {
        for (b, band) in bands.iter().enumerate() {
            let means = [mean(0, b), mean(1, b)];
            let recombined = [0, 1].map(|s| recombine_db(t.l_r_tot[b], t.l_h[s][b], n_a));
            let mean_error =
                [0, 1].map(|s| recombine_db(t.l_r_tot[b], means[s], n_a) - t.l_w[s][b]);
            let row = vec![
                t.speed_kmh,
                band.nominal_hz,
                t.wavelength_m[b],
                t.l_r_tot[b],
                t.l_r_spectrum[b],
                t.l_w[0][b],
                t.l_w[1][b],
                t.l_h[0][b],
                t.l_h[1][b],
                means[0],
                means[1],
                recombined[0],
                recombined[1],
                t.l_r_spectrum[b] - t.l_r_tot[b],
                mean_error[0],
                mean_error[1],
                t.static_share[b],
            ];
            if let Some(i) = row.iter().position(|x| !x.is_finite()) {
                return Err(st(format!(
                    "cnossos: {} is {} at {} km/h, {} Hz (a band with no power or roughness)",
                    COLUMNS[i], row[i], t.speed_kmh, band.nominal_hz
                )));
            }
            rows.push(row);
        }
    }
    Ok(Table {
        columns: COLUMNS.iter().map(|s| s.to_string()).collect(),
        rows,
        labels: Default::default(),
    })
}
