//! The refined force comb (`study.comb_refinement = M`): M N bays of roughness on the track's
//! coefficients computed at N and interpolated between them. Against the comb computed at M N
//! directly (the track's coefficients at every harmonic), every band of every source agrees.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

mod common;
use common::ok;

/// `(receiver, band) -> [total, wheel, rail, slab]` dB(A) of `noise.bands` (the group).
fn bands(store: &Path, sets: &[&str]) -> BTreeMap<(String, String), [f64; 4]> {
    let run = |args: &[&str]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_rnpipe"));
        // TINY, but for its N.
        c.arg("--store")
            .arg(store)
            .args([
                "--profile=smoke",
                "--set=study.frequency_max_hz=300.0",
                "--set=study.speeds_kmh=[350.0]",
                "--set=track.numerics.plot_speeds_kmh=[0.0]",
                "--set=track.numerics.plot_points=6",
                "--set=track.numerics.decay_points_per_band=1",
            ])
            .args(sets)
            .args(args);
        ok(&c.output().expect("rnpipe runs"))
    };
    run(&["build", "--no-plots"]);
    let csv = run(&["export", "noise.bands", "--group", "group"]);
    csv.lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let v = |i: usize| c[i].parse::<f64>().expect("a number");
            ((c[0].into(), c[2].into()), [v(3), v(4), v(5), v(6)])
        })
        .collect()
}

#[test]
fn a_refined_comb_equals_the_comb_computed_at_its_spacing() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    // f_sp = 15 Hz: N = 1 refined twice against N = 2 (7.5 Hz): the same roughness harmonics
    // and phases, the track's coefficients between the 15 Hz ones by cubics.
    let exact = bands(&store, &["--set=study.bays_per_roughness_period=[2]"]);
    let refined = bands(
        &store,
        &[
            "--set=study.bays_per_roughness_period=[1]",
            "--set=study.comb_refinement=2",
        ],
    );
    let coarse = bands(&store, &["--set=study.bays_per_roughness_period=[1]"]);
    assert_eq!(exact.len(), refined.len());
    let mut moved = 0.0f64;
    for (k, e) in &exact {
        let r = refined[k];
        for s in 0..4 {
            // Bands more than 60 dB(A) below the top are numerically empty.
            if e[s] > 0.0 {
                assert!(
                    (e[s] - r[s]).abs() < 0.05,
                    "{k:?} source {s}: {} vs {}",
                    e[s],
                    r[s]
                );
            }
        }
        moved = moved.max((e[1] - coarse[k][1]).abs());
    }
    // The spacing itself matters: the coarse comb's wheel differs clearly.
    assert!(
        moved > 0.5,
        "the comb at N = 1 is within {moved} dB of N = 2"
    );
}
