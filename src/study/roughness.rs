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

/// The combined (rail + wheel, incoherent) band spectrum of `[roughness] table`.
pub fn combined_spectrum(
    table: &str,
    config_dir: &Path,
) -> Result<rnpipe_interaction::roughness::BandSpectrum, String> {
    if table == "default" {
        return Ok(rnpipe_interaction::roughness::default_combined());
    }
    let (rail, wheel) = read_table(table, config_dir)?;
    Ok(rnpipe_interaction::roughness::combine(&rail, &wheel))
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
