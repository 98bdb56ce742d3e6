//! Integration tests that run the real `rnpipe` binary on reduced grids.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

mod common;
use common::{ok, refused, report_nodes, scratch_store, TINY};

fn rnpipe(store: &Path, extra: &[&str], args: &[&str]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rnpipe"));
    c.arg("--store").arg(store).args(extra).args(args);
    c.output().expect("rnpipe runs")
}

fn tiny(store: &Path, sets: &[&str], args: &[&str]) -> Output {
    let mut extra: Vec<&str> = TINY.to_vec();
    extra.extend_from_slice(sets);
    rnpipe(store, &extra, args)
}

/// The `rnpipe` command on the tiny grid, for spawning in the background.
fn tiny_build_command(store: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rnpipe"));
    c.arg("--store")
        .arg(store)
        .args(TINY)
        .args(["build", "--no-plots"]);
    c
}

/// `status` on the tiny grid with `sets` must be refused (exit 2) naming every one of
/// `needles`; its standard error.
fn refused_status(store: &Path, sets: &[&str], needles: &[&str]) -> String {
    refused(&tiny(store, sets, &["status"]), needles)
}

/// Every node of the tiny study is fresh.
fn assert_all_fresh(store: &Path) {
    let st = ok(&tiny(store, &[], &["status"]));
    assert!(st.lines().all(|l| l.starts_with("fresh")), "{st}");
}

fn report(store: &Path, sets: &[&str]) -> Vec<(String, String, String)> {
    let out = ok(&tiny(
        store,
        sets,
        &["build", "--report", "json", "--no-plots"],
    ));
    report_nodes(&out)
}

/// The tiny study's wheelset cross-section exported to `msh` (Gmsh), and the `--set` that feeds
/// it back as a user mesh.
fn exported_mesh(store: &Path, msh: &Path) -> String {
    ok(&tiny(
        store,
        &[],
        &[
            "export",
            "wheelset.mesh",
            "--format",
            "msh",
            "-o",
            msh.to_str().unwrap(),
        ],
    ));
    format!("--set=wheelset.mesh=\"{}\"", msh.display())
}

fn actions(r: &[(String, String, String)]) -> std::collections::BTreeMap<String, String> {
    r.iter().map(|(n, a, _)| (n.clone(), a.clone())).collect()
}

#[test]
fn incremental_builds_reuse_exactly_what_did_not_change() {
    let (dir, store) = scratch_store();
    let first = report(&store, &[]);
    assert!(first.iter().all(|(_, a, _)| a == "built"), "{first:?}");
    assert!(first.len() >= 4);
    // 2. A second build reuses every node.
    let second = report(&store, &[]);
    assert!(second.iter().all(|(_, a, _)| a == "reused"), "{second:?}");
    // 3a. A receiver is read only by its own nodes (not by the rail's boundary solutions): one
    // added to the three builds its parts and the whole-study merges, and the other receivers'
    // levels do not move by one bit. A wheelset loss factor rebuilds the wheelset nodes, the
    // wheel radiation and the forces, and no track node.
    let bands = |sets: &[&str]| {
        ok(&tiny(
            &store,
            sets,
            &["export", "noise.bands", "--format", "csv"],
        ))
    };
    let before = bands(&[]);
    let five =
        "--set=receivers=[{name = \"7.5m_3.5m\", distance_m = 7.5, height_above_rail_m = 3.5}, \
        {name = \"7.5m_1.2m\", distance_m = 7.5, height_above_rail_m = 1.2}, \
        {name = \"25m_3.5m\", distance_m = 25.0, height_above_rail_m = 3.5}, \
        {name = \"25m_1.2m\", distance_m = 25.0, height_above_rail_m = 1.2}, \
        {name = \"x\", distance_m = 12.0, height_above_rail_m = 2.0}]";
    let r = report(&store, &[five]);
    let merges = ["track.rstf", "track.sstf", "noise@350kmh"];
    for (n, a, _) in &r {
        let want = if n.ends_with("/x") || merges.contains(&n.as_str()) {
            "built"
        } else {
            "reused"
        };
        assert_eq!(a, want, "{n}");
    }
    // x's rstf, sstf, noise transfer, wheel transfer, noise@v and history.
    assert_eq!(r.iter().filter(|(n, _, _)| n.ends_with("/x")).count(), 6);
    let after = bands(&[five]);
    // Receiver-major rows: the study's receivers' rows first, then x's.
    let n = before.lines().count();
    assert!(
        before.lines().eq(after.lines().take(n)),
        "{before}\n{after}"
    );
    assert_eq!(after.lines().count() - 1, 5 * (n - 1) / 4, "{after}");
    // x alone: its parts are there; only the merges, over one part now, are new.
    let r = report(
        &store,
        &["--set=receivers=[{name = \"x\", distance_m = 12.0, height_above_rail_m = 2.0}]"],
    );
    for (n, a, _) in &r {
        let want = if merges.contains(&n.as_str()) {
            "built"
        } else {
            "reused"
        };
        assert_eq!(a, want, "{n}");
    }
    let r = report(&store, &["--set=wheelset.loss_factor_other=0.001"]);
    for (n, a, _) in &r {
        let want = if n.starts_with("wheelset.")
            || n.starts_with("forces@")
            || n.starts_with("wheel.")
            || n.starts_with("noise@")
            || n.starts_with("noise.history@")
            || n.starts_with("track.power@")
        {
            "built"
        } else {
            "reused"
        };
        assert_eq!(a, want, "{n}");
    }
    // 3b. Adding a speed reuses every speed-independent library and the other speed.
    let r = actions(&report(
        &store,
        &[
            "--set=study.speeds_kmh=[350.0, 300.0]",
            "--set=study.bays_per_roughness_period=[1, 1]",
        ],
    ));
    assert_eq!(r["track.receptance@300kmh"], "built");
    assert_eq!(r["wheelset.receptance@300kmh"], "built");
    assert_eq!(r["forces@300kmh"], "built");
    assert_eq!(r["forces@350kmh"], "reused");
    for n in [
        "track.slab_modes",
        "track.decay",
        "track.point_receptance@0kmh",
        "track.receptance@350kmh",
        "wheelset.model",
        "wheelset.receptance@350kmh",
        "wheelset.receptance@0kmh",
        "wheel.radiation",
        "wheel.power@350kmh",
        "track.rail_boundary",
        "track.rstf",
        "track.sstf",
        "track.noise_transfer/25m_1.2m",
        "noise@350kmh",
        "track.power_gram",
        "track.power_transfer",
        "track.power@350kmh",
    ] {
        assert_eq!(r[n], "reused", "{n}");
    }
    assert_eq!(r["wheel.power@300kmh"], "built");
    assert_eq!(r["noise@300kmh"], "built");
    assert_eq!(r["track.power@300kmh"], "built");
    // 3c. The pad stiffness rebuilds the receptance nodes but not the slab modes, nor the
    // wheel's transfer to the receivers.
    let r = actions(&report(
        &store,
        &["--set=track.pad_stiffness_n_per_m=6.0e7"],
    ));
    assert_eq!(r["track.slab_modes"], "reused");
    assert_eq!(r["noise.wheel_transfer@350kmh/25m_1.2m"], "reused");
    assert_eq!(r["track.power_gram"], "reused");
    for n in [
        "track.decay",
        "track.point_receptance@0kmh",
        "track.receptance@350kmh",
        "track.noise_transfer/25m_1.2m",
        "noise@350kmh",
        "track.power_transfer",
        "track.power@350kmh",
    ] {
        assert_eq!(r[n], "built", "{n}");
    }
    // status and why explain a stale node against the artifact last built for it.
    let pad = ["--set=track.pad_stiffness_n_per_m=7.0e7"];
    let st = ok(&tiny(&store, &pad, &["status", "--format", "json"]));
    let st: serde_json::Value = serde_json::from_str(&st).unwrap();
    let state = |node: &str| {
        st.as_array()
            .unwrap()
            .iter()
            .find(|n| n["node"] == node)
            .unwrap()["state"]
            .clone()
    };
    assert_eq!(state("track.decay"), "stale");
    assert_eq!(state("track.slab_modes"), "fresh");
    let why = ok(&tiny(&store, &pad, &["why", "track.decay"]));
    assert!(
        why.contains("pad_stiffness: 60000000.0 -> 70000000.0"),
        "{why}"
    );
    // The default configuration's artifacts are all still there.
    assert_all_fresh(&store);
    // Determinism: the same configuration in a fresh store with one job gives the same payloads.
    let other = dir.path().join("other");
    ok(&tiny(&other, &["-j", "1"], &["build", "--no-plots"]));
    for n in [
        "track.decay",
        "track.receptance@350kmh",
        "track.rail_boundary",
        "track.rstf",
        "track.sstf",
        "track.noise_transfer/25m_1.2m",
        "noise@350kmh",
    ] {
        let a: serde_json::Value =
            serde_json::from_str(&ok(&tiny(&store, &[], &["show", n]))).unwrap();
        let b: serde_json::Value =
            serde_json::from_str(&ok(&tiny(&other, &[], &["show", n]))).unwrap();
        assert_eq!(a["payload_blake3"], b["payload_blake3"], "{n}");
        assert_eq!(a["key"], b["key"]);
    }
}

