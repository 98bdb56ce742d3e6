//! The DAG runner: typed stages, nodes with explicit inputs, cache keys, incremental builds.
//!
//! A [`Stage`] is a pure function of its parameters and input artifacts. A [`Node`] binds a stage
//! to the parameters it reads (a JSON tree, exactly the configuration the stage uses and nothing
//! else) and to the ids of its input nodes. The node's cache key ([`node_key`]) is computed from
//! the stage name, its code version, the parameters and the input keys — before anything runs —
//! so the runner knows which nodes are fresh without executing them. Nodes run on a rayon pool as
//! soon as their inputs are resolved (no layers), their own parallel loops sharing the same
//! workers; a failing node stops only its dependants.
//!
//! Nothing in this module knows what the stages compute.

pub mod key;

pub use key::{canonical, diff, node_key};

use crate::store::{Artifact, Meta, Payload, Store, StoreError, FORMAT_VERSION};
use serde::Serialize;
use serde_json::Value;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// A stage failure.
#[derive(Debug, thiserror::Error)]
pub enum StageError {
    /// The stage rejected its input (parameters or upstream artifacts).
    #[error("{0}")]
    Invalid(String),
    /// The computation failed.
    #[error("{0}")]
    Failed(String),
}

impl StageError {
    /// [`StageError::Invalid`] with the message of a payload, parameter or parse error.
    pub fn invalid(e: impl std::fmt::Display) -> Self {
        StageError::Invalid(e.to_string())
    }
}

/// Progress reporting handed to a running stage.
pub trait Progress: Send + Sync {
    /// Set the total amount of work.
    fn set_total(&self, total: u64);
    /// Add completed work.
    fn inc(&self, delta: u64);
}

struct NoProgress;
impl Progress for NoProgress {
    fn set_total(&self, _: u64) {}
    fn inc(&self, _: u64) {}
}

/// What a stage sees when it runs.
pub struct Ctx<'a> {
    /// The node id.
    pub node: &'a str,
    /// Parameters (as declared by the node).
    pub params: &'a Value,
    /// Input artifacts by node id.
    pub inputs: &'a BTreeMap<String, Artifact>,
    /// Progress sink.
    pub progress: &'a dyn Progress,
}

impl Ctx<'_> {
    /// The input artifact produced by node `id`.
    pub fn input(&self, id: &str) -> Result<&Artifact, StageError> {
        self.inputs
            .get(id)
            .ok_or_else(|| StageError::Invalid(format!("missing input {id}")))
    }
    /// The one input that is node `base` or a part of it, `base/<part>` (a node split in parts,
    /// e.g. one per receiver, whose stage reads whichever part it was given).
    pub fn input_of(&self, base: &str) -> Result<&Artifact, StageError> {
        let mut found = self.inputs.iter().filter(|(id, _)| {
            id.as_str() == base
                || id
                    .strip_prefix(base)
                    .is_some_and(|rest| rest.starts_with('/'))
        });
        match (found.next(), found.next()) {
            (Some((_, a)), None) => Ok(a),
            (None, _) => Err(StageError::Invalid(format!("missing input {base}"))),
            (Some((a, _)), Some((b, _))) => Err(StageError::Invalid(format!(
                "inputs {a} and {b} both stand for {base}"
            ))),
        }
    }
    /// Deserialize the parameters into the stage's typed input.
    pub fn params_as<T: serde::de::DeserializeOwned>(&self) -> Result<T, StageError> {
        serde_json::from_value(self.params.clone())
            .map_err(|e| StageError::Invalid(format!("parameters of {}: {e}", self.node)))
    }
}

