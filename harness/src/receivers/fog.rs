//! The fog of the camera pass (wgsl/fog_planes.wgsl, wgsl/fog_raymarch.wgsl) on the Rust side:
//! its uniforms, and Mitchell's view-aligned planes between the near and far bounds of the scene,
//! each clipped on the CPU to the part of the screen where the light's volume is (the fog
//! outside it scatters nothing, so the clip changes no pixel and saves the fragments).

use anyhow::Result;
use glam::{Mat4, Vec3, Vec4Swizzles as _};

use super::camera_receiver::{BuiltReceiver, CameraReceiver, CameraSetup, Groups, ReceiverFrame};
use super::pipeline::{add, ReceiverPipelines};
use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::kit::mirror::Mirror;
use crate::scene::{Fog, FogMethod, Scene};

/// The fog's receiver modules: Mitchell's planes, and the ray march.
pub const PLANES_MODULE: &str = "fog_planes.wgsl";
pub const RAYMARCH_MODULE: &str = "fog_raymarch.wgsl";

/// `FogUniforms` of wgsl/fog_scattering.wgsl.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FogUniforms {
    pub camera_right: [f32; 4],
    pub camera_up: [f32; 4],
    pub camera_forward: [f32; 4],
    pub scattering: [f32; 4],
    pub march: [f32; 4],
}

/// `FogPlane` of wgsl/fog_planes.wgsl (an instance-rate vertex stream).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FogPlane {
    pub ndc_rect: [f32; 4],
    pub depth_spacing: [f32; 2],
}

pub fn mirrors() -> Vec<Mirror> {
    vec![
        crate::mirror!(FogUniforms => "FogUniforms" in "fog_scattering.wgsl" {
            "camera_right": camera_right, "camera_up": camera_up, "camera_forward": camera_forward,
            "scattering": scattering, "march": march,
        }),
    ]
}

/// The instance stream of FogPlane.
pub fn plane_layout() -> wgpu::VertexBufferLayout<'static> {
    const ATTRIBUTES: [wgpu::VertexAttribute; 2] =
        wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x2];
    wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<FogPlane>() as u64,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes: &ATTRIBUTES,
    }
}

/// The camera's unit forward, right and up, and tan of the half field of view along x and y.
pub fn camera_basis(scene: &Scene) -> (Vec3, Vec3, Vec3, f32, f32) {
    let c = &scene.camera;
    let forward = (c.target - c.position).normalize();
    let right = forward.cross(c.up).normalize();
    let up = right.cross(forward);
    let tan_y = (c.fov_y_deg.to_radians() * 0.5).tan();
    let aspect = scene.image_size.0 as f32 / scene.image_size.1 as f32;
    (forward, right, up, tan_y * aspect, tan_y)
}

/// The fog's (near, far) bounds along the view axis: the scene's bounding box.
pub fn depth_range(scene: &Scene) -> (f32, f32) {
    let (forward, ..) = camera_basis(scene);
    let (lo, hi) = scene.bounds();
    let eye = scene.camera.position;
    let (mut near, mut far) = (f32::INFINITY, 0.0f32);
    for i in 0..8 {
        let corner = Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let d = (corner - eye).dot(forward);
        near = near.min(d);
        far = far.max(d);
    }
    let min_near = (far * 1e-3).max(1e-3);
    (near.max(min_near), far.max(min_near * 2.0))
}

pub fn uniforms(scene: &Scene, fog: &Fog, seed: u32) -> FogUniforms {
    let (forward, right, up, tan_x, tan_y) = camera_basis(scene);
    let (_, far) = depth_range(scene);
    let sigma = fog.color * fog.density;
    FogUniforms {
        camera_right: (right * tan_x).extend(0.0).to_array(),
        camera_up: (up * tan_y).extend(0.0).to_array(),
        camera_forward: forward.extend(0.0).to_array(),
        scattering: sigma.extend(fog.anisotropy).to_array(),
        march: [fog.planes as f32, f32::from_bits(seed), far, 0.0],
    }
}

/// Corners of the light's volume (its shadow-map frustum) in world space.
fn light_volume(light_from_world: Mat4) -> [Vec3; 8] {
    let world_from_light = light_from_world.inverse();
    std::array::from_fn(|i| {
        let ndc = Vec3::new(
            if i & 1 == 0 { -1.0 } else { 1.0 },
            if i & 2 == 0 { -1.0 } else { 1.0 },
            if i & 4 == 0 { 0.0 } else { 1.0 },
        );
        world_from_light.project_point3(ndc)
    })
}

