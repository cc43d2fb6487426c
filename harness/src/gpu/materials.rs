//! Materials on the GPU: the uniform block (`CasterMaterial` of translucency.wgsl first, then the
//! camera pass's `SurfaceMaterial`), each material's textures (uploaded once however many
//! materials share them) and its bind group, in one layout that caster_mesh.wgsl's group 2 and
//! harness/wgsl/surface.wgsl read.

use crate::gpu::resources::{
    bind_group, sampler_entry, texture_entry, uniform_buffer, uniform_entry, upload_texture,
};
use crate::gpu::GpuContext;
use crate::scene::{Material, Scene, TextureImage};

/// Material uniform: `CasterMaterial` (translucency.wgsl) first, so casters bind a prefix of it,
/// then what the camera pass reads (`SurfaceMaterial`, harness/wgsl/lit_surface.wgsl).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MaterialUniforms {
    pub transmission: [f32; 3],
    pub alpha: f32,
    pub coverage_transform: [f32; 4],
    pub albedo: [f32; 4],
    pub albedo_transform: [f32; 4],
    pub specular: [f32; 4],
}

impl MaterialUniforms {
    pub fn new(m: &Material) -> Self {
        Self {
            // With a transmission map this is the factor its texels multiply (caster_mesh.wgsl).
            transmission: m.transmission.to_array(),
            alpha: m.alpha,
            coverage_transform: m.coverage_transform,
            albedo: m.albedo.extend(1.0).to_array(),
            albedo_transform: m.albedo_transform,
            specular: m.specular.extend(m.shininess).to_array(),
        }
    }
}

/// One material's textures (1x1 white where it has none) and sampler.
#[derive(Clone)]
pub struct MaterialViews {
    pub alpha: wgpu::TextureView,
    pub transmission: wgpu::TextureView,
    pub albedo: wgpu::TextureView,
    pub sampler: wgpu::Sampler,
}

/// Bindings 0-4: the uniform, alpha_map, material_sampler and transmission_map of
/// caster_mesh.wgsl, and surface.wgsl's albedo_map.
pub fn layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let fragment = wgpu::ShaderStages::FRAGMENT;
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("material"),
        entries: &[
            uniform_entry::<MaterialUniforms>(0, fragment),
            texture_entry(1, fragment, true, false),
            sampler_entry(2, fragment, wgpu::SamplerBindingType::Filtering),
            texture_entry(3, fragment, true, false),
            texture_entry(4, fragment, true, false),
        ],
    })
}

/// Every material's views, one GPU texture per shared texture.
pub fn views(ctx: &GpuContext, scene: &Scene) -> Vec<MaterialViews> {
    let (repeat, clamp) = (material_sampler(ctx, false), material_sampler(ctx, true));
    let white_linear = upload_texture(ctx, &white(false));
    let white_srgb = upload_texture(ctx, &white(true));
    let mut uploaded: std::collections::HashMap<*const TextureImage, wgpu::TextureView> =
        std::collections::HashMap::new();
    let mut view_of = |t: &Option<std::sync::Arc<TextureImage>>, none: &wgpu::TextureView| match t {
        Some(t) => uploaded
            .entry(std::sync::Arc::as_ptr(t))
            .or_insert_with(|| upload_texture(ctx, t))
            .clone(),
        None => none.clone(),
    };
    scene
        .materials
        .iter()
        .map(|m| MaterialViews {
            alpha: view_of(&m.alpha_map, &white_linear),
            transmission: view_of(
                &m.transmission_map.as_ref().map(|t| t.texture.clone()),
                &white_srgb,
            ),
            albedo: view_of(&m.albedo_map, &white_srgb),
            sampler: if m.clamp { &clamp } else { &repeat }.clone(),
        })
        .collect()
}

pub fn material_bind_group(
    ctx: &GpuContext,
    layout: &wgpu::BindGroupLayout,
    label: &str,
    uniform: &[u8],
    views: &MaterialViews,
) -> wgpu::BindGroup {
    let buffer = uniform_buffer(ctx, label, uniform);
    bind_group(
        &ctx.device,
        label,
        layout,
        &[
            buffer.as_entire_binding(),
            wgpu::BindingResource::TextureView(&views.alpha),
            wgpu::BindingResource::Sampler(&views.sampler),
            wgpu::BindingResource::TextureView(&views.transmission),
            wgpu::BindingResource::TextureView(&views.albedo),
        ],
    )
}

/// A 1x1 white texture (no coverage, transmission or albedo map).
fn white(srgb: bool) -> TextureImage {
    TextureImage::single(std::path::Path::new("1x1 white"), 1, 1, vec![255; 4], srgb)
}

/// Trilinear material sampling, repeating or clamped to the edge (`-clamp on`).
fn material_sampler(ctx: &GpuContext, clamp: bool) -> wgpu::Sampler {
    let address = if clamp {
        wgpu::AddressMode::ClampToEdge
    } else {
        wgpu::AddressMode::Repeat
    };
    ctx.device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some(if clamp {
            "material (clamp)"
        } else {
            "material"
        }),
        address_mode_u: address,
        address_mode_v: address,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    })
}
