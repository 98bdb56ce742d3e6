//! `rnpipe build`.

use super::{failed, input, load, open_store_for};
use crate::cli::error::CliError;
use crate::cli::flags::BuildArgs;
use crate::cli::flags::Cli;
use crate::cli::progress;
use crate::cli::stdout::outln;
use crate::runner::{self, Action, BuildOptions, BuildReport};
use crate::study;

/// Build the study: the stale nodes, then (unless `--no-plots` or `--dry-run`) the figures and
/// the report.
pub fn build(cli: &Cli, a: &BuildArgs) -> Result<(), CliError> {
    if !a.no_plots && !a.dry_run {
        super::existing_dir_or_none("--out", &a.out)?;
    }
    let (s, g) = load(cli)?;
    for n in &a.only {
        g.node(n).map_err(input)?;
    }
    for f in &a.force {
        if !g.nodes().iter().any(|n| &n.id == f || n.stage.name() == f) {
            let mut stages: Vec<&str> = g.nodes().iter().map(|n| n.stage.name()).collect();
            stages.sort_unstable();
            stages.dedup();
            return Err(input(format!(
                "--force {f}: no stage or node of that name in this study; stages: {}",
                stages.join(", ")
            )));
        }
    }
    let store = open_store_for(cli, &s)?;
    let opts = BuildOptions {
        jobs: cli.jobs,
        force: a.force.clone(),
        only: a.only.clone(),
        dry_run: a.dry_run,
        cancel: None,
        warnings: s.warning_lines(),
    };
    let obs = progress::TermObserver::new();
    let rep = runner::build(&g, &store, &opts, &obs).map_err(failed)?;
    obs.clear();
    if a.report.is_some() {
        outln!("{}", serde_json::to_string_pretty(&rep).map_err(failed)?)?;
    }
    eprintln!("{}", summary(&rep));
    if let Some(m) = rep.failure() {
        return Err(CliError::Failed(format!("error: {m}")));
    }
    if a.dry_run || a.no_plots {
        return Ok(());
    }
    let files =
        study::report::write(&s, &g, &store, &super::variants(cli), &a.out).map_err(failed)?;
    if !files.is_empty() {
        let names: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
        eprintln!("figures: {}", names.join(", "));
    }
    Ok(())
}

/// `N nodes: B built, R reused[, P pulled from the remote], T s`.
fn summary(rep: &BuildReport) -> String {
    let count = |a: Action| rep.nodes.iter().filter(|n| n.action == a).count();
    let pulled = match count(Action::Pulled) {
        0 => String::new(),
        p => format!(", {p} pulled from the remote"),
    };
    format!(
        "{} nodes: {} built, {} reused{pulled}, {:.2} s",
        rep.nodes.len(),
        count(Action::Built),
        count(Action::Reused),
        rep.seconds
    )
}
