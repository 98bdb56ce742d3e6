//! The small CSV tables users hand in (roughness, contact filters, rail outlines): rows of a
//! fixed number of finite numbers, a header line and `#` comments skipped, every error naming the
//! file, the line and the expected columns.

use std::path::{Path, PathBuf};

/// What is wrong with a file (or an inline table) the configuration names; the message names
/// the file and, where there is one, the line.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file cannot be read.
    #[error("cannot read {what} {}: {source}", path.display())]
    Read {
        /// The file's role (`the rail outline`).
        what: String,
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// The file is not UTF-8 text.
    #[error("{}:{line}: byte 0x{byte:02x} at column {column} is not UTF-8 text (save {what} as UTF-8)", path.display())]
    NotUtf8 {
        /// The file's role.
        what: String,
        /// The file.
        path: PathBuf,
        /// 1-based line of the first bad byte.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The byte.
        byte: u8,
    },
    /// A line of a table is wrong.
    #[error("{}:{line}: {message} (expected `{columns}`)", path.display())]
    Line {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// The columns the table needs.
        columns: String,
        /// What is wrong.
        message: String,
    },
    /// The contents as a whole are wrong (too few rows, an outline that crosses itself, ...).
    #[error("{0}")]
    Contents(String),
}

/// `(line number, numbers)` of every data row of `path`, each of `width` finite numbers
/// (`columns` names them for the messages, `what` names the file's role).
pub fn rows(
    path: &Path,
    width: usize,
    columns: &str,
    what: &str,
) -> Result<Vec<(usize, Vec<f64>)>, FileError> {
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

/// The text of a user's file, without a leading byte-order mark (editors on Windows write one):
/// a read failure names the file, bytes that are not UTF-8 name the file and the line.
pub fn read_text(path: &Path, what: &str) -> Result<String, FileError> {
    let bytes = std::fs::read(path).map_err(|source| FileError::Read {
        what: what.to_string(),
        path: path.to_path_buf(),
        source,
    })?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let b = e.as_bytes();
        let line = b[..at].iter().filter(|&&c| c == b'\n').count() + 1;
        let column = at
            - b[..at]
                .iter()
                .rposition(|&c| c == b'\n')
                .map_or(0, |p| p + 1)
            + 1;
        FileError::NotUtf8 {
            what: what.to_string(),
            path: path.to_path_buf(),
            line,
            column,
            byte: b[at],
        }
    })?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

fn count(n: usize) -> String {
    ["zero", "one", "two", "three", "four", "five", "six"]
        .get(n)
        .map(|s| s.to_string())
        .unwrap_or_else(|| n.to_string())
}

/// An error on line `line` of `path`.
pub fn error(path: &Path, line: usize, columns: &str, msg: &str) -> FileError {
    FileError::Line {
        path: path.to_path_buf(),
        line,
        columns: columns.to_string(),
        message: msg.to_string(),
    }
}
