//! A remote store: the same content-addressed objects in any `object_store` backend (S3 and
//! S3-compatible servers, GCS, Azure, a local or shared folder, HTTP/WebDAV), for teams that
//! share transfer-function libraries.
//!
//! Layout: `<prefix>/objects/<k[..2]>/<key>.mcap`, the same bytes as the local store's file.
//! Uploads are put-if-absent (`PutMode::Create`; a conditional put on S3): the key names the
//! inputs and the content is checked on every download, so a second upload of a key is
//! redundant and concurrent pushes of the same key are safe whichever wins. An object already
//! there is downloaded and verified, and replaced if it fails, so a damaged library is repaired
//! by pushing again. Downloads are never
//! trusted: [`crate::store::Store::import`] verifies the metadata's key, the payload hash and the
//! decoding before the object enters the local store.
//!
//! The URL comes from `RNPIPE_REMOTE`, `--remote` or `[store] remote` in the configuration:
//! `file:///shared/rnpipe`, `s3://bucket/prefix` (credentials and endpoint from the usual
//! `AWS_*` variables: `AWS_ACCESS_KEY_ID`, `AWS_SECRET_ACCESS_KEY`, `AWS_REGION`,
//! `AWS_ENDPOINT`, `AWS_ALLOW_HTTP=true` for a server on loopback), `gs://…`, `az://…`,
//! `https://…`.
//!
//! The backends are the `remote` feature's (`cargo build --release --features remote`). Built
//! without it, [`Remote::open`] refuses every URL with [`RemoteError::NotBuilt`], which says how
//! to build them in, and the rest of the store works as before.

#[cfg(feature = "remote")]
use object_store::path::Path as ObjPath;
#[cfg(feature = "remote")]
use object_store::{ObjectStore, ObjectStoreExt, PutMode, PutOptions, PutPayload};
#[cfg(feature = "remote")]
use std::sync::Arc;

/// Retries of a failed transfer (after the backend's own retries).
#[cfg(feature = "remote")]
const RETRIES: u32 = 2;

/// The backend's own retries of a failed request: two, with backoff from 50 ms, within 10 s.
#[cfg(feature = "remote")]
fn bounded_retries() -> object_store::RetryConfig {
    object_store::RetryConfig {
        backoff: object_store::BackoffConfig {
            init_backoff: std::time::Duration::from_millis(50),
            max_backoff: std::time::Duration::from_secs(1),
            base: 2.0,
        },
        max_retries: 2,
        retry_timeout: std::time::Duration::from_secs(10),
    }
}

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

/// A remote store.
#[cfg(feature = "remote")]
pub struct Remote {
    url: String,
    store: Arc<dyn ObjectStore>,
    prefix: ObjPath,
    rt: tokio::runtime::Runtime,
}

#[cfg(feature = "remote")]
impl std::fmt::Debug for Remote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Remote({})", self.url)
    }
}

#[cfg(feature = "remote")]
impl Remote {
    /// Open the remote at `url`, with the backend's options from the environment (`AWS_*`,
    /// `GOOGLE_*`, `AZURE_*`, lower-cased as `object_store` expects).
    pub fn open(url: &str) -> Result<Remote, RemoteError> {
        let err = |message: String| RemoteError::Url {
            url: url.into(),
            message,
        };
        let parsed = url::Url::parse(url).map_err(|e| {
            err(format!(
                "not a URL ({e}); use file:///path, s3://bucket/prefix, gs://, az:// or https://"
            ))
        })?;
        if parsed.scheme() == "file" {
            // The folder must exist: a mistyped path is an error, not a new empty library.
            let p = parsed
                .to_file_path()
                .map_err(|_| err("not a local path".into()))?;
            if !p.is_dir() {
                return Err(err(format!(
                    "the folder {} does not exist; create it (mkdir -p) to start a new shared library",
                    p.display()
                )));
            }
        }
        let (store, prefix): (Box<dyn ObjectStore>, ObjPath) = if parsed.scheme() == "s3" {
            // Built here rather than by `parse_url_opts` to bound the retries: a server that is
            // down fails a transfer within seconds, not after the backend's three minutes.
            let s3 = object_store::aws::AmazonS3Builder::from_env()
                .with_url(url)
                .with_retry(bounded_retries())
                .build()
                .map_err(|e| err(e.to_string()))?;
            let prefix = ObjPath::from_url_path(parsed.path()).map_err(|e| err(e.to_string()))?;
            (Box::new(s3), prefix)
        } else {
            let options: Vec<(String, String)> = std::env::vars()
                .filter(|(k, _)| {
                    ["AWS_", "GOOGLE_", "AZURE_"]
                        .iter()
                        .any(|p| k.starts_with(p))
                })
                .map(|(k, v)| (k.to_ascii_lowercase(), v))
                .collect();
            object_store::parse_url_opts(&parsed, options).map_err(|e| err(e.to_string()))?
        };
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .map_err(|e| err(format!("cannot start the I/O runtime: {e}")))?;
        Ok(Remote {
            url: url.into(),
            store: Arc::from(store),
            prefix,
            rt,
        })
    }

