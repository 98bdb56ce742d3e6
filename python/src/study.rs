//! The `Study` class: a study loaded as the CLI loads it (`--config`, `--profile`, `--set`,
//! `--store`, `--remote`), and every command of the CLI as a method.

use crate::arrays::{array_dict, artifact_dict, table_dict};
use crate::build::{self, Job};
use crate::errors;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rnpipe::runner::{self, BuildOptions, Graph};
use rnpipe::store::open::{new_or_existing_folder, open_named};
use rnpipe::store::{Artifact, Store};
use rnpipe::study::export::{ExportOptions, LoadingCase, RailChoice};
use rnpipe::study::table::SpeedSelection;
use rnpipe::study::{self, LoadedStudy};
use std::path::PathBuf;
use std::sync::Arc;

/// A loaded, validated study on a store.
#[pyclass(frozen, module = "rnpipe._native")]
pub struct Study {
    loaded: Arc<LoadedStudy>,
    graph: Arc<Graph>,
    store: Arc<Store>,
    config: Option<PathBuf>,
    profile: Option<String>,
    sets: Vec<String>,
}

/// The store at `dir` with the remote of `remote` (else the configuration's `[store] remote`),
/// as the CLI opens it.
fn open_store(dir: PathBuf, remote: Option<&str>, s: &LoadedStudy) -> PyResult<Store> {
    let remotes = [
        ("remote", remote.unwrap_or("")),
        ("store.remote", s.config.store.remote.as_str()),
    ];
    open_named(&dir, "store", &remotes).map_err(|e| {
        if e.is_input() {
            errors::usage(e)
        } else {
            errors::artifact(e)
        }
    })
}

/// A string option of `export`.
fn text(v: &Bound<'_, PyAny>, key: &str) -> PyResult<String> {
    v.extract::<String>()
        .map_err(|_| errors::usage(format!("{key} must be a string, not {}", v)))
}

/// A number option of `export`.
fn number(v: &Bound<'_, PyAny>, key: &str) -> PyResult<f64> {
    v.extract::<f64>()
        .map_err(|_| errors::usage(format!("{key} must be a number, not {}", v)))
}

/// A choice of `export` (`loading`, `rail`) by its CLI name.
fn choice<T: clap::ValueEnum>(v: &Bound<'_, PyAny>, key: &str) -> PyResult<T> {
    let s = text(v, key)?;
    T::from_str(&s, false).map_err(|_| {
        let names: Vec<String> = T::value_variants()
            .iter()
            .filter_map(|x| x.to_possible_value().map(|p| p.get_name().to_string()))
            .collect();
        errors::usage(format!(
            "{key} = {s:?}: must be one of {}",
            names.join(", ")
        ))
    })
}

/// The keyword options of `export`, as the CLI's flags (`speed_kmh` is `--speed-kmh`).
const OPTIONS: [&str; 10] = [
    "speed_kmh",
    "loading",
    "at",
    "x_prime",
    "frequency_hz",
    "order",
    "group",
    "rail",
    "speeds",
    "receiver",
];

/// [`ExportOptions`] from the keyword options (a `None` value is the option not given).
fn export_options(o: &Bound<'_, PyDict>) -> PyResult<ExportOptions> {
    let mut x = ExportOptions::default();
    for (k, v) in o.iter() {
        let key: String = k.extract()?;
        if v.is_none() {
            continue;
        }
        match key.as_str() {
            "speed_kmh" => x.speed_kmh = Some(number(&v, &key)?),
            "loading" => x.loading = Some(choice::<LoadingCase>(&v, &key)?),
            "at" => x.at = Some(text(&v, &key)?),
            "x_prime" => x.x_prime = Some(number(&v, &key)?),
            "frequency_hz" => x.frequency_hz = Some(number(&v, &key)?),
            "order" => {
                x.order = Some(
                    v.extract::<i32>()
                        .map_err(|_| errors::usage(format!("order must be an integer, not {v}")))?,
                )
            }
            "group" => x.group = Some(text(&v, &key)?),
            "rail" => x.rail = Some(choice::<RailChoice>(&v, &key)?),
            "speeds" => {
                let s = text(&v, &key)?;
                x.speeds = Some(
                    SpeedSelection::parse(&s)
                        .map_err(|e| errors::usage(format!("--speeds: {e}")))?,
                );
            }
            "receiver" => x.receiver = Some(text(&v, &key)?),
            _ => {
                return Err(errors::usage(format!(
                    "`{key}` is not an option of export (options: {})",
                    OPTIONS.join(", ")
                )))
            }
        }
    }
    Ok(x)
}

