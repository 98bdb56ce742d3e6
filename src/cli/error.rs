//! What a command returns when it fails, and the exit code that goes with it.

use crate::config::ConfigErrors;

/// Errors with their exit codes.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: exit 2.
    Input(String),
    /// Anything else: exit 1.
    Failed(String),
    /// Standard output was closed by its reader (`rnpipe status | head -1`): exit 0, quietly.
    ClosedPipe,
}

impl From<ConfigErrors> for CliError {
    fn from(e: ConfigErrors) -> Self {
        CliError::Input(e.to_string())
    }
}
