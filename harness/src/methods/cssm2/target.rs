//! CSSM2's colour target: the formats it can min-blend, what each costs and how much a stored
//! depth rounds in it (which sets the constant depth bias).

use anyhow::{bail, Result};

use crate::gpu::GpuContext;

/// Colour-target formats CSSM2 supports, with bytes per texel.
pub fn color_format_bytes(format: wgpu::TextureFormat) -> Option<u32> {
    match format {
        wgpu::TextureFormat::Rgba16Float => Some(8),
        wgpu::TextureFormat::Rgb10a2Unorm => Some(4),
        wgpu::TextureFormat::Rgba32Float => Some(16),
        _ => None,
    }
}

/// The largest rounding of a depth in [0.5, 1] stored in `format`: half-float keeps 11
/// significant bits (2^-11 steps there, rounded to nearest: half a step), Rgb10a2Unorm 10 bits
/// and truncates (a whole step, 1/1023), Rgba32Float 24 bits.
pub fn color_format_depth_step(format: wgpu::TextureFormat) -> f32 {
    match format {
        wgpu::TextureFormat::Rgba16Float => 0.5 / 2048.0,
        wgpu::TextureFormat::Rgb10a2Unorm => 1.0 / 1023.0,
        _ => crate::methods::bias::FLOAT32_DEPTH_STEP,
    }
}

/// CSSM2's default constant depth bias on a `format` colour target (what
/// `methods::default_depth_bias` gives a CSSM2 method with that target), for CPU models of
/// its lookup.
pub fn default_depth_bias_for(format: wgpu::TextureFormat) -> f32 {
    crate::methods::bias::depth_bias_for_step(color_format_depth_step(format))
}

/// Refuses colour targets CSSM2 cannot min-blend on this device.
pub fn check_color_format(ctx: &GpuContext, format: wgpu::TextureFormat) -> Result<()> {
    if color_format_bytes(format).is_none() {
        bail!("cssm2: colour target {format:?} is not supported; use Rgba16Float, Rgb10a2Unorm or Rgba32Float");
    }
    if format == wgpu::TextureFormat::Rgba32Float
        && !ctx.has_feature(wgpu::Features::FLOAT32_BLENDABLE)
    {
        bail!(
            "cssm2: an Rgba32Float colour target needs MIN blending on 32-bit floats (the FLOAT32_BLENDABLE feature), which {} lacks; use Rgba16Float",
            ctx.adapter_summary()
        );
    }
    Ok(())
}