/// A computation step, as the runner sees it (parameters as JSON).
pub trait Stage: Send + Sync {
    /// Stage name, e.g. `track.receptance` (several nodes may share one stage).
    fn name(&self) -> &str;
    /// Code version: bump when the stage's mathematics or output layout changes.
    fn version(&self) -> u32;
    /// Run the stage.
    fn run(&self, ctx: &Ctx<'_>) -> Result<Payload, StageError>;
    /// Run several nodes of this stage at once (the wanted, stale members of one batch,
    /// [`Node::batched`]): one result per context, in their order, each the payload
    /// [`Stage::run`] gives for that context alone. The default runs them one by one; a stage
    /// overrides it to compute what its nodes share once. When any node of a batch fails or
    /// the call panics, the runner runs each node alone, so that a failure is its own node's.
    fn run_batch(&self, ctxs: &[Ctx<'_>]) -> Vec<Result<Payload, StageError>> {
        ctxs.iter().map(|c| self.run(c)).collect()
    }
}

/// A stage with typed parameters: [`Node::typed`] takes only `Params` for it, and `run` gets
/// them decoded. Every `TypedStage` is a [`Stage`].
pub trait TypedStage: Send + Sync {
    /// The parameters a node of this stage carries (hashed into its key as canonical JSON).
    type Params: Serialize + serde::de::DeserializeOwned;
    /// Stage name, e.g. `track.receptance` (several nodes may share one stage).
    fn name(&self) -> &str;
    /// Code version: bump when the stage's mathematics or output layout changes.
    fn version(&self) -> u32;
    /// Run the stage on its node's parameters.
    fn run(&self, ctx: &Ctx<'_>, params: Self::Params) -> Result<Payload, StageError>;
    /// [`Stage::run_batch`] with the parameters decoded: one result per item, in order, each
    /// what [`TypedStage::run`] gives for that item alone.
    fn run_batch(&self, items: Vec<(&Ctx<'_>, Self::Params)>) -> Vec<Result<Payload, StageError>> {
        items
            .into_iter()
            .map(|(ctx, params)| TypedStage::run(self, ctx, params))
            .collect()
    }
}

impl<T: TypedStage> Stage for T {
    fn name(&self) -> &str {
        TypedStage::name(self)
    }
    fn version(&self) -> u32 {
        TypedStage::version(self)
    }
    fn run(&self, ctx: &Ctx<'_>) -> Result<Payload, StageError> {
        TypedStage::run(self, ctx, ctx.params_as()?)
    }
    fn run_batch(&self, ctxs: &[Ctx<'_>]) -> Vec<Result<Payload, StageError>> {
        // Contexts whose parameters do not decode fail alone; the rest run together.
        let mut out: Vec<Option<Result<Payload, StageError>>> = Vec::with_capacity(ctxs.len());
        let mut items = vec![];
        let mut slots = vec![];
        for (i, ctx) in ctxs.iter().enumerate() {
            match ctx.params_as() {
                Ok(p) => {
                    items.push((ctx, p));
                    slots.push(i);
                    out.push(None);
                }
                Err(e) => out.push(Some(Err(e))),
            }
        }
        for (i, r) in slots.into_iter().zip(TypedStage::run_batch(self, items)) {
            out[i] = Some(r);
        }
        out.into_iter()
            .map(|r| {
                r.unwrap_or_else(|| Err(StageError::Failed("no result from the batch".into())))
            })
            .collect()
    }
}

/// A node of the graph.
#[derive(Clone)]
pub struct Node {
    /// Unique id, e.g. `track.receptance@350kmh`.
    pub id: String,
    /// The stage it runs.
    pub stage: Arc<dyn Stage>,
    /// The parameters the stage reads.
    pub params: Value,
    /// Input node ids.
    pub inputs: Vec<String>,
    /// The batch this node belongs to ([`Node::batched`]), if any.
    pub batch: Option<String>,
}

impl Node {
    /// This node as a member of the batch `name`: the wanted, stale members of one batch run
    /// together through [`Stage::run_batch`] once all their inputs are ready, each stored under
    /// its own key (which the batch does not enter). Members share one stage and do not read
    /// each other.
    pub fn batched(mut self, name: impl Into<String>) -> Node {
        self.batch = Some(name.into());
        self
    }

    /// A node of the typed stage `stage` with its parameters.
    pub fn typed<S: TypedStage + 'static>(
        id: impl Into<String>,
        stage: S,
        params: &S::Params,
        inputs: Vec<String>,
    ) -> Node {
        Node {
            id: id.into(),
            stage: Arc::new(stage),
            params: serde_json::to_value(params).expect("parameters are plain data"),
            inputs,
            batch: None,
        }
    }
}

/// Graph construction errors.
#[derive(Debug, thiserror::Error)]
pub enum GraphError {
    /// Two nodes share an id.
    #[error("duplicate node id {0}")]
    Duplicate(String),
    /// An input names no node.
    #[error("node {node} depends on unknown node {input}")]
    UnknownInput {
        /// The node.
        node: String,
        /// The missing input.
        input: String,
    },
    /// The graph has a cycle.
    #[error("dependency cycle through {0}")]
    Cycle(String),
    /// The members of a batch have different stages or one reads another.
    #[error("batch {batch}: {why}")]
    Batch {
        /// The batch.
        batch: String,
        /// What is wrong with it.
        why: String,
    },
    /// A requested node does not exist.
    #[error("no node named {0} (see `rnpipe dag`)")]
    NoSuchNode(String),
    /// The store cannot be locked for the build.
    #[error("{0}")]
    Store(#[from] StoreError),
    /// The worker pool could not start.
    #[error("cannot start worker threads: {0}")]
    Pool(String),
}

/// Every batch's members share one stage and none reads another.
fn check_batches(nodes: &[Node]) -> Result<(), GraphError> {
    let mut members: BTreeMap<&str, Vec<&Node>> = BTreeMap::new();
    for n in nodes {
        if let Some(b) = &n.batch {
            members.entry(b).or_default().push(n);
        }
    }
    for (batch, ms) in members {
        let err = |why: String| GraphError::Batch {
            batch: batch.into(),
            why,
        };
        let stage = ms[0].stage.name();
        if let Some(m) = ms.iter().find(|m| m.stage.name() != stage) {
            return Err(err(format!(
                "{} runs {}, {} runs {stage}",
                m.id,
                m.stage.name(),
                ms[0].id
            )));
        }
        let ids: HashSet<&str> = ms.iter().map(|m| m.id.as_str()).collect();
        for m in &ms {
            if let Some(inp) = m.inputs.iter().find(|i| ids.contains(i.as_str())) {
                return Err(err(format!(
                    "{} reads {inp}, a member of the same batch",
                    m.id
                )));
            }
        }
    }
    Ok(())
}

/// A validated DAG, nodes in topological order, with their keys.
pub struct Graph {
    nodes: Vec<Node>,
    keys: Vec<String>,
    index: HashMap<String, usize>,
}

impl Graph {
    /// Validate, sort topologically and compute every node's key.
    pub fn new(nodes: Vec<Node>) -> Result<Self, GraphError> {
        let mut by_id = HashMap::new();
        for (i, n) in nodes.iter().enumerate() {
            if by_id.insert(n.id.clone(), i).is_some() {
                return Err(GraphError::Duplicate(n.id.clone()));
            }
        }
        for n in &nodes {
            for inp in &n.inputs {
                if !by_id.contains_key(inp) {
                    return Err(GraphError::UnknownInput {
                        node: n.id.clone(),
                        input: inp.clone(),
                    });
                }
            }
        }
        check_batches(&nodes)?;
        // Kahn's algorithm, stable in declaration order.
        let mut indeg: Vec<usize> = nodes.iter().map(|n| n.inputs.len()).collect();
        let mut order = vec![];
        let mut done = vec![false; nodes.len()];
        while order.len() < nodes.len() {
            let next = (0..nodes.len()).find(|&i| !done[i] && indeg[i] == 0);
            let Some(i) = next else {
                let stuck = (0..nodes.len())
                    .find(|&i| !done[i])
                    .map(|i| nodes[i].id.clone())
                    .unwrap_or_default();
                return Err(GraphError::Cycle(stuck));
            };
            done[i] = true;
            order.push(i);
            for (j, n) in nodes.iter().enumerate() {
                if n.inputs.iter().any(|x| x == &nodes[i].id) {
                    indeg[j] -= n.inputs.iter().filter(|x| *x == &nodes[i].id).count();
                }
            }
        }
        let mut slots: Vec<Option<Node>> = nodes.into_iter().map(Some).collect();
        let sorted: Vec<Node> = order
            .iter()
            .map(|&i| slots[i].take().expect("each node once"))
            .collect();
        let index: HashMap<String, usize> = sorted
            .iter()
            .enumerate()
            .map(|(i, n)| (n.id.clone(), i))
            .collect();
        let mut keys: Vec<String> = Vec::with_capacity(sorted.len());
        for n in &sorted {
            let ins: Vec<(String, String)> = n
                .inputs
                .iter()
                .map(|i| (i.clone(), keys[index[i]].clone()))
                .collect();
            keys.push(node_key(
                n.stage.name(),
                &code_version(n.stage.as_ref()),
                &n.params,
                &ins,
            ));
        }
        Ok(Graph {
            nodes: sorted,
            keys,
            index,
        })
    }

    /// Nodes in topological order.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The node with this id.
    pub fn node(&self, id: &str) -> Result<&Node, GraphError> {
        self.index
            .get(id)
            .map(|&i| &self.nodes[i])
            .ok_or_else(|| GraphError::NoSuchNode(id.into()))
    }

    /// The key of node `id`.
    pub fn key(&self, id: &str) -> Result<&str, GraphError> {
        self.index
            .get(id)
            .map(|&i| self.keys[i].as_str())
            .ok_or_else(|| GraphError::NoSuchNode(id.into()))
    }

    /// Input ids with their keys.
    pub fn input_keys(&self, id: &str) -> Result<BTreeMap<String, String>, GraphError> {
        let n = self.node(id)?;
        Ok(n.inputs
            .iter()
            .map(|i| (i.clone(), self.keys[self.index[i]].clone()))
            .collect())
    }

    /// `id` and all its ancestors.
    pub fn closure(&self, ids: &[String]) -> Result<HashSet<String>, GraphError> {
        let mut out = HashSet::new();
        let mut stack: Vec<String> = ids.to_vec();
        while let Some(id) = stack.pop() {
            let n = self.node(&id)?;
            if out.insert(id.clone()) {
                stack.extend(n.inputs.iter().cloned());
            }
        }
        Ok(out)
    }

    /// The graph as Graphviz DOT.
    pub fn to_dot(&self) -> String {
        let mut s = String::from(
            "digraph rnpipe {\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n",
        );
        for n in &self.nodes {
            s += &format!(
                "  \"{}\" [label=\"{}\\n({})\"];\n",
                n.id,
                n.id,
                n.stage.name()
            );
            for i in &n.inputs {
                s += &format!("  \"{}\" -> \"{}\";\n", i, n.id);
            }
        }
        s + "}\n"
    }

    /// The graph as a Mermaid flowchart.
    pub fn to_mermaid(&self) -> String {
        // Mermaid ids are letters, digits and `_`: each node is `n<position>`, labelled by its id.
        let mut s = String::from("flowchart LR\n");
        for (k, n) in self.nodes.iter().enumerate() {
            s += &format!("  n{k}[\"{}\"]\n", n.id);
            for i in &n.inputs {
                s += &format!("  n{} --> n{k}\n", self.index[i]);
            }
        }
        s
    }
}

/// `<stage version>+<crate version>`, part of every key.
pub fn code_version(stage: &dyn Stage) -> String {
    format!("{}+{}", stage.version(), env!("CARGO_PKG_VERSION"))
}

/// What the runner did with a node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    /// Computed and written.
    Built,
    /// A valid artifact was already in the store.
    Reused,
    /// A valid artifact was copied from the remote store (verified).
    Pulled,
    /// The stage failed; nothing written.
    Failed,
    /// Not run because an input failed.
    Skipped,
    /// `--dry-run`: would be built.
    WouldBuild,
    /// Not started: the build was cancelled ([`BuildOptions::cancel`]).
    Cancelled,
}

/// One line of the build report.
#[derive(Clone, Debug, Serialize)]
pub struct NodeReport {
    /// Node id.
    pub node: String,
    /// Stage name.
    pub stage: String,
    /// What happened.
    pub action: Action,
    /// Cache key.
    pub key: String,
    /// Wall time (s).
    pub seconds: f64,
    /// Why (for failures, skips and rebuilt corrupt artifacts).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
}

/// Events the runner emits, for progress display and logs.
pub trait Observer: Send + Sync {
    /// A node starts computing; returns its progress sink.
    fn started(&self, node: &str, stage: &str) -> Box<dyn Progress>;
    /// A node is finished (any action).
    fn finished(&self, report: &NodeReport);
    /// Something worth telling (e.g. a corrupt artifact found).
    fn warn(&self, message: &str);
}

/// An observer that says nothing.
pub struct Silent;
impl Observer for Silent {
    fn started(&self, _: &str, _: &str) -> Box<dyn Progress> {
        Box::new(NoProgress)
    }
    fn finished(&self, _: &NodeReport) {}
    fn warn(&self, _: &str) {}
}

/// The most worker threads a build takes (`--jobs`, `Study.build(jobs=)`).
pub const MAX_JOBS: usize = 1024;

/// Build options.
#[derive(Clone, Debug, Default)]
pub struct BuildOptions {
    /// Worker threads (0 = rayon's default).
    pub jobs: usize,
    /// Rebuild nodes whose stage name or id is listed.
    pub force: Vec<String>,
    /// Build only these nodes (and what they need).
    pub only: Vec<String>,
    /// Decide but do not compute.
    pub dry_run: bool,
    /// Once set, no further node starts (each reports [`Action::Cancelled`]); the nodes already
    /// computing finish and are stored whole. An interrupt handler (Ctrl-C in the Python
    /// package) sets it.
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// What is unusual in the configuration (the study's warnings), recorded in the metadata of
    /// every node this build computes.
    pub warnings: Vec<String>,
}

impl BuildOptions {
    fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::SeqCst))
    }
}

/// The outcome of a build.
#[derive(Clone, Debug, Serialize)]
pub struct BuildReport {
    /// Per node, in topological order.
    pub nodes: Vec<NodeReport>,
    /// Total wall time (s).
    pub seconds: f64,
}

impl BuildReport {
    /// `build failed: NODE (why); ...` for the nodes that failed, were skipped or cancelled;
    /// `None` if every node was built or reused.
    pub fn failure(&self) -> Option<String> {
        if self.ok() {
            return None;
        }
        let bad: Vec<String> = self
            .nodes
            .iter()
            .filter(|n| {
                matches!(
                    n.action,
                    Action::Failed | Action::Skipped | Action::Cancelled
                )
            })
            .map(|n| format!("{} ({})", n.node, n.message.clone().unwrap_or_default()))
            .collect();
        Some(format!("build failed: {}", bad.join("; ")))
    }

