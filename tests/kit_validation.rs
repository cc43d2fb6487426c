//! Every WGSL file of the kit, alone and in every composition its header names (receivers with
//! every method's visibility module, pass modules with every caster source), validates with naga
//! and compiles with Tint; every header carries the fields the kit promises; the Rust structs that
//! mirror WGSL ones match naga's layout. (What each module defines and binds, with struct
//! layouts, is reflected into docs/kit_reference.md, checked by tests/kit_reference.rs.)

use std::collections::BTreeMap;

use cssm::kit::{self, validate};

fn out_dir(sub: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(sub);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn kit_has_the_modules_the_issues_name() {
    let names: Vec<&str> = kit::files().map(|(n, _)| n).collect();
    for required in [
        "translucency.wgsl",
        "stochastic_hash.wgsl",
        "caster_mesh.wgsl",
        "caster_particles.wgsl",
        "cssm2_copy_depth.wgsl",
        "cssm2_translucent.wgsl",
        "cssm2_lookup.wgsl",
        "visibility_cssm2.wgsl",
        "shadow_receiver.wgsl",
        "harness/lit_surface.wgsl",
        "harness/probe_points.wgsl",
    ] {
        assert!(
            names.contains(&required),
            "{required} is missing; kit has {names:?}"
        );
    }
    // wgsl/ is exactly what engines copy, the kit's VERSION with it: the harness's own modules
    // live in harness/wgsl/.
    let kit_dir = validate::repo_root().join("wgsl");
    for entry in std::fs::read_dir(&kit_dir).unwrap() {
        let path = entry.unwrap().path();
        assert!(
            path.extension().is_some_and(|e| e == "wgsl") || path.ends_with("VERSION"),
            "wgsl/ holds only kit modules, found {}",
            path.display()
        );
    }
}

#[test]
fn every_header_is_complete_and_library_modules_bind_nothing() {
    let (mut kit_header_lines, mut kit_code_lines) = (0, 0);
    for (name, header) in kit::all_headers().expect("headers parse") {
        let path = kit::display_path(&name);
        assert!(
            header.spdx.contains("MIT") && header.spdx.contains("Apache-2.0"),
            "{path}: SPDX must be permissive (MIT OR Apache-2.0), is {:?}",
            header.spdx
        );
        let source = kit::source(&name).unwrap();
        let head: String = source
            .lines()
            .take_while(|l| l.starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n");
        assert!(
            head.contains("Paper:"),
            "{path}: header names no paper section or equation"
        );
        assert!(
            head.contains("conventions:"),
            "{path}: header states no conventions"
        );
        // Headers stay shorter than the code they describe.
        let code_lines = source
            .lines()
            .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with("//"))
            .count();
        let header_lines = head.lines().count();
        assert!(
            header_lines <= code_lines.max(12) + 12,
            "{path}: a {header_lines}-line header over {code_lines} lines of code"
        );
        // What a module defines and binds is reflected (docs/kit_reference.md), not restated.
        for field in ["provides:", "bindings:"] {
            assert!(
                !head
                    .lines()
                    .any(|l| l.trim_start_matches('/').trim().starts_with(field)),
                "{path}: the header has a `{field}` block; docs/kit_reference.md reflects it"
            );
        }
        if !name.starts_with("harness/") {
            kit_header_lines += header_lines;
            kit_code_lines += code_lines;
        }
        if header.kind == kit::ModuleKind::Library {
            let code: String = source
                .lines()
                .filter(|l| !l.trim_start().starts_with("//"))
                .collect();
            assert!(
                !code.contains("@group("),
                "{path}: a library module must not declare bindings"
            );
        }
        kit::composition_order(&name).expect("requires resolve");
    }
    // The kit's headers together: at most 0.6 of its code (issue 18: purpose, paper, requires,
    // pipeline state and conventions; measured results live in docs/).
    assert!(
        kit_header_lines * 10 <= kit_code_lines * 6,
        "wgsl/: {kit_header_lines} header lines over {kit_code_lines} lines of code (at most 0.6)"
    );
}

#[test]
fn receivers_and_caster_passes_compose_with_every_partner() {
    let compositions = kit::compositions().expect("compositions");
    let visibility = kit::matching("visibility_*.wgsl");
    let sources = kit::matching("caster_*.wgsl");
    assert!(visibility.len() >= 5, "{visibility:?}");
    assert_eq!(sources, ["caster_mesh.wgsl", "caster_particles.wgsl"]);
    for receiver in ["harness/lit_surface.wgsl", "harness/probe_points.wgsl"] {
        for v in &visibility {
            assert!(
                compositions.contains(&vec![v.clone(), receiver.to_string()]),
                "{receiver} is not composed with {v}"
            );
        }
    }
    for pass in ["cssm2_translucent.wgsl", "stochastic_depth.wgsl"] {
        for s in &sources {
            assert!(compositions.contains(&vec![s.clone(), pass.to_string()]));
        }
    }
}

#[test]
fn every_module_validates_with_naga_and_emits_all_backends() {
    let dir = out_dir("naga");
    let mut failures = Vec::new();
    for (name, composed) in validate::all_composed().expect("compose") {
        match validate::naga_check_composed(&composed) {
            Ok(report) => {
                let last = name.rsplit('+').next().unwrap();
                // A kit file by its header; an external one (an example's, cssm-kit/three's node
                // functions) by the same header parser over its own text.
                let header = kit::header(last).ok().or_else(|| {
                    validate::EXTERNAL_SHADERS
                        .iter()
                        .find(|e| e.name == last)
                        .and_then(|e| kit::parse_header(last, e.text).ok())
                });
                let is_pass = header.is_none_or(|h| h.kind == kit::ModuleKind::Pass);
                if is_pass {
                    assert!(
                        !report.entry_points.is_empty(),
                        "{name}: pass module without entry points"
                    );
                    // GLSL ES 310 and 450 core for each entry point.
                    assert_eq!(
                        report
                            .outputs
                            .iter()
                            .filter(|(f, _)| f.ends_with(".glsl"))
                            .count(),
                        2 * report.entry_points.len()
                    );
                }
                for (file, text) in &report.outputs {
                    assert!(!text.is_empty(), "{name}: empty backend output {file}");
                    std::fs::write(dir.join(file), text).unwrap();
                }
            }
            Err(e) => failures.push(format!("{e:#}")),
        }
    }
    assert!(
        failures.is_empty(),
        "naga rejected kit modules:\n{}",
        failures.join("\n\n")
    );
}

#[test]
fn naga_failures_name_the_file_and_line() {
    let composed = kit::Composed {
        name: "broken.wgsl".into(),
        source: "fn f() -> f32 {\n  return undefined_thing;\n}\n".into(),
        parts: vec![(1, "broken.wgsl".into())],
    };
    let err = validate::naga_module(&composed).unwrap_err().to_string();
    assert!(err.starts_with("wgsl/broken.wgsl:2"), "{err}");
    assert!(err.contains("undefined_thing"), "{err}");
}

/// naga's layout of every named struct of a kit module (composed with the first partner its
/// header names, if any): (size, member offsets by name).
fn naga_layouts(module: &str) -> BTreeMap<String, (u32, BTreeMap<String, u32>)> {
    let header = kit::header(module).unwrap();
    let partner = header
        .composes_with
        .first()
        .map(|p| kit::matching(p).remove(0));
    let mut parts: Vec<&str> = partner.iter().map(String::as_str).collect();
    parts.push(module);
    let composed = kit::compose_parts(&parts).unwrap();
    let (ir, _) = validate::naga_module(&composed).unwrap();
    let mut out = BTreeMap::new();
    for (_, ty) in ir.types.iter() {
        if let (Some(name), naga::TypeInner::Struct { members, span }) = (&ty.name, &ty.inner) {
            let offsets = members
                .iter()
                .filter_map(|m| Some((m.name.clone()?, m.offset)))
                .collect();
            out.insert(name.clone(), (*span, offsets));
        }
    }
    out
}

#[test]
fn rust_structs_that_mirror_wgsl_match_nagas_layout() {
    let mirrors = cssm::layouts::all();
    assert!(mirrors.len() >= 10, "{} mirrors", mirrors.len());
    for m in mirrors {
        let layouts = naga_layouts(m.module);
        let (span, offsets) = layouts
            .get(m.wgsl)
            .unwrap_or_else(|| panic!("{} has no struct {}", m.module, m.wgsl));
        // A uniform binding must hold the whole struct; WGSL rounds a struct to its alignment,
        // the Rust side pads it to a 16-byte multiple for uniform buffers.
        let fits = if m.prefix {
            m.size >= *span as usize
        } else {
            m.size >= *span as usize && m.size <= (*span as usize).next_multiple_of(16)
        };
        assert!(
            fits,
            "{}: {} bytes, but {} in {} is {span}",
            m.rust, m.size, m.wgsl, m.module
        );
        assert_eq!(
            m.members.len(),
            offsets.len(),
            "{} mirrors {} of the {} members of {}",
            m.rust,
            m.members.len(),
            offsets.len(),
            m.wgsl
        );
        for (member, rust_offset) in &m.members {
            let wgsl = offsets
                .get(*member)
                .unwrap_or_else(|| panic!("{} has no member {member}", m.wgsl));
            assert_eq!(
                *rust_offset, *wgsl as usize,
                "{}.{member}: Rust offset {rust_offset}, WGSL {wgsl} ({})",
                m.rust, m.module
            );
        }
    }
}

#[test]
fn every_module_compiles_with_tint() {
    let root = validate::repo_root();
    if !validate::tint_or_skip(&root) {
        return;
    }
    let reports = validate::tint_check_all(&root, &out_dir("tint")).expect("Tint runs");
    // Every composition and every shader outside the kit (examples) was compiled.
    assert_eq!(
        reports.len(),
        kit::compositions().unwrap().len() + validate::external_composed().unwrap().len()
    );
    let errors: Vec<String> = reports
        .iter()
        .flat_map(|r| {
            r.messages
                .iter()
                .filter(|m| m.kind != "info")
                .map(move |m| format!("{} ({}): {}: {}", m.location, r.name, m.kind, m.message))
        })
        .collect();
    // Warnings count too: Chrome prints them for every page that loads the module.
    assert!(
        errors.is_empty(),
        "Tint reported on kit modules:\n{}",
        errors.join("\n")
    );
}

#[test]
fn tint_catches_derivatives_in_non_uniform_control_flow() {
    // The reason Tint is in the suite at all: naga accepts this, Tint must not.
    let root = validate::repo_root();
    if !validate::tint_or_skip(&root) {
        return;
    }
    let dir = out_dir("tint_negative");
    let path = dir.join("non_uniform.wgsl");
    std::fs::write(
        &path,
        "@fragment fn fs(@location(0) v: f32) -> @location(0) vec4f {\n  if (v > 0.5) { return vec4f(dpdx(v)); }\n  return vec4f(0.0);\n}\n",
    )
    .unwrap();
    let out = std::process::Command::new("node")
        .arg(root.join("tests/tint/check.mjs"))
        .arg(&path)
        .current_dir(&root)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("uniform control flow"));
}

