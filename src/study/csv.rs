//! The small CSV tables users hand in (roughness, contact filters, rail outlines): rows of a
//! fixed number of finite numbers, a header line and `#` comments skipped, every error naming the
//! file, the line and the expected columns.

use std::path::Path;

/// `(line number, numbers)` of every data row of `path`, each of `width` finite numbers
/// (`columns` names them for the messages, `what` names the file's role).
pub fn rows(
    path: &Path,
    width: usize,
    columns: &str,
    what: &str,
) -> Result<Vec<(usize, Vec<f64>)>, String> {
    let text = read_text(path, what)?;
    let mut out = vec![];
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty()
            || line.starts_with('#')
            || (i == 0 && line.chars().next().is_some_and(|c| c.is_alphabetic()))
        {
            continue;
        }
        let bad = |msg: &str| error(path, i + 1, columns, msg);
        let cols: Vec<&str> = line.split(',').map(str::trim).collect();
        if cols.len() != width {
            return Err(bad(&format!("{} columns", cols.len())));
        }
        let nums: Vec<f64> = cols
            .iter()
            .map(|c| c.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad(&format!("`{line}` is not {} numbers", count(width))))?;
        if nums.iter().any(|v| !v.is_finite()) {
            return Err(bad("values must be finite"));
        }
        out.push((i + 1, nums));
    }
    Ok(out)
}

/// The text of a user's file: a read failure names the file, bytes that are not UTF-8 name the
/// file and the line.
pub fn read_text(path: &Path, what: &str) -> Result<String, String> {
    let bytes =
        std::fs::read(path).map_err(|e| format!("cannot read {what} {}: {e}", path.display()))?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let b = e.as_bytes();
        let line = b[..at].iter().filter(|&&c| c == b'\n').count() + 1;
        let column = at
            - b[..at]
                .iter()
                .rposition(|&c| c == b'\n')
                .map_or(0, |p| p + 1)
            + 1;
        format!(
            "{}:{line}: byte 0x{:02x} at column {column} is not UTF-8 text (save {what} as UTF-8)",
            path.display(),
            b[at]
        )
    })
}

fn count(n: usize) -> String {
    ["zero", "one", "two", "three", "four", "five", "six"]
        .get(n)
        .map(|s| s.to_string())
        .unwrap_or_else(|| n.to_string())
}

/// A message about line `line` of `path`.
pub fn error(path: &Path, line: usize, columns: &str, msg: &str) -> String {
    format!("{}:{line}: {msg} (expected `{columns}`)", path.display())
}
