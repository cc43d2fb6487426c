//! The scene on the GPU: one vertex and one index buffer with a draw list split into opaque and
//! translucent meshes and one material bind group per material (materials.rs), plus one instance
//! buffer and bind group per particle system. Every method and the camera pass draw from this
//! same upload.

use crate::scene::caster_class::CasterClass;
use anyhow::Result;
use glam::Vec3;
use wgpu::util::DeviceExt as _;

use crate::gpu::resources::{
    bind_group, sampler_entry, texture_entry, uniform_buffer, uniform_entry, upload_texture,
};
use crate::gpu::streams::ParticleInstance;
use crate::gpu::GpuContext;
use crate::kit::mirror::Mirror;
use crate::scene::{Material, ParticleSystem, Scene, Vertex};

pub use super::materials::MaterialUniforms;
use super::materials::{self, material_bind_group, MaterialViews};

/// One mesh's slice of the shared buffers.
#[derive(Clone, Debug)]
pub struct Draw {
    pub first_index: u32,
    pub index_count: u32,
    pub base_vertex: i32,
    pub material: usize,
    /// Which shadow pass casts it under the plan (scene/caster_class.rs).
    pub caster: CasterClass,
    pub centroid: Vec3,
    /// Axis-aligned bounds of the mesh (for culling against the light's frustum).
    pub bounds: (Vec3, Vec3),
}

impl Draw {
    /// Lets light through where sampled (the camera's translucent receivers): any class but
    /// opaque.
    pub fn translucent(&self) -> bool {
        self.caster != CasterClass::Opaque
    }
}

/// `DrawUniforms` of shadow_caster.wgsl.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct DrawUniforms {
    pub world_from_object: [[f32; 4]; 4],
}

/// `ParticleSystem` of particle_billboard.wgsl.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ParticleSystemUniforms {
    pub albedo: [f32; 3],
    pub depth_spread: f32,
    pub soft_fade: f32,
    pub _pad: [f32; 3],
}

pub fn mirrors() -> Vec<Mirror> {
    vec![
        crate::mirror!(DrawUniforms => "DrawUniforms" in "shadow_caster.wgsl" {
            "world_from_object": world_from_object,
        }),
        crate::mirror!(prefix MaterialUniforms => "CasterMaterial" in "translucency.wgsl" {
            "transmission": transmission, "alpha": alpha, "coverage_transform": coverage_transform,
        }),
        crate::mirror!(MaterialUniforms => "SurfaceMaterial" in "harness/surface.wgsl" {
            "caster": transmission, "albedo": albedo, "albedo_transform": albedo_transform,
            "specular": specular,
        }),
        crate::mirror!(ParticleSystemUniforms => "ParticleSystem" in "particle_billboard.wgsl" {
            "albedo": albedo, "depth_spread": depth_spread, "soft_fade": soft_fade,
        }),
    ]
}

/// One particle system on the GPU.
pub struct GpuParticles {
    /// The particles in file order (shadow passes are order-independent).
    pub instances: wgpu::Buffer,
    /// The same particles as CPU data, for the camera pass's far-to-near order.
    pub data: Vec<ParticleInstance>,
    pub count: u32,
    /// Group 2 of caster_particles.wgsl and particle_camera.wgsl.
    pub group: wgpu::BindGroup,
    pub centroid: Vec3,
}

pub struct GpuScene {
    pub vertex_buffer: wgpu::Buffer,
    pub index_buffer: wgpu::Buffer,
    pub draws: Vec<Draw>,
    pub draw_layout: wgpu::BindGroupLayout,
    pub draw_bind_group: wgpu::BindGroup,
    /// Bindings 0-4: uniform, alpha_map, material_sampler, transmission_map, albedo_map.
    pub material_layout: wgpu::BindGroupLayout,
    pub material_bind_groups: Vec<wgpu::BindGroup>,
    /// The scene's materials without their texels (those are on the GPU), for methods that
    /// derive other per-material uniforms (CSSM1's t per wavelength).
    pub materials: Vec<Material>,
    /// Bindings 0-2 of particle_bindings.wgsl.
    pub particle_layout: wgpu::BindGroupLayout,
    pub particles: Vec<GpuParticles>,
    /// Per material: its texture views and sampler, for methods that bind other uniforms.
    material_views: Vec<MaterialViews>,
}

