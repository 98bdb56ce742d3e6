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
