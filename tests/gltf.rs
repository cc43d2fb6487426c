//! glTF 2.0 in the harness (harness/src/scene/gltf/): `scenes/gltf_panes`, written as Blender's
//! exporter writes a scene, loads with its node transforms, sun and camera, and every material
//! takes the kit's mapping (docs/materials.md, "glTF materials"): the exact CPU ray cast and
//! CSSM2 (K_SIGMA standard errors over seeds) give, under each pane, the product the table
//! gives, computed here by hand from the file's factors. Bad files are refused with the file and
//! the JSON pointer (tests/gltf_bad_input.rs).

mod common;

use std::path::Path;

use common::*;
use cssm::reference::Reference;
use cssm::scene::caster_class::CasterClass;
use cssm::scene::gltf::mapping::{texel, AlphaMode, Inputs, Rule, Volume};
use cssm::scene::{LightKind, Scene};
use glam::{Vec3, Vec4};

const SEEDS: u32 = 16;

fn panes() -> Scene {
    load("scenes/gltf_panes/gltf_panes.toml")
}

/// 1 - alpha (1 - t): a single caster's visibility (eq. 1).
fn through(t: [f32; 3], alpha: f32) -> Vec3 {
    Vec3::ONE - alpha * (Vec3::ONE - Vec3::from(t))
}

/// Floor points (y = 0) and what the file's materials cast on them, by the table's rows.
fn expectations() -> Vec<(&'static str, Vec3, Vec3)> {
    // BLEND: t = base colour, alpha = its alpha.
    let blue = through([0.2, 0.4, 0.9], 0.5);
    let green = through([0.3, 0.9, 0.3], 0.6);
    // Thin KHR_materials_transmission: t = factor (1) x base colour.
    let red = Vec3::new(0.9, 0.3, 0.2);
    // A closed KHR_materials_volume block: attenuationColor^(thickness / distance) = ^(0.1 / 0.05).
    let amber = Vec3::new(1.0, 0.6, 0.2).powf(2.0);
    let yellow = through([0.9, 0.8, 0.1], 0.7);
    // The fence at x in [4, 8], z in [-2, 2]: uv = ((x - 4) / 4, (z + 2) / 4), repeated twice by
    // its KHR_texture_transform, 2 x 2 cells per repeat: 1 m cells, solid where the cell
    // indices' sum is even, holes elsewhere (MASK at 0.5 of alpha 0 or 255).
    let fence = |x: f32, z: f32| {
        let cell = |w: f32| ((w * 2.0).rem_euclid(1.0) * 2.0).floor() as i32;
        let solid = (cell((x - 4.0) / 4.0) + cell((z + 2.0) / 4.0)) % 2 == 0;
        Vec3::splat(if solid { 0.0 } else { 1.0 })
    };
    vec![
        (
            "under the red transmission glass",
            Vec3::new(-4.0, 0.0, 0.2),
            red,
        ),
        (
            "under the blue BLEND pane only",
            Vec3::new(-0.5, 0.0, 0.0),
            blue,
        ),
        (
            "under the blue and green overlap",
            Vec3::new(0.5, 0.0, -0.3),
            blue * green,
        ),
        (
            "under the green BLEND pane only",
            Vec3::new(1.5, 0.0, 0.3),
            green,
        ),
        (
            "under a solid fence cell",
            Vec3::new(4.5, 0.0, -1.5),
            fence(4.5, -1.5),
        ),
        (
            "under a fence hole",
            Vec3::new(5.5, 0.0, -1.5),
            fence(5.5, -1.5),
        ),
        (
            "under a third solid cell",
            Vec3::new(4.5, 0.0, 0.5),
            fence(4.5, 0.5),
        ),
        (
            "under another solid cell",
            Vec3::new(7.5, 0.0, 1.5),
            fence(7.5, 1.5),
        ),
        (
            "under the amber volume block",
            Vec3::new(-4.0, 0.0, -4.0),
            amber,
        ),
        (
            "under the pane 40 m away",
            Vec3::new(0.2, 0.0, -40.0),
            yellow,
        ),
        ("open floor", Vec3::new(2.5, 0.0, 5.0), Vec3::ONE),
    ]
}

