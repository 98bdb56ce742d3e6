//! The command line's flags: every command, its options and their help (`rnpipe --help`,
//! `rnpipe COMMAND --help`), parsed by clap. No behaviour here: [`super::commands`] runs them.

use clap::{Args, Parser, Subcommand, ValueEnum};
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
///   rnpipe export noise.audio --speed-kmh 350 --receiver 7.5m_1.2m -o passby.wav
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
    /// Override a value: `--set track.pad_stiffness_n_per_m=6e7` (repeatable; value in TOML
    /// syntax); a list's element by index: `--set 'receivers[1].distance_m=12.0'`.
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
    /// Default: `[store] remote` of the configuration. Needs a binary built with
    /// `--features remote`.
    #[arg(long, global = true, env = "RNPIPE_REMOTE", value_name = "URL")]
    pub remote: Option<String>,
    /// Worker threads, at most 1024 (default 0: all cores).
    #[arg(long, short = 'j', global = true, default_value_t = 0,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(0..=crate::runner::MAX_JOBS as u64))]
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
    /// NetCDF-3 (xarray, MATLAB's ncread): named dimensions, `units` and `long_name`; a table
    /// along `row`, an array along its axes with its coordinates, complex as `_re`/`_im`.
    Nc,
    /// Gmsh .msh v4 ASCII (only for `wheelset.mesh`: the cross-section, to edit and feed back
    /// through `wheelset.mesh = "file.msh"`).
    Msh,
    /// WAV (only for `noise.audio`: mono, 32-bit float or 24-bit PCM).
    Wav,
}

/// Commands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Build the study incrementally: compute stale or missing nodes, reuse the rest, write the
    /// figures and the report (out/index.html).
    Build(BuildArgs),
    /// Every node: fresh, stale or missing, with the reason.
    Status(StatusArgs),
    /// Metadata and lineage of a node's artifact.
    Show(ShowArgs),
    /// What a node's key depends on and, when stale, what changed since the artifact on record.
    Why(WhyArgs),
    /// The graph as DOT or Mermaid.
    Dag(DagArgs),
    /// Export a public table (or a node's raw array with --array) as CSV, JSON or NPY.
    Export(ExportArgs),
    /// Write the report (index.html, report.md, figures) from the artifacts in the store: the
    /// paper's Figs. 7-13 and 15-18 and Table 2, with the configuration and artifact keys.
    Report(ReportArgs),
    /// Write the figures from the artifacts in the store.
    Plot(PlotArgs),
    /// Remove artifacts not needed by the given configurations.
    Gc(GcArgs),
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
    ///   rnpipe sweep --differences                           # the report's hypotheses
    ///   rnpipe --set track.pad_stiffness_n_per_m=5e7,8e7 --set roughness.seed=1,2,3 sweep
    ///   rnpipe sweep --study 'track.pad_stiffness_n_per_m=2.7e7;track.pad_loss_factor=0.25'
    ///   rnpipe --store /shared/rnpipe sweep --emit slurm --sbatch=--partition=short
    ///   bash out/slurm/submit.sh                              # the jobs end with --collect
    ///   rnpipe --store /shared/rnpipe sweep --collect         # the table, by hand
    #[command(verbatim_doc_comment)]
    Sweep(SweepArgs),
    /// Share artifacts with the remote store (`--remote`, RNPIPE_REMOTE or `[store] remote`).
    Store(StoreArgs),
    /// Remove every artifact of the store.
    Clean(CleanArgs),
}

/// Options of `rnpipe build`.
#[derive(Args, Debug)]
pub struct BuildArgs {
    /// Show what would be built without computing.
    #[arg(long)]
    pub dry_run: bool,
    /// Rebuild nodes of this stage or with this id even if cached (repeatable).
    #[arg(long, value_name = "STAGE")]
    pub force: Vec<String>,
    /// Build only this node and its inputs (repeatable).
    #[arg(long, value_name = "NODE")]
    pub only: Vec<String>,
    /// Print a machine-readable report on standard output.
    #[arg(long, value_enum)]
    pub report: Option<ReportFormat>,
    /// Where figures go.
    #[arg(long, default_value = "out", value_name = "DIR")]
    pub out: PathBuf,
    /// Do not write figures.
    #[arg(long)]
    pub no_plots: bool,
}

/// Options of `rnpipe status`.
#[derive(Args, Debug)]
pub struct StatusArgs {
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: StatusFormat,
}

/// Options of `rnpipe show`.
#[derive(Args, Debug)]
pub struct ShowArgs {
    /// Node id (see `rnpipe dag`).
    pub node: String,
}

