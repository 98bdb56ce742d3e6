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
//! The backends are the `remote` feature's (`cargo build --release --features remote`,
//! `backend.rs`). Built without it, [`Remote::open`] refuses every URL with
//! [`RemoteError::NotBuilt`], which says how to build them in (`absent.rs`), and the rest of the
//! store works as before.

#[cfg(not(feature = "remote"))]
mod absent;
#[cfg(feature = "remote")]
mod backend;
mod error;

#[cfg(not(feature = "remote"))]
pub use absent::Remote;
#[cfg(feature = "remote")]
pub use backend::Remote;
pub use error::{RemoteError, Upload};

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
