//! Issue 8, sweeps (local part): a 2 × 3 sweep on reduced grids through the real CLI computes
//! every distinct node once, writes one row per study, and each row equals the same study built
//! alone in a fresh store.

use std::process::Command;

mod common;
use common::TINY;

fn run(args: &[&str]) -> (String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_rnpipe"))
        .env_remove("RNPIPE_REMOTE")
        .args(TINY)
        .args(args)
        .output()
        .unwrap();
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout).to_string(),
        String::from_utf8_lossy(&o.stderr).to_string(),
    );
    assert!(o.status.success(), "{out}\n{err}");
    (out, err)
}

#[test]
fn a_two_by_three_sweep_computes_shared_nodes_once() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    let out = dir.path().join("out");
    let (json, err) = run(&[
        "--store",
        store.to_str().unwrap(),
        "--set=track.pad_stiffness_n_per_m=5e7,8e7",
        "--set=wheelset.loss_factor_other=0.0008,0.001,0.002",
        "sweep",
        "--out",
        out.to_str().unwrap(),
        "--report",
        "json",
    ]);
    assert!(err.contains("6 studies"), "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let studies = v["studies"].as_array().unwrap();
    assert_eq!(studies.len(), 6);
    // Every key is built at most once over the sweep; the speed-independent track radiation
    // (pad-independent, wheelset-independent) is built by the first study only.
    let mut built = std::collections::BTreeMap::<String, usize>::new();
    for s in studies {
        for n in s["build"]["nodes"].as_array().unwrap() {
            if n["action"] == "built" {
                *built
                    .entry(n["key"].as_str().unwrap().to_string())
                    .or_default() += 1;
            }
        }
    }
    assert!(built.values().all(|c| *c == 1), "{built:?}");
    for (i, s) in studies.iter().enumerate() {
        let action = |id: &str| -> String {
            s["build"]["nodes"]
                .as_array()
                .unwrap()
                .iter()
                .find(|n| n["node"] == id)
                .unwrap()["action"]
                .as_str()
                .unwrap()
                .to_string()
        };
        let want = if i == 0 { "built" } else { "reused" };
        for id in [
            "track.rail_boundary",
            "track.rstf",
            "track.sstf",
            "track.slab_modes",
        ] {
            assert_eq!(action(id), want, "study {i}: {id}");
        }
        // The pad stiffness changes the track receptance once per value (studies 0 and 3).
        let want = if i % 3 == 0 { "built" } else { "reused" };
        assert_eq!(action("track.receptance@350kmh"), want, "study {i}");
    }
    let csv = std::fs::read_to_string(out.join("sweep_results.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 7, "{csv}");
    assert!(rows[0]
        .starts_with("study,track.pad_stiffness_n_per_m,wheelset.loss_factor_other,total_dba_"));
    // Study 4 (8e7, 0.001) alone in a fresh store gives the same levels.
    let alone = dir.path().join("alone");
    run(&[
        "--store",
        alone.to_str().unwrap(),
        "--set=track.pad_stiffness_n_per_m=8e7",
        "--set=wheelset.loss_factor_other=0.001",
        "build",
        "--no-plots",
    ]);
    let (overall, _) = run(&[
        "--store",
        alone.to_str().unwrap(),
        "--set=track.pad_stiffness_n_per_m=8e7",
        "--set=wheelset.loss_factor_other=0.001",
        "export",
        "noise.overall",
    ]);
    let totals: Vec<f64> = overall
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    let row: Vec<f64> = rows[5]
        .split(',')
        .skip(3)
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(row.len(), totals.len());
    for (a, b) in row.iter().zip(&totals) {
        assert!((a - b).abs() < 1e-3, "{row:?} vs {totals:?}");
    }
}
