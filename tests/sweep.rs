//! Sweeps: a 2 × 3 sweep on reduced grids through the real CLI computes every distinct
//! node once, writes one row per study, and each row equals the same study built alone in a
//! fresh store; the same sweep through Slurm (when a Slurm cluster runs here) gives the same
//! table with each node built by one task.

use std::process::{Command, Output};

mod common;
use common::{refused, scratch_store, TINY};

/// `rnpipe` on the tiny grid, without a remote from the environment.
fn output(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rnpipe"))
        .env_remove("RNPIPE_REMOTE")
        .args(TINY)
        .args(args)
        .output()
        .unwrap()
}

fn run(args: &[&str]) -> (String, String) {
    let o = output(args);
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout).to_string(),
        String::from_utf8_lossy(&o.stderr).to_string(),
    );
    assert!(o.status.success(), "{out}\n{err}");
    (out, err)
}

#[test]
fn a_two_by_three_sweep_computes_shared_nodes_once() {
    let (dir, store) = scratch_store();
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
    // A dry run afterwards: the six studies, every node in the store.
    let (dry, _) = run(&[
        "--store",
        store.to_str().unwrap(),
        "--set=track.pad_stiffness_n_per_m=5e7,8e7",
        "--set=wheelset.loss_factor_other=0.0008,0.001,0.002",
        "sweep",
        "--dry-run",
    ]);
    assert!(
        dry.contains("6 studies, 114 distinct nodes, 0 not in the store"),
        "{dry}"
    );
    assert_eq!(
        dry.lines().filter(|l| l.contains(" 0/")).count(),
        6,
        "{dry}"
    );
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let studies = v["studies"].as_array().unwrap();
    assert_eq!(studies.len(), 6);
    // Every key is built at most once over the sweep; the speed-independent track radiation
    // and the wheel's transfer to the receivers (pad-independent, wheelset-independent) are
    // built by the first study only.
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
            "track.power_gram",
            "noise.wheel_transfer@350kmh/7.5m_3.5m",
        ] {
            assert_eq!(action(id), want, "study {i}: {id}");
        }
        // The pad stiffness changes the track receptance once per value (studies 0 and 3).
        let want = if i % 3 == 0 { "built" } else { "reused" };
        assert_eq!(action("track.receptance@350kmh"), want, "study {i}");
        assert_eq!(action("track.power_transfer"), want, "study {i}");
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
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    let header: Vec<&str> = rows[0].split(',').collect();
    let row: Vec<f64> = rows[5]
        .split(',')
        .zip(&header)
        .filter(|(_, h)| h.starts_with("total_dba_"))
        .map(|(x, _)| x.parse().unwrap())
        .collect();
    assert_eq!(row.len(), totals.len());
    for (a, b) in row.iter().zip(&totals) {
        assert!((a - b).abs() < 1e-3, "{row:?} vs {totals:?}");
    }
}

