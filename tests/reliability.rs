//! Regressions of bad inputs found by trying the tool as a new user would: each is refused with
//! exit 2 naming the field, or handled, never a hang.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{ok, TINY};

/// Run rnpipe on the tiny study, killed (and the test failed) after `limit`.
fn bounded(store: &Path, args: &[&str], limit: Duration) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rnpipe"))
        .arg("--store")
        .arg(store)
        .args(TINY)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rnpipe runs");
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("rnpipe {args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().expect("output")
}

#[test]
fn plot_speeds_outside_the_study_are_refused_and_empty_ones_draw_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let minute = Duration::from_secs(120);
    ok(&bounded(&store, &["build", "--no-plots"], minute));
    for field in ["noise.plot_speeds_kmh", "wheel_radiation.plot_speeds_kmh"] {
        let set = format!("--set={field}=[123.0]");
        let o = bounded(&store, &[&set, "build", "--out", out], minute);
        assert_eq!(o.status.code(), Some(2), "{field}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(field) && err.contains("123"), "{err}");
    }
    // No per-speed figure asked for: the nodes are reused, the figures without data are
    // skipped with a message, and the build ends.
    let o = bounded(
        &store,
        &[
            "--set=noise.plot_speeds_kmh=[]",
            "--set=wheel_radiation.plot_speeds_kmh=[]",
            "build",
            "--out",
            out,
        ],
        minute,
    );
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no data, skipped"), "{err}");
}

#[test]
fn force_names_a_stage_or_node_and_roughness_wavelengths_are_unique() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    let minute = Duration::from_secs(60);
    let o = bounded(&store, &["build", "--dry-run", "--force", "nosuch"], minute);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--force nosuch") && err.contains("noise.history"),
        "{err}"
    );
    // A stage name and a node id are both accepted.
    for f in ["forces", "forces@350kmh"] {
        ok(&bounded(
            &store,
            &["build", "--dry-run", "--force", f],
            minute,
        ));
    }
    // A roughness table that gives one wavelength twice: exit 2, naming the file and both lines.
    let csv = dir.path().join("rough.csv");
    std::fs::write(
        &csv,
        "wavelength_m,rail_db,wheel_db\n0.1,0.0,0.0\n0.05,-3.0,-3.0\n0.1,1.0,1.0\n",
    )
    .unwrap();
    let set = format!("--set=roughness.table=\"{}\"", csv.display());
    let o = bounded(&store, &[&set, "status"], minute);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("rough.csv") && err.contains(":4") && err.contains("line 2"),
        "{err}"
    );
}

#[test]
fn sizes_beyond_any_physical_need_are_refused_before_work() {
    // The values that passed validation and then allocated gigabytes or ran for hours.
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    let cases = [
        (
            "track.numerics.plot_points=1000000000",
            "track.numerics.plot_points",
        ),
        (
            "track.numerics.decay_points_per_band=1000000000",
            "track.numerics.decay_points_per_band",
        ),
        ("wheelset.mesh_size_m=1e-6", "wheelset.mesh_size_m"),
        ("noise.beta_step_per_m=1e-9", "noise.beta_step_per_m"),
        (
            "track.numerics.beta_core_panel_per_m=1e-12",
            "track.numerics.beta_core_panel_per_m",
        ),
        (
            "radiation.receiver_step_per_m=1e-12",
            "radiation.receiver_step_per_m",
        ),
        (
            "radiation.evanescent_kappa_max_per_m=1e12",
            "radiation.evanescent_kappa_max_per_m",
        ),
        (
            "wheel_radiation.max_panel_m=1e-9",
            "wheel_radiation.max_panel_m",
        ),
        (
            "track.numerics.beta_max_per_m=1e12",
            "track.numerics.beta_max_per_m",
        ),
        (
            "track.numerics.beta_rel_tol=1e-300",
            "track.numerics.beta_rel_tol",
        ),
    ];
    for (set, field) in cases {
        let o = bounded(
            &store,
            &[&format!("--set={set}"), "status"],
            Duration::from_secs(60),
        );
        assert_eq!(o.status.code(), Some(2), "{set}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(field), "{set}: {err}");
    }
    let many: Vec<String> = (0..500).map(|i| format!("{}.0", -20 - 3 * i)).collect();
    let set = format!("--set=train.wheelset_positions_m=[{}]", many.join(","));
    let o = bounded(&store, &[&set, "status"], Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("train.wheelset_positions_m"));
    let o = bounded(&store, &["-j", "100000", "status"], Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--jobs"));
}

#[test]
fn set_errors_blame_the_set_and_out_of_range_numbers_are_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    let minute = Duration::from_secs(60);
    let o = bounded(&store, &["--set=foo.bar=1", "status"], minute);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--set foo.bar=1") && !err.contains("pipeline.toml"),
        "{err}"
    );
    for set in [
        "study.frequency_max_hz=1e400",
        "roughness.seed=123456789012345678901",
    ] {
        let o = bounded(&store, &[&format!("--set={set}"), "status"], minute);
        assert_eq!(o.status.code(), Some(2), "{set}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("out of range") && !err.contains("string"),
            "{set}: {err}"
        );
    }
}
