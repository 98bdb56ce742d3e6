//! The `rnpipe` command line: a thin layer that turns commands into calls to the study, the
//! runner and the store. Exit codes: 0 success, 1 a failed build or runtime error, 2 bad input
//! (configuration, arguments, files handed in).

pub mod output;
pub mod progress;

use crate::config::ConfigErrors;
use crate::runner::{self, Action, BuildOptions, Graph};
use crate::store::Store;
use crate::study::{self, export, LoadedStudy};
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// rnpipe predicts wheel/rail rolling noise of high-speed trains on slab track from first
/// principles, as a staged pipeline of cached, content-hashed artifacts.
///
/// The study is described by a TOML file (default: the embedded `pipeline.toml`, the paper's
/// train and track). `rnpipe build` computes every stage whose inputs changed and reuses the
/// rest; `status`, `why` and `show` explain what is cached and why; `export` writes tables for
/// Python or MATLAB.
///
/// Examples:
///   rnpipe build                               # the default study, figures in ./out
///   rnpipe --profile smoke build               # reduced grids (CI smoke run)
///   rnpipe --set track.pad_stiffness_n_per_m=8e7 status
///   rnpipe export track.receptance --speed-kmh 350 --at joint -o q.csv
///   rnpipe export track.receptance@350kmh --array q_tilde --format npy -o q.npy
///   rnpipe export wheelset.receptance --speed-kmh 350 -o aw.csv
///   rnpipe export wheelset.modes --speed-kmh 350 --format json
///   rnpipe export wheelset.mesh --format msh -o wheel.msh   # edit, then --set wheelset.mesh='"wheel.msh"'
///   rnpipe export forces --speed-kmh 250 --group group --loading sym -o f.csv
///   rnpipe --remote s3://team-bucket/rnpipe store push      # share the library (AWS_* creds)
///   rnpipe --set roughness.seed=1,2,3 sweep                 # a sweep: three studies, one store
///   rnpipe sweep --emit slurm                               # the embedded [sweep] on Slurm
#[derive(Parser, Debug)]
#[command(name = "rnpipe", version, verbatim_doc_comment)]
pub struct Cli {
    /// Study configuration (TOML). Default: the embedded pipeline.toml.
    #[arg(long, global = true, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Apply the profile `[profile.NAME]` of the configuration (e.g. `smoke`).
    #[arg(long, global = true, value_name = "NAME")]
    pub profile: Option<String>,
    /// Override a value: `--set track.pad_stiffness_n_per_m=6e7` (repeatable; value in TOML syntax).
    #[arg(long = "set", global = true, value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Artifact store directory (a shared folder works for a team).
    #[arg(
        long,
        global = true,
        env = "RNPIPE_STORE",
        default_value = "artifacts",
        value_name = "DIR"
    )]
    pub store: PathBuf,
    /// A remote store behind the local one (a team's shared library): keys missing locally are
    /// fetched from it and verified; `rnpipe store push` uploads. file:///shared/dir,
    /// s3://bucket/prefix (credentials and endpoint from AWS_*), gs://, az://, https://.
    /// Default: `[store] remote` of the configuration.
    #[arg(long, global = true, env = "RNPIPE_REMOTE", value_name = "URL")]
    pub remote: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long, short = 'j', global = true, default_value_t = 0)]
    pub jobs: usize,
    /// Command.
    #[command(subcommand)]
    pub command: Command,
}

/// Output format of `status`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum StatusFormat {
    /// One line per node.
    Text,
    /// JSON array.
    Json,
}

/// Build report format.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum ReportFormat {
    /// JSON on standard output.
    Json,
}

/// Graph format.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum DagFormat {
    /// Graphviz DOT.
    Dot,
    /// Mermaid flowchart.
    Mermaid,
}

/// Export format.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum ExportFormat {
    /// Comma-separated values with a header line.
    Csv,
    /// JSON: `{"columns": [...], "rows": [[...], ...]}`.
    Json,
    /// NumPy .npy (tables as structured arrays with named fields).
    Npy,
    /// Gmsh .msh v4 ASCII (only for `wheelset.mesh`: the cross-section, to edit and feed back
    /// through `wheelset.mesh = "file.msh"`).
    Msh,
}