impl GpuScene {
    pub fn upload(ctx: &GpuContext, scene: &Scene) -> Result<Self> {
        ctx.checked("scene upload", || Self::upload_unchecked(ctx, scene))
    }

    fn upload_unchecked(ctx: &GpuContext, scene: &Scene) -> Self {
        let device = &ctx.device;
        let mut vertices: Vec<Vertex> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut draws = Vec::new();
        for mesh in &scene.meshes {
            let centroid = mesh
                .vertices
                .iter()
                .map(|v| Vec3::from(v.position))
                .sum::<Vec3>()
                / mesh.vertices.len().max(1) as f32;
            let bounds = mesh.vertices.iter().fold(
                (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
                |(lo, hi), v| {
                    (
                        lo.min(Vec3::from(v.position)),
                        hi.max(Vec3::from(v.position)),
                    )
                },
            );
            draws.push(Draw {
                bounds,
                first_index: indices.len() as u32,
                index_count: mesh.indices.len() as u32,
                base_vertex: vertices.len() as i32,
                material: mesh.material,
                caster: scene.materials[mesh.material].caster_class(),
                centroid,
            });
            vertices.extend_from_slice(&mesh.vertices);
            indices.extend_from_slice(&mesh.indices);
        }
        // wgpu refuses zero-sized vertex buffers: a particles-only scene gets one dummy vertex.
        if vertices.is_empty() {
            vertices.push(Vertex::default());
            indices.extend([0, 0, 0]);
        }
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene vertices"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene indices"),
            contents: bytemuck::cast_slice(&indices),
            usage: wgpu::BufferUsages::INDEX,
        });

        let draw_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("DrawUniforms"),
            entries: &[uniform_entry::<DrawUniforms>(0, wgpu::ShaderStages::VERTEX)],
        });
        let identity = DrawUniforms {
            world_from_object: glam::Mat4::IDENTITY.to_cols_array_2d(),
        };
        let draw_buffer = uniform_buffer(ctx, "DrawUniforms", bytemuck::bytes_of(&identity));
        let draw_bind_group = bind_group(
            device,
            "DrawUniforms",
            &draw_layout,
            &[draw_buffer.as_entire_binding()],
        );

        let fragment = wgpu::ShaderStages::FRAGMENT;
        let material_layout = materials::layout(device);
        let material_views = materials::views(ctx, scene);
        let material_bind_groups = scene
            .materials
            .iter()
            .zip(&material_views)
            .map(|(m, views)| {
                material_bind_group(
                    ctx,
                    &material_layout,
                    &m.name,
                    bytemuck::bytes_of(&MaterialUniforms::new(m)),
                    views,
                )
            })
            .collect();

        let vertex_fragment = wgpu::ShaderStages::VERTEX_FRAGMENT;
        let particle_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("particle system"),
            entries: &[
                uniform_entry::<ParticleSystemUniforms>(0, vertex_fragment),
                texture_entry(1, fragment, true, false),
                sampler_entry(2, fragment, wgpu::SamplerBindingType::Filtering),
            ],
        });
        let clamp_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("particle sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let particles = scene
            .particles
            .iter()
            .map(|system| upload_particles(ctx, &particle_layout, &clamp_sampler, system))
            .collect();
        Self {
            vertex_buffer,
            index_buffer,
            draws,
            draw_layout,
            draw_bind_group,
            material_layout,
            material_bind_groups,
            material_views,
            particle_layout,
            particles,
            materials: scene
                .materials
                .iter()
                .map(|m| Material {
                    albedo_map: None,
                    alpha_map: None,
                    transmission_map: None,
                    ..m.clone()
                })
                .collect(),
        }
    }

    /// A bind group in `material_layout` for material `index` with its textures and another
    /// uniform block at binding 0 (CSSM1's per-wavelength casters).
    pub fn material_bind_group_with(
        &self,
        ctx: &GpuContext,
        index: usize,
        label: &str,
        uniform: &[u8],
    ) -> wgpu::BindGroup {
        material_bind_group(
            ctx,
            &self.material_layout,
            label,
            uniform,
            &self.material_views[index],
        )
    }

    /// Opaque surfaces (the camera's opaque receivers).
    pub fn opaque(&self) -> impl Iterator<Item = &Draw> {
        self.draws.iter().filter(|d| !d.translucent())
    }

    /// Surfaces that let light through (the camera's translucent receivers).
    pub fn translucent(&self) -> impl Iterator<Item = &Draw> {
        self.draws.iter().filter(|d| d.translucent())
    }

    /// The mesh draws a shadow pass casts as `class`: the per-material plan, or with `plan`
    /// false the full pipeline (cut-outs go through the translucent passes as stochastic).
    pub fn casters(&self, class: CasterClass, plan: bool) -> impl Iterator<Item = &Draw> {
        self.draws.iter().filter(move |d| {
            let cast = match d.caster {
                CasterClass::Cutout if !plan => CasterClass::Stochastic,
                c => c,
            };
            cast == class
        })
    }

    /// Casters of the opaque pass under the plan (opaque and cut-out meshes).
    pub fn has_opaque(&self) -> bool {
        self.draws
            .iter()
            .any(|d| d.caster != CasterClass::Stochastic)
    }

    /// Stochastic meshes under the plan, or any particles: casters the stochastic passes draw.
    pub fn has_stochastic(&self) -> bool {
        self.casters(CasterClass::Stochastic, true).next().is_some() || !self.particles.is_empty()
    }

    /// Binds the shared buffers (and the draw uniforms at `draw_group`) on a render pass.
    pub fn bind_geometry(&self, pass: &mut wgpu::RenderPass<'_>, draw_group: u32) {
        pass.set_vertex_buffer(0, self.vertex_buffer.slice(..));
        pass.set_index_buffer(self.index_buffer.slice(..), wgpu::IndexFormat::Uint32);
        pass.set_bind_group(draw_group, &self.draw_bind_group, &[]);
    }

    /// Issues one draw; `material_group` binds its material when given.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, draw: &Draw, material_group: Option<u32>) {
        if let Some(group) = material_group {
            pass.set_bind_group(group, &self.material_bind_groups[draw.material], &[]);
        }
        pass.draw_indexed(
            draw.first_index..draw.first_index + draw.index_count,
            draw.base_vertex,
            0..1,
        );
    }
}

