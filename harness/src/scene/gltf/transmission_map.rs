//! A glTF material's per-texel t (the mapping's `texel` at every texel of its base colour
//! texture, or of its transmission texture when it has no base colour texture) as the kit's
//! transmission map: caster_mesh.wgsl casts `transmission` x the map's .rgb, so the map holds t
//! over its value with white textures (the factor), and where t is linear in the texture
//! (`BLEND`, thin transmission) its level 0 is the texture's own sRGB bytes, exact.

use std::path::Path;

use glam::{Vec3, Vec4};

use super::mapping::{self, Inputs};
use crate::scene::texture::{self, Decoded};
use crate::scene::TransmissionMap;

/// Where the transmission texture's red channel comes from.
pub enum TransmissionTexel<'a> {
    /// One value for every texel: 1 without a texture, or a texture's mean where its uv space
    /// is not the base colour texture's.
    Uniform(f32),
    /// A texture read at the same uv as the base colour texture (nearest texel where its size
    /// differs).
    Texture(&'a Decoded),
}

/// The material's t factor and, where t varies over a texture, its transmission map.
/// `factor` is `baseColorFactor` (linear rgb, alpha); `base` the decoded base colour texture.
pub fn build(
    path: &Path,
    inputs: &Inputs,
    factor: Vec4,
    base: Option<&Decoded>,
    transmission: TransmissionTexel,
) -> (Vec3, Option<TransmissionMap>) {
    let uniform = match transmission {
        TransmissionTexel::Uniform(v) => v,
        TransmissionTexel::Texture(_) => 1.0,
    };
    let (t_factor, _) = mapping::texel(inputs, factor, uniform);
    let grid = match (base, &transmission) {
        (Some(d), _) | (None, &TransmissionTexel::Texture(d)) => d,
        (None, TransmissionTexel::Uniform(_)) => return (t_factor, None),
    };
    let (w, h) = grid.size();
    let base_rgba = base.map(|d| d.image.to_rgba8());
    let red = match transmission {
        TransmissionTexel::Texture(d) => Some((d.size(), d.image.to_rgba8())),
        TransmissionTexel::Uniform(_) => None,
    };
    let (mut rgb, mut coverage) = (Vec::new(), Vec::new());
    for y in 0..h {
        for x in 0..w {
            let texel = base_rgba.as_ref().map_or(Vec4::ONE, |b| {
                let p = b.get_pixel(x, y);
                Vec4::new(
                    texture::srgb_to_linear(p[0]),
                    texture::srgb_to_linear(p[1]),
                    texture::srgb_to_linear(p[2]),
                    p[3] as f32 / 255.0,
                )
            });
            let tr = red.as_ref().map_or(uniform, |((tw, th), r)| {
                let at = |i: u32, n: u32, m: u32| {
                    (((i as f32 + 0.5) / n as f32 * m as f32) as u32).min(m - 1)
                };
                r.get_pixel(at(x, w, *tw), at(y, h, *th))[0] as f32 / 255.0
            });
            let base_colour = factor * texel;
            let (t, _) = mapping::texel(inputs, base_colour, tr);
            // The map's texel: t over the factor per channel (any value where the factor is 0).
            let ratio = |c: usize| {
                if t_factor[c] > 0.0 {
                    (t[c] / t_factor[c]).clamp(0.0, 1.0)
                } else {
                    1.0
                }
            };
            rgb.push([0, 1, 2].map(|c| texture::linear_to_srgb8(ratio(c))));
            coverage.push(mapping::coverage(inputs.alpha_mode, base_colour.w));
        }
    }
    // A texture that leaves t as its factor everywhere (white rgb, alpha alone varying) is no map.
    if rgb.iter().all(|p| *p == [255; 3]) {
        return (t_factor, None);
    }
    // The mean of what the map holds (its decoded bytes), weighted by coverage.
    let weight: f32 = coverage.iter().sum();
    let decoded = rgb
        .iter()
        .map(|p| Vec3::from_array(p.map(texture::srgb_to_linear)));
    let mean = if weight > 0.0 {
        decoded.zip(&coverage).map(|(t, &c)| c * t).sum::<Vec3>() / weight
    } else {
        decoded.sum::<Vec3>() / rgb.len() as f32
    };
    let texture = texture::transmission_texture(path, (w, h), &rgb, &coverage);
    (
        t_factor,
        Some(TransmissionMap {
            texture: std::sync::Arc::new(texture),
            mean,
        }),
    )
}
