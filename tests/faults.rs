//! Injected faults in the store's write path ([`rnpipe::store::faults`]): for every N, the N-th
//! write, fsync, rename or lock of a build fails with ENOSPC, EACCES or EIO in turn. Each time
//! the build reports the failure (the node and the OS error), leaves no partial or unverifiable
//! object under a real name and no temporary file, and the next build without the fault
//! completes with the payloads of a clean build.
//!
//! The sweep runs node by node on the tiny study: node k is removed from a complete store and
//! rebuilt alone (`--only k`, its inputs reused), so every operation of that build, those on
//! its inputs (locks, references) and its own, is failed in turn. By default a few nodes of
//! every kind; `RNPIPE_FAULT_NODES=all` sweeps every node (`scripts/reliability`).

use rnpipe::runner::{self, Action, BuildOptions, BuildReport, Graph, Silent};
use rnpipe::store::faults::FaultPlan;
use rnpipe::store::Store;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

mod common;
use common::TINY;

fn graph() -> Graph {
    let profile = TINY[0].strip_prefix("--profile=").unwrap();
    let sets: Vec<String> = TINY[1..]
        .iter()
        .map(|s| s.strip_prefix("--set=").unwrap().to_string())
        .collect();
    let study = rnpipe::study::load(None, Some(profile), &sets).expect("tiny study");
    rnpipe::study::graph(&study).expect("graph")
}

fn try_build(graph: &Graph, store: &Store, only: &[String]) -> Result<BuildReport, String> {
    let opts = BuildOptions {
        jobs: 1,
        only: only.to_vec(),
        ..BuildOptions::default()
    };
    runner::build(graph, store, &opts, &Silent).map_err(|e| e.to_string())
}

fn build(graph: &Graph, store: &Store, only: &[String]) -> BuildReport {
    try_build(graph, store, only).expect("build runs")
}

/// What a failed build says: the message of its one failed node (with the node), or the error
/// that stopped it before any node (taking the store's lock).
fn failure(r: Result<BuildReport, String>, context: &str) -> String {
    let r = match r {
        Ok(r) => r,
        Err(e) => return e,
    };
    let failed: Vec<_> = r
        .nodes
        .iter()
        .filter(|x| matches!(x.action, Action::Failed))
        .collect();
    assert_eq!(failed.len(), 1, "{context}: {r:?}");
    format!(
        "{}: {}",
        failed[0].node,
        failed[0].message.as_deref().unwrap_or_default()
    )
}

fn remove(store: &Store, key: &str) {
    let path = store.object_path(key);
    std::fs::remove_file(&path).unwrap();
    let mut b3 = path.into_os_string();
    b3.push(".b3");
    std::fs::remove_file(b3).unwrap();
}

/// Every object verifies and no temporary file is left.
fn assert_consistent(store: &Store, context: &str) {
    for o in store.list().unwrap() {
        let key = o
            .key
            .as_deref()
            .unwrap_or_else(|| panic!("{context}: temporary file {} left", o.path.display()));
        store
            .verify(key)
            .unwrap_or_else(|e| panic!("{context}: {e}"));
    }
    for dir in [store.root().join("refs"), store.root().join("objects")] {
        let mut stack = vec![dir];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap() {
                let p = e.unwrap().path();
                let name = p.file_name().unwrap().to_string_lossy().to_string();
                assert!(!name.starts_with(".tmp-"), "{context}: {name} left");
                if p.is_dir() {
                    stack.push(p);
                }
            }
        }
    }
}

fn copy_dir(from: &Path, to: &Path) {
    let st = std::process::Command::new("cp")
        .arg("-a")
        .arg(from)
        .arg(to)
        .status()
        .unwrap();
    assert!(st.success());
}

const ERRNOS: [i32; 3] = [libc::ENOSPC, libc::EACCES, libc::EIO];

/// The nodes swept by default: one of every stage, the cheap ones.
const DEFAULT_NODES: [&str; 8] = [
    "track.slab_modes",
    "track.sstf",
    "track.rstf/7.5m_3.5m",
    "wheelset.receptance@350kmh",
    "forces@350kmh",
    "wheel.power@350kmh",
    "noise@350kmh/7.5m_3.5m",
    "noise@350kmh",
];

#[test]
fn every_injected_fault_is_reported_and_survived() {
    let dir = tempfile::tempdir().unwrap();
    let g = graph();
    let clean_root = dir.path().join("clean");
    let counter = Arc::new(FaultPlan::count_only());
    let clean = Store::open(&clean_root)
        .unwrap()
        .with_faults(counter.clone());
    let report = build(&g, &clean, &[]);
    assert!(report.ok(), "{report:?}");
    assert!(counter.operations() > 5 * g.nodes().len() as u64);
    let hashes: BTreeMap<String, String> = g
        .nodes()
        .iter()
        .map(|n| {
            let key = g.key(&n.id).unwrap();
            (n.id.clone(), clean.read(key).unwrap().meta.payload_blake3)
        })
        .collect();
    let nodes: Vec<String> = match std::env::var("RNPIPE_FAULT_NODES").as_deref() {
        Ok("all") => g.nodes().iter().map(|n| n.id.clone()).collect(),
        _ => DEFAULT_NODES.iter().map(|s| s.to_string()).collect(),
    };
    let work_root = dir.path().join("work");
    copy_dir(&clean_root, &work_root);
    let (mut injected, mut survived) = (0u64, 0u64);
    let mut by_op: BTreeMap<String, u64> = BTreeMap::new();
    for node in &nodes {
        let key = g.key(node).unwrap().to_string();
        let only = vec![node.clone()];
        remove(&Store::open(&work_root).unwrap(), &key);
        for n in 1.. {
            let errno = ERRNOS[n as usize % 3];
            let plan = Arc::new(FaultPlan::fail_nth(n, errno));
            let store = Store::open(&work_root).unwrap().with_faults(plan.clone());
            let r = try_build(&g, &store, &only);
            let Some(op) = plan.injected() else {
                // Past the last operation: the build is complete.
                assert!(r.is_ok_and(|r| r.ok()), "{node} N={n}");
                break;
            };
            injected += 1;
            *by_op.entry(format!("{op:?}")).or_insert(0) += 1;
            let context = format!("{node}, operation {n} failing with os error {errno}");
            let msg = failure(r, &context);
            assert!(
                msg.contains(&format!("os error {errno}")),
                "{context}: the message does not name the OS error: {msg}"
            );
            let plain = Store::open(&work_root).unwrap();
            assert_consistent(&plain, &context);
            let again = build(&g, &plain, &only);
            assert!(again.ok(), "{context}: the next build failed: {again:?}");
            let got = plain.read(&key).unwrap().meta.payload_blake3;
            assert_eq!(
                got, hashes[node],
                "{context}: payload differs from a clean build"
            );
            survived += 1;
            remove(&plain, &key);
        }
        // Leave the node built for the nodes after it.
        assert!(build(&g, &Store::open(&work_root).unwrap(), &only).ok());
    }
    assert!(injected > 10 * nodes.len() as u64, "{injected}");
    assert_eq!(injected, survived);
    println!(
        "faults injected {injected}, survived {survived} over {} nodes ({by_op:?})",
        nodes.len()
    );
}
