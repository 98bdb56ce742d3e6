//! The layering invariants, checked on the source tree:
//!
//! 1. the physics crates under `stages/` do no I/O: no file system, network, environment,
//!    process or console in their library code (their tests may print);
//! 2. they do not depend on the application crate (`rnpipe`), only on each other and on
//!    libraries;
//! 3. the store, the runner and the configuration layer know nothing of railways: no stage crate
//!    and no `study` or `cli` module in `src/store`, `src/runner`, `src/config`;
//! 4. every stage has one home in the glue, `src/study/<stage>/` with its `config.rs`,
//!    `nodes.rs`, `export.rs` and `figures.rs`, and no other folder there.

use std::fs;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The file's code before its `#[cfg(test)]` module, without comment lines.
fn library_code(path: &Path) -> Vec<(usize, String)> {
    let text = fs::read_to_string(path).unwrap();
    text.lines()
        .enumerate()
        .take_while(|(_, l)| l.trim() != "#[cfg(test)]")
        .filter(|(_, l)| !l.trim_start().starts_with("//"))
        .map(|(i, l)| (i + 1, l.to_string()))
        .collect()
}

fn stage_crates() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir(root().join("stages"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("Cargo.toml").exists())
        .collect();
    v.sort();
    assert!(v.len() >= 6, "{v:?}");
    v
}

fn violations(dirs: &[PathBuf], forbidden: &[&str]) -> Vec<String> {
    let mut files = vec![];
    for d in dirs {
        rust_files(d, &mut files);
    }
    assert!(!files.is_empty());
    let mut out = vec![];
    for f in files {
        for (n, line) in library_code(&f) {
            for pat in forbidden {
                if line.contains(pat) {
                    out.push(format!("{}:{n}: `{pat}` in {}", f.display(), line.trim()));
                }
            }
        }
    }
    out
}

#[test]
fn stage_crates_do_no_io() {
    let dirs: Vec<PathBuf> = stage_crates().iter().map(|c| c.join("src")).collect();
    let io = [
        "std::fs",
        "fs::",
        "File::",
        "std::net",
        "std::env",
        "std::process",
        "println!",
        "eprintln!",
        "print!(",
        "std::io::stdin",
        "std::io::stdout",
    ];
    let v = violations(&dirs, &io);
    assert!(v.is_empty(), "I/O in a physics crate:\n{}", v.join("\n"));
}

#[test]
fn stage_crates_do_not_depend_on_the_application() {
    for c in stage_crates() {
        let manifest = fs::read_to_string(c.join("Cargo.toml")).unwrap();
        for line in manifest.lines() {
            let dep = line.split('=').next().unwrap_or("").trim();
            assert!(
                dep != "rnpipe" && !line.contains("path = \"../..\""),
                "{}: {line}",
                c.display()
            );
        }
    }
}

#[test]
fn store_runner_and_config_know_nothing_of_railways() {
    let dirs: Vec<PathBuf> = ["src/store", "src/runner", "src/config"]
        .iter()
        .map(|d| root().join(d))
        .collect();
    let stages: Vec<String> = stage_crates()
        .iter()
        .map(|c| {
            let name = c.file_name().unwrap().to_str().unwrap();
            format!("rnpipe_{name}")
        })
        .collect();
    let mut forbidden: Vec<&str> = stages.iter().map(|s| s.as_str()).collect();
    forbidden.extend(["crate::study", "crate::cli"]);
    let v = violations(&dirs, &forbidden);
    assert!(
        v.is_empty(),
        "domain code in the generic layer:\n{}",
        v.join("\n")
    );
}

#[test]
fn every_stage_has_one_home_in_the_study() {
    let stages = [
        "wheelset",
        "track",
        "interaction",
        "wheel_radiation",
        "track_radiation",
        "noise",
    ];
    let study = root().join("src/study");
    let mut folders: Vec<String> = fs::read_dir(&study)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    folders.sort();
    let mut want: Vec<String> = stages.iter().map(|s| s.to_string()).collect();
    want.sort();
    assert_eq!(folders, want, "folders of src/study");
    for s in stages {
        for f in ["mod.rs", "config.rs", "nodes.rs", "export.rs", "figures.rs"] {
            let path = study.join(s).join(f);
            assert!(path.is_file(), "{} is missing", path.display());
        }
    }
}