    /// Whether every node was built or reused.
    pub fn ok(&self) -> bool {
        self.nodes.iter().all(|n| {
            matches!(
                n.action,
                Action::Built | Action::Reused | Action::Pulled | Action::WouldBuild
            )
        })
    }
}

/// Freshness of a node against the store.
#[derive(Clone, Debug, Serialize)]
pub struct NodeStatus {
    /// Node id.
    pub node: String,
    /// `fresh`, `stale` or `missing`.
    pub state: &'static str,
    /// Cache key of the current configuration.
    pub key: String,
    /// Why it is stale or missing.
    pub reasons: Vec<String>,
}

/// Where a valid artifact came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Found {
    Local,
    Pulled,
    Absent,
}

/// Whether a verified artifact is present (whole-file checksum), quarantining it when corrupt,
/// else copied from the remote store (verified; a download that fails verification or a remote
/// that cannot be reached is reported and the node rebuilt). `Found::Absent` means rebuild.
fn load_valid(
    store: &Store,
    key: &str,
    node: &str,
    obs: &dyn Observer,
) -> Result<Found, StoreError> {
    let local = load_local(store, key, node, obs)?;
    if local || store.remote().is_none() {
        return Ok(if local { Found::Local } else { Found::Absent });
    }
    match store.pull(key) {
        Ok(true) => Ok(Found::Pulled),
        Ok(false) => Ok(Found::Absent),
        Err(StoreError::Corrupt { reason, .. }) => {
            obs.warn(&format!(
                "remote object for {node} ({}) failed verification: {reason}; rebuilding",
                &key[..12]
            ));
            Ok(Found::Absent)
        }
        Err(e) => {
            obs.warn(&format!(
                "remote store unavailable for {node}: {e}; building locally"
            ));
            Ok(Found::Absent)
        }
    }
}

