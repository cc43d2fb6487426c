//! glTF materials as the harness's `Material`: t and alpha by the kit's mapping (mapping.rs),
//! coverage textures from the base colour's alpha (binarised at `alphaCutoff` for `MASK`, so the
//! per-material plan sees a binary cut-out), the base colour as the albedo, each image decoded
//! once and each (image, use) texture built once.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use anyhow::{bail, Result};
use glam::{Affine2, Mat2, Vec2, Vec3, Vec4};

use super::data::{self, at};
use super::mapping::{self, AlphaMode, Inputs, Rule, Volume};
use super::transmission_map::{self, TransmissionTexel};
use crate::scene::materials::IDENTITY_UV;
use crate::scene::texture::{self, Decoded};
use crate::scene::{Material, TextureImage};

/// The file's materials, in file order, with what the meshes need to read their UVs.
pub struct Resolved {
    pub materials: Vec<Material>,
    /// Per material: the TEXCOORD set its base colour texture reads.
    pub uv_set: Vec<u32>,
    /// Per material: a `KHR_texture_transform` with a rotation, baked into the vertices' UVs
    /// (the kit's transform is a scale and an offset).
    pub uv_bake: Vec<Option<Affine2>>,
    pub images_decoded: usize,
    pub textures_built: usize,
}

/// glTF's default material (a primitive without one): white, opaque.
pub fn default_material() -> Material {
    Material {
        name: "glTF default".into(),
        albedo: Vec3::ONE,
        ..Default::default()
    }
}

/// What one material makes of an image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Use {
    Color,
    /// The alpha channel as coverage.
    Alpha,
    /// The alpha channel at or above a cutoff (f32 bits), as 0 or 255.
    Mask(u32),
}

struct Images<'a> {
    file: &'a Path,
    buffers: &'a [Vec<u8>],
    decoded: BTreeMap<usize, Arc<Decoded>>,
    built: BTreeMap<(usize, Use), Arc<TextureImage>>,
}

impl Images<'_> {
    fn decoded(&mut self, image: &gltf::Image) -> Result<Arc<Decoded>> {
        if let Some(d) = self.decoded.get(&image.index()) {
            return Ok(d.clone());
        }
        let here = at(self.file, &format!("/images/{}", image.index()));
        let bytes = match image.source() {
            gltf::image::Source::Uri { uri, .. } => {
                let dir = self.file.parent().unwrap_or(Path::new("."));
                data::read_uri(dir, uri, &here)?.0
            }
            gltf::image::Source::View { view, .. } => {
                let buffer = &self.buffers[view.buffer().index()];
                let end = view.offset() + view.length();
                if end > buffer.len() {
                    bail!(
                        "{here}: bufferView {} ends at byte {end}, past its buffer ({} bytes)",
                        view.index(),
                        buffer.len()
                    );
                }
                buffer[view.offset()..end].to_vec()
            }
        };
        let d = Arc::new(Decoded::from_bytes(&bytes, &here)?);
        self.decoded.insert(image.index(), d.clone());
        Ok(d)
    }

    fn texture(&mut self, info: &gltf::texture::Info, usage: Use) -> Result<Arc<TextureImage>> {
        let image = info.texture().source();
        let key = (image.index(), usage);
        if let Some(t) = self.built.get(&key) {
            return Ok(t.clone());
        }
        let decoded = self.decoded(&image)?;
        let name = self.file.with_file_name(format!(
            "{}#/images/{}",
            self.file.file_name().unwrap_or_default().to_string_lossy(),
            image.index()
        ));
        let t = Arc::new(match usage {
            Use::Color => texture::color_texture(&name, &decoded),
            Use::Alpha => {
                texture::coverage_texture(&name, decoded.size(), &decoded.alpha_coverage())
            }
            Use::Mask(bits) => {
                let cutoff = f32::from_bits(bits);
                let mask: Vec<u8> = decoded
                    .alpha_coverage()
                    .iter()
                    .map(|&a| if a as f32 / 255.0 >= cutoff { 255 } else { 0 })
                    .collect();
                texture::coverage_texture(&name, decoded.size(), &mask)
            }
        });
        self.built.insert(key, t.clone());
        Ok(t)
    }
}

