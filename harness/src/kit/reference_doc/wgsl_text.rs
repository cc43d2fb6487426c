//! What the kit reference reads from a file's own text (the names it declares) and how it spells
//! what naga reflects: WGSL types, attributes, signatures, constant values, WebGPU's words for
//! binding kinds, stages and vertex formats.

use std::fmt::Write as _;

use naga::common::wgsl::{TryToWgsl, TypeContext};

use crate::kit::reflect::{BindingKind, SampleType};

/// The names a file declares at module scope (and, harmlessly, inside functions: only names
/// naga also finds at module scope are reported), by keyword, from its own text.
#[derive(Default, Debug)]
pub(super) struct Declared {
    pub(super) functions: Vec<String>,
    pub(super) structs: Vec<String>,
    pub(super) overrides: Vec<String>,
    pub(super) constants: Vec<String>,
    pub(super) vars: Vec<String>,
}

impl Declared {
    pub(super) fn of(text: &str) -> Declared {
        let code: String = text
            .lines()
            .map(|l| l.split("//").next().unwrap_or(""))
            .collect::<Vec<_>>()
            .join("\n");
        let chars: Vec<char> = code.chars().collect();
        let is_ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
        let mut out = Declared::default();
        let mut i = 0;
        while i < chars.len() {
            if !is_ident(chars[i]) || (i > 0 && is_ident(chars[i - 1])) {
                i += 1;
                continue;
            }
            let start = i;
            while i < chars.len() && is_ident(chars[i]) {
                i += 1;
            }
            let word: String = chars[start..i].iter().collect();
            let list = match word.as_str() {
                "fn" => &mut out.functions,
                "struct" => &mut out.structs,
                "override" => &mut out.overrides,
                "const" => &mut out.constants,
                "var" => &mut out.vars,
                _ => continue,
            };
            let mut j = i;
            while j < chars.len() && chars[j].is_whitespace() {
                j += 1;
            }
            if word == "var" && chars.get(j) == Some(&'<') {
                while j < chars.len() && chars[j] != '>' {
                    j += 1;
                }
                j += 1;
                while j < chars.len() && chars[j].is_whitespace() {
                    j += 1;
                }
            }
            let name_start = j;
            while j < chars.len() && is_ident(chars[j]) {
                j += 1;
            }
            if j > name_start {
                list.push(chars[name_start..j].iter().collect());
            }
            i = j.max(i);
        }
        out
    }
}

/// The WGSL spelling of a type, with the kit's short vector and matrix names (`vec3f`).
pub(super) fn type_string(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    let mut s = module.to_ctx().type_to_string(ty);
    for (long, short) in [
        ("<f32>", "f"),
        ("<u32>", "u"),
        ("<i32>", "i"),
        ("<f16>", "h"),
    ] {
        for shape in [
            "vec2", "vec3", "vec4", "mat2x2", "mat2x3", "mat2x4", "mat3x2", "mat3x3", "mat3x4",
            "mat4x2", "mat4x3", "mat4x4",
        ] {
            s = s.replace(&format!("{shape}{long}"), &format!("{shape}{short}"));
        }
    }
    s
}

/// `@location(0)`, `@builtin(position)`, with `@interpolate(flat)` where it is not the default.
pub(super) fn binding_attribute(binding: &naga::Binding) -> String {
    match binding {
        naga::Binding::BuiltIn(b) => {
            format!("@builtin({})", b.try_to_wgsl().unwrap_or("?"))
        }
        naga::Binding::Location {
            location,
            interpolation,
            blend_src,
            ..
        } => {
            let mut s = format!("@location({location})");
            if let Some(src) = blend_src {
                let _ = write!(s, " @blend_src({src})");
            }
            if *interpolation == Some(naga::Interpolation::Flat) {
                s.push_str(" @interpolate(flat)");
            }
            s
        }
    }
}

/// `fn name(a: T, @location(0) b: U) -> R`, as naga reads the declaration.
pub(super) fn signature(module: &naga::Module, name: &str, function: &naga::Function) -> String {
    let args: Vec<String> = function
        .arguments
        .iter()
        .map(|a| {
            let attr = a
                .binding
                .as_ref()
                .map(|b| format!("{} ", binding_attribute(b)))
                .unwrap_or_default();
            format!(
                "{attr}{}: {}",
                a.name.as_deref().unwrap_or("_"),
                type_string(module, a.ty)
            )
        })
        .collect();
    let mut s = format!("fn {name}({})", args.join(", "));
    if let Some(result) = &function.result {
        let attr = result
            .binding
            .as_ref()
            .map(|b| format!("{} ", binding_attribute(b)))
            .unwrap_or_default();
        let _ = write!(s, " -> {attr}{}", type_string(module, result.ty));
    }
    s
}

