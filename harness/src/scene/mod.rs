//! The one scene model every method renders: triangle meshes with translucency materials, one
//! shadow-casting light, a camera and the shadow settings. Loaded from an OBJ + MTL (obj.rs),
//! optionally through a TOML scene file (config.rs).

pub mod config;
pub mod csv;
pub mod lint;
pub mod materials;
pub mod mtl;
pub mod obj;
pub mod particles;
pub mod spectrum;
pub mod texture;

use glam::{DVec3, Mat4, Vec2, Vec3};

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

/// Translucency and reflectance of a surface (paper sec. 3.1), after the MTL conventions of
/// materials.rs.
#[derive(Clone, Debug)]
pub struct Material {
    pub name: String,
    /// Diffuse albedo (MTL Kd), linear.
    pub albedo: Vec3,
    pub albedo_map: Option<TextureImage>,
    /// uv scale (xy) and offset (zw) of the albedo map (`map_Kd -s / -o`), kit texture space.
    pub albedo_transform: [f32; 4],
    /// Specular colour (MTL Ks) and exponent (Ns), for the camera pass's highlights.
    pub specular: Vec3,
    pub shininess: f32,
    /// Transmission t per channel, in [0, 1].
    pub transmission: Vec3,
    /// Coverage alpha (MTL d, or 1 - Tr), in [0, 1].
    pub alpha: f32,
    /// Coverage texture (map_d, or the albedo's alpha), multiplied with alpha; coverage in .r.
    pub alpha_map: Option<TextureImage>,
    pub coverage_transform: [f32; 4],
    /// Textures clamp to the edge (`-clamp on`) instead of repeating.
    pub clamp: bool,
    /// Transmission per wavelength (MTL extension `Tf_spectral v1 ... vK`): K >= 2 samples at the
    /// centres of K equal bins over 400-700 nm. When set, `transmission` holds its RGB band means.
    pub spectral_transmission: Option<Vec<f32>>,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            name: "default".into(),
            albedo: Vec3::splat(0.8),
            albedo_map: None,
            albedo_transform: materials::IDENTITY_UV,
            specular: Vec3::ZERO,
            shininess: 10.0,
            transmission: Vec3::ZERO,
            alpha: 1.0,
            alpha_map: None,
            coverage_transform: materials::IDENTITY_UV,
            clamp: false,
            spectral_transmission: None,
        }
    }
}

impl Material {
    /// Opaque casters go to the depth pass; everything that lets any light through is translucent.
    pub fn is_translucent(&self) -> bool {
        self.class() != materials::MaterialClass::Opaque
    }

    pub fn class(&self) -> materials::MaterialClass {
        use materials::MaterialClass as C;
        let coverage = self.alpha < 1.0 || self.alpha_map.is_some();
        let transmits = self.transmission.max_element() > 0.0;
        match (coverage, transmits) {
            (false, false) => C::Opaque,
            (true, false) => C::Coverage,
            (false, true) => C::Transmissive,
            (true, true) => C::Both,
        }
    }

    /// t at sample `i` of `count` wavelengths (CSSM1, wgsl/cssm1_lookup.wgsl's sampling): the
    /// spectral samples interpolated linearly at that wavelength (clamped at the ends), or for RGB
    /// materials the t of the wavelength's band (the box rule).
    pub fn transmission_at(&self, i: u32, count: u32) -> f32 {
        let nm = spectrum::wavelength_nm(i, count);
        match &self.spectral_transmission {
            Some(samples) => spectrum::sample(samples, nm),
            None => self.transmission[spectrum::band(nm)],
        }
    }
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
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParticleLighting {
    /// One lookup per covered pixel.
    Fragment,
    /// Four lookups per particle (its corners), interpolated.
    Vertex,
}

/// How the fog's single scattering is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

/// Largest shadow map or image side the harness accepts (wgpu's default max texture size).
pub const MAX_TEXTURE_SIDE: u32 = 8192;

impl Scene {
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

    pub fn has_opaque(&self) -> bool {
        self.meshes
            .iter()
            .any(|m| !self.materials[m.material].is_translucent())
    }

