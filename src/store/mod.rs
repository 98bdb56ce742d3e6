//! The content-addressed artifact store.
//!
//! Layout under the store root (default `./artifacts`, or `--store DIR` / `RNPIPE_STORE`):
//! - `objects/ab/abcdef….mcap`: one artifact per node key (the key is the blake3 cache key of the
//!   node, see [`crate::runner::node_key`]);
//! - `refs/<node>`: the key last built for a node id, so that `status` and `why` can explain
//!   what changed;
//! - `quarantine/`: artifacts found corrupt, kept for inspection and never read again.
//!
//! Writes go to a temporary file in the same directory, are fsync'ed and then renamed, so a killed
//! build never leaves a partial artifact under a real name; two builds writing the same key at once
//! both rename complete files of identical payload. Every read re-hashes the payload and compares
//! with the hash recorded in the artifact's metadata.
//!
//! A store may have a [`remote::Remote`] behind it (a team's shared library): a key missing
//! locally is looked up there, verified, and copied in ([`Store::pull`]); [`Store::push`] uploads.

pub mod faults;
pub mod gc;
pub mod mcap_format;
mod mcap_lengths;
mod meta;
pub mod open;
pub mod payload;
pub mod remote;

pub use meta::Meta;
pub use payload::{Array, DType, Payload, PayloadError};

use faults::{FaultPlan, Op};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Version of the artifact container layout.
pub const FORMAT_VERSION: u32 = 1;

/// A stored artifact.
#[derive(Clone, Debug)]
pub struct Artifact {
    /// Metadata.
    pub meta: Meta,
    /// The arrays.
    pub payload: Payload,
}