pub fn resolve_all(
    file: &Path,
    doc: &gltf::Document,
    buffers: &[Vec<u8>],
    warnings: &mut Vec<String>,
) -> Result<Resolved> {
    let mut images = Images {
        file,
        buffers,
        decoded: BTreeMap::new(),
        built: BTreeMap::new(),
    };
    let mut out = Resolved {
        materials: Vec::new(),
        uv_set: Vec::new(),
        uv_bake: Vec::new(),
        images_decoded: 0,
        textures_built: 0,
    };
    let mut maps_built = 0;
    for m in doc.materials() {
        let i = m.index().unwrap_or(out.materials.len());
        let here = at(file, &format!("/materials/{i}"));
        let name = m
            .name()
            .map(str::to_string)
            .unwrap_or(format!("material {i}"));
        let pbr = m.pbr_metallic_roughness();
        let factor = Vec4::from(pbr.base_color_factor());
        if !factor.is_finite() || factor.min_element() < 0.0 || factor.max_element() > 1.0 {
            bail!("{here}/pbrMetallicRoughness/baseColorFactor: {factor} must lie in [0, 1]");
        }
        let alpha_mode = match m.alpha_mode() {
            gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
            gltf::material::AlphaMode::Mask => {
                let c = m.alpha_cutoff().unwrap_or(0.5);
                if !(c.is_finite() && c >= 0.0) {
                    bail!("{here}/alphaCutoff: {c} must be finite and >= 0");
                }
                AlphaMode::Mask(c)
            }
            gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        };
        let transmission = m.transmission();
        let volume = m.volume().map(|v| Volume {
            thickness: v.thickness_factor(),
            attenuation_color: Vec3::from(v.attenuation_color()),
            attenuation_distance: v.attenuation_distance(),
        });
        if let Some(t) = &transmission {
            let f = t.transmission_factor();
            if !(0.0..=1.0).contains(&f) {
                bail!("{here}/extensions/KHR_materials_transmission/transmissionFactor: {f} must lie in [0, 1]");
            }
        }
        if let Some(v) = &volume {
            let ok = v.thickness.is_finite()
                && v.thickness >= 0.0
                && v.attenuation_color.is_finite()
                && v.attenuation_color.min_element() >= 0.0
                && v.attenuation_color.max_element() <= 1.0
                && !v.attenuation_distance.is_nan()
                && v.attenuation_distance > 0.0;
            if !ok {
                bail!("{here}/extensions/KHR_materials_volume: thicknessFactor {}, attenuationColor {}, attenuationDistance {}: expected a finite thickness >= 0, a colour in [0, 1] and a distance > 0", v.thickness, v.attenuation_color, v.attenuation_distance);
            }
        }
        let inputs = Inputs {
            alpha_mode,
            transmission: transmission.as_ref().map(|t| t.transmission_factor()),
            volume,
        };
        let rule = Rule::of(&inputs);
        let base_info = pbr.base_color_texture();
        let (kit_transform, bake, uv_set) = match &base_info {
            Some(info) => transform(&here, info, warnings),
            None => (IDENTITY_UV, None, 0),
        };
        // Coverage: the base colour texture's alpha where the mode reads alpha and it varies.
        let decoded = match &base_info {
            Some(info) => Some(images.decoded(&info.texture().source())?),
            None => None,
        };
        let alpha_varies = decoded.as_ref().is_some_and(|d| d.has_varying_alpha());
        let (alpha, alpha_map) = match (alpha_mode, &base_info) {
            (AlphaMode::Opaque, _) => (1.0, None),
            (AlphaMode::Mask(c), _) if c <= 0.0 => (1.0, None),
            (AlphaMode::Mask(c), Some(info)) if alpha_varies => {
                // The factor scales every texel's alpha before the test: fold it into the cutoff.
                let cutoff = if factor.w > 0.0 {
                    c / factor.w
                } else {
                    f32::INFINITY
                };
                (
                    1.0,
                    Some(images.texture(info, Use::Mask(cutoff.to_bits()))?),
                )
            }
            (AlphaMode::Blend, Some(info)) if alpha_varies => {
                (factor.w, Some(images.texture(info, Use::Alpha)?))
            }
            (mode, _) => {
                let texel_alpha = decoded.as_ref().map(|d| mean_alpha(d)).unwrap_or(1.0);
                (mapping::coverage(mode, factor.w * texel_alpha), None)
            }
        };
        // t per texel (the mapping's `texel` at each texel) as a transmission map, where the
        // base colour or transmission texture makes it vary.
        let translucent = matches!(
            rule,
            Rule::Blend | Rule::ThinTransmission | Rule::VolumeTransmission
        );
        let transmission_info = transmission.as_ref().and_then(|t| t.transmission_texture());
        let transmission_decoded = match &transmission_info {
            Some(info) => Some(images.decoded(&info.texture().source())?),
            None => None,
        };
        let texel = match (&transmission_info, &transmission_decoded) {
            (Some(info), Some(d)) => {
                // Its warnings are the base colour texture's, already given.
                let mut scratch = Vec::new();
                let base_space = match &base_info {
                    Some(b) => transform(&here, b, &mut scratch),
                    None => (IDENTITY_UV, None, 0),
                };
                if transform(&here, info, &mut scratch) == base_space {
                    TransmissionTexel::Texture(d)
                } else {
                    let mean = mean_red(d);
                    if translucent {
                        warnings.push(format!(
                            "{here}/extensions/KHR_materials_transmission/transmissionTexture: material {name:?}: its texture coordinates or transform differ from the base colour texture's; the harness casts its mean, {mean:.3}"
                        ));
                    }
                    TransmissionTexel::Uniform(mean)
                }
            }
            _ => TransmissionTexel::Uniform(1.0),
        };
        let map_name = file.with_file_name(format!(
            "{}#/materials/{}/transmission",
            file.file_name().unwrap_or_default().to_string_lossy(),
            i
        ));
        let (t, transmission_map) = if translucent {
            transmission_map::build(&map_name, &inputs, factor, decoded.as_deref(), texel)
        } else {
            (mapping::texel(&inputs, factor, 1.0).0, None)
        };
        maps_built += usize::from(transmission_map.is_some());
        let albedo_map = match &base_info {
            Some(info) => Some(images.texture(info, Use::Color)?),
            None => None,
        };
        // The sampler of the texture whose grid the coverage uv reads: the base colour's, else a
        // transmission texture that made the map.
        let grid_info = match (&base_info, &transmission_map) {
            (Some(info), _) => Some(info),
            (None, Some(_)) => transmission_info.as_ref(),
            (None, None) => None,
        };
        let clamp = grid_info.is_some_and(|info| {
            let s = info.texture().sampler();
            use gltf::texture::WrappingMode::ClampToEdge;
            let (u, v) = (s.wrap_s(), s.wrap_t());
            if (u == ClampToEdge) != (v == ClampToEdge) {
                warnings.push(format!(
                    "{here}: material {name:?}: its sampler clamps one axis only; both repeat"
                ));
            }
            u == ClampToEdge && v == ClampToEdge
        });
        out.materials.push(Material {
            name,
            albedo: factor.truncate(),
            albedo_map,
            albedo_transform: kit_transform,
            specular: Vec3::splat(0.04),
            shininess: 32.0,
            transmission: t,
            alpha,
            alpha_map,
            transmission_map,
            coverage_transform: kit_transform,
            clamp,
            spectral_transmission: None,
            footprint_class: None,
            forced_class: None,
        });
        out.uv_set.push(uv_set);
        out.uv_bake.push(bake);
    }
    out.images_decoded = images.decoded.len();
    out.textures_built = images.built.len() + maps_built;
    Ok(out)
}

