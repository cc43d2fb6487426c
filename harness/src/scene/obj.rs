//! OBJ + MTL loading: lint.rs checks the OBJ text while tobj parses the geometry (two threads),
//! mtl.rs parses the materials and materials.rs applies the exporter conventions (paper sec. 3.1:
//! t from `Tf` and `illum`, alpha from `d` / `Tr` and coverage textures), decoding textures on
//! every core.

use std::collections::HashMap;
use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context as _, Result};

use super::{lint, materials, mesh_build, mtl, Material, Mesh, Model, Scene, Vertex};

/// Most triangles one scene may hold (about 1.6 GB of vertices); beyond it the OBJ is refused
/// before anything is uploaded.
pub const MAX_TRIANGLES: usize = 50_000_000;

/// Loads `path` as a bare scene (`Scene::from_model`'s defaults).
pub fn load_bare(path: &Path) -> Result<Scene> {
    Ok(Scene::from_model(path, load_obj(path)?))
}

pub fn load_obj(path: &Path) -> Result<Model> {
    let start = Instant::now();
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the OBJ file", path.display()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    // The line checks and tobj's parse read the same text: run them side by side. tobj numbers
    // materials in the order of the MTL's `newmtl` lines, which is all it is shown of them.
    let (lint_result, parsed) = std::thread::scope(|scope| {
        let lint = scope.spawn(|| lint::check_obj(path, &text));
        let parsed = tobj::load_obj_buf(&mut text.as_bytes(), &options, |mtl_path| {
            let text = std::fs::read_to_string(dir.join(mtl_path))
                .map_err(|_| tobj::LoadError::OpenFileFailed)?;
            tobj::load_mtl_buf(&mut mtl::names_only(&text).as_bytes())
        });
        (lint.join().expect("lint thread"), parsed)
    });
    let refs = lint_result?;
    let (models, tobj_materials) =
        parsed.map_err(|e| anyhow::anyhow!("{}: tobj could not load it: {e}", path.display()))?;
    let tobj_materials = tobj_materials.map_err(|e| {
        anyhow::anyhow!("{}: tobj could not load its materials: {e}", path.display())
    })?;
    let parse_ms = start.elapsed().as_secs_f64() * 1e3;

    let start = Instant::now();
    let mut records = Vec::new();
    for mtl_path in &refs.mtllibs {
        let mtl_text = std::fs::read_to_string(mtl_path)
            .with_context(|| format!("{}: cannot read the MTL file", mtl_path.display()))?;
        records.extend(mtl::parse(mtl_path, &mtl_text)?);
    }
    let materials::Resolved {
        materials: mut out_materials,
        warnings,
        files_decoded: files,
        textures_built: textures,
    } = materials::resolve_all(&records)?;
    let by_name: HashMap<&str, usize> = records
        .iter()
        .enumerate()
        .map(|(i, r)| (r.name.as_str(), i))
        .collect();
    // tobj's material index -> ours.
    let material_of: Vec<Option<usize>> = tobj_materials
        .iter()
        .map(|m| by_name.get(m.name.as_str()).copied())
        .collect();
    let default_material = out_materials.len();
    out_materials.push(Material::default());
    let materials_ms = start.elapsed().as_secs_f64() * 1e3;

    let start = Instant::now();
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
        let (mut indices, dropped_here) = mesh_build::drop_degenerate(&vertices, &m.indices);
        dropped += dropped_here;
        if indices.is_empty() {
            continue;
        }
        if m.normals.len() != m.positions.len() {
            (vertices, indices) = mesh_build::flat_shaded(&vertices, &indices);
        }
        let material = m
            .material_id
            .and_then(|i| material_of.get(i).copied().flatten())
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
    let meshes_ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(Model {
        light: None,
        camera: None,
        meshes,
        materials: out_materials,
        dropped_degenerate: dropped,
        warnings,
        load_times: vec![
            ("parse OBJ (lint + tobj, 2 threads)".into(), parse_ms),
            (
                format!(
                    "materials and textures (all cores; {files} files decoded, {textures} textures built)"
                ),
                materials_ms,
            ),
            ("meshes (degenerates, normals)".into(), meshes_ms),
        ],
    })
}
