//! What the store promises, through the real CLI: nothing trusted unverified (an artifact is
//! checked against its key, metadata and payload hashes before reuse, not only against its
//! sidecar), a read-only store can be read, and concurrent builds and collections on one store
//! neither compute a node twice nor remove what a build needs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

mod common;
use common::{ok, report_nodes, TINY};

/// rnpipe on the tiny study with `store`, the `extra` settings and the command `args`.
fn command(store: &Path, extra: &[&str], args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rnpipe"));
    c.arg("--store")
        .arg(store)
        .env_remove("RNPIPE_REMOTE")
        .args(TINY)
        .args(extra)
        .args(args);
    c
}

fn rnpipe(store: &Path, extra: &[&str], args: &[&str]) -> Output {
    command(store, extra, args).output().expect("rnpipe runs")
}

/// `(node, action, key)` of a build of the tiny study.
fn build(store: &Path, extra: &[&str]) -> Vec<(String, String, String)> {
    report_nodes(&ok(&rnpipe(
        store,
        extra,
        &["build", "--no-plots", "--report", "json"],
    )))
}

fn object(store: &Path, key: &str) -> PathBuf {
    store
        .join("objects")
        .join(&key[..2])
        .join(format!("{key}.mcap"))
}

/// Write `bytes` as the object of `key` with a matching sidecar, as a careless copy or a
/// malicious edit would.
fn plant(store: &Path, key: &str, bytes: &[u8]) {
    let path = object(store, key);
    std::fs::write(&path, bytes).unwrap();
    let mut sidecar = path.into_os_string();
    sidecar.push(".b3");
    std::fs::write(sidecar, blake3::hash(bytes).to_hex().as_bytes()).unwrap();
}

fn payload_hash(store: &Path, node: &str) -> String {
    let v: serde_json::Value =
        serde_json::from_str(&ok(&rnpipe(store, &[], &["show", node]))).unwrap();
    v["payload_blake3"].as_str().unwrap().to_string()
}

fn key_of<'a>(nodes: &'a [(String, String, String)], node: &str) -> &'a str {
    &nodes.iter().find(|n| n.0 == node).unwrap().2
}

#[test]
fn corruption_behind_a_recomputed_checksum_is_found_and_rebuilt() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("store");
    let first = build(&s, &[]);
    let before: Vec<(String, String)> = ["track.decay", "track.slab_modes", "track.sstf"]
        .iter()
        .map(|n| (n.to_string(), payload_hash(&s, n)))
        .collect();
    // A changed hex digit of the recorded payload hash in the metadata.
    let decay = key_of(&first, "track.decay");
    let mut bytes = std::fs::read(object(&s, decay)).unwrap();
    let h = before[0].1.as_bytes();
    let at = bytes.windows(h.len()).position(|w| w == h).unwrap();
    bytes[at] = if bytes[at] == b'0' { b'1' } else { b'0' };
    plant(&s, decay, &bytes);
    // A flipped byte inside the compressed payload.
    let modes = key_of(&first, "track.slab_modes");
    let mut bytes = std::fs::read(object(&s, modes)).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x10;
    plant(&s, modes, &bytes);
    // Another key's file and sidecar copied over this one's.
    let sstf = key_of(&first, "track.sstf");
    let other = std::fs::read(object(&s, key_of(&first, "track.rstf"))).unwrap();
    plant(&s, sstf, &other);

    let st = ok(&rnpipe(&s, &[], &["status"]));
    for (node, _) in &before {
        let line = st
            .lines()
            .find(|l| l.split_whitespace().nth(1) == Some(node))
            .unwrap();
        assert!(
            line.starts_with("stale") && line.contains("corrupt"),
            "{line}"
        );
    }
    assert_eq!(
        st.lines().filter(|l| l.starts_with("fresh")).count(),
        first.len() - 3,
        "{st}"
    );
    let o = rnpipe(&s, &[], &["build", "--no-plots", "--report", "json"]);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    let again = report_nodes(&ok(&o));
    for n in &again {
        let want = if before.iter().any(|b| b.0 == n.0) {
            "built"
        } else {
            "reused"
        };
        assert_eq!(n.1, want, "{} ({err})", n.0);
    }
    assert_eq!(err.matches("moved to quarantine").count(), 3, "{err}");
    for (node, hash) in &before {
        assert_eq!(&payload_hash(&s, node), hash, "{node}");
    }
    assert_eq!(std::fs::read_dir(s.join("quarantine")).unwrap().count(), 3);
}

