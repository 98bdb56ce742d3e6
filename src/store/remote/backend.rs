//! The remote store through `object_store` (the `remote` feature).

use super::error::{RemoteError, Upload};
use object_store::path::Path as ObjPath;
use object_store::{ObjectStore, ObjectStoreExt, PutMode, PutOptions, PutPayload};
use std::sync::Arc;

/// Retries of a failed transfer (after the backend's own retries).
const RETRIES: u32 = 2;

/// The backend's own retries of a failed request: two, with backoff from 50 ms, within 10 s.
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

/// A remote store.
pub struct Remote {
    url: String,
    store: Arc<dyn ObjectStore>,
    prefix: ObjPath,
    rt: tokio::runtime::Runtime,
}

impl std::fmt::Debug for Remote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Remote({})", self.url)
    }
}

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