/// Options of `rnpipe why`.
#[derive(Args, Debug)]
pub struct WhyArgs {
    /// Node id.
    pub node: String,
}

/// Options of `rnpipe dag`.
#[derive(Args, Debug)]
pub struct DagArgs {
    /// Output format.
    #[arg(long, value_enum, default_value = "dot")]
    pub format: DagFormat,
}

/// Options of `rnpipe export`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    #[arg(help = table_names_help())]
    pub name: String,
    /// Output format (default: csv; wav for noise.audio).
    #[arg(long, value_enum)]
    pub format: Option<ExportFormat>,
    /// Output file (default: standard output; required for npy).
    #[arg(short = 'o', long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// track.receptance: load speed in km/h (0 = stationary); the per-speed tables (forces,
    /// wheel.power, noise.history, ...): a study speed.
    #[arg(long)]
    pub speed_kmh: Option<f64>,
    /// track.receptance, forces, noise tables: the loading case (single: one rail loaded, the
    /// half-sum of sym and anti; track.receptance only).
    #[arg(long, value_enum)]
    pub loading: Option<crate::study::export::LoadingCase>,
    /// track.receptance: load position at t = 0: joint, midspan, fastener or metres from a joint.
    #[arg(long)]
    pub at: Option<String>,
    /// track.receptance: transfer receptance at x' metres ahead of the load.
    #[arg(long)]
    pub x_prime: Option<f64>,
    /// wheelset.surface_velocity: the frequency in Hz; track.rstf, track.sstf: only this
    /// frequency, on a finer beta grid (default: the 1/3-octave centres).
    #[arg(long)]
    pub frequency_hz: Option<f64>,
    /// wheelset.surface_velocity: only this circumferential order (default: all);
    /// track.sstf: the lateral function Phi_j (default 0, the uniform one).
    #[arg(long, allow_hyphen_values = true)]
    pub order: Option<i32>,
    /// track.rstf: the vibrating rail (default right, the one nearer the receivers).
    #[arg(long, value_enum)]
    pub rail: Option<crate::study::export::RailChoice>,
    /// forces: the group of wheelsets: single, group (two adjacent bogies), lead, block
    /// (wheelsets 3-6), train (all, the paper's strategy) or extraN.
    #[arg(long)]
    pub group: Option<String>,
    /// noise.fit, noise.slope_bands: the speeds of the fit, a list (200,250,300) or a range (200..400) of study
    /// speeds (default: noise.fit_range_kmh, the paper's 200..400 for Table 2).
    #[arg(long, value_name = "LIST|LO..HI")]
    pub speeds: Option<String>,
    /// noise.history, noise.history_bands: the receiver, by its name in [[receivers]]
    /// (default: the first).
    #[arg(long, value_name = "NAME")]
    pub receiver: Option<String>,
    /// Export this raw array of node NAME instead of a table (npy keeps its shape and dtype).
    #[arg(long, value_name = "ARRAY")]
    pub array: Option<String>,
    /// noise.audio: the sources heard (default: total).
    #[arg(long, value_enum)]
    pub source: Option<crate::study::noise::audio::AudioSource>,
    /// noise.audio: sample rate in Hz (default 48000; at least 2.2 times the highest band's
    /// upper edge).
    #[arg(long, value_name = "HZ")]
    pub rate: Option<u32>,
    /// noise.audio: 32 (IEEE float, the default) or 24 (PCM) bits per sample.
    #[arg(long)]
    pub bits: Option<u16>,
    /// noise.audio: the pressure of a sample of 1.0, "0 dBFS = X Pa" (default 20 Pa, written
    /// in the file's comment).
    #[arg(long, value_name = "PA")]
    pub full_scale_pa: Option<f64>,
    /// noise.audio: seed of the random phases of the wheels' harmonics and the track's noise
    /// (default: roughness.seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// noise.audio: one random realisation as synthesised, without the band gains that hold
    /// it to the history's expected levels (its short-time level scatters about them).
    #[arg(long)]
    pub raw: bool,
}

/// Options of `rnpipe report`.
#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Output directory.
    #[arg(long, default_value = "out", value_name = "DIR")]
    pub out: PathBuf,
}

/// Options of `rnpipe plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// Output directory.
    #[arg(long, default_value = "out", value_name = "DIR")]
    pub out: PathBuf,
}