/// A constant expression's value as WGSL would write it, where it is a literal (or a vector of
/// literals).
pub(super) fn value(module: &naga::Module, expr: naga::Handle<naga::Expression>) -> String {
    match &module.global_expressions[expr] {
        naga::Expression::Literal(l) => match *l {
            naga::Literal::F32(v) => format!("{v:?}"),
            naga::Literal::F64(v) | naga::Literal::AbstractFloat(v) => format!("{v:?}"),
            naga::Literal::U32(v) => format!("{v}u"),
            naga::Literal::I32(v) => format!("{v}i"),
            naga::Literal::AbstractInt(v) => format!("{v}"),
            naga::Literal::Bool(v) => format!("{v}"),
            other => format!("{other:?}"),
        },
        naga::Expression::Compose { ty, components } => format!(
            "{}({})",
            type_string(module, *ty),
            components
                .iter()
                .map(|c| value(module, *c))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        naga::Expression::ZeroValue(ty) => format!("{}()", type_string(module, *ty)),
        naga::Expression::Splat { size, value: v } => {
            format!("vec{}({})", *size as u8, value(module, *v))
        }
        other => format!("({other:?})"),
    }
}

/// The WebGPU vertex format of a vertex input's type, where it has one.
pub(super) fn vertex_format(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    let (scalar, count) = match module.types[ty].inner {
        naga::TypeInner::Scalar(s) => (s, 1),
        naga::TypeInner::Vector { size, scalar } => (scalar, size as u8),
        _ => return "-".into(),
    };
    let base = match (scalar.kind, scalar.width) {
        (naga::ScalarKind::Float, 4) => "float32",
        (naga::ScalarKind::Float, 2) => "float16",
        (naga::ScalarKind::Uint, 4) => "uint32",
        (naga::ScalarKind::Sint, 4) => "sint32",
        _ => return "-".into(),
    };
    if count == 1 {
        base.to_string()
    } else {
        format!("{base}x{count}")
    }
}

pub(super) fn stage_name(stage: naga::ShaderStage) -> &'static str {
    match stage {
        naga::ShaderStage::Vertex => "vertex",
        naga::ShaderStage::Fragment => "fragment",
        naga::ShaderStage::Compute => "compute",
        _ => "other",
    }
}

/// A binding's kind in the words of WebGPU's `GPUBindGroupLayoutEntry` (wgpu's are the same).
pub(super) fn kind_text(kind: &BindingKind) -> String {
    let view = |v: &wgpu::TextureViewDimension| match v {
        wgpu::TextureViewDimension::D1 => "1d",
        wgpu::TextureViewDimension::D2 => "2d",
        wgpu::TextureViewDimension::D2Array => "2d-array",
        wgpu::TextureViewDimension::Cube => "cube",
        wgpu::TextureViewDimension::CubeArray => "cube-array",
        wgpu::TextureViewDimension::D3 => "3d",
    };
    match kind {
        BindingKind::Uniform => "buffer: uniform".into(),
        BindingKind::Storage { read_only: true } => "buffer: read-only-storage".into(),
        BindingKind::Storage { read_only: false } => "buffer: storage".into(),
        BindingKind::Texture {
            sample,
            view: v,
            multisampled,
        } => {
            let sample = match sample {
                SampleType::Float { filterable: true } => "float",
                SampleType::Float { filterable: false } => "unfilterable-float",
                SampleType::Depth => "depth",
                SampleType::Sint => "sint",
                SampleType::Uint => "uint",
            };
            let ms = if *multisampled { ", multisampled" } else { "" };
            format!("texture: {sample}, {}{ms}", view(v))
        }
        BindingKind::StorageTexture { format, view: v } => {
            format!("storage texture: {format:?}, {}", view(v))
        }
        BindingKind::Sampler { comparison: true } => "sampler: comparison".into(),
        BindingKind::Sampler { comparison: false } => "sampler: filtering".into(),
    }
}

pub(super) fn stages_text(stages: wgpu::ShaderStages) -> String {
    let mut out = Vec::new();
    for (flag, name) in [
        (wgpu::ShaderStages::VERTEX, "vertex"),
        (wgpu::ShaderStages::FRAGMENT, "fragment"),
        (wgpu::ShaderStages::COMPUTE, "compute"),
    ] {
        if stages.contains(flag) {
            out.push(name);
        }
    }
    if out.is_empty() {
        "-".into()
    } else {
        out.join(", ")
    }
}

/// The header's purpose (its lines before `Paper:`, `requires:`, ...) and its `Paper:` line.
pub(super) fn header_text(name: &str, text: &str) -> (String, String) {
    let mut purpose = Vec::new();
    let mut paper = Vec::new();
    let mut section = 0; // 0: purpose, 1: paper, 2: past both
    for raw in text.lines().skip(1) {
        let Some(body) = raw.strip_prefix("//") else {
            break;
        };
        let continued = body.starts_with("   ");
        let body = body.trim();
        if body.starts_with("Paper:") {
            section = 1;
            paper.push(body.trim_start_matches("Paper:").trim().to_string());
            continue;
        }
        let field = ["requires:", "composes-with:", "pipeline:", "conventions:"]
            .iter()
            .any(|f| body.starts_with(f));
        if field || (section == 1 && !continued) {
            section = 2;
        }
        match section {
            0 => purpose.push(body.to_string()),
            1 => paper.push(body.to_string()),
            _ => {}
        }
    }
    let purpose = purpose.join(" ");
    let file = name.rsplit('/').next().unwrap_or(name);
    let purpose = purpose
        .split_once(": ")
        .filter(|(head, _)| head.ends_with(file))
        .map(|(_, rest)| rest.to_string())
        .unwrap_or(purpose);
    // "library. What it is" (the kind is stated beside it): the sentence after the kind.
    let purpose = match purpose.split_once(". ") {
        Some((kind, rest))
            if ["library", "bindings", "pass"]
                .iter()
                .any(|k| kind.starts_with(k) && kind.len() < 32) =>
        {
            rest.to_string()
        }
        _ => purpose,
    };
    (purpose, paper.join(" "))
}
