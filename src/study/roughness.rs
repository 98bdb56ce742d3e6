//! Roughness tables handed in by users: `wavelength_m,rail_db,wheel_db` CSV or inline lists
//! (dB re 1 µm, 1/3-octave wavelength bands), and contact-filter tables. Stage 3 turns them into narrow-band periodic roughness; here the
//! file is checked (so a bad file is a configuration error) and its wavelength range returned.

use super::config::{RoughnessConfig, DEFAULT_ROUGHNESS_WAVELENGTHS_M};
use super::csv::FileError;
use rnpipe_interaction::roughness_classes::NamedRoughness;
use std::path::Path;

/// The wavelength range of the roughness of `[roughness]`, or a message naming the file, line
/// and problem.
pub fn wavelength_range(r: &RoughnessConfig, config_dir: &Path) -> Result<(f64, f64), FileError> {
    check_named_fields(r)?;
    if r.table == "default" {
        return Ok(DEFAULT_ROUGHNESS_WAVELENGTHS_M);
    }
    if r.table == "named" {
        return Ok(named(r)?.wavelength_range_m());
    }
    let (rail, _) = spectra(r, config_dir)?;
    let lo = rail.wavelengths_m.iter().copied().fold(f64::MAX, f64::min);
    let hi = rail.wavelengths_m.iter().copied().fold(0.0, f64::max);
    Ok((lo, hi))
}

/// The roughness source of `[roughness]`.
pub fn source(
    r: &RoughnessConfig,
    config_dir: &Path,
) -> Result<rnpipe_interaction::roughness::RoughnessSource, FileError> {
    use super::interaction::config::RoughnessJoin;
    use rnpipe_interaction::roughness::Join;
    use rnpipe_interaction::roughness::RoughnessSource;
    if r.table == "default" {
        return Ok(match r.join {
            RoughnessJoin::Wavelength => RoughnessSource::Default,
            RoughnessJoin::LogWavelength => RoughnessSource::Synthesis(Join::LogWavelength),
        });
    }
    check_named_fields(r)?;
    if r.table == "named" {
        return Ok(RoughnessSource::Named(named(r)?));
    }
    if r.join != RoughnessJoin::default() {
        return Err(FileError::Contents(format!(
            "roughness.join = \"log_wavelength\" applies to the default synthesis and named spectra only, not to roughness.table = \"{}\" (remove it, or use table = \"default\" or \"named\")",
            r.table
        )));
    }
    let (rail, wheel) = spectra(r, config_dir)?;
    Ok(RoughnessSource::Tables { rail, wheel })
}

/// `roughness.rail`, `wheel` and `long_wavelength` belong to `table = "named"`: elsewhere they
/// would be silently ignored.
fn check_named_fields(r: &RoughnessConfig) -> Result<(), FileError> {
    if r.table == "named" {
        return Ok(());
    }
    let set = [
        ("roughness.rail", r.rail.is_some()),
        ("roughness.wheel", r.wheel.is_some()),
        ("roughness.long_wavelength", r.long_wavelength.is_some()),
    ];
    match set.iter().find(|(_, s)| *s) {
        Some((field, _)) => Err(FileError::Contents(format!(
            "{field} names a published spectrum, which applies to roughness.table = \"named\" only, not to \"{}\" (remove it, or use table = \"named\")",
            r.table
        ))),
        None => Ok(()),
    }
}

/// The named spectra of `table = "named"`.
fn named(r: &RoughnessConfig) -> Result<NamedRoughness, FileError> {
    use super::interaction::config::RoughnessJoin;
    use rnpipe_interaction::roughness::Join;
    let rail = r.rail.ok_or_else(|| {
        FileError::Contents(
            "roughness.table = \"named\" needs roughness.rail: \"iso3095_limit\", \"cnossos_e\" or \"cnossos_m\"".into(),
        )
    })?;
    let wheel = r.wheel.ok_or_else(|| {
        FileError::Contents(
            "roughness.table = \"named\" needs roughness.wheel: \"cnossos_disc\", \"cnossos_cast_iron\", \"cnossos_composite\" or \"none\"".into(),
        )
    })?;
    Ok(NamedRoughness {
        rail,
        wheel,
        long_wavelength: r.long_wavelength.unwrap_or_default(),
        join: match r.join {
            RoughnessJoin::Wavelength => Join::Wavelength,
            RoughnessJoin::LogWavelength => Join::LogWavelength,
        },
    })
}

