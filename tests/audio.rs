//! `rnpipe export noise.audio` on a small study with a refined comb (f₀ = 4.7 Hz at 350 km/h):
//! the file's own A-weighted, F-weighted level, computed here from its samples, is the stored
//! L_pAF(t) within 0.5 dB over ±3 s around the pass, its 1/3-octave band energies (an ideal
//! filter bank on its spectrum) are `noise.history_bands`' within 1 dB where a band carries
//! energy, a seed gives the same bytes and another seed other bytes with the same levels, and
//! the file says its calibration.

use rustfft::num_complex::Complex64 as C64;
use rustfft::FftPlanner;
use std::path::Path;
use std::process::Command;

mod common;
use common::{ok, refused};

const STUDY: [&str; 7] = [
    "--profile=smoke",
    "--set=study.speeds_kmh=[350.0]",
    "--set=study.bays_per_roughness_period=[8]",
    "--set=study.comb_refinement=4",
    "--set=track.numerics.plot_speeds_kmh=[0.0]",
    "--set=track.numerics.plot_points=6",
    "--set=track.numerics.decay_points_per_band=1",
];
const RECEIVER: &str = "7.5m_3.5m";
const FULL_SCALE_PA: f64 = 20.0;

fn rnpipe(store: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rnpipe"))
        .arg("--store")
        .arg(store)
        .args(STUDY)
        .args(args)
        .output()
        .expect("rnpipe runs")
}

/// `export noise.audio` of the receiver to `path` with `extra` options, which must succeed.
fn export_audio(store: &Path, path: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "export",
        "noise.audio",
        "--receiver",
        RECEIVER,
        "-o",
        path.to_str().unwrap(),
    ];
    args.extend(extra);
    let o = rnpipe(store, &args);
    ok(&o);
    o
}

