//! The scene on the GPU: one vertex and one index buffer, a draw list split into opaque and
//! translucent casters, and one material bind group per material. Every method and the camera
//! pass draw from this same upload.

use anyhow::Result;
use glam::Vec3;
use wgpu::util::DeviceExt as _;

use crate::gpu::GpuContext;
use crate::scene::{Material, Scene, TextureImage, Vertex};

/// One mesh's slice of the shared buffers.
#[derive(Clone, Debug)]
pub struct Draw {
    pub first_index: u32,
    pub index_count: u32,
    pub base_vertex: i32,
    pub material: usize,
    pub translucent: bool,
    pub centroid: Vec3,
}

/// `DrawUniforms` of shadow_caster.wgsl.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct DrawUniforms {
    pub world_from_object: [[f32; 4]; 4],
}

/// Material uniform: `CasterMaterial` (translucency.wgsl) first, so casters bind a prefix of it,
/// then the albedo the camera pass reads (`SurfaceMaterial`, harness/lit_common.wgsl).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MaterialUniforms {
    pub transmission: [f32; 3],
    pub alpha: f32,
    pub albedo: [f32; 4],
}

pub struct GpuScene {
    pub vertex_buffer: wgpu::Buffer,
    pub index_buffer: wgpu::Buffer,
    pub draws: Vec<Draw>,
    pub draw_layout: wgpu::BindGroupLayout,
    pub draw_bind_group: wgpu::BindGroup,
    /// Bindings 0-3: uniform, alpha_map, material_sampler, albedo_map.
    pub material_layout: wgpu::BindGroupLayout,
    pub material_bind_groups: Vec<wgpu::BindGroup>,
    /// The scene's materials without their texels (those are on the GPU), for methods that
    /// derive other per-material uniforms (End10's monochrome t, CSSM1's t per wavelength).
    pub materials: Vec<Material>,
    /// Per material: (alpha_map, albedo_map) views, for methods that bind other uniforms.
    material_views: Vec<(wgpu::TextureView, wgpu::TextureView)>,
    material_sampler: wgpu::Sampler,
}

/// The kit's interleaved vertex stream (shadow_caster.wgsl).
pub fn vertex_layout() -> wgpu::VertexBufferLayout<'static> {
    const ATTRIBUTES: [wgpu::VertexAttribute; 3] =
        wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2];
    wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<Vertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &ATTRIBUTES,
    }
}

pub fn uniform_layout_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A 2-D float texture binding. Unfilterable bindings also take depth textures and Rgba32Float
/// without FLOAT32_FILTERABLE (lookups that only use textureLoad).
pub fn texture_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    filterable: bool,
    multisampled: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled,
        },
        count: None,
    }
}

fn upload_texture(ctx: &GpuContext, image: &TextureImage) -> wgpu::TextureView {
    let format = if image.srgb {
        wgpu::TextureFormat::Rgba8UnormSrgb
    } else {
        wgpu::TextureFormat::Rgba8Unorm
    };
    ctx.device
        .create_texture_with_data(
            &ctx.queue,
            &wgpu::TextureDescriptor {
                label: Some(&image.path.display().to_string()),
                size: wgpu::Extent3d {
                    width: image.width,
                    height: image.height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            &image.rgba8,
        )
        .create_view(&Default::default())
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
            draws.push(Draw {
                first_index: indices.len() as u32,
                index_count: mesh.indices.len() as u32,
                base_vertex: vertices.len() as i32,
                material: mesh.material,
                translucent: scene.materials[mesh.material].is_translucent(),
                centroid,
            });
            vertices.extend_from_slice(&mesh.vertices);
            indices.extend_from_slice(&mesh.indices);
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
            entries: &[uniform_layout_entry(0, wgpu::ShaderStages::VERTEX)],
        });
        let identity = DrawUniforms {
            world_from_object: glam::Mat4::IDENTITY.to_cols_array_2d(),
        };
        let draw_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("DrawUniforms"),
            contents: bytemuck::bytes_of(&identity),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let draw_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("DrawUniforms"),
            layout: &draw_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: draw_buffer.as_entire_binding(),
            }],
        });

        let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("material"),
            entries: &[
                uniform_layout_entry(0, wgpu::ShaderStages::FRAGMENT),
                texture_entry(1, wgpu::ShaderStages::FRAGMENT, true, false),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
                texture_entry(3, wgpu::ShaderStages::FRAGMENT, true, false),
            ],
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("material sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let white = |srgb| TextureImage {
            path: "1x1 white".into(),
            width: 1,
            height: 1,
            rgba8: vec![255; 4],
            srgb,
        };
        let white_linear = upload_texture(ctx, &white(false));
        let white_srgb = upload_texture(ctx, &white(true));
        let material_views: Vec<(wgpu::TextureView, wgpu::TextureView)> = scene
            .materials
            .iter()
            .map(|m| {
                let alpha = m
                    .alpha_map
                    .as_ref()
                    .map(|t| upload_texture(ctx, t))
                    .unwrap_or_else(|| white_linear.clone());
                let albedo = m
                    .albedo_map
                    .as_ref()
                    .map(|t| upload_texture(ctx, t))
                    .unwrap_or_else(|| white_srgb.clone());
                (alpha, albedo)
            })
            .collect();
        let material_bind_groups = scene
            .materials
            .iter()
            .zip(&material_views)
            .map(|(m, views)| {
                let uniforms = MaterialUniforms {
                    transmission: m.transmission.to_array(),
                    alpha: m.alpha,
                    albedo: m.albedo.extend(1.0).to_array(),
                };
                material_bind_group(
                    device,
                    &material_layout,
                    &m.name,
                    bytemuck::bytes_of(&uniforms),
                    views,
                    &sampler,
                )
            })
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
            material_sampler: sampler,
            materials: scene
                .materials
                .iter()
                .map(|m| Material {
                    albedo_map: None,
                    alpha_map: None,
                    ..m.clone()
                })
                .collect(),
        }
    }

    /// A bind group in `material_layout` for material `index` with its textures and another
    /// uniform block at binding 0 (per-wavelength or monochrome casters).
    pub fn material_bind_group_with(
        &self,
        ctx: &GpuContext,
        index: usize,
        label: &str,
        uniform: &[u8],
    ) -> wgpu::BindGroup {
        material_bind_group(
            &ctx.device,
            &self.material_layout,
            label,
            uniform,
            &self.material_views[index],
            &self.material_sampler,
        )
    }

    pub fn opaque(&self) -> impl Iterator<Item = &Draw> {
        self.draws.iter().filter(|d| !d.translucent)
    }

    pub fn translucent(&self) -> impl Iterator<Item = &Draw> {
        self.draws.iter().filter(|d| d.translucent)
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

fn material_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    label: &str,
    uniform: &[u8],
    (alpha, albedo): &(wgpu::TextureView, wgpu::TextureView),
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: uniform,
        usage: wgpu::BufferUsages::UNIFORM,
    });
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(alpha),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: wgpu::BindingResource::TextureView(albedo),
            },
        ],
    })
}
