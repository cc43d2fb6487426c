//! The WGSL kit as the harness sees it: every file under `wgsl/` (and the harness's own under
//! `harness/wgsl/`), its header, and composition of modules with everything they `requires:`
//! (plain concatenation in dependency order, each file once, as an engine that copies the files
//! would do; no preprocessor).
//!
//! Two kinds of module are written once and combined by concatenation instead of being written
//! per combination (header line `composes-with:`): pass modules that take any caster source
//! (`caster_*.wgsl` first, then e.g. `cssm2_translucent.wgsl`), and receivers that take any
//! method's visibility module (`visibility_*.wgsl` first, then e.g. `particle_camera.wgsl`).

pub mod mirror;
pub mod reference_doc;
pub mod reflect;
pub mod stbn;
pub mod surface;
pub mod three;
pub mod validate;
pub mod wesl;

use std::collections::BTreeMap;

use thiserror::Error;

include!(concat!(env!("OUT_DIR"), "/kit_files.rs"));

/// What a module is, from its code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModuleKind {
    /// Structs, constants and functions only: composes into anything.
    Library,
    /// Declares bindings but no entry point (caster sources' shared bindings, visibility modules).
    Bindings,
    /// Has entry points.
    Pass,
}

/// What a kit file's header says about it.
#[derive(Debug, Clone)]
pub struct ModuleHeader {
    /// Kit name: `cssm2_lookup.wgsl`, or `harness/probe_points.wgsl` for the harness's own.
    pub name: String,
    /// The SPDX licence expression.
    pub spdx: String,
    /// Files that must precede this one when concatenated (kit names).
    pub requires: Vec<String>,
    /// Patterns (`visibility_*.wgsl`) of the modules this one is composed with: exactly one of
    /// them, concatenated before it. Empty for modules that stand alone.
    pub composes_with: Vec<String>,
    pub kind: ModuleKind,
}

#[derive(Debug, Error)]
pub enum KitError {
    #[error("{0}: no such kit file")]
    Missing(String),
    #[error("{file}:{line}: {message}")]
    Header {
        file: String,
        line: usize,
        message: String,
    },
    #[error("{0}: `requires:` forms a cycle through {1}")]
    Cycle(String, String),
}

/// All kit files, by kit name: the kit's (`wgsl/`, embedded by the `cssm-kit` crate) and the
/// harness's own (`harness/<file>`).
pub fn files() -> impl Iterator<Item = (&'static str, &'static str)> {
    cssm_kit::files().chain(HARNESS_FILES.iter().copied())
}

/// The source of one kit file.
pub fn source(name: &str) -> Result<&'static str, KitError> {
    files()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| s)
        .ok_or_else(|| KitError::Missing(display_path(name)))
}

/// Parses the leading `//` comment block of a kit file.
pub fn header(name: &str) -> Result<ModuleHeader, KitError> {
    parse_header(name, source(name)?)
}

fn list(rest: &str) -> Vec<String> {
    rest.split([' ', ','])
        .map(str::trim)
        .filter(|s| !s.is_empty() && *s != "none")
        .map(str::to_string)
        .collect()
}

/// Parses a header: the SPDX line first, a `requires:` line, an optional `composes-with:` line.
/// What a module defines and binds is not stated there: naga reflects it
/// (`docs/kit_reference.md`, `reference_doc`).
pub fn parse_header(name: &str, text: &str) -> Result<ModuleHeader, KitError> {
    let err = |line: usize, message: &str| KitError::Header {
        file: display_path(name),
        line,
        message: message.to_string(),
    };
    let mut spdx = None;
    let mut requires = None;
    let mut composes_with = Vec::new();
    let mut header_lines = 0;
    for (i, raw) in text.lines().enumerate() {
        let Some(body) = raw.strip_prefix("//") else {
            break;
        };
        header_lines = i + 1;
        let body = body.trim_start_matches(' ');
        if i == 0 {
            spdx = body
                .strip_prefix("SPDX-License-Identifier:")
                .map(|s| s.trim().to_string());
            if spdx.is_none() {
                return Err(err(
                    1,
                    "the first line must be `// SPDX-License-Identifier: ...`",
                ));
            }
            continue;
        }
        if let Some(rest) = body.strip_prefix("requires:") {
            requires = Some(list(rest));
        } else if let Some(rest) = body.strip_prefix("composes-with:") {
            // The patterns, then an explanation in parentheses.
            let patterns = rest.split('(').next().unwrap_or("");
            composes_with = list(patterns);
        }
    }
    let requires =
        requires.ok_or_else(|| err(header_lines.max(1), "the header has no `requires:` line"))?;
    let code: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let kind =
        if code.contains("@vertex") || code.contains("@fragment") || code.contains("@compute") {
            ModuleKind::Pass
        } else if code.contains("@group(") {
            ModuleKind::Bindings
        } else {
            ModuleKind::Library
        };
    Ok(ModuleHeader {
        name: name.to_string(),
        spdx: spdx.unwrap_or_default(),
        requires,
        composes_with,
        kind,
    })
}

/// Kit files matching `pattern`: a kit name with at most one `*`.
pub fn matching(pattern: &str) -> Vec<String> {
    let (head, tail) = pattern.split_once('*').unwrap_or((pattern, ""));
    let exact = !pattern.contains('*');
    files()
        .map(|(n, _)| n)
        .filter(|n| {
            if exact {
                *n == pattern
            } else {
                n.starts_with(head) && n.ends_with(tail) && n.len() >= head.len() + tail.len()
            }
        })
        .map(str::to_string)
        .collect()
}

