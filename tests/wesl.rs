//! The kit as a WESL package (`cssm wesl`, harness/src/kit/wesl.rs), linked by the `wesl` crate:
//! every composition the plain-WGSL kit validates also links from the package (receivers pick
//! the method with its feature flag) into WGSL that naga validates and Tint compiles, and a user's
//! module can `import cssm::cssm2_lookup::cssm2_shadowed_light_color;`; the same through the `wesl`
//! npm linker (tests/wesl/link.mjs).

use std::borrow::Cow;
use std::sync::OnceLock;

use cssm::kit::{self, validate};
use wesl::syntax::PathOrigin;
use wesl::{CompileOptions, EscapeMangler, Feature, ModulePath, Router, VirtualResolver};

fn absolute(name: &str) -> ModulePath {
    ModulePath::new(PathOrigin::Absolute, vec![name.to_string()])
}

/// The generated package, once per test binary.
fn package() -> &'static [cssm::kit::wesl::WeslModule] {
    static PACKAGE: OnceLock<Vec<cssm::kit::wesl::WeslModule>> = OnceLock::new();
    PACKAGE.get_or_init(|| cssm::kit::wesl::package().unwrap())
}

/// The package mounted as `cssm`, and the user's `main` module beside it.
fn resolver(main: &str) -> Router {
    let mut kit_modules = VirtualResolver::new();
    for m in package() {
        kit_modules.add_module(absolute(&m.name), Cow::Borrowed(m.text.as_str()));
    }
    let mut user = VirtualResolver::new();
    user.add_module(absolute("main"), Cow::Owned(main.to_string()));
    let mut router = Router::new();
    router.mount_resolver(
        ModulePath::new(PathOrigin::Package(cssm::kit::wesl::PACKAGE.into()), vec![]),
        kit_modules,
    );
    router.mount_fallback_resolver(user);
    router
}

/// Links `main` with `features` on; `keep_all` keeps every declaration of every loaded module
/// (the package's entry points included), else only what the main module's entry points reach.
fn link(main: &str, features: &[&str], keep_all: bool) -> Result<String, String> {
    let mut options = CompileOptions {
        strip: !keep_all,
        ..Default::default()
    };
    for f in features {
        options
            .features
            .flags
            .insert(f.to_string(), Feature::Enable);
    }
    wesl::compile(&absolute("main"), &resolver(main), &EscapeMangler, &options)
        .map(|r| r.to_string())
        .map_err(|e| e.to_string())
}

fn naga_valid(name: &str, wgsl: &str) {
    let composed = kit::Composed {
        name: name.to_string(),
        source: wgsl.to_string(),
        parts: vec![(1, name.to_string())],
    };
    if let Err(e) = validate::naga_module(&composed) {
        panic!("{name}: the linked WESL is not valid WGSL: {e:#}\n{wgsl}");
    }
}

fn stem(name: &str) -> &str {
    name.strip_suffix(".wgsl").unwrap_or(name)
}

/// Every composition `kit::compositions` lists (each module alone, each receiver and pass with
/// each module it composes with), linked from the package with everything kept.
fn linked_compositions() -> Vec<(String, String)> {
    let mut out = Vec::new();
    for parts in kit::compositions().unwrap() {
        let name = parts.last().unwrap();
        if name.starts_with("harness/") {
            continue;
        }
        let module = package().iter().find(|m| m.name == stem(name)).unwrap();
        // Import one of its declarations so the linker loads it; with stripping off, all of it
        // (entry points included) reaches the output.
        let declared = cssm::kit::wesl::declarations(&module.text);
        let first = declared
            .iter()
            .next()
            .expect("the module declares something");
        let main = format!("import cssm::{}::{first};\n", stem(name));
        let features: Vec<&str> = parts[..parts.len() - 1].iter().map(|p| stem(p)).collect();
        let label = parts.join("+");
        let wgsl = link(&main, &features, true).unwrap_or_else(|e| panic!("{label}: {e}"));
        out.push((label, wgsl));
    }
    out
}

#[test]
fn every_composition_links_from_the_package_and_validates_with_naga() {
    let linked = linked_compositions();
    assert!(linked.len() >= 40, "only {} compositions", linked.len());
    for (label, wgsl) in &linked {
        naga_valid(label, wgsl);
    }
}

