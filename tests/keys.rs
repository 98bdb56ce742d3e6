//! The node keys of the default and smoke studies, recorded in `tests/keys/`: a refactor that
//! changed one would leave every existing store stale. A change that is meant to alter keys (a
//! stage version, a new parameter) records them anew, and says so in its commit:
//! `RNPIPE_RECORD_KEYS=1 cargo test --release --test keys`.
//!
//! The converse is recorded too: the arrays (name, dtype, unit, axes) of every artifact of the
//! smoke study. A node whose key did not change must hold the arrays it held, or a store built
//! before would hand the new code artifacts it cannot read: a payload changed without a stage
//! version bump fails here.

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

fn recorded(file: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/keys")
        .join(file)
}

fn recording() -> bool {
    std::env::var("RNPIPE_RECORD_KEYS").as_deref() == Ok("1")
}

fn rnpipe(store: &Path, args: &[&str]) -> Vec<u8> {
    let o = Command::new(env!("CARGO_BIN_EXE_rnpipe"))
        .arg("--store")
        .arg(store)
        .args(["--profile", "smoke"])
        .args(args)
        .output()
        .expect("rnpipe runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o.stdout
}

/// `node key name:dtype:unit:axes ...` per node of the smoke study, built in a fresh store.
fn array_schemas() -> Vec<(String, String, String)> {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    rnpipe(&store, &["build", "--no-plots"]);
    let status: serde_json::Value =
        serde_json::from_slice(&rnpipe(&store, &["status", "--format", "json"])).unwrap();
    let mut rows: Vec<(String, String, String)> = status
        .as_array()
        .unwrap()
        .iter()
        .map(|n| {
            let node = n["node"].as_str().unwrap().to_string();
            let shown: serde_json::Value =
                serde_json::from_slice(&rnpipe(&store, &["show", &node])).unwrap();
            let arrays: Vec<String> = shown["arrays"]
                .as_array()
                .unwrap()
                .iter()
                .map(|a| {
                    let axes: Vec<&str> = a["axes"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|x| x.as_str().unwrap())
                        .collect();
                    format!(
                        "{}:{}:{}:{}",
                        a["name"].as_str().unwrap(),
                        a["dtype"].as_str().unwrap(),
                        a["unit"].as_str().unwrap_or(""),
                        axes.join(",")
                    )
                })
                .collect();
            (
                node,
                n["key"].as_str().unwrap().to_string(),
                arrays.join(" "),
            )
        })
        .collect();
    rows.sort();
    rows
}

fn check(name: &str, profile: Option<&str>) {
    let path = recorded(&format!("{name}.txt"));
    let now = keys(profile);
    if recording() {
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

#[test]
fn a_node_whose_key_did_not_change_holds_the_arrays_it_held() {
    let path = recorded("smoke-arrays.txt");
    let now = array_schemas();
    if recording() {
        let text: String = now
            .iter()
            .map(|(n, k, a)| format!("{n} {k} {a}\n"))
            .collect();
        std::fs::write(&path, text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap();
    let before: std::collections::HashMap<(&str, &str), &str> = text
        .lines()
        .map(|l| {
            let mut it = l.splitn(3, ' ');
            let (n, k) = (it.next().unwrap(), it.next().unwrap());
            ((n, k), it.next().unwrap_or(""))
        })
        .collect();
    let changed: Vec<String> = now
        .iter()
        .filter_map(|(n, k, a)| {
            let old = before.get(&(n.as_str(), k.as_str()))?;
            (old != a).then(|| format!("{n} (key {k}):\n  recorded {old}\n  now      {a}"))
        })
        .collect();
    assert!(
        changed.is_empty(),
        "artifacts changed under an unchanged key (bump the stage's version):\n{}",
        changed.join("\n")
    );
}