fn object_of(store: &Path, node: &str) -> PathBuf {
    let o = ok(&tiny(store, &[], &["show", node]));
    let v: serde_json::Value = serde_json::from_str(&o).unwrap();
    PathBuf::from(v["file"].as_str().unwrap())
}

#[test]
fn corrupt_and_truncated_artifacts_are_detected_and_rebuilt() {
    let (_dir, store) = scratch_store();
    ok(&tiny(&store, &[], &["build", "--no-plots"]));
    let flipped = object_of(&store, "track.decay");
    let mut b = std::fs::read(&flipped).unwrap();
    let mid = b.len() / 2;
    b[mid] ^= 0x01;
    std::fs::write(&flipped, b).unwrap();
    let truncated = object_of(&store, "track.point_receptance@0kmh");
    let b = std::fs::read(&truncated).unwrap();
    std::fs::write(&truncated, &b[..b.len() - 100]).unwrap();
    let st = ok(&tiny(&store, &[], &["status"]));
    assert!(st.contains("corrupt"), "{st}");
    let o = tiny(&store, &[], &["build", "--report", "json", "--no-plots"]);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let out = ok(&o);
    assert!(
        err.contains("corrupt artifact for track.decay")
            && err.contains("corrupt artifact for track.point_receptance@0kmh"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for n in v["nodes"].as_array().unwrap() {
        let expect = if n["node"] == "track.decay" || n["node"] == "track.point_receptance@0kmh" {
            "built"
        } else {
            "reused"
        };
        assert_eq!(n["action"], expect, "{}", n["node"]);
    }
    assert_all_fresh(&store);
}

#[test]
fn kill_during_build_then_rebuild_completes() {
    let (_dir, store) = scratch_store();
    // A longer receptance node (to 1 kHz) so that the kill lands while it is computing.
    let longer = "--set=study.frequency_max_hz=1000.0";
    let mut child = tiny_build_command(&store).arg(longer).spawn().unwrap();
    // Wait until the first artifact is on disk, then SIGKILL (no cleanup handlers run).
    let objects = store.join("objects");
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(30) {
        let n = std::fs::read_dir(&objects).map(|d| d.count()).unwrap_or(0);
        if n > 0 {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    let _ = child.kill();
    let status = child.wait().unwrap();
    assert!(
        !status.success(),
        "the build finished before it was killed; the test proves nothing"
    );
    let rebuilt = report(&store, &[longer]);
    assert!(rebuilt.iter().any(|(_, a, _)| a == "built"), "{rebuilt:?}");
    assert!(rebuilt.iter().any(|(_, a, _)| a == "reused"), "{rebuilt:?}");
    let st = ok(&tiny(&store, &[longer], &["status"]));
    assert!(st.lines().all(|l| l.starts_with("fresh")), "{st}");
}

#[test]
fn two_builds_on_one_store_at_once() {
    let (_dir, store) = scratch_store();
    let spawn = || tiny_build_command(&store).output().unwrap();
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(spawn);
        let b = s.spawn(spawn);
        (a.join().unwrap(), b.join().unwrap())
    });
    ok(&a);
    ok(&b);
    assert_all_fresh(&store);
    let r = report(&store, &[]);
    assert!(r.iter().all(|(_, a, _)| a == "reused"));
}

fn bad(args: &[&str], config: Option<&str>) -> String {
    let (dir, store) = scratch_store();
    let mut extra = vec![];
    let path = dir.path().join("study.toml");
    let p = path.to_str().unwrap().to_string();
    if let Some(text) = config {
        std::fs::write(&path, text).unwrap();
        extra.push("--config");
        extra.push(&p);
    }
    let mut all = extra.clone();
    all.extend_from_slice(args);
    all.push("status");
    let o = rnpipe(&store, &all, &[]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "args {args:?}: stderr {}",
        String::from_utf8_lossy(&o.stderr)
    );
    // No artifact written.
    let objects = store.join("objects");
    assert!(!objects.exists() || std::fs::read_dir(&objects).unwrap().next().is_none());
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn bad_input_gets_exit_code_2_and_names_the_field() {
    let cases: [(&str, &str); 8] = [
        (
            "--set=track.pad_stiffness_n_per_m=-5.0e7",
            "track.pad_stiffness_n_per_m",
        ),
        (
            "--set=track.fastener_spacing_m=0.0",
            "track.fastener_spacing_m",
        ),
        ("--set=track.pad_loss_factor=1.5", "track.pad_loss_factor"),
        (
            "--set=track.ca_stiffness_n_per_m3=\"stiff\"",
            "track.ca_stiffness_n_per_m3",
        ),
        (
            "--set=receivers=[{name = \"in\", distance_m = 0.5, height_above_rail_m = 1.0}]",
            "receivers[0].distance_m",
        ),
        (
            "--set=receivers=[{name = \"a/b\", distance_m = 12.0, height_above_rail_m = 1.0}]",
            "receivers[0].name",
        ),
        (
            "--set=study.frequency_max_hz=20000.0",
            "study.frequency_max_hz",
        ),
        ("--set=track.no_such_key=1", "no_such_key"),
    ];
    for (arg, field) in cases {
        let err = bad(&[arg], None);
        assert!(err.contains(field), "{arg}: {err}");
        assert!(err.contains("--set"), "{arg}: the origin is named: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // In a file: file:line:column, field, value and what is allowed.
    let text =
        rnpipe::study::EMBEDDED_PIPELINE.replace("pad_loss_factor = 0.2", "pad_loss_factor = 2.0");
    let line = text
        .lines()
        .position(|l| l.starts_with("pad_loss_factor"))
        .unwrap()
        + 1;
    let err = bad(&[], Some(&text));
    assert!(
        err.contains(&format!("study.toml:{line}:19"))
            && err.contains("track.pad_loss_factor")
            && err.contains("2")
            && err.contains("[0, 1]"),
        "{err}"
    );
    let text = rnpipe::study::EMBEDDED_PIPELINE.replace(
        "slab_width_m = 2.55",
        "slab_width_m = 2.55\nslab_colour = \"grey\"",
    );
    let err = bad(&[], Some(&text));
    assert!(
        err.contains("slab_colour") && err.contains("unknown field") && err.contains("study.toml:"),
        "{err}"
    );
    let text = rnpipe::study::EMBEDDED_PIPELINE.replace("distance_m = 7.5", "distance_m = 1.0");
    let err = bad(&[], Some(&text));
    assert!(
        err.contains("receivers[0].distance_m") && err.contains("inside the track"),
        "{err}"
    );
    // A roughness table handed in with a bad row.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("r.csv"),
        "wavelength_m,rail_db,wheel_db\n0.01,-10,-12\n0.02,abc,-3\n",
    )
    .unwrap();
    let text = rnpipe::study::EMBEDDED_PIPELINE.replace("table = \"default\"", "table = \"r.csv\"");
    let path = dir.path().join("s.toml");
    std::fs::write(&path, text).unwrap();
    let o = rnpipe(
        &dir.path().join("store"),
        &["--config", path.to_str().unwrap()],
        &["status"],
    );
    refused(&o, &["r.csv:3", "roughness.table"]);
    // Unknown node and unknown profile.
    let err = bad(&["--profile=fast"], None);
    assert!(err.contains("smoke"), "{err}");
}

#[test]
fn exports_dag_and_figures() {
    let (dir, store) = scratch_store();
    let out = dir.path().join("figs");
    ok(&tiny(
        &store,
        &[],
        &["build", "--out", out.to_str().unwrap()],
    ));
    for f in [
        "track_point_receptance.svg",
        "track_point_receptance.png",
        "track_decay.svg",
        "track_decay.png",
        "wheelset_mesh.svg",
        "wheelset_mesh.png",
        "wheelset_receptance.svg",
        "wheelset_receptance.png",
        "wheelset_campbell.svg",
        "wheelset_campbell.png",
        "track_rail_radiation_ratio.svg",
        "track_rail_radiation_ratio.png",
        "track_rstf_map.svg",
        "track_rstf_map.png",
        "track_sstf_map.svg",
        "track_sstf_map.png",
        "wheel_power.svg",
        "wheel_power.png",
        "wheel_power_models.svg",
        "wheel_radiation_efficiency.png",
    ] {
        assert!(
            out.join(f)
                .metadata()
                .map(|m| m.len() > 1000)
                .unwrap_or(false),
            "{f}"
        );
    }
    let csv = ok(&tiny(
        &store,
        &[],
        &[
            "export",
            "track.receptance",
            "--speed-kmh",
            "0",
            "--at",
            "joint",
        ],
    ));
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("frequency_hz,re,im"));
    // The 6 plot points, refined where the curve is steep: ascending, 1 dB at most between
    // neighbours.
    let (_, rows) = csv_table(&csv);
    assert!(rows.len() > 6, "{}", rows.len());
    assert!(rows.windows(2).all(|w| w[0][0] < w[1][0]));
    let db: Vec<f64> = rows
        .iter()
        .map(|r| 20.0 * r[1].hypot(r[2]).log10())
        .collect();
    let step = db
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    assert!(step <= 1.0 + 1e-9, "{step} dB between neighbours");
    let csv = ok(&tiny(
        &store,
        &[],
        &[
            "export",
            "track.receptance",
            "--speed-kmh",
            "350",
            "--at",
            "0.4",
            "--x-prime",
            "2.5",
            "--loading",
            "single",
        ],
    ));
    assert!(csv.lines().count() > 10);
    let json = ok(&tiny(
        &store,
        &[],
        &["export", "track.decay", "--format", "json"],
    ));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["columns"][1], "decay_db_per_m");
    let npy = dir.path().join("q.npy");
    ok(&tiny(
        &store,
        &[],
        &[
            "export",
            "track.receptance@350kmh",
            "--array",
            "q_tilde",
            "--format",
            "npy",
            "-o",
            npy.to_str().unwrap(),
        ],
    ));
    let b = std::fs::read(&npy).unwrap();
    assert_eq!(&b[..6], b"\x93NUMPY");
    let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
    let header = std::str::from_utf8(&b[10..10 + hlen]).unwrap();
    assert_eq!((10 + hlen) % 64, 0);
    assert!(
        header.contains("'descr': '<c16'") && header.contains("'shape': (2, "),
        "{header}"
    );
    // Unknown speed: a usage error naming the option.
    let o = tiny(
        &store,
        &[],
        &["export", "track.receptance", "--speed-kmh", "123"],
    );
    refused(&o, &["--speed-kmh"]);
    let dot = ok(&tiny(&store, &[], &["dag"]));
    assert!(
        dot.contains("\"track.slab_modes\" -> \"track.decay\""),
        "{dot}"
    );
    let mer = ok(&tiny(&store, &[], &["dag", "--format", "mermaid"]));
    assert!(mer.starts_with("flowchart LR"));
    // Mermaid ids are letters, digits and `_` (a receiver's `/` or `.` is only in a label).
    let is_id = |t: &str| t.starts_with('n') && t[1..].bytes().all(|b| b.is_ascii_digit());
    for line in mer.lines().skip(1) {
        let line = line.trim();
        let ok_line = match line.split_once(" --> ") {
            Some((a, b)) => is_id(a) && is_id(b),
            None => line
                .split_once("[\"")
                .is_some_and(|(id, label)| is_id(id) && label.ends_with("\"]")),
        };
        assert!(ok_line, "not a Mermaid line: {line}");
    }
    assert!(mer.contains("[\"noise@350kmh/7.5m_1.2m\"]"), "{mer}");
    // gc with the current configuration as root keeps everything; clean empties the store.
    let g = ok(&tiny(&store, &[], &["gc", "--dry-run"]));
    assert!(g.contains("would remove 0 objects"), "{g}");
    let changed = ok(&tiny(
        &store,
        &["--set=track.pad_loss_factor=0.25"],
        &["gc", "--dry-run"],
    ));
    assert!(
        changed.contains("would remove") && !changed.contains("would remove 0 objects"),
        "{changed}"
    );
    let c = ok(&tiny(&store, &[], &["clean"]));
    assert!(c.contains("removed"));
    let st = ok(&tiny(&store, &[], &["status"]));
    assert!(st.lines().all(|l| !l.starts_with("fresh")));
}

#[test]
fn help_teaches() {
    let o = Command::new(env!("CARGO_BIN_EXE_rnpipe"))
        .arg("--help")
        .output()
        .unwrap();
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("rnpipe build") && s.contains("--profile smoke") && s.contains("export"),
        "{s}"
    );
}

/// The wheelset tables, the mesh round trip through Gmsh (a user's own mesh runs through
/// the same code and gives the same receptance), and bad mesh files named with exit code 2.
#[test]
fn wheelset_exports_and_user_mesh() {
    let (dir, store) = scratch_store();
    let only = [
        "build",
        "--no-plots",
        "--only",
        "wheelset.receptance@350kmh",
    ];
    ok(&tiny(&store, &[], &only));
    let rec = ok(&tiny(
        &store,
        &[],
        &["export", "wheelset.receptance", "--speed-kmh", "350"],
    ));
    let mut lines = rec.lines();
    assert_eq!(
        lines.next().unwrap(),
        "frequency_hz,a11_re,a11_im,a21_re,a21_im,sym_re,sym_im,anti_re,anti_im"
    );
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    // sym = a11 + a21, and at 20 Hz the wheelset is a rigid mass: |sym| ≈ 2/((2πf)² m).
    assert!((first[5] - (first[1] + first[3])).abs() < 1e-20);
    let w = 2.0 * std::f64::consts::PI * first[0];
    let rigid = 2.0 / (w * w * 1105.6);
    assert!(
        (first[5].hypot(first[6]) / rigid - 1.0).abs() < 0.05,
        "{first:?}"
    );
    let modes = ok(&tiny(
        &store,
        &[],
        &[
            "export",
            "wheelset.modes",
            "--speed-kmh",
            "350",
            "--format",
            "json",
        ],
    ));
    let v: serde_json::Value = serde_json::from_str(&modes).unwrap();
    assert_eq!(v["columns"][6], "peak_low_hz");
    assert!(!v["rows"].as_array().unwrap().is_empty());
    let sv = ok(&tiny(
        &store,
        &[],
        &[
            "export",
            "wheelset.surface_velocity",
            "--speed-kmh",
            "350",
            "--frequency-hz",
            "200",
            "--order",
            "-1",
        ],
    ));
    assert!(sv.lines().count() > 10);
    // Above the modal basis' reach (the study's highest source frequency): refused, not a
    // truncated sum.
    let far = tiny(
        &store,
        &[],
        &[
            "export",
            "wheelset.surface_velocity",
            "--frequency-hz",
            "1e12",
        ],
    );
    refused(
        &far,
        &[
            "--frequency-hz",
            "1000000000000",
            "above the wheelset model's range",
        ],
    );
    // Export the mesh, feed it back as a user mesh: the same receptance.
    let msh = dir.path().join("wheelset.msh");
    let set = exported_mesh(&store, &msh);
    ok(&tiny(&store, &[&set], &only));
    let rec2 = ok(&tiny(
        &store,
        &[&set],
        &["export", "wheelset.receptance", "--speed-kmh", "350"],
    ));
    let parse = |s: &str| -> Vec<f64> {
        s.lines()
            .nth(40)
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect()
    };
    let (a, b) = (parse(&rec), parse(&rec2));
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-30), "{a:?} vs {b:?}");
    }
    // Bad mesh files: named, exit code 2.
    let bad = dir.path().join("bad.msh");
    std::fs::write(&bad, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n").unwrap();
    refused_status(
        &store,
        &[&format!("--set=wheelset.mesh=\"{}\"", bad.display())],
        &["wheelset.mesh", "version 4"],
    );
    let o = tiny(
        &store,
        &["--set=wheelset.mesh=\"missing.msh\""],
        &["status"],
    );
    refused(&o, &[]);
    // Two bodies (the wheelset and a copy of it 0.5 m further out): named, not a failed solve.
    let mut two = rnpipe_wheelset::gmsh::parse(&std::fs::read_to_string(&msh).unwrap()).unwrap();
    let nn = two.nodes.len();
    let copy: Vec<[f64; 2]> = two.nodes.iter().map(|p| [p[0] + 0.5, p[1]]).collect();
    two.nodes.extend(copy);
    let shifted: Vec<_> = two
        .elements
        .iter()
        .map(|e| {
            let mut e = e.clone();
            e.nodes.iter_mut().for_each(|n| *n += nn);
            e
        })
        .collect();
    two.elements.extend(shifted);
    let two_msh = dir.path().join("two.msh");
    std::fs::write(&two_msh, rnpipe_wheelset::gmsh::write(&two)).unwrap();
    let o = tiny(
        &store,
        &[&format!("--set=wheelset.mesh=\"{}\"", two_msh.display())],
        &["status"],
    );
    refused(&o, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("wheelset.mesh")
            && err.contains("2 disconnected bodies")
            && err.contains("two.msh: line ")
            && err.matches(" on line ").count() == 2,
        "{err}"
    );
    refused_status(
        &store,
        &["--set=wheelset.shape.rim_thickness_m=0.5"],
        &["wheelset.shape.rim_thickness_m"],
    );
}

