//! The remote store of a binary built without the `remote` feature: none.

use super::error::{RemoteError, Upload};

/// A remote store, in a binary built without the `remote` feature: there is none, since
/// [`Remote::open`] refuses every URL, so no method below can be reached.
#[derive(Debug)]
pub struct Remote {
    never: std::convert::Infallible,
}

impl Remote {
    /// Refuses `url`: remote stores are not built in ([`RemoteError::NotBuilt`]).
    pub fn open(url: &str) -> Result<Remote, RemoteError> {
        Err(RemoteError::NotBuilt { url: url.into() })
    }

    /// The URL.
    pub fn url(&self) -> &str {
        match self.never {}
    }

    /// Upload `bytes` as the object of `key` unless one is there.
    pub fn put_if_absent(&self, _key: &str, _bytes: Vec<u8>) -> Result<Upload, RemoteError> {
        match self.never {}
    }

    /// The object of `key`, or `None` when the remote has none.
    pub fn get(&self, _key: &str) -> Result<Option<Vec<u8>>, RemoteError> {
        match self.never {}
    }

    /// Whether the remote holds `key`.
    pub fn contains(&self, _key: &str) -> Result<bool, RemoteError> {
        match self.never {}
    }

    /// Replace the object of `key` with `bytes`.
    pub fn replace(&self, _key: &str, _bytes: Vec<u8>) -> Result<(), RemoteError> {
        match self.never {}
    }
}
