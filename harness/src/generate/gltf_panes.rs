//! A glTF 2.0 scene written the way Blender's glTF exporter writes one (`.gltf` + `.bin` + PNG):
//! unit meshes placed by node translation, rotation and scale, `KHR_materials_transmission`
//! glass (with `KHR_materials_ior`, as Blender adds), overlapping `BLEND` panes, a `MASK` checker
//! fence whose texture repeats through `KHR_texture_transform`, a closed `KHR_materials_volume`
//! block, a pane 40 m from the camera, a sun (`KHR_lights_punctual`, pointing straight down) and
//! a perspective camera. Every shadow it casts on the floor has a closed form
//! (`tests/gltf.rs`), so it is the harness's glTF test scene and the one the engines' tests are to
//! load.

use std::path::Path;

use anyhow::{Context as _, Result};
use glam::{Mat3, Quat, Vec3};
use serde_json::{json, Value};

use super::obj_writer::write_file;

/// Where the panes lie (node translations): the floor is y = 0, the panes' planes y = PANE_Y.
pub const PANE_Y: f32 = 2.0;
pub const RED_GLASS: [f32; 3] = [-4.0, PANE_Y, 0.0];
pub const BLUE_BLEND: [f32; 3] = [0.0, PANE_Y, 0.0];
/// Overlaps the blue pane over x in [0, 1] (it is 2 m wide and 1 m to its right, higher).
pub const GREEN_BLEND: [f32; 3] = [1.0, PANE_Y + 0.5, 0.0];
/// Scaled 2x (4 m wide): checker cells of 1 m, several of CSSM2's 13-tap footprints wide.
pub const FENCE: [f32; 3] = [6.0, PANE_Y, 0.0];
pub const FENCE_SCALE: f32 = 2.0;
pub const AMBER_BLOCK: [f32; 3] = [-4.0, PANE_Y, -4.0];
pub const FAR_PANE: [f32; 3] = [0.0, PANE_Y, -40.0];
/// Texels of the fence's texture per side, and of one checker cell.
pub const FENCE_TEXELS: u32 = 64;
pub const FENCE_CELL: u32 = 32;
/// `KHR_texture_transform` scale of the fence's texture: 2 x 2 repeats over the pane.
pub const FENCE_REPEAT: f32 = 2.0;