/// The planes, far to near: each at its distance along the view axis with the spacing to the
/// next, covering the whole screen, or with `fog.clip_to_light` the screen rectangle of its
/// intersection with the light's volume (planes that miss it are left out).
pub fn planes(scene: &Scene, fog: &Fog) -> Vec<FogPlane> {
    let (near, far) = depth_range(scene);
    let spacing = (far - near) / fog.planes as f32;
    let (forward, ..) = camera_basis(scene);
    let eye = scene.camera.position;
    let clip_from_world = scene.clip_from_world();
    let corners = light_volume(scene.light_from_world());
    // The 12 edges of the volume: corner pairs differing in one bit.
    let edges: Vec<(Vec3, Vec3)> = (0..8)
        .flat_map(|i| {
            [1, 2, 4]
                .into_iter()
                .filter(move |b| i & b == 0)
                .map(move |b| (corners[i], corners[i | b]))
        })
        .collect();
    let mut out = Vec::new();
    for k in (0..fog.planes).rev() {
        let d = near + (k as f32 + 0.5) * spacing;
        let rect = if fog.clip_to_light {
            let (mut lo, mut hi) = (
                glam::Vec2::splat(f32::INFINITY),
                glam::Vec2::splat(f32::NEG_INFINITY),
            );
            for (a, b) in &edges {
                let (da, db) = ((*a - eye).dot(forward) - d, (*b - eye).dot(forward) - d);
                if da * db > 0.0 || da == db {
                    continue;
                }
                let p = *a + (*b - *a) * (da / (da - db));
                let clip = clip_from_world * p.extend(1.0);
                let ndc = clip.xy() / clip.w;
                lo = lo.min(ndc);
                hi = hi.max(ndc);
            }
            let lo = lo.max(glam::Vec2::NEG_ONE);
            let hi = hi.min(glam::Vec2::ONE);
            if !(lo.x < hi.x && lo.y < hi.y) {
                continue;
            }
            [lo.x, lo.y, hi.x, hi.y]
        } else {
            [-1.0, -1.0, 1.0, 1.0]
        };
        out.push(FogPlane {
            ndc_rect: rect,
            depth_spacing: [d, spacing],
        });
    }
    out
}

/// The fog's camera receiver: Mitchell's planes (wgsl/fog_planes.wgsl), items of the
/// far-to-near translucent pass, or the ray march (wgsl/fog_raymarch.wgsl), a full-screen pass
/// of its own before it. Both read the opaque depth.
pub struct FogReceiver {
    method: FogMethod,
    pipeline: wgpu::RenderPipeline,
}

impl FogReceiver {
    pub fn build(setup: &CameraSetup<'_>) -> BuiltReceiver {
        let Some(fog) = &setup.scene.fog else {
            return Ok(None);
        };
        let (module, vertex, fragment, buffers, depth_write) = match fog.method {
            FogMethod::Planes => (
                PLANES_MODULE,
                "vs_fog_plane",
                "fs_fog_plane",
                vec![plane_layout()],
                Some(false),
            ),
            FogMethod::Raymarch => (
                RAYMARCH_MODULE,
                "vs_fog_raymarch",
                "fs_fog_raymarch",
                vec![],
                None,
            ),
        };
        let p = ReceiverPipelines::new(
            setup,
            module,
            [Some(setup.scene_layout), None, None],
            vertex,
            buffers,
        )?;
        let pipeline = p.build(module, fragment, add(), depth_write);
        Ok(Some(Box::new(Self {
            method: fog.method,
            pipeline,
        })))
    }
}

impl CameraReceiver for FogReceiver {
    fn reads_scene_depth(&self) -> bool {
        true
    }

    fn frame<'a>(
        &'a self,
        ctx: &GpuContext,
        scene: &Scene,
        _: &'a GpuScene,
    ) -> Result<Box<dyn ReceiverFrame + 'a>> {
        let planes = match (&scene.fog, self.method) {
            (Some(f), FogMethod::Planes) => super::fog::planes(scene, f),
            _ => Vec::new(),
        };
        let buffer = (!planes.is_empty()).then(|| {
            wgpu::util::DeviceExt::create_buffer_init(
                &ctx.device,
                &wgpu::util::BufferInitDescriptor {
                    label: Some("fog planes"),
                    contents: bytemuck::cast_slice(&planes),
                    usage: wgpu::BufferUsages::VERTEX,
                },
            )
        });
        Ok(Box::new(FogFrame {
            fog: self,
            items: planes
                .iter()
                .enumerate()
                .map(|(k, p)| (p.depth_spacing[0], k as u32))
                .collect(),
            buffer,
        }))
    }
}

struct FogFrame<'a> {
    fog: &'a FogReceiver,
    items: Vec<(f32, u32)>,
    buffer: Option<wgpu::Buffer>,
}

impl ReceiverFrame for FogFrame<'_> {
    fn own_pass(&self) -> Option<&'static str> {
        (self.fog.method == FogMethod::Raymarch).then_some("camera fog (ray march)")
    }

    fn draw_own_pass(&self, pass: &mut wgpu::RenderPass<'_>, groups: &Groups<'_>) {
        pass.set_pipeline(&self.fog.pipeline);
        pass.set_bind_group(0, groups.scene.expect("fog reads the scene group"), &[]);
        pass.draw(0..3, 0..1);
    }

    fn items(&self) -> Vec<(f32, u32)> {
        self.items.clone()
    }

    fn bind(&self, pass: &mut wgpu::RenderPass<'_>, groups: &Groups<'_>) {
        pass.set_bind_group(0, groups.scene.expect("fog reads the scene group"), &[]);
        if let Some(buffer) = &self.buffer {
            pass.set_vertex_buffer(0, buffer.slice(..));
        }
    }

    fn draw_item(&self, pass: &mut wgpu::RenderPass<'_>, item: u32) {
        pass.set_pipeline(&self.fog.pipeline);
        pass.draw(0..6, item..item + 1);
    }
}