/// Commands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Build the study incrementally: compute stale or missing nodes, reuse the rest, write the
    /// figures and the report (out/index.html).
    Build {
        /// Show what would be built without computing.
        #[arg(long)]
        dry_run: bool,
        /// Rebuild nodes of this stage or with this id even if cached (repeatable).
        #[arg(long, value_name = "STAGE")]
        force: Vec<String>,
        /// Build only this node and its inputs (repeatable).
        #[arg(long, value_name = "NODE")]
        only: Vec<String>,
        /// Print a machine-readable report on standard output.
        #[arg(long, value_enum)]
        report: Option<ReportFormat>,
        /// Where figures go.
        #[arg(long, default_value = "out", value_name = "DIR")]
        out: PathBuf,
        /// Do not write figures.
        #[arg(long)]
        no_plots: bool,
    },
    /// Every node: fresh, stale or missing, with the reason.
    Status {
        /// Output format.
        #[arg(long, value_enum, default_value = "text")]
        format: StatusFormat,
    },
    /// Metadata and lineage of a node's artifact.
    Show {
        /// Node id (see `rnpipe dag`).
        node: String,
    },
    /// What a node's key depends on and, when stale, what changed since the artifact on record.
    Why {
        /// Node id.
        node: String,
    },
    /// The graph as DOT or Mermaid.
    Dag {
        /// Output format.
        #[arg(long, value_enum, default_value = "dot")]
        format: DagFormat,
    },
    /// Export a public table (or a node's raw array with --array) as CSV, JSON or NPY.
    Export {
        #[arg(help = table_names_help())]
        name: String,
        /// Output format.
        #[arg(long, value_enum, default_value = "csv")]
        format: ExportFormat,
        /// Output file (default: standard output; required for npy).
        #[arg(short = 'o', long, value_name = "FILE")]
        output: Option<PathBuf>,
        /// track.receptance: load speed in km/h (0 = stationary).
        #[arg(long)]
        speed_kmh: Option<f64>,
        /// track.receptance: loading case sym, anti or single (one rail loaded).
        #[arg(long)]
        loading: Option<String>,
        /// track.receptance: load position at t = 0: joint, midspan, fastener or metres from a joint.
        #[arg(long)]
        at: Option<String>,
        /// track.receptance: transfer receptance at x' metres ahead of the load.
        #[arg(long)]
        x_prime: Option<f64>,
        /// wheelset.surface_velocity: the frequency in Hz; track.rstf, track.sstf: only this
        /// frequency, on a finer beta grid (default: the 1/3-octave centres).
        #[arg(long)]
        frequency_hz: Option<f64>,
        /// wheelset.surface_velocity: only this circumferential order (default: all);
        /// track.sstf: the lateral function Phi_j (default 0, the uniform one).
        #[arg(long, allow_hyphen_values = true)]
        order: Option<i32>,
        /// track.rstf: the vibrating rail, right (the near one, default) or left.
        #[arg(long)]
        rail: Option<String>,
        /// forces: the group of wheelsets: single, group (two adjacent bogies), lead, block
        /// (wheelsets 3-6), train (all, the paper's strategy) or extraN.
        #[arg(long)]
        group: Option<String>,
        /// Export this raw array of node NAME instead of a table (npy keeps its shape and dtype).
        #[arg(long, value_name = "ARRAY")]
        array: Option<String>,
    },
    /// Write the report (index.html, report.md, figures) from the artifacts in the store: the
    /// paper's Figs. 7-13 and 15-18 and Table 2, with the configuration and artifact keys.
    Report {
        /// Output directory.
        #[arg(long, default_value = "out", value_name = "DIR")]
        out: PathBuf,
    },
    /// Write the figures from the artifacts in the store.
    Plot {
        /// Output directory.
        #[arg(long, default_value = "out", value_name = "DIR")]
        out: PathBuf,
    },
    /// Remove artifacts not needed by the given configurations.
    Gc {
        /// Keep every node of this configuration (repeatable; default: the current one).
        #[arg(long, value_name = "FILE")]
        keep_config: Vec<PathBuf>,
        /// Only remove unreferenced artifacts older than this many days.
        #[arg(long, default_value_t = 0.0)]
        older_than_days: f64,
        /// Then remove the oldest unreferenced artifacts until the store is below this size (MiB).
        #[arg(long)]
        max_size_mib: Option<f64>,
        /// List what would be removed and how many bytes.
        #[arg(long)]
        dry_run: bool,
    },
    /// Build a set of studies on one store and tabulate their levels: `[sweep]` of the
    /// configuration, or the command line's axes and listed studies (which replace it). Every
    /// `--set KEY=V1,V2,…` whose value is a comma-separated list of TOML values is an axis; the
    /// studies are the listed ones (`--study`, or the study itself) crossed with the axes'
    /// cartesian product. Nodes shared by several studies are computed once. Writes
    /// OUT/sweep_results.csv and .json (`sweep.results`: a row per study, its parameters and the
    /// overall L_Aeq of total, wheel, rail and slab at each receiver and speed) and
    /// OUT/sweep_results.svg/.png.
    ///
    /// On a cluster: `--emit slurm` writes OUT/slurm/submit.sh (one job array per dependency
    /// layer of the nodes not yet in the store, each task `rnpipe build --only NODE`, then a
    /// collect job); `--collect` writes the table from the store without building.
    ///
    /// Examples:
    ///   rnpipe sweep                                         # the embedded [sweep]
    ///   rnpipe --set track.pad_stiffness_n_per_m=5e7,8e7 --set roughness.seed=1,2,3 sweep
    ///   rnpipe sweep --study 'track.pad_stiffness_n_per_m=2.7e7;track.pad_loss_factor=0.25'
    ///   rnpipe --store /shared/rnpipe sweep --emit slurm --sbatch=--partition=short
    ///   bash out/slurm/submit.sh                              # the jobs end with --collect
    ///   rnpipe --store /shared/rnpipe sweep --collect         # the table, by hand
    #[command(verbatim_doc_comment)]
    Sweep {
        /// Where the results table (and, with --emit, the scripts in OUT/slurm) go.
        #[arg(long, default_value = "out", value_name = "DIR")]
        out: PathBuf,
        /// A listed study: its overrides, `KEY=VALUE;KEY=VALUE` (repeatable).
        #[arg(long = "study", value_name = "KEY=VALUE;...")]
        studies: Vec<String>,
        /// Write batch scripts for a cluster instead of building here.
        #[arg(long, value_enum, value_name = "SCHEDULER", conflicts_with = "collect")]
        emit: Option<Emit>,
        /// Gather the results of a sweep built elsewhere (by the Slurm jobs) from the store,
        /// without building.
        #[arg(long)]
        collect: bool,
        /// --emit: one task per node (layers with dependencies, every node computed once) or per
        /// study (one array, no dependencies; shared nodes may be computed by several tasks).
        #[arg(long, value_enum, default_value = "node")]
        per: Per,
        /// --emit: CPUs per task (rnpipe's -j inside the task).
        #[arg(long, default_value_t = 2, value_name = "N")]
        cpus_per_task: usize,
        /// --emit: a further sbatch argument for every job, e.g. --sbatch=--partition=short
        /// --sbatch=--time=02:00:00 (repeatable).
        #[arg(long = "sbatch", value_name = "ARG", allow_hyphen_values = true)]
        sbatch: Vec<String>,
        /// --emit: the rnpipe executable as the cluster's hosts see it (default: this one).
        #[arg(long, value_name = "PATH")]
        rnpipe: Option<PathBuf>,
        /// List the studies and how many of their nodes are not in the store; build nothing.
        #[arg(long, conflicts_with_all = ["emit", "collect"])]
        dry_run: bool,
        /// Print a machine-readable report (every study's build) on standard output.
        #[arg(long, value_enum)]
        report: Option<ReportFormat>,
    },
    /// Share artifacts with the remote store (`--remote`, RNPIPE_REMOTE or `[store] remote`).
    Store {
        /// push or pull.
        #[command(subcommand)]
        action: StoreAction,
    },
    /// Remove every artifact of the store.
    Clean {
        /// List what would be removed.
        #[arg(long)]
        dry_run: bool,
    },
}

