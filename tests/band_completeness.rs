//! The top bands are complete: the forces reach the Doppler reach of the top band
//! (`study.source_frequency_max_hz = "auto"`), and going further changes no band by 0.1 dB,
//! while stopping at the top band's nominal frequency moves it clearly.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

mod common;
use common::{ok, TINY};

/// `(receiver, band) -> [total, wheel, rail, slab]` dB(A) of `noise.bands` at 350 km/h.
type Levels = BTreeMap<(String, String), [f64; 4]>;

fn bands(store: &Path, reach: &str) -> Levels {
    let set = format!("--set=study.source_frequency_max_hz={reach}");
    let run = |args: &[&str]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_rnpipe"));
        c.arg("--store").arg(store).args(TINY).arg(&set).args(args);
        ok(&c.output().expect("rnpipe runs"))
    };
    run(&["build", "--no-plots"]);
    let csv = run(&["export", "noise.bands", "--format", "csv"]);
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(
        header,
        [
            "receiver",
            "speed_kmh",
            "band_hz",
            "total_dba",
            "wheel_dba",
            "rail_dba",
            "slab_dba"
        ]
    );
    lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let v = |i: usize| c[i].parse::<f64>().expect("a number");
            (
                (c[0].to_string(), c[2].to_string()),
                [v(3), v(4), v(5), v(6)],
            )
        })
        .collect()
}

/// The largest |difference| (dB) of each source between two exports, and where.
fn worst(a: &Levels, b: &Levels) -> [(f64, String); 4] {
    assert_eq!(a.len(), b.len());
    let mut out: [(f64, String); 4] = Default::default();
    for (k, x) in a {
        let y = &b[k];
        for s in 0..4 {
            let d = (x[s] - y[s]).abs();
            if d > out[s].0 {
                out[s] = (d, format!("{} {} Hz", k.0, k.1));
            }
        }
    }
    out
}

#[test]
fn the_top_band_is_converged_at_the_doppler_reach() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    // TINY: bands to 250 Hz (upper edge 281.8 Hz) at 350 km/h. The wheel needs 281.8 (1 + M) =
    // 361 Hz, the track 281.8 + c β_cut/2π = 405 Hz (β_cut = 8 rad/m), and the Fourier-series
    // coupling J f_sp = 4 · 15 Hz beyond (the smoke profile's J): "auto" is 465 Hz, and 750 Hz
    // 60 % beyond it.
    // (Without the coupling's reach, 405 Hz, the wheel's 250 Hz band is 0.3 dB off.)
    let auto = bands(&store, "\"auto\"");
    let beyond = bands(&store, "750.0");
    let nominal = bands(&store, "300.0");
    for (s, (d, at)) in worst(&auto, &beyond).iter().enumerate() {
        assert!(
            *d < 0.1,
            "source {s}: {d} dB at {at} between auto and 750 Hz"
        );
    }
    // Stopping at the nominal top frequency drops the harmonics the receding train brings down
    // into the top band and cuts the Fourier-series system next to it: the top band's wheel and
    // rail levels move by clearly more than the tolerance.
    for r in ["7.5m_3.5m", "25m_3.5m"] {
        let k = (r.to_string(), "2.5e2".to_string());
        let (a, n) = (auto[&k], nominal[&k]);
        assert!((a[1] - n[1]).abs() > 0.3, "{r}: wheel {} vs {}", a[1], n[1]);
        assert!((a[2] - n[2]).abs() > 0.3, "{r}: rail {} vs {}", a[2], n[2]);
    }
}