/// A CSV export's rows (after its `#` comment and header).
fn rows(csv: &str) -> Vec<Vec<f64>> {
    csv.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// The pressure (Pa) of a 32-bit float WAV whose sample 1.0 is `FULL_SCALE_PA`, and its rate.
fn pressure(path: &Path) -> (Vec<f64>, f64) {
    let mut r = hound::WavReader::open(path).expect("a WAV file");
    let rate = f64::from(r.spec().sample_rate);
    let p = r
        .samples::<f32>()
        .map(|s| f64::from(s.unwrap()) * FULL_SCALE_PA)
        .collect();
    (p, rate)
}

/// The spectrum of a real signal, `X_k`, k < n/2.
fn spectrum(p: &[f64]) -> Vec<C64> {
    let mut x: Vec<C64> = p.iter().map(|v| C64::new(*v, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(x.len()).process(&mut x);
    x
}

/// A weighting (IEC 61672-1, the analogue A curve; 0 dB at 1 kHz), as a power factor.
fn a_weight(f: f64) -> f64 {
    let f2 = f * f;
    let ra = 12194f64.powi(2) * f2 * f2
        / ((f2 + 20.6f64.powi(2))
            * ((f2 + 107.7f64.powi(2)) * (f2 + 737.9f64.powi(2))).sqrt()
            * (f2 + 12194f64.powi(2)));
    (ra * 10f64.powf(2.0 / 20.0)).powi(2)
}

/// L_pAF(t) (dB re 20 µPa) of samples: A-weighted bin by bin, squared, and the F time
/// weighting `τ dy/dt = p_A² − y` (τ = 0.125 s) as a one-pole filter.
fn fast_a_level(p: &[f64], rate: f64) -> Vec<f64> {
    let n = p.len();
    let mut x = spectrum(p);
    for (k, v) in x.iter_mut().enumerate() {
        let f = k.min(n - k) as f64 * rate / n as f64;
        *v *= a_weight(f).sqrt() / n as f64;
    }
    FftPlanner::new().plan_fft_inverse(n).process(&mut x);
    let a = (-1.0 / (rate * 0.125)).exp();
    let mut y = 0.0;
    x.iter()
        .map(|v| {
            y = a * y + (1.0 - a) * v.re * v.re;
            10.0 * (y.max(1e-30) / 4e-10).log10()
        })
        .collect()
}

#[test]
fn the_passby_file_has_the_histories_levels_and_band_energies() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    let node = format!("noise.history@350kmh/{RECEIVER}");
    ok(&rnpipe(&store, &["build", "--no-plots", "--only", &node]));
    let wav = dir.path().join("passby.wav");
    let o = export_audio(&store, &wav, &[]);
    let said = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(said.contains("0 dBFS = 20 Pa"), "{said}");
    let bytes = std::fs::read(&wav).unwrap();
    assert!(String::from_utf8_lossy(&bytes).contains("0 dBFS = 20 Pa"));
    let (p, rate) = pressure(&wav);
    assert_eq!(rate, 48_000.0);
    let history = rows(&ok(&rnpipe(
        &store,
        &[
            "export",
            "noise.history",
            "--receiver",
            RECEIVER,
            "--group",
            "train",
        ],
    )));
    let t0 = history[0][0];
    let tp = 209.0 / (350.0 / 3.6);

    // L_pAF(t) over ±3 s around the pass (its middle, Tp/2), at the history's times.
    let level = fast_a_level(&p, rate);
    let mut worst = (0.0f64, 0.0);
    for row in history.iter().filter(|r| (r[0] - 0.5 * tp).abs() <= 3.0) {
        let i = ((row[0] - t0) * rate).round() as usize;
        let d = level[i.min(level.len() - 1)] - row[1];
        if d.abs() > worst.0.abs() {
            worst = (d, row[0]);
        }
    }
    println!(
        "L_pAF(t) of the file against the history's: at most {:+.2} dB (t = {:.2} s)",
        worst.0, worst.1
    );
    assert!(worst.0.abs() < 0.5, "{worst:?}");

    // Band energies: the file's (A-weighted at the band's exact centre, as the history's)
    // against ∫ 10^{L_b/10} dt of noise.history_bands.
    let bands = rows(&ok(&rnpipe(
        &store,
        &[
            "export",
            "noise.history_bands",
            "--receiver",
            RECEIVER,
            "--group",
            "train",
        ],
    )));
    let times: Vec<f64> = {
        let mut t: Vec<f64> = bands.iter().map(|r| r[0]).collect();
        t.dedup();
        t
    };
    let dt = times[1] - times[0];
    let nominal: Vec<f64> = bands
        .iter()
        .take_while(|r| r[0] == times[0])
        .map(|r| r[1])
        .collect();
    let mut stored = vec![0.0; nominal.len()];
    for (i, r) in bands.iter().enumerate() {
        stored[i % nominal.len()] += 10f64.powf(r[2] / 10.0) * 4e-10 * dt;
    }
    let x = spectrum(&p);
    let n = p.len();
    let total: f64 = stored.iter().sum();
    let mut checked = 0;
    for (b, f) in nominal.iter().enumerate() {
        let exact = 1000.0 * 10f64.powf((10.0 * (f / 1000.0).log10()).round() / 10.0);
        let (lo, hi) = (exact * 10f64.powf(-0.05), exact * 10f64.powf(0.05));
        let energy: f64 = (1..n / 2)
            .filter(|k| (lo..hi).contains(&(*k as f64 * rate / n as f64)))
            .map(|k| 2.0 * x[k].norm_sqr() / (n as f64 * rate))
            .sum::<f64>()
            * a_weight(exact);
        // Every band that carries energy, down to 120 dB below the A-weighted total.
        let d = 10.0 * (energy / stored[b]).log10();
        println!(
            "{f} Hz ({:.1} dB of the total): the file's energy {d:+.2} dB",
            10.0 * (stored[b] / total).log10()
        );
        if stored[b] > 1e-12 * total {
            assert!(d.abs() < 1.0, "{f} Hz: {d:+.2} dB");
            checked += 1;
        }
    }
    assert_eq!(checked, nominal.len(), "a band without energy");

    // The same seed: the same bytes; another: other bytes, the same levels.
    let again = dir.path().join("again.wav");
    export_audio(&store, &again, &[]);
    assert_eq!(std::fs::read(&again).unwrap(), bytes);
    let other = dir.path().join("other.wav");
    export_audio(&store, &other, &["--seed", "2"]);
    let (q, _) = pressure(&other);
    assert_ne!(q, p);
    let level_2 = fast_a_level(&q, rate);
    for row in history.iter().filter(|r| (r[0] - 0.5 * tp).abs() <= 3.0) {
        let i = ((row[0] - t0) * rate).round() as usize;
        assert!((level_2[i] - row[1]).abs() < 0.5, "seed 2 at {} s", row[0]);
    }

    // 24-bit PCM: the same pressure to its quantisation.
    let pcm = dir.path().join("pcm.wav");
    export_audio(&store, &pcm, &["--bits", "24"]);
    let mut r = hound::WavReader::open(&pcm).unwrap();
    assert_eq!(r.spec().bits_per_sample, 24);
    let full = FULL_SCALE_PA / 8_388_607.0;
    for (a, s) in p.iter().zip(r.samples::<i32>()) {
        assert!(
            (a - f64::from(s.unwrap()) * full).abs() <= full,
            "24-bit sample off"
        );
    }
}

#[test]
fn bad_audio_requests_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    let wav = dir.path().join("x.wav");
    let wav = wav.to_str().unwrap();
    let export = |extra: &[&str]| {
        let mut args = vec!["export", "noise.audio", "-o", wav];
        args.extend(extra);
        rnpipe(&store, &args)
    };
    refused(&export(&["--bits", "16"]), &["--bits", "16"]);
    refused(&export(&["--full-scale-pa", "0"]), &["--full-scale-pa"]);
    refused(
        &export(&["--receiver", "nowhere"]),
        &["--receiver", "nowhere"],
    );
    refused(&export(&["--speed-kmh", "123"]), &["--speed-kmh", "123"]);
    refused(&export(&["--format", "csv"]), &["WAV"]);
    refused(&rnpipe(&store, &["export", "noise.audio"]), &["-o"]);
    refused(
        &rnpipe(&store, &["export", "noise.bands", "--format", "wav"]),
        &["noise.audio"],
    );
    // Not built: said so, with the command that builds it.
    let o = export(&[]);
    assert_eq!(o.status.code(), Some(1), "{o:?}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("rnpipe build --only"));
    // A rate that does not resolve the top band (1 kHz here: 2.2 × 1122 Hz).
    let node = format!("noise.history@350kmh/{RECEIVER}");
    ok(&rnpipe(&store, &["build", "--no-plots", "--only", &node]));
    refused(
        &export(&["--receiver", RECEIVER, "--rate", "2000"]),
        &["--rate", "2000"],
    );
    assert!(!Path::new(wav).exists(), "a refused request wrote a file");
}