fn upload_particles(
    ctx: &GpuContext,
    layout: &wgpu::BindGroupLayout,
    sampler: &wgpu::Sampler,
    system: &ParticleSystem,
) -> GpuParticles {
    let data: Vec<ParticleInstance> = system
        .particles
        .iter()
        .map(|p| ParticleInstance {
            center_radius: p.center.extend(p.radius).to_array(),
            translucency: p.transmission.extend(p.alpha).to_array(),
        })
        .collect();
    let instances = ctx
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&system.name),
            contents: bytemuck::cast_slice(&data),
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        });
    let uniforms = ParticleSystemUniforms {
        albedo: system.albedo.to_array(),
        depth_spread: system.depth_spread,
        soft_fade: system.soft_fade,
        _pad: [0.0; 3],
    };
    let buffer = uniform_buffer(ctx, &system.name, bytemuck::bytes_of(&uniforms));
    let texture = upload_texture(ctx, &system.texture);
    let group = bind_group(
        &ctx.device,
        &system.name,
        layout,
        &[
            buffer.as_entire_binding(),
            wgpu::BindingResource::TextureView(&texture),
            wgpu::BindingResource::Sampler(sampler),
        ],
    );
    let centroid =
        system.particles.iter().map(|p| p.center).sum::<Vec3>() / data.len().max(1) as f32;
    GpuParticles {
        instances,
        count: data.len() as u32,
        data,
        group,
        centroid,
    }
}
