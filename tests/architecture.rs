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

/// The modules `module` imports (code lines only; comments and strings in doc lines skipped).
fn imports(module: &str, text: &str, known: &BTreeMap<String, PathBuf>) -> BTreeSet<String> {
    let own: Vec<String> = module.split("::").map(String::from).collect();
    // `super` of a file `a::b` (a/b.rs) is `a`; of a folder module `a::b` (a/b/mod.rs) also `a`.
    let parent: Vec<String> = own[..own.len().saturating_sub(1)].to_vec();
    let mut out = BTreeSet::new();
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        for (start, anchor) in [("crate::", 0), ("super::", 1)] {
            let mut rest = code;
            while let Some(i) = rest.find(start) {
                let before = rest[..i].chars().last();
                let after = &rest[i + start.len()..];
                rest = after;
                if before.is_some_and(|c| ident(c) || c == '$') {
                    continue;
                }
                // Paths, and braces one level deep: `crate::a::{b, c::d}`.
                let path: String = after
                    .chars()
                    .take_while(|&c| {
                        ident(c) || c == ':' || c == '{' || c == '}' || c == ',' || c == ' '
                    })
                    .collect();
                let head: String = path.chars().take_while(|&c| c != '{').collect();
                let base: Vec<String> = if anchor == 0 {
                    Vec::new()
                } else {
                    parent.clone()
                };
                let mut head_segments = base.clone();
                head_segments.extend(
                    head.split("::")
                        .map(str::trim)
                        .filter(|s| !s.is_empty())
                        .map(String::from),
                );
                let tails: Vec<String> = match (path.find('{'), path.find('}')) {
                    (Some(a), Some(b)) if b > a => path[a + 1..b]
                        .split(',')
                        .map(|s| s.trim().to_string())
                        .collect(),
                    _ => vec![String::new()],
                };
                for tail in tails {
                    let mut segments = head_segments.clone();
                    segments.extend(
                        tail.split("::")
                            .map(str::trim)
                            .filter(|s| !s.is_empty() && *s != "self")
                            .map(String::from),
                    );
                    if let Some(m) = resolve(&segments, known) {
                        if m != module && m != "lib" {
                            out.insert(m);
                        }
                    }
                }
            }
        }
    }
    // A folder module's paths to its own children (`cssm2::FULL` in methods/mod.rs).
    let prefix = if module == "lib" {
        String::new()
    } else {
        format!("{module}::")
    };
    for child in known
        .keys()
        .filter(|k| k.starts_with(&prefix) && !k[prefix.len()..].contains("::"))
    {
        let name = &child[prefix.len()..];
        let pattern = format!("{name}::");
        let used = text.lines().any(|line| {
            let code = line.split("//").next().unwrap_or("");
            code.match_indices(&pattern).any(|(i, _)| {
                !code[..i].ends_with("::") && !code[..i].chars().last().is_some_and(ident)
            })
        });
        if used && child != module {
            out.insert(child.clone());
        }
    }
    out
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
    // The reader itself: a use list, a super path and a path in code all count; comments do not.
    let known: BTreeMap<String, PathBuf> = ["a", "a::b", "a::c", "d", "d::e"]
        .iter()
        .map(|m| (m.to_string(), PathBuf::new()))
        .collect();
    let text = "use crate::a::{b::X, c};\nuse super::e::Y;\nfn f() { crate::d::g(); }\n// crate::a::c::Z\n";
    let found = imports("d::h", text, &known);
    let want: BTreeSet<String> = ["a::b", "a::c", "d::e", "d"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(found, want);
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
