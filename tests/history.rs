//! The pass-by time histories of a study (`noise.history@v/<receiver>`): their energy against
//! the pass-by spectrum's (`noise@v`), the exports and the ISO 3095 columns of `noise.overall`.

use std::path::Path;
use std::process::Command;

mod common;
use common::{ok, TINY};

fn rnpipe(store: &Path, extra: &[&str], args: &[&str]) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rnpipe"));
    c.arg("--store")
        .arg(store)
        .args(TINY)
        .args(extra)
        .args(args);
    c.output().expect("rnpipe runs")
}

/// `noise.overall --group train` as (receiver, column → value) rows.
fn overall(store: &Path, extra: &[&str]) -> Vec<(String, Vec<(String, f64)>)> {
    let json = ok(&rnpipe(
        store,
        extra,
        &[
            "export",
            "noise.overall",
            "--group",
            "train",
            "--format",
            "json",
        ],
    ));
    let v: serde_json::Value = serde_json::from_str(&json).expect("json");
    let cols: Vec<String> = v["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap().to_string())
        .collect();
    v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|row| {
            let row = row.as_array().unwrap();
            let name = row[0].as_str().unwrap().to_string();
            let values = cols[1..]
                .iter()
                .zip(&row[1..])
                .map(|(c, x)| (c.clone(), x.as_f64().unwrap()))
                .collect();
            (name, values)
        })
        .collect()
}

fn get(row: &[(String, f64)], col: &str) -> f64 {
    row.iter()
        .find(|c| c.0 == col)
        .unwrap_or_else(|| panic!("{col}"))
        .1
}

/// `∫ 10^{L/10} dt` over a CSV of `time_s` and level columns (trapezoids), per level column.
fn energies(csv: &str) -> (Vec<String>, Vec<f64>, Vec<Vec<f64>>) {
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    (header, t, rows)
}

#[test]
fn histories_carry_the_spectrum_energy_and_export_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    ok(&rnpipe(&store, &[], &["build", "--no-plots"]));
    let speed = 350.0 / 3.6;
    let tp = 209.0 / speed;
    // TEL is the history's energy over Tp: the spectrum's (L_Aeq,T) but for what lies outside
    // the window (d/πX each side, X = 3 train lengths): within 0.1 dB at 7.5 m.
    let sources = ["total", "wheel", "rail", "slab"];
    for (r, row) in overall(&store, &[]) {
        for s in sources {
            let (tel, leq) = (
                get(&row, &format!("{s}_tel_dba")),
                get(&row, &format!("{s}_dba")),
            );
            let lp = get(&row, &format!("{s}_lpaeq_tp_dba"));
            let fmax = get(&row, &format!("{s}_lpafmax_dba"));
            if r.starts_with("7.5m") {
                assert!(
                    (tel - leq).abs() < 0.1,
                    "{r} {s}: TEL {tel} vs L_Aeq,T {leq}"
                );
            }
            assert!(tel <= leq + 0.01, "{r} {s}: TEL {tel} above {leq}");
            // The approach and recession lie outside Tp; the F maximum is above the mean.
            assert!(lp < tel && fmax > lp, "{r} {s}: {lp} {tel} {fmax}");
        }
    }
    // What the window misses lies in the far tails, d/πX each side (the approaching wheels'
    // amplified by the convection, 1/(1 − M)²): 10 train lengths instead of 3 leave less than
    // half the gap, and 25 m within 0.15 dB.
    let narrow: Vec<(String, Vec<(String, f64)>)> = overall(&store, &[]);
    let wide = ["--set=noise.history_train_lengths=10.0"];
    ok(&rnpipe(&store, &wide, &["build", "--no-plots"]));
    for ((r, row), (_, before)) in overall(&store, &wide).iter().zip(&narrow) {
        for s in sources {
            let leq = get(row, &format!("{s}_dba"));
            let gap = (get(row, &format!("{s}_tel_dba")) - leq).abs();
            let was = (get(before, &format!("{s}_tel_dba")) - leq).abs();
            assert!(gap < 0.15, "{r} {s}: TEL {gap} dB from L_Aeq,T");
            if r.starts_with("25m") {
                assert!(gap < 0.5 * was, "{r} {s}: {was} → {gap} dB");
            }
        }
    }
    // The exported history: F-weighted levels on ≤ 10 ms steps over the window, whose maximum
    // is L_pAFmax and whose time integral over Tp is TEL (the F weighting keeps the energy).
    let rows = overall(&store, &[]);
    let near = &rows.iter().find(|r| r.0 == "7.5m_3.5m").unwrap().1;
    let csv = ok(&rnpipe(
        &store,
        &[],
        &[
            "export",
            "noise.history",
            "--receiver",
            "7.5m_3.5m",
            "--group",
            "train",
        ],
    ));
    let (header, t, values) = energies(&csv);
    assert_eq!(
        header,
        ["time_s", "total_dba", "wheel_dba", "rail_dba", "slab_dba"]
    );
    assert!((t[0] + 3.0 * tp).abs() < 1e-9 && t[t.len() - 1] >= 4.0 * tp - 1e-9);
    assert!(t.windows(2).all(|w| w[1] - w[0] <= 0.01 + 1e-12));
    for (q, s) in sources.iter().enumerate() {
        let l: Vec<f64> = values.iter().map(|r| r[q + 1]).collect();
        let lmax = l.iter().copied().fold(f64::MIN, f64::max);
        let fmax = get(near, &format!("{s}_lpafmax_dba"));
        assert!((lmax - fmax).abs() < 1e-6, "{s}: {lmax} vs {fmax}");
        let e: f64 = (1..t.len())
            .map(|i| {
                0.5 * (10f64.powf(l[i] / 10.0) + 10f64.powf(l[i - 1] / 10.0)) * (t[i] - t[i - 1])
            })
            .sum();
        let tel = 10.0 * (e / tp).log10();
        let want = get(near, &format!("{s}_tel_dba"));
        assert!(
            (tel - want).abs() < 0.05,
            "{s}: ∫ L_pAF dt / Tp {tel} vs TEL {want}"
        );
    }
    // The band history: its energy over the bands and the window is the total's TEL.
    let csv = ok(&rnpipe(
        &store,
        &[],
        &[
            "export",
            "noise.history_bands",
            "--receiver",
            "7.5m_3.5m",
            "--group",
            "train",
        ],
    ));
    let (header, _, values) = energies(&csv);
    assert_eq!(header, ["time_s", "band_hz", "total_dba"]);
    let step = t[1] - t[0];
    let e: f64 = values.iter().map(|r| 10f64.powf(r[2] / 10.0)).sum::<f64>() * step;
    let tel = 10.0 * (e / tp).log10();
    let want = get(near, "total_tel_dba");
    assert!((tel - want).abs() < 0.05, "bands: {tel} vs TEL {want}");
    // A receiver that is not in the study: exit 2, naming the flag and the receivers.
    let o = rnpipe(
        &store,
        &[],
        &["export", "noise.history", "--receiver", "3m_1m"],
    );
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--receiver") && err.contains("7.5m_1.2m"),
        "{err}"
    );
}

#[test]
fn history_settings_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    for (set, field) in [
        ("noise.history_step_s=0.05", "noise.history_step_s"),
        ("noise.history_step_s=0.0", "noise.history_step_s"),
        (
            "noise.history_train_lengths=1e9",
            "noise.history_train_lengths",
        ),
    ] {
        let o = rnpipe(&store, &[&format!("--set={set}")], &["status"]);
        assert_eq!(o.status.code(), Some(2), "{set}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(field), "{set}: {err}");
    }
}
