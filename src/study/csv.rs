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
    /// The path is not a regular file (a device, a pipe, a socket) or is larger than any file
    /// rnpipe reads ([`MAX_USER_FILE_BYTES`]): reading it could never end.
    #[error("cannot read {what} {}: {reason}", path.display())]
    NotAFile {
        /// The file's role.
        what: String,
        /// The file.
        path: PathBuf,
        /// What it is instead.
        reason: String,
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

/// The largest user file read (bytes): a Gmsh mesh of a wheelset at 1 mm elements is a few
/// tens of MiB; a table or a configuration a few KiB.
pub const MAX_USER_FILE_BYTES: u64 = 256 << 20;

/// The text of a user's file, without a leading byte-order mark (editors on Windows write one):
/// a read failure names the file, bytes that are not UTF-8 name the file and the line.
///
/// Only a regular file of at most [`MAX_USER_FILE_BYTES`] is read: `/dev/zero`, a named pipe
/// or a runaway file are refused before a byte is read, never read until memory runs out.
pub fn read_text(path: &Path, what: &str) -> Result<String, FileError> {
    let read_error = |source| FileError::Read {
        what: what.to_string(),
        path: path.to_path_buf(),
        source,
    };
    let not_a_file = |reason: String| FileError::NotAFile {
        what: what.to_string(),
        path: path.to_path_buf(),
        reason,
    };
    let meta = std::fs::metadata(path).map_err(read_error)?;
    if meta.is_dir() {
        return Err(not_a_file("it is a directory".into()));
    }
    if !meta.is_file() {
        return Err(not_a_file(
            "it is not a regular file (a device, a pipe or a socket)".into(),
        ));
    }
    if meta.len() > MAX_USER_FILE_BYTES {
        return Err(not_a_file(format!(
            "{} bytes, more than the {} MiB of the largest mesh or table rnpipe reads",
            meta.len(),
            MAX_USER_FILE_BYTES >> 20
        )));
    }
    let mut bytes = vec![];
    std::io::Read::read_to_end(
        &mut std::io::Read::take(
            std::fs::File::open(path).map_err(read_error)?,
            MAX_USER_FILE_BYTES + 1,
        ),
        &mut bytes,
    )
    .map_err(read_error)?;
    if bytes.len() as u64 > MAX_USER_FILE_BYTES {
        return Err(not_a_file(format!(
            "it grew past {} MiB while read",
            MAX_USER_FILE_BYTES >> 20
        )));
    }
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
