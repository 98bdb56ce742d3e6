//! Building from Python: the runner on a thread of its own, the GIL released while it works,
//! its events handed to a Python callback, and Ctrl-C.
//!
//! The calling thread waits for events in slices of [`POLL`] without the GIL and, between
//! them, runs the callback and `PyErr_CheckSignals`. On an interrupt it sets the runner's cancel
//! flag and raises `KeyboardInterrupt` at once: no further node starts, and the nodes already
//! computing finish on the build thread and are written whole (atomically), or not at all if
//! the interpreter exits first. Either way the store holds only complete, verified artifacts.

use crate::errors;
use pyo3::prelude::*;
use rnpipe::runner::{self, BuildOptions, BuildReport, Graph, NodeReport, Observer, Progress};
use rnpipe::store::Store;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// How long the waiting thread sleeps between checks for signals.
const POLL: Duration = Duration::from_millis(50);

/// What the build thread tells the waiting thread.
enum Event {
    /// A node started computing.
    Started(String),
    /// A node's progress: done of total.
    Progress(String, u64, u64),
    /// A node finished (any action).
    Finished(NodeReport),
    /// A warning.
    Warn(String),
    /// The build ended.
    Done(Result<BuildReport, runner::GraphError>),
}

/// An [`Observer`] that sends its events over a channel (a closed channel is ignored: the
/// caller was interrupted and no longer listens).
struct ChannelObserver {
    tx: Mutex<Sender<Event>>,
}

impl ChannelObserver {
    fn send(&self, e: Event) {
        let _ = self.tx.lock().map(|tx| tx.send(e));
    }
}

/// A node's progress, counted here and sent as `(done, total)`.
struct NodeProgress {
    node: String,
    tx: Mutex<Sender<Event>>,
    done: std::sync::atomic::AtomicU64,
    total: std::sync::atomic::AtomicU64,
}

impl Progress for NodeProgress {
    fn set_total(&self, total: u64) {
        self.total.store(total, Ordering::SeqCst);
        self.send();
    }
    fn inc(&self, delta: u64) {
        self.done.fetch_add(delta, Ordering::SeqCst);
        self.send();
    }
}

impl NodeProgress {
    fn send(&self) {
        let e = Event::Progress(
            self.node.clone(),
            self.done.load(Ordering::SeqCst),
            self.total.load(Ordering::SeqCst),
        );
        let _ = self.tx.lock().map(|tx| tx.send(e));
    }
}

impl Observer for ChannelObserver {
    fn started(&self, node: &str, _stage: &str) -> Box<dyn Progress> {
        self.send(Event::Started(node.to_string()));
        let tx = self.tx.lock().expect("sender").clone();
        Box::new(NodeProgress {
            node: node.to_string(),
            tx: Mutex::new(tx),
            done: 0.into(),
            total: 0.into(),
        })
    }
    fn finished(&self, r: &NodeReport) {
        self.send(Event::Finished(r.clone()));
    }
    fn warn(&self, message: &str) {
        self.send(Event::Warn(message.to_string()));
    }
}

/// What a build needs, shared with its thread.
pub struct Job {
    /// The study's graph.
    pub graph: Arc<Graph>,
    /// The store.
    pub store: Arc<Store>,
    /// The runner's options (its `cancel` is set here).
    pub options: BuildOptions,
}

/// Run `job`, calling `callback(event, node, a, b)` on this thread for each event:
/// `("started", node, None, None)`, `("progress", node, done, total)`,
/// `("finished", node, action, seconds)`, `("warning", message, None, None)`. Returns the
/// build report.
pub fn run(py: Python<'_>, mut job: Job, callback: Option<Py<PyAny>>) -> PyResult<BuildReport> {
    let cancel = Arc::new(AtomicBool::new(false));
    job.options.cancel = Some(cancel.clone());
    let (tx, rx) = mpsc::channel();
    let rx = Mutex::new(rx);
    let obs = ChannelObserver {
        tx: Mutex::new(tx.clone()),
    };
    std::thread::Builder::new()
        .name("rnpipe-build".into())
        .spawn(move || {
            let r = runner::build(&job.graph, &job.store, &job.options, &obs);
            let _ = tx.send(Event::Done(r));
        })
        .map_err(errors::build)?;
    loop {
        let next = py.detach(|| rx.lock().expect("receiver").recv_timeout(POLL));
        let event = match next {
            Ok(Event::Done(r)) => return r.map_err(errors::build),
            Ok(e) => Some(e),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => {
                return Err(errors::build("the build thread ended without a report"))
            }
        };
        if let (Some(e), Some(cb)) = (event, &callback) {
            if let Err(err) = tell(py, cb, e) {
                cancel.store(true, Ordering::SeqCst);
                return Err(err);
            }
        }
        if let Err(interrupt) = py.check_signals() {
            cancel.store(true, Ordering::SeqCst);
            return Err(interrupt);
        }
    }
}

/// Hand one event to the callback.
fn tell(py: Python<'_>, cb: &Py<PyAny>, e: Event) -> PyResult<()> {
    let none = py.None();
    match e {
        Event::Started(n) => cb.call1(py, ("started", n, &none, &none)),
        Event::Progress(n, done, total) => cb.call1(py, ("progress", n, done, total)),
        Event::Finished(r) => {
            let action = serde_json::to_value(r.action)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default();
            cb.call1(py, ("finished", r.node, action, r.seconds))
        }
        Event::Warn(m) => cb.call1(py, ("warning", m, &none, &none)),
        Event::Done(_) => Ok(none.clone_ref(py)),
    }
    .map(|_| ())
}