/// The kit's (scale, offset) of a `KHR_texture_transform`, a rotation to bake into the UVs, and
/// the TEXCOORD set it reads.
fn transform(
    here: &str,
    info: &gltf::texture::Info,
    warnings: &mut Vec<String>,
) -> ([f32; 4], Option<Affine2>, u32) {
    let Some(t) = info.texture_transform() else {
        return (IDENTITY_UV, None, info.tex_coord());
    };
    let set = t.tex_coord().unwrap_or(info.tex_coord());
    let ([ox, oy], [sx, sy], r) = (t.offset(), t.scale(), t.rotation());
    if ![ox, oy, sx, sy, r].iter().all(|x| x.is_finite()) {
        warnings.push(format!(
            "{here}: a KHR_texture_transform that is not finite; ignored"
        ));
        return (IDENTITY_UV, None, set);
    }
    if r == 0.0 {
        return ([sx, sy, ox, oy], None, set);
    }
    // KHR_texture_transform: uv' = T(offset) R(rotation) S(scale) uv, with R's columns
    // (cos, -sin) and (sin, cos): the extension's worked example (offset [0, 1], rotation pi/2,
    // scale 0.5 maps the image to its lower-left quadrant) and three.js's reading.
    let (s, c) = r.sin_cos();
    let m = Affine2::from_mat2_translation(
        Mat2::from_cols(Vec2::new(c, -s), Vec2::new(s, c)) * Mat2::from_diagonal(Vec2::new(sx, sy)),
        Vec2::new(ox, oy),
    );
    (IDENTITY_UV, Some(m), set)
}

fn mean_alpha(d: &Decoded) -> f32 {
    let a = d.alpha_coverage();
    a.iter().map(|&x| x as f32).sum::<f32>() / (255.0 * a.len().max(1) as f32)
}

fn mean_red(d: &Decoded) -> f32 {
    let rgba = d.image.to_rgba8();
    rgba.pixels().map(|p| p[0] as f32).sum::<f32>() / (255.0 * (rgba.len() / 4).max(1) as f32)
}