/// Rail and wheel spectra of `inline` lists or a CSV file.
fn spectra(r: &RoughnessConfig, config_dir: &Path) -> Result<Spectra, FileError> {
    use rnpipe_interaction::roughness::BandSpectrum;
    if r.table != "inline" {
        return read_table(&r.table, config_dir);
    }
    let n = r.wavelengths_m.len();
    if n < 2 || r.rail_db.len() != n || r.wheel_db.len() != n {
        return Err(FileError::Contents(format!(
            "inline roughness needs roughness.wavelengths_m, rail_db and wheel_db of one length ≥ 2 (they have {}, {}, {})",
            n,
            r.rail_db.len(),
            r.wheel_db.len()
        )));
    }
    for (i, l) in r.wavelengths_m.iter().enumerate() {
        if !(l.is_finite() && *l > 0.0) {
            return Err(FileError::Contents(format!(
                "roughness.wavelengths_m[{i}] = {l}: must be a positive wavelength in metres"
            )));
        }
        if let Some(j) = r.wavelengths_m[..i].iter().position(|o| o == l) {
            return Err(FileError::Contents(format!(
                "roughness.wavelengths_m[{i}] = {l}: the same wavelength as [{j}] (one level per wavelength)"
            )));
        }
    }
    if r.rail_db.iter().chain(&r.wheel_db).any(|v| !v.is_finite()) {
        return Err(FileError::Contents(
            "inline roughness levels must be finite (dB re 1 µm)".into(),
        ));
    }
    let spec = |levels: &Vec<f64>| BandSpectrum {
        wavelengths_m: r.wavelengths_m.clone(),
        levels_db: levels.clone(),
    };
    Ok((spec(&r.rail_db), spec(&r.wheel_db)))
}

type Spectra = (
    rnpipe_interaction::roughness::BandSpectrum,
    rnpipe_interaction::roughness::BandSpectrum,
);

/// The plausible levels of a table's columns after the first: `(lo, hi, what is typical)`.
type Range = (f64, f64, &'static str);

/// Rows of `width` numbers of a roughness or filter CSV file: at least two, the first column a
/// positive wavelength.
fn read_rows(
    path: &Path,
    width: usize,
    columns: &str,
    what: &str,
    levels: Range,
) -> Result<Vec<Vec<f64>>, FileError> {
    let rows = super::csv::rows(path, width, columns, what)?;
    let (lo, hi, typical) = levels;
    let mut seen: std::collections::HashMap<u64, usize> = std::collections::HashMap::new();
    for (line, nums) in &rows {
        let bad = |msg: String| Err(super::csv::error(path, *line, columns, &msg));
        let lambda = nums[0];
        if lambda <= 0.0 {
            return bad(format!("wavelength {lambda} must be > 0"));
        }
        if lambda > 100.0 {
            return bad(format!(
                "wavelength {lambda} m is beyond 100 m (is the unit metres?)"
            ));
        }
        if let Some(x) = nums[1..].iter().find(|x| !(lo..=hi).contains(*x)) {
            return bad(format!(
                "level {x} dB is outside [{lo}, {hi}] dB ({typical})"
            ));
        }
        // One level per wavelength: a repeated wavelength would be two values of one band.
        if let Some(first) = seen.insert(lambda.to_bits(), *line) {
            return bad(format!(
                "wavelength {lambda} is given twice (first on line {first}): one row per wavelength"
            ));
        }
    }
    if rows.len() < 2 {
        let line = rows.last().map_or(1, |r| r.0);
        return Err(super::csv::error(
            path,
            line,
            columns,
            &format!("needs at least two data rows, it has {}", rows.len()),
        ));
    }
    Ok(rows.into_iter().map(|r| r.1).collect())
}

fn read_table(table: &str, config_dir: &Path) -> Result<Spectra, FileError> {
    use rnpipe_interaction::roughness::BandSpectrum;
    let rows = read_rows(
        &config_dir.join(table),
        3,
        "wavelength_m,rail_db,wheel_db",
        "roughness table (give \"default\" or a CSV file)",
        (
            -400.0,
            60.0,
            "roughness re 1 µm: about -30 to +20 dB; -300 dB switches one off",
        ),
    )?;
    let spec = |c: usize| BandSpectrum {
        wavelengths_m: rows.iter().map(|r| r[0]).collect(),
        levels_db: rows.iter().map(|r| r[c]).collect(),
    };
    Ok((spec(1), spec(2)))
}

/// The contact filter table of `[roughness] contact_filter` (`None` for `eq32`).
pub fn filter_table(name: &str, config_dir: &Path) -> Result<Option<Vec<(f64, f64)>>, FileError> {
    if name == "eq32" {
        return Ok(None);
    }
    let rows = read_rows(
        &config_dir.join(name),
        2,
        "wavelength_m,filter_db",
        "contact filter table (give \"eq32\" or a CSV file)",
        (
            -100.0,
            3.0,
            "a contact filter attenuates: 0 dB at long wavelengths, down to about -40 dB",
        ),
    )?;
    Ok(Some(rows.iter().map(|r| (r[0], r[1])).collect()))
}
