//! `rnpipe export`.

use super::{failed, input, load, open_store};
use crate::cli::error::CliError;
use crate::cli::flags::Cli;
use crate::cli::flags::{ExportArgs, ExportFormat};
use crate::cli::output;
use crate::cli::stdout::write_error;
use crate::runner::Graph;
use crate::store::Store;
use crate::study::export::{self, ExportError, ExportOptions};
use crate::study::loaded::LoadedStudy;
use crate::study::noise::audio::{
    write_passby, AudioRequest, AudioSource, PassbyFileError, WavFormat,
};
use crate::study::noise::wav::WavError;
use crate::study::table::SpeedSelection;

/// A public table, the wheelset's mesh, or (with `--array`) one raw array of a node.
pub fn export(cli: &Cli, a: &ExportArgs) -> Result<(), CliError> {
    let (s, g) = load(cli)?;
    let store = open_store(cli)?;
    let out = a.output.as_deref();
    if a.name == "noise.audio" {
        return audio(&s, &g, &store, a);
    }
    let format = a.format.unwrap_or(ExportFormat::Csv);
    if format == ExportFormat::Wav {
        return Err(input("--format wav is only for noise.audio"));
    }
    if a.name == "wheelset.mesh" {
        let (_, mesh) =
            crate::study::wheelset::export::wheelset_model(&g, &store).map_err(usage_or_failed)?;
        return output::write_mesh(&mesh, format, out).map_err(|e| write_error(e, out));
    }
    if matches!(format, ExportFormat::Msh) {
        return Err(input("--format msh is only for wheelset.mesh"));
    }
    if matches!(format, ExportFormat::Npy | ExportFormat::Nc) && out.is_none() {
        return Err(input(format!(
            "--format {} needs -o FILE (binary, not for a terminal)",
            if format == ExportFormat::Nc {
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
        return output::write_array(x, &art.payload, &a.name, format, out)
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
    output::write_table(&t, &a.name, &units, format, out).map_err(|e| write_error(e, out))
}

/// `noise.audio`: the pass-by at one receiver and speed as a calibrated WAV file.
fn audio(s: &LoadedStudy, g: &Graph, store: &Store, a: &ExportArgs) -> Result<(), CliError> {
    let Some(path) = a.output.as_deref() else {
        return Err(input("noise.audio needs -o FILE.wav"));
    };
    if a.format.is_some_and(|f| f != ExportFormat::Wav) {
        return Err(input(
            "noise.audio is written as WAV: --format wav or no --format",
        ));
    }
    let bits = a.bits.unwrap_or(32);
    if bits != 32 && bits != 24 {
        return Err(input(format!(
            "--bits = {bits}: 32 (IEEE float) or 24 (PCM)"
        )));
    }
    let full_scale_pa = a.full_scale_pa.unwrap_or(20.0);
    if !(full_scale_pa.is_finite() && full_scale_pa > 0.0) {
        return Err(input(format!(
            "--full-scale-pa = {full_scale_pa}: a pressure > 0 in Pa"
        )));
    }
    let rate = a.rate.unwrap_or(48_000);
    let req = AudioRequest {
        speed_kmh: a.speed_kmh.unwrap_or(s.config.study.speeds_kmh[0]),
        receiver: match &a.receiver {
            Some(r) => r.clone(),
            None => s.config.receivers[0].name.clone(),
        },
        source: a.source.unwrap_or(AudioSource::Total),
        rate: f64::from(rate),
        seed: a.seed.unwrap_or(s.config.roughness.seed),
        calibrate: !a.raw,
    };
    let format = WavFormat {
        bits,
        full_scale_pa,
    };
    let (_, comment) = write_passby(s, g, store, &req, format, path).map_err(|e| match e {
        PassbyFileError::Export(e) => usage_or_failed(e),
        PassbyFileError::Wav(e @ WavError::Clips { .. }) => input(e),
        PassbyFileError::Wav(e) => failed(format!("{}: {e}", path.display())),
    })?;
    eprintln!("wrote {}: {comment}", path.display());
    Ok(())
}

/// A wrong request exits 2, anything else 1.
fn usage_or_failed(e: ExportError) -> CliError {
    match e {
        ExportError::Usage(u) => CliError::Input(u.to_string()),
        other => failed(other),
    }
}