#[test]
fn every_linked_composition_compiles_with_tint() {
    let root = validate::repo_root();
    if !validate::tint_or_skip(&root) {
        return;
    }
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("wesl_tint");
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for (label, wgsl) in linked_compositions() {
        let path = dir.join(format!("{}.wgsl", label.replace(['/', '+'], "--")));
        std::fs::write(&path, wgsl).unwrap();
        files.push(path);
    }
    let out = std::process::Command::new("node")
        .arg(root.join("tests/tint/check.mjs"))
        .args(&files)
        .current_dir(&root)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    // Warnings count too, as for the plain kit: Chrome prints them.
    let reported: Vec<&str> = stdout
        .lines()
        .filter(|l| l.contains("\"type\":\"error\"") || l.contains("\"type\":\"warning\""))
        .collect();
    assert!(
        out.status.code() == Some(0) && reported.is_empty(),
        "Tint on the linked package:\n{}\n{}",
        reported.join("\n"),
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(stdout.lines().count(), files.len());
}

/// What an engine writes: its own fragment shader importing the kit's lookup by name.
#[test]
fn a_user_module_imports_the_lookup_by_name() {
    let main = "\
import cssm::cssm2_lookup::cssm2_shadowed_light_color;
import cssm::shadow_space::shadow_coord_from_light_clip;

@group(0) @binding(0) var<uniform> light_from_world: mat4x4f;
@group(3) @binding(0) var shadow_map: texture_2d<f32>;

@fragment
fn fs_main(@location(0) world: vec3f) -> @location(0) vec4f {
    let s = shadow_coord_from_light_clip(light_from_world * vec4f(world, 1.0));
    return vec4f(cssm2_shadowed_light_color(shadow_map, s, vec3f(1.0), 1.0 / 2048.0), 1.0);
}
";
    let wgsl = link(main, &[], false).unwrap();
    naga_valid("user main", &wgsl);
    // Stripped to what the entry point reaches: the lookup, not the rest of the kit.
    assert!(wgsl.contains("fn fs_main"), "{wgsl}");
    assert!(
        !wgsl.contains("cssm1"),
        "unrelated modules were linked:\n{wgsl}"
    );

    // A receiver written once and linked with a method by feature flag, as the plain kit
    // concatenates visibility_cssm2.wgsl before it.
    let fog = "import cssm::fog_planes::fs_fog_plane;\n";
    let with_cssm2 = link(fog, &["visibility_cssm2"], true).unwrap();
    naga_valid("fog planes + cssm2", &with_cssm2);
    assert!(with_cssm2.contains("cssm2_visibility_grad"));
    let with_pcf9 = link(fog, &["visibility_pcf9"], true).unwrap();
    assert!(with_pcf9.contains("pcf9_visibility") && !with_pcf9.contains("cssm2_visibility_grad"));
    // Without a method the receiver cannot link: the error names what is missing.
    let e = link(fog, &[], true).unwrap_err();
    assert!(e.contains("shadow_visibility"), "{e}");
}

/// `cssm wesl --out DIR --user FILE` writes what `package()` holds, with a wesl.toml naming the
/// root, the same modules as a JS bundle for wesl-js, and a user shader importing the package.
#[test]
fn the_cli_writes_the_package() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("wesl_pkg");
    let receiver = validate::repo_root().join("examples/web/receiver.wgsl");
    let n = cssm::kit::wesl::write(&dir, &[receiver]).unwrap();
    assert_eq!(n, package().len());
    let toml = std::fs::read_to_string(dir.join("wesl.toml")).unwrap();
    assert!(toml.contains("root = \"shaders\""), "{toml}");
    let lookup = std::fs::read_to_string(dir.join("shaders/cssm2_lookup.wesl")).unwrap();
    assert!(lookup.contains("import super::shadow_space::{"), "{lookup}");
    assert!(lookup.contains("Generated by `cssm wesl` from wgsl/cssm2_lookup.wgsl"));
    let bundle = std::fs::read_to_string(dir.join("weslBundle.js")).unwrap();
    assert!(bundle.contains("export const weslBundle = {"), "{bundle}");
    assert!(bundle.contains("\"./cssm2_lookup.wesl\": "), "{bundle}");
    let npm = std::fs::read_to_string(dir.join("package.json")).unwrap();
    assert!(npm.contains("\"./weslBundle.js\""), "{npm}");
    // The user shader imports the package by name: its requires and, per method, the lookup.
    let user = std::fs::read_to_string(dir.join("user/receiver.wesl")).unwrap();
    assert!(
        user.contains(
            "import cssm::shadow_space::{shadow_coord_from_light_clip, shadow_depth_gradient};"
        ),
        "{user}"
    );
    assert!(
        user.contains("@if(visibility_cssm2) import cssm::visibility_cssm2::{shadow_visibility};"),
        "{user}"
    );
    assert!(user.contains("fn fs_web_receiver"), "{user}");
}

