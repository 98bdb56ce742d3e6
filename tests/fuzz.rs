//! Property-based fuzzing of every reader of outside bytes: the TOML configuration (with its
//! profiles and `--set`), the roughness, contact-filter and rail-outline CSV files, the Gmsh
//! `.msh` reader (wheelset and rail outline), the MCAP artifact reader behind its `.b3` sidecar
//! and the remote import path.
//!
//! Each target mutates a valid seed (byte flips, truncation, duplicated, deleted and swapped
//! lines, huge numbers, NaN and infinities, non-UTF-8 bytes) and asserts, for every case:
//! - no panic;
//! - no hang: the case finishes within [`CASE_LIMIT`];
//! - no allocation driven by a length field: no single allocation exceeds
//!   [`alloc_limit`] of the input's size (measured by a counting allocator);
//! - a clean result, or a typed error naming the file and the line (text readers), or
//!   "corrupt" and nothing written (the store's readers, where only the intact bytes pass).
//!
//! `RNPIPE_FUZZ_CASES` sets the cases per target (default 256, a few seconds in all); with
//! `RNPIPE_FUZZ_KEEP=1` (`scripts/fuzz`) a failing input, shrunk, is kept under
//! `tests/fuzz/regressions/`, and every file there is replayed by
//! `kept_regressions_stay_fixed`.

use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, TestCaseError, TestError, TestRunner};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A case that takes longer is a hang.
const CASE_LIMIT: Duration = Duration::from_secs(10);

/// The largest single allocation a reader may make for an input of `len` bytes: a fixed
/// allowance for the study's own tables plus a multiple of the input.
fn alloc_limit(len: usize) -> usize {
    64 * 1024 * 1024 + 64 * len
}

// The counting allocator: the largest request on a thread while it is armed.
struct Counting;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

fn note(size: usize) {
    let _ = ARMED.try_with(|a| {
        if a.get() {
            let _ = LARGEST.try_with(|l| l.set(l.get().max(size)));
        }
    });
}

// SAFETY: every call is forwarded to the system allocator unchanged; only sizes are noted.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// One change to the seed.
#[derive(Clone, Debug)]
enum Mutation {
    Flip(Index, u8),
    Truncate(Index),
    DuplicateLine(Index),
    DeleteLine(Index),
    SwapLines(Index, Index),
    Insert(Index, &'static [u8]),
}

/// What a mutation may insert: huge, negative, non-finite and malformed numbers, separators,
/// section headers, non-UTF-8 bytes.
const TOKENS: [&[u8]; 24] = [
    b"1e308",
    b"-1e308",
    b"1e400",
    b"99999999999999999999",
    b"-1",
    b"0",
    b"NaN",
    b"nan",
    b"inf",
    b"-inf",
    b"\xff\xfe",
    b"\x00",
    b",",
    b"\n",
    b" ",
    b"=",
    b"\"",
    b"[",
    b"[profile.smoke]\n",
    b"$EndNodes\n",
    b"$Nodes\n",
    b"2 1 0 -1\n",
    b"1 100000000000 1 100000000000\n",
    b"1e-300",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => (any::<Index>(), 1..=255u8).prop_map(|(i, m)| Mutation::Flip(i, m)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
        2 => any::<Index>().prop_map(Mutation::DuplicateLine),
        2 => any::<Index>().prop_map(Mutation::DeleteLine),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        4 => (any::<Index>(), prop::sample::select(TOKENS.to_vec()))
            .prop_map(|(i, t)| Mutation::Insert(i, t)),
    ]
}

fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    prop::collection::vec(mutation(), 1..5)
}

fn split_lines(b: &[u8]) -> Vec<Vec<u8>> {
    b.split_inclusive(|&c| c == b'\n')
        .map(<[u8]>::to_vec)
        .collect()
}

fn apply(seed: &[u8], ms: &[Mutation]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for m in ms {
        if b.is_empty() {
            break;
        }
        match m {
            Mutation::Flip(i, mask) => {
                let k = i.index(b.len());
                b[k] ^= mask;
            }
            Mutation::Truncate(i) => b.truncate(i.index(b.len())),
            Mutation::Insert(i, t) => {
                let k = i.index(b.len() + 1);
                b.splice(k..k, t.iter().copied());
            }
            Mutation::DuplicateLine(i) | Mutation::DeleteLine(i) => {
                let mut lines = split_lines(&b);
                let k = i.index(lines.len());
                if matches!(m, Mutation::DeleteLine(_)) {
                    lines.remove(k);
                } else {
                    let l = lines[k].clone();
                    lines.insert(k, l);
                }
                b = lines.concat();
            }
            Mutation::SwapLines(x, y) => {
                let mut lines = split_lines(&b);
                let n = lines.len();
                lines.swap(x.index(n), y.index(n));
                b = lines.concat();
            }
        }
    }
    b
}

