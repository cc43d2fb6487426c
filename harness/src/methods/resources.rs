//! GPU resources the methods share: shadow textures, the 9-tap PCF depth map, samplers and the
//! shadow-map picture.

use anyhow::Result;

use super::casters::SHADOW_DEPTH_FORMAT;
use crate::gpu::GpuContext;

/// Grey picture of a depth map (nearer = darker, 1.0 = white), optionally multiplied by a colour
/// map of the same size (Gos04 / Fil09).
pub fn depth_picture(depths: &[f32], tint: Option<&[[f32; 4]]>) -> Vec<u8> {
    let texels: Vec<[f32; 4]> = depths.iter().map(|&d| [d, d, d, 1.0]).collect();
    let mut rgba = crate::plot::image_io::depth_map_picture(&texels);
    if let Some(tint) = tint {
        for (px, t) in rgba.chunks_exact_mut(4).zip(tint) {
            for c in 0..3 {
                px[c] = (px[c] as f32 * crate::plot::image_io::linear_to_srgb(t[c])) as u8;
            }
        }
    }
    rgba
}

/// A `size` x `size` texture with `layers` layers and `samples` samples.
pub fn shadow_texture(
    ctx: &GpuContext,
    label: &str,
    size: u32,
    layers: u32,
    samples: u32,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> Result<wgpu::Texture> {
    crate::gpu::resources::texture_2d(ctx, label, (size, size), layers, samples, format, usage)
}

/// Bilinear, clamp to edge: the colour maps of Gos04 / Fil09.
pub fn linear_sampler(ctx: &GpuContext) -> wgpu::Sampler {
    ctx.device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("shadow colour"),
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    })
}

/// A depth map filtered by the 9-tap PCF (wgsl/pcf9_lookup.wgsl), one layer or one per
/// wavelength, with its comparison sampler: the shadow data of Williams 78 and End10, the depth
/// part of Gos04 / Fil09, and CSSM1's layers.
pub struct PcfDepthMap {
    pub size: u32,
    texture: wgpu::Texture,
    /// Render-target view of each layer.
    pub layers: Vec<wgpu::TextureView>,
    /// What the lookup binds: a 2-D view for one layer, a 2-D array otherwise.
    pub sampled: wgpu::TextureView,
    pub dimension: wgpu::TextureViewDimension,
    pub sampler: wgpu::Sampler,
}

/// The comparison sampler of every 9-tap PCF lookup: compare Less (lit where the receiver is
/// nearer than the stored depth), bilinear (hardware PCF), clamp to the edge.
pub fn compare_sampler(ctx: &GpuContext, label: &str) -> wgpu::Sampler {
    ctx.device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some(label),
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        compare: Some(wgpu::CompareFunction::Less),
        ..Default::default()
    })
}

impl PcfDepthMap {
    pub fn new(ctx: &GpuContext, label: &str, size: u32, layers: u32) -> Result<Self> {
        use wgpu::TextureUsages as U;
        let texture = shadow_texture(
            ctx,
            label,
            size,
            layers,
            1,
            SHADOW_DEPTH_FORMAT,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | U::COPY_SRC,
        )?;
        let layer_views = (0..layers)
            .map(|layer| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        let dimension = if layers == 1 {
            wgpu::TextureViewDimension::D2
        } else {
            wgpu::TextureViewDimension::D2Array
        };
        let sampled = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(dimension),
            ..Default::default()
        });
        let sampler = compare_sampler(ctx, "shadow compare");
        Ok(Self {
            size,
            texture,
            layers: layer_views,
            sampled,
            dimension,
            sampler,
        })
    }

    /// The map and its comparison sampler, as the visibility modules bind them first.
    pub fn visibility_resources(&self) -> Vec<wgpu::BindingResource<'_>> {
        vec![
            wgpu::BindingResource::TextureView(&self.sampled),
            wgpu::BindingResource::Sampler(&self.sampler),
        ]
    }

    /// The shadow-map picture of `depths` (one layer of this map), optionally tinted:
    /// (width, height, RGBA8), as `ShadowMethod::shadow_map_picture` returns it.
    pub fn picture(&self, depths: &[f32], tint: Option<&[[f32; 4]]>) -> (u32, u32, Vec<u8>) {
        (self.size, self.size, depth_picture(depths, tint))
    }

    /// Reads one layer back as f32 depths.
    pub fn read(&self, ctx: &GpuContext, layer: u32) -> Result<Vec<f32>> {
        let bytes =
            ctx.read_texture_layer(&self.texture, layer, wgpu::TextureAspect::DepthOnly, 4)?;
        Ok(bytemuck::cast_slice::<u8, f32>(&bytes).to_vec())
    }
}