    /// The light's view-projection (`light_from_world`, shadow_space.wgsl conventions), fitted to
    /// the scene bounds so the depth range is as tight (and precise) as the scene allows.
    pub fn light_from_world(&self) -> Mat4 {
        let (lo, hi) = self.bounds();
        let center = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        let corners: Vec<Vec3> = (0..8)
            .map(|i| {
                Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                )
            })
            .collect();
        match self.light.kind {
            LightKind::Directional { direction } => {
                let dir = direction.normalize();
                let eye = center - dir * radius * 2.0;
                let view = Mat4::look_at_rh(eye, center, any_up(dir));
                let (mut vlo, mut vhi) =
                    (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
                for c in &corners {
                    let p = view.transform_point3(*c);
                    vlo = vlo.min(p);
                    vhi = vhi.max(p);
                }
                // A small margin keeps surfaces on the bounds off the map's border and clip planes.
                let margin = (vhi - vlo).max_element() * 0.01 + 1e-3;
                let proj = Mat4::orthographic_rh(
                    vlo.x - margin,
                    vhi.x + margin,
                    vlo.y - margin,
                    vhi.y + margin,
                    -vhi.z - margin,
                    -vlo.z + margin,
                );
                proj * view
            }
            LightKind::Spot {
                position,
                direction,
                cone_angle_deg,
            } => {
                let dir = direction.normalize();
                let view = Mat4::look_at_rh(position, position + dir, any_up(dir));
                // Fit near and far to the geometry in front of the light: perspective depth
                // z / w packs everything beyond a few times `near` into the last few 2^-11 steps
                // of an Rgba16Float map, so a near plane far in front of the nearest caster would
                // leave no precision between casters and receivers.
                let (mut near, mut far) = (f32::INFINITY, 1e-3f32);
                for v in self.meshes.iter().flat_map(|m| &m.vertices) {
                    let depth = -view.transform_point3(Vec3::from(v.position)).z;
                    far = far.max(depth);
                    if depth > 0.0 {
                        near = near.min(depth);
                    }
                }
                let far = far * 1.01 + 1e-3;
                let near = (near * 0.95).clamp((far * 1e-3).max(1e-3), far * 0.5);
                let fov = cone_angle_deg.clamp(1.0, 170.0).to_radians();
                Mat4::perspective_rh(fov, 1.0, near, far) * view
            }
        }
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

    /// The light as the shadow passes and receivers see it.
    pub fn shadow_light(&self) -> crate::casters::ShadowLight {
        crate::casters::ShadowLight {
            light_from_world: self.light_from_world(),
            light_position: self.light_position_uniform(),
        }
    }

    /// World-space width of one shadow-map texel at `p` (exact for directional lights; for spot
    /// lights at p's distance), for sizing filter footprints.
    pub fn texel_world_size(&self, p: Vec3) -> f32 {
        let m = self.light_from_world();
        let right = match self.light.kind {
            LightKind::Directional { direction } => {
                let d = direction.normalize();
                any_up(d).cross(d).normalize()
            }
            LightKind::Spot { position, .. } => {
                let d = (p - position).normalize_or(Vec3::NEG_Y);
                any_up(d).cross(d).normalize()
            }
        };
        let a = m.project_point3(p);
        let b = m.project_point3(p + right);
        // NDC spans 2 over the map's width.
        2.0 / (self.shadow_map_size as f32 * (b - a).truncate().length().max(1e-12))
    }

    /// Unit vector towards the light (directional) for shading, or the spot's position.
    pub fn light_position_uniform(&self) -> [f32; 4] {
        match self.light.kind {
            LightKind::Directional { direction } => {
                let d = -direction.normalize();
                [d.x, d.y, d.z, 0.0]
            }
            LightKind::Spot { position, .. } => [position.x, position.y, position.z, 1.0],
        }
    }

    /// The constant depth bias in light-depth units: the scene's `[shadow] depth_bias`, else
    /// `default` (the method's: `methods::default_depth_bias`, which covers its depth format's
    /// rounding). Slopes are the receiver plane's (`receiver_depth_gradient`), not a bigger
    /// constant.
    pub fn depth_bias(&self, default: f32) -> f32 {
        self.bias
            .constant
            .unwrap_or_else(|| default + self.position_rounding_depth())
    }

    /// How far f32 rounding of world positions can move a light depth in this scene: the
    /// shadow pass and the receiver transform the same points by different paths (vertex
    /// shader, interpolation, the light matrix's large translation), each rounding by half an
    /// ulp of the coordinate, so a scene 1e5 from the origin moves depths by about 0.01 world
    /// units, more than the format's step. Two ulps of the farthest coordinate, in light depth:
    /// negligible near the origin (1e-7 for the sample scenes).
    pub fn position_rounding_depth(&self) -> f32 {
        let (lo, hi) = self.bounds();
        if !lo.is_finite() || !hi.is_finite() {
            return 0.0;
        }
        let far = lo.abs().max(hi.abs()).max_element();
        2.0 * far * f32::EPSILON * self.light_depth_per_world()
    }

    /// Light depth per world unit along the light, from the centre of the bounds over their
    /// extent (exact for a directional light, a mean for a spot's perspective depth): the scale
    /// between a depth bias and a distance.
    pub fn light_depth_per_world(&self) -> f32 {
        let (lo, hi) = self.bounds();
        let extent = (hi - lo).max_element().max(1e-3);
        let c = (lo + hi) * 0.5;
        let light_from_world = self.light_from_world();
        (light_from_world
            .project_point3(c + self.light_direction_at(c) * extent)
            .z
            - light_from_world.project_point3(c).z)
            .abs()
            / extent
    }

    /// d(depth)/d(s.xy) of the receiver plane at `p` with normal `n` (zero without one), as
    /// wgsl/shadow_receiver.wgsl's receiver_depth_gradient computes it, in f64.
    pub fn receiver_depth_gradient(&self, p: Vec3, n: Option<Vec3>) -> Vec2 {
        let Some(n) = n.filter(|n| n.length_squared() > 0.0) else {
            return Vec2::ZERO;
        };
        let m = self.light_from_world().as_dmat4();
        let (p, n) = (p.as_dvec3(), n.as_dvec3().normalize());
        let helper = if n.x.abs() > 0.7 { DVec3::Y } else { DVec3::X };
        let a = n.cross(helper).normalize();
        let b = n.cross(a);
        let coord = |q: DVec3| {
            let c = m * q.extend(1.0);
            DVec3::new(0.5 * c.x / c.w + 0.5, 0.5 - 0.5 * c.y / c.w, c.z / c.w)
        };
        let step = |d: DVec3| match self.light.kind {
            LightKind::Directional { .. } => {
                let l = m * d.extend(0.0);
                DVec3::new(0.5 * l.x, -0.5 * l.y, l.z)
            }
            LightKind::Spot { position, .. } => {
                let h = 0.01 * (position.as_dvec3() - p).length().max(1e-3);
                (coord(p + d * h) - coord(p)) / h
            }
        };
        let (da, db) = (step(a), step(b));
        let det = da.x * db.y - db.x * da.y;
        let scale = da
            .truncate()
            .length_squared()
            .max(db.truncate().length_squared());
        // NaN-safe: a NaN det or scale fails the comparison and falls back to zero.
        let spans_a_plane = det.abs() > 1e-6 * scale && scale > 0.0;
        if !spans_a_plane {
            return Vec2::ZERO;
        }
        let g = glam::DVec2::new(db.y * da.z - da.y * db.z, da.x * db.z - db.x * da.z) / det;
        if g.abs().max_element() < 1e30 {
            g.as_vec2()
        } else {
            Vec2::ZERO
        }
    }

    /// Unit direction the light travels at point `p`.
    pub fn light_direction_at(&self, p: Vec3) -> Vec3 {
        match self.light.kind {
            LightKind::Directional { direction } => direction.normalize(),
            LightKind::Spot { position, .. } => (p - position).normalize_or(Vec3::NEG_Y),
        }
    }

    /// The camera's clip_from_world for the scene's image aspect.
    pub fn clip_from_world(&self) -> Mat4 {
        let (w, h) = self.image_size;
        let (lo, hi) = self.bounds();
        let reach = (self.camera.position - (lo + hi) * 0.5).length() + (hi - lo).length();
        let near = (reach * 1e-4).max(1e-3);
        let view = Mat4::look_at_rh(self.camera.position, self.camera.target, self.camera.up);
        Mat4::perspective_rh(
            self.camera.fov_y_deg.to_radians(),
            w as f32 / h as f32,
            near,
            reach * 2.0,
        ) * view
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

/// An up vector not parallel to `dir`. For a light straight down, -Z keeps +X to the right of
/// the shadow map, as a camera looking towards -Z sees it.
fn any_up(dir: Vec3) -> Vec3 {
    if dir.y.abs() > 0.99 {
        Vec3::NEG_Z
    } else {
        Vec3::Y
    }
}
