//! The node keys of the default and smoke studies, recorded in `tests/keys/`: a refactor that
//! changed one would leave every existing store stale. A change that is meant to alter keys (a
//! stage version, a new parameter) records them anew, and says so in its commit:
//! `RNPIPE_RECORD_KEYS=1 cargo test --release --test keys`.

use std::path::Path;
use std::process::Command;

fn keys(profile: Option<&str>) -> String {
    let dir = tempfile::tempdir().unwrap();
    let mut c = Command::new(env!("CARGO_BIN_EXE_rnpipe"));
    c.arg("--store").arg(dir.path().join("store"));
    c.arg("status").args(["--format", "json"]);
    if let Some(p) = profile {
        c.args(["--profile", p]);
    }
    let o = c.output().expect("rnpipe runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let nodes: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut lines: Vec<String> = nodes
        .as_array()
        .unwrap()
        .iter()
        .map(|n| {
            format!(
                "{} {}",
                n["node"].as_str().unwrap(),
                n["key"].as_str().unwrap()
            )
        })
        .collect();
    lines.sort();
    lines.join("\n") + "\n"
}

fn check(name: &str, profile: Option<&str>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/keys")
        .join(format!("{name}.txt"));
    let now = keys(profile);
    if std::env::var("RNPIPE_RECORD_KEYS").as_deref() == Ok("1") {
        std::fs::write(&path, &now).unwrap();
        return;
    }
    let recorded = std::fs::read_to_string(&path).unwrap();
    let (a, b): (Vec<&str>, Vec<&str>) = (recorded.lines().collect(), now.lines().collect());
    let changed: Vec<String> = a
        .iter()
        .filter(|l| !b.contains(l))
        .map(|l| format!("recorded {l}"))
        .chain(
            b.iter()
                .filter(|l| !a.contains(l))
                .map(|l| format!("now      {l}")),
        )
        .collect();
    assert!(
        changed.is_empty(),
        "node keys of the {name} study changed (stores built before are stale):\n{}",
        changed.join("\n")
    );
}

#[test]
fn node_keys_of_the_default_study_are_the_recorded_ones() {
    check("default", None);
}

#[test]
fn node_keys_of_the_smoke_study_are_the_recorded_ones() {
    check("smoke", Some("smoke"));
}