/// The same package through the `wesl` npm linker (what a browser page or a Vite build uses):
/// every composition with its module as the root, and the user module importing the lookup;
/// the outputs validate with naga and compile with Tint.
#[test]
fn the_wesl_npm_linker_links_the_package_too() {
    let root = validate::repo_root();
    if !validate::tint_or_skip(&root) {
        return;
    }
    assert!(
        root.join("node_modules/wesl/package.json").exists(),
        "node_modules/wesl is missing: run `npm ci`"
    );
    let tmp = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("wesl_npm");
    let (pkg, out) = (tmp.join("pkg"), tmp.join("out"));
    std::fs::create_dir_all(&out).unwrap();
    cssm::kit::wesl::write(&pkg, &[]).unwrap();
    let mut jobs = Vec::new();
    for parts in kit::compositions().unwrap() {
        let name = parts.last().unwrap();
        if name.starts_with("harness/") {
            continue;
        }
        let conditions: serde_json::Map<String, serde_json::Value> = parts[..parts.len() - 1]
            .iter()
            .map(|p| (stem(p).to_string(), serde_json::Value::Bool(true)))
            .collect();
        jobs.push(serde_json::json!({
            "name": parts.join("+").replace(['/', '+'], "--"),
            "root": stem(name),
            "conditions": conditions,
        }));
    }
    jobs.push(serde_json::json!({
        "name": "user_main",
        "main": "import cssm::cssm2_lookup::cssm2_shadowed_light_color;\n\
                 import cssm::shadow_space::shadow_coord_from_light_clip;\n\
                 @group(0) @binding(0) var<uniform> light_from_world: mat4x4f;\n\
                 @group(3) @binding(0) var shadow_map: texture_2d<f32>;\n\
                 @fragment fn fs_main(@location(0) world: vec3f) -> @location(0) vec4f {\n\
                 let s = shadow_coord_from_light_clip(light_from_world * vec4f(world, 1.0));\n\
                 return vec4f(cssm2_shadowed_light_color(shadow_map, s, vec3f(1.0), 1.0 / 2048.0), 1.0);\n}\n",
    }));
    let jobs_file = tmp.join("jobs.json");
    std::fs::write(&jobs_file, serde_json::to_string(&jobs).unwrap()).unwrap();
    let run = std::process::Command::new("node")
        .arg(root.join("tests/wesl/link.mjs"))
        .args([&pkg, &out, &jobs_file])
        .current_dir(&root)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "wesl-js failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let mut files = Vec::new();
    for line in stdout.lines() {
        let record: serde_json::Value = serde_json::from_str(line).unwrap();
        let name = record["name"].as_str().unwrap().to_string();
        let file = std::path::PathBuf::from(record["file"].as_str().unwrap());
        let wgsl = std::fs::read_to_string(&file).unwrap();
        naga_valid(&format!("{name} (wesl-js)"), &wgsl);
        files.push((name, file, wgsl));
    }
    assert_eq!(files.len(), jobs.len());
    // A root's entry points are the output's: every pass and receiver keeps its own.
    for (name, _, wgsl) in &files {
        let module = name.rsplit("--").next().unwrap().trim_end_matches(".wgsl");
        let source = kit::source(&format!("{module}.wgsl")).unwrap_or("");
        for stage in ["@vertex", "@fragment", "@compute"] {
            if source.contains(stage) {
                assert!(wgsl.contains(stage), "{name}: lost its {stage} entry point");
            }
        }
    }
    let user = &files.last().unwrap().2;
    assert!(user.contains("fn fs_main") && user.contains("cssm2_shadowed_light_color"));
    let tint = std::process::Command::new("node")
        .arg(root.join("tests/tint/check.mjs"))
        .args(files.iter().map(|(_, f, _)| f))
        .current_dir(&root)
        .output()
        .unwrap();
    let reported: Vec<String> = String::from_utf8_lossy(&tint.stdout)
        .lines()
        .filter(|l| l.contains("\"type\":\"error\"") || l.contains("\"type\":\"warning\""))
        .map(str::to_string)
        .collect();
    assert!(
        tint.status.code() == Some(0) && reported.is_empty(),
        "Tint on the wesl-js output:\n{}",
        reported.join("\n")
    );
}