/// The Slurm path for real: the same 2 x 3 sweep emitted as Slurm jobs (one array per
/// dependency layer, each task `rnpipe build --only NODE`), submitted to a one-node cluster on
/// this machine, computes every distinct node once and collects a table identical to a local
/// `rnpipe sweep`. Needs a running Slurm (`eval "$(scripts/slurm-localhost)"`, which .ci/run does
/// when Slurm can be started there), so it is ignored by default and run by name:
/// `cargo test --release --test sweep -- --ignored` (a skip shows as "ignored", never as a pass).
#[test]
#[ignore = "needs a running Slurm: eval \"$(scripts/slurm-localhost)\", then run with --ignored"]
fn a_sweep_on_slurm_equals_the_local_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let p = |s: &str| dir.path().join(s).to_str().unwrap().to_string();
    let axes = [
        "--set=track.pad_stiffness_n_per_m=5e7,8e7",
        "--set=roughness.seed=1,2,3",
    ];
    let (local, slurm) = (p("local"), p("slurm"));
    let (store_a, store_b) = (p("store-a"), p("store-b"));
    let mut args = vec!["--store", &store_a];
    args.extend(axes);
    args.extend(["sweep", "--out", &local]);
    let (_, err) = run(&args);
    assert!(err.contains("0 more than once"), "{err}");
    let mut args = vec!["--store", &store_b];
    args.extend(axes);
    args.extend([
        "sweep",
        "--emit",
        "slurm",
        "--cpus-per-task=1",
        "--out",
        &slurm,
    ]);
    let (_, err) = run(&args);
    assert!(err.contains("6 studies"), "{err}");
    let scripts = dir.path().join("slurm").join("slurm");
    let o = Command::new("bash")
        .arg(scripts.join("submit.sh"))
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        o.status.success(),
        "{said}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let jobs: Vec<String> = std::fs::read_to_string(scripts.join("jobs.txt"))
        .unwrap()
        .lines()
        .map(|l| l.split(' ').next().unwrap().to_string())
        .collect();
    assert!(jobs.len() >= 2, "{said}");
    // Wait until Slurm has none of them queued or running (15 min at most).
    let start = std::time::Instant::now();
    loop {
        let q = Command::new("squeue")
            .args(["-h", "-o", "%i %T", "-j", &jobs.join(",")])
            .output()
            .unwrap();
        let q = String::from_utf8_lossy(&q.stdout).to_string();
        if q.trim().is_empty() {
            break;
        }
        assert!(
            start.elapsed().as_secs() < 900,
            "the Slurm jobs did not finish in 15 min:\n{q}"
        );
        std::thread::sleep(std::time::Duration::from_millis(500));
    }
    // Every job completed (Slurm keeps finished jobs for MinJobAge = 300 s).
    for j in &jobs {
        let o = Command::new("scontrol")
            .args(["show", "job", j])
            .output()
            .unwrap();
        let s = String::from_utf8_lossy(&o.stdout).to_string();
        assert!(
            s.contains("JobState=COMPLETED"),
            "job {j} did not complete:\n{s}"
        );
    }
    // Each distinct node was built by exactly one task (the tasks' build reports).
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(scripts.join("plan.json")).unwrap()).unwrap();
    let planned: usize = plan["layers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_array().unwrap().len())
        .sum();
    let mut built = std::collections::BTreeMap::<String, usize>::new();
    let mut reports = 0;
    for e in std::fs::read_dir(scripts.join("logs")).unwrap() {
        let path = e.unwrap().path();
        if path.extension().and_then(|x| x.to_str()) != Some("json") {
            continue;
        }
        reports += 1;
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        for n in v["nodes"].as_array().unwrap() {
            if n["action"] == "built" {
                *built
                    .entry(n["key"].as_str().unwrap().to_string())
                    .or_default() += 1;
            }
        }
    }
    assert_eq!(reports, planned);
    assert_eq!(built.len(), planned, "{built:?}");
    assert!(built.values().all(|c| *c == 1), "{built:?}");
    let a = std::fs::read_to_string(dir.path().join("local").join("sweep_results.csv")).unwrap();
    let b = std::fs::read_to_string(dir.path().join("slurm").join("sweep_results.csv")).unwrap();
    assert_eq!(a.lines().count(), 7);
    assert_eq!(a, b, "the Slurm sweep's table differs from the local one");
    eprintln!(
        "Slurm sweep: {} jobs, {planned} node tasks, table identical to the local sweep ({:.0} s)",
        jobs.len(),
        start.elapsed().as_secs_f64()
    );
}

#[test]
fn bad_sweeps_are_refused_with_the_field_and_value() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("s");
    let store = store.to_str().unwrap();
    // A listed study that is not KEY=VALUE.
    refused(
        &output(&["--store", store, "sweep", "--study", "roughness.seed"]),
        &["--study", "KEY=VALUE"],
    );
    // A key both swept and listed.
    refused(
        &output(&[
            "--store",
            store,
            "--set=roughness.seed=1,2",
            "sweep",
            "--study",
            "roughness.seed=3",
        ]),
        &["also an axis"],
    );
    // A value the study refuses: named with the study it belongs to.
    refused(
        &output(&[
            "--store",
            store,
            "--set=track.pad_stiffness_n_per_m=5e7,-1.0",
            "sweep",
        ]),
        &["track.pad_stiffness_n_per_m", "sweep study 1"],
    );
    // An empty axis in [sweep].
    let cfg = dir.path().join("p.toml");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/pipeline.toml"))
        .unwrap()
        .replace(
            "axes = [{ key = \"roughness.seed\", values = [1, 2] }]",
            "axes = [{ key = \"roughness.seed\", values = [] }]",
        );
    std::fs::write(&cfg, text).unwrap();
    refused(
        &output(&["--config", cfg.to_str().unwrap(), "--store", store, "sweep"]),
        &["sweep.axes[0].values"],
    );
    // Collecting what was never built: which studies and nodes are missing (exit 1).
    let o = output(&[
        "--store",
        store,
        "--set=roughness.seed=1,2",
        "sweep",
        "--collect",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("not built: study 0 (noise@350kmh)"), "{err}");
}
