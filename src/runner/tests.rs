//! Runner tests with small test-only stages: diamond DAGs, failures, reuse, forcing.

use super::*;
use crate::store::Store;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Adds its parameter `add` to the sum of its inputs' `value` arrays; fails when `fail` is set.
struct Adder {
    runs: Arc<AtomicUsize>,
}

impl Stage for Adder {
    fn name(&self) -> &str {
        "test.adder"
    }
    fn version(&self) -> u32 {
        1
    }
    fn run(&self, ctx: &Ctx<'_>) -> Result<Payload, StageError> {
        self.runs.fetch_add(1, Ordering::SeqCst);
        if ctx
            .params
            .get("fail")
            .and_then(|v| v.as_bool())
            .unwrap_or(false)
        {
            return Err(StageError::Failed("asked to fail".into()));
        }
        if ctx
            .params
            .get("panic")
            .and_then(|v| v.as_bool())
            .unwrap_or(false)
        {
            panic!("asked to panic");
        }
        let mut total = ctx.params["add"].as_f64().unwrap_or(0.0);
        for a in ctx.inputs.values() {
            total += a
                .payload
                .f64s("value")
                .map_err(|e| StageError::Invalid(e.to_string()))?
                .1[0];
        }
        let mut p = Payload::new();
        p.push_f64("value", &["scalar"], &[1], "", &[total]);
        Ok(p)
    }
}

fn node(id: &str, add: f64, inputs: &[&str], stage: &Arc<dyn Stage>) -> Node {
    Node {
        id: id.into(),
        stage: stage.clone(),
        params: serde_json::json!({"add": add}),
        inputs: inputs.iter().map(|s| s.to_string()).collect(),
        batch: None,
    }
}

fn diamond(stage: &Arc<dyn Stage>, c_add: f64) -> Vec<Node> {
    // a → b, a → c, (b, c) → d
    vec![
        node("d", 1.0, &["b", "c"], stage),
        node("b", 10.0, &["a"], stage),
        node("c", c_add, &["a"], stage),
        node("a", 1000.0, &[], stage),
    ]
}

fn build_parallel(g: &Graph, store: &Store) -> BuildReport {
    build(
        g,
        store,
        &BuildOptions {
            jobs: 2,
            ..Default::default()
        },
        &Silent,
    )
    .unwrap()
}

/// What the build did to each node.
fn actions(r: &BuildReport) -> HashMap<&str, Action> {
    r.nodes
        .iter()
        .map(|n| (n.node.as_str(), n.action))
        .collect()
}

fn value(store: &Store, g: &Graph, id: &str) -> f64 {
    store
        .read(g.key(id).unwrap())
        .unwrap()
        .payload
        .f64s("value")
        .unwrap()
        .1[0]
}

#[test]
fn diamond_builds_in_order_then_reuses() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let runs = Arc::new(AtomicUsize::new(0));
    let stage: Arc<dyn Stage> = Arc::new(Adder { runs: runs.clone() });
    let g = Graph::new(diamond(&stage, 100.0)).unwrap();
    let order: Vec<&str> = g.nodes().iter().map(|n| n.id.as_str()).collect();
    assert_eq!(order.first(), Some(&"a"));
    assert_eq!(order.last(), Some(&"d"));
    let r = build_parallel(&g, &store);
    assert!(r.nodes.iter().all(|n| n.action == Action::Built));
    assert_eq!(
        value(&store, &g, "d"),
        1.0 + (1000.0 + 10.0) + (1000.0 + 100.0)
    );
    assert_eq!(runs.load(Ordering::SeqCst), 4);
    // Second build: everything reused, nothing run.
    let r = build(&g, &store, &BuildOptions::default(), &Silent).unwrap();
    assert!(r.nodes.iter().all(|n| n.action == Action::Reused));
    assert_eq!(runs.load(Ordering::SeqCst), 4);
    // Changing c rebuilds c and d only; status explains why before the build.
    let g2 = Graph::new(diamond(&stage, 200.0)).unwrap();
    let st = status(&g2, &store);
    let by: HashMap<&str, &NodeStatus> = st.iter().map(|s| (s.node.as_str(), s)).collect();
    assert_eq!(by["a"].state, "fresh");
    assert_eq!(by["c"].state, "stale");
    assert!(
        by["c"]
            .reasons
            .iter()
            .any(|r| r.contains("add: 100.0 -> 200.0")),
        "{:?}",
        by["c"].reasons
    );
    assert!(
        by["d"]
            .reasons
            .iter()
            .any(|r| r.contains("input c changed")),
        "{:?}",
        by["d"].reasons
    );
    let r = build(&g2, &store, &BuildOptions::default(), &Silent).unwrap();
    let acts = actions(&r);
    assert_eq!(
        (acts["a"], acts["b"], acts["c"], acts["d"]),
        (Action::Reused, Action::Reused, Action::Built, Action::Built)
    );
    // --force by stage name rebuilds everything of that stage; --only limits to ancestors.
    let r = build(
        &g2,
        &store,
        &BuildOptions {
            force: vec!["b".into()],
            only: vec!["b".into()],
            ..Default::default()
        },
        &Silent,
    )
    .unwrap();
    let acts = actions(&r);
    assert_eq!(acts.len(), 2);
    assert_eq!((acts["a"], acts["b"]), (Action::Reused, Action::Built));
}