/// The forces table through the real CLI: the four wheelsets of the group at their
/// positions, force only at multiples of f_sp without roughness (the parametric excitation), and
/// bad contact input named with exit code 2.
#[test]
fn forces_export_and_contact_errors() {
    let (dir, store) = scratch_store();
    let only = ["build", "--no-plots", "--only", "forces@350kmh"];
    let sets = ["--set=study.bays_per_roughness_period=[3]"];
    ok(&tiny(&store, &sets, &only));
    let table = |extra: &[&str]| -> Vec<Vec<f64>> {
        let mut s: Vec<&str> = sets.to_vec();
        s.extend_from_slice(extra);
        ok(&tiny(
            &store,
            &s,
            &["export", "forces", "--speed-kmh", "350", "--group", "group"],
        ))
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
    };
    let rows = table(&[]);
    assert!(rows.len() > 20 && rows.iter().all(|r| r.len() == 5));
    // Four wheelsets, at −4.75, −2.25, 2.25 and 4.75 m.
    let mut pos: Vec<f64> = rows.iter().map(|r| r[1]).collect();
    pos.dedup();
    assert_eq!(pos, vec![-4.75, -2.25, 2.25, 4.75]);
    assert!(
        rows.iter().any(|r| r[4] > 1.0),
        "forces of a few newtons at least"
    );
    // Without roughness (roughness table of −300 dB) only multiples of f_sp carry force.
    let flat = dir.path().join("zero.csv");
    std::fs::write(
        &flat,
        "wavelength_m,rail_db,wheel_db\n0.001,-300,-300\n20,-300,-300\n",
    )
    .unwrap();
    let set = format!("--set=roughness.table=\"{}\"", flat.display());
    let mut s: Vec<&str> = sets.to_vec();
    s.push(&set);
    ok(&tiny(&store, &s, &only));
    let f_sp = 350.0 / 3.6 / 6.5;
    for r in table(&[&set]) {
        let k = r[0] / f_sp;
        if (k - k.round()).abs() > 1e-6 {
            assert!(r[4] < 1e-9, "{r:?}");
        }
    }
    // Bad contact geometry: named, exit 2.
    refused_status(
        &store,
        &["--set=contact.rail_crown_radius_m=-1.0"],
        &["contact.rail_crown_radius_m"],
    );
}