fn load_local(
    store: &Store,
    key: &str,
    node: &str,
    obs: &dyn Observer,
) -> Result<bool, StoreError> {
    match store.verify(key) {
        Ok(()) => Ok(true),
        Err(StoreError::Missing(_)) => Ok(false),
        Err(StoreError::Corrupt { reason, .. }) => {
            store.quarantine(key)?;
            obs.warn(&format!(
                "corrupt artifact for {node} ({}): {reason}; moved to quarantine, rebuilding",
                &key[..12]
            ));
            Ok(false)
        }
        Err(e) => Err(e),
    }
}

fn now_unix() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0)
}

/// Build the graph incrementally against the store.
pub fn build(
    graph: &Graph,
    store: &Store,
    opts: &BuildOptions,
    obs: &dyn Observer,
) -> Result<BuildReport, GraphError> {
    let t0 = Instant::now();
    let _shared = if opts.dry_run {
        None
    } else {
        store.lock(false, || {
            obs.warn("waiting for a garbage collection of this store to finish")
        })?
    };
    let wanted: HashSet<String> = if opts.only.is_empty() {
        graph.nodes.iter().map(|n| n.id.clone()).collect()
    } else {
        graph.closure(&opts.only)?
    };
    let forced = |n: &Node| opts.force.iter().any(|f| f == &n.id || f == n.stage.name());
    let reports: Mutex<BTreeMap<usize, NodeReport>> = Mutex::new(BTreeMap::new());
    let wanted_idx: Vec<usize> = (0..graph.nodes.len())
        .filter(|&i| wanted.contains(&graph.nodes[i].id))
        .collect();
    let sched = Scheduler::new(graph, &wanted_idx);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs)
        .build()
        .map_err(|e| GraphError::Pool(e.to_string()))?;
    // Dynamic scheduling: a unit (a node, or the members of a batch) is spawned as soon as its
    // last input is resolved (no layer barrier); inside a node, rayon's work stealing gives its
    // parallel loops every idle worker.
    let visit = |u: usize| -> Vec<(usize, bool)> {
        let mut done = vec![];
        let mut runnable = vec![];
        for &i in &sched.units[u] {
            let early = |action, message: &str| {
                report(graph, i, action, Some(message.into()), &Instant::now())
            };
            if opts.cancelled() {
                done.push((i, early(Action::Cancelled, "the build was cancelled")));
            } else if let Some(inp) = sched.failed_input(graph, i) {
                done.push((i, early(Action::Skipped, &format!("input {inp} failed"))));
            } else {
                runnable.push(i);
            }
        }
        done.extend(run_nodes(graph, store, &runnable, &forced, opts, obs));
        done.into_iter()
            .map(|(i, report)| {
                obs.finished(&report);
                let good = !matches!(
                    report.action,
                    Action::Failed | Action::Skipped | Action::Cancelled
                );
                reports.lock().expect("report lock").insert(i, report);
                (i, good)
            })
            .collect()
    };
    pool.install(|| {
        rayon::scope(|scope| {
            for u in sched.initially_ready() {
                spawn_unit(scope, &sched, &visit, u);
            }
        })
    });
    let nodes = reports
        .into_inner()
        .expect("report lock")
        .into_values()
        .collect();
    Ok(BuildReport {
        nodes,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Dependency counting for [`build`]: the units of work (a wanted node alone, or the wanted
/// members of one batch together), how many of their inputs are unresolved, and which nodes
/// failed.
struct Scheduler {
    /// Node indices of each unit.
    units: Vec<Vec<usize>>,
    /// Unresolved input edges per unit.
    waiting: Vec<std::sync::atomic::AtomicUsize>,
    /// The units that read each node, once per input edge.
    dependants: Vec<Vec<usize>>,
    failed: Mutex<HashSet<usize>>,
}

impl Scheduler {
    fn new(graph: &Graph, wanted: &[usize]) -> Self {
        let mut units: Vec<Vec<usize>> = vec![];
        let mut by_batch: HashMap<&str, usize> = HashMap::new();
        for &i in wanted {
            match graph.nodes[i].batch.as_deref() {
                Some(b) => {
                    let u = *by_batch.entry(b).or_insert_with(|| {
                        units.push(vec![]);
                        units.len() - 1
                    });
                    units[u].push(i);
                }
                None => units.push(vec![i]),
            }
        }
        let mut dependants = vec![vec![]; graph.nodes.len()];
        let waiting = units
            .iter()
            .enumerate()
            .map(|(u, members)| {
                let mut count = 0;
                for &i in members {
                    for inp in &graph.nodes[i].inputs {
                        dependants[graph.index[inp]].push(u);
                        count += 1;
                    }
                }
                std::sync::atomic::AtomicUsize::new(count)
            })
            .collect();
        Scheduler {
            units,
            waiting,
            dependants,
            failed: Mutex::new(HashSet::new()),
        }
    }

    fn initially_ready(&self) -> Vec<usize> {
        (0..self.units.len())
            .filter(|&u| self.waiting[u].load(std::sync::atomic::Ordering::SeqCst) == 0)
            .collect()
    }

    fn failed_input<'g>(&self, graph: &'g Graph, i: usize) -> Option<&'g String> {
        let failed = self.failed.lock().expect("failed lock");
        graph.nodes[i]
            .inputs
            .iter()
            .find(|inp| failed.contains(&graph.index[*inp]))
    }

    /// Record that node `i` resolved (`good` or not) and return the units it made ready.
    fn resolve(&self, i: usize, good: bool) -> Vec<usize> {
        if !good {
            self.failed.lock().expect("failed lock").insert(i);
        }
        self.dependants[i]
            .iter()
            .copied()
            .filter(|&u| self.waiting[u].fetch_sub(1, std::sync::atomic::Ordering::SeqCst) == 1)
            .collect()
    }
}

fn spawn_unit<'s, F>(scope: &rayon::Scope<'s>, sched: &'s Scheduler, visit: &'s F, u: usize)
where
    F: Fn(usize) -> Vec<(usize, bool)> + Sync,
{
    scope.spawn(move |scope| {
        for (i, good) in visit(u) {
            for d in sched.resolve(i, good) {
                spawn_unit(scope, sched, visit, d);
            }
        }
    });
}