impl Study {
    /// The artifact of `node` for the current configuration.
    fn current(&self, py: Python<'_>, node: &str) -> PyResult<Artifact> {
        let key = self.graph.key(node).map_err(errors::usage)?.to_string();
        let store = self.store.clone();
        py.detach(|| store.read(&key)).map_err(|e| match e {
            rnpipe::store::StoreError::Missing(_) => errors::NotBuiltError::new_err(format!(
                "error: {node} is not built for this configuration; call build(only=[\"{node}\"])"
            )),
            other => errors::artifact(other),
        })
    }

    /// The runner's options, with `only` and `force` checked as `rnpipe build` checks them.
    fn options(
        &self,
        only: Vec<String>,
        force: Vec<String>,
        jobs: usize,
        warnings: Vec<String>,
    ) -> PyResult<BuildOptions> {
        if jobs > runner::MAX_JOBS {
            let most = runner::MAX_JOBS;
            return Err(errors::usage(format!("jobs = {jobs}: at most {most}")));
        }
        for n in &only {
            self.graph.node(n).map_err(errors::usage)?;
        }
        let nodes = self.graph.nodes();
        for f in &force {
            if !nodes.iter().any(|n| &n.id == f || n.stage.name() == f) {
                let mut stages: Vec<&str> = nodes.iter().map(|n| n.stage.name()).collect();
                stages.sort_unstable();
                stages.dedup();
                return Err(errors::usage(format!(
                    "--force {f}: no stage or node of that name in this study; stages: {}",
                    stages.join(", ")
                )));
            }
        }
        Ok(BuildOptions {
            jobs,
            force,
            only,
            dry_run: false,
            cancel: None,
            warnings,
        })
    }
}

#[pymethods]
impl Study {
    /// Load a study: `config` a TOML file (None: the embedded `pipeline.toml`), `profile` one of
    /// its `[profile.NAME]`, `sets` the `--set KEY=VALUE` overrides (TOML values), `store` the
    /// artifact store's folder, `remote` a shared store's URL.
    #[new]
    #[pyo3(signature = (config=None, profile=None, sets=Vec::new(), store=PathBuf::from("artifacts"), remote=None))]
    fn new(
        py: Python<'_>,
        config: Option<PathBuf>,
        profile: Option<String>,
        sets: Vec<String>,
        store: PathBuf,
        remote: Option<String>,
    ) -> PyResult<Self> {
        let loaded = py
            .detach(|| study::load(config.as_deref(), profile.as_deref(), &sets))
            .map_err(errors::config)?;
        let graph = study::graph(&loaded).map_err(errors::build)?;
        let store = open_store(store, remote.as_deref(), &loaded)?;
        Ok(Study {
            loaded: Arc::new(loaded),
            graph: Arc::new(graph),
            store: Arc::new(store),
            config,
            profile,
            sets,
        })
    }

    /// The store's folder.
    #[getter]
    fn store(&self) -> PathBuf {
        self.store.root().to_path_buf()
    }

    /// Where the configuration came from (a file, or `<embedded pipeline.toml>`).
    #[getter]
    fn source(&self) -> String {
        self.loaded.source.clone()
    }

