//! Roughness tables handed in by users: `wavelength_m,rail_db,wheel_db` CSV (dB re 1 µm,
//! 1/3-octave wavelength bands). Stage 3 turns them into narrow-band periodic roughness; here the
//! file is checked (so a bad file is a configuration error) and its wavelength range returned.

use super::config::DEFAULT_ROUGHNESS_WAVELENGTHS_M;
use std::path::Path;

/// The wavelength range of the table named in `[roughness] table`, or a message naming the file,
/// line and problem.
pub fn wavelength_range(table: &str, config_dir: &Path) -> Result<(f64, f64), String> {
    if table == "default" {
        return Ok(DEFAULT_ROUGHNESS_WAVELENGTHS_M);
    }
    let (rail, _) = read_table(table, config_dir)?;
    let lo = rail.wavelengths_m.iter().copied().fold(f64::MAX, f64::min);
    let hi = rail.wavelengths_m.iter().copied().fold(0.0, f64::max);
    Ok((lo, hi))
}

/// The roughness source of `[roughness] table`.
pub fn source(
    table: &str,
    config_dir: &Path,
) -> Result<rnpipe_interaction::roughness::RoughnessSource, String> {
    use rnpipe_interaction::roughness::RoughnessSource;
    if table == "default" {
        return Ok(RoughnessSource::Default);
    }
    let (rail, wheel) = read_table(table, config_dir)?;
    Ok(RoughnessSource::Tables { rail, wheel })
}

type Spectra = (
    rnpipe_interaction::roughness::BandSpectrum,
    rnpipe_interaction::roughness::BandSpectrum,
);

fn read_table(table: &str, config_dir: &Path) -> Result<Spectra, String> {
    use rnpipe_interaction::roughness::BandSpectrum;
    let path = config_dir.join(table);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "cannot read roughness table {}: {e} (give \"default\" or a CSV file)",
            path.display()
        )
    })?;
    let mut rows: Vec<[f64; 3]> = vec![];
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty()
            || line.starts_with('#')
            || (i == 0 && line.chars().next().is_some_and(|c| c.is_alphabetic()))
        {
            continue;
        }
        let cols: Vec<&str> = line.split(',').map(str::trim).collect();
        let bad = |what: &str| {
            format!(
                "{}:{}: {what} (expected `wavelength_m,rail_db,wheel_db`)",
                path.display(),
                i + 1
            )
        };
        if cols.len() != 3 {
            return Err(bad(&format!("{} columns", cols.len())));
        }
        let nums: Result<Vec<f64>, _> = cols.iter().map(|c| c.parse::<f64>()).collect();
        let nums = nums.map_err(|_| bad(&format!("`{line}` is not three numbers")))?;
        if !(nums[0].is_finite() && nums[0] > 0.0) {
            return Err(bad(&format!("wavelength {} must be > 0", nums[0])));
        }
        if !(nums[1].is_finite() && nums[2].is_finite()) {
            return Err(bad("levels must be finite"));
        }
        rows.push([nums[0], nums[1], nums[2]]);
    }
    if rows.len() < 2 {
        return Err(format!("{}: needs at least two rows", path.display()));
    }
    let spec = |c: usize| BandSpectrum {
        wavelengths_m: rows.iter().map(|r| r[0]).collect(),
        levels_db: rows.iter().map(|r| r[c]).collect(),
    };
    Ok((spec(1), spec(2)))
}

/// The contact filter table of `[roughness] contact_filter` (`None` for `eq32`).
pub fn filter_table(name: &str, config_dir: &Path) -> Result<Option<Vec<(f64, f64)>>, String> {
    if name == "eq32" {
        return Ok(None);
    }
    let path = config_dir.join(name);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "cannot read contact filter table {}: {e} (give \"eq32\" or a CSV file wavelength_m,filter_db)",
            path.display()
        )
    })?;
    let mut rows = vec![];
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty()
            || line.starts_with('#')
            || (i == 0 && line.chars().next().is_some_and(|c| c.is_alphabetic()))
        {
            continue;
        }
        let nums: Result<Vec<f64>, _> = line.split(',').map(|c| c.trim().parse::<f64>()).collect();
        match nums {
            Ok(n) if n.len() == 2 && n[0].is_finite() && n[0] > 0.0 && n[1].is_finite() => {
                rows.push((n[0], n[1]))
            }
            _ => {
                return Err(format!(
                    "{}:{}: `{line}` is not `wavelength_m,filter_db` with a positive wavelength",
                    path.display(),
                    i + 1
                ))
            }
        }
    }
    if rows.len() < 2 {
        return Err(format!("{}: needs at least two rows", path.display()));
    }
    Ok(Some(rows))
}