#[test]
fn the_report_fails_on_an_unreadable_artifact_and_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("store");
    let first = build(&s, &[]);
    let key = key_of(&first, "noise@350kmh").to_string();
    let mut bytes = std::fs::read(object(&s, &key)).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x01;
    plant(&s, &key, &bytes);
    let out = dir.path().join("out");
    let o = rnpipe(&s, &[], &["report", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("noise@350kmh") && err.contains("corrupt") && err.contains("rnpipe build"),
        "{err}"
    );
    assert!(!out.join("index.html").exists());
    // Quarantined: the next build rebuilds it and the report is whole again.
    let again = build(&s, &[]);
    assert_eq!(
        again.iter().find(|n| n.0 == "noise@350kmh").unwrap().1,
        "built"
    );
    ok(&rnpipe(
        &s,
        &[],
        &["report", "--out", out.to_str().unwrap()],
    ));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("| 7.5m_3.5m | rnpipe |") || md.contains("Pass-by"),
        "{md}"
    );
}

#[test]
fn an_object_replaced_by_a_directory_is_called_corrupt_quarantined_and_rebuilt() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("store");
    let first = build(&s, &[]);
    let key = key_of(&first, "track.decay").to_string();
    let path = object(&s, &key);
    std::fs::remove_file(&path).unwrap();
    std::fs::create_dir(&path).unwrap();
    std::fs::write(path.join("stray"), b"x").unwrap();
    let st = ok(&rnpipe(&s, &[], &["status"]));
    let line = st.lines().find(|l| l.contains("track.decay")).unwrap();
    assert!(
        line.contains("corrupt") && line.contains("directory") && !line.contains("removed"),
        "{line}"
    );
    let again = build(&s, &[]);
    assert_eq!(
        again.iter().find(|n| n.0 == "track.decay").unwrap().1,
        "built"
    );
    assert!(path.is_file(), "the artifact is a file again");
    let quarantined: Vec<_> = std::fs::read_dir(s.join("quarantine"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(
        quarantined.iter().any(|n| n.starts_with(&key)),
        "{quarantined:?}"
    );
    let st = ok(&rnpipe(&s, &[], &["status"]));
    assert!(st.lines().all(|l| l.starts_with("fresh")), "{st}");
}

/// On a read-only store nothing is moved or removed, and nothing says it was.
#[test]
fn a_read_only_store_reports_damage_without_claiming_to_have_moved_or_removed_anything() {
    if uid() != 0 {
        return; // a read-only bind mount needs root; the permissions case is tested above
    }
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("store");
    let first = build(&s, &[]);
    // Artifacts the tiny study does not reference, for gc to want to remove.
    build(&s, &["--set=study.speeds_kmh=[300.0]"]);
    let key = key_of(&first, "noise@350kmh").to_string();
    let mut bytes = std::fs::read(object(&s, &key)).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x01;
    plant(&s, &key, &bytes);
    let ro = dir.path().join("ro");
    let _mount = ReadOnlyMount::new(&s, &ro).expect("root can bind-mount read-only");
    let out = dir.path().join("out");
    let o = rnpipe(&ro, &[], &["report", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("noise@350kmh") && err.contains("left in place") && err.contains("read-only"),
        "{err}"
    );
    assert!(!err.contains("moved to quarantine"), "{err}");
    assert!(object(&ro, &key).is_file(), "nothing was moved");
    let o = rnpipe(&ro, &[], &["gc"]);
    assert_ne!(o.status.code(), Some(0));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(!said.contains("removed"), "gc claimed a removal: {said}");
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("read-only"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A bind mount of `from` at `to`, read-only, removed on drop (root only).
struct ReadOnlyMount(PathBuf);

impl ReadOnlyMount {
    fn new(from: &Path, to: &Path) -> Option<Self> {
        std::fs::create_dir_all(to).unwrap();
        let run = |args: &[&str]| {
            Command::new("mount")
                .args(args)
                .stderr(Stdio::null())
                .status()
                .is_ok_and(|s| s.success())
        };
        let (f, t) = (from.to_str().unwrap(), to.to_str().unwrap());
        if !run(&["--bind", f, t]) {
            return None;
        }
        let m = ReadOnlyMount(to.to_path_buf());
        run(&["-o", "remount,bind,ro", t]).then_some(m)
    }
}

impl Drop for ReadOnlyMount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_read_only_store_is_read_without_lock_files() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("store");
    let first = build(&s, &[]);
    let ro = dir.path().join("ro");
    let _mount = if uid() == 0 {
        Some(ReadOnlyMount::new(&s, &ro).expect("root can bind-mount read-only"))
    } else {
        // Permissions bind a user who is not root.
        let st = Command::new("cp")
            .arg("-a")
            .arg(&s)
            .arg(&ro)
            .status()
            .unwrap();
        assert!(st.success());
        let st = Command::new("chmod")
            .args(["-R", "a-w"])
            .arg(&ro)
            .status()
            .unwrap();
        assert!(st.success());
        None
    };
    assert!(
        std::fs::write(ro.join("probe"), b"x").is_err(),
        "not read-only"
    );
    let st = ok(&rnpipe(&ro, &[], &["status"]));
    assert_eq!(
        st.lines().filter(|l| l.starts_with("fresh")).count(),
        first.len(),
        "{st}"
    );
    let csv = ok(&rnpipe(&ro, &[], &["export", "noise.overall"]));
    assert!(
        csv.starts_with("speed_kmh") || csv.contains("total"),
        "{csv}"
    );
    let again = build(&ro, &[]);
    assert!(again.iter().all(|n| n.1 == "reused"), "{again:?}");
    // Building anything new is refused, saying why.
    let o = rnpipe(
        &ro,
        &["--set=study.speeds_kmh=[300.0]"],
        &["build", "--no-plots"],
    );
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("read-only"), "{err}");
    let o = rnpipe(&ro, &[], &["clean"]);
    assert_ne!(o.status.code(), Some(0));
}

fn uid() -> u32 {
    let out = Command::new("id").arg("-u").output().unwrap();
    String::from_utf8_lossy(&out.stdout).trim().parse().unwrap()
}

fn spawn(store: &Path, extra: &[&str], args: &[&str]) -> std::process::Child {
    command(store, extra, args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Two builds of one study at once compute every node once: the second waits on the first's
/// lock for the node and reuses its artifact. Three different studies at once on one store all
/// finish with the payloads of a build alone.
#[test]
fn concurrent_builds_compute_each_node_once() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("store");
    let args = ["-j", "1", "build", "--no-plots", "--report", "json"];
    let (a, b) = (spawn(&s, &[], &args), spawn(&s, &[], &args));
    let ra = report_nodes(&ok(&a.wait_with_output().unwrap()));
    let rb = report_nodes(&ok(&b.wait_with_output().unwrap()));
    let built = ra.iter().chain(&rb).filter(|n| n.1 == "built").count();
    assert_eq!(built, ra.len(), "{ra:?}\n{rb:?}");

    let studies: [&[&str]; 3] = [
        &["--set=study.speeds_kmh=[300.0]"],
        &["--set=study.speeds_kmh=[250.0]"],
        &[
            "--set=study.speeds_kmh=[300.0]",
            "--set=noise.history_step_s=0.005",
        ],
    ];
    let children: Vec<_> = studies.iter().map(|x| spawn(&s, x, &args)).collect();
    let reports: Vec<_> = children
        .into_iter()
        .map(|c| report_nodes(&ok(&c.wait_with_output().unwrap())))
        .collect();
    let alone = dir.path().join("alone");
    for (x, r) in studies.iter().zip(&reports) {
        let solo = build(&alone, x);
        for n in r {
            assert_eq!(Some(&n.2), solo.iter().find(|m| m.0 == n.0).map(|m| &m.2));
        }
        for node in [
            "forces@300kmh",
            "noise@250kmh",
            "noise.history@300kmh/7.5m_1.2m",
        ] {
            if r.iter().any(|n| n.0 == node) {
                let rnode = |st: &Path| {
                    let v: serde_json::Value =
                        serde_json::from_str(&ok(&rnpipe(st, x, &["show", node]))).unwrap();
                    v["payload_blake3"].as_str().unwrap().to_string()
                };
                assert_eq!(rnode(&s), rnode(&alone), "{node}");
            }
        }
    }
}

/// A collection started during a build waits for it, so the build finds every input it needs;
/// afterwards it removes what the kept configuration does not name.
#[test]
fn gc_waits_for_a_running_build() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("store");
    build(&s, &[]);
    let other = ["--set=study.speeds_kmh=[300.0]"];
    let b = spawn(&s, &other, &["-j", "1", "build", "--no-plots"]);
    std::thread::sleep(std::time::Duration::from_millis(300));
    let g = rnpipe(&s, &[], &["gc"]);
    let bo = b.wait_with_output().unwrap();
    ok(&bo);
    let gerr = String::from_utf8_lossy(&g.stderr);
    assert!(gerr.contains("waiting for the builds"), "{gerr}");
    let removed = ok(&g);
    let last = removed.lines().last().unwrap_or_default();
    let n: usize = last.split_whitespace().nth(1).unwrap().parse().unwrap();
    assert!(last.starts_with("removed") && n > 0, "{removed}");
    // The kept study is whole.
    assert!(build(&s, &[]).iter().all(|n| n.1 == "reused"));
}
