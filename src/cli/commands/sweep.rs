//! `rnpipe sweep`: define the studies, then list them, build them here, write cluster scripts
//! or collect their results.

use super::{failed, input, open_store_for};
use crate::cli::error::CliError;
use crate::cli::flags::Cli;
use crate::cli::flags::{Emit, Per, SweepArgs};
use crate::cli::progress;
use crate::cli::stdout::outln;
use crate::runner::{self, BuildOptions};
use crate::store::Store;
use crate::study::sweep::{self as sw, Member, Sweep, Tally};
use crate::study::{self, slurm};
use std::path::{Path, PathBuf};

/// The sweep's studies: from the command line's axes and `--study` lists (with the report's
/// hypotheses for `--differences`), else `[sweep]`.
fn define(cli: &Cli, a: &SweepArgs) -> Result<Sweep, CliError> {
    let mut studies = a.studies.clone();
    if a.differences {
        studies.extend(study::differences::study_args());
    }
    Ok(sw::define(
        cli.config.as_deref(),
        cli.profile.as_deref(),
        &cli.sets,
        &studies,
    )?)
}

/// Run `rnpipe sweep` in the mode its options ask for.
pub fn sweep(cli: &Cli, a: &SweepArgs) -> Result<(), CliError> {
    super::existing_dir_or_none("--out", &a.out)?;
    let sweep = define(cli, a)?;
    let store = open_store_for(cli, &sweep.members[0].study)?;
    if a.dry_run {
        dry_run(&sweep.members, &store)?;
        return Ok(());
    }
    if let Some(Emit::Slurm) = a.emit {
        return emit_slurm(cli, a, &sweep, &store);
    }
    let tally = if a.collect {
        None
    } else {
        Some(build_all(cli, &sweep.members, &store)?)
    };
    let r = sw::results(&sweep.def, &sweep.members, &store).map_err(failed)?;
    let files = sw::write_results(&r, &a.out).map_err(failed)?;
    let n = sweep.members.len();
    match &tally {
        None => eprintln!("{n} studies collected; results: {}", files[0].display()),
        Some(t) => eprintln!(
            "{n} studies, {} distinct nodes, {} computed ({} more than once); results: {}",
            t.distinct.len(),
            t.built.len(),
            t.twice(),
            files[0].display()
        ),
    }
    for f in &files[1..] {
        eprintln!("  {}", f.display());
    }
    if a.report.is_some() {
        let reports = tally.map(|t| t.reports).unwrap_or_default();
        let v = serde_json::json!({ "studies": reports });
        outln!("{}", serde_json::to_string_pretty(&v).map_err(failed)?)?;
    }
    Ok(())
}

/// Each study and how many of its nodes the store lacks.
fn dry_run(members: &[Member], store: &Store) -> Result<(), CliError> {
    let all = sw::layers(members);
    let todo: usize = sw::pending(&all, |k| !store.exists(k))
        .iter()
        .map(Vec::len)
        .sum();
    let all: usize = all.iter().map(Vec::len).sum();
    for m in members {
        let n = m.graph.nodes().len();
        let missing = m
            .graph
            .nodes()
            .iter()
            .filter(|x| !store.exists(m.graph.key(&x.id).expect("node of the graph")))
            .count();
        outln!(
            "study {:<3} {missing:>3}/{n:<3} nodes to build  {}",
            m.point.index,
            m.point.label()
        )?;
    }
    outln!(
        "{} studies, {all} distinct nodes, {todo} not in the store",
        members.len()
    )
}

/// Build the studies one after the other on one store (shared nodes are computed once).
fn build_all(cli: &Cli, members: &[Member], store: &Store) -> Result<Tally, CliError> {
    let mut tally = Tally::default();
    for m in members {
        let opts = BuildOptions {
            jobs: cli.jobs,
            warnings: m.study.warning_lines(),
            ..BuildOptions::default()
        };
        let label = m.point.label();
        eprintln!("study {}/{}: {label}", m.point.index + 1, members.len());
        let obs = progress::TermObserver::new();
        let rep = runner::build(&m.graph, store, &opts, &obs).map_err(failed)?;
        obs.clear();
        if !rep.ok() {
            return Err(CliError::Failed(format!(
                "error: study {} ({label}) failed to build",
                m.point.index
            )));
        }
        tally.add(m, &rep);
    }
    Ok(tally)
}

/// Write the Slurm scripts of the nodes the store lacks into OUT/slurm.
fn emit_slurm(cli: &Cli, a: &SweepArgs, sweep: &Sweep, store: &Store) -> Result<(), CliError> {
    if a.cpus_per_task == 0 {
        return Err(input("--cpus-per-task 0: must be at least 1"));
    }
    let all = sw::layers(&sweep.members);
    let todo = sw::pending(&all, |k| !store.exists(k));
    let opts = slurm_options(cli, a, sweep)?;
    let dir = a.out.join("slurm");
    slurm::write(&dir, &slurm::emit(&sweep.members, &todo, &opts)).map_err(failed)?;
    let distinct: usize = all.iter().map(Vec::len).sum();
    let left: usize = todo.iter().map(Vec::len).sum();
    let (tasks, arrays) = match opts.per {
        slurm::Per::Node => (format!("{left} node tasks"), todo.len()),
        slurm::Per::Study => (format!("{} study tasks", sweep.members.len()), 1),
    };
    eprintln!(
        "{} studies, {distinct} distinct nodes, {left} not in the store: {tasks} in {arrays} job array(s); submit with: bash {}",
        sweep.members.len(),
        dir.join("submit.sh").display()
    );
    Ok(())
}

/// The scripts' options: every path absolute, the global arguments each task repeats.
fn slurm_options(cli: &Cli, a: &SweepArgs, sweep: &Sweep) -> Result<slurm::SlurmOptions, CliError> {
    let abs = |p: &Path| -> Result<PathBuf, CliError> { std::path::absolute(p).map_err(failed) };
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
    common.extend(sweep.fixed.iter().map(|s| format!("--set={s}")));
    let mut sweep_args = vec![];
    if sweep.from_args {
        sweep_args.extend(
            sweep
                .axes
                .iter()
                .map(|x| format!("--set={}={}", x.key, x.values.join(","))),
        );
        sweep_args.extend(a.studies.iter().map(|s| format!("--study={s}")));
    }
    let exe = match &a.rnpipe {
        Some(p) => abs(p)?,
        None => std::env::current_exe().map_err(failed)?,
    };
    Ok(slurm::SlurmOptions {
        rnpipe: exe,
        common,
        sweep_args,
        out: abs(&a.out)?,
        cpus_per_task: a.cpus_per_task,
        sbatch: a.sbatch.clone(),
        per: match a.per {
            Per::Node => slurm::Per::Node,
            Per::Study => slurm::Per::Study,
        },
    })
}
