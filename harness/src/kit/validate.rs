//! Validation of every kit module: naga (parse + `ValidationFlags::all()`, then SPIR-V, GLSL ES 310
//! and 450 core per entry point, HLSL and MSL), and Tint (Chromium's compiler, which also enforces
//! derivative uniformity) through Dawn for Node.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context as _, Result};

use crate::kit::{self, Composed};

/// What naga produced for one composed module.
#[derive(Debug)]
pub struct NagaReport {
    pub name: String,
    pub entry_points: Vec<(naga::ShaderStage, String)>,
    /// (file name, contents) of every backend output.
    pub outputs: Vec<(String, String)>,
}

/// Parses and validates a composed module with naga. The error names the kit file and line and
/// carries naga's rendered message.
pub fn naga_module(composed: &Composed) -> Result<(naga::Module, naga::valid::ModuleInfo)> {
    let report = |what: &str, line: Option<u32>, rendered: String| {
        let line = line.map(|l| l as usize).unwrap_or(1);
        anyhow::anyhow!(
            "{}: naga {what} {}:\n{rendered}",
            composed.locate(line),
            kit::display_path(&composed.name)
        )
    };
    let module = naga::front::wgsl::parse_str(&composed.source).map_err(|e| {
        let line = e.location(&composed.source).map(|l| l.line_number);
        report(
            "could not parse",
            line,
            e.emit_to_string_with_path(&composed.source, &composed.name),
        )
    })?;
    let mut validator = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    );
    let info = validator.validate(&module).map_err(|e| {
        let line = e.location(&composed.source).map(|l| l.line_number);
        report(
            "validation failed for",
            line,
            e.emit_to_string_with_path(&composed.source, &composed.name),
        )
    })?;
    Ok((module, info))
}

/// Validates a composed module and writes every backend's output.
pub fn naga_check_composed(composed: &Composed) -> Result<NagaReport> {
    let name = kit::display_path(&composed.name);
    let name = name.as_str();
    let (module, info) = naga_module(composed)?;
    let (module, info) = naga::back::pipeline_constants::process_overrides(
        &module,
        &info,
        None,
        &Default::default(),
    )
    .with_context(|| format!("{name}: naga could not resolve pipeline overrides"))?;
    let stem = composed
        .name
        .replace(".wgsl", "")
        .replace('/', "__")
        .replace('+', "--");
    let mut outputs = Vec::new();

    let spv =
        naga::back::spv::write_vec(&module, &info, &naga::back::spv::Options::default(), None)
            .with_context(|| format!("{name}: naga SPIR-V output failed"))?;
    outputs.push((
        format!("{stem}.spv.txt"),
        format!("{} SPIR-V words\n", spv.len()),
    ));

    let (msl, _) = naga::back::msl::write_string(
        &module,
        &info,
        // MSL 2.0: the oldest wgpu's Metal backend runs (macOS 10.13, iOS 11; wgpu-hal's
        // metal/adapter.rs); 1.0 has no writable storage in fragment shaders (deep_fragments).
        &naga::back::msl::Options {
            lang_version: (2, 0),
            ..Default::default()
        },
        &naga::back::msl::PipelineOptions::default(),
    )
    .with_context(|| format!("{name}: naga MSL output failed"))?;
    outputs.push((format!("{stem}.metal"), msl));

    let mut hlsl = String::new();
    naga::back::hlsl::Writer::new(
        &mut hlsl,
        &naga::back::hlsl::Options::default(),
        &naga::back::hlsl::PipelineOptions::default(),
    )
    .write(&module, &info, None)
    .with_context(|| format!("{name}: naga HLSL output failed"))?;
    outputs.push((format!("{stem}.hlsl"), hlsl));

    let entry_points: Vec<_> = module
        .entry_points
        .iter()
        .map(|e| (e.stage, e.name.clone()))
        .collect();
    for (stage, entry) in &entry_points {
        for (version, tag) in [
            (naga::back::glsl::Version::new_gles(310), "es310"),
            (naga::back::glsl::Version::Desktop(450), "core450"),
        ] {
            let glsl = naga_glsl(&module, &info, version, *stage, entry).with_context(|| {
                format!("{name}: naga GLSL {tag} output failed for entry point {entry}")
            })?;
            outputs.push((format!("{stem}.{entry}.{tag}.glsl"), glsl));
        }
    }
    Ok(NagaReport {
        name: name.to_string(),
        entry_points,
        outputs,
    })
}