/// A node about to compute: its key locked, its inputs read.
struct Prepared {
    i: usize,
    t: Instant,
    inputs: BTreeMap<String, Artifact>,
    _building: Option<crate::store::BuildLock>,
}

/// The report of node `i` with this action, timed from `t`.
fn report(
    graph: &Graph,
    i: usize,
    action: Action,
    message: Option<String>,
    t: &Instant,
) -> NodeReport {
    let n = &graph.nodes[i];
    NodeReport {
        node: n.id.clone(),
        stage: n.stage.name().into(),
        action,
        key: graph.keys[i].clone(),
        seconds: t.elapsed().as_secs_f64(),
        message,
    }
}

/// Build the nodes `ids` (one node, or the runnable members of a batch): each reused or pulled
/// when valid, the rest computed by one [`Stage::run_batch`] and stored under their own keys.
fn run_nodes(
    graph: &Graph,
    store: &Store,
    ids: &[usize],
    forced: &dyn Fn(&Node) -> bool,
    opts: &BuildOptions,
    obs: &dyn Observer,
) -> Vec<(usize, NodeReport)> {
    let mut done = vec![];
    let mut ready = vec![];
    for &i in ids {
        match prepare(graph, store, i, forced(&graph.nodes[i]), opts, obs) {
            Ok(p) => ready.push(p),
            Err(r) => done.push((i, r)),
        }
    }
    let Some(first) = ready.first() else {
        return done;
    };
    let stage = graph.nodes[first.i].stage.clone();
    let progress: Vec<Box<dyn Progress>> = ready
        .iter()
        .map(|p| obs.started(&graph.nodes[p.i].id, stage.name()))
        .collect();
    let ctxs: Vec<Ctx<'_>> = ready
        .iter()
        .zip(&progress)
        .map(|(p, pr)| Ctx {
            node: &graph.nodes[p.i].id,
            params: &graph.nodes[p.i].params,
            inputs: &p.inputs,
            progress: pr.as_ref(),
        })
        .collect();
    let mut results = run_guarded(stage.as_ref(), &ctxs);
    if ctxs.len() > 1 && results.iter().any(Result::is_err) {
        // A failure or a panic is the failing node's alone: the members again, one by one.
        results = ctxs
            .iter()
            .flat_map(|c| run_guarded(stage.as_ref(), std::slice::from_ref(c)))
            .collect();
    }
    drop(ctxs);
    for (p, result) in ready.into_iter().zip(results) {
        let i = p.i;
        done.push((i, finish(graph, store, p, result, opts)));
    }
    done
}

