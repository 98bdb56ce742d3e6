//! `rnpipe export cnossos` on the tiny grid at two speeds: the directive's formula
//! `L_R,TOT + L_H + 10 lg N_a` gives back the study's own sound powers per band within 0.1 dB,
//! those powers recomputed here from the nodes' raw arrays (`track.power@v`, `wheel.power@v`,
//! `forces@v`), and the speed means and their errors are what their definitions say; the power
//! table is the same built alone or in one batch with the receivers' tables.

use std::path::Path;
use std::process::Command;

mod common;
use common::{ok, scratch_store, TINY};

const SPEEDS: [f64; 2] = [250.0, 350.0];
const AXLES: f64 = 4.0;

fn run(store: &Path, args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_rnpipe"))
        .arg("--store")
        .arg(store)
        .args(TINY)
        .arg("--set=study.speeds_kmh=[250.0, 350.0]")
        .arg("--set=study.bays_per_roughness_period=[1, 1]")
        .args(args)
        .output()
        .expect("rnpipe runs");
    ok(&o)
}

/// A CSV export as (columns, rows).
fn table(csv: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = csv.lines();
    let cols = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (cols, rows)
}

/// A node's raw array: its values in row-major order.
fn array(store: &Path, node: &str, name: &str) -> Vec<f64> {
    let (cols, rows) = table(&run(store, &["export", node, "--array", name]));
    let v = cols.iter().position(|c| c == "value").unwrap();
    rows.iter().map(|r| r[v]).collect()
}

/// A complex raw array: (re, im) in row-major order.
fn complex_array(store: &Path, node: &str, name: &str) -> Vec<(f64, f64)> {
    let (cols, rows) = table(&run(store, &["export", node, "--array", name]));
    let re = cols.iter().position(|c| c == "re").unwrap();
    let im = cols.iter().position(|c| c == "im").unwrap();
    rows.iter().map(|r| (r[re], r[im])).collect()
}

/// What the study says the vehicle and the track radiate per band, and the roughness that drove
/// them, from the raw arrays: (L_W,TR, L_W,VEH, L_R,TOT) per band, dB.
fn study_levels(store: &Path, kmh: f64, bands: &[f64]) -> Vec<[f64; 3]> {
    use rnpipe_noise::cnossos::hat_share;
    let tag = format!("{kmh}kmh");
    let power = array(store, &format!("track.power@{tag}"), "power_w");
    let wheelsets = array(store, &format!("track.power@{tag}"), "wheelsets")[0];
    let nb = bands.len();
    let freqs = array(store, &format!("forces@{tag}"), "frequency_hz");
    let f0 = freqs[1];
    let forces = complex_array(store, &format!("forces@{tag}"), "forces_train");
    let nq = freqs.len();
    let z = array(store, &format!("forces@{tag}"), "roughness_filtered_m");
    let wheel_f = array(store, &format!("wheel.power@{tag}"), "frequency_hz");
    let wheel = array(store, &format!("wheel.power@{tag}"), "power_w");
    let per_vehicle = AXLES / wheelsets;
    let nw = wheelsets as usize;
    // S_k per loading: Σ over the train's wheelsets of |P_lk|².
    let comb = |li: usize, k: usize| -> f64 {
        (0..nw)
            .map(|w| {
                let (re, im) = forces[(li * nw + w) * nq + k];
                re * re + im * im
            })
            .sum()
    };
    bands
        .iter()
        .enumerate()
        .map(|(b, nominal)| {
            let band = rnpipe_numerics::bands::bands_between(10.0, 20000.0)
                .into_iter()
                .find(|x| x.nominal_hz == *nominal)
                .unwrap();
            let (lo, hi) = (band.lower_hz, band.upper_hz);
            let track: f64 = (0..2).map(|li| power[(li * 3 + 2) * nb + b]).sum();
            let mut vehicle = 0.0;
            for (i, f) in wheel_f.iter().enumerate() {
                let k = (f / f0).round() as usize;
                assert!((k as f64 * f0 - f).abs() < 1e-9 * f, "harmonic {f} Hz");
                let w = hat_share(k, f0, lo, hi);
                for li in 0..2 {
                    vehicle += 2.0 * comb(li, k) * wheel[li * wheel_f.len() + i] * w;
                }
            }
            let ms: f64 = z
                .iter()
                .enumerate()
                .map(|(q, a)| 2.0 * a * a * hat_share(q + 1, f0, lo, hi))
                .sum();
            let db = |x: f64| 10.0 * (x / 1e-12).log10();
            [db(track * per_vehicle), db(vehicle * per_vehicle), db(ms)]
        })
        .collect()
}

