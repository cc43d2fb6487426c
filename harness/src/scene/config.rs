//! TOML scene files: name the model (OBJ or glTF) and set the light, camera, shadow map, image
//! and seed.
//!
//! ```toml
//! model = "panes.obj"            # relative to this file: .obj, .gltf or .glb (`obj =` also reads)
//! seed = 1                       # per-frame seed of the stochastic pass
//! shadow_map_size = 1024         # texels per side
//! image_size = [960, 540]
//! particle_lighting = "vertex"   # particles' shadow lookup: per "vertex" (default) or per "fragment"
//! ambient = [0.08, 0.08, 0.08]
//!
//! [light]
//! type = "directional"           # or "spot"
//! direction = [0.0, -1.0, 0.0]   # the way the light travels
//! color = [1.0, 1.0, 1.0]        # L, linear
//! # spot only: position = [x, y, z], cone_angle_deg = 60
//!
//! [camera]                       # optional: framed on the bounds when absent
//! position = [0.0, 8.0, 12.0]
//! target = [0.0, 0.0, 0.0]
//! fov_y_deg = 45
//!
//! [[marks]]                      # optional, repeatable: points `cssm compare` tabulates
//! name = "under the green pane"
//! point = [-7.0, 0.0, 0.0]
//! normal = [0.0, 1.0, 0.0]      # optional: the surface's normal, for the receiver-plane bias
//!
//! [shadow]                       # optional
//! depth_bias = 0.002             # constant, light-depth units; slopes take the receiver
//!                                # plane (wgsl/shadow_space.wgsl), so there is no slope bias
//!
//! [ground]                       # optional: an opaque floor under a model that has none
//! height = 0.0                   # default: the bottom of the model's bounds
//! extent = 1.5                   # half size, times the model's horizontal half size
//! albedo = [0.8, 0.8, 0.8]
//!
//! [[particles]]                  # optional, repeatable: billboard particle systems
//! points = "smoke.csv"           # one particle a line: x,y,z,radius[,alpha[,tr,tg,tb]]
//! texture = "puff.png"           # coverage: luminance, or alpha where it varies; default a soft disc
//! alpha = 0.5                    # defaults for lines that omit them
//! transmission = [0.0, 0.0, 0.0]
//! albedo = [0.8, 0.8, 0.8]
//! depth_spread = 0.0             # 1: spread each particle's shadow-map depth over its sphere
//! soft_fade = 0.3                # soft-particle fade distance (default: the mean radius)
//!
//! [fog]                          # optional: single-scattering fog lit through the shadows
//! planes = 96                    # view-aligned planes (or ray-march steps)
//! density = 0.02                 # scattering per world unit
//! color = [1.0, 1.0, 1.0]        # scattering albedo
//! anisotropy = 0.0               # Henyey-Greenstein g
//! method = "planes"              # or "raymarch"
//! clip_to_light = true           # draw each plane only where the light's volume is
//!
//! [materials."staklo_crveno"]    # optional, per MTL material: what the exporter got wrong
//! transmission = [0.8, 0.15, 0.1]   # t per channel
//! alpha = 1.0                    # coverage
//! # opaque = true                # stone exported as glass
//! ```

use std::path::Path;

use anyhow::{bail, Context as _, Result};
use glam::Vec3;
use serde::Deserialize;

use super::materials::{self, MaterialOverride};
use super::particles::{self, ParticlesFile};
use super::{
    gltf, obj, BiasSettings, Camera, Fog, FogMethod, Light, LightKind, Scene, MAX_TEXTURE_SIDE,
};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    #[serde(alias = "obj")]
    model: String,
    seed: Option<u32>,
    shadow_map_size: Option<u32>,
    image_size: Option<[u32; 2]>,
    ambient: Option<[f32; 3]>,
    particle_lighting: Option<String>,
    light: Option<LightFile>,
    camera: Option<CameraFile>,
    shadow: Option<ShadowFile>,
    #[serde(default)]
    marks: Vec<MarkFile>,
    #[serde(default)]
    materials: std::collections::BTreeMap<String, MaterialOverride>,
    ground: Option<GroundFile>,
    #[serde(default)]
    particles: Vec<ParticlesFile>,
    fog: Option<FogFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FogFile {
    planes: Option<u32>,
    density: f32,
    color: Option<[f32; 3]>,
    anisotropy: Option<f32>,
    method: Option<String>,
    clip_to_light: Option<bool>,
}

