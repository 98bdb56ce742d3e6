//! The layering rules of `docs/architecture.md`, checked on the parsed sources (`syn`) and on
//! `cargo metadata`, each with a fixture that breaks it and must fail:
//!
//! 1. the physics crates under `stages/` do no I/O: no file system, network, environment,
//!    process or console in their library code;
//! 2. they depend on no application crate, and on each other only downwards, in the order of
//!    [`CRATE_ORDER`];
//!    The binding crates ([`BINDINGS`], the Python package's native module) sit above the
//!    application crate: nothing depends on them;
//! 3. the store, the runner and the configuration layer know nothing of railways: no stage crate,
//!    no `study` and no `cli`;
//! 4. the layers of the application crate point down: `cli` → `study` → `runner` → `store` /
//!    `config` (the store below the runner);
//! 5. no cycles between the modules (files) of the application crate;
//! 6. every folder of `src/study` is a stage registered in `rnpipe::study::STAGES`, and every
//!    entry has its folder with the five files.
//!
//! `cargo test --test architecture -- --nocapture import_graph` prints the graph of
//! `src/study`.

#[path = "architecture/imports.rs"]
mod imports;

use imports::{scan, Reference};
use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A module of a crate: its path below the crate root and its source.
struct Module {
    path: Vec<String>,
    file: PathBuf,
    source: String,
}

impl Module {
    fn name(&self) -> String {
        if self.path.is_empty() {
            "crate".into()
        } else {
            self.path.join("::")
        }
    }
}