/// The web example compiles exactly the kit's compositions in the browser; its list
/// (examples/web/compositions.json) is the harness's `kit::compositions`, paths from the root.
/// `CSSM_BLESS=1` rewrites it.
#[test]
fn the_web_examples_composition_list_is_the_kits() {
    let expected: Vec<Vec<String>> = kit::compositions()
        .unwrap()
        .into_iter()
        .filter(|parts| parts.iter().all(|p| !p.starts_with("harness/")))
        .map(|parts| parts.iter().map(|p| kit::display_path(p)).collect())
        .collect();
    let lines: Vec<String> = expected
        .iter()
        .map(|parts| format!("  {}", serde_json::to_string(parts).unwrap()))
        .collect();
    let text = format!("[\n{}\n]\n", lines.join(",\n"));
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/web/compositions.json");
    if std::env::var_os("CSSM_BLESS").is_some() {
        std::fs::write(&path, &text).unwrap();
    }
    let found = std::fs::read_to_string(&path).unwrap_or_default();
    assert_eq!(
        found,
        text,
        "{} is stale: rerun this test with CSSM_BLESS=1",
        path.display()
    );
}

/// wgsl/stbn_mask.wgsl is what harness/src/kit/stbn.rs generates (`CSSM_BLESS=1` rewrites it).
#[test]
fn the_stbn_mask_file_is_the_generators() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("wgsl/stbn_mask.wgsl");
    let text = cssm::kit::stbn::wgsl();
    if std::env::var_os("CSSM_BLESS").is_some() {
        std::fs::write(&path, &text).unwrap();
    }
    let committed = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (CSSM_BLESS=1 writes it)", path.display()));
    assert!(
        committed == text,
        "{} differs from the generator's output: CSSM_BLESS=1 rewrites it",
        path.display()
    );
}

/// Each of the mask's 16 slices holds every value 0..255 once, so a frame's xi is uniform over the
/// tile (harness/src/kit/stbn.rs).
#[test]
fn every_slice_of_the_stbn_mask_holds_every_value_once() {
    use cssm::kit::stbn;
    let r = stbn::ranks();
    let per_slice = stbn::SIDE * stbn::SIDE;
    assert_eq!(r.len(), per_slice * stbn::DEPTH);
    for slice in r.chunks(per_slice) {
        let mut s = slice.to_vec();
        s.sort();
        assert_eq!(s, (0..per_slice as u32).collect::<Vec<u32>>());
    }
}
