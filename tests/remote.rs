//! Shared stores: a remote store behind the local one, through the real CLI, against a
//! shared folder (`file://`) and a real S3-compatible server (`s3s-fs`) on loopback.
//!
//! A build on one machine, `store push`, a build on a fresh machine reuses every node
//! from the remote; a flipped byte in a remote object is detected on download and that node alone
//! is rebuilt; uploads are put-if-absent (a second push writes nothing), concurrent pushes are
//! safe.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::{ok, report_nodes, TINY};

const AK: &str = "rnpipe-test";
const SK: &str = "rnpipe-test-secret";

fn cmd(store: &Path, remote: &str, env: &[(String, String)], args: &[&str]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rnpipe"));
    c.arg("--store").arg(store).arg("--remote").arg(remote);
    c.env_remove("RNPIPE_REMOTE");
    for (k, v) in env {
        c.env(k, v);
    }
    c.args(TINY).args(args);
    c.output().expect("rnpipe runs")
}

/// `(node, action)` of a build.
fn build(store: &Path, remote: &str, env: &[(String, String)]) -> Vec<(String, String, String)> {
    let out = ok(&cmd(
        store,
        remote,
        env,
        &["build", "--no-plots", "--report", "json"],
    ));
    report_nodes(&out)
}

/// Build on a first machine, push; a fresh machine pulls everything; a corrupted remote object
/// is rebuilt. Shared by the folder and the S3 test.
fn share_and_corrupt(
    dir: &Path,
    remote: &str,
    env: &[(String, String)],
    object: impl Fn(&str) -> PathBuf,
) {
    let a = dir.join("machine-a");
    let first = build(&a, "", env);
    assert!(first.iter().all(|n| n.1 == "built"), "{first:?}");
    let pushed = ok(&cmd(&a, remote, env, &["store", "push"]));
    assert_eq!(
        pushed.lines().filter(|l| l.ends_with("pushed")).count(),
        first.len(),
        "{pushed}"
    );
    // Put-if-absent: a second push writes nothing.
    let again = ok(&cmd(&a, remote, env, &["store", "push"]));
    assert!(
        again.lines().all(|l| l.ends_with("already on the remote")),
        "{again}"
    );
    // A fresh machine: status says every node is on the remote; a build computes none.
    let b = dir.join("machine-b");
    let st = ok(&cmd(&b, remote, env, &["status"]));
    assert!(
        st.lines()
            .all(|l| l.ends_with("on the remote: a build pulls it")),
        "{st}"
    );
    let second = build(&b, remote, env);
    assert!(second.iter().all(|n| n.1 == "pulled"), "{second:?}");
    let keys = |r: &[(String, String, String)]| r.iter().map(|n| n.2.clone()).collect::<Vec<_>>();
    assert_eq!(keys(&first), keys(&second));
    // ... and then reuses them locally.
    assert!(build(&b, remote, env).iter().all(|n| n.1 == "reused"));
    // A flipped byte in one remote object: detected on download, that node rebuilt, the rest
    // pulled; the rebuilt payload equals the original.
    let victim = first
        .iter()
        .find(|n| n.0 == "track.decay")
        .unwrap()
        .2
        .clone();
    let path = object(&victim);
    let mut bytes = std::fs::read(&path).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x01;
    std::fs::write(&path, &bytes).unwrap();
    let c = dir.join("machine-c");
    let o = cmd(
        &c,
        remote,
        env,
        &["build", "--no-plots", "--report", "json"],
    );
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    let out = ok(&o);
    assert!(stderr.contains("failed verification"), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for n in v["nodes"].as_array().unwrap() {
        let want = if n["node"] == "track.decay" {
            "built"
        } else {
            "pulled"
        };
        assert_eq!(n["action"], want, "{}", n["node"]);
    }
    let show = |s: &Path| -> serde_json::Value {
        serde_json::from_str(&ok(&cmd(s, "", env, &["show", "track.decay"]))).unwrap()
    };
    assert_eq!(show(&a)["payload_blake3"], show(&c)["payload_blake3"]);
    // `store pull` on a fresh store reports the corrupt object and leaves it out.
    let d = dir.join("machine-d");
    let o = cmd(&d, remote, env, &["store", "pull"]);
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.lines()
            .any(|l| l.contains("track.decay") && l.contains("corrupt")),
        "{out}"
    );
    assert_eq!(
        out.lines().filter(|l| l.ends_with("pulled")).count(),
        first.len() - 1,
        "{out}"
    );
    // Pushing again verifies what is there and replaces the corrupt object alone; a fresh
    // machine then pulls every node.
    let repair = ok(&cmd(&a, remote, env, &["store", "push"]));
    for l in repair.lines() {
        let want = if l.contains(" track.decay ") {
            "replaced a corrupt remote object"
        } else {
            "already on the remote"
        };
        assert!(l.ends_with(want), "{repair}");
    }
    let e = build(&dir.join("machine-e"), remote, env);
    assert!(e.iter().all(|n| n.1 == "pulled"), "{e:?}");
}