    /// The URL.
    pub fn url(&self) -> &str {
        &self.url
    }

    fn path(&self, key: &str) -> ObjPath {
        let rel = format!("objects/{}/{key}.mcap", &key[..2.min(key.len())]);
        let mut p = self.prefix.clone();
        for part in rel.split('/') {
            p = p.join(part);
        }
        p
    }

    fn backend(&self, source: object_store::Error) -> RemoteError {
        RemoteError::Backend {
            url: self.url.clone(),
            source,
        }
    }

    /// Upload `bytes` as the object of `key` unless one is there. A failure other than "already
    /// there" is retried twice (a lost response to a put that did land comes back as "already
    /// there", which is the same outcome).
    pub fn put_if_absent(&self, key: &str, bytes: Vec<u8>) -> Result<Upload, RemoteError> {
        let path = self.path(key);
        let payload = PutPayload::from(bytes);
        let mut attempt = 0;
        loop {
            let opts = PutOptions {
                mode: PutMode::Create,
                ..Default::default()
            };
            let r = self
                .rt
                .block_on(self.store.put_opts(&path, payload.clone(), opts));
            match r {
                Ok(_) => return Ok(Upload::Written),
                Err(object_store::Error::AlreadyExists { .. })
                | Err(object_store::Error::Precondition { .. }) => return Ok(Upload::AlreadyThere),
                Err(_) if attempt < RETRIES => {}
                Err(e) => return Err(self.backend(e)),
            }
            attempt += 1;
            std::thread::sleep(std::time::Duration::from_millis(250 << attempt));
        }
    }

    /// The object of `key`, or `None` when the remote has none (other failures retried twice).
    pub fn get(&self, key: &str) -> Result<Option<Vec<u8>>, RemoteError> {
        let path = self.path(key);
        let mut attempt = 0;
        loop {
            let r = self.rt.block_on(async {
                let g = self.store.get(&path).await?;
                g.bytes().await
            });
            match r {
                Ok(b) => return Ok(Some(b.to_vec())),
                Err(object_store::Error::NotFound { .. }) => return Ok(None),
                Err(_) if attempt < RETRIES => {}
                Err(e) => return Err(self.backend(e)),
            }
            attempt += 1;
            std::thread::sleep(std::time::Duration::from_millis(250 << attempt));
        }
    }

    /// Whether the remote holds `key`.
    pub fn contains(&self, key: &str) -> Result<bool, RemoteError> {
        let path = self.path(key);
        match self.rt.block_on(self.store.head(&path)) {
            Ok(_) => Ok(true),
            Err(object_store::Error::NotFound { .. }) => Ok(false),
            Err(e) => Err(self.backend(e)),
        }
    }

    /// Replace the object of `key` with `bytes`: only to repair an object that failed
    /// verification ([`crate::store::Store::push`]); every other upload is put-if-absent.
    pub fn replace(&self, key: &str, bytes: Vec<u8>) -> Result<(), RemoteError> {
        let path = self.path(key);
        self.rt
            .block_on(self.store.put(&path, PutPayload::from(bytes)))
            .map(|_| ())
            .map_err(|e| self.backend(e))
    }
}

/// A remote store, in a binary built without the `remote` feature: there is none, since
/// [`Remote::open`] refuses every URL, so no method below can be reached.
#[cfg(not(feature = "remote"))]
#[derive(Debug)]
pub struct Remote {
    never: std::convert::Infallible,
}

#[cfg(not(feature = "remote"))]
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The refusal of a binary without the feature names the URL and says how to build it in.
    #[test]
    fn the_refusal_names_the_url_and_how_to_build_remotes_in() {
        let e = RemoteError::NotBuilt {
            url: "s3://team/lib".into(),
        }
        .to_string();
        assert!(e.starts_with("remote s3://team/lib: "), "{e}");
        assert!(e.contains("--features remote"), "{e}");
    }

    /// Without the feature every URL, well formed or not, is refused that way.
    #[cfg(not(feature = "remote"))]
    #[test]
    fn without_the_feature_every_remote_is_refused() {
        for url in ["s3://team/lib", "file:///tmp", "gs://b/p", "nonsense"] {
            let e = Remote::open(url).unwrap_err();
            assert!(
                matches!(&e, RemoteError::NotBuilt { url: u } if u == url),
                "{e}"
            );
        }
    }

    /// With it, the GCS and Azure backends the README lists are built in (their URLs parse
    /// into stores; no request is made until a transfer).
    #[cfg(feature = "remote")]
    #[test]
    fn the_listed_backends_are_built_in() {
        for url in ["gs://bucket/prefix", "az://account/container"] {
            if let Err(e) = Remote::open(url) {
                assert!(!e.to_string().contains("not enabled"), "{e}");
            }
        }
    }
}
