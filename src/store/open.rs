//! Opening the store a user names: the folder checked, then the remote of the first non-empty
//! source (a flag or argument, the environment, the configuration's `[store] remote`). The CLI
//! and the Python package open stores through this one function, so both refuse the same
//! inputs with the same words.

use super::remote::Remote;
use super::{Store, StoreError};
use std::path::Path;

/// Why the store a user named could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    /// The folder's name is empty.
    #[error("`{field}` = \"\": empty (give a folder, new or existing)")]
    Empty {
        /// The flag or argument that named it.
        field: &'static str,
    },
    /// The path exists and is a file (or a device), not a folder.
    #[error("`{field}` = {path}: exists and is not a folder (give a folder, new or existing)")]
    NotAFolder {
        /// The flag or argument that named it.
        field: &'static str,
        /// The path as given.
        path: String,
    },
    /// The remote's URL is not one rnpipe can open.
    #[error("{field}: {message}")]
    Remote {
        /// Where the URL came from (`--remote`, `store.remote`).
        field: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// The folder could not be opened or created.
    #[error(transparent)]
    Store(#[from] StoreError),
}

impl OpenError {
    /// A mistake in what the user typed (exit 2), rather than a failure of the file system.
    pub fn is_input(&self) -> bool {
        !matches!(self, OpenError::Store(_))
    }
}

/// `dir` (named by `field`) can be a folder to write into: not empty, and either absent (it
/// will be created) or a folder.
pub fn new_or_existing_folder(dir: &Path, field: &'static str) -> Result<(), OpenError> {
    if dir.as_os_str().is_empty() {
        return Err(OpenError::Empty { field });
    }
    match std::fs::metadata(dir) {
        Ok(m) if !m.is_dir() => Err(OpenError::NotAFolder {
            field,
            path: dir.display().to_string(),
        }),
        _ => Ok(()),
    }
}

/// The store in folder `dir` (named by `field`), with the remote of the first non-empty URL of
/// `remotes` (`(where it came from, url)`, in order of precedence), if any.
pub fn open_named(
    dir: &Path,
    field: &'static str,
    remotes: &[(&'static str, &str)],
) -> Result<Store, OpenError> {
    new_or_existing_folder(dir, field)?;
    let store = Store::open(dir)?;
    match remotes.iter().find(|(_, url)| !url.is_empty()) {
        Some((from, url)) => {
            let r = Remote::open(url).map_err(|e| OpenError::Remote {
                field: from,
                message: e.to_string(),
            })?;
            Ok(store.with_remote(r))
        }
        None => Ok(store),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_store_is_a_folder_named_and_its_remote_the_first_given() {
        let tmp = tempfile::tempdir().unwrap();
        let err = open_named(Path::new(""), "store", &[]).unwrap_err();
        assert!(err.is_input() && err.to_string().contains("`store` = \"\": empty"));
        let file = tmp.path().join("a-file");
        std::fs::write(&file, "x").unwrap();
        let err = open_named(&file, "--store", &[]).unwrap_err();
        assert!(
            err.is_input() && err.to_string().contains("is not a folder"),
            "{err}"
        );
        let dir = tmp.path().join("new");
        assert!(open_named(&dir, "--store", &[]).unwrap().remote().is_none());
        let lib = tmp.path().join("lib");
        std::fs::create_dir(&lib).unwrap();
        let url = format!("file://{}", lib.display());
        let first = open_named(&dir, "--store", &[("--remote", ""), ("store.remote", &url)]);
        #[cfg(feature = "remote")]
        assert!(first.unwrap().remote().is_some());
        // Without the feature the same source is the one refused.
        #[cfg(not(feature = "remote"))]
        assert!(first.is_err_and(|e| e.is_input() && e.to_string().starts_with("store.remote: ")));
        let err = open_named(
            &dir,
            "--store",
            &[("--remote", "nonsense"), ("store.remote", &url)],
        )
        .unwrap_err();
        assert!(
            err.is_input() && err.to_string().starts_with("--remote: "),
            "{err}"
        );
    }
}
