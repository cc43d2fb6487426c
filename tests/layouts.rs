//! Every Rust struct that mirrors a WGSL one is registered and checked: the uniform blocks and
//! instance data of `cssm::layouts::all()` (checked against naga's layout by
//! tests/kit_validation.rs) and the vertex streams of `cssm::layouts::streams()` (checked here
//! against the entry points' inputs: location, format, offset, stride). A `#[repr(C)]` struct
//! in harness/src that is in neither list fails.

use std::collections::BTreeMap;
use std::path::Path;

use cssm::kit::{self, validate};

/// Every `#[repr(C)]` struct of harness/src, by name, with its file.
fn repr_c_structs() -> Vec<(String, String)> {
    fn walk(dir: &Path, out: &mut Vec<(String, String)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let text = std::fs::read_to_string(&p).unwrap();
                let lines: Vec<&str> = text.lines().collect();
                for (i, l) in lines.iter().enumerate() {
                    // `#[repr(C)]` and `#[repr(C, align(16))]` alike.
                    let l = l.trim();
                    if !(l.starts_with("#[repr(C)") || l.starts_with("#[repr(C,")) {
                        continue;
                    }
                    let decl = lines[i + 1..]
                        .iter()
                        .find(|l| l.contains("struct "))
                        .expect("a struct after #[repr(C)]");
                    let name = decl
                        .split("struct ")
                        .nth(1)
                        .unwrap()
                        .split(|c: char| !c.is_alphanumeric() && c != '_')
                        .next()
                        .unwrap()
                        .to_string();
                    out.push((name, p.display().to_string()));
                }
            }
        }
    }
    let mut out = Vec::new();
    walk(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("harness/src"),
        &mut out,
    );
    out
}

#[test]
fn every_repr_c_struct_is_a_registered_mirror() {
    let structs = repr_c_structs();
    assert!(
        structs.len() >= 12,
        "found {} #[repr(C)] structs",
        structs.len()
    );
    let registered: Vec<String> = cssm::layouts::all()
        .iter()
        .map(|m| m.rust.to_string())
        .chain(cssm::layouts::streams().iter().map(|s| s.rust.to_string()))
        .collect();
    let missing: Vec<String> = structs
        .iter()
        .filter(|(name, _)| {
            !registered
                .iter()
                .any(|r| r == name || r.starts_with(&format!("{name} ")))
        })
        .map(|(name, file)| format!("{name} ({file})"))
        .collect();
    assert!(
        missing.is_empty(),
        "#[repr(C)] structs with no mirror in cssm::layouts (add one beside the type and list it in layouts.rs):\n{}",
        missing.join("\n")
    );
}

/// The format wgpu reads for a naga vertex input type.
fn format_of(module: &naga::Module, ty: naga::Handle<naga::Type>) -> wgpu::VertexFormat {
    use naga::{ScalarKind as K, TypeInner as T, VectorSize as S};
    match &module.types[ty].inner {
        T::Scalar(s) if s.kind == K::Float && s.width == 4 => wgpu::VertexFormat::Float32,
        T::Vector { size, scalar } if scalar.kind == K::Float && scalar.width == 4 => match size {
            S::Bi => wgpu::VertexFormat::Float32x2,
            S::Tri => wgpu::VertexFormat::Float32x3,
            S::Quad => wgpu::VertexFormat::Float32x4,
        },
        other => panic!("vertex input of type {other:?} is not mapped here"),
    }
}

/// (location -> format) of the vertex inputs of entry point `entry`, arguments and struct
/// members alike.
fn inputs(module: &naga::Module, entry: &str) -> BTreeMap<u32, wgpu::VertexFormat> {
    let ep = module
        .entry_points
        .iter()
        .find(|e| e.name == entry)
        .unwrap_or_else(|| panic!("no entry point {entry}"));
    let mut out = BTreeMap::new();
    for arg in &ep.function.arguments {
        match (&arg.binding, &module.types[arg.ty].inner) {
            (Some(naga::Binding::Location { location, .. }), _) => {
                out.insert(*location, format_of(module, arg.ty));
            }
            (None, naga::TypeInner::Struct { members, .. }) => {
                for m in members {
                    if let Some(naga::Binding::Location { location, .. }) = &m.binding {
                        out.insert(*location, format_of(module, m.ty));
                    }
                }
            }
            _ => {}
        }
    }
    out
}

#[test]
fn vertex_streams_match_their_entry_points_inputs() {
    let streams = cssm::layouts::streams();
    assert!(streams.len() >= 5);
    for s in &streams {
        let composed = kit::compose_parts(s.parts).unwrap();
        let (module, _) = validate::naga_module(&composed).unwrap();
        let wanted = inputs(&module, s.entry);
        let given: BTreeMap<u32, (wgpu::VertexFormat, u64)> = s
            .layout
            .attributes
            .iter()
            .map(|a| (a.shader_location, (a.format, a.offset)))
            .collect();
        assert_eq!(
            s.layout.array_stride as usize, s.size,
            "{}: stride {} but the Rust type is {} bytes",
            s.rust, s.layout.array_stride, s.size
        );
        for (location, format) in &wanted {
            let (f, offset) = given.get(location).unwrap_or_else(|| {
                panic!(
                    "{}: {} reads @location({location}), which the layout lacks",
                    s.rust, s.entry
                )
            });
            assert_eq!(
                f, format,
                "{}: @location({location}) of {}",
                s.rust, s.entry
            );
            let field = s
                .fields
                .iter()
                .find(|(l, _)| l == location)
                .unwrap_or_else(|| panic!("{}: no Rust field for @location({location})", s.rust));
            assert_eq!(
                *offset as usize, field.1,
                "{}: @location({location}) at offset {offset} in the layout, the Rust field at {}",
                s.rust, field.1
            );
        }
        assert_eq!(
            wanted.len(),
            given.len(),
            "{}: {} reads {} locations, the layout gives {}",
            s.rust,
            s.entry,
            wanted.len(),
            given.len()
        );
    }
}
