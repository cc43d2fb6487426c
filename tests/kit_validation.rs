//! Every WGSL file of the kit, composed with what its header `requires:`, validates with naga and
//! compiles with Tint; every header carries the fields the kit promises.

use cssm::{kit, validate};

fn out_dir(sub: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(sub);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn kit_has_the_modules_the_issue_names() {
    let names: Vec<&str> = kit::files().map(|(n, _)| n).collect();
    for required in [
        "translucency.wgsl",
        "stochastic_hash.wgsl",
        "shadow_depth_opaque.wgsl",
        "cssm2_copy_depth.wgsl",
        "cssm2_translucent.wgsl",
        "cssm2_lookup.wgsl",
    ] {
        assert!(
            names.contains(&required),
            "wgsl/{required} is missing; kit has {names:?}"
        );
    }
}

#[test]
fn every_header_is_complete_and_library_modules_bind_nothing() {
    for (name, header) in kit::all_headers().expect("headers parse") {
        assert!(
            header.spdx.contains("MIT") && header.spdx.contains("Apache-2.0"),
            "wgsl/{name}: SPDX must be permissive (MIT OR Apache-2.0), is {:?}",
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
            "wgsl/{name}: header names no paper section or equation"
        );
        assert!(
            head.contains("conventions:"),
            "wgsl/{name}: header states no conventions"
        );
        if !header.is_pass {
            let code: String = source
                .lines()
                .filter(|l| !l.trim_start().starts_with("//"))
                .collect();
            assert!(
                !code.contains("@group("),
                "wgsl/{name}: a library module must not declare bindings"
            );
        }
        // Every listed function really exists in the file.
        for item in &header.provides {
            if let Some(rest) = item
                .strip_prefix("fn ")
                .or_else(|| item.split_once(" fn ").map(|(_, r)| r))
            {
                let fn_name = rest.split('(').next().unwrap().trim();
                assert!(
                    source.contains(&format!("fn {fn_name}(")),
                    "wgsl/{name}: `provides:` lists {fn_name}, which the file does not define"
                );
            }
        }
        kit::composition_order(&name).expect("requires resolve");
    }
}

#[test]
fn every_module_validates_with_naga_and_emits_all_backends() {
    let dir = out_dir("naga");
    let mut failures = Vec::new();
    for (name, composed) in validate::all_composed().expect("compose") {
        match validate::naga_check_composed(&composed) {
            Ok(report) => {
                let is_pass = kit::header(&name).map(|h| h.is_pass).unwrap_or(true);
                if is_pass {
                    assert!(
                        !report.entry_points.is_empty(),
                        "wgsl/{name}: pass module without entry points"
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
                    assert!(!text.is_empty(), "wgsl/{name}: empty backend output {file}");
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

#[test]
fn every_module_compiles_with_tint() {
    let root = validate::repo_root();
    if let Err(why) = validate::tint_available(&root) {
        // In CI a missing node or package is a failure, not a skip (.ci/run installs both).
        assert!(
            std::env::var_os("CI").is_none(),
            "Tint unavailable in CI: {why}"
        );
        eprintln!("SKIPPED: Tint check: {why}");
        return;
    }
    let reports = validate::tint_check_all(&root, &out_dir("tint")).expect("Tint runs");
    // Every kit file and every shader outside the kit (examples) was compiled.
    assert_eq!(
        reports.len(),
        kit::files().count() + validate::EXTERNAL_SHADERS.len()
    );
    let errors: Vec<String> = reports
        .iter()
        .flat_map(|r| {
            r.errors()
                .map(move |m| format!("{} ({}): {}", m.location, r.name, m.message))
        })
        .collect();
    assert!(
        errors.is_empty(),
        "Tint rejected kit modules:\n{}",
        errors.join("\n")
    );
}

#[test]
fn tint_catches_derivatives_in_non_uniform_control_flow() {
    // The reason Tint is in the suite at all: naga accepts this, Tint must not.
    let root = validate::repo_root();
    if validate::tint_available(&root).is_err() {
        assert!(std::env::var_os("CI").is_none(), "Tint unavailable in CI");
        eprintln!("SKIPPED: Tint unavailable");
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
