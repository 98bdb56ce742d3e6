//! What a remote store reports: its errors and what an upload did.

/// Remote-store errors.
#[derive(Debug, thiserror::Error)]
pub enum RemoteError {
    /// The URL cannot be used.
    #[error("remote {url}: {message}")]
    Url {
        /// The URL.
        url: String,
        /// Why.
        message: String,
    },
    /// This binary was built without the `remote` feature.
    #[error(
        "remote {url}: this rnpipe was built without remote stores; build it with \
         `cargo build --release --features remote` (or `cargo install --features remote`), \
         or share a folder as the store itself (`--store /shared/rnpipe`)"
    )]
    NotBuilt {
        /// The URL.
        url: String,
    },
    /// The backend failed.
    #[cfg(feature = "remote")]
    #[error("remote {url}: {source}")]
    Backend {
        /// The URL.
        url: String,
        /// The backend's error.
        source: object_store::Error,
    },
}

/// What an upload did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Upload {
    /// The object was written.
    Written,
    /// An object of that key was already there (put-if-absent refused) and it verifies.
    AlreadyThere,
    /// The object there failed verification and was replaced by the local one.
    Replaced,
}