/// Options of `rnpipe gc`.
#[derive(Args, Debug)]
pub struct GcArgs {
    /// Keep every node of this configuration (repeatable; default: the current one).
    #[arg(long, value_name = "FILE")]
    pub keep_config: Vec<PathBuf>,
    /// Only remove unreferenced artifacts older than this many days (a number ≥ 0).
    #[arg(long, default_value_t = 0.0, value_parser = non_negative)]
    pub older_than_days: f64,
    /// Then remove the oldest unreferenced artifacts until the store is below this size (MiB, a
    /// number ≥ 0).
    #[arg(long, value_parser = non_negative)]
    pub max_size_mib: Option<f64>,
    /// List what would be removed and how many bytes.
    #[arg(long)]
    pub dry_run: bool,
}

/// Options of `rnpipe sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Where the results table (and, with --emit, the scripts in OUT/slurm) go.
    #[arg(long, default_value = "out", value_name = "DIR")]
    pub out: PathBuf,
    /// A listed study: its overrides, `KEY=VALUE;KEY=VALUE` (repeatable).
    #[arg(long = "study", value_name = "KEY=VALUE;...")]
    pub studies: Vec<String>,
    /// List the report's "Differences from the paper" hypotheses (slab damping, slab modes,
    /// the wheel's power over the ground, its radiation model, monopole and axle dipole, no
    /// ground reflection, both sides, another roughness draw, the roughness's join, the force
    /// comb coarser and finer, and the diagnostic roughness of one level) as studies, with any
    /// --study: build them here, then `rnpipe report` compares their Table 2 and rankings.
    #[arg(long)]
    pub differences: bool,
    /// Write batch scripts for a cluster instead of building here.
    #[arg(long, value_enum, value_name = "SCHEDULER", conflicts_with = "collect")]
    pub emit: Option<Emit>,
    /// Gather the results of a sweep built elsewhere (by the Slurm jobs) from the store,
    /// without building.
    #[arg(long)]
    pub collect: bool,
    /// --emit: one task per node (layers with dependencies, every node computed once) or per
    /// study (one array, no dependencies; shared nodes may be computed by several tasks).
    #[arg(long, value_enum, default_value = "node")]
    pub per: Per,
    /// --emit: CPUs per task (rnpipe's -j inside the task).
    #[arg(long, default_value_t = 2, value_name = "N")]
    pub cpus_per_task: usize,
    /// --emit: a further sbatch argument for every job, e.g. --sbatch=--partition=short
    /// --sbatch=--time=02:00:00 (repeatable).
    #[arg(long = "sbatch", value_name = "ARG", allow_hyphen_values = true)]
    pub sbatch: Vec<String>,
    /// --emit: the rnpipe executable as the cluster's hosts see it (default: this one).
    #[arg(long, value_name = "PATH")]
    pub rnpipe: Option<PathBuf>,
    /// List the studies and how many of their nodes are not in the store; build nothing.
    #[arg(long, conflicts_with_all = ["emit", "collect"])]
    pub dry_run: bool,
    /// Print a machine-readable report (every study's build) on standard output.
    #[arg(long, value_enum)]
    pub report: Option<ReportFormat>,
}

/// Options of `rnpipe store`.
#[derive(Args, Debug)]
pub struct StoreArgs {
    /// push or pull.
    #[command(subcommand)]
    pub action: StoreAction,
}

/// Options of `rnpipe clean`.
#[derive(Args, Debug)]
pub struct CleanArgs {
    /// List what would be removed.
    #[arg(long)]
    pub dry_run: bool,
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

/// The environment variables that stand for options.
const OPTION_VARIABLES: [(&str, &str); 2] =
    [("RNPIPE_STORE", "--store"), ("RNPIPE_REMOTE", "--remote")];

impl Cli {
    /// [`Parser::parse`], after refusing an environment variable that is set but empty (the
    /// parser would blame its option, which nobody typed): exit 2 naming the variable.
    pub fn parse_checked() -> Cli {
        for (var, option) in OPTION_VARIABLES {
            if std::env::var_os(var).is_some_and(|v| v.is_empty()) {
                eprintln!("error: the environment variable {var} is set but empty: unset it, or give it a value (it stands for {option})");
                std::process::exit(2);
            }
        }
        Cli::parse()
    }
}

/// A finite number ≥ 0 (NaN and infinities would make the most aggressive setting).
fn non_negative(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err(format!("`{s}` is not a finite number ≥ 0")),
    }
}

/// The `export` NAME help, from the list of public tables.
fn table_names_help() -> String {
    format!(
        "Table name ({}, wheelset.mesh or noise.audio) or, with --array, a node id",
        crate::study::export::public_names().join(", ")
    )
}