/// Most fog planes (or ray-march steps) a scene may ask for.
pub const MAX_FOG_PLANES: u32 = 4096;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GroundFile {
    height: Option<f32>,
    extent: Option<f32>,
    albedo: Option<[f32; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MarkFile {
    name: String,
    point: [f32; 3],
    normal: Option<[f32; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightFile {
    #[serde(rename = "type")]
    kind: String,
    direction: Option<[f32; 3]>,
    position: Option<[f32; 3]>,
    cone_angle_deg: Option<f32>,
    color: Option<[f32; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    position: [f32; 3],
    target: [f32; 3],
    up: Option<[f32; 3]>,
    fov_y_deg: Option<f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ShadowFile {
    depth_bias: Option<f32>,
}

fn finite(path: &Path, what: &str, v: &[f32]) -> Result<()> {
    if v.iter().any(|x| !x.is_finite()) {
        bail!("{}: `{what}` must be finite, found {v:?}", path.display());
    }
    Ok(())
}

fn side(path: &Path, what: &str, v: u32) -> Result<u32> {
    if v == 0 || v > MAX_TEXTURE_SIDE {
        bail!("{}: `{what}` = {v} is outside 1..={MAX_TEXTURE_SIDE} (the largest texture side the harness asks of a device)", path.display());
    }
    Ok(v)
}

pub fn parse_particle_lighting(text: &str) -> Result<super::ParticleLighting> {
    match text {
        "fragment" => Ok(super::ParticleLighting::Fragment),
        "vertex" => Ok(super::ParticleLighting::Vertex),
        other => bail!("{other:?}: expected \"fragment\" or \"vertex\""),
    }
}

/// `a/b/../c` as `a/c`, so messages name files by short paths (no file system access).
pub fn normalize(path: &Path) -> std::path::PathBuf {
    let mut out = std::path::PathBuf::new();
    for c in path.components() {
        match c {
            std::path::Component::ParentDir
                if matches!(
                    out.components().next_back(),
                    Some(std::path::Component::Normal(_))
                ) =>
            {
                out.pop();
            }
            std::path::Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// Loads a model file by its extension: OBJ + MTL, or glTF 2.0 (`.gltf`, `.glb`).
fn load_model(path: &Path) -> Result<Scene> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("obj") => obj::load_bare(path),
        Some("gltf" | "glb") => gltf::load_bare(path),
        _ => bail!(
            "{}: a model is an `.obj`, `.gltf` or `.glb` file",
            path.display()
        ),
    }
}

/// Loads a scene: a `.toml` scene file, or a bare `.obj`, `.gltf` or `.glb` with defaults.
pub fn load(path: &Path) -> Result<Scene> {
    let mut scene = match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => load_toml(path)?,
        Some(_) => load_model(path)?,
        None => bail!(
            "{}: a scene is a `.toml` scene file or an `.obj`, `.gltf` or `.glb` file",
            path.display()
        ),
    };
    let start = std::time::Instant::now();
    super::classify::classify(&mut scene);
    scene.load_times.push((
        "material classes".into(),
        start.elapsed().as_secs_f64() * 1e3,
    ));
    Ok(scene)
}

fn load_toml(path: &Path) -> Result<Scene> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the scene file", path.display()))?;
    let file: SceneFile = toml::from_str(&text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start].matches('\n').count() + 1)
            .unwrap_or(1);
        anyhow::anyhow!("{}:{line}: {}", path.display(), e.message())
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut scene = load_model(&normalize(&dir.join(&file.model)))
        .with_context(|| format!("{}: loading `model`", path.display()))?;
    scene.source = path.to_path_buf();
    if let Some(seed) = file.seed {
        scene.seed = seed;
    }
    if let Some(s) = file.shadow_map_size {
        scene.shadow_map_size = side(path, "shadow_map_size", s)?;
    }
    if let Some([w, h]) = file.image_size {
        scene.image_size = (
            side(path, "image_size[0]", w)?,
            side(path, "image_size[1]", h)?,
        );
    }
    if let Some(a) = file.ambient {
        finite(path, "ambient", &a)?;
        scene.ambient = Vec3::from(a);
    }
    if let Some(l) = file.light {
        let color = l.color.unwrap_or([1.0; 3]);
        finite(path, "light.color", &color)?;
        let unit = |what: &str, v: Option<[f32; 3]>, default: Vec3| -> Result<Vec3> {
            let v = v.map(Vec3::from).unwrap_or(default);
            finite(path, what, &v.to_array())?;
            if v.length() < 1e-6 {
                bail!("{}: `{what}` must not be zero", path.display());
            }
            Ok(v.normalize())
        };
        let kind = match l.kind.as_str() {
            "directional" => LightKind::Directional {
                direction: unit("light.direction", l.direction, Vec3::NEG_Y)?,
            },
            "spot" => {
                let position = l.position.with_context(|| {
                    format!("{}: a spot light needs `light.position`", path.display())
                })?;
                finite(path, "light.position", &position)?;
                let cone = l.cone_angle_deg.unwrap_or(60.0);
                if !(1.0..=170.0).contains(&cone) {
                    bail!(
                        "{}: `light.cone_angle_deg` = {cone} is outside 1..=170",
                        path.display()
                    );
                }
                LightKind::Spot {
                    position: Vec3::from(position),
                    direction: unit("light.direction", l.direction, Vec3::NEG_Y)?,
                    cone_angle_deg: cone,
                }
            }
            other => bail!(
                "{}: `light.type` = {other:?}: expected \"directional\" or \"spot\"",
                path.display()
            ),
        };
        scene.light = Light {
            kind,
            color: Vec3::from(color),
        };
    }
    if let Some(c) = file.camera {
        finite(path, "camera.position", &c.position)?;
        finite(path, "camera.target", &c.target)?;
        let fov = c.fov_y_deg.unwrap_or(45.0);
        if !(1.0..=170.0).contains(&fov) {
            bail!(
                "{}: `camera.fov_y_deg` = {fov} is outside 1..=170",
                path.display()
            );
        }
        if (Vec3::from(c.position) - Vec3::from(c.target)).length() < 1e-6 {
            bail!(
                "{}: `camera.position` and `camera.target` coincide",
                path.display()
            );
        }
        scene.camera = Camera {
            position: Vec3::from(c.position),
            target: Vec3::from(c.target),
            up: c.up.map(Vec3::from).unwrap_or(Vec3::Y),
            fov_y_deg: fov,
        };
    }
    for m in file.marks {
        finite(path, &format!("marks.point of {:?}", m.name), &m.point)?;
        let normal = match m.normal {
            Some(n) => {
                finite(path, &format!("marks.normal of {:?}", m.name), &n)?;
                let n = Vec3::from(n);
                if n.length() < 1e-6 {
                    bail!("{}: `marks.normal` of {:?} is zero", path.display(), m.name);
                }
                Some(n.normalize())
            }
            None => None,
        };
        scene.marks.push(super::Mark {
            name: m.name,
            point: Vec3::from(m.point),
            normal,
        });
    }
    if let Some(g) = &file.ground {
        let (lo, hi) = scene.bounds();
        let y = g.height.unwrap_or(lo.y);
        let extent = g.extent.unwrap_or(1.5);
        let albedo = g.albedo.unwrap_or([0.8; 3]);
        finite(path, "ground.height", &[y])?;
        finite(path, "ground.albedo", &albedo)?;
        if !(extent.is_finite() && extent > 0.0) {
            bail!("{}: `ground.extent` = {extent} must be > 0", path.display());
        }
        let c = (lo + hi) * 0.5;
        let half = ((hi - lo).x.max((hi - lo).z) * 0.5 * extent).max(1e-3);
        scene.add_ground(Vec3::new(c.x, y, c.z), half, Vec3::from(albedo));
    }
    if let Some(l) = &file.particle_lighting {
        scene.particle_lighting = parse_particle_lighting(l)
            .map_err(|e| anyhow::anyhow!("{}: `particle_lighting`: {e}", path.display()))?;
    }
    for p in &file.particles {
        scene.particles.push(particles::load(path, p)?);
    }
    if let Some(f) = &file.fog {
        let planes = f.planes.unwrap_or(96);
        if !(1..=MAX_FOG_PLANES).contains(&planes) {
            bail!(
                "{}: `fog.planes` = {planes} is outside 1..={MAX_FOG_PLANES}",
                path.display()
            );
        }
        if !(f.density.is_finite() && f.density >= 0.0) {
            bail!(
                "{}: `fog.density` = {} must be finite and >= 0",
                path.display(),
                f.density
            );
        }
        let color = f.color.unwrap_or([1.0; 3]);
        finite(path, "fog.color", &color)?;
        let g = f.anisotropy.unwrap_or(0.0);
        if !(g > -1.0 && g < 1.0) {
            bail!(
                "{}: `fog.anisotropy` = {g} must lie in (-1, 1)",
                path.display()
            );
        }
        let method = match f.method.as_deref().unwrap_or("planes") {
            "planes" => FogMethod::Planes,
            "raymarch" => FogMethod::Raymarch,
            other => bail!(
                "{}: `fog.method` = {other:?}: expected \"planes\" or \"raymarch\"",
                path.display()
            ),
        };
        scene.fog = Some(Fog {
            planes,
            density: f.density,
            color: Vec3::from(color),
            anisotropy: g,
            method,
            clip_to_light: f.clip_to_light.unwrap_or(true),
        });
    }
    for (name, o) in &file.materials {
        let Some(m) = scene.materials.iter_mut().find(|m| &m.name == name) else {
            let known: Vec<&str> = scene.materials.iter().map(|m| m.name.as_str()).collect();
            bail!(
                "{}: `[materials.{name:?}]`: the model has no such material (it has {})",
                path.display(),
                known.join(", ")
            );
        };
        materials::apply_override(m, o, path)?;
        let named = format!("material {name:?}");
        for w in scene.warnings.iter_mut().filter(|w| w.contains(&named)) {
            w.push_str(&format!(" [overridden by {}]", path.display()));
        }
    }
    if let Some(s) = file.shadow {
        if let Some(v) = s.depth_bias {
            if !v.is_finite() || v < 0.0 {
                bail!(
                    "{}: `shadow.depth_bias` = {v} must be finite and >= 0",
                    path.display()
                );
            }
        }
        scene.bias = BiasSettings {
            constant: s.depth_bias,
        };
    }
    Ok(scene)
}
