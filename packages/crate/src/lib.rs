//! The Colored Stochastic Shadow Map kit (McGuire & Enderton 2011) for Rust engines: every WGSL
//! module of the repository's `wgsl/` folder, embedded; its composition rule (a shader is its
//! files concatenated in order, each after everything its header's `// requires:` line names,
//! depth first, every file once); the struct layouts naga reflects from it; and its version.
//!
//! ```
//! // CSSM2's visibility module and the kit's particle receiver, ready for
//! // wgpu::ShaderSource::Wgsl:
//! let wgsl = cssm_kit::compose(&[cssm_kit::visibility_module("cssm2").unwrap(), "particle_camera.wgsl"]).unwrap();
//! assert!(wgsl.contains("fn shadow_visibility("));
//! ```
//!
//! Use it as a path or git dependency of this repository (`cssm-kit = { git = "...", package =
//! "cssm-kit" }`); `CHANGELOG.md` lists every change to the kit's surface and its migration.

mod generated {
    include!(concat!(env!("OUT_DIR"), "/kit_files.rs"));
}

/// The kit's version (`wgsl/VERSION`, semver).
pub fn version() -> &'static str {
    generated::VERSION_FILE.trim()
}

/// Every kit file: (name as in `wgsl/`, source), sorted by name.
pub fn files() -> impl Iterator<Item = (&'static str, &'static str)> {
    generated::FILES.iter().copied()
}

/// The source of kit file `name` (e.g. `"cssm2_lookup.wgsl"`).
pub fn source(name: &str) -> Option<&'static str> {
    generated::FILES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| *s)
}

/// The struct layouts of every uniform and storage binding of the kit, reflected by naga
/// (`{ "Struct": { "file", "size", "align", "members": { "member": byte offset } } }`, JSON).
pub fn layouts_json() -> &'static str {
    generated::LAYOUTS_JSON
}

/// The kit files a header's `// requires:` line names (none for `none` or no line).
pub fn requirements(text: &str) -> Vec<&str> {
    text.lines()
        .find_map(|l| l.strip_prefix("// requires:"))
        .unwrap_or("")
        .split_whitespace()
        .filter(|d| *d != "none")
        .collect()
}

/// The visibility module of method `method` (`"cssm2"` -> `visibility_cssm2.wgsl`), the file a
/// receiver composes after: every `visibility_*.wgsl` defines `shadow_visibility`.
pub fn visibility_module(method: &str) -> Option<&'static str> {
    let name = format!("visibility_{}.wgsl", method.replace('-', "_"));
    files().map(|(n, _)| n).find(|n| *n == name)
}

/// Why a composition failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ComposeError {
    /// `name` is not a file; `required_by` names the file whose `requires:` line names it.
    Missing {
        name: String,
        required_by: Option<String>,
    },
    /// The `requires:` lines from `from` lead back to `to`.
    Cycle { from: String, to: String },
}

impl std::fmt::Display for ComposeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ComposeError::Missing {
                name,
                required_by: Some(by),
            } => write!(f, "{by}: `requires:` names {name}, which is not a kit file"),
            ComposeError::Missing { name, .. } => write!(f, "{name} is not a kit file"),
            ComposeError::Cycle { from, to } => {
                write!(f, "the `requires:` lines from {from} lead back to {to}")
            }
        }
    }
}

impl std::error::Error for ComposeError {}

/// What `order` asks of a file: its requirements (`Ok(None)`: no such file).
pub type Requires<'a, E> = dyn FnMut(&str) -> Result<Option<Vec<String>>, E> + 'a;

/// The files to concatenate for `parts`, in order: each after everything it requires, every
/// file once. `requires(name)` gives a file's requirements, `Ok(None)` where there is no such
/// file; its errors pass through.
pub fn order<E: From<ComposeError>>(
    parts: &[&str],
    requires: &mut Requires<'_, E>,
) -> Result<Vec<String>, E> {
    fn visit<E: From<ComposeError>>(
        name: &str,
        by: Option<&str>,
        stack: &mut Vec<String>,
        done: &mut Vec<String>,
        requires: &mut Requires<'_, E>,
    ) -> Result<(), E> {
        if done.iter().any(|d| d == name) {
            return Ok(());
        }
        if stack.iter().any(|s| s == name) {
            return Err(ComposeError::Cycle {
                from: stack[0].clone(),
                to: name.to_string(),
            }
            .into());
        }
        let Some(deps) = requires(name)? else {
            return Err(ComposeError::Missing {
                name: name.to_string(),
                required_by: by.map(str::to_string),
            }
            .into());
        };
        stack.push(name.to_string());
        for dep in &deps {
            visit(dep, Some(name), stack, done, requires)?;
        }
        stack.pop();
        done.push(name.to_string());
        Ok(())
    }
    let mut done = Vec::new();
    for part in parts {
        visit(part, None, &mut Vec::new(), &mut done, requires)?;
    }
    Ok(done)
}

/// `parts` (kit file names) concatenated in composition order.
pub fn compose(parts: &[&str]) -> Result<String, ComposeError> {
    compose_with(parts, &|_| None)
}

/// `parts` concatenated in composition order, where a name that is not a kit file is read with
/// `own` (an engine's own shaders: `receiver.wgsl` and what its `requires:` line names).
pub fn compose_with(
    parts: &[&str],
    own: &dyn Fn(&str) -> Option<String>,
) -> Result<String, ComposeError> {
    let text = |name: &str| source(name).map(str::to_string).or_else(|| own(name));
    let names = order(parts, &mut |name: &str| {
        Ok::<_, ComposeError>(
            text(name).map(|t| requirements(&t).into_iter().map(str::to_string).collect()),
        )
    })?;
    let mut out = String::new();
    for name in names {
        let t = text(&name).expect("ordered files exist");
        out.push_str(&t);
        if !t.ends_with('\n') {
            out.push('\n');
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_receiver_composes_after_its_methods_visibility_module_each_file_once() {
        let wgsl = super::compose(&["visibility_cssm2.wgsl", "particle_camera.wgsl"]).unwrap();
        assert_eq!(wgsl.matches("fn shadow_coord_from_light_clip(").count(), 1);
        let lookup = wgsl.find("fn cssm2_visibility_grad(").unwrap();
        let space = wgsl.find("fn shadow_coord_from_light_clip(").unwrap();
        assert!(space < lookup, "requirements come first");
    }

    #[test]
    fn an_unknown_requirement_names_the_file_that_requires_it() {
        let err = super::compose_with(&["mine.wgsl"], &|n| {
            (n == "mine.wgsl").then(|| "// requires: shadow_space.wgsl nope.wgsl\n".to_string())
        })
        .unwrap_err();
        assert_eq!(
            err.to_string(),
            "mine.wgsl: `requires:` names nope.wgsl, which is not a kit file"
        );
    }

    #[test]
    fn the_version_is_the_kits() {
        assert_eq!(super::version(), env!("CARGO_PKG_VERSION"));
        assert!(super::layouts_json().contains("ShadowPassUniforms"));
    }
}