#[test]
fn a_failing_node_stops_only_its_dependants() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let stage: Arc<dyn Stage> = Arc::new(Adder {
        runs: Arc::new(AtomicUsize::new(0)),
    });
    let mut nodes = diamond(&stage, 100.0);
    nodes.push(node("e", 5.0, &["a"], &stage));
    for n in nodes.iter_mut() {
        if n.id == "c" {
            n.params = serde_json::json!({"add": 1.0, "fail": true});
        }
        if n.id == "e" {
            n.params = serde_json::json!({"add": 1.0, "panic": true});
        }
    }
    nodes.push(node("f", 7.0, &["b"], &stage));
    let g = Graph::new(nodes).unwrap();
    let r = build_parallel(&g, &store);
    let acts: HashMap<&str, &NodeReport> = r.nodes.iter().map(|n| (n.node.as_str(), n)).collect();
    assert_eq!(acts["c"].action, Action::Failed);
    assert!(acts["c"]
        .message
        .as_deref()
        .unwrap()
        .contains("asked to fail"));
    assert_eq!(acts["e"].action, Action::Failed);
    assert!(acts["e"].message.as_deref().unwrap().contains("panicked"));
    assert_eq!(acts["d"].action, Action::Skipped);
    assert_eq!(acts["b"].action, Action::Built);
    assert_eq!(acts["f"].action, Action::Built);
    assert!(!r.ok());
    // Nothing written for the failed or skipped nodes.
    for id in ["c", "d", "e"] {
        assert!(!store.exists(g.key(id).unwrap()), "{id} has an artifact");
    }
}

#[test]
fn graph_errors_are_reported() {
    let stage: Arc<dyn Stage> = Arc::new(Adder {
        runs: Arc::new(AtomicUsize::new(0)),
    });
    assert!(matches!(
        Graph::new(vec![node("a", 1.0, &["zz"], &stage)]),
        Err(GraphError::UnknownInput { .. })
    ));
    assert!(matches!(
        Graph::new(vec![
            node("a", 1.0, &["b"], &stage),
            node("b", 1.0, &["a"], &stage)
        ]),
        Err(GraphError::Cycle(_))
    ));
    assert!(matches!(
        Graph::new(vec![
            node("a", 1.0, &[], &stage),
            node("a", 2.0, &[], &stage)
        ]),
        Err(GraphError::Duplicate(_))
    ));
    let g = Graph::new(diamond(&stage, 1.0)).unwrap();
    // Keys depend on parameters and on input keys, so a change upstream changes every descendant.
    let g2 = Graph::new(vec![
        node("d", 1.0, &["b", "c"], &stage),
        node("b", 10.0, &["a"], &stage),
        node("c", 1.0, &["a"], &stage),
        node("a", 999.0, &[], &stage),
    ])
    .unwrap();
    for id in ["a", "b", "c", "d"] {
        assert_ne!(g.key(id).unwrap(), g2.key(id).unwrap(), "{id}");
    }
    assert!(g.to_dot().contains("\"a\" -> \"b\""));
    // Mermaid: each node `n<position>` labelled by its id, the edges between positions.
    let m = g.to_mermaid();
    let pos = |id: &str| g.nodes().iter().position(|n| n.id == id).unwrap();
    assert!(m.contains(&format!("n{}[\"a\"]", pos("a"))), "{m}");
    assert!(
        m.contains(&format!("n{} --> n{}", pos("a"), pos("b"))),
        "{m}"
    );
}