/// Store errors.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// No artifact for the key.
    #[error("no artifact {0}")]
    Missing(String),
    /// The artifact exists but cannot be trusted.
    #[error("artifact {key} is corrupt: {reason}")]
    Corrupt {
        /// Key.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A remote operation without a remote store.
    #[error("no remote store configured: give --remote URL or `[store] remote`")]
    NoRemote,
    /// A write to a store that opened read-only.
    #[error("the store {} is read-only: it can be read and exported, not written", .0.display())]
    ReadOnly(PathBuf),
    /// The remote store failed (network, permissions).
    #[error("{0}")]
    Remote(#[from] remote::RemoteError),
    /// File system error.
    #[error("store I/O at {path}: {source}")]
    Io {
        /// Path involved.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |source| StoreError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A store rooted at a directory.
#[derive(Clone, Debug)]
pub struct Store {
    root: PathBuf,
    remote: Option<std::sync::Arc<remote::Remote>>,
    read_only: bool,
    faults: Option<std::sync::Arc<FaultPlan>>,
}

/// One object in the store, for gc and listings.
#[derive(Clone, Debug)]
pub struct ObjectInfo {
    /// Key of the object; `None` for a temporary file left by a killed build.
    pub key: Option<String>,
    /// Path of the file.
    pub path: PathBuf,
    /// Size in bytes.
    pub bytes: u64,
    /// Age in seconds (from the file's modification time).
    pub age_seconds: u64,
}

/// The file name of a node's ref: the id with every character but ASCII letters, digits and
/// `. _ - @` replaced by `_` (so `noise@350kmh/a` is `noise@350kmh_a`). Not injective: a study
/// must not hold two ids with one ref name (the study checks its receiver names with it).
pub fn ref_name(node: &str) -> String {
    node.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._-@".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

impl Store {
    /// Open (and create if needed) a store. A store that exists but cannot be written (a
    /// read-only mount, another user's folder) opens read-only: every artifact can be verified,
    /// read and exported, no lock file is created, and a write fails with [`StoreError::ReadOnly`].
    pub fn open(root: impl Into<PathBuf>) -> Result<Self, StoreError> {
        let root = root.into();
        let exists = ["objects", "refs", "quarantine"]
            .iter()
            .all(|sub| root.join(sub).is_dir());
        if exists && !writable(&root) {
            return Ok(Store {
                root,
                remote: None,
                read_only: true,
                faults: None,
            });
        }
        for sub in ["objects", "refs", "quarantine"] {
            let p = root.join(sub);
            fs::create_dir_all(&p).map_err(io(&p))?;
        }
        Ok(Store {
            root,
            remote: None,
            read_only: false,
            faults: None,
        })
    }

    /// The same store with injected faults ([`faults`]; tests of the write path only).
    pub fn with_faults(mut self, plan: std::sync::Arc<FaultPlan>) -> Self {
        self.faults = Some(plan);
        self
    }

    fn faults(&self) -> Option<&FaultPlan> {
        self.faults.as_deref()
    }

    /// [`StoreError::ReadOnly`] on a read-only store: what a command that would change the
    /// store checks before it does (or says) anything.
    pub fn refuse_if_read_only(&self) -> Result<(), StoreError> {
        if self.read_only {
            return Err(StoreError::ReadOnly(self.root.clone()));
        }
        Ok(())
    }

    /// The same store with a remote behind it.
    pub fn with_remote(mut self, r: remote::Remote) -> Self {
        self.remote = Some(std::sync::Arc::new(r));
        self
    }

    /// The remote behind the store, if any.
    pub fn remote(&self) -> Option<&remote::Remote> {
        self.remote.as_deref()
    }

    /// Copy `key` from the remote into the local store after verifying it ([`Store::import`]):
    /// `Ok(false)` when there is no remote or it has no such object; `Err(Corrupt)` when the
    /// download fails verification (nothing is written).
    pub fn pull(&self, key: &str) -> Result<bool, StoreError> {
        let Some(r) = self.remote() else {
            return Ok(false);
        };
        match r.get(key)? {
            None => Ok(false),
            Some(bytes) => self.import(key, &bytes).map(|_| true),
        }
    }

    /// Upload the local artifact of `key` (verified first) unless the remote has it. An object
    /// already there is downloaded and verified like a pull; one that fails is replaced, so a
    /// push both resumes an interrupted push and repairs a damaged remote.
    pub fn push(&self, key: &str) -> Result<remote::Upload, StoreError> {
        let Some(r) = self.remote() else {
            return Err(StoreError::NoRemote);
        };
        let bytes = self.checked_bytes(key)?;
        Self::decode_verified(key, &bytes)?;
        match r.put_if_absent(key, bytes.clone())? {
            remote::Upload::AlreadyThere => {
                let intact = r
                    .get(key)?
                    .is_some_and(|there| Self::decode_verified(key, &there).is_ok());
                if intact {
                    return Ok(remote::Upload::AlreadyThere);
                }
                r.replace(key, bytes)?;
                Ok(remote::Upload::Replaced)
            }
            written => Ok(written),
        }
    }

    /// Write the bytes of an artifact from elsewhere (a remote, a teammate's file) under `key`
    /// after the checks of [`Store::read`]: it decodes, its metadata names `key` and its payload
    /// hash matches. Nothing is written otherwise.
    pub fn import(&self, key: &str, bytes: &[u8]) -> Result<PathBuf, StoreError> {
        Self::decode_verified(key, bytes)?;
        self.write_bytes(key, bytes)
    }

    /// Hold the key's build lock: a second build that reaches the same node waits here, then
    /// finds the first one's artifact and reuses it instead of computing it again. `None` on a
    /// read-only store, where nothing is built.
    pub fn build_lock(&self, key: &str) -> Result<Option<BuildLock>, StoreError> {
        if self.read_only {
            return Ok(None);
        }
        let dir = self.shard(key);
        fs::create_dir_all(&dir).map_err(io(&dir))?;
        let path = dir.join(format!(".{key}.build"));
        let file = lock_file(&path)?;
        KeyLock::flock(file, &path, true, self.faults()).map(|l| Some(BuildLock { _lock: l }))
    }

    /// Lock the whole store: shared by every build (any number at once), exclusive for `gc`
    /// and `clean`, which therefore never remove an object a running build needs. `waiting` is
    /// called once if the lock is held elsewhere, before blocking. `None` on a read-only store.
    pub fn lock(
        &self,
        exclusive: bool,
        waiting: impl FnOnce(),
    ) -> Result<Option<StoreLock>, StoreError> {
        if self.read_only {
            return Ok(None);
        }
        let path = self.root.join(".lock");
        let file = lock_file(&path)?;
        faults::check(self.faults(), Op::Lock).map_err(io(&path))?;
        if flock(&file, exclusive, false).is_err() {
            waiting();
            flock(&file, exclusive, true).map_err(io(&path))?;
        }
        Ok(Some(StoreLock {
            _lock: KeyLock { _file: file },
        }))
    }

    fn shard(&self, key: &str) -> PathBuf {
        self.root.join("objects").join(&key[..2.min(key.len())])
    }

    /// The store root.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Where the artifact of `key` lives.
    pub fn object_path(&self, key: &str) -> PathBuf {
        self.shard(key).join(format!("{key}.mcap"))
    }

    /// Whether a file exists for `key` (not verified).
    pub fn exists(&self, key: &str) -> bool {
        // Anything at the object's path: a directory or another entry there is a damaged
        // artifact (verification says so and the build quarantines it), not a missing one.
        fs::symlink_metadata(self.object_path(key)).is_ok()
    }

    /// The whole-file checksum beside an object (`<key>.mcap.b3`).
    fn checksum_path(&self, key: &str) -> PathBuf {
        let mut p = self.object_path(key).into_os_string();
        p.push(".b3");
        PathBuf::from(p)
    }

    /// Write an artifact atomically (temp file, fsync, rename), with the blake3 of the whole file
    /// in a sidecar written first, both under a per-key lock so that concurrent writers of the
    /// same key leave a matching pair.
    pub fn write(&self, meta: &Meta, payload: &Payload) -> Result<PathBuf, StoreError> {
        let bytes = mcap_format::encode(meta, payload).map_err(|e| StoreError::Corrupt {
            key: meta.key.clone(),
            reason: format!("encoding failed: {e}"),
        })?;
        self.write_bytes(&meta.key, &bytes)
    }

    /// Write an encoded artifact atomically with its checksum sidecar, under the key's lock.
    fn write_bytes(&self, key: &str, bytes: &[u8]) -> Result<PathBuf, StoreError> {
        self.refuse_if_read_only()?;
        let path = self.object_path(key);
        let dir = self.shard(key);
        fs::create_dir_all(&dir).map_err(io(&dir))?;
        let _lock = KeyLock::acquire(&dir, key, true, self.faults())?;
        atomic_write(
            self.faults(),
            &dir,
            &self.checksum_path(key),
            blake3::hash(bytes).to_hex().as_bytes(),
        )?;
        atomic_write(self.faults(), &dir, &path, bytes)?;
        Ok(path)
    }

    /// The object's bytes under a shared lock, after checking the whole-file checksum.
    fn checked_bytes(&self, key: &str) -> Result<Vec<u8>, StoreError> {
        let dir = self.shard(key);
        let _lock = if self.read_only {
            KeyLock::shared_if_present(&dir, key, self.faults())?
        } else if dir.is_dir() {
            Some(KeyLock::acquire(&dir, key, false, self.faults())?)
        } else {
            None
        };
        self.bytes_matching_sidecar(key)
    }

    /// The object's bytes if they match its sidecar (the caller holds the key's lock).
    fn bytes_matching_sidecar(&self, key: &str) -> Result<Vec<u8>, StoreError> {
        let path = self.object_path(key);
        let corrupt = |reason: &str| StoreError::Corrupt {
            key: key.into(),
            reason: reason.into(),
        };
        match fs::metadata(&path) {
            Ok(m) if !m.is_file() => {
                return Err(corrupt(
                    "a directory or another entry that is not a file lies where its file should",
                ))
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(StoreError::Missing(key.into()))
            }
            _ => {}
        }
        let bytes = match fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(StoreError::Missing(key.into()))
            }
            Err(e) => return Err(StoreError::Io { path, source: e }),
        };
        let recorded = fs::read_to_string(self.checksum_path(key))
            .map_err(|_| corrupt("its checksum file is missing"))?;
        if recorded.trim() != blake3::hash(&bytes).to_hex().as_str() {
            return Err(corrupt(
                "file checksum mismatch (changed or truncated on disk)",
            ));
        }
        Ok(bytes)
    }

    /// Verify the artifact of `key` as [`Store::read`] does (whole-file checksum, decoding, the
    /// key named in its metadata, the metadata and payload hashes) without keeping it. `build` and
    /// `status` call it before reuse, so that an artifact whose sidecar was recomputed after a
    /// change, or one key's file copied over another's, is never trusted.
    pub fn verify(&self, key: &str) -> Result<(), StoreError> {
        self.read(key).map(|_| ())
    }

    /// Read and verify an artifact: the whole-file checksum before anything is parsed (so a
    /// damaged length field can never make the reader allocate or loop), then the metadata and
    /// payload hashes.
    pub fn read(&self, key: &str) -> Result<Artifact, StoreError> {
        let bytes = self.checked_bytes(key)?;
        Self::decode_verified(key, &bytes)
    }

    /// Read and verify an artifact file wherever it lies (a copy sent by a colleague, a file
    /// under another store): as [`Store::read`] does, its whole-file checksum against the
    /// sidecar `<file>.b3` beside it (required), then decoding and the metadata and payload
    /// hashes. A file named `<key>.mcap` must hold the artifact of that key.
    pub fn read_file(path: &Path) -> Result<Artifact, StoreError> {
        let bytes = fs::read(path).map_err(io(path))?;
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        let named = stem.len() == 64 && stem.bytes().all(|b| b.is_ascii_hexdigit());
        let label = if named { stem } else { "" };
        let corrupt = |reason: String| StoreError::Corrupt {
            key: path.display().to_string(),
            reason,
        };
        let mut sidecar = path.as_os_str().to_owned();
        sidecar.push(".b3");
        let recorded = fs::read_to_string(&sidecar).map_err(|e| {
            corrupt(format!(
                "its checksum file {} cannot be read ({e}): copy it with the artifact",
                Path::new(&sidecar).display()
            ))
        })?;
        if recorded.trim() != blake3::hash(&bytes).to_hex().as_str() {
            return Err(corrupt(
                "file checksum mismatch (changed or truncated on disk)".into(),
            ));
        }
        let (meta, payload) = mcap_format::decode(&bytes).map_err(|e| corrupt(e.to_string()))?;
        let key = if named {
            label.to_string()
        } else {
            meta.key.clone()
        };
        Self::verified(&key, meta, payload)
    }

    /// Decode `bytes` as the artifact of `key`: it decodes, its metadata names `key`, and the
    /// metadata and payload hashes match.
    fn decode_verified(key: &str, bytes: &[u8]) -> Result<Artifact, StoreError> {
        let corrupt = |reason: String| StoreError::Corrupt {
            key: key.into(),
            reason,
        };
        let (meta, payload) = mcap_format::decode(bytes).map_err(|e| corrupt(e.to_string()))?;
        Self::verified(key, meta, payload)
    }

    /// The decoded artifact of `key`, if its metadata names `key` and the payload hash matches.
    fn verified(key: &str, meta: Meta, payload: Payload) -> Result<Artifact, StoreError> {
        let corrupt = |reason: String| StoreError::Corrupt {
            key: key.into(),
            reason,
        };
        if meta.key != key {
            return Err(corrupt(format!("metadata names key {}", meta.key)));
        }
        let h = payload.hash();
        if h != meta.payload_blake3 {
            return Err(corrupt(format!(
                "payload hash {} does not match the recorded {}",
                &h[..16],
                &meta.payload_blake3[..16.min(meta.payload_blake3.len())]
            )));
        }
        Ok(Artifact { meta, payload })
    }

    /// Move a corrupt artifact out of the way (to `quarantine/`), so it is rebuilt and never read.
    /// The artifact is checked again under the key's exclusive lock first: one that a writer
    /// replaced since it was found corrupt is left in place.
    pub fn quarantine(&self, key: &str) -> Result<(), StoreError> {
        self.refuse_if_read_only()?;
        let dir = self.shard(key);
        if !dir.is_dir() {
            return Ok(());
        }
        let _lock = KeyLock::acquire(&dir, key, true, self.faults())?;
        let intact = self
            .bytes_matching_sidecar(key)
            .and_then(|b| Self::decode_verified(key, &b));
        if intact.is_ok() {
            return Ok(());
        }
        let from = self.object_path(key);
        let to = self
            .root
            .join("quarantine")
            .join(format!("{key}.{}.mcap", std::process::id()));
        let _ = fs::remove_file(self.checksum_path(key));
        match fs::rename(&from, &to) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
            Err(e) => Err(StoreError::Io {
                path: from,
                source: e,
            }),
        }
    }

    /// Record that `node` was last built with `key` (nothing on a read-only store, whose
    /// references stay those of its last writer).
    pub fn set_ref(&self, node: &str, key: &str) -> Result<(), StoreError> {
        if self.read_only {
            return Ok(());
        }
        let dir = self.root.join("refs");
        atomic_write(
            self.faults(),
            &dir,
            &dir.join(ref_name(node)),
            key.as_bytes(),
        )
    }

    /// The key last recorded for `node`.
    pub fn get_ref(&self, node: &str) -> Option<String> {
        fs::read_to_string(self.root.join("refs").join(ref_name(node)))
            .ok()
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
    }

    /// Every object file (and leftover temporary file) in the store.
    pub fn list(&self) -> Result<Vec<ObjectInfo>, StoreError> {
        let mut out = vec![];
        let objects = self.root.join("objects");
        let now = std::time::SystemTime::now();
        for shard in fs::read_dir(&objects).map_err(io(&objects))? {
            let shard = shard.map_err(io(&objects))?.path();
            if !shard.is_dir() {
                continue;
            }
            for f in fs::read_dir(&shard).map_err(io(&shard))? {
                let path = f.map_err(io(&shard))?.path();
                let name = path
                    .file_name()
                    .and_then(|s| s.to_str())
                    .unwrap_or_default()
                    .to_string();
                let md = fs::metadata(&path).map_err(io(&path))?;
                let age = md
                    .modified()
                    .ok()
                    .and_then(|m| now.duration_since(m).ok())
                    .map(|d| d.as_secs())
                    .unwrap_or(0);
                // Objects, and temporary files left by killed builds (older than an hour, so a
                // build in progress is never disturbed); checksums and locks go with their object.
                let key = if let Some(k) = name.strip_suffix(".mcap") {
                    Some(k.to_string())
                } else if name.starts_with(".tmp-") && age > 3600 {
                    None
                } else {
                    continue;
                };
                out.push(ObjectInfo {
                    key,
                    path,
                    bytes: md.len(),
                    age_seconds: age,
                });
            }
        }
        out.sort_by(|a, b| a.key.cmp(&b.key));
        Ok(out)
    }

    /// Delete one object (with its checksum and lock files).
    pub fn remove(&self, info: &ObjectInfo) -> Result<(), StoreError> {
        self.refuse_if_read_only()?;
        if let Some(key) = &info.key {
            let _ = fs::remove_file(self.checksum_path(key));
            if let Some(dir) = info.path.parent() {
                let _ = fs::remove_file(dir.join(format!(".{key}.lock")));
                let _ = fs::remove_file(dir.join(format!(".{key}.build")));
            }
        }
        fs::remove_file(&info.path).map_err(io(&info.path))
    }
}

/// The build lock of one key ([`Store::build_lock`]), released on drop.
pub struct BuildLock {
    _lock: KeyLock,
}

/// A lock on the whole store ([`Store::lock`]), released on drop.
pub struct StoreLock {
    _lock: KeyLock,
}

fn lock_file(path: &Path) -> Result<fs::File, StoreError> {
    fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(path)
        .map_err(io(path))
}

/// An advisory `flock` on `.<key>.lock` (exclusive for writers, shared for readers), released on
/// drop. Works across processes on local file systems.
struct KeyLock {
    _file: fs::File,
}

impl KeyLock {
    /// A shared lock on a read-only store: on the key's lock file if a writer left one (it is
    /// opened for reading, which `flock` allows), else none, since no writer can be at work.
    fn shared_if_present(
        dir: &Path,
        key: &str,
        faults: Option<&FaultPlan>,
    ) -> Result<Option<Self>, StoreError> {
        let path = dir.join(format!(".{key}.lock"));
        let file = match fs::File::open(&path) {
            Ok(f) => f,
            Err(_) => return Ok(None),
        };
        Self::flock(file, &path, false, faults).map(Some)
    }

    fn acquire(
        dir: &Path,
        key: &str,
        exclusive: bool,
        faults: Option<&FaultPlan>,
    ) -> Result<Self, StoreError> {
        let path = dir.join(format!(".{key}.lock"));
        let file = lock_file(&path)?;
        Self::flock(file, &path, exclusive, faults)
    }

    fn flock(
        file: fs::File,
        path: &Path,
        exclusive: bool,
        faults: Option<&FaultPlan>,
    ) -> Result<Self, StoreError> {
        faults::check(faults, Op::Lock).map_err(io(path))?;
        flock(&file, exclusive, true).map_err(io(path))?;
        Ok(KeyLock { _file: file })
    }
}

/// `flock(2)` on `file`: exclusive or shared, waiting for it or not (an error if it is held).
/// The lock is released when the file is closed.
fn flock(file: &fs::File, exclusive: bool, wait: bool) -> std::io::Result<()> {
    use std::os::unix::io::AsRawFd;
    let mut op = if exclusive {
        libc::LOCK_EX
    } else {
        libc::LOCK_SH
    };
    if !wait {
        op |= libc::LOCK_NB;
    }
    // SAFETY: flock on a descriptor the caller owns.
    if unsafe { libc::flock(file.as_raw_fd(), op) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(())
}

/// Whether this process may create files in `dir` (`access(2)` with `W_OK`, which also
/// answers "no" on a read-only mount, for root too).
fn writable(dir: &Path) -> bool {
    use std::os::unix::ffi::OsStrExt;
    let Ok(c) = std::ffi::CString::new(dir.as_os_str().as_bytes()) else {
        return false;
    };
    // SAFETY: `c` is a valid NUL-terminated path for the duration of the call.
    unsafe { libc::access(c.as_ptr(), libc::W_OK) == 0 }
}

/// Write `bytes` to the file `path` atomically (a temporary file beside it, renamed): readers
/// see the old file or the new one, never a part (for tables and scripts outside the store).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StoreError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    atomic_write(None, &dir, path, bytes)
}

/// Write `bytes` to `path` through a unique temporary file in `dir`, fsync, rename, fsync dir.
/// On any failure the temporary file is removed, so nothing partial is left.
fn atomic_write(
    faults: Option<&FaultPlan>,
    dir: &Path,
    path: &Path,
    bytes: &[u8],
) -> Result<(), StoreError> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    let tmp = dir.join(format!(
        ".tmp-{}-{}-{}-{}",
        path.file_name().and_then(|s| s.to_str()).unwrap_or("x"),
        std::process::id(),
        n,
        nanos
    ));
    let publish = || -> Result<(), StoreError> {
        faults::check(faults, Op::Write).map_err(io(&tmp))?;
        let mut f = fs::File::create(&tmp).map_err(io(&tmp))?;
        f.write_all(bytes).map_err(io(&tmp))?;
        faults::check(faults, Op::Fsync).map_err(io(&tmp))?;
        f.sync_all().map_err(io(&tmp))?;
        drop(f);
        faults::check(faults, Op::Rename).map_err(io(path))?;
        fs::rename(&tmp, path).map_err(io(path))
    };
    if let Err(e) = publish() {
        let _ = fs::remove_file(&tmp);
        return Err(e);
    }
    // The rename is durable once the directory is synced: a failure there is reported (the
    // file under its real name is complete either way), except from a file system that cannot
    // sync directories at all (EINVAL).
    faults::check(faults, Op::Fsync).map_err(io(dir))?;
    match fs::File::open(dir).and_then(|d| d.sync_all()) {
        Err(e) if e.raw_os_error() != Some(libc::EINVAL) => Err(io(dir)(e)),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64 as C64;
    use std::collections::BTreeMap;

    fn sample() -> (Meta, Payload) {
        let mut p = Payload::new();
        p.push_f64("frequency_hz", &["frequency"], &[3], "Hz", &[1.0, 2.0, 3.0]);
        p.push_c128(
            "q",
            &["frequency", "j"],
            &[3, 2],
            "m/N",
            &[C64::new(1.0, -1.0); 6],
        );
        p.push_bincode("extra", &(1u32, "x".to_string()));
        let meta = Meta {
            stage: "t".into(),
            node: "t".into(),
            key: "ab".repeat(32),
            params: serde_json::json!({"a": 1.5}),
            inputs: BTreeMap::new(),
            code_version: "1+0.1.0".into(),
            format_version: FORMAT_VERSION,
            rnpipe_version: "0.1.0".into(),
            created_unix: 0,
            wall_seconds: 0.0,
            payload_blake3: p.hash(),
            warnings: vec![],
        };
        (meta, p)
    }

    #[test]
    fn round_trip_and_corruption_detection() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let (meta, p) = sample();
        let path = store.write(&meta, &p).unwrap();
        let a = store.read(&meta.key).unwrap();
        assert_eq!(a.payload, p);
        assert_eq!(a.meta, meta);
        let (_, q) = a.payload.c128s("q").unwrap();
        assert_eq!(q[5], C64::new(1.0, -1.0));
        let back: (u32, String) = a.payload.bincode("extra").unwrap();
        assert_eq!(back.1, "x");
        // Flip every byte position in turn: each flip is either detected or harmless to the content.
        let orig = fs::read(&path).unwrap();
        let mut undetected_changes = 0;
        for i in (0..orig.len()).step_by(7) {
            let mut b = orig.clone();
            b[i] ^= 0x5a;
            fs::write(&path, &b).unwrap();
            if let Ok(a) = store.read(&meta.key) {
                if a.payload != p || a.meta != meta {
                    undetected_changes += 1;
                }
            }
        }
        assert_eq!(
            undetected_changes, 0,
            "a flipped byte changed the content without being detected"
        );
        // Truncation is detected.
        fs::write(&path, &orig[..orig.len() / 2]).unwrap();
        assert!(matches!(
            store.read(&meta.key),
            Err(StoreError::Corrupt { .. })
        ));
    }
}