/// Schedulers `rnpipe sweep --emit` writes for.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum Emit {
    /// Slurm: sbatch job arrays with afterok dependencies.
    Slurm,
}

/// Granularity of a cluster task.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum Per {
    /// One node per task.
    Node,
    /// One study per task.
    Study,
}

/// `rnpipe store` actions.
#[derive(Subcommand, Debug)]
pub enum StoreAction {
    /// Upload the local artifacts of these nodes (default: every node of the study that is
    /// built) unless the remote has them (put-if-absent: safe when teammates push at once).
    Push {
        /// Node ids (see `rnpipe dag`).
        nodes: Vec<String>,
    },
    /// Download these nodes' artifacts (default: every node of the study), verified by hash
    /// before they enter the local store; a corrupt download is reported and left out.
    Pull {
        /// Node ids.
        nodes: Vec<String>,
    },
}

/// Errors with their exit codes.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: exit 2.
    Input(String),
    /// Anything else: exit 1.
    Failed(String),
}

impl From<ConfigErrors> for CliError {
    fn from(e: ConfigErrors) -> Self {
        CliError::Input(e.to_string())
    }
}

fn failed(e: impl std::fmt::Display) -> CliError {
    CliError::Failed(format!("error: {e}"))
}

fn input(e: impl std::fmt::Display) -> CliError {
    CliError::Input(format!("error: {e}"))
}

