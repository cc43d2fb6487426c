//! The WGSL kit as the harness sees it: every file under `wgsl/`, its header, and composition of a
//! module with everything it `requires:` (plain concatenation in dependency order, as an engine
//! that copies the files would do; no preprocessor).

use std::collections::BTreeMap;

use thiserror::Error;

include!(concat!(env!("OUT_DIR"), "/kit_files.rs"));

/// What a kit file's header says about it.
#[derive(Debug, Clone)]
pub struct ModuleHeader {
    /// Path relative to `wgsl/`, e.g. `cssm2_lookup.wgsl` or `harness/probe_cssm2.wgsl`.
    pub name: String,
    /// The SPDX licence expression.
    pub spdx: String,
    /// Files that must precede this one when concatenated (paths relative to `wgsl/`).
    pub requires: Vec<String>,
    /// The `provides:` block, one line per public item.
    pub provides: Vec<String>,
    /// True for pass modules (they declare `@group`/`@binding` or entry points).
    pub is_pass: bool,
}

#[derive(Debug, Error)]
pub enum KitError {
    #[error("wgsl/{0}: no such kit file")]
    Missing(String),
    #[error("wgsl/{file}:{line}: {message}")]
    Header {
        file: String,
        line: usize,
        message: String,
    },
    #[error("wgsl/{0}: `requires:` forms a cycle through {1}")]
    Cycle(String, String),
}

/// All kit files, by path.
pub fn files() -> impl Iterator<Item = (&'static str, &'static str)> {
    KIT_FILES.iter().copied()
}

/// The source of one kit file.
pub fn source(name: &str) -> Result<&'static str, KitError> {
    KIT_FILES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| *s)
        .ok_or_else(|| KitError::Missing(name.to_string()))
}

/// Parses the leading `//` comment block of a kit file.
pub fn header(name: &str) -> Result<ModuleHeader, KitError> {
    parse_header(name, source(name)?)
}

pub fn parse_header(name: &str, text: &str) -> Result<ModuleHeader, KitError> {
    let err = |line: usize, message: &str| KitError::Header {
        file: name.to_string(),
        line,
        message: message.to_string(),
    };
    let mut spdx = None;
    let mut requires = None;
    let mut provides = Vec::new();
    let mut in_provides = false;
    let mut header_lines = 0;
    for (i, raw) in text.lines().enumerate() {
        let Some(body) = raw.strip_prefix("//") else {
            break;
        };
        header_lines = i + 1;
        let indented = body.starts_with("   ");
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
            let list: Vec<String> = rest
                .split([' ', ','])
                .map(str::trim)
                .filter(|s| !s.is_empty() && *s != "none")
                .map(str::to_string)
                .collect();
            requires = Some(list);
            in_provides = false;
        } else if body.starts_with("provides:") {
            in_provides = true;
        } else if in_provides && indented {
            provides.push(body.trim().to_string());
        } else {
            in_provides = false;
        }
    }
    let requires =
        requires.ok_or_else(|| err(header_lines.max(1), "the header has no `requires:` line"))?;
    if provides.is_empty() {
        return Err(err(
            header_lines.max(1),
            "the header has no `provides:` entries",
        ));
    }
    if !text
        .lines()
        .take(header_lines)
        .any(|l| l.contains("bindings:"))
    {
        return Err(err(
            header_lines.max(1),
            "the header has no `bindings:` line",
        ));
    }
    let code: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let is_pass = code.contains("@group(")
        || code.contains("@vertex")
        || code.contains("@fragment")
        || code.contains("@compute");
    Ok(ModuleHeader {
        name: name.to_string(),
        spdx: spdx.unwrap_or_default(),
        requires,
        provides,
        is_pass,
    })
}

/// The files to concatenate for `name`: its transitive `requires:` in dependency order, each once,
/// followed by `name` itself.
pub fn composition_order(name: &str) -> Result<Vec<String>, KitError> {
    fn visit(name: &str, stack: &mut Vec<String>, done: &mut Vec<String>) -> Result<(), KitError> {
        if done.iter().any(|d| d == name) {
            return Ok(());
        }
        if stack.iter().any(|s| s == name) {
            return Err(KitError::Cycle(stack[0].clone(), name.to_string()));
        }
        stack.push(name.to_string());
        for dep in header(name)?.requires {
            source(&dep).map_err(|_| KitError::Header {
                file: name.to_string(),
                line: 0,
                message: format!("`requires:` names {dep}, which is not a kit file"),
            })?;
            visit(&dep, stack, done)?;
        }
        stack.pop();
        done.push(name.to_string());
        Ok(())
    }
    let mut done = Vec::new();
    visit(name, &mut Vec::new(), &mut done)?;
    Ok(done)
}

/// A composed, self-contained WGSL module and where each of its lines came from.
#[derive(Debug, Clone)]
pub struct Composed {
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

/// A file's path from the repository root: kit files live under `wgsl/`, external shaders
/// (EXTERNAL_SHADERS of validate.rs) are named from the root already.
pub fn display_path(file: &str) -> String {
    if file.starts_with("examples/") {
        file.to_string()
    } else {
        format!("wgsl/{file}")
    }
}

/// Concatenates `name` after everything it requires.
pub fn compose(name: &str) -> Result<Composed, KitError> {
    let files = composition_order(name)?;
    let texts: Vec<(String, &str)> = files
        .iter()
        .map(|f| Ok((f.clone(), source(f)?)))
        .collect::<Result<_, KitError>>()?;
    Ok(concatenate(name, texts))
}

/// Composes a shader that lives outside the kit (an engine's, an example's): the kit files its
/// `// requires:` line names, in dependency order, then `text` itself.
pub fn compose_external(name: &str, text: &str) -> Result<Composed, KitError> {
    let requires = text
        .lines()
        .find_map(|l| l.strip_prefix("// requires:"))
        .unwrap_or("");
    let mut files: Vec<String> = Vec::new();
    for dep in requires
        .split([' ', ','])
        .map(str::trim)
        .filter(|d| !d.is_empty() && *d != "none")
    {
        for f in composition_order(dep)? {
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
    Ok(concatenate(name, texts))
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

/// Headers of all kit files, by path.
pub fn all_headers() -> Result<BTreeMap<String, ModuleHeader>, KitError> {
    files()
        .map(|(n, _)| header(n).map(|h| (n.to_string(), h)))
        .collect()
}
