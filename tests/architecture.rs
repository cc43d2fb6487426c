//! The harness's shape: folders in layers, each using only the layers below it, and no file
//! importing, through any chain of imports, a file that imports it back (no cycles), read from
//! the sources' `use crate::` / `crate::` / `super::` paths. Also the size rules of the
//! developers' guide: no harness source file over 500 lines, `main.rs` a dispatcher.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers of harness/src, lowest first: a module may use its own layer and those before it.
/// The same order as lib.rs describes.
const LAYERS: &[&[&str]] = &[
    &["testing"],
    &["plot"],
    &["scene"],
    &["kit"],
    &["gpu"],
    &["methods"],
    &["reference"],
    &["receivers"],
    &["generate"],
    &["studies"],
    &["layouts"],
    &["cli"],
];

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("harness/src")
}

/// Every .rs file under harness/src, as its module path (`receivers::camera`; `lib` for lib.rs).
fn modules() -> BTreeMap<String, PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(&src(), &mut files);
    files
        .into_iter()
        .map(|f| {
            let rel = f.strip_prefix(src()).unwrap().with_extension("");
            let mut parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if parts.last().is_some_and(|p| p == "mod") {
                parts.pop();
            }
            (parts.join("::"), f)
        })
        .collect()
}

/// The module a path names: the longest prefix of `segments` that is a file's module.
fn resolve(segments: &[String], known: &BTreeMap<String, PathBuf>) -> Option<String> {
    (1..=segments.len())
        .rev()
        .map(|n| segments[..n].join("::"))
        .find(|m| known.contains_key(m))
}

/// Reads a file's imports from its syntax tree: every `use` tree (groups, globs, renames, any
/// nesting, over any number of lines) and every path in code, anchored at `crate::`, `super::`
/// (repeated), `self::`, a child module's name, or a module a `use` brought in under a name.
struct Imports<'a> {
    /// This module's path (`receivers::camera`; empty for lib.rs).
    module: Vec<String>,
    known: &'a BTreeMap<String, PathBuf>,
    /// Names that `use` bound to modules (`use crate::gpu::scene as gpu_scene`).
    aliases: BTreeMap<String, Vec<String>>,
    out: BTreeSet<String>,
}

impl Imports<'_> {
    /// The absolute segments of a path written in this module, or None for another crate's.
    fn absolute(&self, segments: &[String]) -> Option<Vec<String>> {
        let first = segments.first()?;
        let mut base: Vec<String>;
        let mut rest = segments;
        match first.as_str() {
            "crate" => {
                base = Vec::new();
                rest = &segments[1..];
            }
            "self" => {
                base = self.module.clone();
                rest = &segments[1..];
            }
            "super" => {
                base = self.module.clone();
                while rest.first().is_some_and(|s| s == "super") {
                    base.pop();
                    rest = &rest[1..];
                }
            }
            name => {
                if let Some(module) = self.aliases.get(name) {
                    base = module.clone();
                    rest = &segments[1..];
                } else {
                    let mut child = self.module.clone();
                    child.push(name.to_string());
                    if !self.known.contains_key(&child.join("::")) {
                        return None;
                    }
                    base = self.module.clone();
                }
            }
        }
        base.extend(rest.iter().cloned());
        Some(base)
    }

    fn add(&mut self, segments: &[String]) -> Option<Vec<String>> {
        let absolute = self.absolute(segments)?;
        let m = resolve(&absolute, self.known)?;
        if m != self.module.join("::") && m != "lib" && !m.is_empty() {
            self.out.insert(m.clone());
        }
        Some(absolute)
    }

    fn tree(&mut self, mut prefix: Vec<String>, tree: &syn::UseTree) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                self.tree(prefix, &p.tree);
            }
            syn::UseTree::Name(n) => self.bind(prefix, n.ident.to_string(), None),
            syn::UseTree::Rename(r) => {
                self.bind(prefix, r.ident.to_string(), Some(r.rename.to_string()))
            }
            syn::UseTree::Glob(_) => {
                self.add(&prefix);
            }
            syn::UseTree::Group(g) => {
                for item in &g.items {
                    self.tree(prefix.clone(), item);
                }
            }
        }
    }

    /// `use prefix::name [as alias]`: an import, and an alias where it names a module.
    fn bind(&mut self, mut prefix: Vec<String>, name: String, alias: Option<String>) {
        let binding = alias.unwrap_or_else(|| {
            if name == "self" {
                prefix.last().cloned().unwrap_or_default()
            } else {
                name.clone()
            }
        });
        if name != "self" {
            prefix.push(name);
        }
        if let Some(absolute) = self.add(&prefix) {
            if self.known.contains_key(&absolute.join("::")) {
                self.aliases.insert(binding, absolute);
            }
        }
    }
}

