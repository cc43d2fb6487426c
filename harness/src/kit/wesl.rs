//! The kit as a WESL package (`cssm wesl --out DIR`), generated from `wgsl/` so there is one
//! source. Each module is its WGSL file with an import line per module it uses:
//! - for every module of its `requires:`, `import super::MODULE::{names};` with the names it uses
//!   from that module's declarations (WESL sees only what a module imports);
//! - for every module its `composes-with:` patterns match (a method's `visibility_*.wgsl`, a
//!   caster source), the same line under `@if(MODULE)`: the linker's feature flag picks the method
//!   (`features: { visibility_cssm2: true }`), where the plain-WGSL kit concatenates it.
//!
//! `super::` keeps the imports inside the package wherever it is mounted, so a user writes
//! `import cssm::cssm2_lookup::cssm2_shadowed_light_color;`; a user's shader written for the
//! header rule becomes such a module with `user_module` (`cssm wesl --user FILE`). A linker keeps
//! only the root's entry points: a caster pass links its caster source (vertex) and its pass
//! module (fragment, `@if(caster_mesh)`) as two roots. tests/wesl.rs links every module
//! with the `wesl` crate and validates the output with naga and Tint.

use std::collections::BTreeSet;
use std::path::Path;

use anyhow::{Context as _, Result};

use crate::kit;

/// The package's name: `import cssm::...`.
pub const PACKAGE: &str = "cssm";

/// The WESL edition the package is written in (wesl.toml, the bundle).
pub const EDITION: &str = "2026_pre";

/// One generated module: its name (the file stem) and its WESL text.
pub struct WeslModule {
    pub name: String,
    pub text: String,
}

/// Top-level declarations of a WGSL text (the kit writes them at column 0).
pub fn declarations(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in code_lines(text) {
        if line.starts_with(' ') || line.starts_with('\t') {
            continue;
        }
        let words: Vec<&str> = line
            .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == '<' || c == '>'))
            .filter(|w| !w.is_empty())
            .collect();
        // `fn f`, `struct S`, `const C`, `override O`, `alias A`; `var<...> v` after attributes.
        for (i, w) in words.iter().enumerate() {
            let kind = w.split('<').next().unwrap_or("");
            if matches!(
                kind,
                "fn" | "struct" | "const" | "override" | "alias" | "var"
            ) {
                if let Some(name) = words.get(i + 1) {
                    out.insert(name.split('<').next().unwrap_or(name).to_string());
                }
                break;
            }
        }
    }
    out
}

/// The lines of a text with `//` comments removed.
fn code_lines(text: &str) -> impl Iterator<Item = &str> {
    text.lines().map(|l| l.split("//").next().unwrap_or(""))
}

/// Every identifier a text uses outside comments.
fn identifiers(text: &str) -> BTreeSet<String> {
    code_lines(text)
        .flat_map(|l| l.split(|c: char| !(c.is_alphanumeric() || c == '_')))
        .filter(|w| {
            w.chars()
                .next()
                .is_some_and(|c| c.is_alphabetic() || c == '_')
        })
        .map(str::to_string)
        .collect()
}

fn stem(kit_name: &str) -> &str {
    kit_name.strip_suffix(".wgsl").unwrap_or(kit_name)
}

/// `import PREFIX::MODULE::{names};` for the names of `from` that `used` contains, if any.
fn import_line(prefix: &str, from: &str, used: &BTreeSet<String>) -> Result<Option<String>> {
    let names: Vec<String> = declarations(kit::source(from)?)
        .intersection(used)
        .cloned()
        .collect();
    Ok((!names.is_empty())
        .then(|| format!("import {prefix}::{}::{{{}}};", stem(from), names.join(", "))))
}

/// `text` as WESL: its header comment, a line saying where it came from, the import lines for
/// what it uses from its `requires:` (and, under `@if`, from what it `composes-with:`), then its
/// code. `prefix` is `super` inside the package and `cssm` in a user's module.
fn to_wesl(origin: &str, text: &str, header: &kit::ModuleHeader, prefix: &str) -> Result<String> {
    let own = declarations(text);
    let used: BTreeSet<String> = identifiers(text).difference(&own).cloned().collect();
    let mut imports = Vec::new();
    let mut required = Vec::new();
    for dep in &header.requires {
        for f in kit::composition_order(dep)? {
            if !required.contains(&f) {
                required.push(f);
            }
        }
    }
    for dep in &required {
        imports.extend(import_line(prefix, dep, &used)?);
    }
    for pattern in &header.composes_with {
        for with in kit::matching(pattern) {
            if let Some(line) = import_line(prefix, &with, &used)? {
                imports.push(format!("@if({}) {line}", stem(&with)));
            }
        }
    }
    // The imports go after the header comment, before the code.
    let header_end = text
        .lines()
        .take_while(|l| l.starts_with("//"))
        .map(|l| l.len() + 1)
        .sum::<usize>();
    let (head, body) = text.split_at(header_end.min(text.len()));
    let mut wesl = String::from(head);
    wesl.push_str(&format!(
        "// Generated by `cssm wesl` from {origin}: edit that file, not this one.\n"
    ));
    for line in &imports {
        wesl.push_str(line);
        wesl.push('\n');
    }
    wesl.push_str(body);
    Ok(wesl)
}

