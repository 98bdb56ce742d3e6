//! One function per command, each in the module of its kind, and what they share: loading the
//! study and opening the store.

pub mod build;
pub mod export;
pub mod figures;
pub mod inspect;
pub mod store;
pub mod sweep;

use crate::cli::error::CliError;
use crate::cli::flags::Cli;
use crate::runner::Graph;
use crate::store::open::{new_or_existing_folder, open_named, OpenError};
use crate::store::Store;
use crate::study::{self, LoadedStudy};

/// A runtime failure (exit 1).
pub fn failed(e: impl std::fmt::Display) -> CliError {
    CliError::Failed(format!("error: {e}"))
}

/// Bad input (exit 2).
pub fn input(e: impl std::fmt::Display) -> CliError {
    CliError::Input(format!("error: {e}"))
}

/// The study of the command line and its graph; its warnings (values outside their usual
/// ranges) are said on standard error.
pub fn load(cli: &Cli) -> Result<(LoadedStudy, Graph), CliError> {
    let s = study::load(cli.config.as_deref(), cli.profile.as_deref(), &cli.sets)?;
    for w in s.warning_lines() {
        eprintln!("warning: {w}");
    }
    let g = study::graph(&s).map_err(failed)?;
    Ok((s, g))
}

/// The hypotheses of the report's "Differences from the paper", each the command line's study
/// with its overrides.
pub fn variants(cli: &Cli) -> Vec<study::differences::Variant> {
    study::differences::variants(cli.config.as_deref(), cli.profile.as_deref(), &cli.sets)
}

/// A folder flag (`--store`, `--out`) that names something other than a folder is a usage
/// error (exit 2) said before anything is written; a path that does not exist yet is created
/// later.
pub fn existing_dir_or_none(flag: &'static str, path: &std::path::Path) -> Result<(), CliError> {
    new_or_existing_folder(path, flag).map_err(open_error)
}

/// `open_named`'s error as the CLI says it: a mistake typed (exit 2) or a failure (exit 1).
fn open_error(e: OpenError) -> CliError {
    if e.is_input() {
        input(e)
    } else {
        failed(e)
    }
}

/// The store of `--store`, with the remote of `--remote` or `RNPIPE_REMOTE` if given.
pub fn open_store(cli: &Cli) -> Result<Store, CliError> {
    let remote = cli.remote.as_deref().unwrap_or("");
    open_named(&cli.store, "--store", &[("--remote", remote)]).map_err(open_error)
}

/// The store with the configuration's `[store] remote` when neither `--remote` nor
/// `RNPIPE_REMOTE` is given.
pub fn open_store_for(cli: &Cli, s: &LoadedStudy) -> Result<Store, CliError> {
    let remote = cli.remote.as_deref().unwrap_or("");
    let remotes = [
        ("--remote", remote),
        ("store.remote", s.config.store.remote.as_str()),
    ];
    open_named(&cli.store, "--store", &remotes).map_err(open_error)
}
