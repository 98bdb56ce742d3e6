//! What a Rust source file refers to, read from its syntax tree (`syn`), not from its text.
//!
//! Every `use` is expanded to full paths (groups, renames, globs, `self`, `super`, `crate`, and
//! a first segment that is one of the file's own `mod` declarations), and every other path in
//! the code (expressions, types, patterns, trait bounds, and the arguments of macros that parse
//! as expressions) is resolved through those imports. Items under `#[cfg(test)]` are left out:
//! the rules are about library code.

use std::collections::BTreeSet;
use syn::punctuated::Punctuated;
use syn::visit::{self, Visit};
use syn::{Attribute, Expr, Item, Token, UseTree};

/// One reference: the resolved path and the line it is on. A glob import `use a::b::*` is the
/// path `a::b::*`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Reference {
    /// Full path, first segment a crate (`crate`, `std`, `rnpipe_track`, ...).
    pub path: Vec<String>,
    /// 1-based line.
    pub line: usize,
}

impl Reference {
    /// `a::b::c`.
    pub fn display(&self) -> String {
        self.path.join("::")
    }

    /// Whether the path is `prefix` or below it.
    pub fn starts_with(&self, prefix: &[&str]) -> bool {
        self.path.len() >= prefix.len() && self.path.iter().zip(prefix).all(|(a, b)| a == b)
    }
}

/// What a file refers to.
#[derive(Debug, Default)]
pub struct FileRefs {
    /// Every path, resolved.
    pub paths: Vec<Reference>,
    /// Every macro invoked, by its last segment (`println`, `format`).
    pub macros: Vec<Reference>,
}

/// The references of `source`, a file whose module is `module` (`["study", "noise", "nodes"]`;
/// empty for a crate root).
pub fn scan(source: &str, module: &[String]) -> Result<FileRefs, syn::Error> {
    let file = syn::parse_file(source)?;
    let mut scanner = Scanner {
        module: module.to_vec(),
        children: BTreeSet::new(),
        aliases: vec![],
        out: FileRefs::default(),
    };
    scanner.scan_items(&file.items);
    Ok(scanner.out)
}

struct Scanner {
    module: Vec<String>,
    /// The module's `mod` declarations (a `use` may start with one of them).
    children: BTreeSet<String>,
    /// Local name -> full path, from the module's `use` items.
    aliases: Vec<(String, Vec<String>)>,
    out: FileRefs,
}

fn is_test_only(attrs: &[Attribute]) -> bool {
    attrs.iter().any(|a| {
        a.path().is_ident("cfg")
            && a.parse_args::<syn::Meta>()
                .is_ok_and(|m| m.path().is_ident("test"))
    })
}

fn item_attrs(item: &Item) -> &[Attribute] {
    match item {
        Item::Const(i) => &i.attrs,
        Item::Enum(i) => &i.attrs,
        Item::Fn(i) => &i.attrs,
        Item::Impl(i) => &i.attrs,
        Item::Mod(i) => &i.attrs,
        Item::Static(i) => &i.attrs,
        Item::Struct(i) => &i.attrs,
        Item::Trait(i) => &i.attrs,
        Item::Type(i) => &i.attrs,
        Item::Use(i) => &i.attrs,
        Item::Macro(i) => &i.attrs,
        _ => &[],
    }
}

fn line_of(span: proc_macro2::Span) -> usize {
    span.start().line
}

impl Scanner {
    /// A module's items: its `mod` names and `use`s first (they name what the paths mean), then
    /// the code.
    fn scan_items(&mut self, items: &[Item]) {
        let live: Vec<&Item> = items
            .iter()
            .filter(|i| !is_test_only(item_attrs(i)))
            .collect();
        for item in &live {
            if let Item::Mod(m) = item {
                self.children.insert(m.ident.to_string());
            }
        }
        for item in &live {
            if let Item::Use(u) = item {
                self.add_use(&u.tree, vec![], line_of(u.use_token.span));
            }
        }
        for item in live {
            match item {
                Item::Use(_) => {}
                Item::Mod(m) => {
                    if let Some((_, inner)) = &m.content {
                        let saved = (
                            self.module.clone(),
                            std::mem::take(&mut self.children),
                            std::mem::take(&mut self.aliases),
                        );
                        self.module.push(m.ident.to_string());
                        self.scan_items(inner);
                        (self.module, self.children, self.aliases) = saved;
                    }
                }
                other => self.visit_item(other),
            }
        }
    }