/// The modules of the crate whose root is `src/lib.rs` under `src` (binary roots left out).
fn modules(src: &Path) -> Vec<Module> {
    let mut files = vec![];
    rust_files(src, &mut files);
    files.sort();
    files
        .into_iter()
        .filter(|f| {
            f.file_name().is_some_and(|n| n != "main.rs") && !f.starts_with(src.join("bin"))
        })
        .map(|file| {
            let rel = file.strip_prefix(src).unwrap().with_extension("");
            let mut path: Vec<String> = rel
                .iter()
                .map(|s| s.to_string_lossy().into_owned())
                .collect();
            if matches!(path.last().map(String::as_str), Some("mod" | "lib")) {
                path.pop();
            }
            let source = fs::read_to_string(&file).unwrap();
            Module { path, file, source }
        })
        .collect()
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

/// Each module's references.
fn references(modules: &[Module]) -> Vec<(usize, Vec<Reference>, Vec<Reference>)> {
    modules
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let r =
                scan(&m.source, &m.path).unwrap_or_else(|e| panic!("{}: {e}", m.file.display()));
            (i, r.paths, r.macros)
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Rule 1: no I/O in the physics crates.

/// Paths that reach outside the process's memory.
const IO_PATHS: &[&[&str]] = &[
    &["std", "fs"],
    &["std", "net"],
    &["std", "env"],
    &["std", "process"],
    &["std", "io", "stdin"],
    &["std", "io", "stdout"],
    &["std", "io", "stderr"],
    &["std", "os"],
];
/// Macros that write to the console.
const IO_MACROS: &[&str] = &["println", "print", "eprintln", "eprint", "dbg"];

/// The I/O in one file's library code.
fn io_in(source: &str, module: &[String], file: &str) -> Vec<String> {
    let refs = scan(source, module).unwrap_or_else(|e| panic!("{file}: {e}"));
    let mut out: Vec<String> = refs
        .paths
        .iter()
        .filter(|r| IO_PATHS.iter().any(|p| r.starts_with(p)))
        .map(|r| format!("{file}:{}: {}", r.line, r.display()))
        .collect();
    out.extend(
        refs.macros
            .iter()
            .filter(|m| IO_MACROS.contains(&m.path[0].as_str()))
            .map(|m| format!("{file}:{}: {}!", m.line, m.path[0])),
    );
    out.sort();
    out.dedup();
    out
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

#[test]
fn stage_crates_do_no_io() {
    let mut found = vec![];
    for c in stage_crates() {
        for m in modules(&c.join("src")) {
            found.extend(io_in(&m.source, &m.path, &m.file.display().to_string()));
        }
    }
    assert!(
        found.is_empty(),
        "I/O in a physics crate:\n{}",
        found.join("\n")
    );
}

#[test]
fn io_is_found_however_it_is_written() {
    let cases = [
        "use std::{env, fs}; pub fn f() { let _ = fs::read(\"a\"); }",
        "use std::io; pub fn f() { let _ = io::stdout(); }",
        "pub fn f() -> String { format!(\"{:?}\", std::env::var(\"X\")) }",
        "use std::fs::File as F; pub fn f() { let _ = F::open(\"a\"); }",
        "pub fn f(x: f64) { println!(\"{x}\"); }",
        "pub fn f() { use std::process; process::exit(1); }",
        "pub struct S; impl S { pub fn f(&self) { eprintln!(\"x\"); } }",
    ];
    for src in cases {
        assert!(!io_in(src, &[], "fixture").is_empty(), "not found: {src}");
    }
    let clean = "use std::fmt::Write; pub fn f() -> String { let mut s = String::new(); \
                 let _ = write!(s, \"x\"); s }\n#[cfg(test)] mod tests { fn g() { println!(); } }";
    assert_eq!(io_in(clean, &[], "fixture"), Vec::<String>::new());
}

// ---------------------------------------------------------------------------------------------
// Rule 2: the physics crates' dependencies.

/// The physics crates from the bottom up: each may depend on those before it.
const CRATE_ORDER: &[&str] = &[
    "rnpipe-numerics",
    "rnpipe-wheelset",
    "rnpipe-track",
    "rnpipe-interaction",
    "rnpipe-radiation",
    "rnpipe-noise",
];

/// `(package, [dependencies])` of the workspace (every kind: normal, dev, build).
fn workspace_dependencies() -> Vec<(String, Vec<String>)> {
    let out = std::process::Command::new(env!("CARGO"))
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(root())
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    v["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let deps = p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                .map(|d| d["name"].as_str().unwrap().to_string())
                .collect();
            (p["name"].as_str().unwrap().to_string(), deps)
        })
        .collect()
}

/// The dependencies that break rule 2.
fn upward_dependencies(packages: &[(String, Vec<String>)]) -> Vec<String> {
    let rank = |n: &str| CRATE_ORDER.iter().position(|c| *c == n);
    let mut out = vec![];
    for (name, deps) in packages {
        let Some(own) = rank(name) else { continue };
        for d in deps {
            match rank(d) {
                Some(r) if r < own => {}
                Some(_) => out.push(format!("{name} depends on {d}, not below it")),
                None if d == "rnpipe" || d.starts_with("rnpipe") => {
                    out.push(format!("{name} depends on the application crate {d}"))
                }
                None => {}
            }
        }
    }
    out
}

#[test]
fn stage_crates_depend_only_downwards() {
    let packages = workspace_dependencies();
    for c in CRATE_ORDER {
        assert!(
            packages.iter().any(|(n, _)| n == c),
            "{c} is not in the workspace"
        );
    }
    for (n, _) in &packages {
        assert!(
            n == "rnpipe" || CRATE_ORDER.contains(&n.as_str()) || BINDINGS.contains(&n.as_str()),
            "{n}: a new crate needs its place in CRATE_ORDER (or BINDINGS)"
        );
    }
    let v = upward_dependencies(&packages);
    assert!(v.is_empty(), "{}", v.join("\n"));
    let on_bindings = dependencies_on_bindings(&packages);
    assert!(on_bindings.is_empty(), "{}", on_bindings.join("\n"));
}

/// The crates above the application crate: its bindings to other languages (the Python
/// package's native module). They depend on `rnpipe`; nothing in the workspace depends on them.
const BINDINGS: &[&str] = &["rnpipe-python"];

/// The dependencies on a binding crate.
fn dependencies_on_bindings(packages: &[(String, Vec<String>)]) -> Vec<String> {
    packages
        .iter()
        .flat_map(|(n, deps)| {
            deps.iter()
                .filter(|d| BINDINGS.contains(&d.as_str()))
                .map(move |d| format!("{n} depends on the binding crate {d}"))
        })
        .collect()
}

#[test]
fn a_dependency_on_a_binding_is_found() {
    let own = |n: &str, d: &[&str]| (n.to_string(), d.iter().map(|s| s.to_string()).collect());
    assert!(dependencies_on_bindings(&[own("rnpipe-python", &["rnpipe"])]).is_empty());
    assert_eq!(
        dependencies_on_bindings(&[own("rnpipe", &["rnpipe-python"])]).len(),
        1
    );
}

#[test]
fn an_upward_dependency_is_found() {
    let own = |n: &str, d: &[&str]| (n.to_string(), d.iter().map(|s| s.to_string()).collect());
    assert_eq!(
        upward_dependencies(&[own("rnpipe-noise", &["rnpipe-track", "rayon"])]).len(),
        0
    );
    assert_eq!(
        upward_dependencies(&[own("rnpipe-track", &["rnpipe-noise"])]).len(),
        1
    );
    assert_eq!(
        upward_dependencies(&[own("rnpipe-numerics", &["rnpipe"])]).len(),
        1
    );
    assert_eq!(
        upward_dependencies(&[own("rnpipe-track", &["rnpipe-track"])]).len(),
        1
    );
}

// ---------------------------------------------------------------------------------------------
// Rules 3 and 4: the application crate's layers.

/// Layers of the application crate, from the top: a module may refer to its own layer and to
/// those below it. `store` and `config` share the bottom.
const LAYERS: &[&[&str]] = &[&["cli"], &["study"], &["runner"], &["store", "config"]];

/// The top-level module of `crate::a::…` (`a`), if any.
fn top(path: &[String]) -> Option<&str> {
    (path.first().map(String::as_str) == Some("crate"))
        .then(|| path.get(1).map(String::as_str))
        .flatten()
}

/// The references that break rules 3 and 4, from a module at `module`.
fn layer_violations(module: &[String], refs: &[Reference]) -> Vec<String> {
    let layer = |m: &str| LAYERS.iter().position(|l| l.contains(&m));
    let Some(own) = module.first().and_then(|m| layer(m)) else {
        return vec![];
    };
    let generic = own >= 2;
    let mut out = vec![];
    for r in refs {
        if generic && r.path[0].starts_with("rnpipe_") {
            out.push(format!("{}: {} (a stage crate)", r.line, r.display()));
        }
        if let Some(t) = top(&r.path).and_then(|t| layer(t).map(|l| (t, l))) {
            if t.1 < own {
                out.push(format!("{}: {} (a layer above)", r.line, r.display()));
            }
        }
    }
    out
}

#[test]
fn the_layers_point_down() {
    let src = root().join("src");
    let ms = modules(&src);
    let mut found = vec![];
    for (i, paths, _) in references(&ms) {
        for v in layer_violations(&ms[i].path, &paths) {
            found.push(format!("{}:{v}", ms[i].file.display()));
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

#[test]
fn a_reference_up_the_layers_is_found() {
    let at = |m: &[&str], src: &str| {
        let module: Vec<String> = m.iter().map(|s| s.to_string()).collect();
        layer_violations(&module, &scan(src, &module).unwrap().paths)
    };
    assert_eq!(at(&["store"], "use crate::runner::Graph;").len(), 1);
    assert_eq!(
        at(
            &["store", "gc"],
            "fn f() { let _ = super::super::runner::Graph::new(); }"
        )
        .len(),
        1
    );
    assert_eq!(at(&["runner"], "use crate::study::LoadedStudy;").len(), 1);
    assert_eq!(at(&["config"], "fn f(_: rnpipe_track::Track) {}").len(), 1);
    assert_eq!(at(&["runner"], "use crate::store::Store;").len(), 0);
    assert_eq!(
        at(
            &["study", "noise"],
            "use crate::runner::Node; use crate::cli::Cli;"
        )
        .len(),
        1
    );
}

// ---------------------------------------------------------------------------------------------
// Rule 5: no cycles between modules.

/// The module graph: module -> the modules it refers to, the deepest module each path names.
/// Neither a `mod` declaration nor importing a module's name (`use crate::study::track;`) is a
/// reference to the module's items; a glob import (`use super::*`) is.
fn module_graph(ms: &[Module]) -> BTreeMap<String, BTreeSet<String>> {
    let known: BTreeSet<Vec<String>> = ms.iter().map(|m| m.path.clone()).collect();
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (i, paths, _) in references(ms) {
        let from = ms[i].name();
        let edges = g.entry(from.clone()).or_default();
        for r in paths.iter().filter(|r| r.path[0] == "crate") {
            let mut p = r.path[1..].to_vec();
            let glob = p.last().is_some_and(|s| s == "*");
            if glob {
                p.pop();
            } else if known.contains(&p) {
                continue;
            }
            while !known.contains(&p) {
                p.pop();
            }
            let to = if p.is_empty() {
                "crate".into()
            } else {
                p.join("::")
            };
            if to != from {
                edges.insert(to);
            }
        }
    }
    g
}

/// The strongly connected components with more than one module (Tarjan), each sorted.
fn cycles(g: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct T<'a> {
        g: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    impl<'a> T<'a> {
        fn visit(&mut self, v: &'a str) {
            let i = self.index.len();
            self.index.insert(v, i);
            self.low.insert(v, i);
            self.stack.push(v);
            self.on.insert(v);
            for w in self.g.get(v).into_iter().flatten() {
                let w = w.as_str();
                if !self.index.contains_key(w) {
                    self.visit(w);
                    let lw = self.low[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(lw);
                } else if self.on.contains(w) {
                    let iw = self.index[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(iw);
                }
            }
            if self.low[v] == self.index[v] {
                let mut c = vec![];
                while let Some(w) = self.stack.pop() {
                    self.on.remove(w);
                    c.push(w.to_string());
                    if w == v {
                        break;
                    }
                }
                if c.len() > 1 {
                    c.sort();
                    self.out.push(c);
                }
            }
        }
    }
    let mut t = T {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: vec![],
        on: BTreeSet::new(),
        out: vec![],
    };
    for v in g.keys() {
        if !t.index.contains_key(v.as_str()) {
            t.visit(v);
        }
    }
    t.out.sort();
    t.out
}

#[test]
fn no_cycles_between_modules() {
    let g = module_graph(&modules(&root().join("src")));
    let c = cycles(&g);
    let shown: Vec<String> = c.iter().map(|c| c.join(" <-> ")).collect();
    assert!(
        c.is_empty(),
        "cycles between modules:\n{}",
        shown.join("\n")
    );
}

#[test]
fn a_cycle_is_found() {
    let fixture = |files: &[(&str, &str)]| -> Vec<Module> {
        files
            .iter()
            .map(|(name, source)| Module {
                path: name
                    .split("::")
                    .filter(|s| !s.is_empty())
                    .map(String::from)
                    .collect(),
                file: PathBuf::from(name),
                source: source.to_string(),
            })
            .collect()
    };
    let ring = fixture(&[
        ("", "pub mod report; pub mod ranking; pub mod plots;"),
        ("report", "use super::plots::draw;"),
        ("plots", "pub fn draw() { crate::ranking::margin(); }"),
        ("ranking", "use crate::report::{fit as _};"),
    ]);
    assert_eq!(
        cycles(&module_graph(&ring)),
        vec![vec!["plots", "ranking", "report"]]
    );
    let parent_and_child = fixture(&[
        ("", "pub mod study;"),
        (
            "study",
            "mod noise; pub struct Loaded; pub fn graph() { noise::add(); }",
        ),
        ("study::noise", "use super::Loaded;"),
    ]);
    assert_eq!(cycles(&module_graph(&parent_and_child)).len(), 1);
    let chain = fixture(&[
        ("", "pub mod a; pub mod b;"),
        ("a", "use crate::b::X;"),
        ("b", "pub struct X;"),
    ]);
    assert!(cycles(&module_graph(&chain)).is_empty());
}

#[test]
fn import_graph() {
    let g = module_graph(&modules(&root().join("src")));
    for (from, to) in g.iter().filter(|(f, _)| f.starts_with("study")) {
        let to: Vec<&str> = to
            .iter()
            .filter(|t| t.starts_with("study"))
            .map(String::as_str)
            .collect();
        println!("{from} -> {}", to.join(", "));
    }
    assert!(g.contains_key("study"), "the study's modules were read");
}

// ---------------------------------------------------------------------------------------------
// Rule 6: the stage table.

/// The files of a stage's folder.
const STAGE_FILES: [&str; 5] = ["mod.rs", "config.rs", "nodes.rs", "export.rs", "figures.rs"];

/// What rule 6 finds wrong, given the folders of `src/study` and the names of the table.
fn registration_errors(study: &Path, folders: &[String], entries: &[&str]) -> Vec<String> {
    let mut out = vec![];
    for f in folders {
        if !entries.contains(&f.as_str()) {
            out.push(format!("src/study/{f}/ is not in rnpipe::study::STAGES"));
        }
    }
    for e in entries {
        if !folders.iter().any(|f| f == e) {
            out.push(format!(
                "the stage {e} of STAGES has no folder src/study/{e}/"
            ));
            continue;
        }
        for f in STAGE_FILES {
            if !study.join(e).join(f).is_file() {
                out.push(format!("src/study/{e}/{f} is missing"));
            }
        }
    }
    out
}

fn folders_of(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn every_stage_folder_is_registered_once() {
    let study = root().join("src/study");
    let names: Vec<&str> = rnpipe::study::STAGES.iter().map(|s| s.name).collect();
    let unique: BTreeSet<&str> = names.iter().copied().collect();
    assert_eq!(
        unique.len(),
        names.len(),
        "a stage is listed twice: {names:?}"
    );
    let v = registration_errors(&study, &folders_of(&study), &names);
    assert!(v.is_empty(), "{}", v.join("\n"));
}

#[test]
fn an_unregistered_stage_is_found() {
    let study = root().join("src/study");
    let mut folders = folders_of(&study);
    let names: Vec<&str> = rnpipe::study::STAGES.iter().map(|s| s.name).collect();
    folders.push("aeroacoustics".into());
    assert_eq!(registration_errors(&study, &folders, &names).len(), 1);
    let mut more = names.clone();
    more.push("ground_vibration");
    assert_eq!(
        registration_errors(&study, &folders_of(&study), &more).len(),
        1
    );
}
