//! The kit reference, generated from the WGSL by naga instead of written in headers:
//! `docs/kit_reference.md` (every module: what it defines, with struct sizes and member offsets,
//! its bindings) and `examples/web/layouts.json` (the layouts of the structs the web example
//! fills, which its JavaScript reads instead of hand-written offsets). `tests/kit_reference.rs`
//! checks both against what this module generates; `CSSM_BLESS=1` rewrites them.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use anyhow::{bail, Context as _, Result};

use super::reflect::{self, Binding};
use super::{validate, Composed, ModuleKind};

mod layouts;
mod wgsl_text;

pub use layouts::{buffer_struct_layouts, web_layouts_json, StructLayout};
use wgsl_text::{
    binding_attribute, header_text, kind_text, signature, stage_name, stages_text, type_string,
    value, vertex_format, Declared,
};

/// Where `markdown` is written, from the repository root.
pub const MARKDOWN_PATH: &str = "docs/kit_reference.md";
/// Where `web_layouts_json` is written, from the repository root.
pub const WEB_LAYOUTS_PATH: &str = "examples/web/layouts.json";

/// The parts a module is reflected from: its first `composes-with:` partner, if any, then itself
/// (each after what it requires).
fn reflected_parts(name: &str) -> Result<Vec<String>> {
    let header = super::header(name)?;
    let mut parts = Vec::new();
    if let Some(pattern) = header.composes_with.first() {
        let with = super::matching(pattern);
        let Some(first) = with.first() else {
            bail!("{name}: `composes-with: {pattern}` matches no kit file")
        };
        parts.push(first.clone());
    }
    parts.push(name.to_string());
    Ok(parts)
}

fn composed_module(parts: &[String]) -> Result<(Composed, naga::Module, naga::valid::ModuleInfo)> {
    let refs: Vec<&str> = parts.iter().map(String::as_str).collect();
    let composed = super::compose_parts(&refs)?;
    let (module, info) = validate::naga_module(&composed)?;
    Ok((composed, module, info))
}

/// The stages that use each binding (by group, binding) of the file `name`, over every
/// composition of the kit that includes it and has entry points.
fn stages_used(name: &str, all: &[Reflected]) -> BTreeMap<(u32, u32), wgpu::ShaderStages> {
    let mut out: BTreeMap<(u32, u32), wgpu::ShaderStages> = BTreeMap::new();
    for r in all {
        if !r.has_entry_points || !r.composed.parts.iter().any(|(_, f)| f == name) {
            continue;
        }
        for b in &r.bindings {
            *out.entry((b.group, b.binding))
                .or_insert(wgpu::ShaderStages::NONE) |= b.stages;
        }
    }
    out
}

fn kind_word(kind: ModuleKind) -> &'static str {
    match kind {
        ModuleKind::Library => "library",
        ModuleKind::Bindings => "bindings",
        ModuleKind::Pass => "pass",
    }
}

