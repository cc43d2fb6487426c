//! glTF 2.0 scenes (`.gltf` with its files, or `.glb`): the default scene's meshes with their node
//! transforms, materials through the kit's one mapping (mapping.rs), textures with their samplers
//! and `KHR_texture_transform`, and the first camera and the first directional or spot light
//! (`KHR_lights_punctual`) in node order. Bad files are refused with the file and the JSON
//! pointer (`FlightHelmet.gltf: /accessors/3: ...`), never a panic.

pub mod data;
pub mod mapping;
pub mod materials;
pub mod transmission_map;

use std::path::Path;
use std::time::Instant;

use anyhow::{anyhow, bail, Result};
use glam::{Mat3, Mat4, Vec2, Vec3};

use super::obj::MAX_TRIANGLES;
use super::{mesh_build, Camera, Light, LightKind, Mesh, Model, Scene, Vertex};
use data::at;

/// The extensions the harness understands (it reads all but `KHR_materials_ior`, which changes no
/// shadow); a file that requires any other is refused.
pub const SUPPORTED_EXTENSIONS: [&str; 5] = [
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_texture_transform",
    "KHR_lights_punctual",
    "KHR_materials_ior",
];

/// Loads `path` as a bare scene: its own light and camera where it has them.
pub fn load_bare(path: &Path) -> Result<Scene> {
    Ok(Scene::from_model(path, load_gltf(path)?))
}

pub fn load_gltf(path: &Path) -> Result<Model> {
    let start = Instant::now();
    let bytes = std::fs::read(path)
        .map_err(|e| anyhow!("{}: cannot read the glTF file: {e}", path.display()))?;
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice_without_validation(&bytes)
        .map_err(|e| anyhow!("{}: not a glTF 2.0 file: {e}", path.display()))?;
    for (i, ext) in document.extensions_required().enumerate() {
        if !SUPPORTED_EXTENSIONS.contains(&ext) {
            bail!(
                "{}: requires {ext:?}, which the harness does not read (it reads {})",
                at(path, &format!("/extensionsRequired/{i}")),
                SUPPORTED_EXTENSIONS.join(", ")
            );
        }
    }
    let document = match gltf::Document::from_json(document.into_json()) {
        Ok(d) => d,
        Err(gltf::Error::Validation(errors)) => {
            let (p, e) = &errors[0];
            bail!(
                "{}: {e} ({} validation error{} in all)",
                at(path, &data::pointer(&p.to_string())),
                errors.len(),
                if errors.len() == 1 { "" } else { "s" }
            );
        }
        Err(e) => bail!("{}: {e}", path.display()),
    };
    let buffers = data::buffers(path, &document, blob.as_deref())?;
    let parse_ms = start.elapsed().as_secs_f64() * 1e3;

    let start = Instant::now();
    let mut warnings = Vec::new();
    let resolved = materials::resolve_all(path, &document, &buffers, &mut warnings)?;
    let materials_ms = start.elapsed().as_secs_f64() * 1e3;

    let start = Instant::now();
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or_else(|| anyhow!("{}: no scene (no `scenes` array)", path.display()))?;
    let mut walk = Walk {
        file: path,
        buffers: &buffers,
        materials: &resolved,
        meshes: Vec::new(),
        dropped: 0,
        triangles: 0,
        light: None,
        camera: None,
        warnings: &mut warnings,
    };
    for node in scene.nodes() {
        walk.node(&node, Mat4::IDENTITY, 0)?;
    }
    let Walk {
        meshes,
        dropped,
        light,
        camera,
        ..
    } = walk;
    if meshes.is_empty() {
        bail!(
            "{}: scene {} has no triangles with non-zero area",
            path.display(),
            scene.index()
        );
    }
    let meshes_ms = start.elapsed().as_secs_f64() * 1e3;
    let mut out_materials = resolved.materials;
    // glTF's default material, for primitives that name none (after the file's own, so their
    // indices hold), only where one is used.
    if meshes.iter().any(|m| m.material == out_materials.len()) {
        out_materials.push(materials::default_material());
    }
    Ok(Model {
        meshes,
        materials: out_materials,
        light,
        camera,
        dropped_degenerate: dropped,
        warnings,
        load_times: vec![
            ("parse glTF (JSON, buffers)".into(), parse_ms),
            (
                format!(
                    "materials and textures ({} images decoded, {} textures built)",
                    resolved.images_decoded, resolved.textures_built
                ),
                materials_ms,
            ),
            (
                "meshes (node transforms, degenerates, normals)".into(),
                meshes_ms,
            ),
        ],
    })
}

/// Depth-first over the node tree, world transforms accumulated.
struct Walk<'a> {
    file: &'a Path,
    buffers: &'a [Vec<u8>],
    materials: &'a materials::Resolved,
    meshes: Vec<Mesh>,
    dropped: usize,
    triangles: usize,
    light: Option<Light>,
    camera: Option<(Camera, Option<f32>)>,
    warnings: &'a mut Vec<String>,
}

