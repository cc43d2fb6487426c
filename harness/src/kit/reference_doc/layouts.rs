//! `examples/web/layouts.json`: the byte layout of every struct that a uniform or storage
//! binding of the kit or of the web example's shaders holds, as naga lays it out, for the page's
//! JavaScript to write its buffers by (instead of hand-written offsets).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use anyhow::{bail, Context as _, Result};

use super::wgsl_text::Declared;
use crate::kit::{self, validate};

/// The layout of one struct: size, alignment, member offsets in declaration order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StructLayout {
    /// The file that defines it, from the repository root.
    pub file: String,
    pub size: u32,
    pub align: u32,
    pub members: Vec<(String, u32)>,
}

/// The files whose buffer structs the web example fills: the kit, the page's own shaders and the
/// harness's probe.
fn web_file(file: &str) -> bool {
    !file.contains('/') || file.starts_with("examples/web/") || file == "harness/probe_points.wgsl"
}

/// Every struct that a uniform or storage binding holds (directly, or as the element of a
/// runtime-sized array) in the kit's compositions and the web example's shaders, defined in a
/// file the web example uses (see `web_file`), by name.
pub fn buffer_struct_layouts() -> Result<BTreeMap<String, StructLayout>> {
    let mut out: BTreeMap<String, StructLayout> = BTreeMap::new();
    for (name, composed) in validate::all_composed()? {
        let (module, _) = validate::naga_module(&composed)?;
        let mut layouter = naga::proc::Layouter::default();
        layouter
            .update(module.to_ctx())
            .with_context(|| format!("{name}: layout"))?;
        for (_, var) in module.global_variables.iter() {
            if var.binding.is_none()
                || !matches!(
                    var.space,
                    naga::AddressSpace::Uniform | naga::AddressSpace::Storage { .. }
                )
            {
                continue;
            }
            let ty = match module.types[var.ty].inner {
                naga::TypeInner::Array { base, .. } => base,
                _ => var.ty,
            };
            let t = &module.types[ty];
            let (Some(struct_name), naga::TypeInner::Struct { members, span }) =
                (&t.name, &t.inner)
            else {
                continue;
            };
            let Some((_, file)) = composed.parts.iter().find(|(_, f)| {
                let text = kit::source(f).ok().or_else(|| {
                    validate::EXTERNAL_SHADERS
                        .iter()
                        .find(|e| e.name == f.as_str())
                        .map(|e| e.text)
                });
                text.is_some_and(|t| Declared::of(t).structs.contains(struct_name))
            }) else {
                continue;
            };
            if !web_file(file) {
                continue;
            }
            let layout = StructLayout {
                file: kit::display_path(file),
                size: *span,
                align: layouter[ty].alignment * 1,
                members: members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect(),
            };
            if let Some(seen) = out.get(struct_name) {
                if *seen != layout {
                    bail!("struct {struct_name} has two layouts: {seen:?} and {layout:?} ({name})");
                }
            } else {
                out.insert(struct_name.clone(), layout);
            }
        }
    }
    Ok(out)
}

/// `examples/web/layouts.json`: `{ "Struct": { "file", "size", "align", "members": { "member":
/// offset } } }`, structs by name, members in declaration order.
pub fn web_layouts_json() -> Result<String> {
    let layouts = buffer_struct_layouts()?;
    let mut out = String::from("{\n");
    let count = layouts.len();
    for (i, (name, l)) in layouts.iter().enumerate() {
        let members: Vec<String> = l
            .members
            .iter()
            .map(|(m, o)| format!("{}: {o}", serde_json::to_string(m).unwrap_or_default()))
            .collect();
        let _ = write!(
            out,
            "  {}: {{ \"file\": {}, \"size\": {}, \"align\": {}, \"members\": {{ {} }} }}",
            serde_json::to_string(name)?,
            serde_json::to_string(&l.file)?,
            l.size,
            l.align,
            members.join(", ")
        );
        out.push_str(if i + 1 < count { ",\n" } else { "\n" });
    }
    out.push_str("}\n");
    Ok(out)
}
