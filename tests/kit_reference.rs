//! The generated kit reference is up to date: docs/kit_reference.md (every module's definitions,
//! struct layouts and bindings, reflected by naga) and examples/web/layouts.json (the struct
//! layouts the web example writes its buffers by) equal what `cssm::kit::reference_doc`
//! generates from the WGSL now. `CSSM_BLESS=1` rewrites them.

use std::path::Path;

use cssm::kit::reference_doc;

fn check(relative: &str, text: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
    if std::env::var_os("CSSM_BLESS").is_some() {
        std::fs::write(&path, text).unwrap();
    }
    let found = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        found == text,
        "{} is stale: rerun with CSSM_BLESS=1 cargo test --profile ci --test kit_reference \
         (first difference at line {})",
        path.display(),
        found
            .lines()
            .zip(text.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(found.lines().count().min(text.lines().count()))
            + 1
    );
}

#[test]
fn the_kit_reference_is_generated_from_the_wgsl() {
    let text = reference_doc::markdown().expect("the reference generates");
    // Every kit module has its section, and a struct an engine fills is stated with its size.
    for (name, _) in cssm::kit::files() {
        let path = cssm::kit::display_path(name);
        assert!(
            text.contains(&format!("### `{path}`")),
            "{path} has no section"
        );
    }
    assert!(
        text.contains("Struct `ShadowPassUniforms`: 96 bytes"),
        "ShadowPassUniforms is missing or not 96 bytes"
    );
    check(reference_doc::MARKDOWN_PATH, &text);
}

#[test]
fn the_web_examples_struct_layouts_are_nagas() {
    let text = reference_doc::web_layouts_json().expect("the layouts generate");
    let parsed: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
    // The structs examples/web writes by offset.
    for name in [
        "ShadowPassUniforms",
        "DrawUniforms",
        "CasterMaterial",
        "WebCamera",
        "ProbeParams",
        "ProbeReceiver",
        "DisplayParams",
    ] {
        assert!(
            parsed[name]["members"].is_object(),
            "{name} is missing from the layouts"
        );
    }
    assert_eq!(parsed["ShadowPassUniforms"]["size"], 96);
    assert_eq!(parsed["ShadowPassUniforms"]["members"]["seed"], 80);
    check(reference_doc::WEB_LAYOUTS_PATH, &text);
}

#[test]
fn the_three_nodes_shaders_are_generated_from_the_wgsl() {
    let text = cssm::kit::three::module_js().expect("the three.js node's shaders generate");
    // Both forms of both functions, the GLSL from naga (its texel fetch), not a copy of the WGSL.
    for name in ["cssm_three_visibility", "cssm_three_translucent"] {
        assert!(text.contains(&format!("  {name}: {{")), "{name} is missing");
    }
    assert!(
        text.contains("texelFetch("),
        "the GLSL lookup has no texelFetch"
    );
    assert!(
        !text.contains("void main("),
        "the GLSL carries its entry point"
    );
    check(cssm::kit::three::MODULE_PATH, &text);
}
