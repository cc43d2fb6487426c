//! The one scene model every method renders: triangle meshes with translucency materials, one
//! shadow-casting light, a camera and the shadow settings. Loaded from an OBJ + MTL (obj.rs) or a
//! glTF 2.0 file (gltf/), optionally through a TOML scene file (config.rs).

pub mod caster_class;
pub mod classify;
pub mod config;
pub mod csv;
pub mod gltf;
pub mod light;
pub mod lint;
pub mod materials;
pub mod mesh_build;
pub mod mtl;
pub mod obj;
pub mod particles;
pub mod spectrum;
pub mod texture;
pub mod texture_cache;

use glam::Vec3;

/// One vertex of the kit's interleaved stream (shadow_caster.wgsl): 32 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
}

/// A texture as RGBA8 rows, top row first (UV origin top-left), with its mip chain.
#[derive(Clone, Debug)]
pub struct TextureImage {
    pub path: std::path::PathBuf,
    pub width: u32,
    pub height: u32,
    /// Level 0 first, down to 1x1 (texture.rs); one level for generated 1x1 textures.
    pub levels: Vec<Vec<u8>>,
    /// True for colour textures (map_Kd), stored as sRGB; false for data (coverage).
    pub srgb: bool,
}

/// Per-texel t over a material's factor: the texture caster_mesh.wgsl binds as transmission_map
/// (.rgb, sRGB-encoded linear t; mips are coverage-weighted means, texture.rs) and its mean.
#[derive(Clone, Debug)]
pub struct TransmissionMap {
    pub texture: std::sync::Arc<TextureImage>,
    /// The coverage-weighted mean of level 0's decoded texels, in f32.
    pub mean: Vec3,
}

/// Translucency and reflectance of a surface (paper sec. 3.1), after the MTL conventions of
/// materials.rs.
#[derive(Clone, Debug)]
pub struct Material {
    pub name: String,
    /// Diffuse albedo (MTL Kd), linear.
    pub albedo: Vec3,
    pub albedo_map: Option<std::sync::Arc<TextureImage>>,
    /// uv scale (xy) and offset (zw) of the albedo map (`map_Kd -s / -o`), kit texture space.
    pub albedo_transform: [f32; 4],
    /// Specular colour (MTL Ks) and exponent (Ns), for the camera pass's highlights.
    pub specular: Vec3,
    pub shininess: f32,
    /// Transmission t per channel, in [0, 1]; with a `transmission_map`, the factor its texels
    /// multiply (the map holds the rest of t, `mean_transmission` the material's mean).
    pub transmission: Vec3,
    /// Coverage alpha (MTL d, or 1 - Tr), in [0, 1].
    pub alpha: f32,
    /// Coverage texture (map_d, or the albedo's alpha), multiplied with alpha; coverage in .r.
    pub alpha_map: Option<std::sync::Arc<TextureImage>>,
    /// Per-texel t multiplied with `transmission`, read at the coverage uv: a textured glTF
    /// `BLEND` or transmission material (gltf/transmission_map.rs).
    pub transmission_map: Option<TransmissionMap>,
    pub coverage_transform: [f32; 4],
    /// Textures clamp to the edge (`-clamp on`) instead of repeating.
    pub clamp: bool,
    /// Transmission per wavelength (MTL extension `Tf_spectral v1 ... vK`): K >= 2 samples at the
    /// centres of K equal bins over 400-700 nm. When set, `transmission` holds its RGB band means.
    pub spectral_transmission: Option<Vec<f32>>,
    /// The class its footprint gives it (caster_class.rs, at load); None: not classified
    /// (a material built by hand), read from its translucency alone.
    pub footprint_class: Option<caster_class::CasterClass>,
    /// The class a scene file forces (`[materials."name"] class`).
    pub forced_class: Option<caster_class::CasterClass>,
}

/// One billboard particle: a sphere of `radius` at `center` with eq. 1's inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Particle {
    pub center: Vec3,
    pub radius: f32,
    pub alpha: f32,
    pub transmission: Vec3,
}

