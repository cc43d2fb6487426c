//! The shaders of `cssm-kit/three` (packages/npm/three/), generated from the kit's WGSL: each node
//! function (`cssm_three_*.wgsl`, one function over kit modules it `requires:`) as the function
//! and include that three.js's `wgslFn` takes, and the same as GLSL ES 3.0 from naga's GLSL
//! backend for `glslFn` on three.js's WebGL2 backend. One source, two outputs: the node never
//! carries a hand-written second copy. `tests/kit_reference.rs` checks the committed module
//! (`MODULE_PATH`) against this; `CSSM_BLESS=1` rewrites it.

use std::fmt::Write as _;

use anyhow::{anyhow, bail, Context as _, Result};

use crate::kit::{self, validate};

/// The generated module, from the repository root.
pub const MODULE_PATH: &str = "packages/npm/three/shaders.generated.mjs";

/// One node function (its file is `packages/npm/three/<name>.wgsl`, validated with the examples'
/// WGSL: validate::EXTERNAL_SHADERS), and the fragment entry point that calls it, appended for
/// naga's GLSL backend only, so the function has a stage.
struct NodeFunction {
    name: &'static str,
    entry: &'static str,
}

/// The node functions, one row each.
const NODE_FUNCTIONS: &[NodeFunction] = &[
    NodeFunction {
        name: "cssm_three_visibility",
        entry: "@group(0) @binding(0) var cssm_three_map: texture_2d<f32>;
@fragment fn cssm_three_entry(@location(0) light_clip: vec4f, @location(1) dx: vec4f, @location(2) dy: vec4f, @location(3) bias: f32) -> @location(0) vec4f {
    return vec4f(cssm_three_visibility(cssm_three_map, light_clip, dx, dy, bias), 1.0);
}",
    },
    NodeFunction {
        name: "cssm_three_translucent",
        entry: "@fragment fn cssm_three_entry(@location(0) p: vec3f, @location(1) z: f32, @location(2) t: vec3f, @location(3) a: f32, @location(4) @interpolate(flat) seed: u32) -> @location(0) vec4f {
    return cssm_three_translucent(p, z, t, a, seed);
}",
    },
];

impl NodeFunction {
    fn path(&self) -> String {
        format!("packages/npm/three/{}.wgsl", self.name)
    }

    fn text(&self) -> Result<&'static str> {
        let path = self.path();
        validate::EXTERNAL_SHADERS
            .iter()
            .find(|e| e.name == path)
            .map(|e| e.text)
            .ok_or_else(|| anyhow!("{path} is not among validate::EXTERNAL_SHADERS"))
    }
}

/// A file's code: its text without the `//` header and comment lines.
fn code(text: &str) -> String {
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
        .trim()
        .to_string()
}

/// The WGSL of what `text`'s `requires:` line names, composed by the kit's rule.
fn wgsl_include(name: &str, text: &str) -> Result<String> {
    let requires: Vec<&str> = text
        .lines()
        .find_map(|l| l.strip_prefix("// requires:"))
        .ok_or_else(|| anyhow!("{name}: no `// requires:` line"))?
        .split_whitespace()
        .filter(|d| *d != "none")
        .collect();
    Ok(kit::compose_parts(&requires)?.source)
}

/// naga's GLSL ES 3.00 of the composed function and its entry point, split into the function
/// (for `glslFn`, its sampler parameters without a precision, which three.js's GLSL parser does
/// not read: three.js declares `precision highp sampler2D`) and everything else it calls (the
/// include), without the entry point, its inputs and outputs, or the version and precision lines
/// three.js writes itself.
fn glsl(f: &NodeFunction, path: &str) -> Result<(String, String)> {
    let mut composed = kit::compose_external(path, f.text()?, None)?;
    composed.source.push('\n');
    composed.source.push_str(f.entry);
    composed.source.push('\n');
    let (module, info) = validate::naga_module(&composed)?;
    let (module, info) = naga::back::pipeline_constants::process_overrides(
        &module,
        &info,
        None,
        &naga::back::PipelineConstants::default(),
    )
    .with_context(|| format!("{path}: naga could not process the overrides"))?;
    let out = validate::naga_glsl(
        &module,
        &info,
        naga::back::glsl::Version::new_gles(300),
        naga::ShaderStage::Fragment,
        "cssm_three_entry",
    )
    .with_context(|| format!("{path}: naga GLSL ES 300 output failed"))?;
    let (function, include) =
        split_glsl(&out, f.name).with_context(|| format!("{path}: naga's GLSL"))?;
    let function = rename_parameters(&function, &parameters(&code(f.text()?))?)
        .with_context(|| format!("{path}: naga's GLSL for {}", f.name))?;
    Ok((function, include))
}