fn load(cli: &Cli) -> Result<(LoadedStudy, Graph), CliError> {
    let s = study::load(cli.config.as_deref(), cli.profile.as_deref(), &cli.sets)?;
    let g = study::graph(&s).map_err(failed)?;
    Ok((s, g))
}

fn open_store(cli: &Cli) -> Result<Store, CliError> {
    let store = Store::open(&cli.store).map_err(failed)?;
    match &cli.remote {
        Some(url) if !url.is_empty() => Ok(store.with_remote(
            crate::store::remote::Remote::open(url).map_err(|e| input(format!("--remote: {e}")))?,
        )),
        _ => Ok(store),
    }
}

/// The store with the configuration's `[store] remote` when neither `--remote` nor
/// `RNPIPE_REMOTE` is given.
fn open_store_for(cli: &Cli, s: &LoadedStudy) -> Result<Store, CliError> {
    let store = open_store(cli)?;
    let url = &s.config.store.remote;
    if store.remote().is_some() || url.is_empty() {
        return Ok(store);
    }
    Ok(store.with_remote(
        crate::store::remote::Remote::open(url).map_err(|e| input(format!("store.remote: {e}")))?,
    ))
}

/// Run a parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match &cli.command {
        Command::Build {
            dry_run,
            force,
            only,
            report,
            out,
            no_plots,
        } => {
            let (s, g) = load(&cli)?;
            for n in only {
                g.node(n).map_err(input)?;
            }
            let store = open_store_for(&cli, &s)?;
            let opts = BuildOptions {
                jobs: cli.jobs,
                force: force.clone(),
                only: only.clone(),
                dry_run: *dry_run,
            };
            let obs = progress::TermObserver::new();
            let rep = runner::build(&g, &store, &opts, &obs).map_err(failed)?;
            obs.clear();
            if report.is_some() {
                println!("{}", serde_json::to_string_pretty(&rep).map_err(failed)?);
            }
            let built = rep
                .nodes
                .iter()
                .filter(|n| n.action == Action::Built)
                .count();
            let reused = rep
                .nodes
                .iter()
                .filter(|n| n.action == Action::Reused)
                .count();
            let pulled = rep
                .nodes
                .iter()
                .filter(|n| n.action == Action::Pulled)
                .count();
            let pulled = if pulled > 0 {
                format!(", {pulled} pulled from the remote")
            } else {
                String::new()
            };
            eprintln!(
                "{} nodes: {built} built, {reused} reused{pulled}, {:.2} s",
                rep.nodes.len(),
                rep.seconds
            );
            if !rep.ok() {
                let bad: Vec<String> = rep
                    .nodes
                    .iter()
                    .filter(|n| matches!(n.action, Action::Failed | Action::Skipped))
                    .map(|n| format!("{} ({})", n.node, n.message.clone().unwrap_or_default()))
                    .collect();
                return Err(CliError::Failed(format!(
                    "error: build failed: {}",
                    bad.join("; ")
                )));
            }
            if !*dry_run && !*no_plots {
                let files = study::report::write(&s, &g, &store, out).map_err(failed)?;
                if !files.is_empty() {
                    eprintln!(
                        "figures: {}",
                        files
                            .iter()
                            .map(|p| p.display().to_string())
                            .collect::<Vec<_>>()
                            .join(", ")
                    );
                }
            }
            Ok(())
        }
        Command::Status { format } => {
            let (s, g) = load(&cli)?;
            let store = open_store_for(&cli, &s)?;
            let mut st = runner::status(&g, &store);
            if let Some(remote) = store.remote() {
                // What a build would pull instead of computing.
                for n in st.iter_mut().filter(|n| n.state != "fresh") {
                    n.reasons.push(match remote.contains(&n.key) {
                        Ok(true) => "on the remote: a build pulls it".into(),
                        Ok(false) => "not on the remote".into(),
                        Err(e) => format!("remote unreachable: {e}"),
                    });
                }
            }
            match format {
                StatusFormat::Json => {
                    println!("{}", serde_json::to_string_pretty(&st).map_err(failed)?)
                }
                StatusFormat::Text => {
                    for s in &st {
                        println!(
                            "{:<8} {:<34} {}  {}",
                            s.state,
                            s.node,
                            &s.key[..12],
                            s.reasons.join("; ")
                        );
                    }
                }
            }
            Ok(())
        }
        Command::Show { node } => {
            let (_, g) = load(&cli)?;
            let store = open_store(&cli)?;
            let key = g.key(node).map_err(input)?.to_string();
            let which = if store.exists(&key) {
                Some(key.clone())
            } else {
                store.get_ref(node)
            };
            let Some(k) = which else {
                return Err(CliError::Failed(format!(
                    "error: {node} has never been built in {}",
                    cli.store.display()
                )));
            };
            let a = store.read(&k).map_err(failed)?;
            let arrays: Vec<serde_json::Value> = a
                .payload
                .arrays
                .iter()
                .map(|x| serde_json::json!({"name": x.name, "dtype": x.dtype.numpy(), "shape": x.shape, "axes": x.axes, "unit": x.unit}))
                .collect();
            let v = serde_json::json!({
                "node": a.meta.node, "stage": a.meta.stage, "key": a.meta.key,
                "current": k == key, "code_version": a.meta.code_version,
                "rnpipe_version": a.meta.rnpipe_version, "format_version": a.meta.format_version,
                "created_unix": a.meta.created_unix, "wall_seconds": a.meta.wall_seconds,
                "payload_blake3": a.meta.payload_blake3, "inputs": a.meta.inputs,
                "params": a.meta.params, "arrays": arrays, "file": store.object_path(&k),
            });
            println!("{}", serde_json::to_string_pretty(&v).map_err(failed)?);
            Ok(())
        }
        Command::Why { node } => {
            let (_, g) = load(&cli)?;
            let store = open_store(&cli)?;
            let i = runner::index_of(&g, node).map_err(input)?;
            let n = &g.nodes()[i];
            println!("node     {node}");
            println!(
                "stage    {} (code version {})",
                n.stage.name(),
                runner::code_version(n.stage.as_ref())
            );
            println!("key      {}", g.key(node).map_err(input)?);
            for (id, k) in g.input_keys(node).map_err(input)? {
                println!("input    {id} = {}", &k[..16]);
            }
            println!(
                "params   {}",
                serde_json::to_string(&n.params).map_err(failed)?
            );
            let st = runner::status(&g, &store)
                .into_iter()
                .nth(i)
                .expect("status per node");
            println!("state    {}", st.state);
            for r in st.reasons {
                println!("  because {r}");
            }
            Ok(())
        }
        Command::Dag { format } => {
            let (_, g) = load(&cli)?;
            match format {
                DagFormat::Dot => print!("{}", g.to_dot()),
                DagFormat::Mermaid => print!("{}", g.to_mermaid()),
            }
            Ok(())
        }
        Command::Export {
            name,
            format,
            output,
            speed_kmh,
            loading,
            at,
            x_prime,
            frequency_hz,
            order,
            group,
            rail,
            array,
        } => {
            let (s, g) = load(&cli)?;
            let store = open_store(&cli)?;
            if name == "wheelset.mesh" {
                let (_, mesh) = export::wheelset_model(&g, &store).map_err(|e| match e {
                    export::ExportError::Usage(u) => CliError::Input(u.to_string()),
                    other => failed(other),
                })?;
                return output::write_mesh(&mesh, *format, output.as_deref()).map_err(failed);
            }
            if matches!(format, ExportFormat::Msh) {
                return Err(input("--format msh is only for wheelset.mesh"));
            }
            if let Some(arr) = array {
                let key = g.key(name).map_err(input)?;
                let a = store
                    .read(key)
                    .map_err(|e| failed(format!("{name}: {e}")))?;
                let x = a.payload.get(arr).map_err(input)?;
                return output::write_array(x, *format, output.as_deref()).map_err(failed);
            }
            let opts = export::ExportOptions {
                speed_kmh: *speed_kmh,
                loading: loading.clone(),
                at: at.clone(),
                x_prime: *x_prime,
                frequency_hz: *frequency_hz,
                order: *order,
                group: group.clone(),
                rail: rail.clone(),
            };
            let t = export::table(&s, &g, &store, name, &opts).map_err(|e| match e {
                export::ExportError::Usage(u) => CliError::Input(u.to_string()),
                other => failed(other),
            })?;
            output::write_table(&t, *format, output.as_deref()).map_err(failed)
        }
        Command::Sweep { .. } => sweep(&cli),
        Command::Store { action } => {
            let (s, g) = load(&cli)?;
            let store = open_store_for(&cli, &s)?;
            let Some(remote) = store.remote() else {
                return Err(input(
                    "no remote store: give --remote URL, RNPIPE_REMOTE or [store] remote",
                ));
            };
            let (nodes, push) = match action {
                StoreAction::Push { nodes } => (nodes, true),
                StoreAction::Pull { nodes } => (nodes, false),
            };
            for n in nodes.iter() {
                g.node(n).map_err(input)?;
            }
            let ids: Vec<String> = if nodes.is_empty() {
                g.nodes().iter().map(|n| n.id.clone()).collect()
            } else {
                nodes.clone()
            };
            let mut bad = 0;
            for id in &ids {
                let key = g.key(id).map_err(input)?;
                let what = if push {
                    if !store.exists(key) {
                        "not built".to_string()
                    } else {
                        match store.push(key) {
                            Ok(crate::store::remote::Upload::Written) => "pushed".into(),
                            Ok(crate::store::remote::Upload::AlreadyThere) => {
                                "already on the remote".into()
                            }
                            Err(e) => {
                                bad += 1;
                                format!("failed: {e}")
                            }
                        }
                    }
                } else if store.verify(key).is_ok() {
                    "present".into()
                } else {
                    match store.pull(key) {
                        Ok(true) => "pulled".into(),
                        Ok(false) => "not on the remote".into(),
                        Err(e) => {
                            bad += 1;
                            format!("failed: {e}")
                        }
                    }
                };
                println!(
                    "{:<8} {id:<34} {}  {what}",
                    if push { "push" } else { "pull" },
                    &key[..12]
                );
            }
            eprintln!("remote: {}", remote.url());
            if bad > 0 {
                return Err(CliError::Failed(format!("error: {bad} node(s) failed")));
            }
            Ok(())
        }
        Command::Report { out } => {
            let (s, g) = load(&cli)?;
            let store = open_store(&cli)?;
            let files = study::report::write(&s, &g, &store, out).map_err(failed)?;
            eprintln!("report: {}", out.join("index.html").display());
            for f in files {
                println!("{}", f.display());
            }
            Ok(())
        }
        Command::Plot { out } => {
            let (s, g) = load(&cli)?;
            let store = open_store(&cli)?;
            let files = study::plots::write_figures(&s, &g, &store, out).map_err(failed)?;
            if files.is_empty() {
                return Err(CliError::Failed(
                    "error: nothing to plot: build first".into(),
                ));
            }
            for f in files {
                println!("{}", f.display());
            }
            Ok(())
        }
        Command::Gc {
            keep_config,
            older_than_days,
            max_size_mib,
            dry_run,
        } => {
            let store = open_store(&cli)?;
            let mut keep = std::collections::HashSet::new();
            let configs: Vec<Option<PathBuf>> = if keep_config.is_empty() {
                vec![cli.config.clone()]
            } else {
                keep_config.iter().cloned().map(Some).collect()
            };
            for c in configs {
                let s = study::load(c.as_deref(), cli.profile.as_deref(), &cli.sets)?;
                let g = study::graph(&s).map_err(failed)?;
                for n in g.nodes() {
                    keep.insert(g.key(&n.id).map_err(failed)?.to_string());
                }
            }
            let objects = store.list().map_err(failed)?;
            let min_age = (older_than_days * 86400.0) as u64;
            let mut candidates: Vec<_> = objects
                .iter()
                .filter(|o| {
                    o.key.as_ref().is_none_or(|k| !keep.contains(k)) && o.age_seconds >= min_age
                })
                .cloned()
                .collect();
            let mut remove: Vec<_> = candidates.clone();
            if let Some(limit) = max_size_mib {
                // Only as much as needed to get under the limit, oldest first.
                candidates.sort_by_key(|o| std::cmp::Reverse(o.age_seconds));
                let mut total: u64 = objects.iter().map(|o| o.bytes).sum();
                let limit = (limit * 1024.0 * 1024.0) as u64;
                remove = candidates
                    .into_iter()
                    .take_while(|o| {
                        let go = total > limit;
                        total = total.saturating_sub(o.bytes);
                        go
                    })
                    .collect();
            }
            let bytes: u64 = remove.iter().map(|o| o.bytes).sum();
            for o in &remove {
                println!(
                    "{} {} ({} bytes)",
                    if *dry_run { "would remove" } else { "removed" },
                    o.path.display(),
                    o.bytes
                );
                if !dry_run {
                    store.remove(o).map_err(failed)?;
                }
            }
            println!(
                "{} {} objects, {bytes} bytes; kept {}",
                if *dry_run { "would remove" } else { "removed" },
                remove.len(),
                objects.len() - remove.len()
            );
            Ok(())
        }
        Command::Clean { dry_run } => {
            let store = open_store(&cli)?;
            let objects = store.list().map_err(failed)?;
            let bytes: u64 = objects.iter().map(|o| o.bytes).sum();
            if !dry_run {
                for o in &objects {
                    store.remove(o).map_err(failed)?;
                }
            }
            println!(
                "{} {} objects, {bytes} bytes from {}",
                if *dry_run { "would remove" } else { "removed" },
                objects.len(),
                cli.store.display()
            );
            Ok(())
        }
    }
}

