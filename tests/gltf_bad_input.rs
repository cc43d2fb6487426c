//! Bad glTF is refused with the file and the JSON pointer, never a panic: each case is a copy of
//! `scenes/gltf_panes` broken one way (its JSON or its buffer), loaded through the scene loader
//! as every command loads it. And what a valid but awkward file needs: a mirroring node's winding.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use glam::Vec3;

/// A broken copy of the scene: `edit` changes its JSON text, `bin` its buffer.
fn broken(
    name: &str,
    edit: impl Fn(&mut serde_json::Value),
    bin: impl Fn(&mut Vec<u8>),
) -> PathBuf {
    let src = repo().join("scenes/gltf_panes");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("gltf_bad")
        .join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let mut json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(src.join("gltf_panes.gltf")).unwrap()).unwrap();
    edit(&mut json);
    std::fs::write(dir.join("bad.gltf"), serde_json::to_vec(&json).unwrap()).unwrap();
    let mut bytes = std::fs::read(src.join("gltf_panes.bin")).unwrap();
    bin(&mut bytes);
    std::fs::write(dir.join("gltf_panes.bin"), bytes).unwrap();
    std::fs::copy(src.join("fence_checker.png"), dir.join("fence_checker.png")).unwrap();
    dir.join("bad.gltf")
}

fn refused(path: &Path) -> String {
    match cssm::scene::config::load(path) {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(e) => format!("{e:#}"),
    }
}

#[test]
fn bad_gltf_is_refused_with_the_file_and_the_json_pointer() {
    let none = |_: &mut Vec<u8>| {};
    let cases: Vec<(&str, PathBuf, &str)> = vec![
        (
            "missing buffer",
            broken(
                "missing_buffer",
                |j| j["buffers"][0]["uri"] = "nowhere.bin".into(),
                none,
            ),
            "bad.gltf: /buffers/0: cannot read",
        ),
        (
            "short buffer",
            broken("short_buffer", |_| {}, |b| b.truncate(100)),
            "bad.gltf: /buffers/0: byteLength is",
        ),
        (
            "accessor past its view",
            broken(
                "accessor_range",
                |j| j["accessors"][0]["count"] = 1000.into(),
                none,
            ),
            "bad.gltf: /accessors/0:",
        ),
        (
            "unsupported required extension",
            broken(
                "required_extension",
                |j| j["extensionsRequired"] = serde_json::json!(["KHR_draco_mesh_compression"]),
                none,
            ),
            "bad.gltf: /extensionsRequired/0: requires \"KHR_draco_mesh_compression\"",
        ),
        (
            "a texture index out of range",
            broken(
                "texture_index",
                |j| {
                    j["materials"][4]["pbrMetallicRoughness"]["baseColorTexture"]["index"] =
                        9.into()
                },
                none,
            ),
            "bad.gltf: /materials/4/pbrMetallicRoughness/baseColorTexture/index",
        ),
        (
            "a NaN position",
            broken(
                "nan_position",
                |_| {},
                |b| b[0..4].copy_from_slice(&f32::NAN.to_le_bytes()),
            ),
            "bad.gltf: /meshes/0/primitives/0: POSITION 0 is not finite",
        ),
        (
            "an index past the vertices",
            broken(
                "index_range",
                |_| {},
                |b| {
                    // The floor's indices follow its 4 positions, normals and uvs (128 bytes).
                    b[128..130].copy_from_slice(&999u16.to_le_bytes());
                },
            ),
            "bad.gltf: /meshes/0/primitives/0: index 999 is out of range",
        ),
        (
            "indices stored as floats",
            broken(
                "float_indices",
                |j| j["accessors"][3]["componentType"] = 5126.into(),
                none,
            ),
            "bad.gltf: /accessors/3: F32 Scalar cannot be read as indices",
        ),
        (
            "texture coordinates as unsigned ints",
            broken(
                "uint_uvs",
                |j| j["accessors"][2]["componentType"] = 5125.into(),
                none,
            ),
            "bad.gltf: /accessors/2: U32 Vec2 cannot be read as texture coordinates",
        ),
        (
            "a percent-encoded URI with a multi-byte character after the %",
            broken(
                "percent_uri",
                |j| j["buffers"][0]["uri"] = "%1\u{fc}.bin".into(),
                none,
            ),
            "bad.gltf: /buffers/0: cannot read",
        ),
        (
            "a spot light's cone past a right angle",
            broken(
                "spot_cone",
                |j| {
                    j["extensions"]["KHR_lights_punctual"]["lights"][0] = serde_json::json!({
                        "type": "spot", "spot": { "outerConeAngle": 2.0 } })
                },
                none,
            ),
            "outerConeAngle",
        ),
        (
            "a base colour out of range",
            broken(
                "base_color",
                |j| {
                    j["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] =
                        serde_json::json!([2.0, 0.0, 0.0, 1.0])
                },
                none,
            ),
            "bad.gltf: /materials/0/pbrMetallicRoughness/baseColorFactor",
        ),
    ];
    for (what, path, expected) in cases {
        let message = refused(&path);
        assert!(
            message.contains(expected),
            "{what}: {message}\n(expected it to contain {expected:?})"
        );
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("gltf_bad");
    std::fs::write(dir.join("garbage.glb"), b"glTF\x02\x00\x00\x00garbage").unwrap();
    let message = refused(&dir.join("garbage.glb"));
    assert!(
        message.contains("garbage.glb: not a glTF 2.0 file"),
        "{message}"
    );
}

#[test]
fn a_mirroring_node_keeps_faceted_normals_facing_out() {
    // The floor without its normals, mirrored in x: the loader facets it from its winding, which
    // the mirror reverses (glTF 2.0, 3.7.4), so it must put the winding back.
    let path = broken(
        "mirrored",
        |j| {
            j["meshes"][0]["primitives"][0]["attributes"]
                .as_object_mut()
                .unwrap()
                .remove("NORMAL");
            j["nodes"][0]["scale"] = serde_json::json!([-12.0, 1.0, 32.0]);
        },
        |_| {},
    );
    let scene = cssm::scene::config::load(&path).unwrap_or_else(|e| panic!("{e:#}"));
    let floor = scene.meshes.iter().find(|m| m.name == "Floor").unwrap();
    for v in &floor.vertices {
        assert!(
            (Vec3::from(v.normal) - Vec3::Y).length() < 1e-5,
            "{:?}",
            v.normal
        );
    }
}