/// [`Stage::run_batch`] with a panic caught (every context then fails with its message) and
/// one result per context, a failure as its message.
fn run_guarded(stage: &dyn Stage, ctxs: &[Ctx<'_>]) -> Vec<Result<Payload, String>> {
    let fail_all = |message: String| ctxs.iter().map(|_| Err(message.clone())).collect();
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| stage.run_batch(ctxs))) {
        Ok(rs) if rs.len() == ctxs.len() => rs
            .into_iter()
            .map(|r| r.map_err(|e| e.to_string()))
            .collect(),
        Ok(rs) => fail_all(format!(
            "stage {} returned {} results for {} nodes",
            stage.name(),
            rs.len(),
            ctxs.len()
        )),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "panic".into());
            fail_all(format!("stage panicked: {msg}"))
        }
    }
}

/// Lock node `i`'s key and read its inputs, or its final report: reused or pulled when a valid
/// artifact exists (unless `force`), would-build in a dry run, failed when an input is unreadable.
fn prepare(
    graph: &Graph,
    store: &Store,
    i: usize,
    force: bool,
    opts: &BuildOptions,
    obs: &dyn Observer,
) -> Result<Prepared, NodeReport> {
    let n = &graph.nodes[i];
    let key = &graph.keys[i];
    let t = Instant::now();
    let fail = |message: String, t: &Instant| report(graph, i, Action::Failed, Some(message), t);
    let building = if opts.dry_run {
        None
    } else {
        store.build_lock(key).map_err(|e| fail(e.to_string(), &t))?
    };
    if !force {
        match load_valid(store, key, &n.id, obs) {
            Ok(f @ (Found::Local | Found::Pulled)) => {
                store
                    .set_ref(&n.id, key)
                    .map_err(|e| fail(ref_failed(&e), &t))?;
                let action = if f == Found::Pulled {
                    Action::Pulled
                } else {
                    Action::Reused
                };
                return Err(report(graph, i, action, None, &t));
            }
            Ok(Found::Absent) => {}
            Err(e) => return Err(fail(e.to_string(), &t)),
        }
    }
    if opts.dry_run {
        return Err(report(graph, i, Action::WouldBuild, None, &t));
    }
    // Load inputs (verified).
    let mut inputs = BTreeMap::new();
    for inp in &n.inputs {
        let k = &graph.keys[graph.index[inp]];
        match store.read(k) {
            Ok(a) => {
                inputs.insert(inp.clone(), a);
            }
            Err(e) => {
                let mut msg = format!("input {inp}: {e}");
                if matches!(e, StoreError::Corrupt { .. }) {
                    msg += &match store.quarantine(k) {
                        Ok(()) => "; moved to quarantine, the next build rebuilds it".into(),
                        Err(q) => format!("; it could not be quarantined: {q}"),
                    };
                }
                return Err(fail(msg, &t));
            }
        }
    }
    Ok(Prepared {
        i,
        t,
        inputs,
        _building: building,
    })
}