/// `rnpipe sweep`: define the studies, then build them here, emit cluster scripts, or collect.
fn sweep(cli: &Cli) -> Result<(), CliError> {
    let Command::Sweep {
        out,
        studies,
        emit,
        collect,
        per,
        cpus_per_task,
        sbatch,
        rnpipe,
        dry_run,
        report,
    } = &cli.command
    else {
        unreachable!("sweep() runs the sweep command")
    };
    use study::sweep::{self as sw, Definition};
    let (axes, fixed) = sw::axes(&cli.sets)?;
    let from_args = !axes.is_empty() || !studies.is_empty();
    let def = if from_args {
        Definition::from_args(axes.clone(), studies)?
    } else {
        let base = study::load(cli.config.as_deref(), cli.profile.as_deref(), &fixed)?;
        Definition::from_config(&base.config.sweep)?
    };
    if def.is_empty() {
        return Err(input(
            "the sweep has no studies: give axes or studies in [sweep] of the configuration, --set KEY=V1,V2,... axes or --study 'KEY=VALUE;...' lists",
        ));
    }
    let points = def.points();
    let members = sw::load_members(
        cli.config.as_deref(),
        cli.profile.as_deref(),
        &fixed,
        &points,
    )?;
    let store = open_store_for(cli, &members[0].study)?;
    if *dry_run {
        let all = sw::layers(&members);
        let todo: usize = sw::pending(&all, |k| !store.exists(k))
            .iter()
            .map(Vec::len)
            .sum();
        let all: usize = all.iter().map(Vec::len).sum();
        for m in &members {
            let n = m.graph.nodes().len();
            let missing = m
                .graph
                .nodes()
                .iter()
                .filter(|x| !store.exists(m.graph.key(&x.id).expect("node of the graph")))
                .count();
            println!(
                "study {:<3} {missing:>3}/{n:<3} nodes to build  {}",
                m.point.index,
                m.point.label()
            );
        }
        println!(
            "{} studies, {all} distinct nodes, {todo} not in the store",
            members.len()
        );
        return Ok(());
    }
    if let Some(Emit::Slurm) = emit {
        if *cpus_per_task == 0 {
            return Err(input("--cpus-per-task 0: must be at least 1"));
        }
        let abs = |p: &std::path::Path| std::path::absolute(p).map_err(failed);
        let mut common = vec![format!("--store={}", abs(&cli.store)?.display())];
        if let Some(c) = &cli.config {
            common.push(format!("--config={}", abs(c)?.display()));
        }
        if let Some(p) = &cli.profile {
            common.push(format!("--profile={p}"));
        }
        if let Some(r) = cli.remote.as_ref().filter(|r| !r.is_empty()) {
            common.push(format!("--remote={r}"));
        }
        common.extend(fixed.iter().map(|s| format!("--set={s}")));
        let mut sweep_args = vec![];
        if from_args {
            sweep_args.extend(
                axes.iter()
                    .map(|a| format!("--set={}={}", a.key, a.values.join(","))),
            );
            sweep_args.extend(studies.iter().map(|s| format!("--study={s}")));
        }
        let all = sw::layers(&members);
        let todo = sw::pending(&all, |k| !store.exists(k));
        let exe = match rnpipe {
            Some(p) => abs(p)?,
            None => std::env::current_exe().map_err(failed)?,
        };
        let opts = study::slurm::SlurmOptions {
            rnpipe: exe,
            common,
            sweep_args,
            out: abs(out)?,
            cpus_per_task: *cpus_per_task,
            sbatch: sbatch.clone(),
            per: match per {
                Per::Node => study::slurm::Per::Node,
                Per::Study => study::slurm::Per::Study,
            },
        };
        let dir = out.join("slurm");
        std::fs::create_dir_all(dir.join("logs")).map_err(failed)?;
        for f in study::slurm::emit(&members, &todo, &opts) {
            let path = dir.join(&f.name);
            crate::store::write_atomic(&path, f.text.as_bytes()).map_err(failed)?;
            if f.executable {
                use std::os::unix::fs::PermissionsExt;
                std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755))
                    .map_err(failed)?;
            }
        }
        let distinct: usize = all.iter().map(Vec::len).sum();
        let left: usize = todo.iter().map(Vec::len).sum();
        eprintln!(
            "{} studies, {distinct} distinct nodes, {left} not in the store: {} in {} job array(s); submit with: bash {}",
            members.len(),
            match opts.per {
                study::slurm::Per::Node => format!("{left} node tasks"),
                study::slurm::Per::Study => format!("{} study tasks", members.len()),
            },
            match opts.per {
                study::slurm::Per::Node => todo.len(),
                study::slurm::Per::Study => 1,
            },
            dir.join("submit.sh").display()
        );
        return Ok(());
    }
    let mut reports = vec![];
    let mut built_keys: std::collections::BTreeMap<String, usize> = Default::default();
    let mut distinct: std::collections::BTreeSet<String> = Default::default();
    if !*collect {
        for m in &members {
            let opts = BuildOptions {
                jobs: cli.jobs,
                force: vec![],
                only: vec![],
                dry_run: false,
            };
            let obs = progress::TermObserver::new();
            eprintln!(
                "study {}/{}: {}",
                m.point.index + 1,
                members.len(),
                m.point.label()
            );
            let rep = runner::build(&m.graph, &store, &opts, &obs).map_err(failed)?;
            obs.clear();
            if !rep.ok() {
                return Err(CliError::Failed(format!(
                    "error: study {} ({}) failed to build",
                    m.point.index,
                    m.point.label()
                )));
            }
            for n in &rep.nodes {
                distinct.insert(n.key.clone());
                if n.action == Action::Built {
                    *built_keys.entry(n.key.clone()).or_default() += 1;
                }
            }
            reports.push(
                serde_json::json!({"study": m.point.index, "sets": m.point.sets(), "build": rep}),
            );
        }
    }
    let r = sw::results(&def, &members, &store).map_err(failed)?;
    let files = sw::write_results(&r, out).map_err(failed)?;
    if *collect {
        eprintln!(
            "{} studies collected; results: {}",
            members.len(),
            files[0].display()
        );
    } else {
        let twice = built_keys.values().filter(|c| **c > 1).count();
        eprintln!(
            "{} studies, {} distinct nodes, {} computed ({} more than once); results: {}",
            members.len(),
            distinct.len(),
            built_keys.len(),
            twice,
            files[0].display()
        );
    }
    for f in &files[1..] {
        eprintln!("  {}", f.display());
    }
    if report.is_some() {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({"studies": reports}))
                .map_err(failed)?
        );
    }
    Ok(())
}

/// The `export` NAME help, from the list of public tables.
fn table_names_help() -> String {
    format!(
        "Table name ({}, or wheelset.mesh) or, with --array, a node id",
        crate::study::export::PUBLIC.join(", ")
    )
}
