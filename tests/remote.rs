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

/// What the fault proxy does to the requests it relays.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Fault {
    /// Relay every request.
    None,
    /// Answer every odd-numbered request with a 500, unrelayed.
    Error500OnOdd,
    /// Relay, then send the response with half its body and close: a truncated download.
    TruncateBodies,
    /// Relay the first `n` requests, then close every connection unanswered: a server stopped.
    StopAfter(u64),
    /// Relay every request after a delay (ms).
    Slow(u64),
}

/// An HTTP proxy on loopback in front of the S3 server, injecting `Fault`s.
struct FaultProxy {
    port: u16,
    fault: std::sync::Arc<std::sync::Mutex<Fault>>,
    count: std::sync::Arc<std::sync::atomic::AtomicU64>,
}

/// One HTTP/1.1 message head and body from `r` (`None` at the end of the stream).
fn read_request(r: &mut impl std::io::Read) -> Option<Vec<u8>> {
    let mut buf = vec![];
    let mut byte = [0u8; 1];
    while !buf.ends_with(b"\r\n\r\n") {
        if r.read(&mut byte).ok()? == 0 {
            return None;
        }
        buf.push(byte[0]);
    }
    let head = String::from_utf8_lossy(&buf).to_ascii_lowercase();
    let len: usize = head
        .lines()
        .find_map(|l| l.strip_prefix("content-length:"))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(0);
    let mut body = vec![0u8; len];
    r.read_exact(&mut body).ok()?;
    buf.extend(body);
    Some(buf)
}

/// The request with `Connection: close`, so that the upstream answer ends at its end.
fn closing(request: &[u8]) -> Vec<u8> {
    let split = request.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    let head = String::from_utf8_lossy(&request[..split]);
    let mut out: Vec<String> = head
        .split("\r\n")
        .filter(|l| !l.to_ascii_lowercase().starts_with("connection:"))
        .map(str::to_string)
        .collect();
    out.push("Connection: close".into());
    let mut bytes = out.join("\r\n").into_bytes();
    bytes.extend_from_slice(&request[split..]);
    bytes
}

fn serve(
    mut client: std::net::TcpStream,
    upstream: u16,
    fault: &std::sync::Mutex<Fault>,
    count: &std::sync::atomic::AtomicU64,
) {
    use std::io::{Read, Write};
    while let Some(req) = read_request(&mut client) {
        let n = count.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
        let f = *fault.lock().unwrap();
        match f {
            Fault::Error500OnOdd if n % 2 == 1 => {
                let _ = client
                    .write_all(b"HTTP/1.1 500 Internal Server Error\r\nContent-Length: 0\r\n\r\n");
                continue;
            }
            Fault::StopAfter(k) if n > k => return,
            Fault::Slow(ms) => std::thread::sleep(std::time::Duration::from_millis(ms)),
            _ => {}
        }
        let Ok(mut up) = std::net::TcpStream::connect(("127.0.0.1", upstream)) else {
            return;
        };
        if up.write_all(&closing(&req)).is_err() {
            return;
        }
        let mut resp = vec![];
        let _ = up.read_to_end(&mut resp);
        let split = resp
            .windows(4)
            .position(|w| w == b"\r\n\r\n")
            .map_or(resp.len(), |p| p + 4);
        if f == Fault::TruncateBodies && resp.len() > split {
            let half = split + (resp.len() - split) / 2;
            let _ = client.write_all(&resp[..half]);
            return;
        }
        let head = String::from_utf8_lossy(&resp[..split]).to_ascii_lowercase();
        let framed = head.contains("content-length:") || head.contains("transfer-encoding:");
        if client.write_all(&resp).is_err() || !framed {
            return;
        }
    }
}

impl FaultProxy {
    fn start(upstream: u16) -> FaultProxy {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let port = listener.local_addr().unwrap().port();
        let fault = std::sync::Arc::new(std::sync::Mutex::new(Fault::None));
        let count = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
        let (f, c) = (fault.clone(), count.clone());
        std::thread::spawn(move || {
            for client in listener.incoming().flatten() {
                let (f, c) = (f.clone(), c.clone());
                std::thread::spawn(move || serve(client, upstream, &f, &c));
            }
        });
        FaultProxy { port, fault, count }
    }

    fn set(&self, f: Fault) {
        *self.fault.lock().unwrap() = f;
        self.count.store(0, std::sync::atomic::Ordering::SeqCst);
    }
}

