//! The commands on the store itself: `store push|pull`, `gc`, `clean`.

use super::{failed, input, load, open_store, open_store_for};
use crate::cli::error::CliError;
use crate::cli::flags::Cli;
use crate::cli::flags::{CleanArgs, GcArgs, StoreAction, StoreArgs};
use crate::cli::stdout::outln;
use crate::store::gc::{self, GcPolicy};
use crate::store::remote::Upload;
use crate::store::Store;
use crate::study;
use std::path::PathBuf;

/// `rnpipe store push|pull [NODE...]`: share the study's artifacts with the remote.
pub fn sync(cli: &Cli, a: &StoreArgs) -> Result<(), CliError> {
    let (s, g) = load(cli)?;
    let store = open_store_for(cli, &s)?;
    let Some(remote) = store.remote() else {
        return Err(input(
            "no remote store: give --remote URL, RNPIPE_REMOTE or [store] remote",
        ));
    };
    let (nodes, push) = match &a.action {
        StoreAction::Push { nodes } => (nodes, true),
        StoreAction::Pull { nodes } => (nodes, false),
    };
    for n in nodes {
        g.node(n).map_err(input)?;
    }
    let ids: Vec<String> = if nodes.is_empty() {
        g.nodes().iter().map(|n| n.id.clone()).collect()
    } else {
        nodes.clone()
    };
    let mut bad = 0;
    // Once the remote itself fails (down, unreachable, refusing), the other nodes are not tried:
    // each would wait for the same retries. A later push or pull resumes where this one ended.
    let mut down = false;
    for id in &ids {
        let key = g.key(id).map_err(input)?;
        let what = if down {
            bad += 1;
            "skipped: the remote failed above; run again to resume".to_string()
        } else {
            let what = if push {
                push_one(&store, key)
            } else {
                pull_one(&store, key)
            };
            what.unwrap_or_else(|e| {
                bad += 1;
                down = matches!(e, crate::store::StoreError::Remote(_));
                format!("failed: {e}")
            })
        };
        let verb = if push { "push" } else { "pull" };
        outln!("{verb:<8} {id:<34} {}  {what}", &key[..12])?;
    }
    eprintln!("remote: {}", remote.url());
    if bad > 0 {
        return Err(CliError::Failed(format!("error: {bad} node(s) failed")));
    }
    Ok(())
}

fn push_one(store: &Store, key: &str) -> Result<String, crate::store::StoreError> {
    if !store.exists(key) {
        return Ok("not built".into());
    }
    match store.push(key)? {
        Upload::Written => Ok("pushed".into()),
        Upload::AlreadyThere => Ok("already on the remote".into()),
        Upload::Replaced => Ok("replaced a corrupt remote object".into()),
    }
}

fn pull_one(store: &Store, key: &str) -> Result<String, crate::store::StoreError> {
    if store.verify(key).is_ok() {
        return Ok("present".into());
    }
    Ok(match store.pull(key)? {
        true => "pulled".into(),
        false => "not on the remote".into(),
    })
}

/// `rnpipe gc`: remove what the kept configurations do not need ([`gc::select`]).
pub fn gc(cli: &Cli, a: &GcArgs) -> Result<(), CliError> {
    let store = open_store(cli)?;
    let configs: Vec<Option<PathBuf>> = if a.keep_config.is_empty() {
        vec![cli.config.clone()]
    } else {
        a.keep_config.iter().cloned().map(Some).collect()
    };
    let mut policy = GcPolicy {
        min_age_seconds: (a.older_than_days * 86400.0) as u64,
        max_bytes: a.max_size_mib.map(|m| (m * 1024.0 * 1024.0) as u64),
        ..GcPolicy::default()
    };
    for c in configs {
        let s = study::load(c.as_deref(), cli.profile.as_deref(), &cli.sets)?;
        let g = study::graph(&s).map_err(failed)?;
        for n in g.nodes() {
            policy
                .keep
                .insert(g.key(&n.id).map_err(failed)?.to_string());
        }
    }
    let _exclusive = exclusive(&store, a.dry_run)?;
    let objects = store.list().map_err(failed)?;
    let remove = gc::select(&objects, &policy);
    let verb = if a.dry_run { "would remove" } else { "removed" };
    // Each line is printed once it is true: after the removal.
    for o in &remove {
        if !a.dry_run {
            store.remove(o).map_err(failed)?;
        }
        outln!("{verb} {} ({} bytes)", o.path.display(), o.bytes)?;
    }
    let bytes: u64 = remove.iter().map(|o| o.bytes).sum();
    outln!(
        "{verb} {} objects, {bytes} bytes; kept {}",
        remove.len(),
        objects.len() - remove.len()
    )?;
    Ok(())
}

/// The store's exclusive lock for a removal (none for a dry run): it waits for running builds.
/// A read-only store is refused here, before anything is listed as removed.
fn exclusive(store: &Store, dry_run: bool) -> Result<Option<crate::store::StoreLock>, CliError> {
    if dry_run {
        return Ok(None);
    }
    store.refuse_if_read_only().map_err(failed)?;
    store
        .lock(true, || {
            eprintln!("waiting for the builds running on this store to finish")
        })
        .map_err(failed)
}

/// `rnpipe clean`: remove every artifact.
pub fn clean(cli: &Cli, a: &CleanArgs) -> Result<(), CliError> {
    let store = open_store(cli)?;
    let _exclusive = exclusive(&store, a.dry_run)?;
    let objects = store.list().map_err(failed)?;
    let bytes: u64 = objects.iter().map(|o| o.bytes).sum();
    if !a.dry_run {
        for o in &objects {
            store.remove(o).map_err(failed)?;
        }
    }
    outln!(
        "{} {} objects, {bytes} bytes from {}",
        if a.dry_run { "would remove" } else { "removed" },
        objects.len(),
        cli.store.display()
    )?;
    Ok(())
}