/// Store a computed payload under its node's key (nothing written for a failure or a
/// non-finite value) and report it.
fn finish(
    graph: &Graph,
    store: &Store,
    p: Prepared,
    result: Result<Payload, String>,
    opts: &BuildOptions,
) -> NodeReport {
    let (i, t) = (p.i, p.t);
    let n = &graph.nodes[i];
    let key = &graph.keys[i];
    let fail = |message: String| report(graph, i, Action::Failed, Some(message), &t);
    let payload = match result {
        Ok(p) => p,
        Err(e) => return fail(e),
    };
    if let Some(name) = payload.first_non_finite() {
        return fail(format!(
            "stage produced a non-finite value in `{name}`; nothing written"
        ));
    }
    let meta = Meta {
        stage: n.stage.name().into(),
        node: n.id.clone(),
        key: key.clone(),
        params: n.params.clone(),
        inputs: n
            .inputs
            .iter()
            .map(|inp| (inp.clone(), graph.keys[graph.index[inp]].clone()))
            .collect(),
        code_version: code_version(n.stage.as_ref()),
        format_version: FORMAT_VERSION,
        rnpipe_version: env!("CARGO_PKG_VERSION").into(),
        created_unix: now_unix(),
        wall_seconds: t.elapsed().as_secs_f64(),
        payload_blake3: payload.hash(),
        warnings: opts.warnings.clone(),
    };
    if let Err(e) = store.write(&meta, &payload) {
        return fail(e.to_string());
    }
    if let Err(e) = store.set_ref(&n.id, key) {
        return fail(ref_failed(&e));
    }
    report(graph, i, Action::Built, None, &t)
}

