//! OBJ + MTL loading through tobj, after lint.rs has checked the text. MTL mapping (paper sec.
//! 3.1): `Tf` gives t per channel, `d` (or `1 - Tr`) gives alpha, `map_d` multiplies alpha,
//! `Kd` / `map_Kd` give the albedo.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _, Result};
use glam::Vec3;

use super::{lint, Light, LightKind, Material, Mesh, Scene, TextureImage, Vertex};

/// Most triangles one scene may hold (about 1.6 GB of vertices); beyond it the OBJ is refused
/// before anything is uploaded.
pub const MAX_TRIANGLES: usize = 50_000_000;

/// Geometry and materials of one OBJ.
pub struct ObjContents {
    pub meshes: Vec<Mesh>,
    pub materials: Vec<Material>,
    pub dropped_degenerate: usize,
}

/// Loads `path` as a bare scene: a white directional light straight down -Y, the shadow map and
/// camera framing the bounding box.
pub fn load_bare(path: &Path) -> Result<Scene> {
    let contents = load_obj(path)?;
    let mut scene = Scene {
        source: path.to_path_buf(),
        meshes: contents.meshes,
        materials: contents.materials,
        light: Light {
            kind: LightKind::Directional {
                direction: Vec3::NEG_Y,
            },
            color: Vec3::ONE,
        },
        camera: Scene::framing_camera(Vec3::ZERO, Vec3::ONE),
        ambient: Vec3::splat(0.08),
        shadow_map_size: 1024,
        image_size: (960, 540),
        seed: 1,
        bias: Default::default(),
        dropped_degenerate: contents.dropped_degenerate,
        marks: Vec::new(),
        particles: Vec::new(),
    };
    let (lo, hi) = scene.bounds();
    scene.camera = Scene::framing_camera(lo, hi);
    Ok(scene)
}

pub fn load_obj(path: &Path) -> Result<ObjContents> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the OBJ file", path.display()))?;
    let refs = lint::check_obj(path, &text)?;
    let mut extras: HashMap<String, lint::MtlExtras> = HashMap::new();
    for mtl in &refs.mtllibs {
        let mtl_text = std::fs::read_to_string(mtl)
            .with_context(|| format!("{}: cannot read the MTL file", mtl.display()))?;
        for e in lint::check_mtl(mtl, &mtl_text)? {
            extras.insert(e.material.clone(), e);
        }
    }
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, materials) = tobj::load_obj(path, &options)
        .map_err(|e| anyhow::anyhow!("{}: tobj could not load it: {e}", path.display()))?;
    let tobj_materials = materials.map_err(|e| {
        anyhow::anyhow!("{}: tobj could not load its materials: {e}", path.display())
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));

    let mut out_materials = Vec::new();
    for m in &tobj_materials {
        out_materials.push(convert_material(m, extras.get(&m.name), dir)?);
    }
    let default_material = out_materials.len();
    out_materials.push(Material::default());

    let mut meshes = Vec::new();
    let mut dropped = 0;
    let mut triangles = 0usize;
    for model in models {
        let m = &model.mesh;
        triangles += m.indices.len() / 3;
        if triangles > MAX_TRIANGLES {
            bail!(
                "{}: more than {MAX_TRIANGLES} triangles; split the scene",
                path.display()
            );
        }
        let n = m.positions.len() / 3;
        let mut vertices: Vec<Vertex> = (0..n)
            .map(|i| Vertex {
                position: [
                    m.positions[3 * i],
                    m.positions[3 * i + 1],
                    m.positions[3 * i + 2],
                ],
                normal: if m.normals.len() == m.positions.len() {
                    [m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2]]
                } else {
                    [0.0; 3]
                },
                // OBJ's v = 0 is the bottom of the image; the kit's UV origin is the top-left.
                uv: if m.texcoords.len() >= 2 * n {
                    [m.texcoords[2 * i], 1.0 - m.texcoords[2 * i + 1]]
                } else {
                    [0.0, 0.0]
                },
            })
            .collect();
        let mut indices = Vec::with_capacity(m.indices.len());
        for tri in m.indices.chunks_exact(3) {
            let [a, b, c] = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
            let (pa, pb, pc) = (
                Vec3::from(vertices[a].position),
                Vec3::from(vertices[b].position),
                Vec3::from(vertices[c].position),
            );
            let cross = (pb - pa).cross(pc - pa);
            let scale = (pb - pa)
                .length_squared()
                .max((pc - pa).length_squared())
                .max(f32::MIN_POSITIVE);
            if cross.length_squared() <= 1e-14 * scale * scale {
                dropped += 1;
                continue;
            }
            indices.extend_from_slice(tri);
        }
        if indices.is_empty() {
            continue;
        }
        if m.normals.len() != m.positions.len() {
            (vertices, indices) = flat_shaded(&vertices, &indices);
        }
        let material = m
            .material_id
            .filter(|&i| i < tobj_materials.len())
            .unwrap_or(default_material);
        meshes.push(Mesh {
            name: model.name.clone(),
            vertices,
            indices,
            material,
        });
    }
    if meshes.is_empty() {
        bail!("{}: no triangles with non-zero area", path.display());
    }
    Ok(ObjContents {
        meshes,
        materials: out_materials,
        dropped_degenerate: dropped,
    })
}