/// A particle system (scene file `[[particles]]`): particles sharing a texture and an albedo.
#[derive(Clone, Debug)]
pub struct ParticleSystem {
    /// Where it came from, for messages and labels.
    pub name: String,
    pub particles: Vec<Particle>,
    /// Coverage in .r (linear); a soft disc when the scene names none.
    pub texture: TextureImage,
    pub albedo: Vec3,
    /// particle_billboard.wgsl's `depth_spread`: 0 planar billboards, 1 depth spread over the sphere.
    pub depth_spread: f32,
    /// Soft-particle fade distance in world units (0: off).
    pub soft_fade: f32,
}

/// Where particles look their shadow up in the camera pass (wgsl/particle_camera.wgsl).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ParticleLighting {
    /// One lookup per covered pixel.
    Fragment,
    /// Four lookups per particle (its corners), interpolated.
    Vertex,
}

/// How the fog's single scattering is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FogMethod {
    /// Mitchell 2004: view-aligned planes (the paper's Figures 3 and 4).
    Planes,
    /// A jittered ray march per pixel through the same visibility.
    Raymarch,
}

/// Homogeneous fog lit by the shadow-casting light (scene file `[fog]`).
#[derive(Clone, Debug)]
pub struct Fog {
    /// Planes (or ray-march steps).
    pub planes: u32,
    /// Scattering per world unit.
    pub density: f32,
    /// Single-scattering albedo.
    pub color: Vec3,
    /// Henyey-Greenstein g in (-1, 1).
    pub anisotropy: f32,
    pub method: FogMethod,
    /// Clip each plane to the light's volume (the same image, fewer fragments).
    pub clip_to_light: bool,
}

#[derive(Clone, Debug)]
pub struct Mesh {
    pub name: String,
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub material: usize,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Light travelling along `direction` (unit), e.g. (0, -1, 0) for a sun straight overhead.
    Directional { direction: Vec3 },
    /// A spot at `position` pointing along `direction`, with full cone angle `cone_angle_deg`.
    Spot {
        position: Vec3,
        direction: Vec3,
        cone_angle_deg: f32,
    },
}

#[derive(Clone, Copy, Debug)]
pub struct Light {
    pub kind: LightKind,
    /// Colour L (linear RGB).
    pub color: Vec3,
}

#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub position: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    pub fov_y_deg: f32,
}

/// The constant depth bias in light-depth units (wgsl/shadow_space.wgsl); `None`: the default.
#[derive(Clone, Copy, Debug, Default)]
pub struct BiasSettings {
    pub constant: Option<f32>,
}

#[derive(Clone, Debug)]
pub struct Scene {
    /// Where it came from (for messages and reports).
    pub source: std::path::PathBuf,
    pub meshes: Vec<Mesh>,
    pub materials: Vec<Material>,
    pub light: Light,
    pub camera: Camera,
    pub ambient: Vec3,
    pub shadow_map_size: u32,
    pub image_size: (u32, u32),
    pub seed: u32,
    pub bias: BiasSettings,
    /// Degenerate (zero-area) triangles dropped while loading.
    pub dropped_degenerate: usize,
    /// Points of interest for `cssm compare` (scene file `[[marks]]`).
    pub marks: Vec<Mark>,
    /// Billboard particle systems (scene file `[[particles]]`).
    pub particles: Vec<ParticleSystem>,
    /// Where particles look their shadow up (scene file `particle_lighting`).
    pub particle_lighting: ParticleLighting,
    /// Fog planes of the camera pass (scene file `[fog]`); None: no fog passes at all.
    pub fog: Option<Fog>,
    /// What the load repaired or found ambiguous, one line each, naming the file and material.
    pub warnings: Vec<String>,
    /// Wall-clock milliseconds of the load's stages, for reports.
    pub load_times: Vec<(String, f64)>,
}

/// A named world-space point that `cssm compare` circles and tabulates.
#[derive(Clone, Debug)]
pub struct Mark {
    pub name: String,
    pub point: Vec3,
    /// The receiving surface's normal, for the receiver-plane depth bias.
    pub normal: Option<Vec3>,
}

/// What a model file holds (obj.rs, gltf/): geometry, materials, and the light and camera a
/// glTF may carry.
pub struct Model {
    pub meshes: Vec<Mesh>,
    pub materials: Vec<Material>,
    /// The file's own light (glTF `KHR_lights_punctual`); None: the bare default.
    pub light: Option<Light>,
    /// The file's own camera and its aspect ratio (width / height) where it gives one.
    pub camera: Option<(Camera, Option<f32>)>,
    pub dropped_degenerate: usize,
    pub warnings: Vec<String>,
    pub load_times: Vec<(String, f64)>,
}