/// How a target reads one input: `Ok` if the outcome is acceptable, else why not.
type Check = fn(&[u8]) -> Result<(), String>;

/// A fuzz target: a seed and a check.
struct Target {
    name: &'static str,
    ext: &'static str,
    seed: fn() -> Vec<u8>,
    check: Check,
}

/// Run `check` on `input` in a worker thread, with the time limit and the allocation bound.
fn guarded(check: Check, input: &[u8]) -> Result<(), String> {
    let data = input.to_vec();
    let len = data.len();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        ARMED.with(|a| a.set(true));
        let r = std::panic::catch_unwind(|| check(&data));
        ARMED.with(|a| a.set(false));
        let largest = LARGEST.with(Cell::get);
        let _ = tx.send((r, largest));
    });
    match rx.recv_timeout(CASE_LIMIT) {
        Err(_) => Err(format!("no answer within {CASE_LIMIT:?} (a hang)")),
        Ok((Err(panic), _)) => {
            let msg = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(format!("panic: {msg}"))
        }
        Ok((Ok(r), largest)) => {
            if largest > alloc_limit(len) {
                return Err(format!(
                    "an allocation of {largest} bytes for an input of {len} bytes"
                ));
            }
            r
        }
    }
}

fn cases() -> u32 {
    std::env::var("RNPIPE_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(256)
}

fn regressions_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz/regressions")
}

/// Fuzz one target; a failure is shrunk, kept under `tests/fuzz/regressions/` when asked, and
/// reported with the input.
fn fuzz(t: &Target) {
    let seed = (t.seed)();
    guarded(t.check, &seed).unwrap_or_else(|e| panic!("{}: the seed itself fails: {e}", t.name));
    let mut runner = TestRunner::new(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    });
    let result = runner.run(&mutations(), |ms| {
        let input = apply(&seed, &ms);
        guarded(t.check, &input).map_err(TestCaseError::fail)
    });
    match result {
        Ok(()) => println!("{}: {} cases, no failure", t.name, cases()),
        Err(TestError::Fail(why, ms)) => {
            let input = apply(&seed, &ms);
            let mut kept = String::new();
            if std::env::var_os("RNPIPE_FUZZ_KEEP").is_some() {
                let hash = blake3::hash(&input).to_hex();
                let path = regressions_dir().join(format!("{}-{}.{}", t.name, &hash[..12], t.ext));
                std::fs::write(&path, &input).expect("keep the failing input");
                kept = format!("; kept as {}", path.display());
            }
            panic!(
                "{}: {why}{kept}\nmutations: {ms:?}\ninput (lossy): {}",
                t.name,
                String::from_utf8_lossy(&input[..input.len().min(2000)])
            );
        }
        Err(e) => panic!("{}: {e}", t.name),
    }
}

// ---- The study's text readers, through `rnpipe::study::load` as the CLI calls it ----

const PIPELINE: &str = include_str!("../pipeline.toml");

/// Load the embedded configuration from a temporary folder holding `file` (named `name`) and
/// `config`, with `sets`; then build the graph. A failure must name `name` and a line.
fn load_with(config: &[u8], name: &str, file: &[u8], sets: &[String]) -> Result<(), String> {
    let dir = tempfile::tempdir().map_err(|e| format!("tempdir: {e}"))?;
    std::fs::write(dir.path().join("pipeline.toml"), config).unwrap();
    if name != "pipeline.toml" {
        std::fs::write(dir.path().join(name), file).unwrap();
    }
    let cfg = dir.path().join("pipeline.toml");
    match rnpipe::study::load(Some(&cfg), Some("smoke"), sets) {
        Ok(study) => rnpipe::study::graph(&study)
            .map(|_| ())
            .map_err(|e| format!("graph of a loaded study: {e}")),
        Err(errors) => names_file_and_line(&errors.to_string(), name),
    }
}

