//! `rnpipe export`.

use super::{failed, input, load, open_store};
use crate::cli::error::CliError;
use crate::cli::flags::Cli;
use crate::cli::flags::{ExportArgs, ExportFormat};
use crate::cli::output;
use crate::cli::stdout::write_error;
use crate::study::export::{self, ExportError, ExportOptions};
use crate::study::table::SpeedSelection;

/// A public table, the wheelset's mesh, or (with `--array`) one raw array of a node.
pub fn export(cli: &Cli, a: &ExportArgs) -> Result<(), CliError> {
    let (s, g) = load(cli)?;
    let store = open_store(cli)?;
    let out = a.output.as_deref();
    if a.name == "wheelset.mesh" {
        let (_, mesh) =
            crate::study::wheelset::export::wheelset_model(&g, &store).map_err(usage_or_failed)?;
        return output::write_mesh(&mesh, a.format, out).map_err(|e| write_error(e, out));
    }
    if matches!(a.format, ExportFormat::Msh) {
        return Err(input("--format msh is only for wheelset.mesh"));
    }
    if matches!(a.format, ExportFormat::Npy | ExportFormat::Nc) && out.is_none() {
        return Err(input(format!(
            "--format {} needs -o FILE (binary, not for a terminal)",
            if a.format == ExportFormat::Nc {
                "nc"
            } else {
                "npy"
            }
        )));
    }
    if let Some(arr) = &a.array {
        let key = g.key(&a.name).map_err(input)?;
        let art = store
            .read(key)
            .map_err(|e| failed(format!("{}: {e}", a.name)))?;
        let x = art.payload.get(arr).map_err(input)?;
        return output::write_array(x, &art.payload, &a.name, a.format, out)
            .map_err(|e| write_error(e, out));
    }
    let opts = ExportOptions {
        speed_kmh: a.speed_kmh,
        loading: a.loading,
        at: a.at.clone(),
        x_prime: a.x_prime,
        frequency_hz: a.frequency_hz,
        order: a.order,
        group: a.group.clone(),
        rail: a.rail,
        speeds: a
            .speeds
            .as_deref()
            .map(SpeedSelection::parse)
            .transpose()
            .map_err(|e| input(format!("--speeds: {e}")))?,
        receiver: a.receiver.clone(),
    };
    let t = export::table(&s, &g, &store, &a.name, &opts).map_err(usage_or_failed)?;
    let units = crate::study::export::column_units(&a.name, &t.columns);
    output::write_table(&t, &a.name, &units, a.format, out).map_err(|e| write_error(e, out))
}

/// A wrong request exits 2, anything else 1.
fn usage_or_failed(e: ExportError) -> CliError {
    match e {
        ExportError::Usage(u) => CliError::Input(u.to_string()),
        other => failed(other),
    }
}