/// naga's GLSL of one entry point of a validated module whose overrides are processed.
pub fn naga_glsl(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
    version: naga::back::glsl::Version,
    stage: naga::ShaderStage,
    entry: &str,
) -> Result<String> {
    let options = naga::back::glsl::Options {
        version,
        ..Default::default()
    };
    let pipeline = naga::back::glsl::PipelineOptions {
        shader_stage: stage,
        entry_point: entry.to_string(),
        multiview: None,
    };
    let mut glsl = String::new();
    naga::back::glsl::Writer::new(
        &mut glsl,
        module,
        info,
        &options,
        &pipeline,
        naga::proc::BoundsCheckPolicies::default(),
    )
    .and_then(|mut w| w.write())?;
    Ok(glsl)
}

/// A WGSL file of the repository outside `wgsl/` (an example's), validated like the kit: composed
/// with the kit files it requires, after each kit file it composes with (none: alone).
pub struct ExternalShader {
    /// Path from the repository root.
    pub name: &'static str,
    pub text: &'static str,
    pub composes_with: &'static [&'static str],
}

pub const EXTERNAL_SHADERS: &[ExternalShader] = &[
    ExternalShader {
        name: "examples/drop_in/receiver.wgsl",
        text: include_str!("../../../examples/drop_in/receiver.wgsl"),
        composes_with: &[],
    },
    ExternalShader {
        name: "examples/web/receiver.wgsl",
        text: include_str!("../../../examples/web/receiver.wgsl"),
        composes_with: &["visibility_cssm2.wgsl", "visibility_pcf9.wgsl"],
    },
    ExternalShader {
        name: "examples/web/display.wgsl",
        text: include_str!("../../../examples/web/display.wgsl"),
        composes_with: &[],
    },
    ExternalShader {
        name: "examples/web/accumulate.wgsl",
        text: include_str!("../../../examples/web/accumulate.wgsl"),
        composes_with: &[],
    },
    // cssm-kit/three's node functions (kit/three.rs generates their wgslFn and glslFn forms).
    ExternalShader {
        name: "packages/npm/three/cssm_three_visibility.wgsl",
        text: include_str!("../../../packages/npm/three/cssm_three_visibility.wgsl"),
        composes_with: &[],
    },
    ExternalShader {
        name: "packages/npm/three/cssm_three_translucent.wgsl",
        text: include_str!("../../../packages/npm/three/cssm_three_translucent.wgsl"),
        composes_with: &[],
    },
];

/// Every external shader's compositions, composed.
pub fn external_composed() -> Result<Vec<Composed>> {
    let mut out = Vec::new();
    for e in EXTERNAL_SHADERS {
        if e.composes_with.is_empty() {
            out.push(kit::compose_external(e.name, e.text, None)?);
        }
        for with in e.composes_with {
            out.push(kit::compose_external(e.name, e.text, Some(with))?);
        }
    }
    Ok(out)
}

/// Every composed module: each kit file alone and in every composition its header names
/// (`kit::compositions`), then EXTERNAL_SHADERS. Named by their parts joined with `+`.
pub fn all_composed() -> Result<Vec<(String, Composed)>> {
    let mut out = Vec::new();
    for parts in kit::compositions()? {
        let parts: Vec<&str> = parts.iter().map(String::as_str).collect();
        let composed = kit::compose_parts(&parts)?;
        out.push((composed.name.clone(), composed));
    }
    for composed in external_composed()? {
        out.push((composed.name.clone(), composed));
    }
    Ok(out)
}

/// Writes the composed WGSL of every kit module into `dir`, returning (module, path) pairs.
pub fn write_composed(dir: &Path) -> Result<Vec<(String, PathBuf)>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut out = Vec::new();
    for (name, composed) in all_composed()? {
        let path = dir.join(name.replace('/', "__").replace('+', "--"));
        std::fs::write(&path, &composed.source)
            .with_context(|| format!("cannot write {}", path.display()))?;
        out.push((name, path));
    }
    Ok(out)
}