#[test]
fn a_missing_shared_folder_is_an_error_not_a_new_library() {
    let dir = tempfile::tempdir().unwrap();
    let remote = format!("file://{}", dir.path().join("typo").display());
    let o = cmd(&dir.path().join("s"), &remote, &[], &["store", "push"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("typo") && err.contains("does not exist"),
        "{err}"
    );
    assert!(!dir.path().join("typo").exists());
}

#[test]
fn shared_folder_remote() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("team-library");
    std::fs::create_dir(&root).unwrap();
    let remote = format!("file://{}", root.display());
    share_and_corrupt(dir.path(), &remote, &[], |key| {
        root.join("objects")
            .join(&key[..2])
            .join(format!("{key}.mcap"))
    });
}

/// Two machines push the same artifacts to one folder at once: both succeed, every object is
/// intact (each key written once, the other push finds it there).
#[test]
fn concurrent_pushes_to_a_shared_folder() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("team-library");
    std::fs::create_dir(&root).unwrap();
    let remote = format!("file://{}", root.display());
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    build(&a, "", &[]);
    build(&b, "", &[]);
    let spawn = |s: &Path| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_rnpipe"));
        c.arg("--store")
            .arg(s)
            .arg("--remote")
            .arg(&remote)
            .args(TINY)
            .args(["store", "push"])
            .stdout(std::process::Stdio::null());
        c.spawn().unwrap()
    };
    let (mut pa, mut pb) = (spawn(&a), spawn(&b));
    assert!(pa.wait().unwrap().success() && pb.wait().unwrap().success());
    let fresh = dir.path().join("fresh");
    let r = build(&fresh, &remote, &[]);
    assert!(r.iter().all(|n| n.1 == "pulled"), "{r:?}");
}

/// Two builds at once on one shared folder (the store itself, as two teammates or two Slurm
/// tasks use it): both succeed, every artifact verifies (a third build reuses every node) and
/// the payloads are those of a build alone.
#[test]
fn two_builds_at_once_on_one_shared_folder() {
    let dir = tempfile::tempdir().unwrap();
    let shared = dir.path().join("shared");
    let spawn = || {
        let mut c = Command::new(env!("CARGO_BIN_EXE_rnpipe"));
        c.arg("--store")
            .arg(&shared)
            .env_remove("RNPIPE_REMOTE")
            .args(TINY)
            .args(["-j", "1", "build", "--no-plots"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped());
        c.spawn().unwrap()
    };
    let (pa, pb) = (spawn(), spawn());
    for p in [pa, pb] {
        let o = p.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let again = build(&shared, "", &[]);
    assert!(again.iter().all(|n| n.1 == "reused"), "{again:?}");
    let alone = dir.path().join("alone");
    build(&alone, "", &[]);
    let hash = |store: &Path, node: &str| -> String {
        let v: serde_json::Value =
            serde_json::from_str(&ok(&cmd(store, "", &[], &["show", node]))).unwrap();
        v["payload_blake3"].as_str().unwrap().to_string()
    };
    for (node, _, _) in &again {
        assert_eq!(hash(&shared, node), hash(&alone, node), "{node}");
    }
}

/// An S3-compatible server (s3s-fs) on loopback with authentication, in this process.
fn start_s3(root: &Path, bucket: &str) -> u16 {
    std::fs::create_dir_all(root.join(bucket)).unwrap();
    let fs = s3s_fs::FileSystem::new(root).unwrap();
    let mut b = s3s::service::S3ServiceBuilder::new(fs);
    b.set_auth(s3s::auth::SimpleAuth::from_single(AK, SK));
    let service = b.build();
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    listener.set_nonblocking(true).unwrap();
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .unwrap();
        rt.block_on(async move {
            let listener = tokio::net::TcpListener::from_std(listener).unwrap();
            let http =
                hyper_util::server::conn::auto::Builder::new(hyper_util::rt::TokioExecutor::new());
            loop {
                let Ok((socket, _)) = listener.accept().await else {
                    continue;
                };
                let conn = http
                    .serve_connection(hyper_util::rt::TokioIo::new(socket), service.clone())
                    .into_owned();
                tokio::spawn(async move {
                    let _ = conn.await;
                });
            }
        });
    });
    port
}

#[test]
fn s3_remote_on_loopback() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("s3");
    let port = start_s3(&root, "rnpipe");
    let env: Vec<(String, String)> = [
        ("AWS_ACCESS_KEY_ID", AK.to_string()),
        ("AWS_SECRET_ACCESS_KEY", SK.to_string()),
        ("AWS_REGION", "us-east-1".to_string()),
        ("AWS_ENDPOINT", format!("http://127.0.0.1:{port}")),
        ("AWS_ALLOW_HTTP", "true".to_string()),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    share_and_corrupt(dir.path(), "s3://rnpipe/team/library", &env, |key| {
        root.join("rnpipe")
            .join("team/library/objects")
            .join(&key[..2])
            .join(format!("{key}.mcap"))
    });
}