#[test]
fn cnossos_terms_recombine_to_the_study_powers() {
    let (_dir, store) = scratch_store();
    let mut build = vec!["build", "--no-plots"];
    let nodes: Vec<String> = SPEEDS
        .iter()
        .flat_map(|v| [format!("track.power@{v}kmh"), format!("wheel.power@{v}kmh")])
        .collect();
    for n in &nodes {
        build.extend(["--only", n.as_str()]);
    }
    run(&store, &build);
    let (cols, rows) = table(&run(&store, &["export", "cnossos"]));
    let c = |name: &str| cols.iter().position(|x| x == name).unwrap();
    let bands: Vec<f64> = rows
        .iter()
        .filter(|r| r[c("speed_kmh")] == SPEEDS[0])
        .map(|r| r[c("band_hz")])
        .collect();
    assert!(bands.len() >= 6, "{bands:?}");
    assert_eq!(rows.len(), SPEEDS.len() * bands.len());
    let mut worst: f64 = 0.0;
    for (si, v) in SPEEDS.iter().enumerate() {
        let study = study_levels(&store, *v, &bands);
        for (b, want) in study.iter().enumerate() {
            let r = &rows[si * bands.len() + b];
            assert_eq!((r[c("speed_kmh")], r[c("band_hz")]), (*v, bands[b]));
            for (s, name) in ["tr", "veh"].iter().enumerate() {
                let l_w = r[c(&format!("l_w_{name}_db"))];
                let l_h = r[c(&format!("l_h_{name}_db"))];
                // The directive's formula from the exported terms, against the powers
                // recomputed from the raw arrays.
                let formula = r[c("l_r_tot_db")] + l_h + 10.0 * AXLES.log10();
                let e = (formula - want[s]).abs();
                worst = worst.max(e);
                assert!(
                    e < 0.1,
                    "{v} km/h, {} Hz, {name}: {formula} vs {}",
                    bands[b],
                    want[s]
                );
                assert!((r[c(&format!("recombined_{name}_db"))] - formula).abs() < 1e-9);
                assert!((l_w - want[s]).abs() < 1e-6, "{name}: {l_w} vs {}", want[s]);
                // The mean over the speeds and what it misses at this speed.
                let mean: f64 = (0..SPEEDS.len())
                    .map(|sj| rows[sj * bands.len() + b][c(&format!("l_h_{name}_db"))])
                    .sum::<f64>()
                    / SPEEDS.len() as f64;
                assert!((r[c(&format!("l_h_{name}_mean_db"))] - mean).abs() < 1e-9);
                let miss = r[c(&format!("mean_{name}_error_db"))];
                assert!((miss - (mean - l_h)).abs() < 1e-9);
            }
            assert!((r[c("l_r_tot_db")] - want[2]).abs() < 1e-6);
            // λ = V/f at the band's exact centre, and the spectrum route's difference.
            let lambda = r[c("wavelength_m")] * bands[b] / (v / 3.6);
            assert!((lambda - 1.0).abs() < 0.03, "{lambda}");
            let d = r[c("spectrum_error_db")] - (r[c("l_r_spectrum_db")] - r[c("l_r_tot_db")]);
            assert!(d.abs() < 1e-9);
            let share = r[c("track_static_share")];
            assert!((0.0..=1.0).contains(&share), "{share}");
        }
    }
    println!("largest recombination error: {worst:.2e} dB");
    // The power table shares the track's waves with the receivers' tables when they are built
    // together (one batch): the same bits as built alone.
    let (_dir2, batched) = scratch_store();
    run(
        &batched,
        &[
            "build",
            "--no-plots",
            "--only",
            "noise@350kmh",
            "--only",
            "track.power_transfer",
        ],
    );
    let table = |s: &Path| run(s, &["export", "track.power_transfer", "--array", "power"]);
    assert!(
        table(&batched) == table(&store),
        "the power table differs in a batch"
    );
}