/// One Tint diagnostic.
#[derive(Debug, Clone)]
pub struct TintMessage {
    pub kind: String,
    pub message: String,
    /// `wgsl/file:line` in the kit.
    pub location: String,
}

/// Tint's verdict on one module.
#[derive(Debug)]
pub struct TintReport {
    pub name: String,
    pub messages: Vec<TintMessage>,
}

impl TintReport {
    pub fn errors(&self) -> impl Iterator<Item = &TintMessage> {
        self.messages.iter().filter(|m| m.kind == "error")
    }
}

/// Why Tint could not run at all.
#[derive(Debug, thiserror::Error)]
pub enum TintUnavailable {
    #[error(
        "node is not on PATH (Tint runs through Dawn for Node: install Node.js, then `npm ci`)"
    )]
    NoNode,
    #[error("node_modules/webgpu is missing under {0}: run `npm ci` there")]
    NoPackage(String),
}

/// Locates the repository root (the directory with package.json and tests/tint/check.mjs).
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// For tests: whether Tint can run. Under `CI` a missing node or package is a failure, not a
/// skip (.ci/run installs both); elsewhere the test prints why it skipped.
pub fn tint_or_skip(root: &Path) -> bool {
    match tint_available(root) {
        Ok(()) => true,
        Err(why) => {
            crate::testing::skip(&format!("Tint check: {why}"));
            false
        }
    }
}

pub fn tint_available(root: &Path) -> Result<(), TintUnavailable> {
    if Command::new("node").arg("--version").output().is_err() {
        return Err(TintUnavailable::NoNode);
    }
    if !root.join("node_modules/webgpu/package.json").exists() {
        return Err(TintUnavailable::NoPackage(root.display().to_string()));
    }
    Ok(())
}

/// Compiles every kit module with Tint. `Err` for a setup failure; per-module errors are in the
/// reports.
pub fn tint_check_all(root: &Path, scratch: &Path) -> Result<Vec<TintReport>> {
    tint_available(root)?;
    let files = write_composed(scratch)?;
    let script = root.join("tests/tint/check.mjs");
    let output = Command::new("node")
        .arg(&script)
        .args(files.iter().map(|(_, p)| p))
        .current_dir(root)
        .output()
        .with_context(|| format!("cannot run node {}", script.display()))?;
    if output.status.code() == Some(2) || output.status.code().is_none() {
        bail!(
            "Tint check could not start: {}",
            String::from_utf8_lossy(&output.stderr)
        );
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    let mut reports = Vec::new();
    let composed_all = all_composed()?;
    for (((name, _), line), (_, composed)) in files.iter().zip(stdout.lines()).zip(&composed_all) {
        let messages = parse_tint_line(line)
            .with_context(|| format!("unreadable Tint output for {name}: {line}"))?
            .into_iter()
            .map(|(kind, message, line)| TintMessage {
                kind,
                message,
                location: composed.locate(line.max(1)),
            })
            .collect();
        reports.push(TintReport {
            name: name.clone(),
            messages,
        });
    }
    if reports.len() != files.len() {
        bail!(
            "Tint check answered for {} of {} modules; stderr: {}",
            reports.len(),
            files.len(),
            String::from_utf8_lossy(&output.stderr)
        );
    }
    Ok(reports)
}

#[derive(serde::Deserialize)]
struct TintLine {
    messages: Vec<TintJsonMessage>,
}

#[derive(serde::Deserialize)]
struct TintJsonMessage {
    #[serde(rename = "type")]
    kind: String,
    message: String,
    #[serde(rename = "lineNum")]
    line_num: usize,
}

/// Reads one line printed by tests/tint/check.mjs.
fn parse_tint_line(line: &str) -> Option<Vec<(String, String, usize)>> {
    let parsed: TintLine = serde_json::from_str(line).ok()?;
    Some(
        parsed
            .messages
            .into_iter()
            .map(|m| (m.kind, m.message, m.line_num))
            .collect(),
    )
}