    /// Expand a `use` tree under `prefix`, recording the references and the names it binds.
    fn add_use(&mut self, tree: &UseTree, prefix: Vec<String>, line: usize) {
        let with = |seg: String| {
            let mut p = prefix.clone();
            p.push(seg);
            p
        };
        match tree {
            UseTree::Path(p) => self.add_use(&p.tree, with(p.ident.to_string()), line),
            UseTree::Name(n) => {
                let name = n.ident.to_string();
                let (bound, path) = if name == "self" {
                    (prefix.last().cloned().unwrap_or_default(), prefix.clone())
                } else {
                    (name.clone(), with(name))
                };
                self.bind(bound, path, line);
            }
            UseTree::Rename(r) => {
                let path = if r.ident == "self" {
                    prefix.clone()
                } else {
                    with(r.ident.to_string())
                };
                self.bind(r.rename.to_string(), path, line);
            }
            UseTree::Glob(_) => {
                if let Some(mut path) = self.resolve_use(&prefix) {
                    path.push("*".into());
                    self.out.paths.push(Reference { path, line });
                }
            }
            UseTree::Group(g) => {
                for t in &g.items {
                    self.add_use(t, prefix.clone(), line);
                }
            }
        }
    }

    fn bind(&mut self, name: String, path: Vec<String>, line: usize) {
        if let Some(full) = self.resolve_use(&path) {
            self.out.paths.push(Reference {
                path: full.clone(),
                line,
            });
            self.aliases.push((name, full));
        }
    }

    /// A `use` path made absolute: `crate`, `self`, `super` and the module's own children
    /// resolved; anything else names a crate.
    fn resolve_use(&self, path: &[String]) -> Option<Vec<String>> {
        let first = path.first()?;
        Some(match first.as_str() {
            "crate" => path.to_vec(),
            "self" | "super" => self.relative(path)?,
            name if self.children.contains(name) => {
                let mut p = vec!["crate".to_string()];
                p.extend(self.module.iter().cloned());
                p.extend(path.iter().cloned());
                p
            }
            _ => path.to_vec(),
        })
    }

    /// `self::…` and `super::…` from this module.
    fn relative(&self, path: &[String]) -> Option<Vec<String>> {
        let mut base = self.module.clone();
        let mut rest = path;
        while let Some(first) = rest.first() {
            match first.as_str() {
                "self" => {}
                "super" => {
                    base.pop()?;
                }
                _ => break,
            }
            rest = &rest[1..];
        }
        let mut p = vec!["crate".to_string()];
        p.extend(base);
        p.extend(rest.iter().cloned());
        Some(p)
    }

    /// A path in the code: through the imports when its first segment is an imported name,
    /// made absolute when it starts with `crate`, `self` or `super`, as written when it starts
    /// with a crate's name; a local name (a variable, a type of this module) is not recorded.
    fn resolve_code(&self, path: &[String], leading_colon: bool) -> Option<Vec<String>> {
        let first = path.first()?;
        if leading_colon {
            return Some(path.to_vec());
        }
        match first.as_str() {
            "crate" => return Some(path.to_vec()),
            "self" | "super" => return self.relative(path),
            "Self" => return None,
            _ => {}
        }
        if let Some((_, full)) = self.aliases.iter().rev().find(|(n, _)| n == first) {
            let mut p = full.clone();
            p.extend(path[1..].iter().cloned());
            return Some(p);
        }
        if self.children.contains(first) {
            let mut p = vec!["crate".to_string()];
            p.extend(self.module.iter().cloned());
            p.extend(path.iter().cloned());
            return Some(p);
        }
        (path.len() > 1 && (first == "std" || first == "core" || first.starts_with("rnpipe")))
            .then(|| path.to_vec())
    }
}

impl<'ast> Visit<'ast> for Scanner {
    fn visit_item(&mut self, item: &'ast Item) {
        if is_test_only(item_attrs(item)) {
            return;
        }
        match item {
            Item::Use(u) => self.add_use(&u.tree, vec![], line_of(u.use_token.span)),
            Item::Mod(m) => self.scan_items(&m.content.as_ref().map_or(vec![], |c| c.1.clone())),
            _ => visit::visit_item(self, item),
        }
    }

    fn visit_impl_item_fn(&mut self, f: &'ast syn::ImplItemFn) {
        if !is_test_only(&f.attrs) {
            visit::visit_impl_item_fn(self, f);
        }
    }

    /// `pub(super)` names no dependency.
    fn visit_visibility(&mut self, _: &'ast syn::Visibility) {}

    fn visit_path(&mut self, p: &'ast syn::Path) {
        let segs: Vec<String> = p.segments.iter().map(|s| s.ident.to_string()).collect();
        if let Some(path) = self.resolve_code(&segs, p.leading_colon.is_some()) {
            let line = p.segments.first().map_or(0, |s| line_of(s.ident.span()));
            self.out.paths.push(Reference { path, line });
        }
        visit::visit_path(self, p);
    }

    fn visit_macro(&mut self, m: &'ast syn::Macro) {
        if let Some(last) = m.path.segments.last() {
            self.out.macros.push(Reference {
                path: vec![last.ident.to_string()],
                line: line_of(last.ident.span()),
            });
        }
        visit::visit_macro(self, m);
        // Paths in the arguments of expression-like macros (`format!("{}", fs::read(p)?)`).
        if let Ok(args) = m.parse_body_with(Punctuated::<Expr, Token![,]>::parse_terminated) {
            for a in &args {
                self.visit_expr(a);
            }
        }
    }
}
