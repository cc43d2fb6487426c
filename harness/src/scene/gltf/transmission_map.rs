//! A glTF material's per-texel t (the mapping's `texel` at every texel of its base colour
//! texture or its transmission texture, whichever is finer) as the kit's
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
    /// A texture read at the same uv as the base colour texture (nearest texel where the sizes
    /// differ).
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
    // The map's grid: the finer of the two textures (by texel count), the other read at the
    // nearest texel to the same uv.
    let red = match transmission {
        TransmissionTexel::Texture(d) => Some(d),
        TransmissionTexel::Uniform(_) => None,
    };
    let texels = |d: &Decoded| d.size().0 as u64 * d.size().1 as u64;
    let grid = match (base, red) {
        (Some(b), Some(r)) if texels(r) > texels(b) => r,
        (Some(d), _) | (None, Some(d)) => d,
        (None, None) => return (t_factor, None),
    };
    let (w, h) = grid.size();
    let base_rgba = base.map(|d| (d.size(), d.image.to_rgba8()));
    let red = red.map(|d| (d.size(), d.image.to_rgba8()));
    // Texel (x, y) of the grid in a texture of `size`: the nearest to the same uv.
    let nearest = |(x, y): (u32, u32), (tw, th): (u32, u32)| {
        let at =
            |i: u32, n: u32, m: u32| (((i as f32 + 0.5) / n as f32 * m as f32) as u32).min(m - 1);
        (at(x, w, tw), at(y, h, th))
    };
    let (mut rgb, mut coverage) = (Vec::new(), Vec::new());
    for y in 0..h {
        for x in 0..w {
            let texel = base_rgba.as_ref().map_or(Vec4::ONE, |(size, b)| {
                let (i, j) = nearest((x, y), *size);
                let p = b.get_pixel(i, j);
                Vec4::new(
                    texture::srgb_to_linear(p[0]),
                    texture::srgb_to_linear(p[1]),
                    texture::srgb_to_linear(p[2]),
                    p[3] as f32 / 255.0,
                )
            });
            let tr = red.as_ref().map_or(uniform, |(size, r)| {
                let (i, j) = nearest((x, y), *size);
                r.get_pixel(i, j)[0] as f32 / 255.0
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
    // A map with one value everywhere (white rgb with alpha alone varying, or a flat colour) is
    // folded into the factor: no texture to bind or sample.
    if rgb.iter().all(|p| *p == rgb[0]) {
        let flat = Vec3::from_array(rgb[0].map(texture::srgb_to_linear));
        return (t_factor * flat, None);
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
