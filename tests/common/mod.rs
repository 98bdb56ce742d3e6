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
    String::from_utf8_lossy(&o.stdout).into_owned()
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