/// Whether `msg` names `file` followed by a line (`file:12` or `file: line 12`), or a `--set`.
fn names_file_and_line(msg: &str, file: &str) -> Result<(), String> {
    let located = msg.match_indices(file).any(|(i, _)| {
        let rest = &msg[i + file.len()..];
        let rest = rest.strip_prefix(':').unwrap_or("");
        let rest = rest.trim_start().strip_prefix("line ").unwrap_or(rest);
        rest.starts_with(|c: char| c.is_ascii_digit())
    });
    // Or an error relating the file to a located setting (the roughness table's reach).
    let related = msg.contains(&format!("\"{file}\""))
        && msg
            .match_indices(".toml:")
            .any(|(i, _)| msg[i + 6..].starts_with(|c: char| c.is_ascii_digit()));
    // Or an error blamed on a flag the user typed.
    let on_flag =
        file == "pipeline.toml" && (msg.contains("--set ") || msg.contains("`--profile`"));
    if located || related || on_flag {
        Ok(())
    } else {
        Err(format!("the error does not name {file} and a line: {msg}"))
    }
}

fn set(field: &str, file: &str) -> Vec<String> {
    vec![format!("{field}=\"{file}\"")]
}

fn roughness_seed() -> Vec<u8> {
    let mut s = String::from("wavelength_m,rail_db,wheel_db\n# 1/3-octave bands, dB re 1 um\n");
    for k in -25..=10 {
        let lambda = 10f64.powf(k as f64 / 10.0);
        let _ = std::fmt::Write::write_fmt(
            &mut s,
            format_args!(
                "{lambda:.5},{:.1},{:.1}\n",
                10.0 * lambda.log10(),
                5.0 * lambda.log10()
            ),
        );
    }
    s.into_bytes()
}

fn filter_seed() -> Vec<u8> {
    let mut s = String::from("wavelength_m,filter_db\n");
    for k in -25..=10 {
        let lambda = 10f64.powf(k as f64 / 10.0);
        let _ = std::fmt::Write::write_fmt(
            &mut s,
            format_args!("{lambda:.5},{:.1}\n", (-2.0 / lambda).max(-40.0)),
        );
    }
    s.into_bytes()
}

fn outline_corners() -> Vec<[f64; 2]> {
    rnpipe_radiation::rail_section::chn60_outline(1.0)
}

fn outline_csv_seed() -> Vec<u8> {
    let mut s = String::from("y_m,z_m\n");
    for p in outline_corners() {
        s += &format!("{},{}\n", p[0], p[1]);
    }
    s.into_bytes()
}