/// The files to concatenate for `name`: its transitive `requires:` in dependency order, each once,
/// followed by `name` itself (the rule of the `cssm-kit` crate, `cssm_kit::order`, over the
/// harness's headers, which also cover harness/wgsl/).
pub fn composition_order(name: &str) -> Result<Vec<String>, KitError> {
    cssm_kit::order(
        &[name],
        &mut |file: &str| -> Result<Option<Vec<String>>, KitError> {
            if source(file).is_err() {
                return Ok(None);
            }
            Ok(Some(header(file)?.requires))
        },
    )
}

impl From<cssm_kit::ComposeError> for KitError {
    fn from(e: cssm_kit::ComposeError) -> Self {
        match e {
            cssm_kit::ComposeError::Missing {
                name,
                required_by: Some(by),
            } => KitError::Header {
                file: display_path(&by),
                line: 0,
                message: format!("`requires:` names {name}, which is not a kit file"),
            },
            cssm_kit::ComposeError::Missing { name, .. } => KitError::Missing(display_path(&name)),
            cssm_kit::ComposeError::Cycle { from, to } => KitError::Cycle(display_path(&from), to),
        }
    }
}

/// A composed, self-contained WGSL module and where each of its lines came from.
#[derive(Debug, Clone)]
pub struct Composed {
    /// The parts joined with `+`: `caster_mesh.wgsl+cssm2_translucent.wgsl`.
    pub name: String,
    pub source: String,
    /// (first line in `source`, 1-based; file) for each concatenated part.
    pub parts: Vec<(usize, String)>,
}

impl Composed {
    /// Maps a 1-based line of the composed source to `file:line`.
    pub fn locate(&self, line: usize) -> String {
        let mut found = (1, self.name.clone());
        for (start, file) in &self.parts {
            if *start <= line {
                found = (*start, file.clone());
            }
        }
        format!("{}:{}", display_path(&found.1), line + 1 - found.0)
    }
}

/// A file's path from the repository root: kit files live under `wgsl/`, the harness's under
/// `harness/wgsl/`, external shaders (EXTERNAL_SHADERS of validate.rs) are named from the root.
pub fn display_path(file: &str) -> String {
    if file.starts_with("examples/") || file.contains('+') {
        file.to_string()
    } else if let Some(rest) = file.strip_prefix("harness/") {
        format!("harness/wgsl/{rest}")
    } else {
        format!("wgsl/{file}")
    }
}

/// Concatenates `name` after everything it requires.
pub fn compose(name: &str) -> Result<Composed, KitError> {
    compose_parts(&[name])
}

/// Concatenates `parts` in order, each after everything it requires, every file once: e.g.
/// `["visibility_cssm2.wgsl", "harness/lit_surface.wgsl"]`.
pub fn compose_parts(parts: &[&str]) -> Result<Composed, KitError> {
    let mut files: Vec<String> = Vec::new();
    for part in parts {
        for f in composition_order(part)? {
            if !files.contains(&f) {
                files.push(f);
            }
        }
    }
    let texts: Vec<(String, &str)> = files
        .iter()
        .map(|f| Ok((f.clone(), source(f)?)))
        .collect::<Result<_, KitError>>()?;
    Ok(concatenate(&parts.join("+"), texts))
}

/// Composes a shader that lives outside the kit (an engine's, an example's): the kit file it
/// composes with (`with`, e.g. a method's visibility module, and what that requires), the kit
/// files its `// requires:` line names, in dependency order, then `text` itself.
pub fn compose_external(name: &str, text: &str, with: Option<&str>) -> Result<Composed, KitError> {
    let requires = text
        .lines()
        .find_map(|l| l.strip_prefix("// requires:"))
        .unwrap_or("");
    let mut files: Vec<String> = Vec::new();
    for dep in with.map(str::to_string).into_iter().chain(list(requires)) {
        for f in composition_order(&dep)? {
            if !files.contains(&f) {
                files.push(f);
            }
        }
    }
    let mut texts: Vec<(String, &str)> = files
        .iter()
        .map(|f| Ok((f.clone(), source(f)?)))
        .collect::<Result<_, KitError>>()?;
    texts.push((name.to_string(), text));
    let label = match with {
        Some(w) => format!("{w}+{name}"),
        None => name.to_string(),
    };
    Ok(concatenate(&label, texts))
}

fn concatenate(name: &str, texts: Vec<(String, &str)>) -> Composed {
    let mut out = String::new();
    let mut parts = Vec::new();
    let mut line = 1;
    for (file, text) in texts {
        parts.push((line, file));
        out.push_str(text);
        if !text.ends_with('\n') {
            out.push('\n');
        }
        line += text.lines().count();
    }
    Composed {
        name: name.to_string(),
        source: out,
        parts,
    }
}

/// Headers of all kit files, by kit name.
pub fn all_headers() -> Result<BTreeMap<String, ModuleHeader>, KitError> {
    files()
        .map(|(n, _)| header(n).map(|h| (n.to_string(), h)))
        .collect()
}

/// Every way the kit's files are used: each file alone, and each module that `composes-with:`
/// others once with every module its patterns match (methods + receivers, sources + passes).
pub fn compositions() -> Result<Vec<Vec<String>>, KitError> {
    let mut out = Vec::new();
    for (name, header) in all_headers()? {
        if header.composes_with.is_empty() {
            out.push(vec![name]);
            continue;
        }
        let mut any = false;
        for pattern in &header.composes_with {
            for with in matching(pattern) {
                any = true;
                out.push(vec![with, name.clone()]);
            }
        }
        if !any {
            return Err(KitError::Header {
                file: display_path(&name),
                line: 0,
                message: format!(
                    "`composes-with: {}` matches no kit file",
                    header.composes_with.join(" ")
                ),
            });
        }
    }
    Ok(out)
}
