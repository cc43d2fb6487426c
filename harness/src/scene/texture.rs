//! Texture files: decoding (PNG, JPEG, TGA, BMP), the scalar coverage a mask or an albedo's alpha
//! carries, and mip chains. Coverage mips are box-filtered means of coverage: CSSM's stochastic
//! decision is itself a hashed alpha test (Wyman & McGuire, "Hashed Alpha Testing", I3D 2017), and
//! for it the mean is the coverage-preserving filter, so distant foliage keeps its shadow. (A fixed
//! 0.5 alpha test of the same mips would thin it: sparse needles average below 0.5 and vanish.)

use std::path::Path;

use anyhow::{Context as _, Result};

use super::TextureImage;

/// A decoded texture file with what its channels hold.
pub struct Decoded {
    pub image: image::DynamicImage,
}

impl Decoded {
    pub fn open(path: &Path, at: &str) -> Result<Self> {
        let image = image::ImageReader::open(path)
            .with_context(|| format!("{at}: cannot open texture {}", path.display()))?
            .with_guessed_format()
            .with_context(|| format!("{at}: cannot read texture {}", path.display()))?
            .decode()
            .with_context(|| format!("{at}: cannot decode texture {}", path.display()))?;
        Ok(Self { image })
    }

    /// Decodes an image held in memory (a glTF `bufferView` or `data:` image); `what` names it
    /// in the error (the file and JSON pointer).
    pub fn from_bytes(bytes: &[u8], what: &str) -> Result<Self> {
        let image = image::load_from_memory(bytes)
            .with_context(|| format!("{what}: cannot decode the image"))?;
        Ok(Self { image })
    }

    /// True when the image has an alpha channel that is not 255 everywhere.
    pub fn has_varying_alpha(&self) -> bool {
        self.image.color().has_alpha() && self.image.to_rgba8().pixels().any(|p| p[3] != 255)
    }

    /// The scalar coverage of a mask (`map_d`): channel `-imfchan c` when given (m = matte,
    /// the alpha channel; l and z = luminance); otherwise the alpha of an RGBA image whose alpha
    /// varies, else luminance (grey, grey + alpha, RGB, and RGBA masks with alpha all 255).
    pub fn mask_coverage(&self, channel: Option<char>) -> Vec<u8> {
        let rgba = self.image.to_rgba8();
        let is_rgba = matches!(
            self.image.color(),
            image::ColorType::Rgba8 | image::ColorType::Rgba16 | image::ColorType::Rgba32F
        );
        let pick = match channel {
            Some(c) => c,
            None if is_rgba && self.has_varying_alpha() => 'm',
            None => 'l',
        };
        rgba.pixels()
            .map(|p| match pick {
                'r' => p[0],
                'g' => p[1],
                'b' => p[2],
                'm' => p[3],
                // Rec. 709 luma on the stored values: masks are data, not colour.
                _ => {
                    (0.2126 * p[0] as f32 + 0.7152 * p[1] as f32 + 0.0722 * p[2] as f32 + 0.5) as u8
                }
            })
            .collect()
    }

    /// The alpha channel as coverage (an albedo texture that carries its cut-out in alpha).
    pub fn alpha_coverage(&self) -> Vec<u8> {
        self.image.to_rgba8().pixels().map(|p| p[3]).collect()
    }

    pub fn size(&self) -> (u32, u32) {
        (self.image.width(), self.image.height())
    }
}

/// A single-channel coverage texture (in .r of RGBA8, linear) with its mip chain.
pub fn coverage_texture(path: &Path, (w, h): (u32, u32), coverage: &[u8]) -> TextureImage {
    let rgba: Vec<u8> = coverage.iter().flat_map(|&c| [c, c, c, 255]).collect();
    TextureImage::with_mips(path, w, h, rgba, false)
}

/// An sRGB colour texture with its mip chain (averaged in linear light).
pub fn color_texture(path: &Path, decoded: &Decoded) -> TextureImage {
    let (w, h) = decoded.size();
    TextureImage::with_mips(path, w, h, decoded.image.to_rgba8().into_raw(), true)
}