fn code_list(items: &[String]) -> String {
    if items.is_empty() {
        "none".into()
    } else {
        items
            .iter()
            .map(|i| format!("`{i}`"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// One module's section.
fn section(out: &mut String, name: &str, all: &[Reflected]) -> Result<()> {
    let text = super::source(name)?;
    let header = super::header(name)?;
    let path = super::display_path(name);
    let declared = Declared::of(text);
    let parts = reflected_parts(name)?;
    let (_, module, info) = composed_module(&parts)?;
    let bindings =
        reflect::module_bindings(&module, &info).with_context(|| format!("{path}: reflection"))?;
    let mut layouter = naga::proc::Layouter::default();
    layouter
        .update(module.to_ctx())
        .with_context(|| format!("{path}: layout"))?;

    let (purpose, paper) = header_text(name, text);
    let _ = writeln!(out, "### `{path}`\n");
    if !purpose.is_empty() {
        let _ = writeln!(out, "{purpose}\n");
    }
    let _ = writeln!(out, "- kind: {}", kind_word(header.kind));
    if !paper.is_empty() {
        let _ = writeln!(out, "- paper: {paper}");
    }
    let _ = writeln!(out, "- requires: {}", code_list(&header.requires));
    if !header.composes_with.is_empty() {
        let _ = writeln!(
            out,
            "- composes with: {} (reflected with `{}` before it)",
            code_list(&header.composes_with),
            parts[0]
        );
    }
    out.push('\n');

    entry_points(out, &module, &declared);
    definitions(out, &module, &layouter, &declared);
    bindings_table(out, name, &module, &bindings, &declared, all);
    Ok(())
}

/// The entry points `declared` names, with a vertex entry point's inputs.
fn entry_points(out: &mut String, module: &naga::Module, declared: &Declared) {
    let entry_points: Vec<&naga::EntryPoint> = module
        .entry_points
        .iter()
        .filter(|e| declared.functions.contains(&e.name))
        .collect();
    if !entry_points.is_empty() {
        let _ = writeln!(out, "Entry points:\n");
        for ep in &entry_points {
            let mut attr = format!("@{}", stage_name(ep.stage));
            if ep.stage == naga::ShaderStage::Compute {
                let [x, y, z] = ep.workgroup_size;
                let _ = write!(attr, " @workgroup_size({x}, {y}, {z})");
            }
            let _ = writeln!(
                out,
                "- `{attr} {}`",
                signature(module, &ep.name, &ep.function)
            );
            if ep.stage != naga::ShaderStage::Vertex {
                continue;
            }
            let mut inputs = Vec::new();
            for arg in &ep.function.arguments {
                match (&arg.binding, &module.types[arg.ty].inner) {
                    (Some(naga::Binding::Location { location, .. }), _) => {
                        inputs.push((*location, arg.name.clone().unwrap_or_default(), arg.ty))
                    }
                    (None, naga::TypeInner::Struct { members, .. }) => {
                        for m in members {
                            if let Some(naga::Binding::Location { location, .. }) = &m.binding {
                                inputs.push((*location, m.name.clone().unwrap_or_default(), m.ty));
                            }
                        }
                    }
                    _ => {}
                }
            }
            inputs.sort_by_key(|i| i.0);
            if !inputs.is_empty() {
                let _ = writeln!(
                    out,
                    "\n  | @location | input | type | vertex format |\n  |---|---|---|---|"
                );
                for (location, input, ty) in inputs {
                    let _ = writeln!(
                        out,
                        "  | {location} | `{input}` | `{}` | `{}` |",
                        type_string(module, ty),
                        vertex_format(module, ty)
                    );
                }
                out.push('\n');
            }
        }
        if !out.ends_with("\n\n") {
            out.push('\n');
        }
    }
}

/// The functions, structs, overrides and constants `declared` names.
fn definitions(
    out: &mut String,
    module: &naga::Module,
    layouter: &naga::proc::Layouter,
    declared: &Declared,
) {
    // Functions.
    let functions: Vec<String> = module
        .functions
        .iter()
        .filter_map(|(_, f)| {
            let n = f.name.as_ref()?;
            declared
                .functions
                .contains(n)
                .then(|| signature(module, n, f))
        })
        .collect();
    if !functions.is_empty() {
        let _ = writeln!(out, "Functions:\n");
        for f in functions {
            let _ = writeln!(out, "- `{f}`");
        }
        out.push('\n');
    }

    // Structs.
    for (handle, ty) in module.types.iter() {
        let (Some(struct_name), naga::TypeInner::Struct { members, span }) = (&ty.name, &ty.inner)
        else {
            continue;
        };
        if !declared.structs.contains(struct_name) {
            continue;
        }
        let io = members.iter().any(|m| m.binding.is_some());
        if io {
            let _ = writeln!(
                out,
                "Struct `{struct_name}` (stage inputs and outputs):\n\n| member | type | attribute |\n|---|---|---|"
            );
            for m in members {
                let _ = writeln!(
                    out,
                    "| `{}` | `{}` | {} |",
                    m.name.as_deref().unwrap_or("_"),
                    type_string(module, m.ty),
                    m.binding
                        .as_ref()
                        .map(|b| format!("`{}`", binding_attribute(b)))
                        .unwrap_or_else(|| "-".into())
                );
            }
        } else {
            let _ = writeln!(
                out,
                "Struct `{struct_name}`: {span} bytes, align {}:\n\n| member | type | offset | size |\n|---|---|---|---|",
                layouter[handle].alignment
            );
            for m in members {
                let _ = writeln!(
                    out,
                    "| `{}` | `{}` | {} | {} |",
                    m.name.as_deref().unwrap_or("_"),
                    type_string(module, m.ty),
                    m.offset,
                    layouter[m.ty].size
                );
            }
        }
        out.push('\n');
    }

    // Overrides and constants.
    let overrides: Vec<String> = module
        .overrides
        .iter()
        .filter_map(|(_, o)| {
            let n = o.name.as_ref()?;
            declared.overrides.contains(n).then(|| {
                let default = o
                    .init
                    .map(|e| format!(" = {}", value(module, e)))
                    .unwrap_or_else(|| " (no default: set at pipeline creation)".into());
                format!("`override {n}: {}{default}`", type_string(module, o.ty))
            })
        })
        .collect();
    let constants: Vec<String> = module
        .constants
        .iter()
        .filter_map(|(_, c)| {
            let n = c.name.as_ref()?;
            declared.constants.contains(n).then(|| {
                format!(
                    "`const {n}: {} = {}`",
                    type_string(module, c.ty),
                    value(module, c.init)
                )
            })
        })
        .collect();
    for (title, items) in [
        ("Pipeline-overridable constants", overrides),
        ("Constants", constants),
    ] {
        if !items.is_empty() {
            let _ = writeln!(out, "{title}:\n");
            for i in items {
                let _ = writeln!(out, "- {i}");
            }
            out.push('\n');
        }
    }
}

/// The bindings of the variables `declared` names, with the stages that use them in `all`.
fn bindings_table(
    out: &mut String,
    name: &str,
    module: &naga::Module,
    bindings: &[Binding],
    declared: &Declared,
    all: &[Reflected],
) {
    let own: Vec<&Binding> = bindings
        .iter()
        .filter(|b| declared.vars.contains(&b.name))
        .collect();
    if own.is_empty() {
        let _ = writeln!(out, "Bindings: none.\n");
    } else {
        let used = stages_used(name, all);
        let _ = writeln!(
            out,
            "Bindings:\n\n| group | binding | name | type | kind | min_binding_size | stages used |\n|---|---|---|---|---|---|---|"
        );
        for b in own {
            let ty = module
                .global_variables
                .iter()
                .find(|(_, v)| v.name.as_deref() == Some(b.name.as_str()))
                .map(|(_, v)| type_string(module, v.ty))
                .unwrap_or_else(|| b.ty.clone());
            let _ = writeln!(
                out,
                "| {} | {} | `{}` | `{ty}` | {} | {} | {} |",
                b.group,
                b.binding,
                b.name,
                kind_text(&b.kind),
                b.min_size
                    .map(|s| s.to_string())
                    .unwrap_or_else(|| "-".into()),
                stages_text(
                    used.get(&(b.group, b.binding))
                        .copied()
                        .unwrap_or(wgpu::ShaderStages::NONE)
                )
            );
        }
        out.push('\n');
    }
}

/// One composition of the kit, reflected.
struct Reflected {
    composed: Composed,
    bindings: Vec<Binding>,
    has_entry_points: bool,
}

/// Every composition of the kit (`kit::compositions`), reflected.
fn all_compositions() -> Result<Vec<Reflected>> {
    let mut out = Vec::new();
    for parts in super::compositions()? {
        let (composed, module, info) = composed_module(&parts)?;
        out.push(Reflected {
            bindings: reflect::module_bindings(&module, &info)?,
            has_entry_points: !module.entry_points.is_empty(),
            composed,
        });
    }
    Ok(out)
}

/// `docs/kit_reference.md`.
pub fn markdown() -> Result<String> {
    let all = all_compositions()?;
    let mut out = String::new();
    out.push_str(
        "# Kit reference\n\n\
         Generated from the WGSL by naga (`harness/src/kit/reference_doc.rs`); do not edit: \
         `tests/kit_reference.rs` checks it is up to date, and \
         `CSSM_BLESS=1 cargo test --profile ci --test kit_reference` rewrites it (and \
         `examples/web/layouts.json`). Each module is reflected composed with what it \
         `requires:` (and, where it `composes-with:` others, after the first file they match); \
         only what the file itself defines is listed. Struct offsets and sizes are WGSL's \
         (host-shareable layout); structs of stage inputs and outputs list their attributes \
         instead. Binding stages are those whose entry points use the binding, \
         over every composition of the kit that includes the module. Part 1 is the kit \
         (`wgsl/`, what an engine copies), part 2 the harness's own modules \
         (`harness/wgsl/`, examples of kit use). Conventions, pipeline state and the paper's \
         equations are in each file's header.\n\n",
    );
    let names: Vec<&str> = super::files().map(|(n, _)| n).collect();
    let mut kit: Vec<&str> = names
        .iter()
        .copied()
        .filter(|n| !n.starts_with("harness/"))
        .collect();
    let mut harness: Vec<&str> = names
        .iter()
        .copied()
        .filter(|n| n.starts_with("harness/"))
        .collect();
    kit.sort();
    harness.sort();
    for (title, list) in [
        ("Part 1: the kit (`wgsl/`)", &kit),
        ("Part 2: the harness's modules (`harness/wgsl/`)", &harness),
    ] {
        let _ = writeln!(out, "## {title}\n");
        let _ = writeln!(
            out,
            "| module | kind | requires | composes with |\n|---|---|---|---|"
        );
        for name in list.iter() {
            let header = super::header(name)?;
            let _ = writeln!(
                out,
                "| [`{}`](#{}) | {} | {} | {} |",
                super::display_path(name),
                anchor(&super::display_path(name)),
                kind_word(header.kind),
                code_list(&header.requires),
                if header.composes_with.is_empty() {
                    "-".to_string()
                } else {
                    code_list(&header.composes_with)
                }
            );
        }
        out.push('\n');
        for name in list.iter() {
            section(&mut out, name, &all)?;
        }
    }
    while out.ends_with("\n\n") {
        out.pop();
    }
    Ok(out)
}

/// GitHub's heading anchor for a heading that is `path` in backticks.
fn anchor(path: &str) -> String {
    path.chars()
        .filter_map(|c| match c {
            'a'..='z' | '0'..='9' | '_' | '-' => Some(c),
            'A'..='Z' => Some(c.to_ascii_lowercase()),
            ' ' => Some('-'),
            _ => None,
        })
        .collect()
}