/// The parameter names of the first function declared in `code` (WGSL `name: type` or GLSL
/// `type name`), in order.
fn parameters(code: &str) -> Result<Vec<String>> {
    let open = code.find('(').ok_or_else(|| anyhow!("no parameter list"))?;
    let close = code[open..]
        .find(')')
        .ok_or_else(|| anyhow!("no parameter list"))?
        + open;
    Ok(code[open + 1..close]
        .split(',')
        .filter(|p| !p.trim().is_empty())
        .map(|p| match p.split_once(':') {
            Some((name, _)) => name.trim().to_string(),
            None => p.split_whitespace().last().unwrap_or("").to_string(),
        })
        .collect())
}

/// `function` (GLSL) with its parameters named as in the WGSL (naga numbers them: `seed_5`), since
/// three.js passes a node function's arguments by name.
fn rename_parameters(function: &str, wgsl_names: &[String]) -> Result<String> {
    let glsl_names = parameters(function)?;
    if glsl_names.len() != wgsl_names.len() {
        bail!(
            "{} parameters in the GLSL, {} in the WGSL",
            glsl_names.len(),
            wgsl_names.len()
        );
    }
    let mut out = String::new();
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        match glsl_names.iter().position(|g| g == word) {
            Some(k) => out.push_str(&wgsl_names[k]),
            None => out.push_str(word),
        }
        word.clear();
    };
    for c in function.chars() {
        if c.is_ascii_alphanumeric() || c == '_' {
            word.push(c);
        } else {
            flush(&mut word, &mut out);
            out.push(c);
        }
    }
    flush(&mut word, &mut out);
    Ok(out)
}

/// Splits naga's GLSL into (function `name`, the rest of the functions and constants).
fn split_glsl(glsl: &str, name: &str) -> Result<(String, String)> {
    let mut function = String::new();
    let mut include = String::new();
    let mut lines = glsl.lines().peekable();
    let declaration = |l: &str| {
        [
            "#version",
            "precision ",
            "uniform ",
            "smooth in ",
            "flat in ",
            "layout(",
        ]
        .iter()
        .any(|p| l.starts_with(p))
    };
    while let Some(line) = lines.next() {
        let opens = |prefix: &str| {
            line.split_once('(')
                .is_some_and(|(head, _)| head.split_whitespace().last() == Some(prefix))
        };
        if line.starts_with("void main(") || opens(name) {
            let target = if opens(name) {
                &mut function
            } else {
                &mut String::new()
            };
            target.push_str(&line.replace("highp ", ""));
            target.push('\n');
            for body in lines.by_ref() {
                target.push_str(body);
                target.push('\n');
                if body == "}" {
                    break;
                }
            }
            continue;
        }
        if declaration(line) {
            continue;
        }
        include.push_str(line);
        include.push('\n');
    }
    if function.is_empty() {
        bail!("no function {name}");
    }
    Ok((function.trim().to_string(), include.trim().to_string()))
}

/// The generated JavaScript module: `NODE_FUNCTIONS[name] = { wgsl: { fn, include }, glsl: { fn,
/// include } }` and the kit's version.
pub fn module_js() -> Result<String> {
    let string = |s: &str| serde_json::to_string(s).expect("a string serialises");
    let mut js = String::from(
        "// SPDX-License-Identifier: MIT OR Apache-2.0\n\
         // Generated from the kit's WGSL by harness/src/kit/three.rs (`CSSM_BLESS=1 cargo test\n\
         // --profile ci --test kit_reference`); do not edit. Each node function of cssm-kit/three as three.js's wgslFn takes it (the function and\n\
         // the kit modules it requires, composed) and as GLSL ES 3.00 from naga's GLSL backend for\n\
         // glslFn on the WebGL2 backend.\n",
    );
    writeln!(
        js,
        "export const KIT_VERSION = {};",
        string(kit::surface::version())
    )
    .unwrap();
    js.push_str("export const NODE_FUNCTIONS = {\n");
    for f in NODE_FUNCTIONS {
        let path = f.path();
        let wgsl_fn = code(f.text()?);
        let include = wgsl_include(&path, f.text()?)?;
        let (glsl_fn, glsl_include) = glsl(f, &path)?;
        writeln!(
            js,
            "  {}: {{\n    wgsl: {{ fn: {}, include: {} }},\n    glsl: {{ fn: {}, include: {} }},\n  }},",
            f.name,
            string(&wgsl_fn),
            string(&include),
            string(&glsl_fn),
            string(&glsl_include)
        )
        .unwrap();
    }
    js.push_str("};\n");
    Ok(js)
}