/// A per-texel transmission texture: t in .rgb, sRGB-encoded (8 bits keep dark glass precise),
/// alpha 255. Its mips are means of t weighted by each texel's `coverage`, so that a mip's
/// alpha x (1 - t) is the footprint's mean rho (eq. 1; the coverage mips are plain means, rule
/// 13): a hole lets the light through whatever its colour and weighs nothing. A block without
/// coverage takes the plain mean.
pub fn transmission_texture(
    path: &Path,
    (width, height): (u32, u32),
    srgb_rgb: &[[u8; 3]],
    coverage: &[f32],
) -> TextureImage {
    let mut levels: Vec<Vec<u8>> = vec![srgb_rgb
        .iter()
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect()];
    let mut t: Vec<[f32; 3]> = srgb_rgb.iter().map(|p| p.map(srgb_to_linear)).collect();
    let mut weight = coverage.to_vec();
    let (mut w, mut h) = (width, height);
    while w > 1 || h > 1 {
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let (mut next_t, mut next_weight) = (Vec::new(), Vec::new());
        for y in 0..nh {
            for x in 0..nw {
                // Edge texels repeat for odd sizes, as `downsample`.
                let at = |dx: u32, dy: u32| {
                    ((2 * y + dy).min(h - 1) * w + (2 * x + dx).min(w - 1)) as usize
                };
                let block = [at(0, 0), at(1, 0), at(0, 1), at(1, 1)];
                let sum: f32 = block.iter().map(|&i| weight[i]).sum();
                let mean = std::array::from_fn(|c| {
                    if sum > 0.0 {
                        block.iter().map(|&i| weight[i] * t[i][c]).sum::<f32>() / sum
                    } else {
                        block.iter().map(|&i| t[i][c]).sum::<f32>() / 4.0
                    }
                });
                next_t.push(mean);
                next_weight.push(sum / 4.0);
            }
        }
        levels.push(
            next_t
                .iter()
                .flat_map(|p: &[f32; 3]| {
                    [
                        linear_to_srgb8(p[0]),
                        linear_to_srgb8(p[1]),
                        linear_to_srgb8(p[2]),
                        255,
                    ]
                })
                .collect(),
        );
        (t, weight, w, h) = (next_t, next_weight, nw, nh);
    }
    TextureImage {
        path: path.to_path_buf(),
        width,
        height,
        levels,
        srgb: true,
    }
}

pub fn srgb_to_linear(v: u8) -> f32 {
    let s = v as f32 / 255.0;
    if s <= 0.04045 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

pub fn linear_to_srgb8(x: f32) -> u8 {
    (crate::plot::image_io::linear_to_srgb(x) * 255.0 + 0.5) as u8
}

/// The next mip level: the mean of each 2x2 block (edge texels repeat for odd sizes), in linear
/// light for sRGB colour; alpha and data channels are averaged as stored.
pub fn downsample(w: u32, h: u32, rgba: &[u8], srgb: bool) -> (u32, u32, Vec<u8>) {
    let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
    let mut out = Vec::with_capacity((nw * nh * 4) as usize);
    let at = |x: u32, y: u32, c: usize| rgba[((y.min(h - 1) * w + x.min(w - 1)) * 4) as usize + c];
    for y in 0..nh {
        for x in 0..nw {
            for c in 0..4 {
                let texels = [
                    at(2 * x, 2 * y, c),
                    at(2 * x + 1, 2 * y, c),
                    at(2 * x, 2 * y + 1, c),
                    at(2 * x + 1, 2 * y + 1, c),
                ];
                let v = if srgb && c < 3 {
                    let mean = texels.iter().map(|&t| srgb_to_linear(t)).sum::<f32>() / 4.0;
                    linear_to_srgb8(mean)
                } else {
                    ((texels.iter().map(|&t| t as u32).sum::<u32>() + 2) / 4) as u8
                };
                out.push(v);
            }
        }
    }
    (nw, nh, out)
}

impl TextureImage {
    /// Level 0 `rgba` and every smaller level down to 1x1.
    pub fn with_mips(path: &Path, width: u32, height: u32, rgba: Vec<u8>, srgb: bool) -> Self {
        let mut levels = vec![rgba];
        let (mut w, mut h) = (width, height);
        while w > 1 || h > 1 {
            let (nw, nh, next) = downsample(w, h, levels.last().unwrap(), srgb);
            levels.push(next);
            (w, h) = (nw, nh);
        }
        Self {
            path: path.to_path_buf(),
            width,
            height,
            levels,
            srgb,
        }
    }

    /// One level, no mips.
    pub fn single(path: &Path, width: u32, height: u32, rgba: Vec<u8>, srgb: bool) -> Self {
        Self {
            path: path.to_path_buf(),
            width,
            height,
            levels: vec![rgba],
            srgb,
        }
    }

    /// Mean of channel `c` at level `level`, in [0, 1] as stored.
    pub fn mean(&self, level: usize, c: usize) -> f32 {
        let data = &self.levels[level];
        data.chunks_exact(4).map(|p| p[c] as f64).sum::<f64>() as f32
            / (data.len() / 4).max(1) as f32
            / 255.0
    }
}