/// Largest shadow map or image side the harness accepts (wgpu's default max texture size).
pub const MAX_TEXTURE_SIDE: u32 = 8192;

impl Scene {
    /// A scene of one model with the defaults of a bare file: the model's own light, else a white
    /// directional light straight down -Y; its own camera, else one framing the bounds; a
    /// 1024-texel map and a 960x540 image (960 wide at the camera's aspect ratio).
    pub fn from_model(path: &std::path::Path, model: Model) -> Scene {
        let mut image_size = (960, 540);
        if let Some((_, Some(aspect))) = model.camera {
            image_size.1 = ((960.0 / aspect).round() as u32).clamp(1, MAX_TEXTURE_SIDE);
        }
        let mut scene = Scene {
            source: path.to_path_buf(),
            meshes: model.meshes,
            materials: model.materials,
            light: model.light.unwrap_or(Light {
                kind: LightKind::Directional {
                    direction: Vec3::NEG_Y,
                },
                color: Vec3::ONE,
            }),
            camera: Scene::framing_camera(Vec3::ZERO, Vec3::ONE),
            ambient: Vec3::splat(0.08),
            shadow_map_size: 1024,
            image_size,
            seed: 1,
            bias: Default::default(),
            dropped_degenerate: model.dropped_degenerate,
            marks: Vec::new(),
            particles: Vec::new(),
            particle_lighting: ParticleLighting::Vertex,
            fog: None,
            warnings: model.warnings,
            load_times: model.load_times,
        };
        scene.camera = match model.camera {
            Some((camera, _)) => camera,
            None => {
                let (lo, hi) = scene.bounds();
                Scene::framing_camera(lo, hi)
            }
        };
        scene
    }

    /// Axis-aligned bounds of all vertices and particle spheres.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for m in &self.meshes {
            for v in &m.vertices {
                let p = Vec3::from(v.position);
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        for p in self.particles.iter().flat_map(|s| &s.particles) {
            lo = lo.min(p.center - Vec3::splat(p.radius));
            hi = hi.max(p.center + Vec3::splat(p.radius));
        }
        if !lo.is_finite() {
            return (Vec3::splat(-1.0), Vec3::splat(1.0));
        }
        (lo, hi)
    }

    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.indices.len() / 3).sum()
    }

    /// Whether the planned opaque pass has any caster (opaque or cut-out meshes), as
    /// `GpuScene::has_opaque` says of the uploaded scene.
    pub fn has_opaque(&self) -> bool {
        self.meshes.iter().any(|m| {
            self.materials[m.material].caster_class() != caster_class::CasterClass::Stochastic
        })
    }

    /// Adds an opaque square floor of half size `half` centred at `centre`, facing up.
    pub fn add_ground(&mut self, centre: Vec3, half: f32, albedo: Vec3) {
        let material = self.materials.len();
        self.materials.push(Material {
            name: "ground".into(),
            albedo,
            ..Default::default()
        });
        let v = |dx: f32, dz: f32, u: f32, w: f32| Vertex {
            position: (centre + Vec3::new(dx * half, 0.0, dz * half)).to_array(),
            normal: [0.0, 1.0, 0.0],
            uv: [u, w],
        };
        self.meshes.push(Mesh {
            name: "ground".into(),
            vertices: vec![
                v(-1.0, -1.0, 0.0, 0.0),
                v(1.0, -1.0, 1.0, 0.0),
                v(1.0, 1.0, 1.0, 1.0),
                v(-1.0, 1.0, 0.0, 1.0),
            ],
            indices: vec![0, 2, 1, 0, 3, 2],
            material,
        });
    }

    /// A camera that frames the bounds from above and to the side (used for bare OBJ files).
    pub fn framing_camera(lo: Vec3, hi: Vec3) -> Camera {
        let center = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        let fov_y_deg: f32 = 45.0;
        let distance = radius / (fov_y_deg.to_radians() * 0.5).sin() * 1.05;
        let dir = Vec3::new(0.45, 0.75, 1.0).normalize();
        Camera {
            position: center + dir * distance,
            target: center,
            up: Vec3::Y,
            fov_y_deg,
        }
    }
}