/// Deeper node trees are refused (a cycle that validation missed, or a hostile file).
const MAX_NODE_DEPTH: usize = 256;

impl Walk<'_> {
    fn node(&mut self, node: &gltf::Node, parent: Mat4, depth: usize) -> Result<()> {
        let here = at(self.file, &format!("/nodes/{}", node.index()));
        if depth > MAX_NODE_DEPTH {
            bail!("{here}: the node tree is deeper than {MAX_NODE_DEPTH} (a cycle?)");
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        if !local.is_finite() {
            bail!("{here}: its transform is not finite");
        }
        let world = parent * local;
        if let Some(mesh) = node.mesh() {
            self.mesh(node, &mesh, world)?;
        }
        if let Some(camera) = node.camera() {
            self.camera(&here, &camera, world);
        }
        if let Some(light) = node.light() {
            self.light(&here, &light, world)?;
        }
        for child in node.children() {
            self.node(&child, world, depth + 1)?;
        }
        Ok(())
    }

    fn mesh(&mut self, node: &gltf::Node, mesh: &gltf::Mesh, world: Mat4) -> Result<()> {
        let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
        for primitive in mesh.primitives() {
            let here = at(
                self.file,
                &format!("/meshes/{}/primitives/{}", mesh.index(), primitive.index()),
            );
            let triangles_mode = matches!(
                primitive.mode(),
                gltf::mesh::Mode::Triangles
                    | gltf::mesh::Mode::TriangleStrip
                    | gltf::mesh::Mode::TriangleFan
            );
            if !triangles_mode {
                self.warnings.push(format!(
                    "{here}: mode {:?} draws no triangles; skipped (it casts nothing)",
                    primitive.mode()
                ));
                continue;
            }
            let material = match primitive.material().index() {
                Some(i) => i,
                None => self.materials.materials.len(),
            };
            let uv_set = self.materials.uv_set.get(material).copied().unwrap_or(0);
            let uv_bake = self.materials.uv_bake.get(material).copied().flatten();
            // Only what is read is checked: a file may carry attributes the harness ignores.
            use gltf::mesh::Semantic as S;
            for (semantic, accessor) in primitive.attributes() {
                let kind = match semantic {
                    S::Positions | S::Normals => data::Semantic::Vec3,
                    S::TexCoords(set) if set == uv_set => data::Semantic::TexCoord,
                    _ => continue,
                };
                data::check_accessor(self.file, &accessor, kind, self.buffers)?;
            }
            if let Some(indices) = primitive.indices() {
                data::check_accessor(self.file, &indices, data::Semantic::Indices, self.buffers)?;
            }
            let reader = primitive.reader(|b| Some(&self.buffers[b.index()][..]));
            let positions: Vec<[f32; 3]> = reader
                .read_positions()
                .ok_or_else(|| anyhow!("{here}: no POSITION attribute"))?
                .collect();
            if let Some(i) = positions
                .iter()
                .position(|p| !p.iter().all(|x| x.is_finite()))
            {
                bail!("{here}: POSITION {i} is not finite: {:?}", positions[i]);
            }
            let normals: Option<Vec<[f32; 3]>> = reader.read_normals().map(|n| n.collect());
            let uvs: Option<Vec<[f32; 2]>> = reader
                .read_tex_coords(uv_set)
                .map(|t| t.into_f32().collect());
            let n = positions.len();
            let raw: Vec<u32> = match reader.read_indices() {
                Some(i) => i.into_u32().collect(),
                None => (0..n as u32).collect(),
            };
            if let Some(&bad) = raw.iter().find(|&&i| i as usize >= n) {
                bail!("{here}: index {bad} is out of range ({n} vertices)");
            }
            let indices = match primitive.mode() {
                gltf::mesh::Mode::TriangleStrip => strip(&raw),
                gltf::mesh::Mode::TriangleFan => fan(&raw),
                _ => raw.chunks_exact(3).flatten().copied().collect(),
            };
            self.triangles += indices.len() / 3;
            if self.triangles > MAX_TRIANGLES {
                bail!(
                    "{}: more than {MAX_TRIANGLES} triangles; split the scene",
                    self.file.display()
                );
            }
            let has_normals = normals.as_ref().is_some_and(|v| v.len() == n);
            let mut vertices: Vec<Vertex> = (0..n)
                .map(|i| {
                    let p = world.transform_point3(Vec3::from(positions[i]));
                    let normal = match &normals {
                        Some(v) if has_normals => {
                            (normal_matrix * Vec3::from(v[i])).normalize_or(Vec3::Y)
                        }
                        _ => Vec3::ZERO,
                    };
                    // glTF's UV origin is the image's top-left, v down: the kit's convention.
                    let mut uv = uvs
                        .as_ref()
                        .and_then(|t| t.get(i))
                        .copied()
                        .unwrap_or([0.0; 2]);
                    if let Some(m) = uv_bake {
                        uv = m.transform_point2(Vec2::from(uv)).to_array();
                    }
                    Vertex {
                        position: p.to_array(),
                        normal: normal.to_array(),
                        uv,
                    }
                })
                .collect();
            // A mirroring transform reverses the winding (glTF 2.0, 3.7.4): put it back, so
            // that faceted normals point out.
            let mut indices = indices;
            if world.determinant() < 0.0 {
                for tri in indices.chunks_exact_mut(3) {
                    tri.swap(1, 2);
                }
            }
            let (mut indices, dropped) = mesh_build::drop_degenerate(&vertices, &indices);
            self.dropped += dropped;
            if indices.is_empty() {
                continue;
            }
            if !has_normals {
                (vertices, indices) = mesh_build::flat_shaded(&vertices, &indices);
            }
            let name = match (node.name(), mesh.name()) {
                (Some(n), _) | (None, Some(n)) => n.to_string(),
                (None, None) => format!("mesh {}", mesh.index()),
            };
            self.meshes.push(Mesh {
                name: if mesh.primitives().len() > 1 {
                    format!("{name}/{}", primitive.index())
                } else {
                    name
                },
                vertices,
                indices,
                material,
            });
        }
        Ok(())
    }

    /// The first camera in node order; glTF cameras look down their local -Z with +Y up.
    fn camera(&mut self, here: &str, camera: &gltf::Camera, world: Mat4) {
        if self.camera.is_some() {
            return;
        }
        let position = world.transform_point3(Vec3::ZERO);
        let forward = world
            .transform_vector3(Vec3::NEG_Z)
            .normalize_or(Vec3::NEG_Z);
        let up = world.transform_vector3(Vec3::Y).normalize_or(Vec3::Y);
        let (fov_y_deg, aspect) = match camera.projection() {
            gltf::camera::Projection::Perspective(p) if p.yfov().is_finite() && p.yfov() > 0.0 => {
                (p.yfov().to_degrees().clamp(1.0, 170.0), p.aspect_ratio())
            }
            gltf::camera::Projection::Perspective(p) => {
                self.warnings.push(format!(
                    "{here}: yfov {} is not a positive angle; the camera takes 45 degrees",
                    p.yfov()
                ));
                (45.0, p.aspect_ratio())
            }
            gltf::camera::Projection::Orthographic(_) => {
                self.warnings.push(format!(
                    "{here}: an orthographic camera; the harness renders it as a 45 degree perspective"
                ));
                (45.0, None)
            }
        };
        self.camera = Some((
            Camera {
                position,
                target: position + forward,
                up,
                fov_y_deg,
            },
            aspect.filter(|a| a.is_finite() && *a > 0.0),
        ));
    }

    /// The first directional or spot light in node order (lights point down their local -Z).
    /// The harness's light is relative (visibility times L), so L is the light's colour and its
    /// intensity (lux or candela) is not used.
    fn light(
        &mut self,
        here: &str,
        light: &gltf::khr_lights_punctual::Light,
        world: Mat4,
    ) -> Result<()> {
        use gltf::khr_lights_punctual::Kind;
        let color = Vec3::from(light.color());
        if !color.is_finite() || color.min_element() < 0.0 {
            bail!(
                "{here}: KHR_lights_punctual light {}: color {color} must be finite and >= 0",
                light.index()
            );
        }
        let direction = world
            .transform_vector3(Vec3::NEG_Z)
            .normalize_or(Vec3::NEG_Y);
        let kind = match light.kind() {
            Kind::Directional => LightKind::Directional { direction },
            Kind::Spot {
                outer_cone_angle, ..
            } if !(outer_cone_angle > 0.0 && outer_cone_angle <= std::f32::consts::FRAC_PI_2) => {
                bail!(
                    "{here}: KHR_lights_punctual light {}: outerConeAngle {outer_cone_angle} is outside (0, pi/2]",
                    light.index()
                );
            }
            Kind::Spot {
                outer_cone_angle, ..
            } => LightKind::Spot {
                position: world.transform_point3(Vec3::ZERO),
                direction,
                cone_angle_deg: (2.0 * outer_cone_angle.to_degrees()).clamp(1.0, 170.0),
            },
            Kind::Point => {
                self.warnings.push(format!(
                    "{here}: a point light; the harness casts from one directional or spot light, so it is ignored"
                ));
                return Ok(());
            }
        };
        if self.light.is_some() {
            self.warnings.push(format!(
                "{here}: a second shadow-casting light; the harness casts from the first only"
            ));
            return Ok(());
        }
        self.light = Some(Light { kind, color });
        Ok(())
    }
}

fn strip(raw: &[u32]) -> Vec<u32> {
    let mut out = Vec::new();
    for k in 2..raw.len() {
        let (a, b, c) = (raw[k - 2], raw[k - 1], raw[k]);
        if k % 2 == 0 {
            out.extend([a, b, c]);
        } else {
            out.extend([b, a, c]);
        }
    }
    out
}

fn fan(raw: &[u32]) -> Vec<u32> {
    let mut out = Vec::new();
    for k in 2..raw.len() {
        out.extend([raw[0], raw[k - 1], raw[k]]);
    }
    out
}
