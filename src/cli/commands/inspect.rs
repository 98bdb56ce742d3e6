//! The commands that explain the cache without computing: `status`, `show`, `why`, `dag`.

use super::{failed, input, load, open_store, open_store_for};
use crate::cli::error::CliError;
use crate::cli::flags::Cli;
use crate::cli::flags::{DagArgs, DagFormat, ShowArgs, StatusArgs, StatusFormat, WhyArgs};
use crate::cli::stdout::outln;
use crate::runner;

/// Every node fresh, stale or missing, with the reasons (and what the remote has).
pub fn status(cli: &Cli, a: &StatusArgs) -> Result<(), CliError> {
    let (s, g) = load(cli)?;
    let store = open_store_for(cli, &s)?;
    let st = runner::status_with_remote(&g, &store);
    match a.format {
        StatusFormat::Json => outln!("{}", serde_json::to_string_pretty(&st).map_err(failed)?)?,
        StatusFormat::Text => {
            for s in &st {
                outln!(
                    "{:<8} {:<34} {}  {}",
                    s.state,
                    s.node,
                    &s.key[..12],
                    s.reasons.join("; ")
                )?;
            }
        }
    }
    Ok(())
}

/// A node's artifact: metadata, lineage and arrays (the current key's, else the last built).
pub fn show(cli: &Cli, a: &ShowArgs) -> Result<(), CliError> {
    let node = &a.node;
    let (_, g) = load(cli)?;
    let store = open_store(cli)?;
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
    let art = store.read(&k).map_err(failed)?;
    let arrays: Vec<serde_json::Value> = art
        .payload
        .arrays
        .iter()
        .map(|x| {
            serde_json::json!({"name": x.name, "dtype": x.dtype.numpy(), "shape": x.shape,
                "axes": x.axes, "unit": x.unit})
        })
        .collect();
    let m = &art.meta;
    let v = serde_json::json!({
        "node": m.node, "stage": m.stage, "key": m.key,
        "current": k == key, "code_version": m.code_version,
        "rnpipe_version": m.rnpipe_version, "format_version": m.format_version,
        "created_unix": m.created_unix, "wall_seconds": m.wall_seconds,
        "payload_blake3": m.payload_blake3, "inputs": m.inputs, "warnings": m.warnings,
        "params": m.params, "arrays": arrays, "file": store.object_path(&k),
    });
    outln!("{}", serde_json::to_string_pretty(&v).map_err(failed)?)?;
    Ok(())
}

/// What a node's key depends on, and why it is stale.
pub fn why(cli: &Cli, a: &WhyArgs) -> Result<(), CliError> {
    let node = &a.node;
    let (_, g) = load(cli)?;
    let store = open_store(cli)?;
    let i = runner::index_of(&g, node).map_err(input)?;
    let n = &g.nodes()[i];
    outln!("node     {node}")?;
    outln!(
        "stage    {} (code version {})",
        n.stage.name(),
        runner::code_version(n.stage.as_ref())
    )?;
    outln!("key      {}", g.key(node).map_err(input)?)?;
    for (id, k) in g.input_keys(node).map_err(input)? {
        outln!("input    {id} = {}", &k[..16])?;
    }
    outln!(
        "params   {}",
        serde_json::to_string(&n.params).map_err(failed)?
    )?;
    let st = runner::status(&g, &store)
        .into_iter()
        .nth(i)
        .expect("status per node");
    outln!("state    {}", st.state)?;
    for r in st.reasons {
        outln!("  because {r}")?;
    }
    Ok(())
}

/// The graph as DOT or Mermaid.
pub fn dag(cli: &Cli, a: &DagArgs) -> Result<(), CliError> {
    let (_, g) = load(cli)?;
    crate::cli::stdout::print(&match a.format {
        DagFormat::Dot => g.to_dot(),
        DagFormat::Mermaid => g.to_mermaid(),
    })
}
