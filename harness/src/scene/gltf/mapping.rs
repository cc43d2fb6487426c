//! The kit's one glTF material mapping: what a glTF 2.0 material casts, as eq. 1's transmission t
//! and coverage alpha (paper sec. 3.1, rho = (1 - t) alpha). The table, with its reasons, is
//! docs/materials.md's "glTF materials"; this file is its one implementation in the harness
//! (`Rule::of` picks the row, `texel` evaluates it), and the engines' integrations are to
//! implement the same rows. The caster class then follows from t and alpha by the per-material
//! plan (caster_class.rs): opaque, cut-out (a `MASK` without transmission) or stochastic.

use glam::{Vec3, Vec4};

/// glTF's `alphaMode`, with `MASK`'s cutoff.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaMode {
    Opaque,
    Mask(f32),
    Blend,
}

/// `KHR_materials_volume`'s factors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Volume {
    pub thickness: f32,
    /// Linear RGB.
    pub attenuation_color: Vec3,
    /// World units; infinite when the file leaves it out.
    pub attenuation_distance: f32,
}

/// What the mapping reads of one material; texel values are folded in by `texel`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inputs {
    pub alpha_mode: AlphaMode,
    /// `KHR_materials_transmission`'s factor; None without the extension.
    pub transmission: Option<f32>,
    pub volume: Option<Volume>,
}

/// Which row of the table a material takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    Opaque,
    Mask,
    Blend,
    ThinTransmission,
    VolumeTransmission,
}

impl Rule {
    pub fn of(inputs: &Inputs) -> Rule {
        match (inputs.transmission, inputs.volume, inputs.alpha_mode) {
            (Some(_), Some(v), _) if v.thickness > 0.0 => Rule::VolumeTransmission,
            (Some(_), _, _) => Rule::ThinTransmission,
            (None, _, AlphaMode::Opaque) => Rule::Opaque,
            (None, _, AlphaMode::Mask(_)) => Rule::Mask,
            (None, _, AlphaMode::Blend) => Rule::Blend,
        }
    }
}

/// Coverage alpha at a texel whose base colour alpha (factor x texture) is `a`.
pub fn coverage(mode: AlphaMode, a: f32) -> f32 {
    match mode {
        AlphaMode::Opaque => 1.0,
        AlphaMode::Mask(cutoff) => {
            if a >= cutoff {
                1.0
            } else {
                0.0
            }
        }
        AlphaMode::Blend => a.clamp(0.0, 1.0),
    }
}

/// (t, alpha) at a texel: `base` the linear base colour with its alpha (factor x texture),
/// `transmission_texel` the transmission texture's red channel (1 without one).
pub fn texel(inputs: &Inputs, base: Vec4, transmission_texel: f32) -> (Vec3, f32) {
    let rgb = base.truncate().clamp(Vec3::ZERO, Vec3::ONE);
    let alpha = coverage(inputs.alpha_mode, base.w);
    let t = match Rule::of(inputs) {
        Rule::Opaque | Rule::Mask => Vec3::ZERO,
        Rule::Blend => rgb,
        Rule::ThinTransmission => transmission_factor(inputs, transmission_texel) * rgb,
        Rule::VolumeTransmission => {
            let v = inputs.volume.expect("the volume rule has a volume");
            let beer = if v.attenuation_distance.is_finite() && v.attenuation_distance > 0.0 {
                v.attenuation_color
                    .clamp(Vec3::ZERO, Vec3::ONE)
                    .powf(v.thickness / v.attenuation_distance)
            } else {
                Vec3::ONE
            };
            (transmission_factor(inputs, transmission_texel) * rgb * beer).powf(0.5)
        }
    };
    (t, alpha)
}

fn transmission_factor(inputs: &Inputs, transmission_texel: f32) -> f32 {
    (inputs.transmission.unwrap_or(0.0) * transmission_texel).clamp(0.0, 1.0)
}