/// Stage 5 through the CLI: the library nodes, their exports, a new receiver reuses the rail's
/// boundary solutions, the user's outline (the default's corners from a CSV gives the default's
/// artifact), and bad outlines exit with code 2 naming the field.
#[test]
fn track_radiation_library_exports_and_outlines() {
    let (dir, store) = scratch_store();
    let only = [
        "build",
        "--no-plots",
        "--only",
        "track.rstf",
        "--only",
        "track.sstf",
    ];
    ok(&tiny(&store, &[], &only));
    let csv = ok(&tiny(&store, &[], &["export", "track.rstf"]));
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("frequency_hz,beta_per_m,receiver,re,im"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    // 1/3-octave centres 20..250 Hz, three receivers, finite values, nonzero below k0.
    let freqs: std::collections::BTreeSet<u64> = rows.iter().map(|r| r[0] as u64).collect();
    assert_eq!(freqs.len(), 12, "{freqs:?}");
    assert!(rows.iter().all(|r| r[3].is_finite() && r[4].is_finite()));
    assert!(rows
        .iter()
        .filter(|r| r[0] == 250.0 && r[1] == 0.0)
        .all(|r| r[3].hypot(r[4]) > 1e-3));
    // The right rail is nearer the receivers than the left one: louder at beta = 0, 250 Hz.
    let left = ok(&tiny(
        &store,
        &[],
        &["export", "track.rstf", "--rail", "left"],
    ));
    // The first receiver's row (receivers by name, in [[receivers]] order).
    let at = |t: &str| -> f64 {
        let (_, rows) = csv_table(t);
        rows.into_iter()
            .find(|r| r[0] == 250.0 && r[1] == 0.0 && r[2] == 0.0)
            .map(|r| r[3].hypot(r[4]))
            .unwrap()
    };
    assert!(at(&csv) > at(&left), "{} {}", at(&csv), at(&left));
    let sstf = ok(&tiny(
        &store,
        &[],
        &[
            "export",
            "track.sstf",
            "--order",
            "1",
            "--frequency-hz",
            "200",
        ],
    ));
    assert!(sstf.lines().count() > 10);
    // A new receiver: the tables are rebuilt, the boundary solutions reused.
    let moved = ["--set=receivers=[{name = \"r\", distance_m = 12.0, height_above_rail_m = 2.0}]"];
    let mut args = only.to_vec();
    args.extend(["--report", "json"]);
    let rep: serde_json::Value = serde_json::from_str(&ok(&tiny(&store, &moved, &args))).unwrap();
    let act = |n: &str| {
        rep["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["node"] == n)
            .unwrap()["action"]
            .clone()
    };
    assert_eq!(act("track.rail_boundary"), "reused");
    assert_eq!(act("track.rstf"), "built");
    assert_eq!(act("track.sstf"), "built");
    // The default outline's corners, as a user's CSV (clockwise, closed): the same boundary
    // solutions, so the same artifact key.
    let corners = rnpipe_radiation::rail_section::chn60_outline(10.0);
    let mut text = String::from("y_m,z_m\n");
    for p in corners.iter().rev() {
        text += &format!("{},{}\n", p[0], p[1]);
    }
    text += &format!(
        "{},{}\n",
        corners.last().unwrap()[0],
        corners.last().unwrap()[1]
    );
    let cfg = dir.path().join("outline.csv");
    std::fs::write(&cfg, text).unwrap();
    let key = |sets: &[&str]| -> String {
        let st = ok(&tiny(&store, sets, &["status"]));
        st.lines()
            .find(|l| l.contains("track.rail_boundary"))
            .unwrap()
            .to_string()
    };
    let user = format!("--set=radiation.rail_outline=\"{}\"", cfg.display());
    assert_eq!(key(&[]), key(&[user.as_str()]));
    // The same corners as Gmsh line elements (x = lateral, y = height).
    let n = corners.len();
    let mut msh = format!("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 {n} 1 {n}\n1 1 0 {n}\n");
    for k in 1..=n {
        msh += &format!("{k}\n");
    }
    for p in &corners {
        msh += &format!("{} {} 0\n", p[0], p[1]);
    }
    msh += &format!("$EndNodes\n$Elements\n1 {n} 1 {n}\n1 1 1 {n}\n");
    for k in 1..=n {
        msh += &format!("{k} {k} {}\n", k % n + 1);
    }
    msh += "$EndElements\n";
    let msh_path = dir.path().join("outline.msh");
    std::fs::write(&msh_path, msh).unwrap();
    let user_msh = format!("--set=radiation.rail_outline=\"{}\"", msh_path.display());
    assert_eq!(key(&[]), key(&[user_msh.as_str()]));
    // Bad outlines.
    for (body, msg) in [
        ("y_m,z_m\n0,0\n0.1,0.1\n0.1,0\n0,0.1\n", "crosses itself"),
        ("y_m,z_m\n0,0\n0.07,0\n", "at least three"),
        ("y_m,z_m\n0,0\n70,0\n70,170\n", "metres"),
        ("y_m,z_m\n0,0\nx,1\n", "not two numbers"),
    ] {
        std::fs::write(&cfg, body).unwrap();
        let o = tiny(&store, &[user.as_str()], &["status"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains("radiation.rail_outline") && err.contains(msg),
            "{err}"
        );
    }
    let o = tiny(
        &store,
        &["--set=radiation.evanescent_kappa_max_per_m=1.0"],
        &["status"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("radiation.evanescent_kappa_max_per_m"),
        "{err}"
    );
    // A receiver 0.4 m below the rail top is under the slab surface beside the default rail
    // (0.176 m + 0.1 m) but above it beside a rail 2.5 times as tall: the check uses the
    // user's outline.
    let mut tall = String::from("y_m,z_m\n");
    for p in corners.iter().rev().chain(corners.last()) {
        tall += &format!("{},{}\n", p[0], 2.5 * p[1]);
    }
    std::fs::write(&cfg, tall).unwrap();
    let low = "--set=receivers=[{name = \"low\", distance_m = 12.0, height_above_rail_m = -0.4}]";
    let o = tiny(&store, &[low], &["status"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("receivers[0].height_above_rail_m") && err.contains("below the ground"),
        "{err}"
    );
    ok(&tiny(&store, &[low, user.as_str()], &["status"]));
}

/// Stage 4 through the CLI: wheel.power exports (total, per order, both loadings), the
/// efficiency model needs no BEM node, a new speed reuses the radiation matrices.
#[test]
fn wheel_power_exports_and_models() {
    let (_dir, store) = scratch_store();
    let only = ["build", "--no-plots", "--only", "wheel.power@350kmh"];
    ok(&tiny(&store, &[], &only));
    let csv = ok(&tiny(&store, &[], &["export", "wheel.power"]));
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("frequency_hz,power_w,radiation_efficiency")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    // At the force harmonics k f₀ (f₀ = 350 km/h / 6.5 m, N = 1) to the source reach, 465 Hz
    // (281.8 Hz + c β_cut / 2π + J f_sp with the smoke profile's J).
    let f0 = 350.0 / 3.6 / 6.5;
    assert_eq!(rows.len(), 32);
    for (k, r) in rows.iter().enumerate() {
        assert!((r[0] / ((k + 1) as f64 * f0) - 1.0).abs() < 1e-12, "{r:?}");
    }
    assert!(rows
        .iter()
        .all(|r| r[1] > 0.0 && r[1].is_finite() && r[2] >= 0.0));
    // The orders add up to the total.
    let total: f64 = rows.iter().map(|r| r[1]).sum();
    let mut by_order = 0.0;
    for n in -8..=8 {
        let o = tiny(
            &store,
            &[],
            &["export", "wheel.power", "--order", &n.to_string()],
        );
        if o.status.success() {
            by_order += String::from_utf8_lossy(&o.stdout)
                .lines()
                .filter(|l| !l.starts_with('#'))
                .skip(1)
                .map(|l| l.split(',').nth(1).unwrap().parse::<f64>().unwrap())
                .sum::<f64>();
        } else {
            refused(&o, &[]);
        }
    }
    assert!(
        (by_order / total - 1.0).abs() < 1e-9,
        "{by_order} vs {total}"
    );
    let anti = ok(&tiny(
        &store,
        &[],
        &["export", "wheel.power", "--loading", "anti"],
    ));
    assert_ne!(anti, csv);
    let o = tiny(&store, &[], &["export", "wheel.power", "--loading", "both"]);
    refused(&o, &[]);
    let o = tiny(
        &store,
        &[],
        &["export", "wheel.power", "--speed-kmh", "123"],
    );
    refused(&o, &[]);
    // The efficiency model: no wheel.radiation node.
    let dag = ok(&tiny(
        &store,
        &["--set=wheel_radiation.model=\"efficiency\""],
        &["dag"],
    ));
    assert!(
        !dag.contains("wheel.radiation") && dag.contains("wheel.power@350kmh"),
        "{dag}"
    );
    ok(&tiny(
        &store,
        &["--set=wheel_radiation.model=\"efficiency\""],
        &only,
    ));
    refused_status(
        &store,
        &["--set=wheel_radiation.model=\"fast\""],
        &["wheel_radiation.model"],
    );
}

/// The pass-by levels through the CLI on the tiny grid. Receivers on a ray from the
/// track (distance 25 → 200 m, height half the distance): in the far field the rail, the slab
/// and the wheel each lose 3 dB per doubling of distance over the passing time (a line of
/// incoherent sources, or a moving point source, over a fixed time); the exports carry the
/// columns the issue names; the report is written.
/// `noise.overall`'s first six columns from `noise.bands` (the energetic sum over the bands), for
/// a store that holds `noise@v` but not the time histories.
fn overall_of_bands(bands: &str) -> String {
    let mut out = String::from("receiver,speed_kmh,total_dba,wheel_dba,rail_dba,slab_dba\n");
    let mut rows: Vec<(String, String, [f64; 4])> = vec![];
    for l in bands.lines().skip(1) {
        let c: Vec<&str> = l.split(',').collect();
        let v: Vec<f64> = c[3..7]
            .iter()
            .map(|x| 10f64.powf(x.parse::<f64>().unwrap() / 10.0))
            .collect();
        match rows.iter_mut().find(|r| r.0 == c[0] && r.1 == c[1]) {
            Some(r) => (0..4).for_each(|q| r.2[q] += v[q]),
            None => rows.push((c[0].into(), c[1].into(), [v[0], v[1], v[2], v[3]])),
        }
    }
    for (r, v, e) in rows {
        let db: Vec<String> = e.iter().map(|x| (10.0 * x.log10()).to_string()).collect();
        out.push_str(&format!("{r},{v},{}\n", db.join(",")));
    }
    out
}

#[test]
fn noise_far_field_exports_and_report() {
    let (dir, store) = scratch_store();
    let sets = [
        "--set=receivers=[{name=\"d25\",distance_m=25.0,height_above_rail_m=12.5},{name=\"d50\",distance_m=50.0,height_above_rail_m=25.0},{name=\"d100\",distance_m=100.0,height_above_rail_m=50.0},{name=\"d200\",distance_m=200.0,height_above_rail_m=100.0}]",
        "--set=radiation.receiver_step_per_m=0.01",
    ];
    let out = dir.path().join("out");
    let o = tiny(
        &store,
        &sets,
        &[
            "build",
            "--only",
            "noise@350kmh",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    ok(&o);
    let csv = ok(&tiny(
        &store,
        &sets,
        &["export", "noise.bands", "--group", "group"],
    ));
    let csv = overall_of_bands(&csv);
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("receiver,speed_kmh,total_dba,wheel_dba,rail_dba,slab_dba")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 4);
    for q in 3..6 {
        let drops: Vec<f64> = rows.windows(2).map(|w| w[0][q] - w[1][q]).collect();
        println!("source column {q}: drops per doubling {drops:?}");
        // The last doubling (100 → 200 m) is far field for every source.
        assert!((drops[2] - 3.01).abs() < 0.15, "column {q}: {drops:?}");
        assert!(
            drops.iter().all(|d| (d - 3.01).abs() < 0.5),
            "column {q}: {drops:?}"
        );
    }
    // The train's passing time is 209/9.5 times the group's: its Leq is lower by at least
    // 10 lg 22 minus the 10 lg(32/4) of its eight times as many wheelsets, and within a few dB
    // of that (its wheelsets carry different forces).
    let train = overall_of_bands(&ok(&tiny(
        &store,
        &sets,
        &["export", "noise.bands", "--group", "train"],
    )));
    let t0: Vec<f64> = train
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap_or(f64::NAN))
        .collect();
    let expect = 10.0 * (209.0f64 / 9.5).log10() - 10.0 * 8.0f64.log10();
    let d = rows[0][2] - t0[2];
    assert!(
        (d - expect).abs() < 3.0,
        "group − train {d} dB, expected about {expect}"
    );
    let bands = ok(&tiny(&store, &sets, &["export", "noise.bands"]));
    assert!(bands.starts_with("receiver,speed_kmh,band_hz,total_dba,wheel_dba,rail_dba,slab_dba\n"));
    assert_eq!(bands.lines().count(), 1 + 4 * 12, "{bands}");
    // Total = wheel ⊕ track ≥ the wheel in every band (rail and slab add coherently in the
    // track, so the total may be below the rail alone where they interfere).
    for l in bands.lines().skip(1) {
        let v: Vec<f64> = l
            .split(',')
            .map(|x| x.parse().unwrap_or(f64::NAN))
            .collect();
        assert!(v[3] >= v[4] - 1e-9, "{l}");
    }
    // One speed: no fit.
    let e = tiny(&store, &sets, &["export", "noise.fit"]);
    refused(&e, &["at least two speeds"]);
    let e = tiny(
        &store,
        &sets,
        &["export", "noise.bands", "--group", "bogie"],
    );
    refused(&e, &[]);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Overall L_Aeq"), "{md}");
    assert!(out.join("index.html").exists() && out.join("noise_group_overall.svg").exists());
}

/// Parsed CSV export: header and rows, a named cell (`receiver`, `source`) as the index of its
/// name in the order the names first appear (the receivers' order, the sources' order).
fn csv_table(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let mut names: Vec<Vec<String>> = vec![vec![]; header.len()];
    let rows = lines
        .map(|l| {
            l.split(',')
                .enumerate()
                .map(|(c, x)| {
                    x.parse().unwrap_or_else(|_| {
                        let seen = &mut names[c];
                        let i = seen.iter().position(|n| n == x).unwrap_or_else(|| {
                            seen.push(x.to_string());
                            seen.len() - 1
                        });
                        i as f64
                    })
                })
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn folded_and_line_integrals_give_the_same_exports() {
    // The same tiny study with track.receptance by the folded integral (default) and by the
    // per-frequency line integral: the public tables agree within 0.02 dB.
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("folded"), dir.path().join("line"));
    let line = ["--set=track.numerics.moving_load_integral=\"line\""];
    ok(&tiny(&a, &[], &["build", "--no-plots"]));
    ok(&tiny(&b, &line, &["build", "--no-plots"]));
    let exports: [&[&str]; 5] = [
        &["export", "noise.bands", "--group", "group"],
        &["export", "noise.overall", "--group", "train"],
        &["export", "forces", "--speed-kmh", "350", "--group", "group"],
        &["export", "forces", "--speed-kmh", "350", "--group", "train"],
        &[
            "export",
            "track.receptance",
            "--speed-kmh",
            "350",
            "--at",
            "joint",
        ],
    ];
    for args in exports {
        let (ha, ra) = csv_table(&ok(&tiny(&a, &[], args)));
        let (hb, rb) = csv_table(&ok(&tiny(&b, &line, args)));
        assert_eq!(ha, hb, "{args:?}");
        assert_eq!(ra.len(), rb.len(), "{args:?}");
        // Levels: the dB(A) columns directly; complex tables through their magnitude.
        let level = |h: &[String], r: &[f64]| -> Vec<f64> {
            if let Some(k) = h.iter().position(|c| c == "abs") {
                return vec![20.0 * r[k].log10()];
            }
            if let (Some(re), Some(im)) = (
                h.iter().position(|c| c == "re"),
                h.iter().position(|c| c == "im"),
            ) {
                return vec![10.0 * (r[re].powi(2) + r[im].powi(2)).log10()];
            }
            h.iter()
                .zip(r)
                .filter(|(c, _)| c.ends_with("_dba"))
                .map(|(_, v)| *v)
                .collect()
        };
        let top = ra
            .iter()
            .flat_map(|r| level(&ha, r))
            .fold(f64::MIN, f64::max);
        let mut worst = 0.0f64;
        for (x, y) in ra.iter().zip(&rb) {
            for (la, lb) in level(&ha, x).into_iter().zip(level(&hb, y)) {
                // Components 60 dB below the largest carry nothing of the levels.
                if la > top - 60.0 {
                    worst = worst.max((la - lb).abs());
                }
            }
        }
        println!("{args:?}: largest level difference {worst:.4} dB");
        assert!(worst < 0.02, "{args:?}: {worst} dB");
    }
}

/// `export --help` names every public table (its list is generated from the export module's).
#[test]
fn export_help_lists_every_public_table() {
    let dir = tempfile::tempdir().unwrap();
    let o = rnpipe(dir.path(), &[], &["export", "--help"]);
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    for name in rnpipe::study::export::public_names() {
        assert!(
            help.contains(name),
            "{name} missing from export --help:\n{help}"
        );
    }
}

#[test]
fn noise_fit_uses_the_fit_range_or_the_given_speeds() {
    // Three speeds; the fit over two of them is the two-point slope of noise.overall.
    let (_dir, store) = scratch_store();
    let sets = [
        "--set=study.speeds_kmh=[250.0, 300.0, 350.0]",
        "--set=study.bays_per_roughness_period=[1, 1, 1]",
    ];
    ok(&tiny(&store, &sets, &["build", "--no-plots"]));
    let (_, overall) = csv_table(&ok(&tiny(&store, &sets, &["export", "noise.overall"])));
    // rows: receiver, speed_kmh, total, wheel, rail, slab.
    let level = |r: f64, v: f64, q: usize| {
        overall
            .iter()
            .find(|row| row[0] == r && row[1] == v)
            .map(|row| row[2 + q])
            .unwrap()
    };
    let slope = |r: f64, q: usize, v0: f64, v1: f64| {
        (level(r, v1, q) - level(r, v0, q)) / (v1.log10() - v0.log10())
    };
    let fit = |extra: &[&str], args: &[&str]| {
        let mut s: Vec<&str> = sets.to_vec();
        s.extend_from_slice(extra);
        csv_table(&ok(&tiny(&store, &s, args))).1
    };
    for (extra, args, (v0, v1)) in [
        (
            &[][..],
            &["export", "noise.fit", "--speeds", "250,350"][..],
            (250.0, 350.0),
        ),
        (
            &[],
            &["export", "noise.fit", "--speeds", "280..400"],
            (300.0, 350.0),
        ),
        (
            &["--set=noise.fit_range_kmh=[200.0, 310.0]"],
            &["export", "noise.fit"],
            (250.0, 300.0),
        ),
    ] {
        for row in fit(extra, args) {
            let (r, q, a) = (row[0], row[1] as usize, row[2]);
            let want = slope(r, q, v0, v1);
            assert!(
                (a - want).abs() < 1e-9 * want.abs().max(1.0),
                "{args:?}: {a} vs {want}"
            );
        }
    }
    // The default range (200-400) takes all three: the least-squares slope over lg V.
    let x: Vec<f64> = [250.0f64, 300.0, 350.0].iter().map(|v| v.log10()).collect();
    let xm = x.iter().sum::<f64>() / 3.0;
    for row in fit(&[], &["export", "noise.fit"]) {
        let (r, q, a) = (row[0], row[1] as usize, row[2]);
        let y: Vec<f64> = [250.0, 300.0, 350.0]
            .iter()
            .map(|v| level(r, *v, q))
            .collect();
        let ym = y.iter().sum::<f64>() / 3.0;
        let num: f64 = x.iter().zip(&y).map(|(a, b)| (a - xm) * (b - ym)).sum();
        let den: f64 = x.iter().map(|a| (a - xm) * (a - xm)).sum();
        assert!(
            (a - num / den).abs() < 1e-9 * a.abs().max(1.0),
            "{a} vs {}",
            num / den
        );
    }
    // A listed speed that is not a study speed, a bad range, and --speeds elsewhere: exit 2.
    for args in [
        &["export", "noise.fit", "--speeds", "250,275"][..],
        &["export", "noise.fit", "--speeds", "400..300"],
        &["export", "noise.fit", "--speeds", "fast"],
        &["export", "noise.bands", "--speeds", "250,350"],
        &["export", "noise.fit", "--speeds", "350"],
    ] {
        let e = tiny(&store, &sets, args);
        assert_eq!(e.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&e.stderr);
        assert!(err.contains("--speeds"), "{args:?}: {err}");
    }
}

/// Every export carries its columns' units and references: a CSV header comment without a
/// comma, a JSON `units` list beside `columns`, NPY field titles `column [unit]`.
#[test]
fn exports_carry_their_units() {
    let (dir, store) = scratch_store();
    ok(&tiny(
        &store,
        &[],
        &["build", "--no-plots", "--only", "track.decay"],
    ));
    let out = tiny(&store, &[], &["export", "track.decay"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let comment = lines.next().unwrap();
    assert_eq!(
        comment,
        "# rnpipe export track.decay; units: band_hz [Hz]; decay_db_per_m [dB/m]"
    );
    assert!(!comment.contains(','));
    assert_eq!(lines.next(), Some("band_hz,decay_db_per_m"));
    let json = ok(&tiny(
        &store,
        &[],
        &["export", "track.decay", "--format", "json"],
    ));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["units"], serde_json::json!(["Hz", "dB/m"]));
    let npy = dir.path().join("decay.npy");
    let npy_arg = npy.to_str().unwrap();
    ok(&tiny(
        &store,
        &[],
        &["export", "track.decay", "--format", "npy", "-o", npy_arg],
    ));
    let bytes = std::fs::read(&npy).unwrap();
    let header = String::from_utf8_lossy(&bytes[10..200]);
    assert!(
        header.contains("(('band_hz [Hz]', 'band_hz'), '<f8'), (('decay_db_per_m [dB/m]', 'decay_db_per_m'), '<f8')"),
        "{header}"
    );
    // A raw array: its unit on the value column, none on the index.
    let raw = tiny(
        &store,
        &[],
        &["export", "--array", "frequency_free_hz", "track.slab_modes"],
    );
    let raw = String::from_utf8(raw.stdout).unwrap();
    assert!(
        raw.starts_with(
            "# rnpipe export track.slab_modes --array frequency_free_hz; units: value [Hz]\n"
        ),
        "{raw}"
    );
}

#[test]
fn exports_name_receivers_and_sources() {
    let (dir, store) = scratch_store();
    ok(&tiny(&store, &[], &["build", "--no-plots"]));
    let names = ["7.5m_3.5m", "7.5m_1.2m", "25m_3.5m", "25m_1.2m"];
    // CSV: the receiver column holds the names, in [[receivers]] order.
    let csv = ok(&tiny(&store, &[], &["export", "noise.overall"]));
    let firsts: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(firsts, names, "{csv}");
    let rstf = ok(&tiny(&store, &[], &["export", "track.rstf"]));
    assert!(rstf
        .lines()
        .skip(1)
        .all(|l| names.contains(&l.split(',').nth(2).unwrap())));
    // JSON: strings where CSV has names, numbers elsewhere.
    let json = ok(&tiny(
        &store,
        &[],
        &["export", "noise.overall", "--format", "json"],
    ));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let row = &v["rows"][2];
    assert_eq!(row[0], "25m_3.5m");
    assert!(row[1].is_f64() && row[2].is_f64(), "{row}");
    // NPY: a fixed-width unicode field of the longest name, UTF-32 little-endian.
    let npy = dir.path().join("overall.npy");
    ok(&tiny(
        &store,
        &[],
        &[
            "export",
            "noise.overall",
            "--format",
            "npy",
            "-o",
            npy.to_str().unwrap(),
        ],
    ));
    let bytes = std::fs::read(&npy).unwrap();
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
    assert!(
        header.contains("('receiver', '<U9'), (('speed_kmh [km/h]', 'speed_kmh'), '<f8')"),
        "{header}"
    );
    // The name, then speed, four L_Aeq,T and twelve ISO 3095 columns.
    let record = 9 * 4 + 17 * 8;
    let data = &bytes[10 + header_len..];
    assert_eq!(data.len(), 4 * record);
    let name: String = data[2 * record..2 * record + 36]
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
        .filter(|u| *u != 0)
        .map(|u| char::from_u32(u).unwrap())
        .collect();
    assert_eq!(name, "25m_3.5m");
    let speed = f64::from_le_bytes(data[record + 36..record + 44].try_into().unwrap());
    assert_eq!(speed, 350.0);
    // NetCDF: the same table along `row`, names as UTF-8 chars, units from the names; equal to
    // the CSV's numbers to the printed digits.
    let nc = dir.path().join("overall.nc");
    let nc_arg = nc.to_str().unwrap();
    ok(&tiny(
        &store,
        &[],
        &["export", "noise.overall", "--format", "nc", "-o", nc_arg],
    ));
    let mut r = netcdf3::FileReader::open(&nc).unwrap();
    let vars = r.read_all_vars().unwrap();
    let ds = r.data_set();
    assert_eq!(ds.dim_size("row"), Some(4));
    assert_eq!(ds.dim_size("receiver_strlen"), Some(9));
    let chars = vars["receiver"].get_u8().unwrap();
    assert_eq!(&chars[18..26], b"25m_3.5m");
    assert_eq!(
        ds.get_var_attr_as_string("total_dba", "units").unwrap(),
        "dB(A) re 20 uPa"
    );
    assert_eq!(
        ds.get_var_attr_as_string("speed_kmh", "units").unwrap(),
        "km/h"
    );
    let (cols, rows) = csv_table(&csv);
    let c = cols.iter().position(|c| c == "total_dba").unwrap();
    for (row, v) in rows.iter().zip(vars["total_dba"].get_f64().unwrap()) {
        assert!((row[c] - v).abs() <= 1e-9 * v.abs(), "{} {v}", row[c]);
    }
    // A raw complex array: its axes as dimensions, `_re`/`_im`, the frequency coordinate.
    let nc = dir.path().join("a11.nc");
    let nc_arg = nc.to_str().unwrap();
    ok(&tiny(
        &store,
        &[],
        &[
            "export",
            "wheelset.receptance@350kmh",
            "--array",
            "a11",
            "--format",
            "nc",
            "-o",
            nc_arg,
        ],
    ));
    let mut r = netcdf3::FileReader::open(&nc).unwrap();
    let vars = r.read_all_vars().unwrap();
    let ds = r.data_set();
    assert_eq!(ds.dim_names(), ["frequency"]);
    assert_eq!(ds.get_var_attr_as_string("a11_re", "units").unwrap(), "m/N");
    assert_eq!(
        ds.get_var_attr_as_string("frequency", "units").unwrap(),
        "Hz"
    );
    let n = ds.dim_size("frequency").unwrap();
    assert!(n > 10 && vars["a11_im"].get_f64().unwrap().len() == n);
    // Without -o: a usage error.
    let o = tiny(&store, &[], &["export", "noise.overall", "--format", "nc"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// `noise.slope_bands` splits each slope of `noise.fit` over the bands, and the report's
/// "Differences from the paper" lists every hypothesis: not built, then, after
/// `sweep --differences`, with its slopes.
#[test]
fn slope_bands_and_the_differences_section() {
    let (dir, store) = scratch_store();
    let out = dir.path().join("out");
    let sets = [
        "--set=study.speeds_kmh=[250.0, 350.0]",
        "--set=study.bays_per_roughness_period=[1, 1]",
    ];
    ok(&tiny(
        &store,
        &sets,
        &["build", "--out", out.to_str().unwrap()],
    ));
    let (cols, rows) = csv_table(&ok(&tiny(&store, &sets, &["export", "noise.slope_bands"])));
    assert_eq!(
        cols,
        [
            "receiver",
            "source",
            "band_hz",
            "share",
            "band_slope",
            "contribution"
        ]
    );
    let (_, fit) = csv_table(&ok(&tiny(&store, &sets, &["export", "noise.fit"])));
    for f in &fit {
        let part: Vec<&Vec<f64>> = rows
            .iter()
            .filter(|r| r[0] == f[0] && r[1] == f[1])
            .collect();
        let share: f64 = part.iter().map(|r| r[3]).sum();
        let sum: f64 = part.iter().map(|r| r[5]).sum();
        assert!((share - 1.0).abs() < 1e-9, "{f:?}: shares {share}");
        assert!(
            (sum - f[2]).abs() < 2.0,
            "{f:?}: contributions {sum} vs a {}",
            f[2]
        );
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let section = &md[md
        .find("## Differences from the paper")
        .expect("the section")..];
    // Thirteen hypotheses; the smoke profile has the paper's comb already: that one is this study.
    assert_eq!(section.matches("| not built |").count(), 12, "{section}");
    // Fig. 18's words, checked at 350 km/h: the tiny grid reaches the 50-500 Hz statement at
    // 25 m in part and not the 630-2000 Hz one.
    let ranking = &section[section.find("### The source ranking").expect("the ranking")..];
    let row = |start: &str| {
        ranking
            .lines()
            .find(|l| l.starts_with(start))
            .unwrap_or_else(|| panic!("{start}: {ranking}"))
            .to_string()
    };
    // Its margins are those of the exported band levels (the group's, at 350 km/h).
    let bands = ok(&tiny(
        &store,
        &sets,
        &["export", "noise.bands", "--group=group", "--speed-kmh=350"],
    ));
    let d: Vec<f64> = bands
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|c| c[0] == "25m_3.5m" && (50.0..=500.0).contains(&c[2].parse::<f64>().unwrap()))
        .map(|c| c[4].parse::<f64>().unwrap() - c[5].parse::<f64>().unwrap())
        .collect();
    assert!(!d.is_empty());
    let (lo, hi) = d
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
    let low = row("| 25m_3.5m | 50-500 |");
    assert!(
        low.contains(&format!("| {lo:.1} … {hi:.1} |")),
        "{lo} {hi}: {low}"
    );
    let holds = if d.iter().all(|x| *x >= 5.0) {
        "| yes |"
    } else {
        "| no |"
    };
    assert!(low.contains(holds), "{d:?}: {low}");
    assert!(
        row("| 25m_3.5m | 630-2000 |").ends_with("| not covered | no band of this study |"),
        "{ranking}"
    );
    assert!(ranking.contains("| this study | "), "{ranking}");
    assert!(out.join("noise_slope_bands.svg").exists());
    ok(&tiny(
        &store,
        &sets,
        &["sweep", "--differences", "--out", out.to_str().unwrap()],
    ));
    ok(&tiny(
        &store,
        &sets,
        &["report", "--out", out.to_str().unwrap()],
    ));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    // The tiny grid ends at 300 Hz: the ranges above it are "not covered", never a level of
    // -inf dB.
    assert!(!md.contains("-inf") && !md.contains("| inf"), "{md}");
    assert!(md.contains("| not covered |"), "{md}");
    let section = &md[md.find("## Differences from the paper").unwrap()..];
    assert!(!section.contains("not built"), "{section}");
    assert!(
        section.contains("| slab damping 0.02 | `track.slab_loss_factor=0.02` |"),
        "{section}"
    );
}

/// `study.source_frequency_max_hz` is "auto" or a frequency from the top band up: anything else
/// is an input error naming the field.
#[test]
fn the_source_reach_is_checked() {
    let (_dir, store) = scratch_store();
    for bad in ["100.0", "\"fast\"", "nan"] {
        let set = format!("--set=study.source_frequency_max_hz={bad}");
        let o = rnpipe(&store, &[&set], &["status"]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("study.source_frequency_max_hz"),
            "{bad}: {err}"
        );
    }
    ok(&rnpipe(
        &store,
        &["--set=study.source_frequency_max_hz=6000"],
        &["status"],
    ));
}

/// The options a table needs on the tiny grid (the rest take their defaults).
fn example_options(table: &str) -> &'static [&'static str] {
    match table {
        "wheelset.surface_velocity" => &["--frequency-hz", "200"],
        _ => &[],
    }
}

#[test]
fn every_public_table_is_described_by_its_layout() {
    let (_dir, store) = scratch_store();
    let two = [
        "--set=study.speeds_kmh=[300.0, 350.0]",
        "--set=study.bays_per_roughness_period=[1, 1]",
    ];
    ok(&tiny(&store, &two, &["build", "--no-plots"]));
    for t in rnpipe::study::public_tables() {
        let mut args = vec!["export", t.name, "--format", "json"];
        args.extend_from_slice(example_options(t.name));
        let v: serde_json::Value =
            serde_json::from_str(&ok(&tiny(&store, &two, &args))).expect("json");
        let columns: Vec<&str> = v["columns"]
            .as_array()
            .expect("columns")
            .iter()
            .map(|c| c.as_str().expect("a name"))
            .collect();
        let layout = &t.layout;
        for c in &columns {
            let described = match c.strip_suffix("im") {
                Some("") => columns.contains(&"re"),
                Some(x) if x.ends_with('_') => columns.contains(&format!("{x}re").as_str()),
                _ => layout.column(c).is_some(),
            };
            assert!(described, "{}: column {c} is not in its layout", t.name);
        }
        let bare_pair = columns.contains(&"re");
        assert_eq!(bare_pair, !layout.complex.is_empty(), "{}", t.name);
        let dims: Vec<usize> = layout
            .dims
            .iter()
            .map(|d| {
                columns
                    .iter()
                    .position(|c| *c == d.column)
                    .unwrap_or_else(|| panic!("{}: dimension {} is not a column", t.name, d.column))
            })
            .collect();
        if dims.is_empty() {
            continue;
        }
        let rows = v["rows"].as_array().expect("rows");
        assert!(!rows.is_empty(), "{}: no rows", t.name);
        let mut seen = std::collections::HashSet::new();
        for r in rows {
            let index: Vec<String> = dims.iter().map(|&i| r[i].to_string()).collect();
            assert!(
                seen.insert(index.clone()),
                "{}: the row at {index:?} of {:?} repeats",
                t.name,
                layout.dims
            );
        }
    }
}

/// A physical parameter beyond its plausible range (a test rig's 500 N wheel load, a concrete of
/// 50 MPa) is a warning; three decades beyond, or of the wrong sign, it is refused.
#[test]
fn implausible_values_are_warnings_and_impossible_ones_errors() {
    let (_dir, store) = scratch_store();
    for (set, field, range) in [
        (
            "wheelset.static_wheel_load_n=500.0",
            "wheelset.static_wheel_load_n",
            "[1000, 1e6]",
        ),
        (
            "track.slab_youngs_modulus_pa=5e7",
            "track.slab_youngs_modulus_pa",
            "[1e8, 1e12]",
        ),
    ] {
        let o = tiny(&store, &[&format!("--set={set}")], &["status"]);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(o.status.success(), "{set}: {err}");
        assert!(
            err.contains(&format!("`{field}`"))
                && err.contains(&format!("outside the plausible range {range}")),
            "{set}: {err}"
        );
    }
    for (set, field) in [
        (
            "wheelset.static_wheel_load_n=0.5",
            "wheelset.static_wheel_load_n",
        ),
        (
            "wheelset.static_wheel_load_n=-500.0",
            "wheelset.static_wheel_load_n",
        ),
        (
            "track.slab_youngs_modulus_pa=5e4",
            "track.slab_youngs_modulus_pa",
        ),
    ] {
        let o = tiny(&store, &[&format!("--set={set}")], &["status"]);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(2), "{set}: {err}");
        assert!(
            err.contains(&format!("`{field}`")) && err.contains("within 3 decades"),
            "{set}: {err}"
        );
    }
}

/// What is only unusual is said, not refused: a warning at load naming the field, the value and
/// its usual range, in the metadata of every node built under it, and in the report.
#[test]
fn unusual_values_are_warnings_recorded_in_the_metadata_and_the_report() {
    let (dir, store) = scratch_store();
    let sets = [
        "--set=track.pad_stiffness_n_per_m=3e9",
        "--set=air.sound_speed_m_per_s=300.0",
    ];
    let o = tiny(
        &store,
        &sets,
        &["build", "--only", "track.decay", "--no-plots"],
    );
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("warning: --set track.pad_stiffness_n_per_m=3e9: `track.pad_stiffness_n_per_m` = 3e9: outside the usual range [1e7, 1e9]"),
        "{err}"
    );
    assert!(
        err.contains("`air.sound_speed_m_per_s` = 300: outside the usual range [315, 360]"),
        "{err}"
    );
    let show: serde_json::Value =
        serde_json::from_str(&ok(&tiny(&store, &sets, &["show", "track.decay"]))).unwrap();
    let recorded: Vec<&str> = show["warnings"]
        .as_array()
        .expect("warnings")
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert_eq!(recorded.len(), 2, "{recorded:?}");
    assert!(
        recorded[0].contains("track.pad_stiffness_n_per_m")
            || recorded[1].contains("track.pad_stiffness_n_per_m")
    );
    let out = dir.path().join("out");
    ok(&tiny(
        &store,
        &sets,
        &["report", "--out", out.to_str().unwrap()],
    ));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let section = &md[md
        .find("## Values outside the usual range")
        .expect("the section")..];
    assert!(
        section
            .contains("| `track.pad_stiffness_n_per_m` | 3e9 | outside the usual range [1e7, 1e9]"),
        "{section}"
    );
    // Without unusual values: no warning, nothing recorded, no section.
    let (dir2, plain) = scratch_store();
    let o = tiny(
        &plain,
        &[],
        &["build", "--only", "track.decay", "--no-plots"],
    );
    assert!(!String::from_utf8_lossy(&o.stderr).contains("warning"));
    let show: serde_json::Value =
        serde_json::from_str(&ok(&tiny(&plain, &[], &["show", "track.decay"]))).unwrap();
    assert_eq!(show["warnings"], serde_json::json!([]));
    let out = dir2.path().join("out");
    ok(&tiny(
        &plain,
        &[],
        &["report", "--out", out.to_str().unwrap()],
    ));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(!md.contains("## Values outside the usual range"));
}

/// A user mesh whose contacts are not `wheelset.contact_spacing_m` apart (a test ring, a rig)
/// is modelled with the mesh's contacts, with a warning.
#[test]
fn a_mesh_with_its_own_contact_spacing_is_a_warning() {
    let (dir, store) = scratch_store();
    ok(&tiny(
        &store,
        &[],
        &["build", "--only", "wheelset.model", "--no-plots"],
    ));
    let mesh = exported_mesh(&store, &dir.path().join("w.msh"));
    let o = tiny(
        &store,
        &[&mesh, "--set=wheelset.contact_spacing_m=1.2"],
        &["status"],
    );
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("`wheelset.contact_spacing_m` = 1.2:")
            && err.contains("the mesh's contacts are used"),
        "{err}"
    );
}

/// The receivers' `track.noise_transfer` nodes are one batch (they share the track's waves):
/// built together, each table is the one built alone, to the bit, under the same key.
#[test]
fn receivers_built_together_equal_receivers_built_alone() {
    let receivers = "--set=receivers=[{name=\"near\",distance_m=7.5,height_above_rail_m=1.2},{name=\"far\",distance_m=25.0,height_above_rail_m=3.5}]";
    let parts = ["track.noise_transfer/near", "track.noise_transfer/far"];
    let (_together_dir, together) = scratch_store();
    let (_alone_dir, alone) = scratch_store();
    let mut both = vec!["build", "--no-plots"];
    for p in parts {
        both.extend(["--only", p]);
    }
    ok(&tiny(&together, &[receivers], &both));
    for p in parts {
        ok(&tiny(
            &alone,
            &[receivers],
            &["build", "--no-plots", "--only", p],
        ));
    }
    let meta = |store: &Path, node: &str| -> serde_json::Value {
        serde_json::from_str(&ok(&tiny(store, &[receivers], &["show", node]))).expect("JSON")
    };
    for p in parts {
        let (a, b) = (meta(&together, p), meta(&alone, p));
        assert_eq!(a["key"], b["key"], "{p}");
        assert_eq!(a["payload_blake3"], b["payload_blake3"], "{p}");
    }
}