/// The package: every kit module (not the harness's) as WESL.
pub fn package() -> Result<Vec<WeslModule>> {
    kit::files()
        .filter(|(n, _)| !n.starts_with("harness/"))
        .map(|(name, text)| {
            Ok(WeslModule {
                name: stem(name).to_string(),
                text: to_wesl(&format!("wgsl/{name}"), text, &kit::header(name)?, "super")?,
            })
        })
        .collect()
}

/// A shader outside the kit that is composed by its header (`// requires:` kit files,
/// `// composes-with: visibility_*.wgsl`) as a WESL module importing the package `cssm`:
/// the same shader for a WESL linker, with `@if(visibility_cssm2)` and so on picking the method.
pub fn user_module(path: &Path) -> Result<WeslModule> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let name = path
        .file_stem()
        .and_then(|s| s.to_str())
        .with_context(|| format!("{}: not a file name", path.display()))?;
    let header = kit::parse_header(&path.display().to_string(), &text)?;
    let text = to_wesl(&path.display().to_string(), &text, &header, PACKAGE)?;
    Ok(WeslModule {
        name: name.to_string(),
        text,
    })
}

/// The package as a JavaScript module in the `WeslBundle` shape that WESL packages on npm export
/// (`export const weslBundle = { name, edition, modules }`, the wesl-js packager's layout):
/// `import { weslBundle } from './weslBundle.js'` then `link({ libs: [weslBundle], ... })`, or
/// `link({ weslSrc: weslBundle.modules, rootModuleName: 'cssm2_lookup' })`.
pub fn bundle_js(modules: &[WeslModule]) -> Result<String> {
    let map: serde_json::Map<String, serde_json::Value> = modules
        .iter()
        .map(|m| (format!("./{}.wesl", m.name), m.text.clone().into()))
        .collect();
    let bundle = serde_json::json!({ "name": PACKAGE, "edition": EDITION, "modules": map });
    Ok(format!(
        "// Generated by `cssm wesl` from the repository's wgsl/: the kit as a WESL bundle.\n\
         export const weslBundle = {};\nexport default weslBundle;\n",
        serde_json::to_string_pretty(&bundle)?
    ))
}

/// Writes the package to `dir`: `wesl.toml` and `shaders/*.wesl` (for WESL's Rust linker and
/// tools), `weslBundle.js` and `package.json` (an npm package `cssm` for wesl-js), and each of
/// `user` (shaders composed by their headers) as `user/STEM.wesl`. Returns the module count.
pub fn write(dir: &Path, user: &[std::path::PathBuf]) -> Result<usize> {
    let shaders = dir.join("shaders");
    std::fs::create_dir_all(&shaders)
        .with_context(|| format!("cannot create {}", shaders.display()))?;
    let put = |path: std::path::PathBuf, text: &str| {
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
    };
    put(
        dir.join("wesl.toml"),
        &format!(
            "# The CSSM kit as a WESL package, generated by `cssm wesl` from the repository's wgsl/.\n\
             # Link it as the package `{PACKAGE}`; receivers pick their method with a feature flag\n\
             # named after the method's binding module (visibility_cssm2, ...).\n\
             edition = \"{EDITION}\"\nroot = \"shaders\"\n"
        ),
    )?;
    let modules = package()?;
    for m in &modules {
        put(shaders.join(format!("{}.wesl", m.name)), &m.text)?;
    }
    put(dir.join("weslBundle.js"), &bundle_js(&modules)?)?;
    let npm = serde_json::json!({
        "name": PACKAGE,
        "description": "Colored Stochastic Shadow Maps (McGuire & Enderton 2011) as a WESL package, generated by `cssm wesl`",
        "license": "MIT OR Apache-2.0",
        "type": "module",
        "exports": { ".": "./weslBundle.js" },
        "files": ["weslBundle.js", "shaders", "wesl.toml"],
    });
    put(
        dir.join("package.json"),
        &serde_json::to_string_pretty(&npm)?,
    )?;
    if !user.is_empty() {
        std::fs::create_dir_all(dir.join("user"))
            .with_context(|| format!("cannot create {}", dir.join("user").display()))?;
    }
    for path in user {
        let m = user_module(path)?;
        put(dir.join("user").join(format!("{}.wesl", m.name)), &m.text)?;
    }
    Ok(modules.len())
}