pub fn write(dir: &Path) -> Result<()> {
    let mut bin = Bin::default();
    // Counter-clockwise seen from +Y, the side its normals face (glTF's front faces).
    let plane = bin.mesh(&plane_vertices(), &[0, 2, 1, 0, 3, 2]);
    let (cube_vertices, cube_indices) = cube();
    let cube = bin.mesh(&cube_vertices, &cube_indices);

    let mesh = |name: &str, primitive: &Primitive, material: usize| {
        json!({ "name": name, "primitives": [{
            "attributes": { "POSITION": primitive.position, "NORMAL": primitive.normal, "TEXCOORD_0": primitive.uv },
            "indices": primitive.indices, "material": material }] })
    };
    let node = |name: &str, mesh: usize, t: [f32; 3], s: [f32; 3]| json!({ "name": name, "mesh": mesh, "translation": t, "scale": s });
    let blend = |name: &str, c: [f32; 4]| {
        json!({ "name": name, "alphaMode": "BLEND", "doubleSided": true,
                "pbrMetallicRoughness": { "baseColorFactor": c, "metallicFactor": 0.0, "roughnessFactor": 0.1 } })
    };
    let materials = vec![
        json!({ "name": "Floor", "pbrMetallicRoughness": { "baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5 } }),
        json!({ "name": "RedGlass", "doubleSided": true,
                "pbrMetallicRoughness": { "baseColorFactor": [0.9, 0.3, 0.2, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.0 },
                "extensions": { "KHR_materials_transmission": { "transmissionFactor": 1.0 }, "KHR_materials_ior": { "ior": 1.45 } } }),
        blend("BlueBlend", [0.2, 0.4, 0.9, 0.5]),
        blend("GreenBlend", [0.3, 0.9, 0.3, 0.6]),
        json!({ "name": "Fence", "alphaMode": "MASK", "alphaCutoff": 0.5, "doubleSided": true,
                "pbrMetallicRoughness": { "baseColorTexture": { "index": 0,
                    "extensions": { "KHR_texture_transform": { "scale": [FENCE_REPEAT, FENCE_REPEAT] } } },
                    "metallicFactor": 0.0, "roughnessFactor": 0.8 } }),
        json!({ "name": "AmberBlock",
                "pbrMetallicRoughness": { "baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.0 },
                "extensions": { "KHR_materials_transmission": { "transmissionFactor": 1.0 },
                                "KHR_materials_volume": { "thicknessFactor": 0.1, "attenuationDistance": 0.05, "attenuationColor": [1.0, 0.6, 0.2] },
                                "KHR_materials_ior": { "ior": 1.5 } } }),
        blend("FarYellow", [0.9, 0.8, 0.1, 0.7]),
    ];
    let meshes = vec![
        mesh("Floor", &plane, 0),
        mesh("RedGlass", &plane, 1),
        mesh("BlueBlend", &plane, 2),
        mesh("GreenBlend", &plane, 3),
        mesh("Fence", &plane, 4),
        mesh("AmberBlock", &cube, 5),
        mesh("FarYellow", &plane, 6),
    ];
    // The camera looks from in front of the panes towards the far one.
    let eye = Vec3::new(0.0, 5.0, 10.0);
    let look = (Vec3::new(0.0, 0.0, -15.0) - eye).normalize();
    let right = look.cross(Vec3::Y).normalize();
    let up = right.cross(look);
    let camera_rotation = Quat::from_mat3(&Mat3::from_cols(right, up, -look));
    // Blender's sun points down its local -Z; straight down is -90 degrees about X.
    let sun_rotation = Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    let nodes = vec![
        node("Floor", 0, [0.0, 0.0, -20.0], [12.0, 1.0, 32.0]),
        node("RedGlass", 1, RED_GLASS, [1.0; 3]),
        node("BlueBlend", 2, BLUE_BLEND, [1.0; 3]),
        node("GreenBlend", 3, GREEN_BLEND, [1.0; 3]),
        node("Fence", 4, FENCE, [FENCE_SCALE, 1.0, FENCE_SCALE]),
        node("AmberBlock", 5, AMBER_BLOCK, [1.0, 0.05, 1.0]),
        node("FarYellow", 6, FAR_PANE, [1.0; 3]),
        json!({ "name": "Sun", "rotation": quat(sun_rotation), "translation": [0.0, 20.0, 0.0],
                "extensions": { "KHR_lights_punctual": { "light": 0 } } }),
        json!({ "name": "Camera", "camera": 0, "rotation": quat(camera_rotation), "translation": eye.to_array() }),
    ];
    let doc = json!({
        "asset": { "generator": "Khronos glTF Blender I/O v4.2.70 (as written by cssm generate gltf_panes)", "version": "2.0" },
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_ior", "KHR_materials_transmission", "KHR_materials_volume", "KHR_texture_transform"],
        "extensions": { "KHR_lights_punctual": { "lights": [ { "name": "Sun", "type": "directional", "color": [1.0, 1.0, 1.0], "intensity": 683.0 } ] } },
        "scene": 0,
        "scenes": [{ "name": "Scene", "nodes": (0..nodes.len()).collect::<Vec<_>>() }],
        "nodes": nodes,
        "cameras": [{ "name": "Camera", "type": "perspective",
                      "perspective": { "aspectRatio": 1.7777778, "yfov": 0.6911112, "znear": 0.1, "zfar": 200.0 } }],
        "meshes": meshes,
        "materials": materials,
        "textures": [{ "sampler": 0, "source": 0 }],
        "images": [{ "mimeType": "image/png", "name": "fence_checker", "uri": "fence_checker.png" }],
        "samplers": [{ "magFilter": 9729, "minFilter": 9987 }],
        "accessors": bin.accessors,
        "bufferViews": bin.views,
        "buffers": [{ "byteLength": bin.bytes.len(), "uri": "gltf_panes.bin" }],
    });
    let text = serde_json::to_string_pretty(&doc).context("glTF JSON")?;
    write_file(&dir.join("gltf_panes.gltf"), format!("{text}\n").as_bytes())?;
    write_file(&dir.join("gltf_panes.bin"), &bin.bytes)?;
    let path = dir.join("fence_checker.png");
    image::save_buffer(
        &path,
        &fence_texture(),
        FENCE_TEXELS,
        FENCE_TEXELS,
        image::ColorType::Rgba8,
    )
    .with_context(|| format!("cannot write {}", path.display()))?;
    write_file(
        &dir.join("gltf_panes.toml"),
        b"# The glTF test scene with the harness's settings; the glTF brings its own sun and camera.\n\
          model = \"gltf_panes.gltf\"\nshadow_map_size = 2048\nimage_size = [960, 540]\nseed = 1\n",
    )?;
    Ok(())
}

fn fence_texture() -> Vec<u8> {
    let mut out = Vec::new();
    for y in 0..FENCE_TEXELS {
        for x in 0..FENCE_TEXELS {
            let solid = (x / FENCE_CELL + y / FENCE_CELL).is_multiple_of(2);
            out.extend([150, 110, 70, if solid { 255 } else { 0 }]);
        }
    }
    out
}

fn quat(q: Quat) -> [f32; 4] {
    let q = q.normalize();
    [q.x, q.y, q.z, q.w]
}

/// A 2 x 2 plane in XZ facing +Y; uv = ((x + 1) / 2, (z + 1) / 2) (glTF's v runs down the image).
fn plane_vertices() -> Vec<[f32; 8]> {
    [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
        .iter()
        .map(|&[x, z]| [x, 0.0, z, 0.0, 1.0, 0.0, (x + 1.0) / 2.0, (z + 1.0) / 2.0])
        .collect()
}

/// A closed cube of half size 1, six faces of their own normals, wound counter-clockwise seen
/// from outside.
fn cube() -> (Vec<[f32; 8]>, Vec<u16>) {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut n = [0.0f32; 3];
            n[axis] = sign;
            let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
            let base = vertices.len() as u16;
            for [s, t] in [[-1.0f32, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]] {
                let mut p = [0.0f32; 3];
                p[axis] = sign;
                p[a] = s;
                p[b] = t;
                vertices.push([
                    p[0],
                    p[1],
                    p[2],
                    n[0],
                    n[1],
                    n[2],
                    (s + 1.0) / 2.0,
                    (t + 1.0) / 2.0,
                ]);
            }
            // Counter-clockwise seen from outside: the corners run +a then +b, whose cross
            // product is +axis, so the faces on the negative side take them the other way.
            if sign > 0.0 {
                indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            } else {
                indices.extend([base, base + 2, base + 1, base, base + 3, base + 2]);
            }
        }
    }
    (vertices, indices)
}

/// Accessor indices of one mesh.
struct Primitive {
    position: usize,
    normal: usize,
    uv: usize,
    indices: usize,
}

/// The `.bin` with its buffer views and accessors, as Blender lays them: one view per attribute,
/// 4-byte aligned, positions with their bounds.
#[derive(Default)]
struct Bin {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    fn view(&mut self, data: &[u8], target: u32) -> usize {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        self.views.push(json!({ "buffer": 0, "byteOffset": self.bytes.len(), "byteLength": data.len(), "target": target }));
        self.bytes.extend_from_slice(data);
        self.views.len() - 1
    }

    fn floats(&mut self, values: Vec<Vec<f32>>, kind: &str, bounds: bool) -> usize {
        let data: Vec<u8> = values
            .iter()
            .flatten()
            .flat_map(|x| x.to_le_bytes())
            .collect();
        let view = self.view(&data, 34962);
        let mut a = json!({ "bufferView": view, "componentType": 5126, "count": values.len(), "type": kind });
        if bounds {
            let n = values[0].len();
            let min: Vec<f32> = (0..n)
                .map(|k| values.iter().map(|v| v[k]).fold(f32::INFINITY, f32::min))
                .collect();
            let max: Vec<f32> = (0..n)
                .map(|k| {
                    values
                        .iter()
                        .map(|v| v[k])
                        .fold(f32::NEG_INFINITY, f32::max)
                })
                .collect();
            a["min"] = json!(min);
            a["max"] = json!(max);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    fn mesh(&mut self, vertices: &[[f32; 8]], indices: &[u16]) -> Primitive {
        let position = self.floats(
            vertices.iter().map(|v| v[0..3].to_vec()).collect(),
            "VEC3",
            true,
        );
        let normal = self.floats(
            vertices.iter().map(|v| v[3..6].to_vec()).collect(),
            "VEC3",
            false,
        );
        let uv = self.floats(
            vertices.iter().map(|v| v[6..8].to_vec()).collect(),
            "VEC2",
            false,
        );
        let data: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let view = self.view(&data, 34963);
        self.accessors.push(json!({ "bufferView": view, "componentType": 5123, "count": indices.len(), "type": "SCALAR" }));
        Primitive {
            position,
            normal,
            uv,
            indices: self.accessors.len() - 1,
        }
    }
}