fn convert_material(
    m: &tobj::Material,
    extra: Option<&lint::MtlExtras>,
    dir: &Path,
) -> Result<Material> {
    let alpha = match (m.dissolve, extra.and_then(|e| e.transparency)) {
        (Some(d), _) => d,
        (None, Some(tr)) => 1.0 - tr,
        (None, None) => 1.0,
    };
    let texture = |name: &Option<String>, srgb: bool| -> Result<Option<TextureImage>> {
        let Some(name) = name else { return Ok(None) };
        let found = extra.and_then(|e| e.textures.iter().find(|(n, _, _)| n == name));
        let (mtl, line) = found
            .map(|(_, f, l)| (f.display().to_string(), *l))
            .unwrap_or_default();
        // Textures resolve relative to the MTL file that names them.
        let base = found.and_then(|(_, f, _)| f.parent()).unwrap_or(dir);
        let path: PathBuf = base.join(name);
        let img = image::open(&path)
            .with_context(|| format!("{mtl}:{line}: cannot decode texture {}", path.display()))?;
        let rgba = img.to_rgba8();
        Ok(Some(TextureImage {
            path,
            width: rgba.width(),
            height: rgba.height(),
            rgba8: rgba.into_raw(),
            srgb,
        }))
    };
    Ok(Material {
        name: m.name.clone(),
        albedo: m.diffuse.map(Vec3::from).unwrap_or(Vec3::splat(0.8)),
        albedo_map: texture(&m.diffuse_texture, true)?,
        transmission: match extra.and_then(|e| e.spectral.as_deref()) {
            Some(samples) => Vec3::from(super::spectrum::band_means(samples)),
            None => extra
                .and_then(|e| e.transmission)
                .map(Vec3::from)
                .unwrap_or(Vec3::ZERO),
        },
        alpha,
        alpha_map: texture(&m.dissolve_texture, false)?,
        spectral_transmission: extra.and_then(|e| e.spectral.clone()),
    })
}

/// Faceted geometry for meshes without `vn`: each triangle gets its own three vertices carrying
/// the face normal (averaging across shared corners would round a box's edges).
fn flat_shaded(vertices: &[Vertex], indices: &[u32]) -> (Vec<Vertex>, Vec<u32>) {
    let mut out = Vec::with_capacity(indices.len());
    for tri in indices.chunks_exact(3) {
        let p: Vec<Vec3> = tri
            .iter()
            .map(|&i| Vec3::from(vertices[i as usize].position))
            .collect();
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or(Vec3::Y);
        for &i in tri {
            let mut v = vertices[i as usize];
            v.normal = n.into();
            out.push(v);
        }
    }
    let indices = (0..out.len() as u32).collect();
    (out, indices)
}
