//! `rnpipe report` and `rnpipe plot`: documents from the artifacts in the store.

use super::{existing_dir_or_none, failed, load, open_store};
use crate::cli::error::CliError;
use crate::cli::flags::Cli;
use crate::cli::flags::{PlotArgs, ReportArgs};
use crate::cli::stdout::outln;
use crate::study;

/// The report (index.html, report.md) and its figures.
pub fn report(cli: &Cli, a: &ReportArgs) -> Result<(), CliError> {
    existing_dir_or_none("--out", &a.out)?;
    let (s, g) = load(cli)?;
    let store = open_store(cli)?;
    let files =
        study::report::write(&s, &g, &store, &super::variants(cli), &a.out).map_err(failed)?;
    eprintln!("report: {}", a.out.join("index.html").display());
    for f in files {
        outln!("{}", f.display())?;
    }
    Ok(())
}

/// The figures alone.
pub fn plot(cli: &Cli, a: &PlotArgs) -> Result<(), CliError> {
    existing_dir_or_none("--out", &a.out)?;
    let (s, g) = load(cli)?;
    let store = open_store(cli)?;
    let files = study::plots::write_figures(&s, &g, &store, &a.out).map_err(failed)?;
    if files.is_empty() {
        return Err(CliError::Failed(
            "error: nothing to plot: build first".into(),
        ));
    }
    for f in files {
        outln!("{}", f.display())?;
    }
    Ok(())
}