#[test]
fn the_gltf_scene_loads_with_its_nodes_sun_camera_and_the_mapping_classes() {
    let scene = panes();
    // The sun node is rotated -90 degrees about X: its -Z points straight down.
    let LightKind::Directional { direction } = scene.light.kind else {
        panic!("the glTF's sun is directional: {:?}", scene.light.kind);
    };
    assert!((direction - Vec3::NEG_Y).length() < 1e-5, "{direction}");
    assert!((scene.camera.position - Vec3::new(0.0, 5.0, 10.0)).length() < 1e-4);
    assert!((scene.camera.fov_y_deg - 0.6911112f32.to_degrees()).abs() < 1e-3);
    assert_eq!(
        scene.image_size,
        (960, 540),
        "from the camera's aspect ratio"
    );
    let class = |name: &str| material_class(&scene, name);
    assert_eq!(class("Floor"), CasterClass::Opaque);
    assert_eq!(
        class("Fence"),
        CasterClass::Cutout,
        "MASK is a binary cut-out"
    );
    for name in [
        "RedGlass",
        "BlueBlend",
        "GreenBlend",
        "AmberBlock",
        "FarYellow",
    ] {
        assert_eq!(class(name), CasterClass::Stochastic, "{name}");
    }
    // Node transforms: the fence is scaled 2x about x = 6.
    let fence = scene.meshes.iter().find(|m| m.name == "Fence").unwrap();
    let xs: Vec<f32> = fence.vertices.iter().map(|v| v.position[0]).collect();
    let (lo, hi) = xs
        .iter()
        .fold((f32::MAX, f32::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(
        (lo - 4.0).abs() < 1e-5 && (hi - 8.0).abs() < 1e-5,
        "{lo}..{hi}"
    );
}

#[test]
fn the_exact_reference_gives_the_tables_shadow_under_every_pane() {
    assert_reference_gives_the_table(&panes());
}

/// The exact reference at every expectation's point gives the table's value.
fn assert_reference_gives_the_table(scene: &cssm::scene::Scene) {
    let reference = Reference::new(scene);
    for (what, p, expected) in expectations() {
        let v = reference.visibility(p);
        assert!(
            (v - expected).abs().max_element() < 1e-4,
            "{what}: reference {v}, the table gives {expected}"
        );
    }
}

#[test]
fn cssm2_casts_the_tables_colours_from_the_gltf_as_loaded() {
    let ctx = context();
    let scene = panes();
    let cases = expectations();
    let points: Vec<Vec3> = cases.iter().map(|c| c.1).collect();
    let r = probe_up(&ctx, &scene, "cssm2", &points, SEEDS);
    for (i, (what, _, expected)) in cases.iter().enumerate() {
        assert_expected(&r, i, *expected, what);
    }
}

#[test]
fn a_glb_with_embedded_buffer_and_image_loads_like_the_gltf() {
    // Pack the scene as Blender's "glTF Binary" would: one BIN chunk holding the buffer and the
    // PNG behind a bufferView.
    let src = repo().join("scenes/gltf_panes");
    let mut json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(src.join("gltf_panes.gltf")).unwrap()).unwrap();
    let mut bin = std::fs::read(src.join("gltf_panes.bin")).unwrap();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let png = std::fs::read(src.join("fence_checker.png")).unwrap();
    let view = json["bufferViews"].as_array().unwrap().len();
    json["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({ "buffer": 0, "byteOffset": bin.len(), "byteLength": png.len() }));
    bin.extend_from_slice(&png);
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    json["images"][0] = serde_json::json!({ "bufferView": view, "mimeType": "image/png" });
    json["buffers"][0] = serde_json::json!({ "byteLength": bin.len() });
    let mut text = serde_json::to_vec(&json).unwrap();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let mut glb = Vec::new();
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    glb.extend_from_slice(&((12 + 8 + text.len() + 8 + bin.len()) as u32).to_le_bytes());
    glb.extend_from_slice(&(text.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"JSON");
    glb.extend_from_slice(&text);
    glb.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"BIN\0");
    glb.extend_from_slice(&bin);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("gltf_glb");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("panes.glb"), glb).unwrap();
    let scene =
        cssm::scene::config::load(&dir.join("panes.glb")).unwrap_or_else(|e| panic!("{e:#}"));
    assert_reference_gives_the_table(&scene);
}

#[test]
fn cssm_materials_prints_the_mapping_engines_compare_against() {
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_cssm"))
        .args(["materials", "--json"])
        .arg(repo().join("scenes/gltf_panes/gltf_panes.gltf"))
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let rows: Vec<serde_json::Value> = String::from_utf8_lossy(&run.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let row = |name: &str| {
        rows.iter()
            .find(|r| r["name"] == name)
            .unwrap_or_else(|| panic!("{name}: {rows:?}"))
    };
    // (name, class, t, alpha), by the table from the file's factors.
    let amber = Vec3::new(1.0, 0.6, 0.2).powf(2.0).powf(0.5);
    let expected: [(&str, &str, Vec3, f32); 7] = [
        ("Floor", "opaque", Vec3::ZERO, 1.0),
        ("RedGlass", "stochastic", Vec3::new(0.9, 0.3, 0.2), 1.0),
        ("BlueBlend", "stochastic", Vec3::new(0.2, 0.4, 0.9), 0.5),
        ("GreenBlend", "stochastic", Vec3::new(0.3, 0.9, 0.3), 0.6),
        ("Fence", "cut-out", Vec3::ZERO, 1.0),
        ("AmberBlock", "stochastic", amber, 1.0),
        ("FarYellow", "stochastic", Vec3::new(0.9, 0.8, 0.1), 0.7),
    ];
    for (name, class, t, alpha) in expected {
        let r = row(name);
        assert_eq!(r["class"], class, "{name}");
        let got: Vec<f32> = r["transmission"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect();
        assert!(
            (Vec3::from_slice(&got) - t).abs().max_element() < 1e-5,
            "{name}: t {got:?} against {t}"
        );
        assert!(
            (r["alpha"].as_f64().unwrap() as f32 - alpha).abs() < 1e-6,
            "{name}: alpha {}",
            r["alpha"]
        );
    }
    assert!(
        row("Fence")["coverage_texture"].is_string(),
        "the fence's binarised alpha"
    );
}

fn inputs(alpha_mode: AlphaMode, transmission: Option<f32>, volume: Option<Volume>) -> Inputs {
    Inputs {
        alpha_mode,
        transmission,
        volume,
    }
}

/// Every row of docs/materials.md's glTF table, on one base colour.
#[test]
fn every_row_of_the_gltf_mapping_table() {
    let base = Vec4::new(0.9, 0.3, 0.2, 0.4);
    let opaque = texel(&inputs(AlphaMode::Opaque, None, None), base, 1.0);
    assert_eq!(opaque, (Vec3::ZERO, 1.0));
    assert_eq!(
        texel(&inputs(AlphaMode::Mask(0.5), None, None), base, 1.0),
        (Vec3::ZERO, 0.0)
    );
    assert_eq!(
        texel(&inputs(AlphaMode::Mask(0.3), None, None), base, 1.0),
        (Vec3::ZERO, 1.0)
    );
    assert_eq!(
        texel(&inputs(AlphaMode::Blend, None, None), base, 1.0),
        (Vec3::new(0.9, 0.3, 0.2), 0.4)
    );
    let (t, a) = texel(&inputs(AlphaMode::Opaque, Some(0.5), None), base, 0.5);
    assert!((t - Vec3::new(0.225, 0.075, 0.05)).abs().max_element() < 1e-6 && a == 1.0);
    // A closed volume: two faces, each the square root of the whole transmittance.
    let volume = Volume {
        thickness: 2.0,
        attenuation_color: Vec3::new(0.5, 1.0, 1.0),
        attenuation_distance: 1.0,
    };
    let (t, _) = texel(
        &inputs(AlphaMode::Opaque, Some(1.0), Some(volume)),
        base,
        1.0,
    );
    let whole = Vec3::new(0.9 * 0.25, 0.3, 0.2);
    assert!((t * t - whole).abs().max_element() < 1e-6, "{t}");
    // Zero thickness is thin-walled; an infinite distance attenuates nothing.
    let thin = Volume {
        thickness: 0.0,
        ..volume
    };
    assert_eq!(
        Rule::of(&inputs(AlphaMode::Opaque, Some(1.0), Some(thin))),
        Rule::ThinTransmission
    );
    let clear = Volume {
        attenuation_distance: f32::INFINITY,
        ..volume
    };
    let (t, _) = texel(
        &inputs(AlphaMode::Opaque, Some(1.0), Some(clear)),
        base,
        1.0,
    );
    assert!((t * t - Vec3::new(0.9, 0.3, 0.2)).abs().max_element() < 1e-6);
}