#[test]
fn corrupt_artifact_is_quarantined_and_rebuilt() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let stage: Arc<dyn Stage> = Arc::new(Adder {
        runs: Arc::new(AtomicUsize::new(0)),
    });
    let g = Graph::new(diamond(&stage, 1.0)).unwrap();
    build(&g, &store, &BuildOptions::default(), &Silent).unwrap();
    let path = store.object_path(g.key("b").unwrap());
    let mut bytes = std::fs::read(&path).unwrap();
    let n = bytes.len();
    bytes.truncate(n - 10);
    std::fs::write(&path, bytes).unwrap();
    struct Warn(Mutex<Vec<String>>);
    impl Observer for Warn {
        fn started(&self, _: &str, _: &str) -> Box<dyn Progress> {
            Box::new(NoProgress)
        }
        fn finished(&self, _: &NodeReport) {}
        fn warn(&self, m: &str) {
            self.0.lock().unwrap().push(m.into());
        }
    }
    let w = Warn(Mutex::new(vec![]));
    let r = build(&g, &store, &BuildOptions::default(), &w).unwrap();
    let acts = actions(&r);
    assert_eq!(acts["b"], Action::Built);
    assert_eq!(
        acts["d"],
        Action::Reused,
        "same key: d's artifact is still valid"
    );
    assert!(w
        .0
        .lock()
        .unwrap()
        .iter()
        .any(|m| m.contains("corrupt artifact for b")));
    assert!(store.read(g.key("b").unwrap()).is_ok());
}

/// Sets the cancel flag when a given node finishes, as an interrupt arriving then would.
struct CancelAfter {
    node: &'static str,
    cancel: Arc<std::sync::atomic::AtomicBool>,
}

impl Observer for CancelAfter {
    fn started(&self, _: &str, _: &str) -> Box<dyn Progress> {
        Box::new(NoProgress)
    }
    fn finished(&self, r: &NodeReport) {
        if r.node == self.node {
            self.cancel.store(true, Ordering::SeqCst);
        }
    }
    fn warn(&self, _: &str) {}
}

#[test]
fn a_cancelled_build_starts_nothing_more_and_the_next_build_completes_it() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let stage: Arc<dyn Stage> = Arc::new(Adder {
        runs: Arc::new(AtomicUsize::new(0)),
    });
    let g = Graph::new(diamond(&stage, 100.0)).unwrap();
    let cancel = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let opts = BuildOptions {
        jobs: 1,
        cancel: Some(cancel.clone()),
        ..Default::default()
    };
    let obs = CancelAfter {
        node: "a",
        cancel: cancel.clone(),
    };
    let r = build(&g, &store, &opts, &obs).unwrap();
    let acts = actions(&r);
    assert_eq!(acts["a"], Action::Built);
    for id in ["b", "c", "d"] {
        assert_eq!(acts[id], Action::Cancelled, "{id}");
        assert!(!store.exists(g.key(id).unwrap()), "{id} written");
    }
    assert!(!r.ok());
    let again = build_parallel(&g, &store);
    let acts = actions(&again);
    assert_eq!(acts["a"], Action::Reused);
    for id in ["b", "c", "d"] {
        assert_eq!(acts[id], Action::Built, "{id}");
    }
    assert_eq!(value(&store, &g, "d"), 1.0 + 1010.0 + 1100.0);
}

/// [`Adder`] that records the size of every batch it is given.
struct BatchAdder {
    adder: Adder,
    batches: Arc<Mutex<Vec<usize>>>,
}