/// Every object in a local store verifies (a consistent store), and how many there are.
fn verified_objects(store: &Path, env: &[(String, String)]) -> usize {
    let st = cmd(store, "", env, &["status"]);
    let out = String::from_utf8_lossy(&st.stdout).to_string();
    assert!(!out.contains("corrupt"), "{out}");
    out.lines().filter(|l| l.starts_with("fresh")).count()
}

/// A remote that answers 500s, truncates downloads, stops in the middle of a push and of a
/// pull, or is slow: push is idempotent and resumable, pull never imports an unverified object,
/// and the local stores stay consistent.
#[test]
fn remote_faults_are_survived() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("s3");
    let s3 = start_s3(&root, "rnpipe");
    let proxy = FaultProxy::start(s3);
    let env: Vec<(String, String)> = [
        ("AWS_ACCESS_KEY_ID", AK.to_string()),
        ("AWS_SECRET_ACCESS_KEY", SK.to_string()),
        ("AWS_REGION", "us-east-1".to_string()),
        ("AWS_ENDPOINT", format!("http://127.0.0.1:{}", proxy.port)),
        ("AWS_ALLOW_HTTP", "true".to_string()),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    let remote = "s3://rnpipe/faults";
    let a = dir.path().join("a");
    let nodes = build(&a, "", &env);
    let total = nodes.len();
    let lines_ending = |out: &str, end: &str| out.lines().filter(|l| l.ends_with(end)).count();

    // Stopped in the middle of a push: the push fails saying so; pushed again, it resumes.
    proxy.set(Fault::StopAfter(12));
    let t = std::time::Instant::now();
    let o = cmd(&a, remote, &env, &["store", "push"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        t.elapsed() < std::time::Duration::from_secs(120),
        "{:?}",
        t.elapsed()
    );
    let first = String::from_utf8_lossy(&o.stdout).to_string();
    let pushed = lines_ending(&first, "pushed");
    assert!(pushed > 0 && pushed < total, "{first}");
    assert!(
        first.contains("failed") && first.contains("skipped: the remote failed"),
        "{first}"
    );
    // Resumed through 500s on every other request: every object ends up there exactly once.
    proxy.set(Fault::Error500OnOdd);
    let again = ok(&cmd(&a, remote, &env, &["store", "push"]));
    assert_eq!(
        lines_ending(&again, "already on the remote"),
        pushed,
        "{again}"
    );
    assert_eq!(lines_ending(&again, "pushed"), total - pushed, "{again}");

    // Truncated downloads: nothing is imported, the store stays consistent.
    proxy.set(Fault::TruncateBodies);
    let b = dir.path().join("b");
    let o = cmd(&b, remote, &env, &["store", "pull"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert_eq!(verified_objects(&b, &env), 0);

    // Stopped in the middle of a pull: what arrived verifies; pulled again, it completes.
    proxy.set(Fault::StopAfter(6));
    let o = cmd(&b, remote, &env, &["store", "pull"]);
    assert_eq!(o.status.code(), Some(1));
    let partial = verified_objects(&b, &env);
    assert!(partial < total, "{partial}");
    proxy.set(Fault::Slow(50));
    ok(&cmd(&b, remote, &env, &["store", "pull"]));
    assert_eq!(verified_objects(&b, &env), total);
    // The payloads are the builder's.
    let keys = |r: &[(String, String, String)]| r.iter().map(|n| n.2.clone()).collect::<Vec<_>>();
    let reused = build(&b, "", &env);
    assert!(reused.iter().all(|n| n.1 == "reused"), "{reused:?}");
    assert_eq!(keys(&nodes), keys(&reused));
}

/// An `https://` remote goes through rustls: against a server that answers the TLS handshake
/// with plain text, the client sends its ClientHello, fails the handshake, and the build goes on
/// locally with a warning, never a panic.
#[test]
fn an_https_remote_handshakes_through_rustls() {
    use std::io::{Read, Write};
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let seen = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let counter = seen.clone();
    std::thread::spawn(move || {
        for mut conn in listener.incoming().flatten() {
            let mut hello = [0u8; 5];
            // A TLS record starts with content type 22 (handshake).
            if conn.read_exact(&mut hello).is_ok() && hello[0] == 22 {
                counter.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
            }
            let _ = conn.write_all(b"HTTP/1.1 400 Bad Request\r\n\r\n");
        }
    });
    let dir = tempfile::tempdir().unwrap();
    let remote = format!("https://127.0.0.1:{port}/library");
    let o = cmd(
        &dir.path().join("s"),
        &remote,
        &[],
        &["build", "--no-plots", "--only", "track.slab_modes"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("remote store unavailable"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        seen.load(std::sync::atomic::Ordering::SeqCst) >= 1,
        "no TLS ClientHello reached the server: {err}"
    );
}
