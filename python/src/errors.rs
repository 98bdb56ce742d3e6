//! The package's exceptions and the library errors they carry, with the CLI's messages.
//!
//! | exception | CLI exit | library error |
//! | --- | --- | --- |
//! | `ConfigError` | 2 | `ConfigErrors` (a key, a value, a file the configuration names) |
//! | `UsageError` | 2 | `ExportError::Usage`, an unknown node, a bad option |
//! | `NotBuiltError` | 1 | `ExportError::NotBuilt`, a node without an artifact |
//! | `ArtifactError` | 1 | `StoreError` (a corrupt, unreadable or missing artifact) |
//! | `BuildError` | 1 | a failed node, a failed figure or report |

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use rnpipe::config::ConfigErrors;
use rnpipe::study::export::ExportError;

create_exception!(
    _native,
    RnpipeError,
    PyException,
    "Base of every error rnpipe raises."
);
create_exception!(
    _native,
    ConfigError,
    RnpipeError,
    "A configuration key, value or file is wrong (the CLI's exit 2): the message names the field, the value and what is allowed."
);
create_exception!(
    _native,
    UsageError,
    RnpipeError,
    "A request is wrong: an unknown table or node, an option the table does not take (the CLI's exit 2)."
);
create_exception!(
    _native,
    ArtifactError,
    RnpipeError,
    "An artifact cannot be trusted or read: missing, corrupt, or failing its checksum."
);
create_exception!(
    _native,
    NotBuiltError,
    ArtifactError,
    "The artifact a call needs is not built for this configuration: call Study.build() first."
);
create_exception!(
    _native,
    BuildError,
    RnpipeError,
    "A node failed to build, or a figure or report could not be written."
);

/// Add the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("RnpipeError", py.get_type::<RnpipeError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("UsageError", py.get_type::<UsageError>())?;
    m.add("ArtifactError", py.get_type::<ArtifactError>())?;
    m.add("NotBuiltError", py.get_type::<NotBuiltError>())?;
    m.add("BuildError", py.get_type::<BuildError>())?;
    Ok(())
}

/// A configuration error, with the CLI's message.
pub fn config(e: ConfigErrors) -> PyErr {
    ConfigError::new_err(e.to_string())
}

/// A wrong request.
pub fn usage(e: impl std::fmt::Display) -> PyErr {
    UsageError::new_err(format!("error: {e}"))
}

/// An artifact that cannot be read or trusted.
pub fn artifact(e: impl std::fmt::Display) -> PyErr {
    ArtifactError::new_err(format!("error: {e}"))
}

/// A failed build, figure or report.
pub fn build(e: impl std::fmt::Display) -> PyErr {
    BuildError::new_err(format!("error: {e}"))
}

/// An export's error, as the CLI classes it.
pub fn export(e: ExportError) -> PyErr {
    match e {
        ExportError::Usage(u) => UsageError::new_err(u.to_string()),
        ExportError::NotBuilt(m) => NotBuiltError::new_err(format!("error: {m}")),
        ExportError::Store(m) => ArtifactError::new_err(format!("error: {m}")),
        ExportError::Compute(m) => RnpipeError::new_err(format!("error: {m}")),
    }
}

/// JSON text of a value the library serialises (never fails for the library's types).
pub fn json(v: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| RnpipeError::new_err(format!("error: {e}")))
}
