//! Pixels in and out: decoding shadow-map texels, linear-to-sRGB conversion and PNG writing.

use std::path::Path;

use anyhow::{bail, Context as _, Result};

/// IEEE half to f32 (exact).
pub fn f16_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = ((h >> 10) & 0x1f) as i32;
    let mant = (h & 0x3ff) as f32;
    match exp {
        0 => sign * mant * 2f32.powi(-24),
        31 if mant == 0.0 => sign * f32::INFINITY,
        31 => f32::NAN,
        e => sign * (1.0 + mant / 1024.0) * 2f32.powi(e - 15),
    }
}

/// Decodes tightly packed texels of `format` into RGBA f32.
pub fn decode_rgba(format: wgpu::TextureFormat, bytes: &[u8]) -> Result<Vec<[f32; 4]>> {
    Ok(match format {
        wgpu::TextureFormat::Rgba16Float => bytes
            .chunks_exact(8)
            .map(|c| {
                let h = |i: usize| f16_to_f32(u16::from_le_bytes([c[2 * i], c[2 * i + 1]]));
                [h(0), h(1), h(2), h(3)]
            })
            .collect(),
        wgpu::TextureFormat::Rgba32Float => bytes
            .chunks_exact(16)
            .map(|c| {
                let f = |i: usize| {
                    f32::from_le_bytes([c[4 * i], c[4 * i + 1], c[4 * i + 2], c[4 * i + 3]])
                };
                [f(0), f(1), f(2), f(3)]
            })
            .collect(),
        wgpu::TextureFormat::Rgb10a2Unorm => bytes
            .chunks_exact(4)
            .map(|c| {
                let v = u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
                let ch = |s: u32| ((v >> s) & 0x3ff) as f32 / 1023.0;
                [ch(0), ch(10), ch(20), (v >> 30) as f32 / 3.0]
            })
            .collect(),
        other => bail!("cannot decode texels of {other:?}"),
    })
}

pub fn linear_to_srgb(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

pub fn to_srgb8(rgb: [f32; 3]) -> [u8; 3] {
    rgb.map(|c| (linear_to_srgb(c) * 255.0 + 0.5) as u8)
}

/// The Figure-2-style picture of a packed depth map: each channel shows its own depth, remapped
/// to the range of depths present (nearer = darker), and 1.0 (no occluder) as full intensity, so
/// stochastic translucent texels show as coloured noise over the opaque depth.
pub fn depth_map_picture(texels: &[[f32; 4]]) -> Vec<u8> {
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for t in texels {
        for &d in &t[..3] {
            if d < 1.0 {
                lo = lo.min(d);
                hi = hi.max(d);
            }
        }
    }
    let span = (hi - lo).max(1e-6);
    let mut out = Vec::with_capacity(texels.len() * 4);
    for t in texels {
        let rgb = [0, 1, 2].map(|c| {
            if t[c] >= 1.0 {
                1.0
            } else {
                0.08 + 0.72 * ((t[c] - lo) / span)
            }
        });
        out.extend_from_slice(&to_srgb8(rgb));
        out.push(255);
    }
    out
}

pub fn write_png(path: &Path, width: u32, height: u32, rgba8: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    image::save_buffer(path, rgba8, width, height, image::ColorType::Rgba8)
        .with_context(|| format!("cannot write {}", path.display()))
}