fn outline_msh_seed() -> Vec<u8> {
    let p = outline_corners();
    let n = p.len();
    let mut s = String::from("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
    s += &format!("$Nodes\n1 {n} 1 {n}\n1 1 0 {n}\n");
    for k in 1..=n {
        s += &format!("{k}\n");
    }
    for q in &p {
        s += &format!("{} {} 0\n", q[0], q[1]);
    }
    s += &format!("$EndNodes\n$Elements\n1 {n} 1 {n}\n1 1 1 {n}\n");
    for k in 1..=n {
        s += &format!("{k} {k} {}\n", k % n + 1);
    }
    s += "$EndElements\n";
    s.into_bytes()
}

fn wheel_msh_seed() -> Vec<u8> {
    include_bytes!("fuzz/seeds/wheel.msh").to_vec()
}

fn check_config(b: &[u8]) -> Result<(), String> {
    load_with(b, "pipeline.toml", b"", &[])
}

/// The configuration with a `--set` built from the mutated bytes' first line.
fn check_set(b: &[u8]) -> Result<(), String> {
    let line = String::from_utf8_lossy(b.split(|&c| c == b'\n').next().unwrap_or(b""));
    load_with(
        PIPELINE.as_bytes(),
        "pipeline.toml",
        b"",
        &[line.into_owned()],
    )
}

fn check_roughness(b: &[u8]) -> Result<(), String> {
    load_with(
        PIPELINE.as_bytes(),
        "r.csv",
        b,
        &set("roughness.table", "r.csv"),
    )
}

fn check_filter(b: &[u8]) -> Result<(), String> {
    load_with(
        PIPELINE.as_bytes(),
        "f.csv",
        b,
        &set("roughness.contact_filter", "f.csv"),
    )
}

fn check_outline_csv(b: &[u8]) -> Result<(), String> {
    load_with(
        PIPELINE.as_bytes(),
        "rail.csv",
        b,
        &set("radiation.rail_outline", "rail.csv"),
    )
}

fn check_outline_msh(b: &[u8]) -> Result<(), String> {
    load_with(
        PIPELINE.as_bytes(),
        "rail.msh",
        b,
        &set("radiation.rail_outline", "rail.msh"),
    )
}

fn check_wheel_msh(b: &[u8]) -> Result<(), String> {
    load_with(
        PIPELINE.as_bytes(),
        "wheel.msh",
        b,
        &set("wheelset.mesh", "wheel.msh"),
    )
}

// ---- The store's readers ----

use rnpipe::store::{Meta, Payload, Store, StoreError};

fn sample() -> (Meta, Payload) {
    let mut p = Payload::new();
    let f: Vec<f64> = (0..64).map(|i| i as f64).collect();
    p.push_f64("frequency_hz", &["frequency"], &[64], "Hz", &f);
    p.push_c128(
        "q",
        &["frequency"],
        &[64],
        "m/N",
        &vec![num_complex::Complex64::new(1.0, -0.5); 64],
    );
    p.push_bincode("extra", &(7u32, "x".to_string()));
    let meta = Meta {
        stage: "t".into(),
        node: "t@1".into(),
        key: "ab".repeat(32),
        params: serde_json::json!({"a": 1.5}),
        inputs: Default::default(),
        code_version: "1+0".into(),
        format_version: rnpipe::store::FORMAT_VERSION,
        rnpipe_version: "0".into(),
        created_unix: 0,
        wall_seconds: 0.0,
        payload_blake3: p.hash(),
        warnings: vec![],
    };
    (meta, p)
}

fn artifact_seed() -> Vec<u8> {
    let (m, p) = sample();
    rnpipe::store::mcap_format::encode(&m, &p).unwrap()
}

/// Accepted only if the content is the original; otherwise "corrupt".
fn intact_or_corrupt(r: Result<rnpipe::store::Artifact, StoreError>) -> Result<(), String> {
    let (m, p) = sample();
    match r {
        Ok(a) if a.meta == m && a.payload == p => Ok(()),
        Ok(_) => Err("changed content was accepted".into()),
        Err(StoreError::Corrupt { .. }) => Ok(()),
        Err(e) => Err(format!("not reported as corrupt: {e}")),
    }
}

/// The artifact file with a sidecar recomputed to match (corruption behind a matching `.b3`).
fn check_artifact(b: &[u8]) -> Result<(), String> {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let key = sample().0.key;
    let path = store.object_path(&key);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, b).unwrap();
    let mut b3 = path.clone().into_os_string();
    b3.push(".b3");
    std::fs::write(&b3, blake3::hash(b).to_hex().as_bytes()).unwrap();
    intact_or_corrupt(store.read(&key))?;
    // With the original sidecar the mutated file is refused before it is parsed.
    std::fs::write(&b3, blake3::hash(&artifact_seed()).to_hex().as_bytes()).unwrap();
    if b != artifact_seed().as_slice() && store.read(&key).is_ok() {
        return Err("a file not matching its sidecar was read".into());
    }
    Ok(())
}

/// The remote import path: only intact bytes are written.
fn check_import(b: &[u8]) -> Result<(), String> {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let key = sample().0.key;
    match store.import(&key, b) {
        Ok(_) => intact_or_corrupt(store.read(&key)),
        Err(StoreError::Corrupt { .. }) if !store.exists(&key) => Ok(()),
        Err(StoreError::Corrupt { .. }) => Err("a refused import left a file".into()),
        Err(e) => Err(format!("not reported as corrupt: {e}")),
    }
}

const TARGETS: [Target; 9] = [
    Target {
        name: "config",
        ext: "toml",
        seed: || PIPELINE.as_bytes().to_vec(),
        check: check_config,
    },
    Target {
        name: "set",
        ext: "txt",
        seed: || b"study.speeds_kmh=[350.0]".to_vec(),
        check: check_set,
    },
    Target {
        name: "roughness",
        ext: "csv",
        seed: roughness_seed,
        check: check_roughness,
    },
    Target {
        name: "contact_filter",
        ext: "csv",
        seed: filter_seed,
        check: check_filter,
    },
    Target {
        name: "rail_outline_csv",
        ext: "csv",
        seed: outline_csv_seed,
        check: check_outline_csv,
    },
    Target {
        name: "rail_outline_msh",
        ext: "msh",
        seed: outline_msh_seed,
        check: check_outline_msh,
    },
    Target {
        name: "wheel_msh",
        ext: "msh",
        seed: wheel_msh_seed,
        check: check_wheel_msh,
    },
    Target {
        name: "artifact",
        ext: "mcap",
        seed: artifact_seed,
        check: check_artifact,
    },
    Target {
        name: "import",
        ext: "mcap",
        seed: artifact_seed,
        check: check_import,
    },
];