/// The artifact is stored, but `why` and `status` could not learn which key is current.
fn ref_failed(e: &StoreError) -> String {
    format!("the artifact is stored but its reference could not be recorded: {e}")
}

/// [`status`], with what the store's remote holds of each node that is not fresh (what a
/// build would pull instead of computing).
pub fn status_with_remote(graph: &Graph, store: &Store) -> Vec<NodeStatus> {
    let mut st = status(graph, store);
    if let Some(remote) = store.remote() {
        for n in st.iter_mut().filter(|n| n.state != "fresh") {
            n.reasons.push(match remote.contains(&n.key) {
                Ok(true) => "on the remote: a build pulls it".into(),
                Ok(false) => "not on the remote".into(),
                Err(e) => format!("remote unreachable: {e}"),
            });
        }
    }
    st
}

/// Freshness of every node (no computation; artifacts are verified).
pub fn status(graph: &Graph, store: &Store) -> Vec<NodeStatus> {
    graph
        .nodes
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let key = graph.keys[i].clone();
            match store.verify(&key) {
                Ok(()) => NodeStatus {
                    node: n.id.clone(),
                    state: "fresh",
                    key,
                    reasons: vec![],
                },
                Err(err) => {
                    let corrupt = matches!(err, StoreError::Corrupt { .. });
                    let mut reasons = explain(graph, store, i);
                    if corrupt {
                        reasons.insert(0, format!("artifact {} is corrupt: {err}", &key[..12]));
                    }
                    let state = if corrupt || store.get_ref(&n.id).is_some() {
                        "stale"
                    } else {
                        "missing"
                    };
                    if reasons.is_empty() {
                        reasons.push(if state == "missing" {
                            "never built".into()
                        } else {
                            "artifact removed from the store".into()
                        });
                    }
                    NodeStatus {
                        node: n.id.clone(),
                        state,
                        key,
                        reasons,
                    }
                }
            }
        })
        .collect()
}

/// Why the node's current key differs from the one on record: parameter, input and code changes.
pub fn explain(graph: &Graph, store: &Store, i: usize) -> Vec<String> {
    let n = &graph.nodes[i];
    let Some(old_key) = store.get_ref(&n.id) else {
        return vec![];
    };
    if old_key == graph.keys[i] {
        return vec![];
    }
    let Ok(old) = store.read(&old_key) else {
        return vec![format!(
            "last built as {} (artifact no longer in the store)",
            &old_key[..12]
        )];
    };
    let mut out = vec![];
    let mut lines = vec![];
    diff(&old.meta.params, &n.params, "", &mut lines);
    out.extend(lines.into_iter().map(|l| format!("parameter {l}")));
    for inp in &n.inputs {
        let new_key = &graph.keys[graph.index[inp]];
        match old.meta.inputs.get(inp) {
            Some(k) if k == new_key => {}
            Some(k) => out.push(format!(
                "input {inp} changed ({} -> {})",
                &k[..12],
                &new_key[..12]
            )),
            None => out.push(format!("new input {inp}")),
        }
    }
    let cv = code_version(n.stage.as_ref());
    if old.meta.code_version != cv {
        out.push(format!("code version {} -> {cv}", old.meta.code_version));
    }
    out
}

/// Index of a node id (for [`explain`]).
pub fn index_of(graph: &Graph, id: &str) -> Result<usize, GraphError> {
    graph
        .index
        .get(id)
        .copied()
        .ok_or_else(|| GraphError::NoSuchNode(id.into()))
}

#[cfg(test)]
mod tests;
