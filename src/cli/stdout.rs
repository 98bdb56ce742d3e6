//! Standard output that never panics: a closed pipe (`rnpipe status | head -1`) ends the command
//! quietly, a full disk or another write error is a failure that says it was standard output.

use super::error::CliError;
use std::io::Write;
use std::path::Path;

/// The error of a write to standard output (or to the file `path`, when there is one).
pub fn write_error(e: std::io::Error, path: Option<&Path>) -> CliError {
    match (e.kind(), path) {
        (std::io::ErrorKind::BrokenPipe, None) => CliError::ClosedPipe,
        (std::io::ErrorKind::InvalidInput, _) => CliError::Input(format!("error: {e}")),
        (_, Some(p)) => CliError::Failed(format!("error: cannot write {}: {e}", p.display())),
        (_, None) => CliError::Failed(format!("error: cannot write to standard output: {e}")),
    }
}

/// Writes `text` to standard output and flushes it.
pub fn print(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| write_error(e, None))
}

/// `println!` that returns a [`CliError`] instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::stdout::print(&format!("{}\n", format_args!($($arg)*)))
    };
}
pub(crate) use outln;