impl Stage for BatchAdder {
    fn name(&self) -> &str {
        "test.adder"
    }
    fn version(&self) -> u32 {
        1
    }
    fn run(&self, ctx: &Ctx<'_>) -> Result<Payload, StageError> {
        self.adder.run(ctx)
    }
    fn run_batch(&self, ctxs: &[Ctx<'_>]) -> Vec<Result<Payload, StageError>> {
        self.batches.lock().unwrap().push(ctxs.len());
        ctxs.iter().map(|c| self.adder.run(c)).collect()
    }
}

fn batch_adder() -> (Arc<dyn Stage>, Arc<Mutex<Vec<usize>>>) {
    let batches = Arc::new(Mutex::new(vec![]));
    let stage = BatchAdder {
        adder: Adder {
            runs: Arc::new(AtomicUsize::new(0)),
        },
        batches: batches.clone(),
    };
    (Arc::new(stage), batches)
}

/// a → b1, b2, b3 (one batch) → d; `x` (failing when asked) read by b2 only.
fn fan(stage: &Arc<dyn Stage>, batched: bool, b2_add: f64) -> Vec<Node> {
    let b = |id: &str, add: f64, inputs: &[&str]| {
        let n = node(id, add, inputs, stage);
        if batched {
            n.batched("b")
        } else {
            n
        }
    };
    vec![
        node("a", 1000.0, &[], stage),
        node("x", 1.0, &[], stage),
        b("b1", 10.0, &["a"]),
        b("b2", b2_add, &["a", "x"]),
        b("b3", 30.0, &["a"]),
        node("d", 1.0, &["b1", "b2", "b3"], stage),
    ]
}

fn payload_hash(store: &Store, g: &Graph, id: &str) -> String {
    store.read(g.key(id).unwrap()).unwrap().meta.payload_blake3
}

#[test]
fn a_batch_runs_its_stale_members_together_each_stored_as_if_alone() {
    let (stage, batches) = batch_adder();
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let g = Graph::new(fan(&stage, true, 20.0)).unwrap();
    let r = build_parallel(&g, &store);
    assert!(r.nodes.iter().all(|n| n.action == Action::Built), "{r:?}");
    let mut sizes = batches.lock().unwrap().clone();
    sizes.sort();
    assert_eq!(sizes, [1, 1, 1, 3], "a, x and d alone, the b's together");
    // The batch enters no key, and each member's payload is the one it has built alone.
    let alone_dir = tempfile::tempdir().unwrap();
    let alone_store = Store::open(alone_dir.path()).unwrap();
    let alone = Graph::new(fan(&stage, false, 20.0)).unwrap();
    build_parallel(&alone, &alone_store);
    for id in ["a", "x", "b1", "b2", "b3", "d"] {
        assert_eq!(g.key(id).unwrap(), alone.key(id).unwrap(), "{id}");
        assert_eq!(
            payload_hash(&store, &g, id),
            payload_hash(&alone_store, &alone, id),
            "{id}"
        );
    }
    assert_eq!(
        value(&store, &g, "d"),
        1.0 + 3.0 * 1000.0 + 10.0 + 21.0 + 30.0
    );
    // One member changed: it runs alone, its siblings are reused.
    batches.lock().unwrap().clear();
    let g2 = Graph::new(fan(&stage, true, 25.0)).unwrap();
    let r = build_parallel(&g2, &store);
    let acts = actions(&r);
    assert_eq!(
        (acts["b1"], acts["b2"], acts["b3"], acts["d"]),
        (Action::Reused, Action::Built, Action::Reused, Action::Built)
    );
    let mut sizes = batches.lock().unwrap().clone();
    sizes.sort();
    assert_eq!(sizes, [1, 1]);
}

#[test]
fn a_failing_or_panicking_member_fails_alone_and_a_failed_input_skips_only_its_reader() {
    let (stage, _) = batch_adder();
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let mut nodes = fan(&stage, true, 20.0);
    let mut set = |id: &str, params: serde_json::Value| {
        nodes.iter_mut().find(|n| n.id == id).unwrap().params = params;
    };
    set("b3", serde_json::json!({"add": 1.0, "panic": true}));
    let g = Graph::new(nodes.clone()).unwrap();
    let r = build_parallel(&g, &store);
    let acts: HashMap<&str, &NodeReport> = r.nodes.iter().map(|n| (n.node.as_str(), n)).collect();
    assert_eq!(acts["b1"].action, Action::Built);
    assert_eq!(acts["b2"].action, Action::Built);
    assert_eq!(acts["b3"].action, Action::Failed);
    assert!(acts["b3"].message.as_deref().unwrap().contains("panicked"));
    assert_eq!(acts["d"].action, Action::Skipped);
    // x fails: b2, which reads it, is skipped; b1 and b3 run.
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let mut nodes = fan(&stage, true, 20.0);
    nodes.iter_mut().find(|n| n.id == "x").unwrap().params =
        serde_json::json!({"add": 1.0, "fail": true});
    let g = Graph::new(nodes).unwrap();
    let r = build_parallel(&g, &store);
    let acts = actions(&r);
    assert_eq!(
        (acts["x"], acts["b1"], acts["b2"], acts["b3"], acts["d"]),
        (
            Action::Failed,
            Action::Built,
            Action::Skipped,
            Action::Built,
            Action::Skipped
        )
    );
}

#[test]
fn a_batch_of_two_stages_or_of_a_member_reading_another_is_refused() {
    let (stage, _) = batch_adder();
    let other: Arc<dyn Stage> = Arc::new(Adder {
        runs: Arc::new(AtomicUsize::new(0)),
    });
    struct Renamed(Arc<dyn Stage>);
    impl Stage for Renamed {
        fn name(&self) -> &str {
            "test.other"
        }
        fn version(&self) -> u32 {
            1
        }
        fn run(&self, ctx: &Ctx<'_>) -> Result<Payload, StageError> {
            self.0.run(ctx)
        }
    }
    let renamed: Arc<dyn Stage> = Arc::new(Renamed(other));
    let nodes = vec![
        node("a", 1.0, &[], &stage).batched("g"),
        node("b", 1.0, &[], &renamed).batched("g"),
    ];
    let e = Graph::new(nodes).err().expect("two stages in one batch");
    assert!(e.to_string().contains("batch g: b runs test.other"), "{e}");
    let nodes = vec![
        node("a", 1.0, &[], &stage).batched("g"),
        node("b", 1.0, &["a"], &stage).batched("g"),
    ];
    let e = Graph::new(nodes).err().expect("a member reading another");
    assert!(
        e.to_string()
            .contains("b reads a, a member of the same batch"),
        "{e}"
    );
}