fn target(name: &str) -> &'static Target {
    TARGETS.iter().find(|t| t.name == name).unwrap()
}

#[test]
fn fuzz_config() {
    fuzz(target("config"));
}

#[test]
fn fuzz_set() {
    fuzz(target("set"));
}

#[test]
fn fuzz_roughness_csv() {
    fuzz(target("roughness"));
}

#[test]
fn fuzz_contact_filter_csv() {
    fuzz(target("contact_filter"));
}

#[test]
fn fuzz_rail_outline_csv() {
    fuzz(target("rail_outline_csv"));
}

#[test]
fn fuzz_rail_outline_msh() {
    fuzz(target("rail_outline_msh"));
}

#[test]
fn fuzz_wheelset_msh() {
    fuzz(target("wheel_msh"));
}

#[test]
fn fuzz_artifact_reader() {
    fuzz(target("artifact"));
}

#[test]
fn fuzz_remote_import() {
    fuzz(target("import"));
}

/// Every input kept by `scripts/fuzz` (`<target>-<hash>.<ext>`) passes its target's check.
#[test]
fn kept_regressions_stay_fixed() {
    let Ok(entries) = std::fs::read_dir(regressions_dir()) else {
        return;
    };
    for e in entries {
        let path = e.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let Some((prefix, _)) = name.rsplit_once('-') else {
            continue;
        };
        let Some(t) = TARGETS.iter().find(|t| t.name == prefix) else {
            continue;
        };
        let input = std::fs::read(&path).unwrap();
        guarded(t.check, &input).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

/// The node keys of the smoke study with `file` written as `name` beside the configuration.
fn keys_with(config: &[u8], name: &str, file: &[u8], sets: &[String]) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("pipeline.toml"), config).unwrap();
    if name != "pipeline.toml" {
        std::fs::write(dir.path().join(name), file).unwrap();
    }
    let cfg = dir.path().join("pipeline.toml");
    let study = rnpipe::study::load(Some(&cfg), Some("smoke"), sets)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let graph = rnpipe::study::graph(&study).unwrap_or_else(|e| panic!("{name}: {e}"));
    graph
        .nodes()
        .iter()
        .map(|n| format!("{} {}", n.id, graph.key(&n.id).unwrap()))
        .collect()
}

/// Every file a user can hand in (the configuration, the roughness and contact-filter tables,
/// the rail outline as CSV and as Gmsh, the wheelset mesh), generated from the fuzz targets'
/// seeds: saved with a UTF-8 byte-order mark, with CRLF line ends, or both, it reads as the
/// same file (the study's keys are equal); so 6 files × 3 variants.
#[test]
fn every_file_input_reads_the_same_with_a_bom_and_crlf() {
    let inputs: [(&str, &str, Vec<String>); 6] = [
        ("config", "pipeline.toml", vec![]),
        ("roughness", "r.csv", set("roughness.table", "r.csv")),
        (
            "contact_filter",
            "f.csv",
            set("roughness.contact_filter", "f.csv"),
        ),
        (
            "rail_outline_csv",
            "rail.csv",
            set("radiation.rail_outline", "rail.csv"),
        ),
        (
            "rail_outline_msh",
            "rail.msh",
            set("radiation.rail_outline", "rail.msh"),
        ),
        ("wheel_msh", "wheel.msh", set("wheelset.mesh", "wheel.msh")),
    ];
    let mut cases = 0;
    for (target_name, file, sets) in &inputs {
        let seed = (target(target_name).seed)();
        let text = String::from_utf8(seed).unwrap();
        assert!(
            !text.contains('\r'),
            "{target_name}: the seed has LF line ends"
        );
        let crlf = text.replace('\n', "\r\n");
        let run = |body: &str| {
            let config = if *file == "pipeline.toml" {
                body
            } else {
                PIPELINE
            };
            keys_with(config.as_bytes(), file, body.as_bytes(), sets)
        };
        let plain = run(&text);
        for (variant, body) in [
            ("BOM", format!("\u{feff}{text}")),
            ("CRLF", crlf.clone()),
            ("BOM and CRLF", format!("\u{feff}{crlf}")),
        ] {
            assert_eq!(run(&body), plain, "{target_name} with a {variant}");
            cases += 1;
        }
    }
    assert_eq!(cases, 18);
}