    /// What is unusual in the configuration (values outside their usual ranges), as the CLI
    /// says it.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.loaded.warning_lines()
    }

    /// The resolved configuration (profile and overrides applied), as JSON text.
    fn config_json(&self) -> PyResult<String> {
        errors::json(&self.loaded.config)
    }

    /// The nodes in topological order, as JSON text: `[{node, stage, inputs, key}]`.
    fn nodes_json(&self) -> PyResult<String> {
        let v: Vec<serde_json::Value> = self
            .graph
            .nodes()
            .iter()
            .map(|n| {
                serde_json::json!({"node": n.id, "stage": n.stage.name(), "inputs": n.inputs,
                    "key": self.graph.key(&n.id).unwrap_or_default()})
            })
            .collect();
        errors::json(&v)
    }

    /// `rnpipe status --format json`.
    fn status_json(&self, py: Python<'_>) -> PyResult<String> {
        let (g, s) = (self.graph.clone(), self.store.clone());
        errors::json(&py.detach(|| runner::status_with_remote(&g, &s)))
    }

    /// `rnpipe why NODE`, as JSON text: `{node, stage, code_version, key, inputs, params, state,
    /// reasons}`.
    fn why_json(&self, py: Python<'_>, node: &str) -> PyResult<String> {
        let i = runner::index_of(&self.graph, node).map_err(errors::usage)?;
        let n = &self.graph.nodes()[i];
        let (g, s) = (self.graph.clone(), self.store.clone());
        let st = py
            .detach(|| runner::status(&g, &s))
            .into_iter()
            .nth(i)
            .ok_or_else(|| errors::build("no status for the node"))?;
        errors::json(&serde_json::json!({
            "node": node, "stage": n.stage.name(),
            "code_version": runner::code_version(n.stage.as_ref()),
            "key": st.key, "inputs": self.graph.input_keys(node).map_err(errors::usage)?,
            "params": n.params, "state": st.state, "reasons": st.reasons,
        }))
    }

    /// `rnpipe dag`: the graph as `dot` or `mermaid` text.
    #[pyo3(signature = (format="dot"))]
    fn dag(&self, format: &str) -> PyResult<String> {
        match format {
            "dot" => Ok(self.graph.to_dot()),
            "mermaid" => Ok(self.graph.to_mermaid()),
            _ => Err(errors::usage(format!(
                "format = {format:?}: must be dot or mermaid"
            ))),
        }
    }

    /// `rnpipe build --no-plots`: the stale nodes (of `only` and what they need, if given),
    /// `force` rebuilding the stages or nodes named, on `jobs` threads (0: every core). The
    /// callback receives the progress events ([`build::run`]). Returns the report as JSON text;
    /// a node that failed raises `BuildError`, an interrupt `KeyboardInterrupt`.
    #[pyo3(signature = (only=Vec::new(), force=Vec::new(), jobs=0, callback=None))]
    fn build_json(
        &self,
        py: Python<'_>,
        only: Vec<String>,
        force: Vec<String>,
        jobs: usize,
        callback: Option<Py<PyAny>>,
    ) -> PyResult<String> {
        let job = Job {
            graph: self.graph.clone(),
            store: self.store.clone(),
            options: self.options(only, force, jobs, self.loaded.warning_lines())?,
        };
        let rep = build::run(py, job, callback)?;
        if let Some(m) = rep.failure() {
            return Err(errors::build(m));
        }
        errors::json(&rep)
    }

    /// How many nodes a build of `only` (all if empty) visits.
    #[pyo3(signature = (only=Vec::new()))]
    fn count(&self, only: Vec<String>) -> PyResult<usize> {
        if only.is_empty() {
            return Ok(self.graph.nodes().len());
        }
        Ok(self.graph.closure(&only).map_err(errors::usage)?.len())
    }

    /// `rnpipe export TABLE`: the public table as `{columns, values, labels}`
    /// ([`table_dict`]), with the CLI's options as keywords.
    #[pyo3(signature = (table, **options))]
    fn export<'py>(
        &self,
        py: Python<'py>,
        table: &str,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let opts = match options {
            Some(o) => export_options(o)?,
            None => ExportOptions::default(),
        };
        let (l, g, s) = (self.loaded.clone(), self.graph.clone(), self.store.clone());
        let name = table.to_string();
        let t = py
            .detach(|| study::export::table(&l, &g, &s, &name, &opts))
            .map_err(errors::export)?;
        table_dict(py, &t)
    }

    /// One array of a node's artifact (the current configuration's): `{name, values, axes,
    /// unit, dtype}`.
    fn array<'py>(&self, py: Python<'py>, node: &str, name: &str) -> PyResult<Bound<'py, PyDict>> {
        let art = self.current(py, node)?;
        let a = art.payload.get(name).map_err(errors::usage)?;
        array_dict(py, a)
    }

    /// A node's whole artifact: `{meta, arrays}` ([`artifact_dict`]).
    fn artifact<'py>(&self, py: Python<'py>, node: &str) -> PyResult<Bound<'py, PyDict>> {
        let art = self.current(py, node)?;
        artifact_dict(py, &art)
    }

    /// The artifact file of a node's current key (it may not exist yet).
    fn object_path(&self, node: &str) -> PyResult<PathBuf> {
        let key = self.graph.key(node).map_err(errors::usage)?;
        Ok(self.store.object_path(key))
    }

    /// `rnpipe plot --out OUT`: every figure whose artifacts are built; the files written.
    fn figures(&self, py: Python<'_>, out: PathBuf) -> PyResult<Vec<PathBuf>> {
        new_or_existing_folder(&out, "out").map_err(errors::usage)?;
        let (l, g, s) = (self.loaded.clone(), self.graph.clone(), self.store.clone());
        py.detach(|| study::plots::write_figures(&l, &g, &s, &out))
            .map_err(errors::build)
    }

    /// `rnpipe report --out OUT`: the report and its figures; the files written.
    fn report(&self, py: Python<'_>, out: PathBuf) -> PyResult<Vec<PathBuf>> {
        new_or_existing_folder(&out, "out").map_err(errors::usage)?;
        let (l, g, s) = (self.loaded.clone(), self.graph.clone(), self.store.clone());
        let (c, p, sets) = (self.config.clone(), self.profile.clone(), self.sets.clone());
        py.detach(|| {
            let variants = study::differences::variants(c.as_deref(), p.as_deref(), &sets);
            study::report::write(&l, &g, &s, &variants, &out)
        })
        .map_err(errors::build)
    }

    /// `rnpipe sweep`: the studies of `axes` (`KEY=V1,V2,...` each) and `studies`
    /// (`KEY=VALUE;KEY=VALUE` each; with `differences` the report's hypotheses too) on top of
    /// this study's overrides, or `[sweep]` of its configuration if neither is given; each built
    /// (unless `collect`), then the results table as JSON text `{columns, rows}`. The callback
    /// receives `("study", label, index, count)` and `("total", "", nodes, None)` before each
    /// study's build events.
    #[pyo3(signature = (axes=Vec::new(), studies=Vec::new(), differences=false, collect=false, jobs=0, callback=None))]
    #[allow(clippy::too_many_arguments)]
    fn sweep_json(
        &self,
        py: Python<'_>,
        axes: Vec<String>,
        studies: Vec<String>,
        differences: bool,
        collect: bool,
        jobs: usize,
        callback: Option<Py<PyAny>>,
    ) -> PyResult<String> {
        let mut sets = self.sets.clone();
        sets.extend(axes);
        let mut studies = studies;
        if differences {
            studies.extend(study::differences::study_args());
        }
        let (c, p) = (self.config.clone(), self.profile.clone());
        let sweep = py
            .detach(|| study::sweep::define(c.as_deref(), p.as_deref(), &sets, &studies))
            .map_err(errors::config)?;
        if !collect {
            let n = sweep.members.len();
            for m in &sweep.members {
                if let Some(cb) = &callback {
                    cb.call1(py, ("study", m.point.label(), m.point.index, n))?;
                    cb.call1(py, ("total", "", m.graph.nodes().len(), py.None()))?;
                }
                let job = Job {
                    graph: Arc::new(study::graph(&m.study).map_err(errors::build)?),
                    store: self.store.clone(),
                    options: self.options(vec![], vec![], jobs, m.study.warning_lines())?,
                };
                let rep = build::run(py, job, callback.as_ref().map(|c| c.clone_ref(py)))?;
                if let Some(msg) = rep.failure() {
                    return Err(errors::build(format!(
                        "study {} ({}): {msg}",
                        m.point.index,
                        m.point.label()
                    )));
                }
            }
        }
        let s = self.store.clone();
        let r = py
            .detach(|| study::sweep::results(&sweep.def, &sweep.members, &s))
            .map_err(errors::build)?;
        errors::json(&r.to_json())
    }
}

/// The public tables and their layouts, as JSON text: `[{name, options, dims, axes, complex,
/// columns: [{name, unit, about}]}]` (`dims` the index columns, `axes` their axis names).
#[pyfunction]
pub fn tables() -> PyResult<String> {
    let v: Vec<serde_json::Value> = study::public_tables()
        .map(|t| {
            let columns: Vec<serde_json::Value> = t
                .layout
                .columns
                .iter()
                .map(|c| serde_json::json!({"name": c.name, "unit": c.unit, "about": c.about}))
                .collect();
            let options: Vec<String> = t
                .options
                .iter()
                .map(|f| f.flag().trim_start_matches("--").replace('-', "_"))
                .collect();
            let dims: Vec<&str> = t.layout.dims.iter().map(|d| d.column).collect();
            let axes: Vec<&str> = t.layout.dims.iter().map(|d| d.axis).collect();
            serde_json::json!({"name": t.name, "options": options, "dims": dims, "axes": axes,
                "complex": t.layout.complex, "columns": columns})
        })
        .collect();
    errors::json(&v)
}

/// The embedded default configuration (`pipeline.toml`).
#[pyfunction]
pub fn embedded_config() -> &'static str {
    study::EMBEDDED_PIPELINE
}
