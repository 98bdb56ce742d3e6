//! Shared by the integration tests: the tiny grid every CLI test runs on.

/// The smoke profile, shrunk further so that each cold build takes seconds.
#[allow(dead_code)]
pub const TINY: [&str; 7] = [
    "--profile=smoke",
    "--set=study.frequency_max_hz=300.0",
    "--set=study.speeds_kmh=[350.0]",
    "--set=study.bays_per_roughness_period=[1]",
    "--set=track.numerics.plot_speeds_kmh=[0.0]",
    "--set=track.numerics.plot_points=6",
    "--set=track.numerics.decay_points_per_band=1",
];

/// The standard output of a command that must have succeeded (else a panic with both streams).
#[allow(dead_code)]
pub fn ok(o: &std::process::Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    // An export's CSV header comment (`# rnpipe export TABLE; units: ...`, checked by
    // `cli::exports_carry_their_units`) is left out: the tables read from their header line.
    match out.strip_prefix("# rnpipe export ") {
        Some(rest) => rest
            .split_once('\n')
            .map_or(String::new(), |(_, t)| t.to_string()),
        None => out,
    }
}

/// `(node, action, key)` of every node of a `build --report json` report.
#[allow(dead_code)]
pub fn report_nodes(json: &str) -> Vec<(String, String, String)> {
    let v: serde_json::Value = serde_json::from_str(json).expect("json report");
    v["nodes"]
        .as_array()
        .expect("nodes")
        .iter()
        .map(|n| {
            let s = |k: &str| n[k].as_str().expect("string field").to_string();
            (s("node"), s("action"), s("key"))
        })
        .collect()
}

/// A fresh temporary folder and the store path inside it (the folder lives as long as the
/// returned guard).
#[allow(dead_code)]
pub fn scratch_store() -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let store = dir.path().join("store");
    (dir, store)
}

/// The standard error of a command that must have been refused as bad input (exit 2), and
/// that names every one of `needles`; else a panic with the streams.
#[allow(dead_code)]
pub fn refused(o: &std::process::Output, needles: &[&str]) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(
        o.status.code(),
        Some(2),
        "stdout:\n{}\nstderr:\n{err}",
        String::from_utf8_lossy(&o.stdout)
    );
    for n in needles {
        assert!(err.contains(n), "{n:?} not in:\n{err}");
    }
    err
}