impl<'ast> syn::visit::Visit<'ast> for Imports<'_> {
    fn visit_item_use(&mut self, item: &'ast syn::ItemUse) {
        self.tree(Vec::new(), &item.tree);
    }

    fn visit_path(&mut self, path: &'ast syn::Path) {
        let segments: Vec<String> = path.segments.iter().map(|s| s.ident.to_string()).collect();
        if segments.len() > 1 {
            self.add(&segments);
        }
        syn::visit::visit_path(self, path);
    }

    // An inline module (`mod tests { ... }`) has paths of its own; the harness has none.
    fn visit_item_mod(&mut self, item: &'ast syn::ItemMod) {
        assert!(
            item.content.is_none(),
            "inline module {} in {}: the reader does not follow it",
            item.ident,
            self.module.join("::")
        );
    }
}

/// The modules `module` imports.
fn imports(module: &str, text: &str, known: &BTreeMap<String, PathBuf>) -> BTreeSet<String> {
    let file = syn::parse_file(text).unwrap_or_else(|e| panic!("{module}: {e}"));
    let mut reader = Imports {
        module: if module == "lib" {
            Vec::new()
        } else {
            module.split("::").map(String::from).collect()
        },
        known,
        aliases: BTreeMap::new(),
        out: BTreeSet::new(),
    };
    // `use` items first, so paths through their aliases resolve wherever they stand.
    for item in &file.items {
        if let syn::Item::Use(u) = item {
            syn::visit::Visit::visit_item_use(&mut reader, u);
        }
    }
    syn::visit::Visit::visit_file(&mut reader, &file);
    reader.out
}

fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let known = modules();
    known
        .iter()
        .map(|(m, f)| {
            (
                m.clone(),
                imports(m, &std::fs::read_to_string(f).unwrap(), &known),
            )
        })
        .collect()
}

fn layer(module: &str) -> usize {
    let top = module.split("::").next().unwrap();
    LAYERS
        .iter()
        .position(|l| l.contains(&top))
        .unwrap_or_else(|| {
            panic!("harness/src/{top}: not in LAYERS (tests/architecture.rs): say where it belongs")
        })
}

#[test]
fn no_module_imports_a_higher_layer() {
    let g = graph();
    assert!(g.len() > 40, "read {} modules", g.len());
    let mut upward = Vec::new();
    for (from, tos) in &g {
        if from == "lib" || from == "main" {
            continue;
        }
        for to in tos {
            if layer(to) > layer(from) {
                upward.push(format!("{from} -> {to}"));
            }
        }
    }
    assert!(
        upward.is_empty(),
        "imports that run upward:\n{}",
        upward.join("\n")
    );
}

#[test]
fn no_import_cycles() {
    let g = graph();
    // Every back edge of a depth-first search closes a cycle; report each.
    fn visit(
        m: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
        cycles: &mut Vec<String>,
    ) {
        if let Some(i) = stack.iter().position(|s| s == m) {
            let mut cycle = stack[i..].to_vec();
            cycle.push(m.to_string());
            cycles.push(cycle.join(" -> "));
            return;
        }
        if done.contains(m) {
            return;
        }
        stack.push(m.to_string());
        for to in g.get(m).into_iter().flatten() {
            visit(to, g, stack, done, cycles);
        }
        stack.pop();
        done.insert(m.to_string());
    }
    let mut done = BTreeSet::new();
    let mut cycles = Vec::new();
    for m in g.keys() {
        visit(m, &g, &mut Vec::new(), &mut done, &mut cycles);
    }
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn the_import_reader_sees_imports() {
    let known: BTreeMap<String, PathBuf> = ["a", "a::b", "a::c", "d", "d::e", "d::h", "f", "f::g"]
        .iter()
        .map(|m| (m.to_string(), PathBuf::new()))
        .collect();
    let m = |list: &[&str]| -> BTreeSet<String> { list.iter().map(|s| s.to_string()).collect() };
    // A use list over lines with nesting, a super path, a path in code; comments and strings
    // are not imports.
    let text = "use crate::a::{\n    b::X,\n    c::{self, Y},\n};\nuse super::e::Z;\n\
                fn f() { crate::d::g(); let s = \"crate::f::g\"; }\n// crate::f::g::W\n";
    assert_eq!(
        imports("d::h", text, &known),
        m(&["a::b", "a::c", "d::e", "d"])
    );
    // A folder module naming its child, and `self::`.
    assert_eq!(
        imports("a", "const T: u8 = b::X;\nuse self::c::Y;\n", &known),
        m(&["a::b", "a::c"])
    );
    // A path through a module that `use` named, and a rename.
    assert_eq!(
        imports(
            "d::h",
            "use crate::f;\nuse crate::a as q;\nfn k() { f::g::run(); q::c::go(); }\n",
            &known
        ),
        m(&["f", "f::g", "a", "a::c"])
    );
}

#[test]
fn no_harness_source_file_is_over_500_lines_and_main_only_dispatches() {
    let mut long = Vec::new();
    for (m, f) in modules() {
        let n = std::fs::read_to_string(&f).unwrap().lines().count();
        if n > 500 {
            long.push(format!("{} ({m}): {n} lines", f.display()));
        }
        if m == "main" {
            assert!(
                n <= 150,
                "main.rs has {n} lines; subcommands belong in cli/"
            );
        }
    }
    assert!(
        long.is_empty(),
        "files over 500 lines:\n{}",
        long.join("\n")
    );
}
